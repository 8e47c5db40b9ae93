"""The uncertainty of the world description during an execution (Sec. VI, Sec. VIII item 5).

The execution planner keeps, for every part whose pose it believes, a box of uncertainty
variables (:mod:`iras.uncertainty`) and the ideal pose it is relative to:

* a part resting on the table: an object box in the world (after a locate, from the sensor's
  reported bounds, :attr:`~iras.interfaces.sensor.PartDetection.bounds`; after a putdown,
  from the held box);
* a held part: a held box in the gripper (after a pickup or an unfixture);
* a fixtured part: an object box relative to the actual fixture frame (after a fixture);
* a mated part: an object box in its base's reference frame (after an assemble).

The gripper's box is zero (the simulated arm is exact; a real arm's repeatability would go
here); a fixture's box is the clamp's declared placement error
(:class:`~iras.interfaces.noise.NoiseSpec` ``clamp_xy_m``, ``clamp_theta_rad``), and a
grasp's shift and turn in the hand (``grasp_shift_m``, ``grasp_turn_rad``) widen every held
box. Before a pickup, a fixture and an assemble, the action's ``uncertainty_check`` term of
Fig. 5 is evaluated: the success condition of :mod:`iras.uncertainty.conditions` over the
boxes it needs. A part whose box is not known (a sensor that reports no bounds, a part put
back by a recovery) makes the check say so and be skipped.

This module only computes; the executors (:mod:`iras.execution.builtin`) call it, record its
:class:`CheckRecord` s and choose the reduction strategy when a check fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iras.errors import IrasError
from iras.geometry.cell import CellModel
from iras.geometry.fixture_pose import FixturePose
from iras.geometry.grasps import Grasp
from iras.geometry.mates import MatedPose
from iras.geometry.transforms import invert
from iras.interfaces.noise import NoiseSpec
from iras.interfaces.sensor import PartDetection
from iras.types import Mat4
from iras.uncertainty import (
    Box,
    CheckResult,
    MateSetup,
    UncertaintyError,
    after_assemble,
    after_fixture,
    after_locate,
    after_pickup,
    after_putdown,
    after_unfixture,
    check,
    fixture_box_from_world,
    fixture_condition_for,
    fixture_point_of,
    gripper_box,
    mate_condition,
    pickup_condition_for,
)


class UncertaintyTooLarge(IrasError):
    """An action's success condition fails over the boxes and no reduction strategy can
    make it hold: the episode ends before the action is tried.

    Attributes (in ``values``): action, kind, worst (the expression), bound (its sound
    bound, m), tolerance (what it had to stay within, m), tried (the strategies tried).
    """

    exit_code = 1

    def __init__(self, action: str, kind: str, worst: str, bound: float, tolerance: float, tried):
        super().__init__(
            f"uncertainty: {action} cannot be guaranteed: {worst} may reach "
            f"{bound * 1000:.2f} mm where {tolerance * 1000:.2f} mm is allowed"
            + (f" (after {', '.join(tried)})" if tried else "")
        )
        self.values = {
            "action": action,
            "kind": kind,
            "worst": worst,
            "bound": bound,
            "tolerance": tolerance,
            "tried": list(tried),
        }


@dataclass
class PartBox:
    """What is known of one part's pose error.

    Attributes:
        state: ``"table"``, ``"held"``, ``"fixtured"`` or ``"mated"``.
        box: the object box (table, fixtured, mated) or the held box (held).
        T_ref_part: the ideal pose in the box's reference frame: the world (table), the
            fixture frame (fixtured), the base's reference frame (mated); for a held part,
            the grasp's ``T_part_tcp``.
        fixture: the fixture of a fixtured part (or of a mated part's base), else None.
    """

    state: str
    box: Box
    T_ref_part: Mat4 = field(repr=False)
    fixture: str | None = None


@dataclass
class CheckRecord:
    """One evaluated ``uncertainty_check``: what was checked and what came of it.

    Attributes:
        action: the action's text.
        kind: ``"pickup"``, ``"fixture"`` or ``"assemble"``.
        result: the check (None when it could not be evaluated).
        skipped: why it was not evaluated ('' when it was).
        strategy: the reduction chosen when it failed ('' when none was needed).
    """

    action: str
    kind: str
    result: CheckResult | None = None
    skipped: str = ""
    strategy: str = ""

    @property
    def holds(self) -> bool | None:
        """True or False when evaluated, None when skipped."""
        return None if self.result is None else self.result.holds

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        if self.result is None:
            out["skipped"] = self.skipped
        else:
            out.update(self.result.as_dict())
        out.update(action=self.action, kind=self.kind)
        if self.strategy:
            out["strategy"] = self.strategy
        return out

    def violation(self) -> tuple[str, float, float]:
        """``(expression, bound, constant)`` of the worst expression: its sound bound on
        the side it is nearest to (or past) its constant."""
        assert self.result is not None
        r = self.result
        i = int(np.argmin(r.margin))
        lo, hi = float(r.condition.lo[i]), float(r.condition.hi[i])
        label = r.condition.expressions[i].label
        if float(r.inf[i]) - lo < hi - float(r.sup[i]):
            return label, float(r.inf[i]), lo
        return label, float(r.sup[i]), hi

    def too_large(self, tried) -> UncertaintyTooLarge:
        """The error that ends the episode when no strategy makes this check hold."""
        label, bound, tol = self.violation()
        return UncertaintyTooLarge(self.action, self.kind, label, bound, tol, tried)

    def line(self) -> str:
        """One line of the episode trace."""
        if self.result is None:
            return f"uncertainty {self.kind}: not checked ({self.skipped})"
        d = self.result.as_dict()
        verdict = "holds" if d["holds"] else "FAILS"
        return (
            f"uncertainty {self.kind} (eq. {d['equation']}): {verdict}, worst {d['worst']} in "
            f"[{_mm(d['inf'])}, {_mm(d['sup'])}], margin {_mm(d['margin'])}"
            + (f"; strategy {self.strategy}" if self.strategy else "")
        )


def _mm(v: float) -> str:
    return f"{v * 1000:.2f} mm"


def grasp_kind(part_model, grasp: Grasp) -> str:
    """``"parallel_faces"`` or ``"cylinder"``: the propagation model of a grasp's feature."""
    feature = part_model.grasp_features.get(grasp.feature)
    return feature.kind if feature is not None else "parallel_faces"


class UncertaintyTracker:
    """The boxes of one execution (see the module docstring).

    Args:
        noise: the cell's declared accuracy.
        cell_model: the cell database (the fixtures' ideal poses).
    """

    def __init__(self, noise: NoiseSpec, cell_model: CellModel):
        self.noise = noise
        self.cell_model = cell_model
        self.parts: dict[str, PartBox] = {}
        self.grip = gripper_box()
        self.records: list[CheckRecord] = []

    # -- the boxes of the devices ------------------------------------------------------------
    def fixture_box(self, fixture: str) -> Box:
        """The fixture's box: its declared placement error, in its own frame (eq. 10)."""
        c, t = self.noise.clamp_xy_m, self.noise.clamp_theta_rad
        R = self.cell_model.fixture(fixture).T_world_fixture[:3, :3]
        return fixture_box_from_world((-c, c), (-c, c), (-t, t), R)

    def _widen_held(self, held: Box) -> Box:
        """The held box with the grasp's declared shift along the approach axis (TCP z) and
        turn about the closing axis (TCP y) added."""
        s, r = self.noise.grasp_shift_m, self.noise.grasp_turn_rad
        if not s and not r:
            return held
        hz, hry = held.interval("hz"), held.interval("hry")
        return held.replace({"hz": (hz[0] - s, hz[1] + s), "hry": (hry[0] - r, hry[1] + r)})

    def forget(self, part: str) -> None:
        """Nothing is known of ``part``'s error any more (it moved in a way not modelled)."""
        self.parts.pop(part, None)

    # -- propagation ---------------------------------------------------------------------------
    def located(self, det: PartDetection, T_world_part: Mat4, center_mass) -> None:
        """After a locate: the object box from the detection's bounds (forgotten when the
        sensor gave none). The bounds are of the centre of mass's table point and of the
        turn about the vertical through it; the box's turn is about the part's origin, so
        its translation is widened by the chord ``2 r sin(w / 2)`` (r the horizontal
        distance of the origin from the centre of mass, w the half-width of the turn)."""
        if det.bounds is None:
            self.forget(det.part)
            return
        lo, hi = (np.asarray(v, dtype=float) for v in det.bounds)
        box = after_locate([det.x, det.y, det.theta], lo, hi)
        T = np.asarray(T_world_part, dtype=float)
        c_world = T[:3, :3] @ np.asarray(center_mass, dtype=float) + T[:3, 3]
        r = math.hypot(*(T[:2, 3] - c_world[:2]))
        dth = box.interval("dtheta")
        slack = 2.0 * r * math.sin(max(abs(dth[0]), abs(dth[1])) / 2.0)
        if slack:
            dx, dy = box.interval("dx"), box.interval("dy")
            box = box.replace(
                {"dx": (dx[0] - slack, dx[1] + slack), "dy": (dy[0] - slack, dy[1] + slack)}
            )
        self.parts[det.part] = PartBox("table", box, T)

    def picked(self, part: str, model, grasp: Grasp, T_world_part: Mat4) -> None:
        """After a pickup from the table: the held box (the jaws squeeze out the error
        along their closing axis)."""
        pb = self.parts.get(part)
        if pb is None or pb.state != "table":
            self.forget(part)
            return
        held = after_pickup(
            T_world_part, pb.box, grasp.T_part_tcp, self.grip, grasp_kind(model, grasp)
        )
        self.parts[part] = PartBox("held", self._widen_held(held), grasp.T_part_tcp)

    def put_down(self, part: str, grasp: Grasp, T_world_part: Mat4) -> None:
        """After a putdown at the ideal pose ``T_world_part``: the object box on the table."""
        pb = self.parts.get(part)
        if pb is None or pb.state != "held":
            self.forget(part)
            return
        T_world_tcp = np.asarray(T_world_part, dtype=float) @ grasp.T_part_tcp
        T, box = after_putdown(T_world_tcp, pb.box, self.grip, grasp.T_part_tcp)
        self.parts[part] = PartBox("table", box, T)

    def fixtured(self, part: str, grasp: Grasp, pose: FixturePose) -> None:
        """After a fixture: the object box relative to the actual fixture frame (FTm)."""
        pb = self.parts.get(part)
        if pb is None or pb.state != "held":
            self.forget(part)
            return
        fx = self.cell_model.fixture(pose.fixture)
        T_wf_inv = invert(fx.T_world_fixture)
        T_fp = T_wf_inv @ np.asarray(pose.T_world_placed, dtype=float)
        T_ff = T_wf_inv @ np.asarray(pose.T_world_fixtured, dtype=float)
        box = after_fixture(
            T_fp,
            T_ff,
            grasp.T_part_tcp,
            fixture_point_of(pose, fx),
            fx.model.clamping_axis,
            pb.box,
            self.grip,
            self.fixture_box(pose.fixture),
        )
        self.parts[part] = PartBox("fixtured", box, T_ff, pose.fixture)

    def unfixtured(self, part: str, model, grasp: Grasp) -> None:
        """After an unfixture: the held box (a pickup from the part's world box)."""
        pb = self.parts.get(part)
        if pb is None or pb.state != "fixtured" or pb.fixture is None:
            self.forget(part)
            return
        fx = self.cell_model.fixture(pb.fixture)
        held = after_unfixture(
            fx.T_world_fixture,
            pb.T_ref_part,
            pb.box,
            self.fixture_box(pb.fixture),
            grasp.T_part_tcp,
            self.grip,
            grasp_kind(model, grasp),
        )
        self.parts[part] = PartBox("held", self._widen_held(held), grasp.T_part_tcp)

    def assembled(self, held: str, base: str, mate: MatedPose) -> None:
        """After an assemble: the mated part's box in its base's reference frame."""
        setup, box = self.mate_setup(held, base, mate)
        if setup is None:
            self.forget(held)
            return
        T, peg_box = after_assemble(setup, box)
        pb = self.parts[base]
        self.parts[held] = PartBox("mated", peg_box, T, pb.fixture)

    # -- the checks ----------------------------------------------------------------------------
    def _record(self, action: str, kind: str, fn) -> CheckRecord:
        try:
            rec = fn()
        except UncertaintyError as e:  # a rotation too large to bound, unsupported geometry
            rec = CheckRecord(action, kind, skipped=f"cannot be bounded: {e}")
        self.records.append(rec)
        return rec

    def check_pickup(self, action: str, part: str, grasp: Grasp, T_world_part: Mat4) -> CheckRecord:
        """Eq. 11 before a pickup from the table."""

        def run() -> CheckRecord:
            pb = self.parts.get(part)
            if pb is None or pb.state != "table":
                return CheckRecord(action, "pickup", skipped=f"no bounds of {part}'s pose")
            cond = pickup_condition_for(T_world_part, grasp)
            return CheckRecord(action, "pickup", check(cond, pb.box | self.grip))

        return self._record(action, "pickup", run)

    def check_fixture(self, action: str, part: str, grasp: Grasp, pose: FixturePose) -> CheckRecord:
        """Eq. 12-13 before a fixture."""

        def run() -> CheckRecord:
            pb = self.parts.get(part)
            if pb is None or pb.state != "held":
                return CheckRecord(action, "fixture", skipped=f"no bounds of {part} in the hand")
            fx = self.cell_model.fixture(pose.fixture)
            cond = fixture_condition_for(pose, fx, grasp)
            box = pb.box | self.grip | self.fixture_box(pose.fixture)
            return CheckRecord(action, "fixture", check(cond, box))

        return self._record(action, "fixture", run)

    def mate_setup(
        self, held: str, base: str, mate: MatedPose, held_box: Box | None = None
    ) -> tuple[MateSetup | None, Box]:
        """The mate's setup and the merged boxes it is checked over (None when a box is
        unknown or the base is neither on the table nor fixtured)."""
        ph, pb = self.parts.get(held), self.parts.get(base)
        hb = held_box if held_box is not None else (ph.box if ph and ph.state == "held" else None)
        if hb is None or ph is None or pb is None or pb.state not in ("table", "fixtured"):
            return None, self.grip
        in_fixture = pb.state == "fixtured"
        setup = MateSetup(mate, pb.T_ref_part, ph.T_ref_part, in_fixture=in_fixture)
        box = pb.box | self.grip | hb
        if in_fixture and pb.fixture is not None:
            box = box | self.fixture_box(pb.fixture)
        return setup, box

    def check_assemble(self, action: str, held: str, base: str, mate: MatedPose) -> CheckRecord:
        """Eq. 14-15 (or the rect mate's condition) before an assemble."""

        def run() -> CheckRecord:
            setup, box = self.mate_setup(held, base, mate)
            if setup is None:
                why = (
                    f"no bounds of {held} in the hand"
                    if held not in self.parts
                    else f"no bounds of {base} on the table or in a fixture"
                )
                return CheckRecord(action, "assemble", skipped=why)
            return CheckRecord(action, "assemble", check(mate_condition(setup), box))

        return self._record(action, "assemble", run)

    def lateral_bound(self, rec: CheckRecord, clearance: float) -> float:
        """How far (m) the peg may be off the hole's axis by a failed mate check: the
        clearance less the worst margin (the margin is negative when the check fails)."""
        if rec.result is None:
            return math.inf
        return float(clearance - rec.result.margin.min())

    def _mate_with_held(self, held: str, base: str, mate: MatedPose, box: Box, grasp: Grasp):
        """The mate check with ``held`` in the hand with ``box`` and ``grasp`` (the tracker
        is left as it was); None when a box is unknown."""
        saved = self.parts.get(held)
        self.parts[held] = PartBox("held", box, grasp.T_part_tcp)
        try:
            setup, merged = self.mate_setup(held, base, mate)
            return None if setup is None else check(mate_condition(setup), merged)
        finally:
            if saved is None:
                self.parts.pop(held, None)
            else:
                self.parts[held] = saved

    def predicted_mate_after_pickup(
        self, part: str, base: str, mate: MatedPose, model, grasp: Grasp, T_world_part: Mat4
    ) -> CheckResult | None:
        """The mate check as it would be after picking ``part`` up from the table with
        ``grasp`` (the planner prefers grasps that make it hold); None when a box is
        unknown or cannot be bounded."""
        pb = self.parts.get(part)
        if pb is None or pb.state != "table":
            return None
        try:
            kind = grasp_kind(model, grasp)
            held = after_pickup(T_world_part, pb.box, grasp.T_part_tcp, self.grip, kind)
            return self._mate_with_held(part, base, mate, self._widen_held(held), grasp)
        except UncertaintyError:
            return None

    def predicted_mate_after_regrasp(
        self,
        held: str,
        base: str,
        mate: MatedPose,
        model,
        first: Grasp,
        T_place: Mat4,
        second: Grasp,
    ) -> CheckResult | None:
        """The mate check as it would be after putting ``held`` down at ``T_place`` (held
        with ``first``) and picking it up again with ``second`` (Sec. VIII item 5's pair of
        grasps): None when a box is unknown or cannot be bounded."""
        ph = self.parts.get(held)
        if ph is None or ph.state != "held":
            return None
        try:
            T_tcp = np.asarray(T_place, dtype=float) @ first.T_part_tcp
            T_table, table_box = after_putdown(T_tcp, ph.box, self.grip, first.T_part_tcp)
            kind = grasp_kind(model, second)
            held_box = after_pickup(T_table, table_box, second.T_part_tcp, self.grip, kind)
            return self._mate_with_held(held, base, mate, self._widen_held(held_box), second)
        except UncertaintyError:
            return None


__all__ = ["CheckRecord", "PartBox", "UncertaintyTooLarge", "UncertaintyTracker", "grasp_kind"]
