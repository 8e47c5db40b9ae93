"""Part files made from parameters: a block with a blind hole and the peg that fits it.

Pure functions (numpy, trimesh) that return ``iras-part/1`` dicts (``docs/geometry.md``), valid
for :func:`iras.geometry.parts.load_part` and :func:`~iras.geometry.parts.check_model` once
written into a data folder's ``parts/`` (:func:`write_part`):

- :func:`block_part`: a box ``sx × sy × sz`` with one round blind hole in the middle of its
  top face (the shipped ``block``'s frame: origin at the centre of the bottom face, z up the
  hole axis). Faces ``bottom``, ``top``, ``xpos``, ``xneg``, ``ypos``, ``yneg``,
  ``hole_wall`` (cylinder), ``hole_floor``; grasp features ``x_pair``, ``y_pair``,
  ``z_pair``; mate feature ``hole``.
- :func:`box_peg_part`: a box head with a round shaft on its top (the shipped ``peg``'s
  frame: origin at the centre of the head's bottom, z along the shaft). Faces ``bottom``,
  ``shoulder``, ``xpos`` ... ``yneg``, ``shaft_side`` (cylinder), ``shaft_tip``; grasp features
  ``x_pair``, ``y_pair``, ``shaft``.
- :func:`ngon_peg_part`: a head that is a right regular ``n``-gon prism (n = 3 .. 8, given by
  its width across flats) with the round shaft; the mesh is :func:`ngon_peg_mesh` (below).
  Faces ``bottom``, ``shoulder``, ``side0`` ... ``side<n-1>`` (``side<k>``'s outward normal at
  angle k·2π/n from +x), ``shaft_side``, ``shaft_tip``. Grasp features: an even ``n`` has n/2
  pairs of parallel sides (``pair<k>``: ``side<k>`` and ``side<k+n/2>``) and the shaft; an
  **odd** ``n`` has no parallel sides at all, so a parallel-jaw gripper can take its head only
  across its height (``z_pair``: ``bottom`` and ``shoulder``) and otherwise by the shaft
  (``shaft``, a cylinder). Neither serves the mate: the shaft is inside the hole and the
  shoulder on the block's top, so an odd-gon peg has no mate grasp and the planner refuses
  its goals (``empty_label_set('no grasp of ... permits the mate ...')``); ``iras cell
  --check`` warns about it. Its sides never face up either (an edge is on top when it lies on
  a side), so they carry no fiducial and vision cannot be trained for that pose class.

Every part: density 2700 kg/m³, every mesh triangle on exactly one named face, a fiducial
(a right-angle triangle, legs up to 8 mm, inside the face and away from the shaft or hole)
on every planar face that faces up when the part rests on the opposite face (not on the
shaft tip nor the hole floor). The marks of faces that a symmetry of the part carries onto
one another are each other's images under that symmetry (so every face of a pose class looks
the same at the same yaw: no half-turn ambiguity as the shipped block's ``xneg``/``xpos``),
one mark per face never has the symmetry of the face, so the vision module can fix the yaw,
and the marks of a box's faces sit at different places of their faces (a corner of the top,
a quarter of the bottom, a quarter of the way along each side's top edge), so that two faces
with the same outline (a block with two equal sides) still look different
(``_box_marks``).

**Symmetry.** The block is symmetric under the half turn about z (a quarter turn when its top
is square), the box-head peg likewise (its shaft has ``sections`` a multiple of 4), the
n-gon-head peg under the turns by 2π/g, g = gcd(n, sections); :func:`ngon_peg_part` takes
``sections`` a multiple of n (by default the first one ≥ 24), so g = n and the n sides are one
pose class. :func:`block_rotations` and :func:`peg_rotations` give the groups' orders.

**The n-gon head's mesh** (:func:`ngon_peg_mesh`): bottom polygon fanned from its centre; the
top face is the annulus between the polygon and the shaft's ring, triangulated by a *zipper*
between the two concentric convex loops (merged by angle), the polygon's top edges carrying
extra points at the ring's angles so that every zipper triangle is nearly radial (a triangle
from a corner to a ring vertex far round the ring would cut across the shaft); each side a fan
from its lower corner to the points of its top edge; the shaft ``sections`` quads and a tip
fanned from its centre. The extra points lie inside straight edges, so they are no corners
for the symmetry search (:func:`iras.geometry.symmetry.corner_vertices`).

**Mesh files.** :func:`with_mesh_file` turns any of these dicts into a ``mesh_file`` part:
the same faces and features, the mesh in a binary STL in millimetres (``scale`` 0.001), to be
written beside the part file.

**Pairs.** :class:`PairSpec` names a block/peg pair by its numbers; :func:`pair_parts` makes
both files (``<pair>_block``, ``<pair>_peg``; the mate ``<pair>_peg_in_<pair>_block_hole``),
:func:`fits_clamp` says whether the block can be fixtured in the clamp (the gripper's
pre-grasp across the block's length, the clamp's opening across its width), and
:func:`mate_goal` / :func:`scenario_file` write the goal (the block in the clamp, or standing
on its bottom in the regrasp area) and an ``iras-scenario/2`` file for the pair.

**Rectangular pairs.** :func:`rect_block_part` and :func:`rect_peg_part` make the second mate
kind: a box with a rectangular pocket (``rect_hole`` ``pocket``, walls ``pocket_xpos`` ...
facing the void, ``pocket_floor``) and a box head with a rectangular shaft (``rect_peg``
``shaft``, walls ``shaft_xpos`` ..., grasp features ``shaft_x_pair`` and ``shaft_y_pair``
besides the head's), both shape ``box_with_box_feature``; a :class:`PairSpec` with
``rect_shaft`` makes such a pair (clearance on each side).

Why one module over 600 lines: every builder here writes the same file format through the same
private pieces (face, mark and feature writers, the mark placement on symmetric faces, the
pair's mate and scenario), and the builders are used together (a pair); split, each part
would import most of the others. It holds no logic iras runs at execution time. The next split
point, if it grows, is the n-gon mesh builder (:func:`ngon_peg_mesh`) into a module of its own.
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from iras.files import write_atomic
from iras.geometry.meshgen import box_with_box_feature, box_with_round_feature

#: Part file format written.
FORMAT = "iras-part/1"
#: Uniform density of every generated part (kg/m³, aluminium as the shipped parts).
DENSITY = 2700.0
#: Fiducial marks: right-angle corner this far in from the face's edges (m) ...
MARK_INSET = 0.003
#: ... legs as long as fits, from this down to :data:`MARK_MIN_LEG` (m) ...
MARK_LEG = 0.008
MARK_MIN_LEG = 0.004
#: ... and at least this far from the shaft or hole and the face's edges (m).
MARK_MARGIN = 0.001
#: Fewest sections of a round shaft of an n-gon-head peg (rounded up to a multiple of n).
MIN_NGON_SECTIONS = 24
#: The clearance R_h - R_p of a generated pair (m), as the shipped peg and block.
CLEARANCE = 0.001
#: How much deeper a generated hole is than its shaft is long (m): the shoulder seats.
HOLE_EXTRA_DEPTH = 0.005

_Z = np.array([0.0, 0.0, 1.0])


def _r(v: float) -> float:
    """A length as written into a file (rounded to 1e-12 m, no negative zero)."""
    return round(float(v), 12) + 0.0


def _pt(p) -> list[float]:
    return [_r(c) for c in np.asarray(p, dtype=float)]


def _mm(v: float) -> str:
    return f"{v * 1000:g}"


def _rotz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# -- faces -------------------------------------------------------------------------------------


def _plane(fid: str, normal, point) -> dict:
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    return {"id": fid, "kind": "plane", "normal": _pt(n), "point": _pt(point)}


def _cylinder(fid: str, axis_point, radius: float, length: float) -> dict:
    return {
        "id": fid,
        "kind": "cylinder",
        "axis_point": _pt(axis_point),
        "axis": [0.0, 0.0, 1.0],
        "radius": _r(radius),
        "length": _r(length),
    }


def _box_side_faces(hx: float, hy: float, sz: float) -> list[dict]:
    return [
        _plane("xpos", [1, 0, 0], [hx, 0, sz / 2]),
        _plane("xneg", [-1, 0, 0], [-hx, 0, sz / 2]),
        _plane("ypos", [0, 1, 0], [0, hy, sz / 2]),
        _plane("yneg", [0, -1, 0], [0, -hy, sz / 2]),
    ]


# -- fiducial marks ----------------------------------------------------------------------------


def _mark(face: str, p0, d1, d2, leg1: float, leg2: float) -> dict:
    p0 = np.asarray(p0, dtype=float)
    pts = [p0, p0 + leg1 * np.asarray(d1, float), p0 + leg2 * np.asarray(d2, float)]
    return {"face": face, "vertices": [_pt(p) for p in pts]}


def _triangle_samples(vertices: np.ndarray, k: int = 24) -> np.ndarray:
    """Points along the edges of a triangle and its centroid."""
    out = [vertices.mean(axis=0)]
    for i in range(3):
        a, b = vertices[i], vertices[(i + 1) % 3]
        t = np.linspace(0.0, 1.0, k)[:, None]
        out.extend(a + t * (b - a))
    return np.asarray(out)


def _fit_mark(
    face: str,
    starts: Sequence[Sequence[float]],
    d1,
    d2,
    ok: Callable[[np.ndarray], bool],
    max_leg: float = MARK_LEG,
) -> dict:
    """The first mark with its right-angle corner at one of ``starts``, legs along ``d1`` and
    ``d2`` as long as possible (``max_leg`` down to :data:`MARK_MIN_LEG`), whose edges all
    satisfy ``ok`` (points (N, 3) -> bool).

    Raises:
        ValueError: no mark fits (the face is too small or the shaft/hole too large).
    """
    leg = min(MARK_LEG, max_leg)
    while leg >= MARK_MIN_LEG - 1e-12:
        for p0 in starts:
            m = _mark(face, p0, d1, d2, leg, leg)
            if ok(_triangle_samples(np.asarray(m["vertices"]))):
                return m
        leg -= 0.0005
    raise ValueError(f"no room for a fiducial mark of {MARK_MIN_LEG * 1000:g} mm on face {face}")


def _rotated_mark(mark: dict, R: np.ndarray, face: str) -> dict:
    v = np.asarray(mark["vertices"], dtype=float) @ R.T
    return {"face": face, "vertices": [_pt(p) for p in v]}


def _outside_circle(radius: float) -> Callable[[np.ndarray], np.ndarray]:
    return lambda p: np.hypot(p[:, 0], p[:, 1]) >= radius + MARK_MARGIN


def _in_rect(hx: float, hy: float) -> Callable[[np.ndarray], np.ndarray]:
    m = MARK_MARGIN
    return lambda p: (np.abs(p[:, 0]) <= hx - m) & (np.abs(p[:, 1]) <= hy - m)


def _outside_rect(wx: float, wy: float) -> Callable[[np.ndarray], np.ndarray]:
    m = MARK_MARGIN
    return lambda p: (np.abs(p[:, 0]) >= wx / 2 + m) | (np.abs(p[:, 1]) >= wy / 2 + m)


def _box_marks(
    hx: float, hy: float, sz: float, top: str, clear: Callable[[np.ndarray], np.ndarray]
) -> list[dict]:
    """Marks on the six faces of a box part (block or box head): ``top``'s at its (+x, +y)
    corner where ``clear`` (points -> mask) keeps it off the feature at its centre; the
    bottom's inside its (-x, +y) quarter, centroid at (-hx/2, +hy/3); each side's near its
    top edge a quarter of the way along (centroid at -1/4 of its width, ``MARK_INSET`` + a third
    of a leg below the top edge), the side marks images of each other under the box's turns
    about z (quarter turns when its top is square).

    The marks of two faces with equal outlines sit at different places of that outline (and
    of its half-turn), so the vision module's outline fit, which needs the template's
    fiducial within 3 mm of an observed mark, tells apart pose classes whose 2-D features
    are alike (a block with sy = sz shows the same 60 x 40 mm face, no hole, resting on its
    top or on a y side); each mark lies clearly nearer one corner of its face, where the
    templates start."""
    a = MARK_INSET
    in_top = _in_rect(hx, hy)
    steps = np.arange(0.0, min(hx, hy), 0.0005)
    top_mark = _fit_mark(
        top,
        [[hx - a - s, hy - a - s, sz] for s in steps],
        [-1, 0, 0],
        [0, -1, 0],
        lambda p: bool(np.all(in_top(p) & clear(p))),
    )
    leg = min(MARK_LEG, hx, hy)
    bottom_mark = _mark(
        "bottom", [-hx / 2 - leg / 3, hy / 3 + leg / 3, 0.0], [1, 0, 0], [0, -1, 0], leg, leg
    )
    x_leg = min(MARK_LEG, hy, sz - 2 * a)
    y_leg = min(MARK_LEG, hx, sz - 2 * a)
    if min(leg, x_leg, y_leg) < MARK_MIN_LEG:
        raise ValueError(
            f"no room for a fiducial mark of {MARK_MIN_LEG * 1000:g} mm on the "
            f"{2000 * hx:g} x {2000 * hy:g} x {1000 * sz:g} mm box"
        )
    xpos = _mark("xpos", [hx, -hy / 2 - x_leg / 3, sz - a], [0, 1, 0], [0, 0, -1], x_leg, x_leg)
    marks = [top_mark, bottom_mark, xpos]
    if math.isclose(hx, hy, rel_tol=0.0, abs_tol=1e-12):
        for k, face in ((1, "ypos"), (2, "xneg"), (3, "yneg")):
            marks.append(_rotated_mark(xpos, _rotz(k * math.pi / 2), face))
    else:
        ypos = _mark("ypos", [-hx / 2 - y_leg / 3, hy, sz - a], [1, 0, 0], [0, 0, -1], y_leg, y_leg)
        marks += [
            _rotated_mark(xpos, _rotz(math.pi), "xneg"),
            ypos,
            _rotated_mark(ypos, _rotz(math.pi), "yneg"),
        ]
    return marks


# -- the n-gon head with a round shaft -----------------------------------------------------------


class _Builder:
    """Vertices and outward-wound triangles."""

    def __init__(self) -> None:
        self.vertices: list[np.ndarray] = []
        self.triangles: list[tuple[int, int, int]] = []

    def add(self, pts) -> list[int]:
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        start = len(self.vertices)
        self.vertices.extend(pts)
        return list(range(start, start + len(pts)))

    def tri(self, a: int, b: int, c: int, outward) -> None:
        va, vb, vc = self.vertices[a], self.vertices[b], self.vertices[c]
        if float(np.dot(np.cross(vb - va, vc - va), outward)) < 0.0:
            b, c = c, b
        self.triangles.append((a, b, c))

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.vertices), np.array(self.triangles, dtype=np.int64)


def ngon_sections(n: int, minimum: int = MIN_NGON_SECTIONS) -> int:
    """The shaft's sections for an ``n``-gon head: the first multiple of n ≥ ``minimum``
    (so the shaft keeps the head's n-fold turns)."""
    return n * math.ceil(minimum / n)


def _check_ngon(n: int, across_flats: float, height: float, radius: float, length: float) -> None:
    if not isinstance(n, int) or not 3 <= n <= 64:
        raise ValueError(f"the head's number of sides must be an integer 3 .. 64, got {n!r}")
    if min(across_flats, height, radius, length) <= 0:
        raise ValueError(
            "head width, head height, shaft radius and shaft length must be positive, got "
            f"{[across_flats, height, radius, length]}"
        )
    if radius >= across_flats / 2:
        raise ValueError(
            f"the shaft (radius {radius} m) must lie inside the head (apothem {across_flats / 2} m)"
        )


def ngon_peg_mesh(
    n: int,
    across_flats: float,
    head_height: float,
    shaft_radius: float,
    shaft_length: float,
    sections: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(N, 3)`` and outward-wound triangles ``(M, 3)`` of a peg whose head is a
    right regular ``n``-gon prism, z ∈ [0, head_height], side k's outward normal at angle
    k·2π/n from +x, ``across_flats`` = twice the apothem, with a round shaft of
    ``shaft_radius`` (``sections`` segments, a ring vertex at angle 0) from z = head_height
    to head_height + shaft_length (see the module docstring for the triangulation).

    Raises:
        ValueError: a non-positive size, n outside 3 .. 64, a shaft not inside the head,
            fewer than 3 sections.
    """
    _check_ngon(n, across_flats, head_height, shaft_radius, shaft_length)
    N = ngon_sections(n) if sections is None else int(sections)
    if N < 3:
        raise ValueError(f"sections must be >= 3, got {sections}")
    apothem = across_flats / 2.0
    R = apothem / math.cos(math.pi / n)
    H, L, r = float(head_height), float(shaft_length), float(shaft_radius)
    U = 2 * n * N  # angle units per turn: corners at odd multiples of N, ring at multiples of 2n
    corner_u = [((2 * k - 1) * N) % U for k in range(n)]
    ring_u = [2 * n * j for j in range(N)]
    units = sorted(set(corner_u) | set(ring_u))

    def angle(u: int) -> float:
        return 2.0 * math.pi * u / U

    def on_polygon(u: int) -> list[float]:
        if u in corner_u:
            rho = R
        else:
            k = round(u / (2 * N)) % n  # the side whose normal is nearest
            rho = apothem / math.cos(angle(u) - 2.0 * math.pi * k / n)
        return [rho * math.cos(angle(u)), rho * math.sin(angle(u)), H]

    b = _Builder()
    down, up = -_Z, _Z
    low = b.add([[R * math.cos(angle(u)), R * math.sin(angle(u)), 0.0] for u in corner_u])
    centre = b.add([0.0, 0.0, 0.0])[0]
    for k in range(n):
        b.tri(centre, low[k], low[(k + 1) % n], down)
    outer = b.add([on_polygon(u) for u in units])
    index_of = {u: i for i, u in enumerate(units)}
    for k in range(n):
        out = [math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n), 0.0]
        i0, i1 = index_of[corner_u[k]], index_of[corner_u[(k + 1) % n]]
        edge = [outer[i0]]
        i = i0
        while i != i1:
            i = (i + 1) % len(units)
            edge.append(outer[i])
        for q in range(len(edge) - 1):
            b.tri(low[k], edge[q], edge[q + 1], out)
        b.tri(low[k], low[(k + 1) % n], edge[-1], out)
    inner = b.add(
        [[r * math.cos(angle(u)), r * math.sin(angle(u)), H] for u in ring_u]
    )  # ring_u[0] == 0 == units[0]: the two loops start together
    M = len(units)
    uo, ui = [*units, U], [*ring_u, U]
    i = j = 0
    while i < M or j < N:
        if j == N or (i < M and uo[i + 1] <= ui[j + 1]):
            b.tri(outer[i], outer[(i + 1) % M], inner[j % N], up)
            i += 1
        else:
            b.tri(outer[i % M], inner[(j + 1) % N], inner[j], up)
            j += 1
    tip = b.add([[r * math.cos(angle(u)), r * math.sin(angle(u)), H + L] for u in ring_u])
    for j in range(N):
        j1 = (j + 1) % N
        mid = angle(ring_u[j]) + math.pi / N
        out = [math.cos(mid), math.sin(mid), 0.0]
        b.tri(inner[j], inner[j1], tip[j1], out)
        b.tri(inner[j], tip[j1], tip[j], out)
    tip_centre = b.add([0.0, 0.0, H + L])[0]
    for j in range(N):
        b.tri(tip_centre, tip[j], tip[(j + 1) % N], up)
    return b.arrays()


def _ngon_marks(n: int, apothem: float, H: float, r: float) -> list[dict]:
    """Marks on the shoulder and bottom (near side 0's edge, clear of the shaft) and, for an
    even n, on every side (side 0's mark turned by k·2π/n)."""
    a = MARK_INSET
    s = 2.0 * apothem * math.tan(math.pi / n)  # side length
    normals = [
        np.array([math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n)]) for k in range(n)
    ]

    def in_polygon(p: np.ndarray) -> np.ndarray:
        return np.all(np.stack([p[:, :2] @ nk for nk in normals]) <= apothem - MARK_MARGIN, axis=0)

    clear = _outside_circle(r)
    starts = [[apothem - a, y] for y in np.arange(-s / 2, s / 2, 0.0005)]
    shoulder = _fit_mark(
        "shoulder",
        [[x, y, H] for x, y in starts],
        [0, 1, 0],
        [-1, 0, 0],
        lambda p: bool(np.all(in_polygon(p) & clear(p))),
    )
    bottom = _fit_mark(
        "bottom",
        [[x, y, 0.0] for x, y in starts],
        [0, 1, 0],
        [-1, 0, 0],
        lambda p: bool(np.all(in_polygon(p))),
    )
    marks = [shoulder, bottom]
    if n % 2 == 0:
        leg = min(MARK_LEG, s - 2 * a, H - 2 * a)
        if leg < MARK_MIN_LEG:
            raise ValueError(f"no room for a fiducial mark on the {s * 1000:.1f} mm sides")
        side0 = _mark("side0", [apothem, -s / 2 + a, H - a], [0, 1, 0], [0, 0, -1], leg, leg)
        marks.append(side0)
        marks += [_rotated_mark(side0, _rotz(2 * math.pi * k / n), f"side{k}") for k in range(1, n)]
    return marks


# -- part dicts ----------------------------------------------------------------------------------


def _shaft_features(H: float, r: float, L: float) -> list[dict]:
    return [
        {
            "id": "shaft",
            "kind": "round_peg",
            "face": "shaft_side",
            "base_point": _pt([0, 0, H]),
            "axis": [0.0, 0.0, 1.0],
            "radius": _r(r),
            "length": _r(L),
        }
    ]


def _mate(peg: str, block: str, hole: str, angle: float) -> dict:
    return {
        "id": mate_id(peg, block),
        "feature": "shaft",
        "other_part": block,
        "other_feature": hole,
        "angle": _r(angle),
        "description": (
            f"{peg}'s shaft inserted in {block}'s {hole} along its axis, shoulder on "
            f"{block}'s top face, turned {math.degrees(angle):g} degrees from peg x along block x."
        ),
    }


def mate_id(peg: str, block: str) -> str:
    """The id of the mate of a generated peg into its block's hole."""
    return f"{peg}_in_{block}_hole"


def block_part(
    name: str,
    size: Sequence[float],
    hole_radius: float,
    hole_depth: float,
    sections: int = 32,
) -> dict[str, Any]:
    """A block: a box ``size`` = (sx, sy, sz) (m) with one round blind hole of
    ``hole_radius``, ``hole_depth`` deep, in the middle of its top face (``sections`` a
    multiple of 4, 8 .. 256). Part frame: origin at the centre of the bottom face, x along
    sx, z up the hole axis.

    Raises:
        ValueError: the hole does not fit (radius, depth), a bad size, no room for a mark.
    """
    sx, sy, sz = (float(v) for v in size)
    box_with_round_feature((sx, sy, sz), hole_radius, -hole_depth, sections)  # checks the numbers
    hx, hy = sx / 2, sy / 2
    floor = sz - hole_depth
    faces = [
        _plane("bottom", [0, 0, -1], [0, 0, 0]),
        _plane("top", [0, 0, 1], [0, 0, sz]),
        *_box_side_faces(hx, hy, sz),
        _cylinder("hole_wall", [0, 0, floor], hole_radius, hole_depth),
        _plane("hole_floor", [0, 0, 1], [0, 0, floor]),
    ]
    return {
        "format": FORMAT,
        "name": name,
        "description": (
            f"Generated block (iras.geometry.partgen): a {_mm(sx)} x {_mm(sy)} x {_mm(sz)} mm "
            f"box with a round blind hole of radius {_mm(hole_radius)} mm, {_mm(hole_depth)} mm "
            "deep, in the middle of its top face. Part frame: origin at the centre of the bottom "
            "face, x along the first edge, z up along the hole axis. Lengths in metres."
        ),
        "density_kg_m3": DENSITY,
        "shape": {
            "kind": "box_with_round_feature",
            "size": _pt([sx, sy, sz]),
            "feature": {"radius": _r(hole_radius), "height": _r(-hole_depth)},
            "sections": int(sections),
        },
        "faces": faces,
        "fiducials": _box_marks(hx, hy, sz, "top", _outside_circle(hole_radius)),
        "grasp_features": [
            {"id": "x_pair", "kind": "parallel_faces", "faces": ["xpos", "xneg"]},
            {"id": "y_pair", "kind": "parallel_faces", "faces": ["ypos", "yneg"]},
            {"id": "z_pair", "kind": "parallel_faces", "faces": ["top", "bottom"]},
        ],
        "mate_features": [
            {
                "id": "hole",
                "kind": "round_hole",
                "face": "hole_wall",
                "entry_point": _pt([0, 0, sz]),
                "axis": [0.0, 0.0, 1.0],
                "radius": _r(hole_radius),
                "depth": _r(hole_depth),
            }
        ],
        "mates": [],
    }


def box_peg_part(
    name: str,
    head_size: Sequence[float],
    shaft_radius: float,
    shaft_length: float,
    block: str,
    hole: str = "hole",
    angle: float = 0.0,
    sections: int = 32,
) -> dict[str, Any]:
    """A peg with a box head ``head_size`` = (sx, sy, h) (m) and a round shaft of
    ``shaft_radius``, ``shaft_length`` long, on the head's top, mated into ``block``'s
    ``hole`` turned ``angle`` (rad). Part frame: origin at the centre of the head's bottom,
    z along the shaft.

    Raises:
        ValueError: the shaft does not fit the head, a bad size, no room for a mark.
    """
    sx, sy, h = (float(v) for v in head_size)
    box_with_round_feature((sx, sy, h), shaft_radius, shaft_length, sections)
    hx, hy = sx / 2, sy / 2
    faces = [
        _plane("bottom", [0, 0, -1], [0, 0, 0]),
        _plane("shoulder", [0, 0, 1], [0, 0, h]),
        *_box_side_faces(hx, hy, h),
        _cylinder("shaft_side", [0, 0, h], shaft_radius, shaft_length),
        _plane("shaft_tip", [0, 0, 1], [0, 0, h + shaft_length]),
    ]
    return {
        "format": FORMAT,
        "name": name,
        "description": (
            f"Generated peg (iras.geometry.partgen): a {_mm(sx)} x {_mm(sy)} x {_mm(h)} mm box "
            f"head with a round shaft of radius {_mm(shaft_radius)} mm, {_mm(shaft_length)} mm "
            f"long, inserted into {block}'s {hole}. Part frame: origin at the centre of the "
            "head's bottom face, z along the shaft (from the head towards the tip). Lengths in "
            "metres."
        ),
        "density_kg_m3": DENSITY,
        "shape": {
            "kind": "box_with_round_feature",
            "size": _pt([sx, sy, h]),
            "feature": {"radius": _r(shaft_radius), "height": _r(shaft_length)},
            "sections": int(sections),
        },
        "faces": faces,
        "fiducials": _box_marks(hx, hy, h, "shoulder", _outside_circle(shaft_radius)),
        "grasp_features": [
            {"id": "x_pair", "kind": "parallel_faces", "faces": ["xpos", "xneg"]},
            {"id": "y_pair", "kind": "parallel_faces", "faces": ["ypos", "yneg"]},
            {"id": "shaft", "kind": "cylinder", "face": "shaft_side"},
        ],
        "mate_features": _shaft_features(h, shaft_radius, shaft_length),
        "mates": [_mate(name, block, hole, angle)],
    }


def _rect_walls(prefix: str, wx: float, wy: float, z: float, sign: float) -> list[dict]:
    """The four wall faces of a rectangular feature of wx × wy at mid-height ``z``: a peg's
    (``sign`` +1) face away from the axis, a hole's (-1) towards it."""
    return [
        _plane(f"{prefix}_xpos", [sign, 0, 0], [wx / 2, 0, z]),
        _plane(f"{prefix}_xneg", [-sign, 0, 0], [-wx / 2, 0, z]),
        _plane(f"{prefix}_ypos", [0, sign, 0], [0, wy / 2, z]),
        _plane(f"{prefix}_yneg", [0, -sign, 0], [0, -wy / 2, z]),
    ]


def rect_block_part(
    name: str, size: Sequence[float], pocket: Sequence[float], depth: float
) -> dict[str, Any]:
    """A block: a box ``size`` = (sx, sy, sz) (m) with a rectangular blind hole (a pocket)
    ``pocket`` = (wx, wy) (wx along x), ``depth`` deep, in the middle of its top face (shape
    ``box_with_box_feature``). Faces as :func:`block_part`'s with ``pocket_xpos`` ...
    ``pocket_yneg`` (facing the void) and ``pocket_floor``; mate feature ``pocket``
    (``rect_hole``).

    Raises:
        ValueError: the pocket does not fit, a bad size, no room for a mark.
    """
    sx, sy, sz = (float(v) for v in size)
    wx, wy = (float(v) for v in pocket)
    box_with_box_feature((sx, sy, sz), (wx, wy), -depth)  # checks the numbers
    hx, hy = sx / 2, sy / 2
    floor = sz - depth
    walls = _rect_walls("pocket", wx, wy, sz - depth / 2, -1.0)
    faces = [
        _plane("bottom", [0, 0, -1], [0, 0, 0]),
        _plane("top", [0, 0, 1], [0, 0, sz]),
        *_box_side_faces(hx, hy, sz),
        *walls,
        _plane("pocket_floor", [0, 0, 1], [0, 0, floor]),
    ]
    return {
        "format": FORMAT,
        "name": name,
        "description": (
            f"Generated block (iras.geometry.partgen): a {_mm(sx)} x {_mm(sy)} x {_mm(sz)} mm "
            f"box with a rectangular blind hole of {_mm(wx)} x {_mm(wy)} mm, {_mm(depth)} mm "
            "deep, in the middle of its top face. Part frame: origin at the centre of the bottom "
            "face, x along the first edge and the hole's first side, z up along the hole axis. "
            "Lengths in metres."
        ),
        "density_kg_m3": DENSITY,
        "shape": {
            "kind": "box_with_box_feature",
            "size": _pt([sx, sy, sz]),
            "feature": {"size": _pt([wx, wy]), "height": _r(-depth)},
        },
        "faces": faces,
        "fiducials": _box_marks(hx, hy, sz, "top", _outside_rect(wx, wy)),
        "grasp_features": [
            {"id": "x_pair", "kind": "parallel_faces", "faces": ["xpos", "xneg"]},
            {"id": "y_pair", "kind": "parallel_faces", "faces": ["ypos", "yneg"]},
            {"id": "z_pair", "kind": "parallel_faces", "faces": ["top", "bottom"]},
        ],
        "mate_features": [
            {
                "id": "pocket",
                "kind": "rect_hole",
                "faces": [w["id"] for w in walls],
                "entry_point": _pt([0, 0, sz]),
                "axis": [0.0, 0.0, 1.0],
                "x_axis": [1.0, 0.0, 0.0],
                "size": _pt([wx, wy]),
                "depth": _r(depth),
            }
        ],
        "mates": [],
    }


def rect_peg_part(
    name: str,
    head_size: Sequence[float],
    shaft: Sequence[float],
    shaft_length: float,
    block: str,
    hole: str = "pocket",
    angle: float = 0.0,
) -> dict[str, Any]:
    """A peg with a box head ``head_size`` = (sx, sy, h) (m) and a rectangular shaft
    ``shaft`` = (wx, wy) (wx along x), ``shaft_length`` long, on the head's top (shape
    ``box_with_box_feature``), mated into ``block``'s rectangular ``hole`` turned ``angle``
    (rad; the shaft's x side along the hole's x at 0). Faces as :func:`box_peg_part`'s with
    ``shaft_xpos`` ... ``shaft_yneg`` instead of ``shaft_side``; grasp features ``x_pair``,
    ``y_pair`` (the head) and ``shaft_x_pair``, ``shaft_y_pair`` (the shaft's walls); mate
    feature ``shaft`` (``rect_peg``).

    Raises:
        ValueError: the shaft does not fit the head, a bad size, no room for a mark.
    """
    sx, sy, h = (float(v) for v in head_size)
    wx, wy = (float(v) for v in shaft)
    L = float(shaft_length)
    box_with_box_feature((sx, sy, h), (wx, wy), L)
    hx, hy = sx / 2, sy / 2
    walls = _rect_walls("shaft", wx, wy, h + L / 2, 1.0)
    faces = [
        _plane("bottom", [0, 0, -1], [0, 0, 0]),
        _plane("shoulder", [0, 0, 1], [0, 0, h]),
        *_box_side_faces(hx, hy, h),
        *walls,
        _plane("shaft_tip", [0, 0, 1], [0, 0, h + L]),
    ]
    return {
        "format": FORMAT,
        "name": name,
        "description": (
            f"Generated peg (iras.geometry.partgen): a {_mm(sx)} x {_mm(sy)} x {_mm(h)} mm box "
            f"head with a rectangular shaft of {_mm(wx)} x {_mm(wy)} mm, {_mm(L)} mm long, "
            f"inserted into {block}'s {hole}. Part frame: origin at the centre of the head's "
            "bottom face, x along the first edge and the shaft's first side, z along the shaft "
            "(from the head towards the tip). Lengths in metres."
        ),
        "density_kg_m3": DENSITY,
        "shape": {
            "kind": "box_with_box_feature",
            "size": _pt([sx, sy, h]),
            "feature": {"size": _pt([wx, wy]), "height": _r(L)},
        },
        "faces": faces,
        "fiducials": _box_marks(hx, hy, h, "shoulder", _outside_rect(wx, wy)),
        "grasp_features": [
            {"id": "x_pair", "kind": "parallel_faces", "faces": ["xpos", "xneg"]},
            {"id": "y_pair", "kind": "parallel_faces", "faces": ["ypos", "yneg"]},
            {"id": "shaft_x_pair", "kind": "parallel_faces", "faces": ["shaft_xpos", "shaft_xneg"]},
            {"id": "shaft_y_pair", "kind": "parallel_faces", "faces": ["shaft_ypos", "shaft_yneg"]},
        ],
        "mate_features": [
            {
                "id": "shaft",
                "kind": "rect_peg",
                "faces": [w["id"] for w in walls],
                "base_point": _pt([0, 0, h]),
                "axis": [0.0, 0.0, 1.0],
                "x_axis": [1.0, 0.0, 0.0],
                "size": _pt([wx, wy]),
                "length": _r(L),
            }
        ],
        "mates": [_mate(name, block, hole, angle)],
    }


def ngon_peg_part(
    name: str,
    n: int,
    across_flats: float,
    head_height: float,
    shaft_radius: float,
    shaft_length: float,
    block: str,
    hole: str = "hole",
    angle: float = 0.0,
    sections: int | None = None,
) -> dict[str, Any]:
    """A peg whose head is a right regular ``n``-gon prism ``across_flats`` wide (twice the
    apothem) and ``head_height`` tall, with a round shaft (``sections``: by default
    :func:`ngon_sections`), mated into ``block``'s ``hole`` turned ``angle`` (rad); the mesh
    is :func:`ngon_peg_mesh`, inline. Grasp features: see the module docstring (odd n: the
    shaft and the head's height only).

    Raises:
        ValueError: bad numbers (see :func:`ngon_peg_mesh`), no room for a mark.
    """
    N = ngon_sections(n) if sections is None else int(sections)
    v, f = ngon_peg_mesh(n, across_flats, head_height, shaft_radius, shaft_length, N)
    apothem, H, L = across_flats / 2.0, float(head_height), float(shaft_length)
    faces = [_plane("bottom", [0, 0, -1], [0, 0, 0]), _plane("shoulder", [0, 0, 1], [0, 0, H])]
    for k in range(n):
        c, s = math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n)
        faces.append(_plane(f"side{k}", [c, s, 0], [apothem * c, apothem * s, H / 2]))
    faces += [
        _cylinder("shaft_side", [0, 0, H], shaft_radius, L),
        _plane("shaft_tip", [0, 0, 1], [0, 0, H + L]),
    ]
    if n % 2 == 0:
        grasp = [
            {"id": f"pair{k}", "kind": "parallel_faces", "faces": [f"side{k}", f"side{k + n // 2}"]}
            for k in range(n // 2)
        ]
    else:  # no parallel sides: across the head's height, or the shaft
        grasp = [{"id": "z_pair", "kind": "parallel_faces", "faces": ["shoulder", "bottom"]}]
    grasp.append({"id": "shaft", "kind": "cylinder", "face": "shaft_side"})
    return {
        "format": FORMAT,
        "name": name,
        "description": (
            f"Generated peg (iras.geometry.partgen): a regular {n}-gon prism head "
            f"{_mm(across_flats)} mm across flats and {_mm(H)} mm tall with a round shaft of "
            f"radius {_mm(shaft_radius)} mm ({N} sections), {_mm(L)} mm long, inserted into "
            f"{block}'s {hole}. Part frame: origin at the centre of the head's bottom face, z "
            "along the shaft (from the head towards the tip), side0's normal along +x. Lengths "
            "in metres."
        ),
        "density_kg_m3": DENSITY,
        "shape": {
            "kind": "mesh",
            "vertices": [_pt(p) for p in v],
            "faces": [[int(i) for i in t] for t in f],
        },
        "faces": faces,
        "fiducials": _ngon_marks(n, apothem, H, shaft_radius),
        "grasp_features": grasp,
        "mate_features": _shaft_features(H, shaft_radius, L),
        "mates": [_mate(name, block, hole, angle)],
    }


# -- meshes, mesh files, writing ---------------------------------------------------------------


def shape_mesh(part: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a part dict's ``shape`` (``box_with_round_feature``,
    ``box_with_box_feature`` or ``mesh``; part frame, m).

    Raises:
        ValueError: another shape kind.
    """
    s = part["shape"]
    if s["kind"] == "box_with_round_feature":
        f = s["feature"]
        return box_with_round_feature(s["size"], f["radius"], f["height"], s.get("sections", 32))
    if s["kind"] == "box_with_box_feature":
        f = s["feature"]
        return box_with_box_feature(s["size"], f["size"], f["height"], f.get("center", (0, 0)))
    if s["kind"] == "mesh":
        return np.asarray(s["vertices"], dtype=float), np.asarray(s["faces"], dtype=np.int64)
    raise ValueError(f"shape kind {s['kind']!r} has no mesh here")


def stl_bytes(vertices: np.ndarray, triangles: np.ndarray, scale: float = 0.001) -> bytes:
    """A binary STL of the mesh, its coordinates divided by ``scale`` (mm for 0.001)."""
    mesh = trimesh.Trimesh(np.asarray(vertices) / scale, triangles, process=False)
    buf = io.BytesIO()
    mesh.export(buf, file_type="stl")
    return buf.getvalue()


def with_mesh_file(
    part: dict[str, Any], file_name: str | None = None, scale: float = 0.001
) -> tuple[dict[str, Any], bytes]:
    """``part`` with its shape moved into a mesh file: ``(dict, stl)``, the dict's shape
    ``{"kind": "mesh_file", "path": file_name, "scale": scale}`` (default file name
    ``<name>.stl``), ``stl`` the file's bytes (binary STL, in millimetres for the default
    scale), to be written beside the part file (:func:`write_part`)."""
    v, f = shape_mesh(part)
    name = file_name or f"{part['name']}.stl"
    out = dict(part)
    out["shape"] = {"kind": "mesh_file", "path": name, "scale": scale}
    out["description"] = part["description"] + f" Mesh in {name} (binary STL, scale {scale:g})."
    return out, stl_bytes(v, f, scale)


def write_part(folder: str | Path, part: dict[str, Any], mesh: bytes | None = None) -> Path:
    """Write ``part`` as ``<folder>/<name>.json`` (and, for a mesh-file part, ``mesh`` as the
    file its shape names, beside it); return the part file."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if part["shape"]["kind"] == "mesh_file":
        if mesh is None:
            raise ValueError(f"part {part['name']}: a mesh_file shape needs the mesh's bytes")
        write_atomic(folder / part["shape"]["path"], mesh)
    path = folder / f"{part['name']}.json"
    write_atomic(path, json.dumps(part, indent=1) + "\n")
    return path


# -- pairs ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PairSpec:
    """A generated block/peg pair (lengths in m).

    Attributes:
        name: the pair's name (a lower-case identifier): parts ``<name>_block``,
            ``<name>_peg``.
        head_sides: 0 for a box head (``head_size`` = (sx, sy)), else n (3 .. 8) for a
            regular n-gon head (``head_size`` = (across flats,)).
        head_size: see ``head_sides``.
        head_height: the head's height.
        shaft_radius: R_p of a round shaft; the hole's radius is R_p + ``clearance``
            (unused for a rect shaft).
        shaft_length: the shaft's length; the hole is ``hole_extra_depth`` deeper.
        block_size: (sx, sy, sz) of the block.
        mesh_file: write both parts as mesh-file parts (binary STL in mm).
        mate_angle: the mate's turn of the peg about the hole axis (rad).
        clearance: R_h - R_p, or the rect hole's clearance on each side.
        hole_extra_depth: hole depth - shaft length.
        rect_shaft: (wx, wy) of a rectangular shaft (a box head only): the hole is then a
            rectangular pocket around the shaft's extents turned by ``mate_angle`` (wx + 2·
            clearance by wy + 2·clearance at angle 0), along the block's x and y; None: round.
    """

    name: str
    head_sides: int
    head_size: tuple[float, ...]
    head_height: float
    shaft_radius: float
    shaft_length: float
    block_size: tuple[float, float, float]
    mesh_file: bool = False
    mate_angle: float = 0.0
    clearance: float = CLEARANCE
    hole_extra_depth: float = HOLE_EXTRA_DEPTH
    rect_shaft: tuple[float, float] | None = None

    @property
    def block(self) -> str:
        return f"{self.name}_block"

    @property
    def peg(self) -> str:
        return f"{self.name}_peg"

    @property
    def mate(self) -> str:
        return mate_id(self.peg, self.block)

    def params(self) -> dict[str, Any]:
        """The numbers as plain JSON values (mm for lengths)."""
        d = asdict(self)
        out: dict[str, Any] = {"head": "box" if self.head_sides == 0 else f"{self.head_sides}-gon"}
        out["shaft"] = "round" if self.rect_shaft is None else "rect"
        for k, v in d.items():
            if k in ("name", "head_sides", "mesh_file") or v is None:
                continue
            if k == "shaft_radius" and self.rect_shaft is not None:
                continue
            if k == "mate_angle":
                out["mate_angle_deg"] = round(math.degrees(v), 6)
            elif isinstance(v, (tuple, list)):
                out[f"{k}_mm"] = [round(x * 1000, 6) for x in v]
            else:
                out[f"{k}_mm"] = round(v * 1000, 6)
        out["mesh_file"] = self.mesh_file
        return out


def pair_parts(spec: PairSpec) -> list[tuple[dict[str, Any], bytes | None]]:
    """The block's and the peg's part dicts of ``spec``, each with its STL bytes (mesh-file
    pairs) or None: ``[(block, stl), (peg, stl)]``.

    Raises:
        ValueError: numbers that make no part (see the part functions).
    """
    depth = spec.shaft_length + spec.hole_extra_depth
    if spec.rect_shaft is not None:
        if spec.head_sides != 0:
            raise ValueError(f"pair {spec.name}: a rect shaft needs a box head (head_sides 0)")
        wx, wy = spec.rect_shaft
        c, s = abs(math.cos(spec.mate_angle)), abs(math.sin(spec.mate_angle))
        c2 = 2 * spec.clearance  # the pocket around the shaft's extents turned by the angle
        pocket = (c * wx + s * wy + c2, s * wx + c * wy + c2)
        block = rect_block_part(spec.block, spec.block_size, pocket, depth)
        sx, sy = spec.head_size
        peg = rect_peg_part(
            spec.peg,
            (sx, sy, spec.head_height),
            (wx, wy),
            spec.shaft_length,
            spec.block,
            angle=spec.mate_angle,
        )
    elif spec.head_sides == 0:
        block = block_part(spec.block, spec.block_size, spec.shaft_radius + spec.clearance, depth)
        sx, sy = spec.head_size
        peg = box_peg_part(
            spec.peg,
            (sx, sy, spec.head_height),
            spec.shaft_radius,
            spec.shaft_length,
            spec.block,
            angle=spec.mate_angle,
        )
    else:
        block = block_part(spec.block, spec.block_size, spec.shaft_radius + spec.clearance, depth)
        (across,) = spec.head_size
        peg = ngon_peg_part(
            spec.peg,
            spec.head_sides,
            across,
            spec.head_height,
            spec.shaft_radius,
            spec.shaft_length,
            spec.block,
            angle=spec.mate_angle,
        )
    out: list[tuple[dict[str, Any], bytes | None]] = []
    for part in (block, peg):
        if spec.mesh_file:
            out.append(with_mesh_file(part))
        else:
            out.append((part, None))
    return out


def _square(size: Sequence[float]) -> bool:
    return math.isclose(float(size[0]), float(size[1]), rel_tol=0.0, abs_tol=1e-12)


def block_rotations(
    size: Sequence[float], sections: int = 32, rect: Sequence[float] | None = None
) -> int:
    """The order of a generated block's (or box-head peg's) group of proper rotations, all
    about z: 4 with a square top and a round feature of ``sections`` a multiple of 4 (or a
    square ``rect`` section), else 2."""
    if rect is not None:
        return 4 if _square(size) and _square(rect) else 2
    return 4 if _square(size) and sections % 4 == 0 else 2


def peg_rotations(
    head_sides: int,
    head_size: Sequence[float],
    sections: int | None = None,
    rect: Sequence[float] | None = None,
) -> int:
    """The order of a generated peg's group of proper rotations, all about z: that of its box
    head (``head_sides`` 0, :func:`block_rotations`, 32 sections or the ``rect`` shaft) or
    gcd(n, sections) for an n-gon head (``sections`` by default :func:`ngon_sections`)."""
    if head_sides == 0:
        return block_rotations(head_size, 32 if sections is None else sections, rect)
    n = int(head_sides)
    return math.gcd(n, ngon_sections(n) if sections is None else int(sections))


def fits_clamp(
    block_size: Sequence[float],
    gripper_opening: float = 0.1,
    clamp_opening: float = 0.08,
    pregrasp_clearance: float = 0.005,
    placement_offset: float = 0.004,
) -> bool:
    """Whether a block can be put into the clamp with ``bottom`` on the base and ``yneg`` on
    the fixed jaw: the jaws (pre-grasp: width + 2 × ``pregrasp_clearance``) close across its
    length sx within ``gripper_opening``, and its width sy set down ``placement_offset`` off
    the fixed jaw fits the clamp's ``clamp_opening`` (the defaults are the shipped cell's:
    ``FINGER_PREGRASP_CLEARANCE``, ``FIXTURE_PLACEMENT_OFFSET``)."""
    sx, sy = float(block_size[0]), float(block_size[1])
    return (
        sx + 2 * pregrasp_clearance <= gripper_opening + 1e-12
        and sy + placement_offset <= clamp_opening + 1e-12
    )


def mate_goal(peg: str, block: str, clamp: bool, rect: bool = False) -> str:
    """The goal text of the pair's mate: the peg held and its shaft in the block's hole (a
    ``rect`` pair's shaft in its pocket), the block fixtured in the clamp (``bottom-base,
    yneg-fixed_jaw``, the paper's goal) when ``clamp``, else standing on its bottom in the
    regrasp area (``peg_in_block_table``)."""
    faces = "shaft_xpos-pocket_xpos" if rect else "shaft_side-hole_wall"
    common = (
        f"mate_faces([{faces}, shoulder-top]), "
        f"mate_transform({mate_id(peg, block)}), mate_vector([0, 0, -1])"
    )
    if clamp:
        return (
            f"[assembled({peg}_in_{block}, gripper_held_object({peg}), "
            f"fixtured_object({block}), {common}, fixture(clamp), "
            "contact_face_pairs([bottom-base, yneg-fixed_jaw]))]"
        )
    return (
        f"[assembled({peg}_on_{block}, gripper_held_object({peg}), "
        f"placed_object({block}, regrasp_area, {block}_bottom), {common})]"
    )


def scenario_file(
    name: str, peg: str, block: str, clamp: bool, noise=(0.0005, 0.005), rect: bool = False
) -> dict[str, Any]:
    """An ``iras-scenario/2`` dict throwing ``block`` and ``peg`` (each its own instance)
    with the goal :func:`mate_goal` and the shipped scenarios' sensor noise."""
    where = "fixtured in the clamp" if clamp else "standing on its bottom in the regrasp area"
    return {
        "format": "iras-scenario/2",
        "name": name,
        "description": f"Generated pair: {peg} into {block}'s hole, {block} {where}.",
        "goal": mate_goal(peg, block, clamp, rect),
        "parts": {block: block, peg: peg},
        "regrasp_area": "regrasp_area",
        "sensor_noise": {"xy_m": noise[0], "theta_rad": noise[1]},
    }


def write_pair(folder: str | Path, spec: PairSpec, clamp: bool | None = None) -> dict[str, Path]:
    """Write the pair's part files (and STLs) into ``<folder>/parts`` and its scenario
    ``<folder>/scenarios/<name>.json`` (the clamp goal when the block :func:`fits_clamp`,
    unless ``clamp`` says otherwise); return ``{"block", "peg", "scenario"}`` paths."""
    folder = Path(folder)
    (block, bstl), (peg, pstl) = pair_parts(spec)
    out = {
        "block": write_part(folder / "parts", block, bstl),
        "peg": write_part(folder / "parts", peg, pstl),
    }
    use_clamp = fits_clamp(spec.block_size) if clamp is None else clamp
    sc = folder / "scenarios" / f"{spec.name}.json"
    text = scenario_file(
        spec.name, spec.peg, spec.block, use_clamp, rect=spec.rect_shaft is not None
    )
    write_atomic(sc, json.dumps(text, indent=1) + "\n")
    out["scenario"] = sc
    return out


__all__ = [
    "CLEARANCE",
    "HOLE_EXTRA_DEPTH",
    "PairSpec",
    "block_part",
    "block_rotations",
    "box_peg_part",
    "fits_clamp",
    "mate_goal",
    "mate_id",
    "ngon_peg_mesh",
    "ngon_peg_part",
    "ngon_sections",
    "pair_parts",
    "peg_rotations",
    "rect_block_part",
    "rect_peg_part",
    "scenario_file",
    "shape_mesh",
    "stl_bytes",
    "with_mesh_file",
    "write_pair",
    "write_part",
]
