"""Mates: the pose of a held part relative to the part it is assembled with.

A mate (``mates`` in a part file) joins a ``round_peg`` feature of the held part with a
``round_hole`` feature of the other part. In the mated configuration the peg axis runs
opposite the hole axis (into the hole), the peg's base point (where the shaft leaves the
shoulder) sits on the hole's entry point, and the peg is turned about the common axis by the
mate's ``angle`` from the alignment of the two parts' x axes. ``MateTM`` (Sec. VII) is
``T_other_part``; the mate vector (insertion direction) is ``-axis_hole`` in the other part's
frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from iras.geometry.errors import ModelFileError, UnknownName
from iras.geometry.parts import Mate, MateFeature, PartModel, load_part, load_parts
from iras.geometry.transforms import (
    check_finite,
    check_finite_transform,
    make_transform,
    rot_axis,
    unit,
)
from iras.types import Mat4, Vec3


@dataclass(frozen=True)
class MatedPose:
    """A mate resolved to geometry.

    Attributes:
        mate: the mate.
        peg: the round peg feature (held part).
        hole: the round hole feature (other part).
        T_other_part: pose of the held part in the other part's frame (MateTM).
        insertion: unit insertion direction in the other part's frame (the mate vector).
        clearance: R_h - R_p (m).
    """

    mate: Mate
    peg: MateFeature
    hole: MateFeature
    T_other_part: Mat4 = field(repr=False)
    insertion: Vec3 = field(repr=False)
    clearance: float = 0.0


def _frame(axis: Vec3) -> np.ndarray:
    """A right-handed frame ``[x, y, axis]`` with x the part x axis made perpendicular to
    ``axis`` (or y, when x is along ``axis``)."""
    a = unit(axis)
    for e in np.eye(3):
        x = e - (e @ a) * a
        if np.linalg.norm(x) > 1e-6:
            x = unit(x)
            return np.column_stack([x, np.cross(a, x), a])
    raise AssertionError("unreachable")


def find_mate(mate_id: str) -> tuple[PartModel, Mate]:
    """The part that declares mate ``mate_id`` and the mate; raises :class:`UnknownName`."""
    known = []
    for part in load_parts().values():
        if mate_id in part.mates:
            return part, part.mates[mate_id]
        known.extend(part.mates)
    raise UnknownName("mate", mate_id, known)


def mated_pose(mate_id: str) -> MatedPose:
    """Resolve mate ``mate_id`` to ``T_other_part``, the insertion direction and clearance.

    Raises:
        UnknownName: no such mate.
        ModelFileError: the mate names a missing part or feature, or the peg does not fit
            the hole (R_p ≥ R_h, or the shaft is longer than the hole is deep).
    """
    part, mate = find_mate(mate_id)
    other = load_part(mate.other_part)
    peg = part.mate_features[mate.feature]
    hole = other.mate_features.get(mate.other_feature)
    if hole is None or hole.kind != "round_hole":
        raise ModelFileError(
            part.path,
            f"mate {mate_id!r}: {other.name} has no round_hole feature {mate.other_feature!r}",
        )
    if peg.radius >= hole.radius:
        raise ModelFileError(
            part.path,
            f"mate {mate_id!r}: peg radius {peg.radius} m does not fit hole radius {hole.radius} m",
        )
    if peg.length > hole.length + 1e-12:
        raise ModelFileError(
            part.path,
            f"mate {mate_id!r}: shaft length {peg.length} m exceeds hole depth {hole.length} m",
        )
    F_peg = _frame(peg.axis)
    F_hole = _frame(-hole.axis)
    R = rot_axis(-hole.axis, mate.angle) @ F_hole @ F_peg.T
    t = hole.point - R @ peg.point
    return MatedPose(
        mate=mate,
        peg=peg,
        hole=hole,
        T_other_part=make_transform(R, t),
        insertion=-unit(hole.axis),
        clearance=hole.radius - peg.radius,
    )


def mated_world_pose(mate: MatedPose, T_world_other: Mat4, retreat: float = 0.0) -> Mat4:
    """``T_world_part`` of the held part mated with the other part at ``T_world_other``,
    backed out ``retreat`` metres against the insertion direction (the pre-insertion pose
    when ``retreat`` > 0; the peg's tip clears the hole when ``retreat`` exceeds the shaft
    length).

    Raises:
        InvalidValue: ``T_world_other`` has NaN/inf or is not 4x4; ``retreat`` not finite.
    """
    T_other = check_finite_transform(T_world_other, f"pose T_world_other of mate {mate.mate.id}")
    T = T_other @ mate.T_other_part
    if retreat:
        T[:3, 3] -= check_finite(retreat, f"retreat from mate {mate.mate.id}") * (
            T_other[:3, :3] @ mate.insertion
        )
    return T
