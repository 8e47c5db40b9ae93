"""What one component of a gripper-camera image is taken for: a class of the cell's models
with its pose, or a refusal with its reason (Sec. IX).

The component's features pick the nearest exemplar (:func:`~iras.sensing.exemplars.classify`);
its outline is fitted to that class's templates (:func:`~iras.sensing.exemplars.pose_fits`,
:func:`~iras.sensing.exemplars.select_pose`). Where other classes of the same model are
within :data:`~iras.sensing.tolerances.MATCH_D2` too, the outline decides between them.
A component is refused with ``"overlap"`` (another object touches it, it is as large as a
part and matches no exemplar, its marks or holes do not fit the class, its corners are far
off the outline while it is as large as a part) or ``"no_match"`` (no exemplar near enough,
no outline template with its corners, corners off the outline).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from iras.sensing.exemplars import (
    Exemplar,
    ExemplarSet,
    PoseEstimate,
    classify,
    pose_fits,
    select_pose,
)
from iras.sensing.gripper import GripperObservation
from iras.sensing.tolerances import (
    ALIKE_RMS_MARGIN,
    MATCH_D2,
    MAX_CORNER_RMS,
    MISFIT_OVERLAP_RMS,
    OVERLAP_AREA_FRACTION,
)


@dataclass(frozen=True)
class ComponentResult:
    """What one component of a gripper image was taken for.

    Attributes:
        obs: the pipeline's observation of the component.
        pose_class: the matched class (None: no match).
        part: the matched part.
        d2: squared scaled distance to the nearest exemplar.
        pose: the pose estimate (None: not computed or refused).
        failure: (reason, detail) when the component gave no usable detection.
        merged: the component may be several objects side by side (another object within
            :data:`~iras.sensing.tolerances.NEAR_PX` of it, or it matches no exemplar and
            is as large as a part), or it is cut by the image border: another view may show
            it whole and apart.
        alternatives: other classes of the same model whose outline fits as well (within
            :data:`~iras.sensing.tolerances.ALIKE_RMS_MARGIN`), with their poses.
    """

    obs: GripperObservation
    pose_class: str | None = None
    part: str | None = None
    d2: float = math.inf
    pose: PoseEstimate | None = None
    failure: tuple[str, str] | None = None
    merged: bool = False
    alternatives: tuple[tuple[str, PoseEstimate], ...] = ()


def judge(
    xy: tuple[float, float],
    img: Any,
    obs: GripperObservation,
    classes: ExemplarSet,
    min_gripper_area: float,
) -> ComponentResult:
    """The component as a class of ``classes``: the nearest exemplar by the features;
    where other classes of the same model are within :data:`MATCH_D2` too (they look
    alike, :func:`~iras.sensing.exemplars.alike_classes`), the outline decides: each
    such class's templates are fitted and the smallest corner residual wins. Classes
    whose outline fits within :data:`ALIKE_RMS_MARGIN` of the winner's stay as the
    result's ``alternatives``: vision cannot tell them apart, execution must.

    Args:
        xy: where the camera looked from (m), for the messages.
        img: the gripper image (its ``camera`` model places the outline).
        obs: the observation of the component.
        classes: the classes it may be.
        min_gripper_area: the smallest area (px²) of a part in the gripper view: a
            component this large that fits nothing may be several parts.
    """
    ex, d2, ranking = classify(obs.features, classes)
    first = judge_as(xy, img, obs, ex, d2, ranking, min_gripper_area)
    if ex is None or first.merged or obs.crowded:
        return first
    rivals = [
        (c, dd) for c, dd in ranking[1:] if dd <= MATCH_D2 and classes.by_class(c).part == ex.part
    ]
    if not rivals:
        return first
    results = [first] + [
        judge_as(xy, img, obs, classes.by_class(c), dd, ranking, min_gripper_area)
        for c, dd in rivals
    ]
    ok = [(r, r.pose) for r in results if r.failure is None and r.pose is not None]
    if not ok:
        return first
    ok.sort(key=lambda rp: rp[1].rms)
    best, best_pose = ok[0]
    alts = tuple(
        (r.pose_class, p)
        for r, p in ok[1:]
        if r.pose_class is not None and p.rms <= best_pose.rms + ALIKE_RMS_MARGIN
    )
    return replace(best, alternatives=alts)


def judge_as(
    xy: tuple[float, float],
    img: Any,
    obs: GripperObservation,
    ex: Exemplar | None,
    d2: float,
    ranking: list[tuple[str, float]],
    min_gripper_area: float,
) -> ComponentResult:
    """The component taken for class ``ex`` (None: no class near enough); arguments as for
    :func:`judge`, ``d2`` its distance to ``ex`` and ``ranking`` the classes by distance."""
    if obs.crowded:
        return ComponentResult(
            obs,
            d2=d2,
            failure=(
                "overlap",
                f"at ({xy[0]:.3f}, {xy[1]:.3f}): another object touches this one, too close to measure its outline",
            ),
            merged=True,
        )
    if ex is None:
        big = obs.area >= OVERLAP_AREA_FRACTION * min_gripper_area
        reason = "overlap" if (big or obs.n_fiducials > 1) else "no_match"
        why = f"features {np.round(obs.features, 1).tolist()} match no exemplar (nearest {ranking[0][0]}, d2 = {d2:.1f})"
        if obs.n_fiducials > 1:
            why += f"; {obs.n_fiducials} dark marks near its corners"
        return ComponentResult(
            obs, d2=d2, failure=(reason, f"at ({xy[0]:.3f}, {xy[1]:.3f}): {why}"), merged=big
        )
    at = f"at ({xy[0]:.3f}, {xy[1]:.3f})"
    fits = pose_fits(obs, img.camera, ex)
    if not fits:
        return _refused(
            obs,
            ex,
            d2,
            "no_match",
            f"{ex.pose_class}: no outline template with {obs.n_corners} corners",
        )
    pose = select_pose(fits)
    if pose is None:
        closest = min(fits, key=lambda f: f.rms)
        if closest.rms > MAX_CORNER_RMS:
            return _misfit(obs, ex, d2, None, closest.rms, at, min_gripper_area)
        # Every stable pose shows a fiducial from above: something covers it.
        return _refused(
            obs,
            ex,
            d2,
            "overlap",
            f"{at}: looks like {ex.pose_class} but shows no fiducial mark where the class has it (covered by another part?)",
        )
    t = next(t for t in ex.templates if t.face == pose.face)
    if pose.marks_unexplained:
        return _refused(
            obs,
            ex,
            d2,
            "overlap",
            f"{at}: looks like {ex.pose_class} but shows {len(obs.marks_uv)} dark marks where one part shows {1 + len(t.holes_xy)} (another part on it?)",
        )
    if pose.holes_missing:
        return _refused(
            obs,
            ex,
            d2,
            "overlap",
            f"{at}: looks like {ex.pose_class} but {pose.holes_missing} of its {len(t.holes_xy)} holes are not seen (covered by another part?)",
        )
    if pose.rms > MAX_CORNER_RMS:
        return _misfit(obs, ex, d2, pose, pose.rms, at, min_gripper_area)
    return ComponentResult(obs, ex.pose_class, ex.part, d2, pose)


def _refused(
    obs: GripperObservation,
    ex: Exemplar,
    d2: float,
    reason: str,
    detail: str,
    pose: PoseEstimate | None = None,
    merged: bool = False,
) -> ComponentResult:
    """The component taken for class ``ex`` but refused, with ``(reason, detail)``."""
    return ComponentResult(obs, ex.pose_class, ex.part, d2, pose, (reason, detail), merged)


def _misfit(
    obs: GripperObservation,
    ex: Exemplar,
    d2: float,
    pose: PoseEstimate | None,
    rms: float,
    at: str,
    min_gripper_area: float,
) -> ComponentResult:
    """A component classified as ``ex`` whose corners do not fit its outline: no match;
    overlap when they are far off (:data:`MISFIT_OVERLAP_RMS`) and the component is as
    large as a part (several parts whose joint features happen to resemble a class)."""
    why = f"{ex.pose_class}: corners off its outline by {rms * 1000:.2f} mm RMS"
    if rms > MISFIT_OVERLAP_RMS and obs.area >= OVERLAP_AREA_FRACTION * min_gripper_area:
        return _refused(
            obs, ex, d2, "overlap", f"{at}: looks like {why} (several parts?)", pose, merged=True
        )
    return _refused(obs, ex, d2, "no_match", why, pose)


__all__ = ["ComponentResult", "judge", "judge_as"]
