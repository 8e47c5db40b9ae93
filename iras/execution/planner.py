"""The assembly execution planner (Sec. VIII, items 1-4).

For a pickup whose part has been located, :meth:`ExecutionPlanner.decide`

1. applies ``reachable`` at the part's pose to the grasps of its pose class (the arc
   constraint between the pickup's grasp and pose variables, Fig. 14 c);
2. applies ``reachable`` (fixture) or ``mate_reachable`` (assemble) at the pose the later
   action needs to the grasps its label set permits (the arc between the grasp variable and
   the later pose variable);
3. if no permitted grasp satisfies both, finds the regrasp chain as a shortest path from P0 to
   Pf in G* (:mod:`iras.execution.regrasp`), with putdowns on free spots of the regrasp area,
   and splices it into both networks (:meth:`~iras.execution.network.ExecNetwork.splice_regrasp`).

What to run next is the scheduler's rule (:meth:`ExecNetwork.next_action`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from iras.errors import IrasError
from iras.execution.belief import Belief
from iras.execution.network import ExecNetwork, RegraspStep
from iras.execution.regrasp import RegraspChain, RegraspPlanner
from iras.execution.tolerances import MATE_APPROACH, PUTDOWN_GAP
from iras.geometry import grasp_by_id, load_part, pickup_grasps
from iras.geometry.cell import CellModel
from iras.geometry.grasp_sets import fixture_pose_for
from iras.geometry.mates import mated_pose
from iras.geometry.poses import register_pose
from iras.kinematics.model import Puma762
from iras.kinematics.reach import ReachResult, mate_reachable, reachable
from iras.planning.plan import PlannedAction
from iras.planning.terms import LIST, Term


class ExecutionPlanningError(IrasError):
    """The execution planner cannot instantiate an action (with the reason)."""

    exit_code = 1


@dataclass
class Goal:
    """Where a held part must go next: the later action's target and its permitted grasps."""

    action: PlannedAction
    kind: str  # "fixture" or "assemble"
    T_world_target: np.ndarray = field(repr=False)
    grasps: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)
    target_var: str = ""


@dataclass
class PickupDecision:
    """What the planner decided for a pickup: its grasp and joint configurations, the chain
    spliced before it (empty: no regrasp), and the goal it serves."""

    grasp: str
    q_approach: np.ndarray
    q_grasp: np.ndarray
    goal: Goal | None
    chain: RegraspChain | None = None
    spliced: list[str] = field(default_factory=list)


def pairs_of(term: Term) -> tuple[tuple[str, str], ...]:
    """Contact face pairs ``[a-b, ...]`` (a plan term) as tuples."""
    items = term[1:] if isinstance(term, tuple) and term and term[0] == LIST else term
    return tuple((str(p[1]), str(p[2])) for p in items)


def vector_of(term: Term) -> np.ndarray:
    items = term[1:] if isinstance(term, tuple) and term and term[0] == LIST else term
    return np.array([float(v) for v in items])


class ExecutionPlanner:
    """Execution planning for one cell; reused by every episode of a process.

    Args:
        robot: the arm.
        cell: the cell model.
        regrasp_area: the area of the table reserved for regrasping (its centre is the
            putdown spot; the plan's putdown actions name the area and a slot of it).
    """

    def __init__(self, robot: Puma762, cell: CellModel, regrasp_area: str = "regrasp_area"):
        self.robot = robot
        self.cell = cell
        self.regrasp_area = regrasp_area
        c = cell.area(regrasp_area).center
        self.spot_xy = (float(c[0]), float(c[1]))
        self._regrasp: dict[str, RegraspPlanner] = {}
        self._mate_cache: dict[tuple, dict] = {}
        self._fixture_cache: dict[tuple, dict] = {}
        self.last_line: tuple[str, str, ReachResult] | None = None

    def regrasp_planner(self, part: str) -> RegraspPlanner:
        rp = self._regrasp.get(part)
        if rp is None:
            rp = self._regrasp[part] = RegraspPlanner(self.robot, part, self.spot_xy, self.cell)
        return rp

    # -- arc constraints ----------------------------------------------------------------
    def reach_at_pose(self, belief: Belief, part: str, q_ref) -> ReachResult:
        """``reachable`` of every table-free grasp of the part's pose class, where it lies."""
        b = belief[part]
        model = belief.models[part]
        gs = pickup_grasps(model, b.pose_class)
        return reachable(self.robot, belief.scene, gs, b.T_world_part, q_ref=q_ref)

    def line_ok(self, belief: Belief, part: str, grasp_id: str, q_ref) -> bool:
        """The straight approach line of one grasp at the part's pose is free too, and no
        other part lies between the jaws (they would close on two parts)."""
        b = belief[part]
        g = grasp_by_id(belief.models[part], grasp_id)
        if not jaws_clear(belief, part, g, b.T_world_part, self.cell.gripper):
            return False
        rr = reachable(self.robot, belief.scene, [g], b.T_world_part, q_ref=q_ref, check_line=True)
        #: the line-checked result of the grasp a decision just chose: the pickup carried out
        #: at once (same scene, same arm configuration) uses it instead of solving it again
        self.last_line = (part, grasp_id, rr)
        return bool(rr.feasible[0])

    def goal_of(self, net: ExecNetwork, pickup: PlannedAction, belief: Belief, q_ref) -> Goal:
        """The later action's target and the permitted grasps the arm reaches there."""
        consumer = net.consumer_of_holding(pickup)
        if consumer is None:
            raise ExecutionPlanningError(f"nothing in the plan uses what {pickup.text} holds")
        part, grasp_var = pickup.args[0], pickup.args[1]
        labels = net.variables.get(grasp_var)
        model = load_part(part)
        if labels is None:
            raise ExecutionPlanningError(f"{grasp_var} has no label set")
        gs = [grasp_by_id(model, str(g)) for g in labels]
        if consumer.name == "fixture":
            fixture, pairs = str(consumer.args[1]), pairs_of(consumer.args[2])
            fp = fixture_pose_for(part, fixture, pairs)
            key = (part, fixture, pairs)
            hit = self._fixture_cache.get(key)
            if hit is None:
                scene = belief.scene
                res = reachable(
                    self.robot,
                    scene,
                    gs,
                    fp.T_world_placed,
                    approach=self.cell.fixture(fixture).approach_point_world,
                    ignore=(f"part/{part}",),
                    check_line=True,
                )
                hit = {
                    res.ids[i]: (res.q_approach[i], res.q_target[i])
                    for i in np.flatnonzero(res.feasible)
                }
                self._fixture_cache[key] = hit
            return Goal(consumer, "fixture", fp.T_world_placed, dict(hit), str(consumer.args[3]))
        if consumer.name == "assemble":
            fixed = str(consumer.args[1])
            mate = mated_pose(str(consumer.args[2]))
            fb = belief[fixed]
            if fb.T_world_part is None:
                raise ExecutionPlanningError(f"the pose of {fixed} is not known for the mate")
            T_fixed = fb.T_world_part
            key = (part, fixed, mate.mate.id, tuple(np.round(T_fixed[:3, :].ravel(), 4)))
            hit = self._mate_cache.get(key)
            if hit is None:
                res = mate_reachable(
                    self.robot,
                    belief.scene,
                    gs,
                    T_fixed,
                    mate.T_other_part,
                    approach=-mate.insertion * MATE_APPROACH,
                    fixed_name=fixed,
                    held=(part, model.mesh),
                    check_line=True,
                )
                hit = {
                    res.ids[i]: (res.q_approach[i], res.q_target[i])
                    for i in np.flatnonzero(res.feasible)
                }
                self._mate_cache[key] = hit
            fpos = next(
                (
                    str(t[5])
                    for t in consumer.pre
                    if isinstance(t, tuple) and t[0] == "fixtured" and len(t) == 6 and t[1] == fixed
                ),
                fixed,
            )
            return Goal(consumer, "assemble", T_fixed @ mate.T_other_part, dict(hit), fpos)
        raise ExecutionPlanningError(f"{consumer.text} after a pickup is not supported")

    # -- the decision ---------------------------------------------------------------------
    def spot_is_free(self, belief: Belief, part: str) -> bool:
        """True when no other part's footprint lies near the putdown spot."""
        r = _radius(belief, part) + PUTDOWN_GAP
        x, y = self.spot_xy
        for b in belief.parts.values():
            if b.name == part or b.T_world_part is None or b.state != "table":
                continue
            lo, hi = belief.aabb(b.name)
            if lo[0] - r < x < hi[0] + r and lo[1] - r < y < hi[1] + r:
                return False
        return True

    def decide(
        self, net: ExecNetwork, pickup: PlannedAction, belief: Belief, q_ref, slots: list[str]
    ) -> PickupDecision:
        """Instantiate ``pickup`` (and splice a regrasp chain when needed); see the module
        docstring. Binds the grasp variables and posts the arc constraints in ``net``.

        Args:
            slots: the free slots of the regrasp area, in order; the chain's putdowns take
                them one after the other (the first is reused when they run out).

        Raises:
            NoRegraspPath: no chain connects the part's pose with a permitted grasp.
            ExecutionPlanningError: the later action is not one this planner handles, or
                the regrasp spot is occupied.
        """
        part, grasp_var, pos_var = (str(a) for a in pickup.args)
        b = belief[part]
        self.last_line = None
        here = self.reach_at_pose(belief, part, q_ref)
        at_pose = {
            here.ids[i]: (here.q_approach[i], here.q_target[i])
            for i in np.flatnonzero(here.feasible)
        }
        # the approach lines are checked only for the grasps about to be used (below)
        line_checked: dict[str, bool] = {}

        def usable(g: str) -> bool:
            if g not in line_checked:
                line_checked[g] = self.line_ok(belief, part, g, q_ref)
            return line_checked[g]

        goal = self.goal_of(net, pickup, belief, q_ref)
        labels = set(net.variables.get(grasp_var) or ())
        net.constrain_arc(grasp_var, pos_var, {(g, b.pose_id) for g in at_pose if g in labels})
        target_labels = net.variables.get(goal.target_var) or (goal.target_var,)
        net.constrain_arc(grasp_var, goal.target_var, {(g, target_labels[0]) for g in goal.grasps})
        both = sorted(
            (g for g in at_pose if g in goal.grasps),
            key=lambda x: _joint_cost(at_pose[x][0], q_ref),
        )
        for g in both:
            if usable(g):
                net.bind(grasp_var, g)
                return PickupDecision(g, at_pose[g][0], at_pose[g][1], goal)
            del at_pose[g]
        if not self.spot_is_free(belief, part):
            raise ExecutionPlanningError(
                f"{part} needs a regrasp but another part lies on the "
                f"putdown spot of {self.regrasp_area}"
            )
        rp = self.regrasp_planner(part)
        for _ in range(8):
            chain = rp.search(b.T_world_part, at_pose.keys(), goal.grasps.keys())
            first = chain.steps[0][0] if chain.steps else chain.final_grasp
            if usable(first):
                break
            del at_pose[first]
        steps = []
        for k, (g, pl, _alts) in enumerate(chain.steps):
            pid = register_pose(
                pl.T_world_part,
                part=part,
                kind="placed",
                key=("regrasp", part, self.spot_xy, pl.label),
            )
            slot = (
                slots[k] if k < len(slots) else (slots[0] if slots else f"{self.regrasp_area}_s1")
            )
            steps.append(RegraspStep(g, pid, pl.pose_class, self.regrasp_area, slot))
        new_ids = net.splice_regrasp(pickup.id, steps) if steps else []
        net.bind(grasp_var, chain.final_grasp)
        if not steps:
            g = chain.final_grasp
            return PickupDecision(g, at_pose[g][0], at_pose[g][1], goal)
        first = chain.steps[0][0]
        return PickupDecision(first, at_pose[first][0], at_pose[first][1], goal, chain, new_ids)


def _radius(belief: Belief, part: str) -> float:
    b = np.asarray(belief.models[part].mesh.bounds)
    return float(np.linalg.norm(b[1, :2] - b[0, :2]) / 2.0)


def _joint_cost(q, q_ref) -> float:
    if q_ref is None:
        return 0.0
    return float(np.abs(np.asarray(q) - np.asarray(q_ref)).max())


def jaws_clear(belief: Belief, part: str, grasp, T_world_part, gripper) -> bool:
    """True when no other known part reaches into the space between the open jaw pads
    (TCP frame box: the pads' x and z extent, the pre-grasp opening across), with a margin."""
    T_world_tcp = np.asarray(T_world_part) @ grasp.T_part_tcp
    T_tcp_world = np.linalg.inv(T_world_tcp)
    x0, x1 = gripper.pad_x
    z0, z1 = gripper.pad_z
    half = grasp.pregrasp_opening / 2.0 + PUTDOWN_GAP / 4
    lo = np.array([x0 - PUTDOWN_GAP / 4, -half, z0 - PUTDOWN_GAP / 4])
    hi = np.array([x1 + PUTDOWN_GAP / 4, half, z1 + PUTDOWN_GAP / 4])
    for other in belief.parts.values():
        if other.name == part or other.T_world_part is None:
            continue
        T = T_tcp_world @ other.T_world_part
        v = np.asarray(belief.models[other.name].mesh.vertices) @ T[:3, :3].T + T[:3, 3]
        if np.all(v.max(axis=0) >= lo) and np.all(v.min(axis=0) <= hi):
            return False
    return True
