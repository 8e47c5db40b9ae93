"""The success conditions of pickup, fixture and assemble as expressions in the uncertainty
variables (paper Sec. VI, eq. 11-15), and their check over a box (Sec. VIII).

Every condition is a set of expressions E (:mod:`iras.uncertainty.expressions`) with
constants, of the forms ``C < E`` and ``E < C``; it is *guaranteed* over a box when for every
expression ``lo < inf E`` and ``sup E < hi`` (bounds from :mod:`iras.uncertainty.bounds`).
:func:`check` says whether it is, with the bounds and the margins.

- **pickup** (eq. 11): the grasp point ``P_o`` (the TCP origin of the ideal grasp, in the part
  frame) in the actual gripper frame, ``P_g = (T_w^g T_Δg)^-1 T_w^{o+Δ} P_o``;
  ``-ε < [0 1 0 0] P_g < ε`` with ``ε = (ω_g - ω_o) / 2``, ω_g the pre-grasp opening and
  ω_o the grasp width. Variables: object and gripper.
- **fixture** (eq. 12-13): the fixture point ``P_o`` (the point of the part midway between
  its clamped faces, on the fixture's datum) in the actual fixture frame at the placement
  pose, ``P_f = T_Δf^-1 T_f^o T_o^g T_Δg T_Δ (T_o^g)^-1 P_o`` (the paper's eq. 12 with the
  gripper's own error ``T_Δg`` at the fixture added; a zero gripper box gives eq. 12). The
  clamp is a vise: its fixed jaw face is the plane ``k · x = d`` (k the clamping axis), the
  moving one opens to ``d + ω_f``. Both contact points lie between the open jaws when
  ``ω_o / 2 < k · P_f - d < ω_f - ω_o / 2``, i.e. eq. 13's ``-ε < Y - ω_f / 2 < ε`` with
  ``ε = (ω_f - ω_o) / 2`` measured from the jaws' mid-plane. Variables: fixture, gripper,
  held.
- **round peg in hole** (eq. 14-15): ``|C_h - C_p| < R_h - R_p``, |·| the distance
  perpendicular to the hole axis, in the frame of the actual hole part. ``C_p`` is the peg's
  base point (and, by default, also its tip: the sim's contact model checks both) carried by
  eq. 15 with the gripper's error added; ``C_h`` the hole's entry point. The norm is not of
  the form ``E < C``; it is enclosed by ``n_k · (C_p - C_h) < (R_h - R_p) cos(π / K)`` for
  ``K`` directions ``n_k`` evenly spread in the hole's cross-section: every lateral vector d
  is within ``π / K`` of some ``n_k``, so ``|d| cos(π / K) <= n_k · d``, and the K
  inequalities imply eq. 14 (they are sufficient, ``1 - cos(π / K)`` stricter: 1.9 % for the
  default 16). Variables: object (the base part relative to its reference frame), fixture
  (when the base part is fixtured), gripper, held.
- **rect peg in hole**: the twist of the peg's ``x_axis`` about the hole axis (the angle of
  its projection from the ideal direction ``u0``) within an allowance δ ≤ the angular
  clearance, as the two linear inequalities ``Y cos δ - X sin δ < 0`` and
  ``-Y cos δ - X sin δ < 0`` (``X = u0 · d``, ``Y = (a × u0) · d``, d the peg's actual x
  axis: the cone of half-angle δ about u0), and the lateral error of the peg's base point and
  tip along the hole's x and y within the per-side clearances left at twist δ:
  ``(W - e_max(δ)) / 2`` with ``e_max`` the section's largest extent over twists within
  ±δ (:func:`max_rect_extents`). So every point of the box has a twist below δ and lateral
  errors within the clearances at its twist: the sim's rect contact model fits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.cell import FixtureInstance
from iras.geometry.fixture_pose import FixturePose
from iras.geometry.grasps import Grasp
from iras.geometry.mates import MatedPose, rect_extents
from iras.geometry.transforms import (
    check_finite,
    check_transform,
    check_vector,
    invert,
    perpendicular_basis,
    unit,
)
from iras.types import FloatArray, Mat4
from iras.uncertainty.bounds import ExpressionSet, bound
from iras.uncertainty.expressions import (
    Chain,
    Expression,
    chain,
    component,
    direction,
    evaluate,
    fixture_inverse_factor,
    gripper_factor,
    gripper_inverse_factor,
    held_factor,
    object_factor,
    object_inverse_factor,
    point,
)
from iras.uncertainty.tolerances import RECT_TWIST_SHARE, ROUND_MATE_DIRECTIONS
from iras.uncertainty.variables import Box


@dataclass(frozen=True, eq=False)
class Condition:
    """A success condition: expressions with constants ``lo < E < hi`` (``-inf``/``inf``
    for a side that is absent).

    Attributes:
        action: ``"pickup"``, ``"fixture"`` or ``"assemble"``.
        equation: the paper's equation (``"11"``, ``"13"``, ``"14"``) or ``"rect"``.
        expressions: the expressions E.
        lo: the constants C of ``C < E``.
        hi: the constants C of ``E < C``.
        prepared: the expressions prepared for :func:`bound`.
        variables: the variables the condition uses, sorted.
    """

    action: str
    equation: str
    expressions: tuple[Expression, ...]
    lo: FloatArray = field(repr=False)
    hi: FloatArray = field(repr=False)
    prepared: ExpressionSet = field(init=False, repr=False)
    variables: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        n = len(self.expressions)
        lo, hi = np.asarray(self.lo, dtype=float), np.asarray(self.hi, dtype=float)
        if lo.shape != (n,) or hi.shape != (n,) or np.isnan(lo).any() or np.isnan(hi).any():
            raise InvalidValue(f"constants of the {self.action} condition", (lo, hi), "shape")
        lo.setflags(write=False)
        hi.setflags(write=False)
        prepared = ExpressionSet.of(self.expressions)
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "prepared", prepared)
        object.__setattr__(self, "variables", prepared.variables)

    @property
    def labels(self) -> list[str]:
        """Each expression's label."""
        return [e.label for e in self.expressions]

    def values(self, points: Any, names: tuple[str, ...] | None = None) -> FloatArray:
        """The expressions at points ``(N, len(names))`` (``names`` default
        :attr:`variables`): ``(N, len(expressions))``."""
        return evaluate(self.expressions, names or self.variables, points)

    def holds_at(self, points: Any, names: tuple[str, ...] | None = None) -> np.ndarray:
        """Mask ``(N,)``: the condition holds at each point (``lo < E < hi`` for all E)."""
        v = self.values(points, names)
        return np.all((v > self.lo) & (v < self.hi), axis=1)


@dataclass(frozen=True, eq=False)
class CheckResult:
    """A condition checked over a box.

    Attributes:
        condition: the condition.
        holds: every expression's bounds are within its constants: success is guaranteed.
        inf: the sound lower bound of each expression.
        sup: the sound upper bound of each expression.
        margin: per expression, ``min(inf - lo, hi - sup)`` (positive where it holds; in
            the expression's unit, m for all but the rect twist).
    """

    condition: Condition
    holds: bool
    inf: FloatArray = field(repr=False)
    sup: FloatArray = field(repr=False)
    margin: FloatArray = field(repr=False)

    @property
    def worst(self) -> str:
        """The label of the expression with the smallest margin."""
        return self.condition.expressions[int(np.argmin(self.margin))].label

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: action, equation, holds, the worst expression and its margin."""
        i = int(np.argmin(self.margin))
        return {
            "action": self.condition.action,
            "equation": self.condition.equation,
            "holds": self.holds,
            "worst": self.condition.expressions[i].label,
            "margin": float(self.margin[i]),
            "inf": float(self.inf[i]),
            "sup": float(self.sup[i]),
        }


def check(condition: Condition, box: Box) -> CheckResult:
    """Bound every expression of ``condition`` over ``box`` and compare with its constants.

    Raises:
        MissingVariables: the box lacks a variable the condition uses.
        RotationTooLarge: an angle interval of a full turn or more.
    """
    inf, sup = bound(condition.prepared, box, f"{condition.action} condition")
    margin = np.minimum(inf - condition.lo, condition.hi - sup)
    return CheckResult(condition, bool(margin.min() > 0.0), inf, sup, margin)


# --- pickup (eq. 11) ---------------------------------------------------------------------------


def pickup_condition(
    T_world_object: Mat4, T_part_tcp: Mat4, width: float, pregrasp_opening: float
) -> Condition:
    """Eq. 11 for picking up an object at (ideal) ``T_world_object`` with the grasp
    ``T_part_tcp`` (y the closing axis), grasp width ω_o = ``width`` and pre-grasp opening
    ω_g = ``pregrasp_opening`` (m). Variables: object, gripper.

    Raises:
        InvalidValue: a transform that is not rigid, a width not positive, an opening not
            wider than the width.
    """
    T_wo = check_transform(T_world_object, "T_world_object of the pickup")
    T_pt = check_transform(T_part_tcp, "T_part_tcp of the pickup")
    w = check_finite(width, "grasp width", positive=True)
    og = check_finite(pregrasp_opening, "pre-grasp opening", positive=True)
    if og <= w:
        raise InvalidValue("pre-grasp opening", og, f"must exceed the grasp width {w}")
    eps = (og - w) / 2.0
    c = chain(
        gripper_inverse_factor(),
        invert(T_wo @ T_pt),
        object_factor(T_wo),
        vectors=[point(T_pt[:3, 3])],
        label="grasp point in the actual gripper frame",
    )
    e = component(c, 0, [0.0, 1.0, 0.0], label="y of the grasp point in the gripper (eq. 11)")
    return Condition("pickup", "11", (e,), np.array([-eps]), np.array([eps]))


def pickup_condition_for(T_world_object: Mat4, grasp: Grasp) -> Condition:
    """:func:`pickup_condition` for a :class:`~iras.geometry.grasps.Grasp`."""
    return pickup_condition(T_world_object, grasp.T_part_tcp, grasp.width, grasp.pregrasp_opening)


# --- fixture (eq. 12-13) -----------------------------------------------------------------------


def fixture_condition(
    T_fixture_part_placed: Mat4,
    T_part_tcp: Mat4,
    fixture_point: Any,
    clamping_axis: Any,
    fixed_jaw_offset: float,
    opening: float,
    width: float,
) -> Condition:
    """Eq. 12-13 for setting the held part down in the open clamp.

    Args:
        T_fixture_part_placed: the ideal placement pose (PTm) in the fixture frame.
        T_part_tcp: the grasp holding the part.
        fixture_point: P_o, the point of the part (part frame, m) midway between the faces
            the jaws clamp (:func:`fixture_point_of`).
        clamping_axis: k, unit, fixture frame: from the fixed jaw towards the moving one.
        fixed_jaw_offset: d, with the fixed jaw face the plane ``k · x = d`` (m).
        opening: ω_f, the jaw opening at placement (m).
        width: ω_o, the part's extent between the jaws (m).

    Raises:
        InvalidValue: bad transforms or vectors, widths not positive, ω_f <= ω_o.
    """
    T_fp = check_transform(T_fixture_part_placed, "T_fixture_part of the placement")
    T_pt = check_transform(T_part_tcp, "T_part_tcp of the fixture")
    P = check_vector(fixture_point, "fixture point")
    k = unit(check_vector(clamping_axis, "clamping axis", nonzero=True))
    d = check_finite(fixed_jaw_offset, "fixed jaw offset")
    wf = check_finite(opening, "clamp opening", positive=True)
    wo = check_finite(width, "part width between the jaws", positive=True)
    if wf <= wo:
        raise InvalidValue("clamp opening", wf, f"must exceed the part's width {wo}")
    c = chain(
        fixture_inverse_factor(),
        T_fp @ T_pt,
        gripper_factor(),
        held_factor(),
        invert(T_pt),
        vectors=[point(P)],
        label="fixture point in the actual fixture frame",
    )
    e = component(c, 0, k, -d, label="fixture point from the fixed jaw along k (eq. 13)")
    return Condition("fixture", "13", (e,), np.array([wo / 2.0]), np.array([wf - wo / 2.0]))


def fixture_point_of(pose: FixturePose, fixture: FixtureInstance) -> FloatArray:
    """P_o of eq. 12 (part frame, m): the fixture's datum moved along the clamping axis to
    the mid-plane between the jaws at the fixtured pose, expressed in the part frame."""
    model = fixture.model
    k = unit(model.clamping_axis)
    jaw = model.fixed_jaw
    d = model.offsets[jaw.id] if jaw is not None else 0.0
    datum = np.asarray(model.datum, dtype=float)
    P_fixture = datum + (d + pose.width / 2.0 - float(k @ datum)) * k
    T = invert(np.asarray(pose.T_fixture_part, dtype=float))
    return T[:3, :3] @ P_fixture + T[:3, 3]


def fixture_condition_for(pose: FixturePose, fixture: FixtureInstance, grasp: Grasp) -> Condition:
    """:func:`fixture_condition` for a solved :class:`~iras.geometry.fixture_pose.FixturePose`
    in ``fixture`` held with ``grasp`` (placement PTm, opening = ``open_opening``)."""
    model = fixture.model
    jaw = model.fixed_jaw
    T_fp = invert(fixture.T_world_fixture) @ np.asarray(pose.T_world_placed, dtype=float)
    return fixture_condition(
        T_fp,
        grasp.T_part_tcp,
        fixture_point_of(pose, fixture),
        model.clamping_axis,
        model.offsets[jaw.id] if jaw is not None else 0.0,
        pose.open_opening,
        pose.width,
    )


# --- assemble (eq. 14-15 and the rect mate) ----------------------------------------------------


@dataclass(frozen=True, eq=False)
class MateSetup:
    """What an assemble action's uncertainty depends on.

    Attributes:
        mate: the mate at the equivalent angle assembled (``T_other_part`` = T_base_peg).
        T_ref_base: the base part's ideal pose in the reference frame of its object box (the
            fixture frame when ``in_fixture``, else the world).
        T_peg_tcp: the grasp holding the peg (TCP in the peg's frame).
        in_fixture: the base part is fixtured: the fixture's variables enter.
    """

    mate: MatedPose
    T_ref_base: Mat4 = field(repr=False)
    T_peg_tcp: Mat4 = field(repr=False)
    in_fixture: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "T_ref_base", check_transform(self.T_ref_base, "T_ref_base"))
        object.__setattr__(self, "T_peg_tcp", check_transform(self.T_peg_tcp, "T_peg_tcp"))


def peg_chain(setup: MateSetup, vectors: Any, label: str = "") -> Chain:
    """A chain carrying peg-frame ``vectors`` into the actual base part's frame:
    ``O^-1 [T_Δf^-1] T_ref_base T_base_peg T_peg_tcp T_Δg T_Δ T_peg_tcp^-1`` (eq. 15 in the
    actual rather than the ideal base frame; the gripper aims at the believed base pose)."""
    T_target = setup.T_ref_base @ setup.mate.T_other_part @ setup.T_peg_tcp
    return chain(
        object_inverse_factor(setup.T_ref_base),
        fixture_inverse_factor() if setup.in_fixture else [],
        T_target,
        gripper_factor(),
        held_factor(),
        invert(setup.T_peg_tcp),
        vectors=vectors,
        label=label or "peg in the actual base part's frame",
    )


def _peg_points(setup: MateSetup, include_tip: bool) -> list[FloatArray]:
    peg = setup.mate.peg
    base = np.asarray(peg.point, dtype=float)
    pts = [point(base)]
    if include_tip:
        pts.append(point(base + peg.length * unit(peg.axis)))
    return pts


def round_mate_condition(
    setup: MateSetup, directions: int = ROUND_MATE_DIRECTIONS, include_tip: bool = True
) -> Condition:
    """Eq. 14-15 (module docstring) for a round mate: ``directions`` half-planes per peg
    point (base, and tip when ``include_tip``).

    Raises:
        InvalidValue: not a round mate, fewer than 4 directions.
    """
    mate = setup.mate
    if mate.kind != "round":
        raise InvalidValue("mate kind", mate.kind, "round_mate_condition needs a round mate")
    if int(directions) < 4:
        raise InvalidValue("directions", directions, "at least 4")
    K = int(directions)
    hole = mate.hole
    u, v = perpendicular_basis(unit(hole.axis))
    c = peg_chain(setup, _peg_points(setup, include_tip))
    h = np.asarray(hole.point, dtype=float)
    limit = mate.clearance * math.cos(math.pi / K)
    exprs = []
    for k_pt, name in enumerate(("base", "tip")[: c.vectors.shape[0]]):
        for j in range(K):
            a = 2.0 * math.pi * j / K
            n = math.cos(a) * u + math.sin(a) * v
            exprs.append(
                component(
                    c, k_pt, n, -float(n @ h), label=f"peg {name} off the hole axis at {j}/{K} turn"
                )
            )
    m = len(exprs)
    return Condition("assemble", "14", tuple(exprs), np.full(m, -np.inf), np.full(m, limit))


def max_rect_extents(peg_size: Any, angle: float, delta: float) -> tuple[float, float]:
    """The largest extents ``(ex, ey)`` (m) along the hole's x and y of a peg section
    ``(wx, wy)`` turned by any angle in ``[angle - delta, angle + delta]`` (rad).

    ``ex(φ) = |cos φ| wx + |sin φ| wy`` has its local maxima where ``tan|φ| = wy / wx`` in
    each quadrant (its kinks at the axes are minima), ``ey`` where ``tan|φ| = wx / wy``: the
    maximum over the interval is at an end or at one of those points inside it.
    """
    wx, wy = (float(x) for x in peg_size)
    lo, hi = angle - delta, angle + delta
    b = math.atan2(wy, wx)
    cands = [lo, hi]
    for q in range(-4, 5):
        for phi in (
            q * math.pi + b,
            q * math.pi - b,
            q * math.pi + math.pi / 2 - b,
            q * math.pi - math.pi / 2 + b,
        ):
            if lo < phi < hi:
                cands.append(phi)
    ex = max(rect_extents((wx, wy), p)[0] for p in cands)
    ey = max(rect_extents((wx, wy), p)[1] for p in cands)
    return ex, ey


def rect_mate_condition(
    setup: MateSetup, twist_allowance: float | None = None, include_tip: bool = True
) -> Condition:
    """The rect mate's condition (module docstring): twist within ``twist_allowance`` (rad,
    default :data:`~iras.uncertainty.tolerances.RECT_TWIST_SHARE` of the angular clearance)
    and the lateral error of the peg's base (and tip) along the hole's x and y within the
    per-side clearances left at that twist.

    Raises:
        InvalidValue: not a rect mate; an allowance outside ``[0, angular_clearance]``.
    """
    mate = setup.mate
    peg_x, hole_x = mate.peg.x_axis, mate.hole.x_axis
    if (
        mate.kind != "rect"
        or mate.peg.size is None
        or mate.hole.size is None
        or peg_x is None
        or hole_x is None
    ):
        raise InvalidValue("mate kind", mate.kind, "rect_mate_condition needs a rect mate")
    ac = float(mate.angular_clearance)
    delta = RECT_TWIST_SHARE * ac if twist_allowance is None else float(twist_allowance)
    if not (0.0 <= delta <= ac) or not math.isfinite(delta):
        raise InvalidValue("twist allowance", delta, f"must be within [0, {ac}] rad")
    hole = mate.hole
    a = unit(hole.axis)
    hx = unit(hole_x)
    hy = np.cross(a, hx)
    u0 = np.asarray(mate.T_other_part)[:3, :3] @ unit(peg_x)
    w0 = np.cross(a, u0)
    vecs = [*_peg_points(setup, include_tip), direction(unit(peg_x))]
    c = peg_chain(setup, vecs)
    ex, ey = max_rect_extents(mate.peg.size, mate.angle, delta)
    cx, cy = (mate.hole.size[0] - ex) / 2.0, (mate.hole.size[1] - ey) / 2.0
    h = np.asarray(hole.point, dtype=float)
    exprs, lo, hi = [], [], []
    n_pts = len(vecs) - 1
    for k_pt, name in enumerate(("base", "tip")[:n_pts]):
        for axis, lim, tag in ((hx, cx, "x"), (hy, cy, "y")):
            exprs.append(component(c, k_pt, axis, -float(axis @ h), f"peg {name} off along {tag}"))
            lo.append(-lim)
            hi.append(lim)
    cd, sd = math.cos(delta), math.sin(delta)
    for sgn, tag in ((1.0, "+"), (-1.0, "-")):
        exprs.append(component(c, n_pts, sgn * cd * w0 - sd * u0, 0.0, f"twist {tag} side"))
        lo.append(-np.inf)
        hi.append(0.0)
    return Condition("assemble", "rect", tuple(exprs), np.array(lo), np.array(hi))


def mate_condition(setup: MateSetup) -> Condition:
    """:func:`round_mate_condition` or :func:`rect_mate_condition` by the mate's kind."""
    if setup.mate.kind == "rect":
        return rect_mate_condition(setup)
    return round_mate_condition(setup)
