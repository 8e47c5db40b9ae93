"""Where the vision sensor looks, and what its looks so far explain (Sec. IX).

* the **order of the overhead blobs** (:func:`order_blobs`): nearest the hint first, else
  best fitting the model's overhead areas; those at the known places of other instances of
  the model last;
* the **gripper-camera view points** of a blob after the first: just inside the rest of the
  blob beside a neighbour already measured (:func:`beside_views`), points of its principal
  axis (:func:`axis_views`);
* the **bookkeeping of the looks** (:class:`GripperLook`, :class:`LocateTrace`): the objects
  measured cleanly, one per object (:func:`measured_objects`), which blob each belongs to
  (:func:`objects_of_blob`), whether a refused component is explained by what other views measured
  (:func:`is_explained`, :func:`unexplained_failures`, :func:`merged_or_cut`), and whether a detection
  lies where another instance is known to be (:func:`is_avoided`).

:class:`~iras.sensing.sensor.VisionSensor` takes the images and decides; these are pure
functions of blobs, looks and table points (m).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iras.sensing.exemplars import ExemplarSet
from iras.sensing.judging import ComponentResult
from iras.sensing.overhead import Blob
from iras.sensing.tolerances import (
    AVOID_MARGIN,
    AXIS_VIEW_FRACTIONS,
    BESIDE_VIEW_INSETS,
    MERGED_EXPLAINED_FRACTION,
    OVERHEAD_PLANE_Z,
)


@dataclass(frozen=True)
class GripperLook:
    """One gripper-camera image and what its components were taken for.

    Attributes:
        at_xy: where the camera was put (m).
        image: the image (pixels + camera model); None when the arm could not get there.
        results: per component analysed, nearest the image centre first.
        failure: (reason, detail) when there was no image at all, or none to analyse.
        ms: processing time (ms), without the cell's time to take the image.
        blocked: the image does not see the table (something right in front of the camera).
    """

    at_xy: tuple[float, float]
    image: Any
    results: tuple[ComponentResult, ...] = ()
    failure: tuple[str, str] | None = None
    ms: float = 0.0
    blocked: bool = False


@dataclass
class LocateTrace:
    """Everything one ``locate`` saw, for ``iras vision show`` and the benchmark."""

    overhead_image: object = None
    overhead_threshold: int = 0
    blobs: list[Blob] = field(default_factory=list)
    looks: list[GripperLook] = field(default_factory=list)
    overhead_ms: float = 0.0


# -- where to look ----------------------------------------------------------------------------
def order_blobs(
    blobs: list[Blob],
    exemplars: ExemplarSet,
    model: str,
    hint_xy: tuple[float, float] | None,
    avoid: Sequence[tuple[float, float]] = (),
    avoid_radius: float = 0.0,
) -> list[Blob]:
    """Blobs nearest the hint first, else best fitting the overhead areas of ``model``'s
    exemplars; those within ``avoid_radius`` of an ``avoid`` point last."""
    if hint_xy is not None:
        out = sorted(blobs, key=lambda b: math.dist(b.xy, hint_xy))
    else:
        areas = [e.overhead_area[1] for e in exemplars.exemplars if e.part == model]

        def misfit(b: Blob) -> float:
            return min(abs(math.log(b.area / a)) for a in areas)

        out = sorted(blobs, key=misfit)
    if avoid:
        out.sort(key=lambda b: any(math.dist(b.xy, a) < avoid_radius for a in avoid))
    return out


def beside_views(b: Blob, outlines: list[np.ndarray]) -> list[tuple[float, float]]:
    """For each object measured in the blob whose outline does not hold the blob's
    centroid (a neighbour of what dominates the blob): the point of its outline nearest
    the centroid, moved :data:`BESIDE_VIEW_INSETS` on towards the centroid. From there
    the camera sees the gap between the neighbour and the rest of the blob nearly
    straight down: a tall part's top edges, seen from above its middle, hang over a
    neighbour a few millimetres away (parallax); seen from just inside its edge, they
    do not."""
    c = np.asarray(b.xy, dtype=float)
    out = []
    for inset in BESIDE_VIEW_INSETS:
        for o in outlines:
            if in_polygon(o, b.xy):
                continue
            q = nearest_on_polygon(o, c)
            d = c - q
            n = float(np.linalg.norm(d))
            if n < 1e-9:
                continue
            p = q + d / n * min(inset, n)
            out.append((float(p[0]), float(p[1])))
    return out


def axis_views(
    b: Blob, hint_xy: tuple[float, float] | None, avoid: Sequence[tuple[float, float]]
) -> list[tuple[float, float]]:
    """View points along ``b``'s principal axis, nearest the centroid first; of each
    pair, first the end nearer the hint, else the end farther from the known
    instances (``avoid``)."""
    out = []
    for f in AXIS_VIEW_FRACTIONS:
        pair = [b.along_axis(f), b.along_axis(-f)]
        if hint_xy is not None:
            pair.sort(key=lambda p: math.dist(p, hint_xy))
        elif avoid:
            pair.sort(key=lambda p: -min(math.dist(p, a) for a in avoid))
        out.extend(pair)
    return out


# -- what the looks explain -------------------------------------------------------------------
def is_avoided(r: ComponentResult, avoid: Sequence[tuple[float, float]]) -> bool:
    """The detection's outline (its corners on the table) holds a point of ``avoid``, or
    passes within :data:`AVOID_MARGIN` of it: it is the instance known to lie there."""
    if not avoid or r.pose is None:
        return False
    poly = np.asarray(r.pose.corners_world, dtype=float)
    return any(in_polygon(poly, a, AVOID_MARGIN) for a in avoid)


def wanted_component(
    looks: list[GripperLook], model: str, avoid: Sequence[tuple[float, float]]
) -> ComponentResult | None:
    """The first clean component of ``model`` not at an ``avoid`` point, the latest look
    (the re-centred one, when there is one) first."""
    for look in reversed(looks):
        for r in look.results:
            if r.failure is None and r.part == model and not is_avoided(r, avoid):
                return r
    return None


def outline(r: ComponentResult) -> np.ndarray:
    """The table outline ``(n, 2)`` of a measured component (its corners on the table)."""
    assert r.pose is not None  # measured components have a pose
    return np.asarray(r.pose.corners_world, dtype=float)


def component_xy(look: GripperLook, r: ComponentResult) -> tuple[float, float] | None:
    """Table x, y under a component's centroid in ``look``'s image (None without one)."""
    if look.image is None or r.obs.component is None:
        return None
    uv = np.array([r.obs.component.centroid], dtype=float)
    xy = look.image.camera.backproject_to_plane(uv, OVERHEAD_PLANE_Z)[0, :2]
    return float(xy[0]), float(xy[1])


def measured_objects(looks: Sequence[GripperLook], tol: float = 0.005) -> list[ComponentResult]:
    """The components measured cleanly in ``looks``, whatever their model, one per object
    (the same object in several views: outline centroids within ``tol``, m)."""
    out: list[ComponentResult] = []
    for lk in looks:
        for r in lk.results:
            if r.failure is not None or r.pose is None:
                continue
            c = outline(r).mean(axis=0)
            if all(np.linalg.norm(c - outline(m).mean(axis=0)) > tol for m in out):
                out.append(r)
    return out


def objects_of_blob(
    found: list[ComponentResult], b: Blob, blobs: Sequence[Blob]
) -> list[ComponentResult]:
    """The objects of ``found`` (measured) that belong to blob ``b``."""
    return [m for m in found if nearest_blob(blobs, outline(m).mean(axis=0)) is b]


def is_explained(lk: GripperLook, r: ComponentResult, found: list[ComponentResult]) -> bool:
    """A refused component of ``lk`` is explained by objects other views measured cleanly
    (``found``): a component refused as merged by the objects whose outline centres fall
    inside its contour, when their areas make up :data:`MERGED_EXPLAINED_FRACTION` of its
    own (the image scale of a face depends on its height only); any other by an object
    whose outline holds the component's table point."""
    xy = component_xy(lk, r)
    if xy is None or not found:
        return False
    contour = r.obs.contour
    if r.merged and len(contour) >= 3:
        c = np.array([outline(m).mean(axis=0) for m in found])
        uv, z = lk.image.camera.project(np.column_stack([c, np.full(len(c), OVERHEAD_PLANE_Z)]))
        inside = [
            m
            for m, p, d in zip(found, uv, z, strict=True)
            if d > 0 and in_polygon(contour, (float(p[0]), float(p[1])))
        ]
        return sum(m.obs.area for m in inside) >= MERGED_EXPLAINED_FRACTION * r.obs.area
    return any(in_polygon(outline(m), xy, 2 * AVOID_MARGIN) for m in found)


def unexplained_failures(
    looks: Sequence[GripperLook], found: list[ComponentResult]
) -> list[tuple[str, str]]:
    """The failures of ``looks`` (a look's own, its components') that the objects other
    views measured (``found``) do not explain (:func:`is_explained`)."""
    out: list[tuple[str, str]] = []
    for lk in looks:
        if lk.failure is not None:
            out.append(lk.failure)
        for r in lk.results:
            if r.failure is not None and not is_explained(lk, r, found):
                out.append(r.failure)
    return out


def merged_or_cut(
    looks: Sequence[GripperLook],
    found: list[ComponentResult],
    b: Blob,
    blobs: Sequence[Blob],
) -> bool:
    """A component of ``looks`` that belongs to blob ``b`` (its table point is nearer
    ``b``'s principal axis than any other blob's) was refused as possibly merged with
    others or cut by the image border (``ComponentResult.merged``), and the objects
    measured (``found``) do not explain it."""
    for lk in looks:
        for r in lk.results:
            if not r.merged or is_explained(lk, r, found):
                continue
            xy = component_xy(lk, r)
            if xy is not None and nearest_blob(blobs, xy) is b:
                return True
    return False


def nearest_blob(blobs: Sequence[Blob], xy) -> Blob:
    """The blob whose principal axis passes nearest the table point ``xy``."""
    return min(blobs, key=lambda o: axis_distance(o, (float(xy[0]), float(xy[1]))))


def axis_distance(b: Blob, xy: tuple[float, float]) -> float:
    """Distance (m) from ``xy`` to the segment between the ends of ``b``'s principal axis."""
    p = np.asarray(xy, dtype=float)
    a, e = (np.asarray(v, dtype=float) for v in (b.ends_xy or (b.xy, b.xy)))
    d = e - a
    t = float(np.clip(np.dot(p - a, d) / max(float(np.dot(d, d)), 1e-18), 0.0, 1.0))
    return float(np.linalg.norm(a + t * d - p))


def blob_overlap(b: Blob, views: int) -> tuple[str, str]:
    """The ``"overlap"`` failure of a blob too large for one part that ``views`` gripper
    views did not resolve (0: not looked at)."""
    seen = (
        f"; {views} gripper view(s) did not resolve it"
        if views
        else "; not looked at (look budget spent)"
    )
    return (
        "overlap",
        f"overhead blob of {b.area} px at ({b.xy[0]:.3f}, {b.xy[1]:.3f}) is larger than one part{seen}",
    )


# -- polygons on the table or in an image -----------------------------------------------------
def in_polygon(poly: np.ndarray, pt: tuple[float, float], margin: float = 0.0) -> bool:
    """``pt`` inside the closed polygon ``poly`` ``(n, 2)`` (even-odd rule), or within
    ``margin`` of its boundary."""
    x, y = float(pt[0]), float(pt[1])
    P, Q = poly, np.roll(poly, -1, axis=0)
    E = Q - P
    t = np.clip(
        ((x - P[:, 0]) * E[:, 0] + (y - P[:, 1]) * E[:, 1])
        / np.maximum(np.sum(E * E, axis=1), 1e-18),
        0.0,
        1.0,
    )
    if np.hypot(P[:, 0] + t * E[:, 0] - x, P[:, 1] + t * E[:, 1] - y).min() <= margin:
        return True
    crosses = (P[:, 1] > y) != (Q[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = P[:, 0] + (y - P[:, 1]) * E[:, 0] / E[:, 1]
    return bool(np.count_nonzero(crosses & (x < x_at)) % 2)


def nearest_on_polygon(poly: np.ndarray, pt: np.ndarray) -> np.ndarray:
    """The point of the closed polygon ``poly`` ``(n, 2)``'s boundary nearest ``pt``."""
    P, Q = poly, np.roll(poly, -1, axis=0)
    E = Q - P
    t = np.clip(np.sum((pt - P) * E, axis=1) / np.maximum(np.sum(E * E, axis=1), 1e-18), 0, 1)
    X = P + t[:, None] * E
    return X[int(np.argmin(np.hypot(*(X - pt).T)))]


__all__ = [
    "GripperLook",
    "LocateTrace",
    "axis_views",
    "beside_views",
    "blob_overlap",
    "component_xy",
    "in_polygon",
    "is_avoided",
    "is_explained",
    "measured_objects",
    "merged_or_cut",
    "nearest_blob",
    "nearest_on_polygon",
    "objects_of_blob",
    "order_blobs",
    "outline",
    "unexplained_failures",
    "wanted_component",
]
