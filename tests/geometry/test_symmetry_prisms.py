"""Symmetry groups of prisms with any number of sides and of bodies of revolution (a round
shaft approximated by N sections is N-fold), and the stable pose classes they merge.

The test parts are written as ``iras-part/1`` mesh files in a temporary folder and loaded
with :func:`load_part`, like any part a user describes. The shipped parts keep the pose
class names and symmetry sets they had before the symmetry search was made complete (the
trained vision exemplars and the cached G* depend on them).
"""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from iras.geometry import (
    canonicalize,
    load_part,
    part_symmetries,
    placement_transform,
    stable_pose_classes,
)
from iras.geometry.stable_poses import placement_yaws, yaw_symmetry_order
from iras.geometry.symmetry import corner_vertices, symmetry_rotations
from iras.geometry.tolerances import SYMMETRY_TOL
from iras.geometry.transforms import rot_axis, rotz

# -- test meshes ---------------------------------------------------------------------------


def _polygon(n: int, radius: float, z: float, phase: float = 0.0) -> np.ndarray:
    a = phase + 2.0 * math.pi * np.arange(n) / n
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)])


class _Mesh:
    """Vertices and outward-wound triangles, with the named faces of the part file."""

    def __init__(self) -> None:
        self.vertices: list[list[float]] = []
        self.triangles: list[list[int]] = []
        self.faces: list[dict] = []

    def add(self, pts) -> list[int]:
        start = len(self.vertices)
        self.vertices.extend(np.asarray(pts, dtype=float).reshape(-1, 3).tolist())
        return list(range(start, start + len(np.asarray(pts).reshape(-1, 3))))

    def tri(self, a: int, b: int, c: int, outward) -> None:
        v = np.asarray(self.vertices)
        if np.dot(np.cross(v[b] - v[a], v[c] - v[a]), outward) < 0:
            b, c = c, b
        self.triangles.append([a, b, c])

    def plane(self, fid: str, normal, point) -> None:
        n = np.asarray(normal, dtype=float)
        self.faces.append(
            {
                "id": fid,
                "kind": "plane",
                "normal": (n / np.linalg.norm(n)).tolist(),
                "point": list(map(float, point)),
            }
        )


def _cap(m: _Mesh, ring: list[int], z: float, up: bool, fid: str) -> None:
    """A flat polygonal cap over ``ring`` (fan from a centre vertex)."""
    centre = m.add([0.0, 0.0, z])[0]
    out = [0.0, 0.0, 1.0 if up else -1.0]
    for i in range(len(ring)):
        m.tri(centre, ring[i], ring[(i + 1) % len(ring)], out)
    m.plane(fid, out, [0.0, 0.0, z])


def prism_part(tmp_path, n: int, radius: float, height: float, name: str | None = None):
    """A right regular ``n``-gon prism (circumradius, height in m), axis z, z ∈ [0, height]:
    faces ``bottom``, ``top``, ``side0`` … (the side whose outward normal is at angle
    (i + ½)·2π/n)."""
    m = _Mesh()
    low = m.add(_polygon(n, radius, 0.0))
    high = m.add(_polygon(n, radius, height))
    _cap(m, low, 0.0, False, "bottom")
    _cap(m, high, height, True, "top")
    for i in range(n):
        j = (i + 1) % n
        a = (i + 0.5) * 2.0 * math.pi / n
        out = [math.cos(a), math.sin(a), 0.0]
        m.tri(low[i], low[j], high[j], out)
        m.tri(low[i], high[j], high[i], out)
        m.plane(f"side{i}", out, m.vertices[low[i]])
    return _write(tmp_path, name or f"prism{n}", m)


def hex_peg_part(tmp_path, n: int, sections: int, name: str | None = None):
    """A peg with an ``n``-gon prism head (circumradius 20 mm, 30 mm tall, z ∈ [0, 0.03])
    and a round shaft of ``sections`` sides (radius 8 mm, 40 mm long) on its top face.

    The head's top face is an annulus between the polygon and the shaft's ring; the polygon
    edges carry extra points at the ring's angles (not corners of the solid), and the
    annulus is zipped between the two by angle."""
    R, H, r, L = 0.020, 0.030, 0.008, 0.040
    m = _Mesh()
    low = m.add(_polygon(n, R, 0.0))
    _cap(m, low, 0.0, False, "bottom")
    # outer boundary of the top annulus: the corners and the polygon points at ring angles
    corner_k = [k * sections for k in range(n)]  # angles in units of 2π / (n · sections)
    ring_k = [j * n for j in range(sections)]
    units = sorted(set(corner_k) | set(ring_k))
    full = n * sections
    apothem = R * math.cos(math.pi / n)
    outer_pts = []
    for u in units:
        a = 2.0 * math.pi * u / full
        mid = (u // sections + 0.5) * 2.0 * math.pi / n  # normal angle of the edge at a
        rho = apothem / math.cos(a - mid)
        outer_pts.append([rho * math.cos(a), rho * math.sin(a), H])
    outer = m.add(outer_pts)
    for i in range(n):
        a = (i + 0.5) * 2.0 * math.pi / n
        out = [math.cos(a), math.sin(a), 0.0]
        lo, hi = i * sections, (i + 1) * sections
        top_edge = [outer[k] for k, u in enumerate(units) if lo <= u <= hi]
        if i == n - 1:
            top_edge.append(outer[0])
        b0, b1 = low[i], low[(i + 1) % n]
        for k in range(len(top_edge) - 1):
            m.tri(b0, top_edge[k], top_edge[k + 1], out)
        m.tri(b0, b1, top_edge[-1], out)
        m.plane(f"side{i}", out, m.vertices[b0])
    inner = m.add(_polygon(sections, r, H))
    up = [0.0, 0.0, 1.0]
    uo = [*units, full]
    ui = [*ring_k, full]
    i = j = 0
    while i < len(units) or j < sections:
        if j == sections or (i < len(units) and uo[i + 1] <= ui[j + 1]):
            m.tri(outer[i], outer[(i + 1) % len(units)], inner[j % sections], up)
            i += 1
        else:
            m.tri(outer[i % len(units)], inner[(j + 1) % sections], inner[j], up)
            j += 1
    m.plane("top", up, [0.0, 0.0, H])
    tip = m.add(_polygon(sections, r, H + L))
    for i in range(sections):
        j = (i + 1) % sections
        mid = (i + 0.5) * 2.0 * math.pi / sections
        out = [math.cos(mid), math.sin(mid), 0.0]
        m.tri(inner[i], inner[j], tip[j], out)
        m.tri(inner[i], tip[j], tip[i], out)
    m.faces.append(
        {
            "id": "shaft",
            "kind": "cylinder",
            "axis_point": [0.0, 0.0, H],
            "axis": [0.0, 0.0, 1.0],
            "radius": r,
            "length": L,
        }
    )
    _cap(m, tip, H + L, True, "shaft_tip")
    return _write(tmp_path, name or f"hexpeg{n}_{sections}", m)


def cylinder_part(tmp_path, sections: int, radius: float = 0.01, height: float = 0.05):
    """A round cylinder approximated by ``sections`` sides (a body of revolution)."""
    m = _Mesh()
    low = m.add(_polygon(sections, radius, 0.0))
    high = m.add(_polygon(sections, radius, height))
    _cap(m, low, 0.0, False, "bottom")
    _cap(m, high, height, True, "top")
    for i in range(sections):
        j = (i + 1) % sections
        mid = (i + 0.5) * 2.0 * math.pi / sections
        out = [math.cos(mid), math.sin(mid), 0.0]
        m.tri(low[i], low[j], high[j], out)
        m.tri(low[i], high[j], high[i], out)
    m.faces.append(
        {
            "id": "mantle",
            "kind": "cylinder",
            "axis_point": [0.0, 0.0, 0.0],
            "axis": [0.0, 0.0, 1.0],
            "radius": radius,
            "length": height,
        }
    )
    return _write(tmp_path, f"cylinder{sections}", m)


def _write(tmp_path, name: str, m: _Mesh):
    data = {
        "format": "iras-part/1",
        "name": name,
        "description": "test part",
        "shape": {"kind": "mesh", "vertices": m.vertices, "faces": m.triangles},
        "faces": m.faces,
        "fiducials": [],
        "grasp_features": [],
        "mate_features": [],
    }
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(data))
    return load_part(path)


def _group_ok(part_or_mesh, syms, center=None) -> None:
    """Each symmetry is a proper rotation mapping every corner onto a corner, the set has
    no duplicates, starts with the identity and is closed under composition."""
    mesh = getattr(part_or_mesh, "mesh", part_or_mesh)
    c = np.asarray(mesh.center_mass if center is None else center)
    rel = np.asarray(mesh.vertices) - c
    assert np.array_equal(syms[0], np.eye(3))
    G = np.asarray(syms)
    for S in G:
        assert np.allclose(S @ S.T, np.eye(3), atol=1e-12) and np.linalg.det(S) > 0
    diff = np.abs(G[:, None] - G[None]).max(axis=(2, 3))
    assert np.all(diff[~np.eye(len(G), dtype=bool)] > 1e-6)
    P = np.einsum("aij,bjk->abik", G, G).reshape(-1, 3, 3)
    assert np.all(np.abs(P[:, None] - G[None]).max(axis=(2, 3)).min(axis=1) < 1e-9)
    corners = rel[corner_vertices(mesh)]
    tree = cKDTree(corners)
    for S in G:
        assert np.all(tree.query(corners @ S.T)[0] <= SYMMETRY_TOL)


def _contains(syms, R) -> bool:
    return any(np.allclose(S, R, atol=1e-9) for S in syms)


# -- prisms ----------------------------------------------------------------------------


@pytest.mark.parametrize("n", range(3, 9))
def test_prism_group_is_dihedral(tmp_path, n):
    part = prism_part(tmp_path, n, 0.02, 0.03)
    syms = part_symmetries(part)
    assert len(syms) == 2 * n  # n turns about the axis, n half-turns about side axes
    _group_ok(part, syms)
    for k in range(n):
        assert _contains(syms, rotz(2 * math.pi * k / n))
        # half-turns about the in-plane axes through corners and through side midpoints
        a = math.pi * k / n
        assert _contains(syms, rot_axis([math.cos(a), math.sin(a), 0.0], math.pi))


def test_cube_and_square_prism(tmp_path):
    side = 0.02
    cube = prism_part(tmp_path, 4, side / math.sqrt(2), side, "cube")
    assert len(part_symmetries(cube)) == 24
    _group_ok(cube, part_symmetries(cube))
    (only,) = stable_pose_classes(cube)
    assert only.faces == ("bottom", "side0", "side1", "side2", "side3", "top")
    assert only.probability == pytest.approx(1.0)
    square = prism_part(tmp_path, 4, side / math.sqrt(2), 1.5 * side, "square")
    assert len(part_symmetries(square)) == 8


@pytest.mark.parametrize("n", range(3, 9))
def test_prism_side_faces_are_one_pose_class(tmp_path, n):
    part = prism_part(tmp_path, n, 0.02, 0.03)
    classes = {c.name: c for c in stable_pose_classes(part)}
    assert sorted(classes) == sorted([f"{part.name}_side0", f"{part.name}_bottom"])
    side, cap = classes[f"{part.name}_side0"], classes[f"{part.name}_bottom"]
    assert side.faces == tuple(sorted(f"side{i}" for i in range(n)))
    assert cap.faces == ("bottom", "top")
    assert side.probability + cap.probability == pytest.approx(1.0, abs=1e-9)
    assert yaw_symmetry_order(part, cap) == n
    assert yaw_symmetry_order(part, side) == 2
    assert len(placement_yaws(part, side)) == 6  # 0°…150°


def test_hexagonal_prism_resting_on_any_side_is_one_class(tmp_path):
    part = prism_part(tmp_path, 6, 0.02, 0.03)
    side = next(c for c in stable_pose_classes(part) if c.name.endswith("_side0"))
    rng = np.random.default_rng(11)
    for i in range(6):
        # rest on side i: turn the canonical pose about the axis by −i·60° first
        R = placement_transform(side, rng.uniform(0, 2 * math.pi))[:3, :3] @ rotz(
            -2 * math.pi * i / 6
        )
        T = np.eye(4)
        T[:3, :3] = R
        cls, _, Tc = canonicalize(part, T)
        assert cls.name == side.name
        assert np.allclose(Tc[:3, :3] @ side.normal, [0, 0, -1], atol=1e-9)


def test_symmetry_of_a_turned_and_moved_prism():
    R = Rotation.random(random_state=3).as_matrix()
    mesh = trimesh.creation.cylinder(radius=0.02, height=0.03, sections=6)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [0.3, -0.2, 0.1]
    mesh.apply_transform(T)
    syms = symmetry_rotations(mesh)
    assert len(syms) == 12
    _group_ok(mesh, syms)
    assert _contains(syms, R @ rotz(math.pi / 3) @ R.T)


def test_an_asymmetric_mesh_has_only_the_identity():
    rng = np.random.default_rng(5)
    blob = trimesh.convex.convex_hull(rng.normal(size=(60, 3)))
    syms = symmetry_rotations(blob)
    assert len(syms) == 1 and np.array_equal(syms[0], np.eye(3))


# -- pegs with a polygonal head and a round shaft ------------------------------------------


@pytest.mark.parametrize("n", range(3, 9))
def test_polygon_head_peg(tmp_path, n):
    sections = n * math.ceil(24 / n)  # a multiple of n: the shaft keeps the n-fold turns
    part = hex_peg_part(tmp_path, n, sections)
    syms = part_symmetries(part)
    assert len(syms) == n  # turns about the axis only: the shaft is on one end
    _group_ok(part, syms)
    for k in range(n):
        assert _contains(syms, rotz(2 * math.pi * k / n))
    classes = {c.name: c for c in stable_pose_classes(part)}
    sides = [c for c in classes.values() if c.face.startswith("side")]
    assert len(sides) == 1
    assert sides[0].faces == tuple(sorted(f"side{i}" for i in range(n)))
    assert classes[f"{part.name}_bottom"].faces == ("bottom",)
    assert yaw_symmetry_order(part, classes[f"{part.name}_bottom"]) == n
    assert yaw_symmetry_order(part, sides[0]) == 1
    assert sum(c.probability for c in classes.values()) == pytest.approx(1.0, abs=1e-9)


def test_the_shaft_sections_decide_the_turns(tmp_path):
    # the turns of the head that also turn the shaft's polygon onto itself: gcd(n, sections)
    for n, sections, order in ((6, 48, 6), (6, 30, 6), (6, 32, 2), (6, 20, 2), (5, 32, 1)):
        part = hex_peg_part(tmp_path, n, sections)
        syms = part_symmetries(part)
        assert len(syms) == order == math.gcd(n, sections), (n, sections)
        _group_ok(part, syms)
    # a 6-gon head on the 32-section shaft of the shipped peg: opposite sides alike only
    part = hex_peg_part(tmp_path, 6, 32)
    sides = [c for c in stable_pose_classes(part) if c.face.startswith("side")]
    assert sorted(c.faces for c in sides) == [
        ("side0", "side3"),
        ("side1", "side4"),
        ("side2", "side5"),
    ]


# -- bodies of revolution ----------------------------------------------------------------


@pytest.mark.parametrize("sections", [32, 64])
def test_cylinder_of_n_sections_is_n_fold(tmp_path, sections):
    part = cylinder_part(tmp_path, sections)
    start = time.perf_counter()
    syms = symmetry_rotations(part.mesh.copy(), part.center_mass)
    elapsed = time.perf_counter() - start
    assert elapsed < 2.0  # about 10 ms (32) and 25 ms (64) on one free core
    assert len(syms) == 2 * sections
    _group_ok(part, syms)
    for k in range(sections):
        assert _contains(syms, rotz(2 * math.pi * k / sections))
    classes = stable_pose_classes(part)
    caps = [c for c in classes if c.face == "bottom"]
    assert len(caps) == 1 and caps[0].faces == ("bottom", "top")
    assert len(classes) == 2  # standing on a cap, or lying on the mantle (one class)
    assert yaw_symmetry_order(part, caps[0]) == sections
    assert len(placement_yaws(part, caps[0])) == 1


# -- the shipped parts keep their classes and symmetries -----------------------------------

_HALF_TURN_Z = np.diag([-1.0, -1.0, 1.0])

#: Recorded before the symmetry search was made complete: (class name, faces, probability).
SHIPPED = {
    "block": [
        ("block_yneg", ("yneg", "ypos"), 0.404984241),
        ("block_bottom", ("bottom",), 0.244263685),
        ("block_top", ("top",), 0.234493794),
        ("block_xneg", ("xneg", "xpos"), 0.116258279),
    ],
    "peg": [
        ("peg_yneg", ("yneg", "ypos"), 0.427424026),
        ("peg_xneg", ("xneg", "xpos"), 0.36635796),
        ("peg_bottom", ("bottom",), 0.179718826),
        ("peg_shaft_tip", ("shaft_tip",), 0.026499188),
    ],
    "block2": [
        ("block2_yneg", ("yneg", "ypos"), 0.404588994),
        ("block2_bottom", ("bottom",), 0.250569331),
        ("block2_top", ("top",), 0.22865096),
        ("block2_xneg", ("xneg", "xpos"), 0.116190715),
    ],
    "peg2": [
        ("peg2_yneg", ("yneg", "ypos"), 0.427424026),
        ("peg2_xneg", ("xneg", "xpos"), 0.36635796),
        ("peg2_bottom", ("bottom",), 0.179718826),
        ("peg2_shaft_tip", ("shaft_tip",), 0.026499188),
    ],
    "block6": [
        ("block6_bottom", ("bottom",), 0.294223795),
        ("block6_top", ("top",), 0.289189371),
        ("block6_yneg", ("yneg", "ypos"), 0.256162828),
        ("block6_xneg", ("xneg", "xpos"), 0.160424006),
    ],
    "peg6": [
        ("peg6_yneg", ("yneg", "ypos"), 0.430057717),
        ("peg6_xneg", ("xneg", "xpos"), 0.395324164),
        ("peg6_bottom", ("bottom",), 0.172023699),
        ("peg6_shaft_tip", ("shaft_tip",), 0.002594419),
    ],
}


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_parts_keep_their_classes_and_symmetries(name):
    part = load_part(name)
    syms = part_symmetries(part)
    assert len(syms) == 2
    assert np.array_equal(syms[0], np.eye(3)) and np.array_equal(syms[1], _HALF_TURN_Z)
    got = [(c.name, c.faces, c.probability) for c in stable_pose_classes(part)]
    assert [g[:2] for g in got] == [s[:2] for s in SHIPPED[name]]
    for (_, _, p), (_, _, q) in zip(got, SHIPPED[name], strict=True):
        assert p == pytest.approx(q, abs=1e-6)
    start = time.perf_counter()
    symmetry_rotations(part.mesh.copy(), part.center_mass)
    assert time.perf_counter() - start < 1.0  # about 2 ms
