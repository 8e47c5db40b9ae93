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

:func:`estimate_pose`: the observed corners go through the camera model to the planes of
their heights; the fiducial corner fixes the correspondence with each template; the rotation
about world Z is that of the two edges adjacent to the fiducial (Sec. IX), the position the
least-squares fit of the convex corners; the template with the smallest residual wins.
Theta is unique modulo 2π unless two face variants of a class look alike after a half turn
(:func:`theta_period`): then the fits tie, the tie goes to the class's representative face
(the first template) and theta is known modulo π only (``Exemplar.theta_period``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from iras.sensing.gripper import GripperObservation
from iras.sensing.tolerances import (
    AMBIGUITY_TOL,
    FEATURE_SPREAD_FLOOR,
    MATCH_D2,
    TIE_TOL,
)

#: Where ``iras vision train`` stores its results.
EXEMPLAR_DIR = Path(__file__).resolve().parents[1] / "data" / "exemplars"
EXEMPLAR_FILE = EXEMPLAR_DIR / "exemplars.json"
CALIBRATION_FILE = EXEMPLAR_DIR / "overhead_calibration.json"
FORMAT = "iras-exemplars/1"


@dataclass(frozen=True)
class Template:
    """The outline of one face variant of a class (see the module docstring).

    Attributes:
        face: the part face on the table in this variant.
        corners: ``(n, 2)`` canonical x, y (m), CCW from above, fiducial corner first.
        heights: ``(n,)`` height of each corner above the table (m).
        convex: ``(n,)`` convex corners.
        fiducial_xy: canonical x, y of the fiducial mark's centroid (m).
    """

    face: str
    corners: np.ndarray
    heights: np.ndarray
    convex: np.ndarray
    fiducial_xy: np.ndarray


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
                )
            )
        return cls(tuple(ex), float(d["camera_height"]), dict(d.get("meta", {})))

    def save(self, path: str | Path = EXEMPLAR_FILE) -> Path:
        """Write as JSON; returns the path."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(self.to_dict(), indent=1) + "\n", encoding="utf-8")
        return p

    @classmethod
    def load(cls, path: str | Path = EXEMPLAR_FILE) -> ExemplarSet:
        """Read what :meth:`save` wrote."""
        return cls.from_dict(json.loads(Path(path).read_text(encoding="utf-8")))


def _rot(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def theta_period(templates: tuple[Template, ...]) -> float:
    """π when some template, turned by a half turn, coincides with another (outline up to a
    cyclic shift, and fiducial) within :data:`AMBIGUITY_TOL`; else 2π.

    Such a class cannot be told from its half-turned self from above: the fiducial marks of
    its two faces sit where the half turn puts them. (With the part files of this session,
    ``block_yneg`` and ``block_xneg`` are such classes; docs/sensing.md.)
    """
    R = _rot(math.pi)
    for i, a in enumerate(templates):
        for b in templates[i:]:
            if len(a.corners) != len(b.corners):
                continue
            bc, bf = b.corners @ R.T, b.fiducial_xy @ R.T
            if np.linalg.norm(bf - a.fiducial_xy) > AMBIGUITY_TOL:
                continue
            for sh in range(len(a.corners)):
                if np.abs(np.roll(bc, sh, axis=0) - a.corners).max() <= AMBIGUITY_TOL:
                    return math.pi
    return 2 * math.pi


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
    """

    xy: np.ndarray
    theta: float
    theta_all_edges: float
    rms: float
    face: str
    corners_world: np.ndarray


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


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


def estimate_pose(obs: GripperObservation, camera, exemplar: Exemplar) -> PoseEstimate | None:
    """Planar pose of a classified observation (see the module docstring); None when no
    template has the observed number of corners or there is no fiducial."""
    if obs.polygon is None or obs.fiducial_corner is None:
        return None
    n = len(obs.polygon.corners)
    fits: list[PoseEstimate] = []
    for t in exemplar.templates:
        if len(t.corners) != n:
            continue
        _, D, _, f, perm = world_polygon(obs, camera, float(np.mean(t.heights)))
        # Correspondence: template corner k <-> observed corner (f + k) mod n.
        order = [(f + k) % n for k in range(n)]
        E = np.roll(t.corners, -1, axis=0) - t.corners
        E_len = np.linalg.norm(E, axis=1)
        ang_model = np.arctan2(E[:, 1], E[:, 0])
        ang_obs = np.arctan2(D[:, 1], D[:, 0])
        # The two edges adjacent to the fiducial corner: template edges n-1 and 0.
        th = _circ_mean(
            [ang_obs[order[n - 1]] - ang_model[n - 1], ang_obs[order[0]] - ang_model[0]],
            [E_len[n - 1], E_len[0]],
        )
        th_all = _circ_mean([ang_obs[order[k]] - ang_model[k] for k in range(n)], list(E_len))
        # Corners on the planes of their template heights.
        h_img = np.empty(n)
        h_img[perm[order]] = t.heights
        Cw = camera.backproject_to_plane(obs.polygon.corners, h_img)[:, :2][perm][order]
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        model = t.corners @ R.T
        w = t.convex.astype(float)
        xy = ((Cw - model) * w[:, None]).sum(axis=0) / w.sum()
        res = Cw - model - xy
        rms = float(np.sqrt((np.sum(res**2, axis=1) * w).sum() / w.sum()))
        fits.append(PoseEstimate(xy, _wrap(th), _wrap(th_all), rms, t.face, Cw))
    if not fits:
        return None
    best = min(f.rms for f in fits)
    return next(f for f in fits if f.rms <= best + TIE_TOL)
