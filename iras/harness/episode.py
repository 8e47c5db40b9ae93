"""One assembly episode in the simulated cell: the one place where the simulator's truth meets
execution.

:class:`EpisodeRunner` holds what every episode of a process shares: the scenario, the task plan
(computed once per goal, cell and rule files by :func:`iras.planning.plan_goal`, cached), the
registry of executors and evaluators (built-ins plus the Python modules beside the scenario's
rule files), the arm model and the execution planner with its G* per part.
:meth:`EpisodeRunner.run` plays one throw:

1. before anything moves, every action of the plan must have an executor and every posted
   constraint kind an evaluator (:func:`~iras.execution.executors.check_plan`, exit 2 naming
   the missing one and its rule file);
2. the simulated cell throws the scenario's part instances (seeded) and the sensor is made
   (vision: cameras rendering the simulated cell; truth: the simulator's truth with noise);
3. :class:`~iras.execution.session.Execution` carries the plan out through the cell
   interface only;
4. the augmented plan goes through the task planner's independent validator, and the
   simulator judges every goal condition against its own world state
   (:func:`iras.harness.judge.judge_goal`) and re-checks every motion (``violations()``),
   whatever the execution layer believes.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

from iras.errors import IrasError, RuleFileError, SetupError
from iras.execution.executors import Registry, check_plan, load_registry
from iras.execution.planner import ExecutionPlanner
from iras.execution.session import EpisodeResult, Execution
from iras.geometry import load_cell
from iras.harness.scenario import Scenario, load_scenario
from iras.interfaces.noise import NoiseSpec
from iras.kinematics.errors import KinematicsError
from iras.kinematics.model import load_puma762
from iras.planning.plan import Plan
from iras.sim.faults import FaultRates

SENSORS = ("truth", "vision")


def rule_sources(plan: Plan) -> dict[str, str]:
    """Action name -> the rule file that defines it (for messages), from the Prolog clauses."""
    from iras.planning.planner import action_sources

    names = {a.name for a in plan.actions}
    return {n: f for n, f in action_sources().items() if n in names}


class EpisodeRunner:
    """Runs episodes of one scenario; the task plan is computed once and reused.

    Args:
        scenario: a :class:`Scenario` or its name (or file).
        sensor: ``"truth"`` (the simulator's truth with the scenario's noise) or ``"vision"``.
        plan: a plan computed elsewhere (a batch's parent process), reused as it is.
        noise: the cell's declared accuracy (:class:`~iras.interfaces.noise.NoiseSpec`); None:
            the scenario's (its ``noise`` object; none when it has none). The cell draws its
            errors inside it, the sensor reports bounds with it, the execution reasons with it.
        uncertainty: let the execution check each action's uncertainty before it
            (``--uncertainty on|off``).

    Raises:
        InvalidValue: unknown sensor or scenario.
        RuleFileError, ExecutorModuleError: a rule file or its executor module is unusable.
        MissingExecutor: the plan needs an action or constraint nothing carries out.
        PlanningFailed: the goal has no plan.
    """

    def __init__(
        self,
        scenario: Scenario | str = "peg_in_block_clamp",
        sensor: str = "truth",
        plan: Plan | None = None,
        noise: NoiseSpec | None = None,
        uncertainty: bool = True,
    ):
        from iras.errors import InvalidValue
        from iras.planning import PlanInfo, plan_goal

        self.scenario = load_scenario(scenario) if isinstance(scenario, str) else scenario
        self.noise = noise if noise is not None else self.scenario.noise
        if not isinstance(self.noise, NoiseSpec):
            raise InvalidValue("noise", noise, "must be a NoiseSpec")
        self.uncertainty = bool(uncertainty)
        if sensor not in SENSORS:
            raise InvalidValue("sensor", sensor, f"use {' or '.join(SENSORS)}")
        self.sensor_kind = sensor
        t0 = time.perf_counter()
        rules = list(self.scenario.rules)
        from iras.planning.planner import load_rules

        if plan is None:
            self.plan, self.plan_info = plan_goal(self.scenario.goal, rules=rules)
            self.task_planning_ms = (time.perf_counter() - t0) * 1e3
        else:
            self.plan = plan
            self.plan_info = PlanInfo(self.scenario.goal, "reused", 0.0, 0.0, "")
            self.task_planning_ms = 0.0
        from iras.execution.network import action_schemas

        action_schemas()  # starts the engine: SetupError here, before any episode
        load_rules(rules)  # (a plan from the cache loaded none): executors and messages need them
        self.registry: Registry = load_registry(rules)
        check_plan(self.plan, self.registry, rule_sources(self.plan))
        self.cell_model = load_cell()
        self.parts = dict(self.scenario.parts)
        self._check_parts()
        self.robot = load_puma762(self.cell_model)
        self.planner = ExecutionPlanner(self.robot, self.cell_model, self.scenario.regrasp_area)
        for p, m in self.parts.items():
            self.planner.regrasp_planner(p, m).gstar  # noqa: B018 (load G* once per process)
        self._vision = None
        self.last_cell: Any = None  # the KinematicCell of the last episode
        if self.sensor_kind == "vision":
            self.vision_data()  # trains what the parts need before the first episode

    def _check_parts(self) -> None:
        """Every part the plan acts on is thrown (an instance of the scenario)."""
        from iras.errors import InvalidValue

        acted = {str(a.args[0]) for a in self.plan.actions if a.args and isinstance(a.args[0], str)}
        named = {
            p
            for p in acted
            if p in self.cell_model.instances
            or p in self.parts
            or any(p == m for m in self.parts.values())
        }
        missing = sorted(p for p in named if p not in self.parts)
        if missing:
            raise InvalidValue(
                f"parts of scenario {self.scenario.name}",
                sorted(self.parts),
                f"the plan acts on {', '.join(missing)}, which the scenario does not throw",
            )

    # -- sensors -----------------------------------------------------------------------
    def make_sensor(self, cell, seed: int):
        """The sensor of an episode; the cell's cameras are attached whichever it is (a
        user's executor may take images)."""
        from iras.sim.cameras import gripper_camera, overhead_camera, settings_for_noise

        st = settings_for_noise(self.noise)
        cell.attach_camera("overhead", overhead_camera(st))
        cell.attach_camera("gripper", gripper_camera(st))
        if self.sensor_kind == "truth":
            from iras.sim.truth_sensor import TruthSensor

            return TruthSensor(
                cell, self.scenario.noise_xy_m, self.scenario.noise_theta_rad, seed=seed
            )
        from iras.sensing.sensor import VisionSensor, fixture_points

        vd = self.vision_data()
        return VisionSensor(
            cell,
            exemplars=vd.exemplars,
            calibration=vd.calibration,
            fixtures_xy=fixture_points(self.cell_model),
            models=self.parts,
            noise=self.noise,
        )

    def vision_data(self):
        """The vision data of the scenario's part models (:func:`iras.harness.vision.vision_for`:
        shipped, cached, or trained now with one line on stderr); once per runner."""
        if self._vision is None:
            from iras.harness.vision import vision_for

            self._vision = vision_for(
                sorted(set(self.parts.values())),
                progress=lambda line: print(line, file=sys.stderr, flush=True),
            )
        return self._vision

    # -- the episode -----------------------------------------------------------------------
    def execution(self, cell, seed: int, res: EpisodeResult) -> Execution:
        """The execution of the plan on ``cell`` (with its sensor), recording into ``res``."""
        return Execution(
            self.plan,
            self.registry,
            cell,
            self.make_sensor(cell, seed),
            self.robot,
            self.cell_model,
            self.planner,
            self.parts,
            res,
            noise=self.noise,
            uncertainty=self.uncertainty,
        )

    def run(self, seed: int = 0, faults: FaultRates | None = None) -> EpisodeResult:
        from iras.sim.cell import KinematicCell

        faults = faults or FaultRates()
        t_start = time.perf_counter()
        res = EpisodeResult(seed=seed, scenario=self.scenario.name, sensor=self.sensor_kind)
        res.faults = {"rates": faults.as_spec(), "injected": {}}
        cell = KinematicCell(
            self.cell_model, parts=self.parts, seed=seed, faults=faults, noise=self.noise
        )
        self.last_cell = cell  # the truth of the last episode (noise_drawn, for reports)
        res.thrown = {e.kind: e.data for e in cell.events if e.kind == "throw"}.get(
            "throw", {}
        ).get("parts", {})
        ex = self.execution(cell, seed, res)
        try:
            ex.run()
        except (SetupError, RuleFileError):
            raise  # the environment or a rule file is unusable: bad input, not a failed episode
        except (IrasError, KinematicsError) as e:
            res.reason = res.reason or f"{type(e).__name__}: {e}"
        except Exception as e:  # a bug (ours or a user's executor) ends the episode, not the batch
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
            execution_planning=round(ex.timings["execution_planning"], 3),
            sensing=round(ex.timings["sensing"], 3),
            motion_checks=round(ex.monitor.stats.motion_checks_ms, 3),
            uncertainty=round(ex.timings.get("uncertainty", 0.0), 3),
        )
        t_checks = time.perf_counter()
        self.judge(ex, cell)
        res.timings_ms["simulator_checks"] = round((time.perf_counter() - t_checks) * 1e3, 3)
        res.timings_ms["total"] = round((time.perf_counter() - t_start) * 1e3, 3)
        return res

    # -- the verdict ---------------------------------------------------------------------------
    def judge(self, ex: Execution, cell: Any) -> None:
        """The validator on the augmented plan, the simulator's episode checks and its judgement
        of every goal condition decide success, whatever execution believes."""
        from iras.harness.judge import judge_goal
        from iras.planning import validate

        res = ex.res
        try:
            res.plan_problems = [str(p) for p in validate(ex.net.to_plan())]
        except IrasError as e:
            res.plan_problems = [f"validator: {e}"]
        res.arcs = ex.net.arc_lines()
        res.violations = list(cell.violations())
        injected: dict[str, int] = {}
        for ev in cell.events:
            f = ev.data.get("fault") if isinstance(ev.data, dict) else None
            if f:
                injected[f] = injected.get(f, 0) + 1
        res.faults["injected"] = injected
        res.sim_time_s = round(float(cell.time), 3)
        checks = judge_goal(
            self.plan.goal, cell, self.registry.judges, variables=self.plan.variables
        )
        res.goal_checks = [c.to_json() for c in checks]
        errs = [c.error for c in checks if c.error and "position_mm" in c.error]
        if errs:
            worst = max(errs, key=lambda e: e.get("position_mm") or math.inf)
            res.final_error = {
                "position_mm": worst.get("position_mm"),
                "angle_deg": worst.get("angle_deg"),
            }
        else:
            res.final_error = {"position_mm": None, "angle_deg": None}
        if res.success:
            problems = []
            if res.violations:
                problems.append(f"episode check: {res.violations[0]}")
            problems += [f"goal check: {c.condition}: {c.detail}" for c in checks if not c.ok]
            if res.plan_problems:
                problems.append(f"plan validator: {res.plan_problems[0]}")
            if problems:
                res.success = False
                res.reason = "; ".join(problems)
        elif not res.reason:
            res.reason = "the episode stopped"


__all__ = ["EpisodeResult", "EpisodeRunner", "rule_sources"]
