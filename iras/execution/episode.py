"""One assembly episode end to end: throw, sense, plan, execute, monitor, recover, check.

:class:`EpisodeRunner` holds what every episode of a process shares: the task plan (computed
once per goal and cell by :func:`iras.planning.plan_goal`, cached), the arm model, the
execution planner with its G* per part. :meth:`EpisodeRunner.run` plays one throw:

1. the simulated cell throws the scenario's parts (seeded);
2. loop: the next action by the prior_to rule (:meth:`ExecNetwork.next_action`);
   ``locate`` asks the sensor (unless the part's pose is already known and undisturbed);
   a ``pickup`` is first instantiated by the execution planner (arc constraints, regrasp
   splice), then carried out by the monitor; ``putdown``, ``fixture`` and ``assemble``
   likewise. A failed pickup makes the part unknown: it is located again and the regrasp
   chain is planned anew. A part a motion passed close to is located again before use.
   A jam during the mate starts the fine-motion search;
3. the augmented plan goes through the task planner's independent validator;
4. the simulator's own checks (``violations()``, ``mate_error``) decide success, whatever
   the execution layer believes.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from iras.errors import IrasError, RuleFileError, SensingFailure, SetupError
from iras.execution.belief import Belief
from iras.execution.monitor import ActionFailed, Monitor, PickupFailed, Replan
from iras.execution.network import ExecNetwork
from iras.execution.planner import ExecutionPlanner, jaws_clear, pairs_of
from iras.execution.recovery import insert_with_search
from iras.execution.scenario import Scenario, load_scenario
from iras.execution.tolerances import (
    FINAL_ANGLE_TOL,
    FINAL_POSITION_TOL,
    MATE_APPROACH,
    MATE_STOP_SHORT,
    MAX_RECOVERIES,
    MAX_SENSING_LOOKS,
    SETDOWN_CLEARANCE,
)
from iras.geometry import grasp_by_id, load_cell
from iras.geometry.grasp_sets import fixture_pose_for
from iras.geometry.mates import mated_pose
from iras.kinematics.collision import CollisionScene
from iras.kinematics.errors import KinematicsError
from iras.kinematics.model import load_puma762
from iras.kinematics.reach import mate_reachable, reachable
from iras.planning.terms import to_text
from iras.sim.errors import MatingJammed, PathRefused
from iras.sim.faults import FaultRates


@dataclass
class EpisodeResult:
    """The outcome of one episode (the fields of ``iras run --json``)."""

    seed: int
    scenario: str
    sensor: str
    success: bool = False
    reason: str = ""
    executed: list[dict[str, Any]] = field(default_factory=list)
    regrasps: dict[str, int] = field(default_factory=dict)
    sensing_requests: int = 0
    timings_ms: dict[str, float] = field(default_factory=dict)
    final_error: dict[str, float | None] = field(default_factory=dict)
    faults: dict[str, Any] = field(default_factory=dict)
    recoveries: list[dict[str, Any]] = field(default_factory=list)
    violations: list[str] = field(default_factory=list)
    plan_problems: list[str] = field(default_factory=list)
    trace: list[str] = field(default_factory=list)
    arcs: list[str] = field(default_factory=list)
    thrown: dict[str, Any] = field(default_factory=dict)
    sim_time_s: float = 0.0

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d.pop("trace")
        return d


class EpisodeRunner:
    """Runs episodes of one scenario; the task plan is computed once and reused.

    Args:
        scenario: a :class:`Scenario` or its name.
        sensor: ``"truth"`` (the simulator's truth with the scenario's noise) or ``"vision"``.
    """

    def __init__(
        self, scenario: Scenario | str = "peg_in_block_clamp", sensor: str = "truth", plan=None
    ):
        from iras.planning import PlanInfo, plan_goal

        self.scenario = load_scenario(scenario) if isinstance(scenario, str) else scenario
        if sensor not in ("truth", "vision"):
            raise IrasError(f"unknown sensor {sensor!r}; use truth or vision")
        self.sensor_kind = sensor
        t0 = time.perf_counter()
        if plan is None:
            self.plan, self.plan_info = plan_goal(self.scenario.goal)
            self.task_planning_ms = (time.perf_counter() - t0) * 1e3
        else:  # a plan computed once elsewhere (the batch's parent process) and reused
            self.plan = plan
            self.plan_info = PlanInfo(self.scenario.goal, "reused", 0.0, 0.0, "")
            self.task_planning_ms = 0.0
        from iras.execution.network import action_schemas

        action_schemas()  # starts the engine: SetupError here, before any episode
        self.cell_model = load_cell()
        self.robot = load_puma762()
        self.planner = ExecutionPlanner(self.robot, self.cell_model, self.scenario.regrasp_area)
        self.slots = [
            str(f[2])
            for f in self.plan.initial
            if isinstance(f, tuple) and f[0] == "slot_free" and f[1] == self.scenario.regrasp_area
        ]
        for p in self.scenario.parts:
            self.planner.regrasp_planner(p).gstar  # noqa: B018 (load G* once per process)

    # -- sensors -----------------------------------------------------------------------
    def make_sensor(self, cell, seed: int):
        if self.sensor_kind == "truth":
            from iras.sim.truth_sensor import TruthSensor

            return TruthSensor(
                cell, self.scenario.noise_xy_m, self.scenario.noise_theta_rad, seed=seed
            )
        from iras.sensing import VisionSensor
        from iras.sim.cameras import gripper_camera, overhead_camera

        cell.attach_camera("overhead", overhead_camera())
        cell.attach_camera("gripper", gripper_camera())
        return VisionSensor(cell)

    # -- the episode -----------------------------------------------------------------------
    def run(self, seed: int = 0, faults: FaultRates | None = None) -> EpisodeResult:
        from iras.sim.cell import KinematicCell

        faults = faults or FaultRates()
        t_start = time.perf_counter()
        res = EpisodeResult(seed=seed, scenario=self.scenario.name, sensor=self.sensor_kind)
        res.faults = {"rates": faults.as_spec(), "injected": {}}
        cell = KinematicCell(self.cell_model, parts=self.scenario.parts, seed=seed, faults=faults)
        res.thrown = {e.kind: e.data for e in cell.events if e.kind == "throw"}.get(
            "throw", {}
        ).get("parts", {})
        ep = _Episode(self, cell, res, seed)
        try:
            ep.loop()
        except (SetupError, RuleFileError):
            raise  # the environment or a rule file is unusable: bad input, not a failed episode
        except (IrasError, KinematicsError) as e:
            res.reason = res.reason or f"{type(e).__name__}: {e}"
        except Exception as e:  # a bug must end the episode as a failure, not the batch
            import traceback

            tb = traceback.extract_tb(e.__traceback__)[-1]
            res.reason = (
                f"internal error {type(e).__name__}: {e} "
                f"({tb.filename.rsplit('/', 1)[-1]}:{tb.lineno})"
            )
        # the plan is computed once per runner: the first episode carries its time
        plan_ms, self.task_planning_ms = self.task_planning_ms, 0.0
        res.timings_ms.update(
            task_planning=round(plan_ms, 3),
            execution_planning=round(ep.t_exec_planning, 3),
            sensing=round(ep.t_sensing, 3),
            motion_checks=round(ep.monitor.stats.motion_checks_ms, 3),
        )
        t_checks = time.perf_counter()
        ep.finish()
        res.timings_ms["simulator_checks"] = round((time.perf_counter() - t_checks) * 1e3, 3)
        res.timings_ms["total"] = round((time.perf_counter() - t_start) * 1e3, 3)
        return res


class _Episode:
    """The state of one running episode (see the module docstring)."""

    def __init__(self, runner: EpisodeRunner, cell, res: EpisodeResult, seed: int):
        self.r = runner
        self.cell = cell
        self.res = res
        self.sensor = runner.make_sensor(cell, seed)
        self.scene = CollisionScene(runner.robot, runner.cell_model)
        self.belief = Belief(runner.scenario.parts, self.scene)
        self.monitor = Monitor(cell, runner.robot, self.belief, runner.cell_model.gripper)
        self.net = ExecNetwork(runner.plan)
        self.t_exec_planning = 0.0
        self.t_sensing = 0.0
        self.recoveries = 0
        self.decided: dict[str, Any] = {}
        self.monitor.on_obstacle = self._obstacle

    def _obstacle(self, part: str | None, why: str) -> None:
        """The cell refused a motion because of ``part``: locate it (it was never sensed, or
        it moved) so the next plan of the motion avoids it. ``part`` None: the cell stopped
        the motion (a jam reported away from a mate); the action is simply planned again."""
        if part is None:
            self.recover("motion_stopped", why=why)
            return
        if self.belief[part].state in ("held", "fixtured", "mated"):
            # it cannot be sensed where it is: keep further away from it from now on
            if self.monitor.lift_transfers:
                raise IrasError(f"motion refused by {part}, which is {self.belief[part].state}")
            self.recover("lift_transfers", part=part, why=why)
            self.monitor.lift_transfers = True
            return
        self.recover("relocate_obstacle", part=part, why=why)
        self.sense(part)

    # -- bookkeeping ------------------------------------------------------------------------
    def log(self, text: str) -> None:
        self.res.trace.append(text)

    def record(self, action, ms: float, note: str = "") -> None:
        args = [to_text(a) for a in action.args]
        self.res.executed.append(
            {"id": action.id, "name": action.name, "args": args, "ms": round(ms, 3)}
        )
        self.log(f"{action.id:>4} {action.text:<62} {ms:8.1f} ms{('  ' + note) if note else ''}")

    def recover(self, kind: str, **data) -> None:
        self.recoveries += 1
        self.res.recoveries.append({"kind": kind, **data})
        self.log(f"     recovery: {kind} {data}")
        if self.recoveries > MAX_RECOVERIES:
            raise IrasError(f"gave up after {MAX_RECOVERIES} recoveries")

    # -- sensing ------------------------------------------------------------------------------
    def _hints(self, part: str) -> list[tuple[float, float] | None]:
        """Where to look for ``part``, in turn: where it was last believed (when known),
        then wherever the sensor finds it unaided, then (a sensor with an overhead view) the
        objects the overhead image shows, each looked at first in turn."""
        hints: list[tuple[float, float] | None] = []
        if self.belief[part].T_world_part is not None:
            lo, hi = self.belief.aabb(part)
            hints.append((float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2))
        hints.append(None)
        return hints

    def _overhead_hints(self) -> list[tuple[float, float]]:
        overhead = getattr(self.sensor, "overhead", None)
        if overhead is None:
            return []
        try:
            return [tuple(map(float, b.xy)) for b in overhead()][:MAX_SENSING_LOOKS]
        except IrasError:
            return []

    def sense(self, part: str) -> None:
        """Locate ``part`` and update the belief. A :class:`SensingFailure` makes the
        planner look again (:meth:`_hints`); when every look fails, the episode ends with the
        reason ``sensing: <reason> (...)``."""
        hints = self._hints(part)
        tried: list[tuple[float, float] | None] = []
        det, failure = None, None
        while hints:
            hint = hints.pop(0)
            tried.append(hint)
            t0 = time.perf_counter()
            try:
                det = self.sensor.locate(part, hint_xy=hint)
                break
            except SensingFailure as e:
                failure = e
                self.log(f"     sensing {part} failed ({e.reason}: {e.detail}); hint {hint}")
                if len(tried) == 1 + (self.belief[part].T_world_part is not None):
                    hints += [h for h in self._overhead_hints() if h not in tried]
            finally:
                self.t_sensing += (time.perf_counter() - t0) * 1e3
                self.res.sensing_requests += 1
        if det is None:
            self.res.reason = (
                f"sensing: {failure.reason} ({part}, {len(tried)} look(s): {failure.detail})"
            )
            raise failure
        if len(tried) > 1:
            self.recover("sensed_again", part=part, looks=len(tried), reason=failure.reason)
        b = self.belief.sensed(det)
        self.log(
            f"     sensed {part}: {det.pose_class} at ({det.x:.4f}, {det.y:.4f}) m, "
            f"theta {math.degrees(det.theta):.1f} deg [{det.source}] -> {b.pose_id}"
        )

    def available_slots(self) -> list[str]:
        """Slots of the regrasp area for the next chain's putdowns, in turn (each pickup
        from a slot frees it again, so one slot would do; they alternate for the trace)."""
        n = sum(1 for i in self.net.order if self.net.actions[i].name == "putdown")
        k = len(self.r.slots)
        return [self.r.slots[(n + j) % k] for j in range(4)] if k else []

    def fresh(self, part: str) -> bool:
        b = self.belief[part]
        return b.state == "table" and not b.stale

    # -- the loop -------------------------------------------------------------------------------
    def loop(self) -> None:
        while self.net.remaining():
            a = self.net.next_action()
            t0 = time.perf_counter()
            handler = getattr(self, f"do_{a.name}", None)
            if handler is None:
                raise IrasError(f"the execution monitor has no commands for {a.name}")
            try:
                note = handler(a)
            except Replan:
                note = None
            if note is None:
                continue  # not executed yet (replanned)
            self.net.mark_done(a.id)
            self.record(a, (time.perf_counter() - t0) * 1e3, note)
        self.res.success = True

    def do_locate(self, a) -> str:
        part, var = str(a.args[0]), str(a.args[1])
        if self.fresh(part):
            note = "pose known, not sensed again"
        else:
            self.sense(part)
            note = "sensed"
        b = self.belief[part]
        self.net.bind(var, b.pose_id, b.pose_class)
        return note

    def _relocate(self, part: str, var: str, why: str) -> None:
        self.sense(part)
        b = self.belief[part]
        self.net.bindings[var] = b.pose_id
        self.log(f"     re-located {part} ({why})")

    def do_pickup(self, a) -> str | None:
        part, gvar, pvar = (str(x) for x in a.args)
        if not self.fresh(part):
            why = "disturbed by an earlier motion" if self.belief[part].stale else "pose unknown"
            self._relocate(part, pvar, why)
            if self.net.unsplice_pending(part):
                self.decided.clear()
                return None
            self.decided.pop(a.id, None)
            self.net.bindings.pop(gvar, None) if a.id not in self.net.spliced else None
        checked = None  # the line-checked reach of the grasp just decided, if any
        if a.id not in self.net.spliced and gvar not in self.net.bindings:
            t0 = time.perf_counter()
            try:
                dec = self.r.planner.decide(
                    self.net, a, self.belief, self.monitor.q(), self.available_slots()
                )
            finally:
                self.t_exec_planning += (time.perf_counter() - t0) * 1e3
            self.decided[a.id] = dec
            self.res.regrasps.setdefault(part, 0)
            if dec.chain is not None and dec.chain.regrasps:
                n = dec.chain.regrasps
                self.log(
                    f"     regrasp for {part}: {n} step(s) "
                    f"{[(g, pl.label) for g, pl, _ in dec.chain.steps]}, final "
                    f"{dec.chain.final_grasp}; spliced "
                    f"{', '.join(self.net.actions[i].text for i in dec.spliced)}"
                )
                return None
            checked = self.r.planner.last_line
        grasp_id = str(self.net.bindings[gvar])
        grasp = grasp_by_id(self.belief.models[part], grasp_id)
        b = self.belief[part]
        if checked is not None and checked[:2] == (part, grasp_id) and checked[2].feasible[0]:
            # decided just now, nothing moved since: the decision checked this grasp's
            # approach line and its jaw space in this scene from this configuration
            rr, clear = checked[2], True
        else:
            t0 = time.perf_counter()
            rr = reachable(
                self.r.robot,
                self.scene,
                [grasp],
                b.T_world_part,
                q_ref=self.monitor.q(),
                check_line=True,
            )
            self.t_exec_planning += (time.perf_counter() - t0) * 1e3
            clear = jaws_clear(self.belief, part, grasp, b.T_world_part, self.r.cell_model.gripper)
        if not rr.feasible[0] or not clear:
            # the grasp chosen is not usable any more (the scene changed): plan anew
            why = rr.reason[0] if not rr.feasible[0] else "another part lies between the jaws"
            self.recover("replan_pickup", part=part, grasp=grasp_id, why=why)
            self._reset_part(part, gvar)
            return None
        try:
            self.monitor.pickup(part, grasp, rr.q_approach[0], rr.q_target[0], a.text)
        except PickupFailed as e:
            self.recover("pickup_failed", part=part, reason=e.reason)
            self._reset_part(part, gvar, lost=True)
            return None
        return f"grasp {grasp_id}, jaw width ok"

    def _reset_part(self, part: str, gvar: str, lost: bool = False) -> None:
        """Forget the decisions about ``part``: the chain is planned again from where it is."""
        self.net.unsplice_pending(part)
        orig = [
            i
            for i in self.net.remaining()
            if self.net.actions[i].name == "pickup"
            and self.net.actions[i].args[0] == part
            and i not in self.net.spliced
        ]
        for i in orig:
            self.net.bindings.pop(str(self.net.actions[i].args[1]), None)
        if lost:
            self.belief[part].stale = True
            if self.belief[part].state != "unknown":
                self.belief.lost(part)

    def do_putdown(self, a) -> str | None:
        part, _area, slot, pvar = (str(x) for x in a.args)
        b = self.belief[part]
        grasp = grasp_by_id(self.belief.models[part], b.grasp)
        pose_id = self.net.bindings[pvar]
        from iras.geometry.poses import pose_entry

        T = pose_entry(pose_id).T_world_part
        cls = self.net.variables[pvar][0]
        for k in range(3):
            # released a little above its resting pose; higher again when the cell finds the
            # part (held a little lower in the hand than sensed) would touch the table
            T_release = np.array(T)
            T_release[2, 3] += SETDOWN_CLEARANCE * (1 + k)
            t0 = time.perf_counter()
            rr = reachable(
                self.r.robot,
                self.scene,
                [grasp],
                T_release,
                q_ref=self.monitor.q(),
                check_line=True,
            )
            self.t_exec_planning += (time.perf_counter() - t0) * 1e3
            if not rr.feasible[0]:
                raise IrasError(f"putdown of {part} at {pose_id} is not reachable: {rr.reason[0]}")
            try:
                self.monitor.putdown(part, grasp, T, str(cls), rr.q_approach[0], rr.q_target[0])
                break
            except PathRefused as e:
                if not (str(e.link or "").startswith("held/") and e.obstacle == "table") or k == 2:
                    raise
                self.recover(
                    "higher_release",
                    part=part,
                    clearance_mm=round(SETDOWN_CLEARANCE * (2 + k) * 1000, 2),
                )
        self.net.bindings[pvar] = self.belief[part].pose_id
        self.res.regrasps[part] = self.res.regrasps.get(part, 0) + 1
        return f"{cls} in {slot}"

    def do_fixture(self, a) -> str:
        part, fixture = str(a.args[0]), str(a.args[1])
        fp = fixture_pose_for(part, fixture, pairs_of(a.args[2]))
        b = self.belief[part]
        grasp = grasp_by_id(self.belief.models[part], b.grasp)
        T_release = np.array(fp.T_world_placed)
        T_release[2, 3] += SETDOWN_CLEARANCE
        t0 = time.perf_counter()
        rr = reachable(
            self.r.robot,
            self.scene,
            [grasp],
            T_release,
            approach=self.r.cell_model.fixture(fixture).approach_point_world,
            q_ref=self.monitor.q(),
            check_line=True,
        )
        self.t_exec_planning += (time.perf_counter() - t0) * 1e3
        if not rr.feasible[0]:
            raise IrasError(f"fixture of {part} with {grasp.id} not reachable: {rr.reason[0]}")
        self.monitor.fixture(
            part,
            grasp,
            fixture,
            fp.T_world_placed,
            fp.T_world_fixtured,
            fp.width,
            rr.q_approach[0],
            rr.q_target[0],
        )
        self.net.bindings[str(a.args[3])] = str(self.r.plan.variables[str(a.args[3])][0])
        self.net.bindings[str(a.args[4])] = str(self.r.plan.variables[str(a.args[4])][0])
        return f"clamped in {fixture}"

    def do_assemble(self, a) -> str:
        held, fixed, mate_id = str(a.args[0]), str(a.args[1]), str(a.args[2])
        b = self.belief[held]
        model = self.belief.models[held]
        grasp = grasp_by_id(model, b.grasp)
        mate = mated_pose(mate_id)
        T_fixed = self.belief[fixed].T_world_part
        t0 = time.perf_counter()
        rr = mate_reachable(
            self.r.robot,
            self.scene,
            [grasp],
            T_fixed,
            mate.T_other_part,
            approach=-mate.insertion * MATE_APPROACH,
            fixed_name=fixed,
            held=(held, model.mesh),
            q_ref=self.monitor.q(),
            check_line=True,
        )
        self.t_exec_planning += (time.perf_counter() - t0) * 1e3
        if not rr.feasible[0]:
            raise IrasError(f"mate of {held} with {grasp.id} not reachable: {rr.reason[0]}")
        # the hole axis out of the hole, in the world
        axis_out = -(T_fixed[:3, :3] @ mate.insertion)
        T_mated = T_fixed @ mate.T_other_part
        T_tcp_mated = T_mated @ grasp.T_part_tcp
        # the insertion stops short of the seat by MATE_STOP_SHORT: the part's place in the
        # hand is known only to the sensing error; released there, it slides onto its seat
        T_tcp_stop = T_tcp_mated.copy()
        T_tcp_stop[:3, 3] += axis_out * MATE_STOP_SHORT
        m = self.monitor
        # the last stretch to the mate's approach pose is a vertical descent, so the peg
        # cannot swing into the hole's corridor on the way
        m.transfer(rr.q_approach[0], acting_on=held, lifted=True)
        note = "seated"
        try:
            m._move(m.line(T_tcp_stop, held_ignore=(f"part/{fixed}",)), held)
        except MatingJammed as jam:
            self.res.faults["injected"]["jam_seen"] = (
                self.res.faults["injected"].get("jam_seen", 0) + 1
            )
            self.recover(
                "mate_jammed", depth_mm=round(jam.depth * 1000, 2), force_n=round(jam.force, 1)
            )
            try:
                search = insert_with_search(
                    m, held, fixed, T_tcp_stop, axis_out, jam, mate.peg.length - MATE_STOP_SHORT
                )
            except IrasError as e:
                raise ActionFailed(a.text, f"mating error not recovered: {e}") from None
            self.res.recoveries[-1].update(
                tries=len(search.tried),
                jams=search.jams,
                offset_mm=[round(v * 1000, 2) for v in search.found],
            )
            note = f"seated after a fine-motion search ({len(search.tried)} tries)"
        ok, wr = m.check_seated(axis_out)
        if not ok:
            raise ActionFailed(
                a.text,
                f"force/torque reading {np.round(wr[:3], 1).tolist()} N does not show a seated peg",
            )
        m.open_to(min(grasp.pregrasp_opening, self.r.cell_model.gripper.max_opening))
        self.belief.fixed(held, T_mated, "mated")
        m.retreat(0.08, acting_on=held)
        return note

    # -- end -----------------------------------------------------------------------------------
    def finish(self) -> None:
        res, cell = self.res, self.cell
        from iras.planning import validate

        try:
            res.plan_problems = [str(p) for p in validate(self.net.to_plan())]
        except IrasError as e:
            res.plan_problems = [f"validator: {e}"]
        res.arcs = self.net.arc_lines()
        res.violations = list(cell.violations())
        injected: dict[str, int] = {}
        for e in cell.events:
            f = e.data.get("fault") if isinstance(e.data, dict) else None
            if f:
                injected[f] = injected.get(f, 0) + 1
        res.faults["injected"] = injected
        res.sim_time_s = round(float(cell.time), 3)
        sc = self.r.scenario
        try:
            pe, ae = cell.mate_error(sc.held, sc.base)
            res.final_error = {
                "position_mm": round(pe * 1000, 4),
                "angle_deg": round(math.degrees(ae), 4),
            }
        except IrasError:
            pe, ae = math.inf, math.inf
            res.final_error = {"position_mm": None, "angle_deg": None}
        mated = cell.world.mated.get(sc.held) == sc.base
        if res.success:
            problems = []
            if res.violations:
                problems.append(f"episode check: {res.violations[0]}")
            if not mated:
                problems.append(f"episode check: {sc.held} is not mated with {sc.base}")
            if not (pe <= FINAL_POSITION_TOL and ae <= FINAL_ANGLE_TOL):
                problems.append(
                    f"episode check: final error {pe * 1000:.2f} mm, "
                    f"{math.degrees(ae):.2f} deg beyond tolerance"
                )
            if res.plan_problems:
                problems.append(f"plan validator: {res.plan_problems[0]}")
            if problems:
                res.success = False
                res.reason = "; ".join(problems)
        elif not res.reason:
            res.reason = "the episode stopped"
