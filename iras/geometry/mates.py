"""Mates: the pose of a held part relative to the part it is assembled with.

A mate (``mates`` in a part file) joins a peg feature of the held part with a hole feature of
the other part of the same shape: a ``round_peg`` into a ``round_hole``, or a ``rect_peg``
(a prismatic shaft of cross-section ``wx`` × ``wy``) into a ``rect_hole`` (a rectangular hole
or slot). In the mated configuration the peg axis runs opposite the hole axis (into the
hole), the peg's base point (where the shaft leaves the shoulder) sits on the hole's entry
point, and the peg is turned about the common axis by the mate's ``angle``: for a round mate
from the alignment of the two parts' x axes, for a rect mate from the alignment of the peg's
``x_axis`` with the hole's ``x_axis``. ``MateTM`` (Sec. VII) is ``T_other_part``; the mate
vector (insertion direction) is ``-axis_hole`` in the other part's frame.

A rect mate has physically equivalent angles (:func:`symmetry_angles`): the shaft fills the
hole alike at ``angle`` and ``angle + π`` (a rectangular section), or at every quarter turn
from ``angle`` (a square section, :data:`~iras.geometry.tolerances.SQUARE_SECTION_TOL`).
:func:`mate_alternatives` resolves each of them; the declared angle comes first and is what
:func:`mated_pose` returns. A round mate keeps its declared angle only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from iras.geometry.errors import ModelFileError, UnknownName
from iras.geometry.parts import (
    Mate,
    MateFeature,
    PartModel,
    check_mate_kinds,
    load_part,
    load_parts,
)
from iras.geometry.tolerances import SQUARE_SECTION_TOL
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
    """A mate resolved to geometry, at one of its equivalent angles.

    Attributes:
        mate: the mate.
        peg: the peg feature (held part).
        hole: the hole feature (other part).
        T_other_part: pose of the held part in the other part's frame (MateTM).
        insertion: unit insertion direction in the other part's frame (the mate vector).
        clearance: R_h - R_p (round); for a rect mate the smaller of the two per-side
            clearances ``clearances``.
        kind: ``"round"`` or ``"rect"``.
        angle: the mate angle of this configuration (rad): the declared ``mate.angle`` or,
            for an alternative of a rect mate, an equivalent one.
        symmetry_angles: the physically equivalent mate angles (rad), the declared angle
            first (:func:`symmetry_angles`); ``(mate.angle,)`` for a round mate.
        clearances: a rect mate's clearance per side along the hole's x and y axes,
            ``((Wx - ex) / 2, (Wy - ey) / 2)`` with ``ex``, ``ey`` the extents of the peg's
            section turned by ``angle`` (m); ``None`` for a round mate.
        angular_clearance: how far (rad) a centred rect peg may turn about the axis from
            ``angle`` before its corners touch the walls (:func:`rect_angular_clearance`);
            ``math.inf`` for a round mate.
    """

    mate: Mate
    peg: MateFeature
    hole: MateFeature
    T_other_part: Mat4 = field(repr=False)
    insertion: Vec3 = field(repr=False)
    clearance: float = 0.0
    kind: str = "round"
    angle: float = 0.0
    symmetry_angles: tuple[float, ...] = ()
    clearances: tuple[float, float] | None = None
    angular_clearance: float = math.inf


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


def _rect_frame(axis: Vec3, x_axis: Vec3) -> np.ndarray:
    """The right-handed frame ``[x_axis, axis × x_axis, axis]``."""
    a, x = unit(axis), unit(x_axis)
    return np.column_stack([x, np.cross(a, x), a])


def rect_extents(peg_size, angle: float) -> tuple[float, float]:
    """The extents ``(ex, ey)`` (m) along the hole's x and y axes of a peg section
    ``(wx, wy)`` whose x side is turned ``angle`` (rad) from the hole's x axis."""
    wx, wy = (float(v) for v in peg_size)
    c, s = abs(math.cos(angle)), abs(math.sin(angle))
    return c * wx + s * wy, s * wx + c * wy


def rect_clearances(peg_size, hole_size, angle: float) -> tuple[float, float]:
    """The clearances per side ``((Wx - ex) / 2, (Wy - ey) / 2)`` (m) of a centred peg
    section ``(wx, wy)`` turned ``angle`` (rad) in a hole ``(Wx, Wy)``: both positive when
    the peg fits."""
    ex, ey = rect_extents(peg_size, angle)
    return (float(hole_size[0]) - ex) / 2.0, (float(hole_size[1]) - ey) / 2.0


def rect_angular_clearance(peg_size, hole_size, angle: float) -> float:
    """How far (rad, at most π/4) a centred peg section ``(wx, wy)`` at ``angle`` (a multiple
    of a quarter turn: aligned with the hole's sides) may turn either way in the hole
    ``(Wx, Wy)`` before a corner touches a wall; 0 when it does not fit at ``angle``.

    Turned by δ, the section's extents are ``ax cos δ + ay sin δ`` and ``ax sin δ + ay cos δ``
    (``(ax, ay)`` its sides along the hole's x and y at ``angle``); each reaches its wall
    first at ``δ = atan2(B, A) - acos(C / hypot(A, B))`` for ``A cos δ + B sin δ = C``.
    """
    quarter = round(angle / (math.pi / 2.0))
    wx, wy = (float(v) for v in peg_size)
    ax, ay = (wx, wy) if quarter % 2 == 0 else (wy, wx)
    limit = math.pi / 4.0
    for a, b, c in ((ax, ay, float(hole_size[0])), (ay, ax, float(hole_size[1]))):
        if a >= c:
            return 0.0
        r = math.hypot(a, b)
        if r > c:
            limit = min(limit, math.atan2(b, a) - math.acos(c / r))
    return max(0.0, limit)


def is_square(feature: MateFeature) -> bool:
    """A rect feature whose two sides differ by less than SQUARE_SECTION_TOL."""
    return feature.size is not None and abs(feature.size[0] - feature.size[1]) < (
        SQUARE_SECTION_TOL
    )


def symmetry_angles(peg: MateFeature, angle: float) -> tuple[float, ...]:
    """The mate angles physically equivalent to ``angle`` (rad) for the peg feature ``peg``:
    ``(angle,)`` for a round peg (it keeps its declared angle), ``angle`` and ``angle + π``
    for a rect peg of rectangular section, ``angle + k·π/2`` (k = 0 … 3) for a square one.
    ``angle`` itself first, the others in (-π, π]."""
    if not peg.is_rect:
        return (float(angle),)
    n = 4 if is_square(peg) else 2
    out = [float(angle)]
    for k in range(1, n):
        a = math.remainder(angle + k * 2.0 * math.pi / n, 2.0 * math.pi)
        out.append(math.pi if a == -math.pi else a)
    return tuple(out)


def find_mate(mate_id: str) -> tuple[PartModel, Mate]:
    """The part that declares mate ``mate_id`` and the mate; raises :class:`UnknownName`."""
    known = []
    for part in load_parts().values():
        if mate_id in part.mates:
            return part, part.mates[mate_id]
        known.extend(part.mates)
    raise UnknownName("mate", mate_id, known)


def resolve_mate(
    part: PartModel, mate: Mate, other: PartModel, angle: float | None = None
) -> MatedPose:
    """Mate ``mate`` of ``part`` with ``other`` resolved at ``angle`` (the declared
    ``mate.angle`` when None; another of its :func:`symmetry_angles` for an alternative).

    Raises:
        ModelFileError: (naming ``part``'s file) ``other`` lacks the hole feature, the
            features' kinds do not match (round with rect), the peg does not fit the hole
            (R_p ≥ R_h; a rect section wider than the hole on a side at ``angle``, with the
            numbers), or the shaft is longer than the hole is deep.
    """
    mate_id = mate.id
    peg = part.mate_features[mate.feature]
    check_mate_kinds(part, mate, other)
    hole = other.mate_features[mate.other_feature]
    declared = angle is None
    angle = float(mate.angle) if declared else float(angle)
    if peg.is_rect:
        cx, cy = rect_clearances(peg.size, hole.size, angle)
        if min(cx, cy) <= 0:
            ex, ey = rect_extents(peg.size, angle)
            raise ModelFileError(
                part.path,
                f"mate {mate_id!r}: the peg section {_mm(peg.size)} mm turned "
                f"{math.degrees(angle):.1f} deg spans {_mm((ex, ey))} mm along the hole's x and "
                f"y, which does not fit the hole {_mm(hole.size)} mm (clearances "
                f"{_mm((cx, cy))} mm)",
            )
    elif peg.radius >= hole.radius:
        raise ModelFileError(
            part.path,
            f"mate {mate_id!r}: peg radius {peg.radius} m does not fit hole radius {hole.radius} m",
        )
    if peg.length > hole.length + 1e-12:
        raise ModelFileError(
            part.path,
            f"mate {mate_id!r}: shaft length {peg.length} m exceeds hole depth {hole.length} m",
        )
    if peg.is_rect:
        F_peg = _rect_frame(peg.axis, peg.x_axis)
        F_hole = _rect_frame(-hole.axis, hole.x_axis)
    else:
        F_peg = _frame(peg.axis)
        F_hole = _frame(-hole.axis)
    R = rot_axis(-hole.axis, angle) @ F_hole @ F_peg.T
    t = hole.point - R @ peg.point
    sym = symmetry_angles(peg, float(mate.angle))
    if not peg.is_rect:
        return MatedPose(
            mate=mate,
            peg=peg,
            hole=hole,
            T_other_part=make_transform(R, t),
            insertion=-unit(hole.axis),
            clearance=hole.radius - peg.radius,
            angle=angle,
            symmetry_angles=sym,
        )
    return MatedPose(
        mate=mate,
        peg=peg,
        hole=hole,
        T_other_part=make_transform(R, t),
        insertion=-unit(hole.axis),
        clearance=min(cx, cy),
        kind="rect",
        angle=angle,
        symmetry_angles=sym,
        clearances=(cx, cy),
        angular_clearance=rect_angular_clearance(peg.size, hole.size, angle),
    )


def _mm(v) -> str:
    return "[" + ", ".join(f"{float(x) * 1000:.2f}" for x in v) + "]"


def mated_pose(mate_id: str) -> MatedPose:
    """Resolve mate ``mate_id`` at its declared angle to ``T_other_part``, the insertion
    direction and clearance.

    Raises:
        UnknownName: no such mate.
        ModelFileError: the mate names a missing part or feature, pairs a round feature
            with a rect one, or the peg does not fit the hole (R_p ≥ R_h, a rect section
            wider than the hole, or the shaft is longer than the hole is deep).
    """
    part, mate = find_mate(mate_id)
    return resolve_mate(part, mate, load_part(mate.other_part))


def mate_alternatives(mate_id: str) -> list[MatedPose]:
    """The mate ``mate_id`` resolved at each of its physically equivalent angles
    (:func:`symmetry_angles`): the declared one first (:func:`mated_pose`), then the others;
    a round mate's list is its declared mated pose alone.

    Raises:
        UnknownName, ModelFileError: as :func:`mated_pose`.
    """
    part, mate = find_mate(mate_id)
    other = load_part(mate.other_part)
    first = resolve_mate(part, mate, other)
    return [first] + [resolve_mate(part, mate, other, a) for a in first.symmetry_angles[1:]]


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
