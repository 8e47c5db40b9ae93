"""One execution of a plan on a cell: the loop of the execution planner and monitor.

:class:`Execution` runs a task plan (:class:`~iras.planning.plan.Plan`) on a cell it knows only
through :class:`~iras.interfaces.cell.CellInterface` and a :class:`~iras.interfaces.sensor.Sensor`:

1. loop: the next action by the prior_to rule (:meth:`ExecNetwork.next_action`), carried out
   by the executor the registry names for it (:mod:`iras.execution.executors`; the built-in
   ones in :mod:`iras.execution.builtin`). An executor returns a note (done: the action is
   deleted from the prior_to network) or ``None`` (not done yet: replanned, a regrasp chain
   spliced before it, a part located again);
2. recoveries (:meth:`recover`) are counted; the execution gives up after MAX_RECOVERIES.

It is also the context every executor and constraint evaluator receives: the belief and its
collision scene, the monitor, the arm, the networks, sensing with its retries, the pose of a
plan variable (:meth:`pose_of`), the approach posted in a constraint (:meth:`posted_approach`),
the slots of the cell's areas and what lies in them.

Nothing here knows the simulator: wiring a simulated cell and judging an episode is the
harness's job (:mod:`iras.harness.episode`).
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Iterator, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from iras.errors import IrasError, SensingFailure
from iras.execution.belief import Belief, reading_for_width
from iras.execution.constraints import kind_of
from iras.execution.executors import Registry
from iras.execution.monitor import Monitor, Replan
from iras.execution.network import ExecNetwork
from iras.execution.planner import ExecutionPlanner
from iras.execution.tolerances import (
    JAW_WIDTH_TOL,
    MAX_RECOVERIES,
    MAX_SENSING_LOOKS,
    REVEAL_RADIUS,
)
from iras.execution.uncertainty import UncertaintyTracker
from iras.execution.uncertainty_context import UncertaintyContext
from iras.geometry.cell import CellModel
from iras.geometry.errors import UnknownName
from iras.geometry.poses import pose_entry
from iras.interfaces.cell import CellInterface
from iras.interfaces.noise import NoiseSpec
from iras.interfaces.sensor import PartDetection
from iras.kinematics.collision import CollisionScene
from iras.kinematics.model import Puma762
from iras.planning.plan import Plan, PlannedAction
from iras.planning.terms import Term, to_text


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
    goal_checks: list[dict[str, Any]] = field(default_factory=list)
    faults: dict[str, Any] = field(default_factory=dict)
    recoveries: list[dict[str, Any]] = field(default_factory=list)
    violations: list[str] = field(default_factory=list)
    plan_problems: list[str] = field(default_factory=list)
    trace: list[str] = field(default_factory=list)
    arcs: list[str] = field(default_factory=list)
    thrown: dict[str, Any] = field(default_factory=dict)
    sim_time_s: float = 0.0
    #: the uncertainty checks evaluated (``CheckRecord.as_dict``), in order
    uncertainty_checks: list[dict[str, Any]] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d.pop("trace")
        return d


class Execution(UncertaintyContext):
    """The state of one running execution of a plan (see the module docstring).

    Args:
        plan: the task plan.
        registry: executors and constraint evaluators.
        cell: the cell (commands only).
        sensor: locates parts.
        robot: the arm model.
        cell_model: the cell database.
        planner: the execution planner (shared by the executions of a process).
        parts: part instance -> model name.
        res: where the outcome is recorded.
    """

    def __init__(
        self,
        plan: Plan,
        registry: Registry,
        cell: CellInterface,
        sensor: Any,
        robot: Puma762,
        cell_model: CellModel,
        planner: ExecutionPlanner,
        parts: Mapping[str, str],
        res: EpisodeResult,
        noise: NoiseSpec | None = None,
        uncertainty: bool = True,
    ):
        #: the cell's declared accuracy (the bounds of what the sensors cannot see)
        self.noise = noise if noise is not None else NoiseSpec()
        #: evaluate each action's uncertainty_check before the action (``--uncertainty``)
        self.uncertainty = bool(uncertainty)
        self.registry = registry
        self.cell = cell
        self.sensor = sensor
        self.robot = robot
        self.cell_model = cell_model
        self.planner = planner
        self.res = res
        self.scene = CollisionScene(robot, cell_model)
        self.belief = Belief(parts, self.scene)
        self.monitor = Monitor(cell, robot, self.belief, cell_model.gripper)
        self.net = ExecNetwork(plan)
        self.timings: dict[str, float] = {"execution_planning": 0.0, "sensing": 0.0}
        self.recoveries = 0
        self.decided: dict[str, Any] = {}
        #: slot -> the part lying in it (put there by this execution)
        self.slot_occupant: dict[str, str] = {}
        self.monitor.on_obstacle = self.on_refused
        #: the boxes of the uncertainty variables (None with ``uncertainty`` off)
        self.unc = UncertaintyTracker(self.noise, cell_model) if self.uncertainty else None
        #: part -> grasp ids a reduction strategy prefers for its next pickup
        self.prefer_grasps: dict[str, set[str]] = {}
        #: part -> how often the uncertainty reasoning has located it again
        self.looked_again: dict[str, int] = {}

    # -- context for executors and evaluators --------------------------------------------------
    def q(self):
        """The arm's measured configuration (rad)."""
        return self.monitor.q()

    @contextlib.contextmanager
    def timing(self, what: str) -> Iterator[None]:
        """Add the wall time of the block to ``timings[what]`` (ms)."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.timings[what] = self.timings.get(what, 0.0) + (time.perf_counter() - t0) * 1e3

    def pose_of(self, var: Term):
        """The world pose (4x4) plan variable ``var`` stands for now: its binding, else its
        only label when that is a pose id (a fixture pose of the plan); None when unknown."""
        v = self.net.bindings.get(var)
        if v is None:
            labels = self.net.variables.get(var) or ()
            v = labels[0] if len(labels) == 1 else None
        if v is None:
            return None
        try:
            return pose_entry(str(v)).T_world_part
        except UnknownName:
            rows = self.net.plan.poses.get(str(v))  # a pose of the plan (from another process)
            return None if rows is None else np.array(rows, dtype=float)

    def constraints_of(self, action: PlannedAction) -> list[Term]:
        """The kinematic constraints the task planner posted for ``action``."""
        return self.net.constraints_of(action.id)

    def posted_approach(self, action: PlannedAction, name: str, index: int, default):
        """The approach posted for ``action`` in its constraint ``name`` (argument ``index``,
        1-based): a distance (m, float) or a world point (m, array (3,)); ``default`` when
        nothing of that form was posted."""
        for c in self.constraints_of(action):
            if isinstance(c, tuple) and c[0] == name and len(c) > index:
                v = c[index]
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    return float(v)
                if isinstance(v, tuple) and v and v[0] == "[]" and len(v) == 4:
                    return np.array([float(x) for x in v[1:]])
        return default

    def evaluate(self, action: PlannedAction, term: Term, grasps, check_line: bool = True):
        """Evaluate the posted constraint ``term`` of ``action`` through the registry."""
        fn = self.registry.evaluator(kind_of(term))
        return fn(self, action, term, grasps, check_line=check_line)

    def fresh(self, part: str) -> bool:
        b = self.belief[part]
        return b.state == "table" and not b.stale

    def occupy_slot(self, slot: str, part: str) -> None:
        self.slot_occupant[slot] = part

    def left_slot(self, part: str) -> None:
        for s, p in list(self.slot_occupant.items()):
            if p == part:
                del self.slot_occupant[s]

    def free_slots(self, area: str) -> list[str]:
        """The slots of ``area`` nothing lies in, in order."""
        a = self.cell_model.area(area)
        return [s for s in a.slot_names if s not in self.slot_occupant]

    # -- bookkeeping -------------------------------------------------------------------------
    def log(self, text: str) -> None:
        self.res.trace.append(text)

    def record(self, action: PlannedAction, ms: float, note: str = "") -> None:
        args = [to_text(a) for a in action.args]
        self.res.executed.append(
            {"id": action.id, "name": action.name, "args": args, "ms": round(ms, 3)}
        )
        self.log(f"{action.id:>4} {action.text:<62} {ms:8.1f} ms{('  ' + note) if note else ''}")

    def recover(self, kind: str, counted: bool = True, **data) -> None:
        """Record a recovery; the execution gives up after MAX_RECOVERIES counted ones."""
        self.recoveries += int(counted)
        self.res.recoveries.append({"kind": kind, **data})
        self.log(f"     recovery: {kind} {data}")
        if self.recoveries > MAX_RECOVERIES:
            raise IrasError(f"gave up after {MAX_RECOVERIES} recoveries")

    def on_refused(self, part: str | None, why: str, near=None) -> None:
        """The cell refused a motion because of ``part``: locate it (it was never sensed, or
        it moved) so the next plan of the motion avoids it. ``part`` None: the cell stopped
        the motion (a jam reported away from a mate); the action is simply planned again."""
        if part is None:
            self.recover("motion_stopped", why=why)
            return
        part = self._obstacle_instance(part)
        if self.belief[part].state in ("held", "fixtured", "mated"):
            # it cannot be sensed where it is: keep further away from it from now on
            if self.monitor.lift_transfers:
                raise IrasError(f"motion refused by {part}, which is {self.belief[part].state}")
            self.recover("lift_transfers", part=part, why=why)
            self.monitor.lift_transfers = True
            return
        # locating a part never seen yet is sensing on demand, not a recovery from an error
        counted = self.belief[part].state != "unknown"
        self.recover("relocate_obstacle", counted=counted, part=part, why=why)
        held = next((p for p, b in self.belief.parts.items() if b.state == "held"), None)
        if (
            held is not None
            and getattr(self.sensor, "uses_gripper_camera", False)
            and self.monitor.put_back(held)
        ):
            # a held part fills the gripper camera's view: it was put back where it was picked
            # up (back along the path the cell stopped), to be picked up anew after the look
            undone = self.net.undo_pickup(held)
            self.recover("put_back_to_look", counted=False, part=held, obstacle=part, undone=undone)
            self.reset_part(held, "")
        self.sense(part, near=near)

    def _obstacle_instance(self, part: str) -> str:
        """The instance a refusal names, as execution knows it: alike instances (one model)
        cannot be told apart, so the obstacle is one of them execution does not know where it
        lies (never seen, then disturbed since), if there is one; else the named one."""
        unknown = [p for p in self.alike(part) if self.belief[p].state == "unknown"]
        stale = [
            p for p in self.alike(part) if self.belief[p].state == "table" and self.belief[p].stale
        ]
        for group in (unknown, stale):
            if part in group:
                return part
            if group:
                return group[0]
        return part

    def swap_for_alike(self, part: str) -> str | None:
        """Call another alike instance lying free on the table (not tried this way before)
        ``part``, and ``part`` that one; returns it, or None when there is none."""
        tried = self.decided.setdefault(("swapped", part), set())
        for p in self.alike(part)[1:]:
            b = self.belief[p]
            if b.state == "table" and not b.stale and p not in tried and not self._in_slot(p):
                tried.add(p)
                self.decided.setdefault(("swapped", p), set()).add(part)
                self.belief.swap(part, p)
                self.log(f"     {part} and {p} exchange names (alike instances)")
                return p
        return None

    def _in_slot(self, part: str) -> bool:
        return part in self.slot_occupant.values()

    def alike(self, part: str) -> list[str]:
        """``part`` and the other instances of its model in the cell (``part`` first)."""
        model = self.belief.models[part].name
        return [part] + [p for p, m in self.belief.models.items() if p != part and m.name == model]

    # -- sensing -----------------------------------------------------------------------------
    def _hints(self, part: str, near=None) -> list[tuple[float, float] | None]:
        """Where to look for ``part``, in turn: ``near`` (where a motion met it), where it
        was last believed (when known), then wherever the sensor finds it unaided, then (a
        sensor with an overhead view) the objects the overhead image shows, each looked at
        first in turn."""
        hints: list[tuple[float, float] | None] = [] if near is None else [tuple(near)]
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

    def sense(self, part: str, near=None) -> None:
        """Locate ``part`` and update the belief. A :class:`SensingFailure` makes the
        planner look again (:meth:`_hints`); when every look fails, the execution ends with
        the reason ``sensing: <reason> (...)``."""
        hints = self._hints(part, near)
        tried: list[tuple[float, float] | None] = []
        det, failure = None, None
        while hints:
            hint = hints.pop(0)
            tried.append(hint)
            try:
                with self.timing("sensing"):
                    det = self._locate(part, hint)
                break
            except SensingFailure as e:
                failure = e
                self.log(f"     sensing {part} failed ({e.reason}: {e.detail}); hint {hint}")
                if len(tried) == len(self._hints(part, near)):
                    hints += [h for h in self._overhead_hints() if h not in tried]
            finally:
                self.res.sensing_requests += 1
        if det is None:
            assert failure is not None
            self.res.reason = (
                f"sensing: {failure.reason} ({part}, {len(tried)} look(s): {failure.detail})"
            )
            raise failure
        if len(tried) > 1:
            self.recover("sensed_again", part=part, looks=len(tried), reason=failure.reason)
        self._forget_alike_at(part, det.x, det.y)
        b = self.belief.sensed(det)
        if self.unc is not None and b.T_world_part is not None:
            self.unc.located(det, b.T_world_part, self.belief.models[part].center_mass)
        self.log(
            f"     sensed {part}: {det.pose_class} at ({det.x:.4f}, {det.y:.4f}) m, "
            f"theta {math.degrees(det.theta):.1f} deg [{det.source}] -> {b.pose_id}"
        )

    def _forget_alike_at(self, part: str, x: float, y: float) -> None:
        """An alike instance believed on the table where ``part`` was just found is not there
        (two beliefs cannot hold one object): it is unknown again, to be located anew."""
        for p in self.alike(part)[1:]:
            b = self.belief[p]
            if b.state != "table" or b.T_world_part is None:
                continue
            lo, hi = self.belief.aabb(p)
            if lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]:
                self.log(f"     {p} is not where it was believed: {part} lies there")
                self.belief.lost(p)
                self.left_slot(p)

    def _locate(self, part: str, hint):
        """``sensor.locate``; where other instances of the part's model are believed on the
        table, a sensor that takes ``avoid_xy`` is told so (they look alike): first all of
        them, then, if that finds nothing, only those not disturbed since (a disturbed one
        may have moved away from where it was believed)."""
        firm, stale = [], []
        for p in self.alike(part)[1:]:
            b = self.belief[p]
            if b.state == "table" and b.T_world_part is not None:
                lo, hi = self.belief.aabb(p)
                xy = (float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2)
                (stale if b.stale else firm).append(xy)
        if not (firm or stale) or not getattr(self.sensor, "accepts_avoid_xy", False):
            return self.sensor.locate(part, hint_xy=hint)
        try:
            return self.sensor.locate(part, hint_xy=hint, avoid_xy=firm + stale)
        except SensingFailure:
            if not stale:
                raise
            return self.sensor.locate(part, hint_xy=hint, avoid_xy=firm)

    def reveal_near(self, part: str) -> None:
        """Before ``part`` is grasped: an object the overhead view shows within REVEAL_RADIUS
        that no belief accounts for is one of the parts not located yet; it is located now,
        so the grasp is chosen with it in the scene. Only sensors with an overhead view."""
        overhead = getattr(self.sensor, "overhead", None)
        unknown = [p for p, b in self.belief.parts.items() if b.state == "unknown" and p != part]
        if overhead is None or not unknown or self.belief[part].T_world_part is None:
            return
        lo, hi = self.belief.aabb(part)
        centre = ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2)
        try:
            with self.timing("sensing"):
                blobs = overhead()
        except IrasError:
            return
        self.res.sensing_requests += 1
        for blob in blobs:
            xy = (float(blob.xy[0]), float(blob.xy[1]))
            if math.dist(xy, centre) > REVEAL_RADIUS or self._accounted(xy):
                continue
            for p in dict.fromkeys(unknown):  # the first whose model is seen there
                if self.belief[p].state != "unknown":
                    continue
                try:
                    with self.timing("sensing"):
                        det = self._locate(p, xy)
                except SensingFailure:
                    continue
                finally:
                    self.res.sensing_requests += 1
                if math.dist((det.x, det.y), xy) <= REVEAL_RADIUS / 2:
                    b = self.belief.sensed(det)
                    self.log(
                        f"     sensed {p} beside {part}: {det.pose_class} at ({det.x:.4f}, "
                        f"{det.y:.4f}) m [{det.source}] -> {b.pose_id}"
                    )
                    break

    def _accounted(self, xy) -> bool:
        """Some believed part lies at table point ``xy``."""
        for b in self.belief.parts.values():
            if b.T_world_part is None:
                continue
            lo, hi = self.belief.aabb(b.name)
            if lo[0] - 0.01 <= xy[0] <= hi[0] + 0.01 and lo[1] - 0.01 <= xy[1] <= hi[1] + 0.01:
                return True
        return False

    def relocate(self, part: str, var: str, why: str) -> None:
        self.sense(part)
        self.net.bindings[var] = self.belief[part].pose_id
        self.log(f"     re-located {part} ({why})")

    def reinterpret(self, part: str, grasp, believed, width: float) -> bool:
        """A probing grasp: vision read ``part`` one way of several it could not tell apart
        (``believed`` = (pose, alternatives, class) before the pickup), the jaws closed with
        ``grasp`` and measured ``width``. If an alternative reading explains that width
        (:func:`~iras.execution.belief.reading_for_width`), the part lies that way: believed
        so (the jaws opened where they closed, it has not moved); returns whether one did."""
        T_world_part, alternatives, cls = believed
        model = self.belief.models[part]
        alt = reading_for_width(model, alternatives, grasp, T_world_part, width, JAW_WIDTH_TOL)
        if alt is None:
            return False
        det = PartDetection(
            part,
            str(alt["pose_class"]),
            float(alt["x"]),
            float(alt["y"]),
            float(alt["theta"]),
            source="probing grasp",
        )
        self.belief.sensed(det)
        self.recover(
            "ambiguity_resolved",
            counted=False,
            part=part,
            read=cls,
            is_=alt["pose_class"],
            width_mm=round(width * 1000, 2),
        )
        return True

    def reset_part(self, part: str, gvar: str, lost: bool = False) -> None:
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
            self.left_slot(part)
            self.belief[part].stale = True
            if self.belief[part].state != "unknown":
                self.belief.lost(part)

    # -- the loop ----------------------------------------------------------------------------
    def run(self) -> None:
        """Carry out the plan; raises an :class:`IrasError` when it cannot."""
        while self.net.remaining():
            a = self.net.next_action()
            t0 = time.perf_counter()
            executor = self.registry.executor(a.name)
            try:
                note = executor(self, a)
            except Replan:
                note = None
            if note is None:
                continue  # not executed yet (replanned)
            self.net.mark_done(a.id)
            self._uncertainty_after(executor, a)
            self.record(a, (time.perf_counter() - t0) * 1e3, str(note))
        self.res.success = True


__all__ = ["EpisodeResult", "Execution"]
