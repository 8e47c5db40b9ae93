"""Stable pose classification by exemplars, and the planar pose from corners and fiducial.

An :class:`Exemplar` per stable pose class holds the mean of the 4-D feature vector (area,
perimeter, corners, holes) over a training session and its spread; a component is given the
class whose exemplar is nearest in the least-squares sense (each feature scaled by its
spread, so that pixels of area and counts of corners weigh alike), and no class when even
the nearest is too far (:data:`~iras.sensing.tolerances.MATCH_D2`).

Each exemplar also holds one :class:`Template` per face the class can show on top (a
symmetric part rests on equivalent faces that carry different fiducials): the polygon's
corners in the class's canonical placement frame (x, y relative to the point
:func:`iras.geometry.placement_transform` puts over ``xy``, at yaw 0), counter-clockwise seen
from above, starting at the fiducial corner, with each corner's height above the table.

The template also holds where its fiducial mark and its holes are (canonical x, y of their
centroids), and its corners start at the convex corner nearest the fiducial.

:func:`estimate_pose`: the observed corners go through the camera model to the planes of
their heights; each cyclic correspondence of observed and template corners gives a pose (the
rotation about world Z that of the two template edges adjacent to the fiducial's corner,
Sec. IX, or where neither is level (a class tipped on an edge) the least-squares rotation of
the convex corners; the position the least-squares fit of the convex corners), and counts only when it
puts the template's fiducial on an observed dark mark: the fiducial fixes the
correspondence, whether it sits at a corner (where the corner-bisector search of
:mod:`iras.sensing.gripper` meets it) or not (``block6``'s top face, whose corners hold
holes). The template and correspondence with the smallest residual wins. Marks that neither
the fiducial nor a hole of the template explain, and holes of the template that no mark
shows, are counted (``PoseEstimate.marks_unexplained``, ``holes_missing``): another part on
this one, or covering it. Theta is unique modulo 2π unless two face variants of a class
look alike after a half turn (:func:`theta_period`): then the fits tie, the tie goes to the
class's representative face (the first template) and theta is known modulo π only
(``Exemplar.theta_period``).

:func:`alike_classes`: pairs of classes the 2-D features cannot tell apart (``iras vision
train`` warns about them; ``peg`` and ``peg2`` have the same shape).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from iras.files import write_atomic
from iras.sensing.gripper import GripperObservation
from iras.sensing.tolerances import (
    ALIKE_D2,
    AMBIGUITY_TOL,
    EDGE_LEVEL_TOL,
    FEATURE_SPREAD_FLOOR,
    MARK_MATCH_TOL,
    MATCH_D2,
    TIE_TOL,
)

#: Where ``iras vision train`` stores its results.
EXEMPLAR_DIR = Path(__file__).resolve().parents[1] / "data" / "exemplars"
EXEMPLAR_FILE = EXEMPLAR_DIR / "exemplars.json"
CALIBRATION_FILE = EXEMPLAR_DIR / "overhead_calibration.json"
FORMAT = "iras-exemplars/2"


@dataclass(frozen=True)
class Template:
    """The outline of one face variant of a class (see the module docstring).

    Attributes:
        face: the part face on the table in this variant.
        corners: ``(n, 2)`` canonical x, y (m), CCW from above, starting at the convex
            corner nearest the fiducial.
        heights: ``(n,)`` height of each corner above the table (m).
        convex: ``(n,)`` convex corners.
        fiducial_xy: canonical x, y of the fiducial mark's centroid (m).
        holes_xy: ``(h, 2)`` canonical x, y of the centroids of the holes seen from above (m).
    """

    face: str
    corners: np.ndarray
    heights: np.ndarray
    convex: np.ndarray
    fiducial_xy: np.ndarray
    holes_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


@dataclass(frozen=True)
class Exemplar:
    """One stable pose class as the vision module knows it.

    Attributes:
        pose_class: class name (``"block_bottom"``).
        part: part name.
        mean: mean feature vector (area px², perimeter px, corners, holes).
        spread: per-feature scale of the classifier (standard deviation, floored).
        height: top of the part above the table in this class (m).
        templates: the face variants.
        overhead_area: (min, mean, max) area of the class's blob in the overhead image (px).
        n_views: training views averaged.
        theta_period: 2π, or π when two face variants look alike from above after a half
            turn (their outlines and fiducials coincide within :data:`AMBIGUITY_TOL`):
            theta is then known modulo π only (see :func:`theta_period`).
        xy_ambiguity: how far the reference point of the other reading lies (m, see
            :func:`xy_ambiguity`; 0 when the class reads one way only).
    """

    pose_class: str
    part: str
    mean: np.ndarray
    spread: np.ndarray
    height: float
    templates: tuple[Template, ...]
    overhead_area: tuple[float, float, float] = (0.0, 0.0, 0.0)
    n_views: int = 0
    theta_period: float = 2 * math.pi
    xy_ambiguity: float = 0.0


@dataclass(frozen=True)
class ExemplarSet:
    """All exemplars, with the camera height they were trained at (m)."""

    exemplars: tuple[Exemplar, ...]
    camera_height: float
    meta: dict = field(default_factory=dict)

    def by_class(self, name: str) -> Exemplar:
        """The exemplar of class ``name``."""
        for e in self.exemplars:
            if e.pose_class == name:
                return e
        raise KeyError(name)

    @property
    def models(self) -> list[str]:
        """The part models with exemplars, sorted."""
        return sorted({e.part for e in self.exemplars})

    def subset(self, models, drop_classes=()) -> ExemplarSet:
        """The exemplars of ``models`` only, without the classes named in ``drop_classes``."""
        keep = set(models)
        drop = set(drop_classes)
        return ExemplarSet(
            tuple(e for e in self.exemplars if e.part in keep and e.pose_class not in drop),
            self.camera_height,
            self.meta,
        )

    def merged(self, other: ExemplarSet) -> ExemplarSet:
        """These exemplars with those of ``other``'s models replaced by ``other``'s
        (``other``'s camera height and metadata)."""
        replaced = set(other.models)
        kept = tuple(e for e in self.exemplars if e.part not in replaced)
        return ExemplarSet(kept + tuple(other.exemplars), other.camera_height, other.meta)

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return {
            "format": FORMAT,
            "camera_height": self.camera_height,
            "meta": self.meta,
            "exemplars": [
                {
                    "pose_class": e.pose_class,
                    "part": e.part,
                    "mean": e.mean.tolist(),
                    "spread": e.spread.tolist(),
                    "height": e.height,
                    "overhead_area": list(e.overhead_area),
                    "n_views": e.n_views,
                    "templates": [
                        {
                            "face": t.face,
                            "corners": np.round(t.corners, 7).tolist(),
                            "heights": np.round(t.heights, 6).tolist(),
                            "convex": t.convex.astype(bool).tolist(),
                            "fiducial_xy": np.round(t.fiducial_xy, 7).tolist(),
                            "holes_xy": np.round(t.holes_xy, 7).tolist(),
                        }
                        for t in e.templates
                    ],
                }
                for e in self.exemplars
            ],
        }

    @classmethod
    def from_dict(cls, d: dict) -> ExemplarSet:
        """Inverse of :meth:`to_dict`."""
        if d.get("format") != FORMAT:
            raise ValueError(f"exemplar format {d.get('format')!r}, expected {FORMAT!r}")
        ex = []
        for e in d["exemplars"]:
            ts = tuple(
                Template(
                    t["face"],
                    np.array(t["corners"], dtype=float),
                    np.array(t["heights"], dtype=float),
                    np.array(t["convex"], dtype=bool),
                    np.array(t["fiducial_xy"], dtype=float),
                    np.array(t.get("holes_xy", []), dtype=float).reshape(-1, 2),
                )
                for t in e["templates"]
            )
            ex.append(
                Exemplar(
                    e["pose_class"],
                    e["part"],
                    np.array(e["mean"], dtype=float),
                    np.array(e["spread"], dtype=float),
                    float(e["height"]),
                    ts,
                    tuple(e.get("overhead_area", (0.0, 0.0, 0.0))),
                    int(e.get("n_views", 0)),
                    theta_period(ts),
                    xy_ambiguity(ts),
                )
            )
        return cls(tuple(ex), float(d["camera_height"]), dict(d.get("meta", {})))

    def save(self, path: str | Path = EXEMPLAR_FILE) -> Path:
        """Write as JSON; returns the path."""
        return write_atomic(path, json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: str | Path = EXEMPLAR_FILE) -> ExemplarSet:
        """Read what :meth:`save` wrote."""
        return cls.from_dict(json.loads(Path(path).read_text(encoding="utf-8")))


def _rot(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def template_ambiguities(templates: tuple[Template, ...]) -> list[tuple[float, float]]:
    """The ways two face variants of a class can be mistaken for each other from above:
    ``(rotation, offset)`` pairs (rad, m) such that some template ``b``, turned by
    ``rotation`` and shifted, coincides with a template ``a`` (outline up to a cyclic shift
    of its corners, fiducial and holes within :data:`AMBIGUITY_TOL`), ``offset`` being how
    far that moves the reference point (the centre of mass's table point, which the
    outline does not show). A pair that coincides unturned and unshifted is no ambiguity.
    """
    out = []
    for i, a in enumerate(templates):
        ca = a.corners.mean(axis=0)
        A = a.corners - ca
        for b in templates[i:]:
            if len(a.corners) != len(b.corners) or len(a.holes_xy) != len(b.holes_xy):
                continue
            cb = b.corners.mean(axis=0)
            for sh in range(len(a.corners)):
                B = np.roll(b.corners, sh, axis=0) - cb
                ang = math.atan2(
                    float(np.sum(B[:, 0] * A[:, 1] - B[:, 1] * A[:, 0])),
                    float(np.sum(B[:, 0] * A[:, 0] + B[:, 1] * A[:, 1])),
                )
                R = _rot(ang)
                if np.abs(B @ R.T - A).max() > AMBIGUITY_TOL:
                    continue
                if (
                    np.linalg.norm((b.fiducial_xy - cb) @ R.T - (a.fiducial_xy - ca))
                    > AMBIGUITY_TOL
                ):
                    continue
                bh = (b.holes_xy - cb) @ R.T
                if len(bh) and any(
                    np.linalg.norm(a.holes_xy - ca - h, axis=1).min() > AMBIGUITY_TOL for h in bh
                ):
                    continue
                # The reference point of b, carried along: b's origin goes to ca - R cb.
                offset = float(np.linalg.norm(ca - R @ cb))
                if abs(ang) < 1e-3 and offset < AMBIGUITY_TOL:
                    continue
                out.append((ang, offset))
    return out


def theta_period(templates: tuple[Template, ...]) -> float:
    """π when some template, turned by a half turn, coincides with another (outline up to a
    cyclic shift and a shift on the table, fiducial and holes: see
    :func:`template_ambiguities`); the smallest such turn in general; else 2π.

    Such a class cannot be told from its half-turned self from above: the fiducial marks of
    its two faces sit where the half turn puts them. (With the part files of this session,
    ``block_xneg``, ``block2_xneg`` and ``block6_xneg`` are such classes; docs/sensing.md.)
    """
    turns = [abs(a) for a, _ in template_ambiguities(templates) if abs(a) > 1e-3]
    if not turns:
        return 2 * math.pi
    return 2 * math.pi / max(1, round(2 * math.pi / min(turns)))  # a whole fraction of a turn


def xy_ambiguity(templates: tuple[Template, ...]) -> float:
    """How far apart (m) the reference points of two look-alike readings of the class lie
    (:func:`template_ambiguities`; 0 when there are none): the position vision reports is
    that of the representative face, the other reading's is this far from it."""
    return max((off for _, off in template_ambiguities(templates)), default=0.0)


def class_distance2(a: Exemplar, b: Exemplar) -> float:
    """Squared distance of two exemplars' mean features, each feature scaled by the larger
    of their spreads (the classifier's metric, made symmetric)."""
    return float(np.sum(((a.mean - b.mean) / np.maximum(a.spread, b.spread)) ** 2))


def looks_alike(a: Exemplar, b: Exemplar) -> bool:
    """The 2-D features cannot tell ``a`` from ``b``: the same corner and hole counts, area
    and perimeter within :data:`ALIKE_D2` (see :func:`class_distance2`)."""
    if round(a.mean[2]) != round(b.mean[2]) or round(a.mean[3]) != round(b.mean[3]):
        return False
    return class_distance2(a, b) < ALIKE_D2


def alike_classes(exemplars: ExemplarSet) -> list[tuple[str, str, float]]:
    """Every pair of classes that :func:`looks_alike`, with their :func:`class_distance2`
    (class names in exemplar order)."""
    ex = exemplars.exemplars
    out = []
    for i, a in enumerate(ex):
        for b in ex[i + 1 :]:
            if looks_alike(a, b):
                out.append((a.pose_class, b.pose_class, class_distance2(a, b)))
    return out


def spread_of(values: np.ndarray, mean: np.ndarray) -> np.ndarray:
    """Per-feature classifier scale: the standard deviation, floored (relative for area and
    perimeter, absolute for the counts)."""
    sd = values.std(axis=0) if len(values) > 1 else np.zeros(4)
    floor = np.array(
        [
            FEATURE_SPREAD_FLOOR[0] * mean[0],
            FEATURE_SPREAD_FLOOR[1] * mean[1],
            FEATURE_SPREAD_FLOOR[2],
            FEATURE_SPREAD_FLOOR[3],
        ]
    )
    return np.maximum(sd, floor)


def classify(
    features: np.ndarray, exemplars: ExemplarSet
) -> tuple[Exemplar | None, float, list[tuple[str, float]]]:
    """Nearest exemplar by the scaled least-squares distance.

    Returns:
        ``(exemplar or None, d², ranking)``: None when the nearest is farther than
        :data:`MATCH_D2`; the ranking lists (class, d²) nearest first.
    """
    ranking = []
    for e in exemplars.exemplars:
        d2 = float(np.sum(((features - e.mean) / e.spread) ** 2))
        ranking.append((e.pose_class, d2))
    ranking.sort(key=lambda r: r[1])
    best = exemplars.by_class(ranking[0][0])
    return (best if ranking[0][1] <= MATCH_D2 else None), ranking[0][1], ranking


@dataclass(frozen=True)
class PoseEstimate:
    """A planar pose found by :func:`estimate_pose`.

    Attributes:
        xy: world x, y of the class's reference point (the ``xy`` of placement_transform).
        theta: rotation about world Z (rad, (-pi, pi]) from the fiducial's two edges.
        theta_all_edges: the same from every edge (length-weighted), for comparison.
        rms: RMS residual of the convex corners (m).
        face: the template (face variant) chosen.
        corners_world: observed corners on their planes, template order ``(n, 2)``.
        fiducial_error: distance from the template's fiducial, placed by this pose, to the
            nearest observed dark mark (m; inf without marks).
        holes_missing: holes of the template that no observed mark shows.
        marks_unexplained: observed marks that are neither the fiducial nor a hole.
        shift: the observed corner (world CCW order) taken for the template's first one.
        fiducial_mark: index in ``obs.marks_uv`` of the mark taken for the fiducial (-1:
            none within :data:`MARK_MATCH_TOL`).
    """

    xy: np.ndarray
    theta: float
    theta_all_edges: float
    rms: float
    face: str
    corners_world: np.ndarray
    fiducial_error: float = 0.0
    holes_missing: int = 0
    marks_unexplained: int = 0
    shift: int = 0
    fiducial_mark: int = -1


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _corner_rotation(model: np.ndarray, observed: np.ndarray, w: np.ndarray) -> float:
    """The rotation about world Z (rad) that best turns the ``model`` corners (n, 2) onto
    the ``observed`` ones (weighted least squares, both centred on their weighted means)."""
    m = model - (w[:, None] * model).sum(axis=0) / w.sum()
    o = observed - (w[:, None] * observed).sum(axis=0) / w.sum()
    s = float((w * (m[:, 0] * o[:, 1] - m[:, 1] * o[:, 0])).sum())
    c = float((w * (m[:, 0] * o[:, 0] + m[:, 1] * o[:, 1])).sum())
    return math.atan2(s, c)


def _circ_mean(angles: list[float], weights: list[float]) -> float:
    s = sum(w * math.sin(a) for a, w in zip(angles, weights, strict=True))
    c = sum(w * math.cos(a) for a, w in zip(angles, weights, strict=True))
    return math.atan2(s, c)


def world_polygon(
    obs: GripperObservation, camera, heights: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, np.ndarray]:
    """The observed polygon on the table planes, counter-clockwise seen from above.

    Args:
        obs: the gripper observation (with a polygon and a fiducial corner).
        camera: its camera model (``backproject_to_plane``).
        heights: plane height of the corners (m): a scalar, or ``(n,)`` in image order.

    Returns:
        ``(corners (n, 2), edge directions (n, 2) from corner k to k+1, edge lengths (n,),
        fiducial index, perm)``, world order; ``perm[j]`` is the image index of world corner j.
    """
    poly = obs.polygon
    n = len(poly.corners)
    h = np.broadcast_to(np.asarray(heights, dtype=float), (n,))
    C = camera.backproject_to_plane(poly.corners, h)[:, :2]
    # Line k runs from corner k to corner k+1 (image order).
    h_edge = 0.5 * (h + np.roll(h, -1))
    p0 = np.array([ln.point for ln in poly.lines])
    p1 = p0 + 25.0 * np.array([ln.direction for ln in poly.lines])
    a = camera.backproject_to_plane(p0, h_edge)[:, :2]
    b = camera.backproject_to_plane(p1, h_edge)[:, :2]
    D = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    L = np.linalg.norm(np.roll(C, -1, axis=0) - C, axis=1)
    f = obs.fiducial_corner if obs.fiducial_corner is not None else 0
    perm = np.arange(n)
    x, y = C[:, 0], C[:, 1]
    if np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y) < 0:
        perm = perm[::-1].copy()
        C = C[perm]
        idx = [(n - 2 - j) % n for j in range(n)]
        D = -D[idx]
        L = L[idx]
        f = n - 1 - f
    return C, D, L, f, perm


def pose_fits(obs: GripperObservation, camera, exemplar: Exemplar) -> list[PoseEstimate]:
    """Every pose of a classified observation: per template with the observed number of
    corners, per cyclic correspondence of observed and template corners (see the module
    docstring), in template order; each with how well the template's marks fit."""
    if obs.polygon is None:
        return []
    poly = obs.polygon
    n = len(poly.corners)
    marks_uv = np.asarray(obs.marks_uv, dtype=float).reshape(-1, 2)
    fits: list[PoseEstimate] = []
    for t in exemplar.templates:
        if len(t.corners) != n:
            continue
        _, D, _, _, perm = world_polygon(obs, camera, float(np.mean(t.heights)))
        E = np.roll(t.corners, -1, axis=0) - t.corners
        E_len = np.linalg.norm(E, axis=1)
        ang_model = np.arctan2(E[:, 1], E[:, 0])
        ang_obs = np.arctan2(D[:, 1], D[:, 0])
        w = t.convex.astype(float)
        level = np.abs(np.roll(t.heights, -1) - t.heights) <= EDGE_LEVEL_TOL
        marks = (
            camera.backproject_to_plane(marks_uv, float(t.heights.max()))[:, :2]
            if len(marks_uv)
            else np.zeros((0, 2))
        )
        # Correspondences that put convex corners on convex ones (all when none does: a
        # corner misjudged).
        convex_w = np.asarray(poly.convex, dtype=bool)[perm]
        shifts = [
            f for f in range(n) if np.array_equal(np.roll(convex_w, -f), t.convex.astype(bool))
        ] or list(range(n))
        for f in shifts:
            # Correspondence: template corner k <-> observed corner (f + k) mod n.
            order = [(f + k) % n for k in range(n)]
            # Corners on the planes of their template heights.
            h_img = np.empty(n)
            h_img[perm[order]] = t.heights
            Cw = camera.backproject_to_plane(poly.corners, h_img)[:, :2][perm][order]
            # The two edges adjacent to the template's first corner, edges n-1 and 0, when
            # level; a sloping edge's image (a part tipped on an edge) is not a line of one
            # plane, so without a level one the corners' rotation fit gives theta.
            turn = [ang_obs[order[k]] - ang_model[k] for k in range(n)]
            use = [k for k in (n - 1, 0) if level[k]]
            th = (
                _circ_mean([turn[k] for k in use], [E_len[k] for k in use])
                if use
                else _corner_rotation(t.corners, Cw, w)
            )
            flat = [k for k in range(n) if level[k]]
            th_all = _circ_mean([turn[k] for k in flat], [E_len[k] for k in flat]) if flat else th
            R = _rot(th)
            model = t.corners @ R.T
            xy = ((Cw - model) * w[:, None]).sum(axis=0) / w.sum()
            res = Cw - model - xy
            rms = float(np.sqrt((np.sum(res**2, axis=1) * w).sum() / w.sum()))
            fid_err, missing, unexplained = math.inf, len(t.holes_xy), len(marks)
            fid_mark = -1
            if len(marks):
                d_fid = np.linalg.norm(marks - (xy + R @ t.fiducial_xy), axis=1)
                j = int(np.argmin(d_fid))
                fid_err = float(d_fid[j])
                explained = {j} if fid_err <= MARK_MATCH_TOL else set()
                fid_mark = j if fid_err <= MARK_MATCH_TOL else -1
                missing = 0
                for hp in xy + t.holes_xy @ R.T:
                    d = np.linalg.norm(marks - hp, axis=1)
                    k = int(np.argmin(d))
                    if d[k] <= MARK_MATCH_TOL:
                        explained.add(k)
                    else:
                        missing += 1
                unexplained = len(marks) - len(explained)
            fits.append(
                PoseEstimate(
                    xy,
                    _wrap(th),
                    _wrap(th_all),
                    rms,
                    t.face,
                    Cw,
                    fid_err,
                    missing,
                    unexplained,
                    f,
                    fid_mark,
                )
            )
    return fits


def estimate_pose(obs: GripperObservation, camera, exemplar: Exemplar) -> PoseEstimate | None:
    """Planar pose of a classified observation (see the module docstring): of the fits of
    :func:`pose_fits` that put the template's fiducial on an observed mark (within
    :data:`MARK_MATCH_TOL`), the one with the smallest corner residual (ties within
    :data:`TIE_TOL` go to the earlier template); None when there is none."""
    return select_pose(pose_fits(obs, camera, exemplar))


def select_pose(fits: list[PoseEstimate]) -> PoseEstimate | None:
    """Of ``fits`` (:func:`pose_fits`), those whose fiducial falls on an observed mark
    (within :data:`MARK_MATCH_TOL`); of them the smallest corner residual; of fits tied
    within :data:`TIE_TOL` (face variants with one outline), the one whose holes explain the
    other marks best (fewest missing and unexplained), then the earlier fit; None when no
    fit shows the fiducial."""
    ok = [f for f in fits if f.fiducial_error <= MARK_MATCH_TOL]
    if not ok:
        return None
    best = min(f.rms for f in ok)
    tied = [f for f in ok if f.rms <= best + TIE_TOL]
    return min(tied, key=lambda f: f.holes_missing + f.marks_unexplained)


def inner_radius(exemplar: Exemplar) -> float:
    """The largest circle about the class's reference point (the centre of mass's table
    point) inside every template's outline (m): another resting part's reference point,
    inside its own outline, is never closer to this one's."""
    r = math.inf
    for t in exemplar.templates:
        P = t.corners
        Q = np.roll(P, -1, axis=0)
        E = Q - P
        s = np.clip(-np.sum(P * E, axis=1) / np.maximum(np.sum(E * E, axis=1), 1e-18), 0.0, 1.0)
        r = min(r, float(np.linalg.norm(P + s[:, None] * E, axis=1).min()))
    return r
