"""How each of the six actions changes the boxes of what it touches (the formulas Sec. VI
says IRAS has but does not give; derived here, documented in ``docs/uncertainty.md``).

Pure functions: boxes and ideal poses in, new boxes (and the new ideal pose) out. Every bound
of a new box comes from :func:`iras.uncertainty.bounds.bound` over the old boxes, so it holds
for every point of them (sound), under the physical assumptions stated per action:

- :func:`after_locate`: the sensor's bounds become the object's box about the measured pose.
- :func:`after_pickup`: the part's pose in the *actual* gripper frame,
  ``T_rel = T_Δg^-1 (T_w^g)^-1 T_w^{o+Δ} T_o^g``, is bounded; the parallel jaws then squeeze
  out the error along the closing axis y (the grasp point ends on the jaws' mid-plane, within
  the jaws' own centring error: Sec. VIII item 5) and, for a face grasp, the swing of the
  closing axis (the faces lie flat on the pads, by the smallest rotation, about the grasp
  point); left are the grasp point's x and z and the twist ψ about y,
  ``tan(ψ/2) = (R02 - R20) / (1 + tr R)`` (the twist of the swing-twist decomposition).
- :func:`after_putdown`: the part's world pose ``T_w^g T_Δg T_Δ (T_o^g)^-1`` is bounded; on
  the table it settles into its stable pose: its tilt goes (about a point within
  ``settle_lever`` of its origin), its twist about the vertical stays,
  ``tan(θ/2) = (R10 - R01) / (1 + tr R)`` of ``R = R_actual R_ideal^t``.
- :func:`after_fixture`: the fixture point in the actual fixture frame (eq. 12) is bounded; the
  clamp pushes the part onto its fixed jaw (the clamp's own error along the clamping axis
  k), the base plate sets its height and both set its orientation (two non-parallel contact
  pairs determine it, Sec. V); left is the error along the jaws, ``f = z × k``.
- :func:`after_unfixture`: the fixture's and the part's boxes compose into a world box, and the
  grasp that takes the part out is a pickup from it.
- :func:`after_assemble`: the peg ends within the clearance of the hole's axis, seated, turned
  about the axis as it was held (within the angular clearance for a rect mate): its box
  follows the base part's, in the base part's reference frame.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.transforms import (
    check_finite,
    check_transform,
    check_vector,
    invert,
    make_transform,
    perpendicular_basis,
    unit,
)
from iras.types import Mat4
from iras.uncertainty.bounds import bound
from iras.uncertainty.conditions import MateSetup, peg_chain
from iras.uncertainty.errors import RotationTooLarge, UncertaintyError, UnsupportedGeometry
from iras.uncertainty.expressions import (
    Expression,
    chain,
    component,
    direction,
    fixture_factor,
    fixture_inverse_factor,
    gripper_factor,
    gripper_inverse_factor,
    held_factor,
    object_factor,
    point,
    rotate,
    translate,
)
from iras.uncertainty.tolerances import CLAMP_CENTERING_ERROR, JAW_CENTERING_ERROR
from iras.uncertainty.variables import (
    FIXTURE_VARIABLES,
    GRIPPER_VARIABLES,
    HELD_VARIABLES,
    OBJECT_VARIABLES,
    Box,
    Interval,
    held_box,
    object_box,
)

#: Grasp kinds :func:`after_pickup` knows (the grasp features of ``iras.geometry.grasps``).
GRASP_KINDS = ("parallel_faces", "cylinder")

_E = np.eye(3)
_VERTICAL_TOL = 1e-9


def _ratio(n: Interval, d: Interval, what: str) -> Interval:
    """The interval of N / D for N in ``n`` and D in ``d`` with D > 0."""
    if not d[0] > 0.0:
        raise RotationTooLarge(f"{what} (1 + trace may reach 0: half a turn)", d[0], 0.0)
    q = (n[0] / d[0], n[0] / d[1], n[1] / d[0], n[1] / d[1])
    return min(q), max(q)


def _twist(n: Interval, d: Interval, what: str) -> Interval:
    """The angle interval ``2 atan(N / D)`` (a twist from quaternion parts)."""
    q = _ratio(n, d, what)
    return 2.0 * math.atan(q[0]), 2.0 * math.atan(q[1])


def _entries(c, cols: tuple[int, int, int], label: str) -> dict[tuple[int, int], Expression]:
    """Expressions of the entries ``R_ij = e_i · (chain vector cols[j])``."""
    return {
        (i, j): component(c, cols[j], _E[i], 0.0, f"{label} R{i}{j}")
        for i in range(3)
        for j in range(3)
    }


def _vee_and_trace(R: dict[tuple[int, int], Expression]) -> tuple[list[Expression], Expression]:
    """``(R21 - R12, R02 - R20, R10 - R01)`` and ``1 + tr R`` as expressions."""
    c = R[0, 0].chain
    K = c.vectors.shape[0]

    def combo(terms: list[tuple[float, tuple[int, int]]], offset: float, label: str) -> Expression:
        W = np.zeros((K, 3))
        for s, ij in terms:
            W += s * R[ij].weights
        return Expression(c, W, offset, label)

    vee = [
        combo([(1.0, (2, 1)), (-1.0, (1, 2))], 0.0, "R21 - R12"),
        combo([(1.0, (0, 2)), (-1.0, (2, 0))], 0.0, "R02 - R20"),
        combo([(1.0, (1, 0)), (-1.0, (0, 1))], 0.0, "R10 - R01"),
    ]
    return vee, combo([(1.0, (0, 0)), (1.0, (1, 1)), (1.0, (2, 2))], 1.0, "1 + trace")


def _pair(inf: np.ndarray, sup: np.ndarray, i: int) -> Interval:
    return float(inf[i]), float(sup[i])


# --- locate ------------------------------------------------------------------------------------


def after_locate(measured: Any, lower: Any, upper: Any, dz: Interval = (0.0, 0.0)) -> Box:
    """The object box after a sensor reports the pose ``measured = (x, y, θ)`` with the
    bounds ``lower``, ``upper`` (each ``(x, y, θ)``: the true pose is within them; m, rad):
    ``dx = [x_lo - x, x_hi - x]``, ``dy`` alike, ``dθ = [θ_lo - θ, θ_lo - θ + w]`` with
    ``θ_lo - θ`` wrapped to [-π, π] and the span ``w = (θ_hi - θ_lo) mod 2π`` (bounds that
    straddle ±π are read the short way round), ``dz`` the table's (default exactly 0). The
    ideal pose becomes the measured one (its rotation is the pose class's, which the caller
    knows).

    Raises:
        InvalidValue: not three finite numbers each.
        InvalidInterval: a lower bound above an upper one.
    """
    m = check_vector(measured, "measured (x, y, theta)")
    lo = check_vector(lower, "lower bounds (x, y, theta)")
    hi = check_vector(upper, "upper bounds (x, y, theta)")
    t0 = math.remainder(float(lo[2] - m[2]), 2.0 * math.pi)
    span = float(hi[2] - lo[2]) % (2.0 * math.pi)
    box = object_box(
        dx=(lo[0] - m[0], hi[0] - m[0]),
        dy=(lo[1] - m[1], hi[1] - m[1]),
        dz=dz,
        dtheta=(t0, t0 + span),
    )
    return box


# --- pickup ------------------------------------------------------------------------------------


def after_pickup(
    T_world_object: Mat4,
    obj: Box,
    T_part_tcp: Mat4,
    grip: Box,
    grasp_kind: str = "parallel_faces",
    jaw_centering: float = JAW_CENTERING_ERROR,
) -> Box:
    """The held box after picking up the object (module docstring).

    Args:
        T_world_object: the object's ideal pose (world).
        obj: its box (world frame, :data:`OBJECT_VARIABLES`).
        T_part_tcp: the grasp (y the closing axis).
        grip: the gripper's box at the pickup (:data:`GRIPPER_VARIABLES`).
        grasp_kind: ``"parallel_faces"`` (the jaws align the faces: only the twist about y
            stays) or ``"cylinder"`` (a line contact: the rotation is kept within a bound,
            enclosed conservatively, see ``docs/uncertainty.md``).
        jaw_centering: half-width (m) of the grasp point's distance from the jaws' mid-plane
            once they close.

    Returns:
        A box over :data:`HELD_VARIABLES`.

    Raises:
        MissingVariables: a box lacks a variable.
        RotationTooLarge: the relative rotation may reach the bounds' limits.
        InvalidValue: bad transforms, an unknown grasp kind, a negative centring error.
    """
    T_wo = check_transform(T_world_object, "T_world_object of the pickup")
    T_pt = check_transform(T_part_tcp, "T_part_tcp of the pickup")
    jaw = check_finite(jaw_centering, "jaw centring error")
    if jaw < 0 or grasp_kind not in GRASP_KINDS:
        raise InvalidValue("pickup model", (grasp_kind, jaw), f"kinds {GRASP_KINDS}, error >= 0")
    box = obj.select(OBJECT_VARIABLES, "object box").merge(
        grip.select(GRIPPER_VARIABLES, "gripper box")
    )
    c = chain(
        gripper_inverse_factor(),
        invert(T_wo @ T_pt),
        object_factor(T_wo),
        T_pt,
        vectors=[point([0, 0, 0]), direction(_E[0]), direction(_E[1]), direction(_E[2])],
        label="part-attached TCP frame in the actual gripper frame",
    )
    R = _entries(c, (1, 2, 3), "T_rel")
    vee, trace1 = _vee_and_trace(R)
    exprs = [
        component(c, 0, _E[0], label="hx"),
        component(c, 0, _E[2], label="hz"),
        vee[1],
        trace1,
    ]
    inf, sup = bound(exprs, box, "pickup propagation")
    hx, hz, n_y, d = (_pair(inf, sup, i) for i in range(4))
    if grasp_kind == "parallel_faces":
        psi = _twist(n_y, d, "relative rotation at pickup")
        return held_box(hx=hx, hy=jaw, hz=hz, hry=psi)
    a, b = _cylinder_rotation_bounds(d)
    return held_box(hx=hx, hy=jaw, hz=hz, hrx=a, hry=b, hrz=a)


def _cylinder_rotation_bounds(d: Interval) -> tuple[float, float]:
    """Half-widths ``(α = γ, β)`` (rad) of the XYZ angles of any rotation within
    ``Ψ = Φ + asin(2 sin(Φ/2))`` of the identity, Φ the relative rotation's angle bound from
    ``1 + tr R >= d_lo`` (``cos Φ = (tr - 1) / 2``) and the second term the jaws' correction
    bound; every entry of such a rotation is off the identity's by at most
    ``b = sin Ψ + (1 - cos Ψ) / 2``, its diagonal at least cos Ψ, so
    ``|β| <= asin b`` and ``|α|, |γ| <= atan(b / cos Ψ)``."""
    phi = math.acos(max(-1.0, min(1.0, (d[0] - 2.0) / 2.0)))
    psi = phi + math.asin(min(1.0, 2.0 * math.sin(phi / 2.0)))
    b = math.sin(psi) + (1.0 - math.cos(psi)) / 2.0
    if not (psi < math.pi / 2.0 and b < 1.0):
        raise RotationTooLarge("rotation of a cylinder grasp", psi, math.pi / 2.0)
    return math.atan(b / math.cos(psi)), math.asin(b)


# --- putdown -----------------------------------------------------------------------------------


def after_putdown(
    T_world_tcp: Mat4,
    held: Box,
    grip: Box,
    T_part_tcp: Mat4,
    settle_lever: float = 0.0,
    table_dz: Interval = (0.0, 0.0),
) -> tuple[Mat4, Box]:
    """The object box on the table after putting the held part down with the TCP at
    (ideal) ``T_world_tcp`` (module docstring).

    Args:
        T_world_tcp: the TCP's ideal pose at release.
        held: the held box (:data:`HELD_VARIABLES`).
        grip: the gripper's box at the putdown.
        T_part_tcp: the grasp.
        settle_lever: the largest distance (m) of the point the part tips about as it
            settles from its origin (0: it settles about its origin).
        table_dz: the table's height error at the spot (m).

    Returns:
        ``(T_world_object, box)``: the ideal pose ``T_world_tcp T_part_tcp^-1`` (a stable
        pose when the plan's is) and the object box (world frame).

    Raises:
        RotationTooLarge: the part's rotation error may reach half a turn.
    """
    T_wt = check_transform(T_world_tcp, "T_world_tcp of the putdown")
    T_pt = check_transform(T_part_tcp, "T_part_tcp of the putdown")
    lever = check_finite(settle_lever, "settle lever")
    T_wo = T_wt @ invert(T_pt)
    R_id = T_wo[:3, :3]
    box = held.select(HELD_VARIABLES, "held box").merge(
        grip.select(GRIPPER_VARIABLES, "gripper box")
    )
    c = chain(
        T_wt,
        gripper_factor(),
        held_factor(),
        invert(T_pt),
        vectors=[point([0, 0, 0]), *(direction(R_id.T @ _E[j]) for j in range(3))],
        label="part in the world at the putdown",
    )
    R = _entries(c, (1, 2, 3), "R_err")
    vee, trace1 = _vee_and_trace(R)
    p0 = T_wo[:3, 3]
    exprs = [
        component(c, 0, _E[0], -float(p0[0]), "dx"),
        component(c, 0, _E[1], -float(p0[1]), "dy"),
        vee[2],
        trace1,
        R[2, 2],
    ]
    inf, sup = bound(exprs, box, "putdown propagation")
    theta = _twist(_pair(inf, sup, 2), _pair(inf, sup, 3), "rotation at the putdown")
    tilt = math.acos(max(-1.0, min(1.0, float(inf[4]))))
    slack = 2.0 * abs(lever) * math.sin(tilt / 2.0)
    return T_wo, object_box(
        dx=(float(inf[0]) - slack, float(sup[0]) + slack),
        dy=(float(inf[1]) - slack, float(sup[1]) + slack),
        dz=table_dz,
        dtheta=theta,
    )


# --- fixture and unfixture ---------------------------------------------------------------------


def after_fixture(
    T_fixture_part_placed: Mat4,
    T_fixture_part_fixtured: Mat4,
    T_part_tcp: Mat4,
    fixture_point: Any,
    clamping_axis: Any,
    held: Box,
    grip: Box,
    fix: Box,
    clamp_centering: float = CLAMP_CENTERING_ERROR,
    clamp_rotation: float = 0.0,
) -> Box:
    """The part's object box relative to the actual fixture frame after the clamp closes on
    it (module docstring); its ideal pose is ``T_fixture_part_fixtured`` (FTm).

    Args:
        T_fixture_part_placed: PTm in the fixture frame (where the gripper sets it down).
        T_fixture_part_fixtured: FTm in the fixture frame.
        T_part_tcp: the grasp.
        fixture_point: P_o (part frame) of eq. 12 (:func:`~iras.uncertainty.conditions.fixture_point_of`).
        clamping_axis: k (fixture frame, horizontal).
        held, grip, fix: the held, gripper and fixture boxes at the placement.
        clamp_centering: half-width (m) of the clamp's own error along k.
        clamp_rotation: half-width (rad) of the clamp's own rotation error about the vertical
            (about the fixture point).

    Raises:
        UnsupportedGeometry: a clamping axis that is not horizontal.
    """
    T_fp = check_transform(T_fixture_part_placed, "T_fixture_part of the placement")
    T_ff = check_transform(T_fixture_part_fixtured, "T_fixture_part fixtured")
    T_pt = check_transform(T_part_tcp, "T_part_tcp of the fixture")
    P = check_vector(fixture_point, "fixture point")
    k = unit(check_vector(clamping_axis, "clamping axis", nonzero=True))
    a_err = abs(check_finite(clamp_centering, "clamp centring error"))
    r = abs(check_finite(clamp_rotation, "clamp rotation error"))
    if abs(k[2]) > _VERTICAL_TOL:
        raise UnsupportedGeometry("clamping axis", f"{k.tolist()} is not horizontal")
    f = unit(np.cross(_E[2], k))
    box = held.select(HELD_VARIABLES, "held box").merge(
        grip.select(GRIPPER_VARIABLES, "gripper box"),
        fix.select(FIXTURE_VARIABLES, "fixture box"),
    )
    c = chain(
        fixture_inverse_factor(),
        T_fp @ T_pt,
        gripper_factor(),
        held_factor(),
        invert(T_pt),
        vectors=[point(P)],
        label="fixture point in the actual fixture frame",
    )
    P_ff = T_ff[:3, :3] @ P + T_ff[:3, 3]
    inf, sup = bound([component(c, 0, f, -float(f @ P_ff), "along the jaws")], box, "fixture")
    b = (float(inf[0]), float(sup[0]))
    lever = T_ff[:3, 3] - P_ff
    slack = 2.0 * math.sin(r / 2.0) * math.hypot(float(lever[0]), float(lever[1]))
    out = {}
    for axis, name in ((0, "dx"), (1, "dy")):
        corners = [ai * k[axis] + bi * f[axis] for ai in (-a_err, a_err) for bi in b]
        out[name] = (min(corners) - slack, max(corners) + slack)
    return object_box(dx=out["dx"], dy=out["dy"], dz=0.0, dtheta=r)


def fixtured_world_box(
    T_world_fixture: Mat4, T_fixture_part: Mat4, object_in_fixture: Box, fix: Box
) -> tuple[Mat4, Box]:
    """A fixtured part's world pose and world object box: ``T_w^f T_Δf O(T_fixture_part)``;
    ``dθ = dθf + dθ`` (both about the vertical), the translations bounded.

    Raises:
        UnsupportedGeometry: the fixture's z axis is not vertical.
    """
    T_wf = check_transform(T_world_fixture, "T_world_fixture")
    T_fo = check_transform(T_fixture_part, "T_fixture_part")
    if abs(T_wf[2, 2] - 1.0) > _VERTICAL_TOL:
        raise UnsupportedGeometry("fixture", f"its z axis {T_wf[:3, 2].tolist()} is not vertical")
    box = object_in_fixture.select(OBJECT_VARIABLES, "object box").merge(
        fix.select(FIXTURE_VARIABLES, "fixture box")
    )
    c = chain(
        T_wf,
        fixture_factor(),
        object_factor(T_fo),
        vectors=[point([0, 0, 0])],
        label="fixtured part's origin in the world",
    )
    T_wo = T_wf @ T_fo
    exprs = [component(c, 0, _E[i], -float(T_wo[i, 3]), f"d{'xyz'[i]}") for i in range(3)]
    inf, sup = bound(exprs, box, "fixtured part in the world")
    t1, t2 = box.interval("dtheta"), box.interval("dthetaf")
    return T_wo, object_box(
        dx=_pair(inf, sup, 0),
        dy=_pair(inf, sup, 1),
        dz=_pair(inf, sup, 2),
        dtheta=(t1[0] + t2[0], t1[1] + t2[1]),
    )


def after_unfixture(
    T_world_fixture: Mat4,
    T_fixture_part: Mat4,
    object_in_fixture: Box,
    fix: Box,
    T_part_tcp: Mat4,
    grip: Box,
    grasp_kind: str = "parallel_faces",
    jaw_centering: float = JAW_CENTERING_ERROR,
) -> Box:
    """The held box after unfixture (grasp the fixtured part, open the clamp): a pickup
    (:func:`after_pickup`) from the part's world box (:func:`fixtured_world_box`)."""
    T_wo, world = fixtured_world_box(T_world_fixture, T_fixture_part, object_in_fixture, fix)
    return after_pickup(T_wo, world, T_part_tcp, grip, grasp_kind, jaw_centering)


# --- assemble ----------------------------------------------------------------------------------


def after_assemble(setup: MateSetup, box: Box) -> tuple[Mat4, Box]:
    """The mated peg's object box after assembly, in the reference frame of the base part's
    box (module docstring).

    The peg's axis ends within the clearance of the hole's (a box ±c about it, ±c_x, ±c_y for a
    rect mate), seated, its twist about the axis the one it had when held (bounded over
    ``box`` from the swing-twist formula ``tan(τ/2) = a · vee(R) / (1 + tr R)``,
    ``R = R_peg_actual R_peg_ideal^t`` in the base frame), clipped to the angular clearance
    for a rect mate. The base part's box then carries it: the peg's origin is bounded through
    ``O(T_ref_base) T_base_hole Trans(mx, my) Rz(τ) T_hole_peg``, ``dθ = dθ_base ± τ``.

    Args:
        setup: the mate, the base's ideal pose in its reference frame, the grasp.
        box: the boxes at the assembly: the base's object box, the fixture's (when
            ``setup.in_fixture``), the gripper's and the held box, merged.

    Returns:
        ``(T_ref_peg, peg box)``.

    Raises:
        UnsupportedGeometry: the hole axis is not vertical in the reference frame.
        UncertaintyError: a rect peg whose twist may not fit the angular clearance at all.
    """
    mate = setup.mate
    hole = mate.hole
    a = unit(hole.axis)
    s = float((setup.T_ref_base[:3, :3] @ a)[2])
    if abs(abs(s) - 1.0) > _VERTICAL_TOL:
        raise UnsupportedGeometry("mated part", f"the hole axis {a.tolist()} is not vertical")
    R_bp = mate.T_other_part[:3, :3]
    c = peg_chain(setup, [direction(R_bp.T @ _E[j]) for j in range(3)])
    R = _entries(c, (0, 1, 2), "R_err")
    vee, trace1 = _vee_and_trace(R)
    W = sum((a[i] * vee[i].weights for i in range(3)), np.zeros((3, 3)))
    inf, sup = bound([Expression(c, W, 0.0, "a . vee"), trace1], box, "assemble propagation")
    tau = _twist(_pair(inf, sup, 0), _pair(inf, sup, 1), "peg's twist at the assembly")
    if mate.kind == "rect" and hole.x_axis is not None:
        ac = float(mate.angular_clearance)
        tau = (max(tau[0], -ac), min(tau[1], ac))
        if tau[0] > tau[1]:
            raise UncertaintyError(f"the peg's twist {tau} cannot fit the angular clearance {ac}")
        cx, cy = mate.clearances or (mate.clearance, mate.clearance)
        u, v = unit(hole.x_axis), np.cross(a, unit(hole.x_axis))
    else:
        cx = cy = float(mate.clearance)
        u, v = perpendicular_basis(a)
    T_bh = make_transform(np.column_stack([u, v, a]), hole.point)
    T_hp = invert(T_bh) @ mate.T_other_part
    c2 = chain(
        object_factor(setup.T_ref_base),
        T_bh,
        translate(("mx", "my")),
        rotate("mtau", "z"),
        T_hp,
        vectors=[point([0, 0, 0])],
        label="mated peg's origin in the reference frame",
    )
    T_rp = setup.T_ref_base @ mate.T_other_part
    base = box.select(OBJECT_VARIABLES, "base part's box")
    b2 = base.merge(Box.from_intervals({"mx": cx, "my": cy, "mtau": tau}))
    exprs = [component(c2, 0, _E[i], -float(T_rp[i, 3]), f"d{'xyz'[i]}") for i in range(3)]
    inf, sup = bound(exprs, b2, "mated peg")
    t = base.interval("dtheta")
    st = (s * tau[0], s * tau[1]) if s > 0 else (s * tau[1], s * tau[0])
    return T_rp, object_box(
        dx=_pair(inf, sup, 0),
        dy=_pair(inf, sup, 1),
        dz=_pair(inf, sup, 2),
        dtheta=(t[0] + st[0], t[1] + st[1]),
    )
