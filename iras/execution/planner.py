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

import math
from dataclasses import dataclass, field

import numpy as np

from iras.errors import IrasError
from iras.execution.belief import Belief
from iras.execution.constraints import Satisfying, grasp_var_of
from iras.execution.network import RegraspStep
from iras.execution.regrasp import RegraspChain, RegraspPlanner
from iras.execution.tolerances import PUTDOWN_GAP, REGRASP_YAW_STEP, SETDOWN_CLEARANCE
from iras.geometry import grasp_by_id, pickup_grasps, placement_transform
from iras.geometry.cell import CellModel
from iras.geometry.errors import NoRegraspPath
from iras.geometry.poses import register_pose
from iras.geometry.stable_poses import pose_class, stable_pose_classes
from iras.kinematics.model import Puma762
from iras.kinematics.reach import ReachResult, reachable
from iras.planning.plan import PlannedAction
from iras.planning.terms import LIST, Term, to_text


class ExecutionPlanningError(IrasError):
    """The execution planner cannot instantiate an action (with the reason)."""

    exit_code = 1


@dataclass
class Goal:
    """Where a held part must go next: the later action and the permitted grasps its posted
    constraints admit (grasp id -> configurations at the approach and the target)."""

    action: PlannedAction
    kind: str  # the later action's name
    grasps: Satisfying = field(default_factory=dict, repr=False)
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


class ExecutionPlanner:
    """Execution planning for one cell; reused by every execution of a process.

    Every decision is taken against the constraints the task planner posted (evaluated
    through the registry, with the posted numbers: :meth:`Execution.evaluate`), whatever the
    action that consumes what a pickup holds: a fixture, a mate, a putdown (into a regrasp
    slot, the storage bin, an area before a mate on the table) or a user's action.

    Args:
        robot: the arm.
        cell: the cell model.
        regrasp_area: the area of the table reserved for regrasping (its slots are the
            putdown spots of regrasp chains).
    """

    def __init__(self, robot: Puma762, cell: CellModel, regrasp_area: str = "regrasp_area"):
        self.robot = robot
        self.cell = cell
        self.regrasp_area = regrasp_area
        area = cell.area(regrasp_area)
        #: the putdown spot of each slot of the regrasp area (the centre when it has none)
        self.spots: dict[str, tuple[float, float]] = {
            s: (float(c[0]), float(c[1])) for s in area.slot_names for c in [area.slot_center(s)]
        } or {f"{regrasp_area}_s1": (float(area.center[0]), float(area.center[1]))}
        self._regrasp: dict[tuple[str, tuple[float, float]], RegraspPlanner] = {}
        self._target_cache: dict[tuple, Satisfying] = {}
        #: the line-checked reach ``(part, grasp, q_approach, q_target)`` of the grasp a
        #: decision just chose: the pickup carried out at once (same scene, same arm
        #: configuration) uses it instead of solving it again
        self.last_line: tuple[str, str, np.ndarray, np.ndarray] | None = None

    def regrasp_planner(self, part: str, model: str | None = None, slot: str | None = None):
        """The G* regrasp planner of ``part`` (model ``model``) at a slot's spot."""
        spot = self.spots.get(slot or "", next(iter(self.spots.values())))
        key = (model or part, spot)
        rp = self._regrasp.get(key)
        if rp is None:
            rp = self._regrasp[key] = RegraspPlanner(self.robot, model or part, spot, self.cell)
        return rp

    # -- constraints --------------------------------------------------------------------
    def _own(self, ctx, action: PlannedAction, gvar: str, pvar: str) -> list[Term]:
        """The constraints posted for ``action`` on its grasp (the table approach of the
        cell database when nothing was posted)."""
        own = [c for c in ctx.constraints_of(action) if grasp_var_of(c) == gvar]
        return own or [("reachable", gvar, pvar, self.cell.approach_distances["table"])]

    def _evaluate_all(
        self, ctx, action, terms, grasps, check_line: bool, cache: bool = False
    ) -> Satisfying:
        """The grasps satisfying every term (the configurations of the first)."""
        out: Satisfying | None = None
        for term in terms:
            key = None
            if cache:
                poses = tuple(
                    tuple(np.round(np.asarray(T)[:3, :].ravel(), 4))
                    for v in term[1:]
                    if isinstance(v, str) and (T := ctx.pose_of(v)) is not None
                )
                key = (action.name, to_text(term), poses, tuple(sorted(g.id for g in grasps)))
            hit = self._target_cache.get(key) if key is not None else None
            if hit is None:
                hit = ctx.evaluate(action, term, grasps, check_line=check_line)
                if key is not None:
                    self._target_cache[key] = hit
            out = dict(hit) if out is None else {g: v for g, v in out.items() if g in hit}
            grasps = [g for g in grasps if g.id in out]
        return out or {}

    def choose_placement(self, ctx, putdown: PlannedAction, grasp_ids, prefer=()) -> Satisfying:
        """Bind the pose variable of a putdown of the plan: its slot's spot, a pose class of
        the variable's label set, the first yaw (30-degree steps) at which its posted
        constraints admit one of ``grasp_ids`` (one of ``prefer`` if any yaw does).
        Returns the grasps admitted there.

        Raises:
            ExecutionPlanningError: no yaw of any permitted class admits a grasp.
        """
        part, area, slot, pvar = (str(x) for x in putdown.args)
        b = ctx.belief[part]
        model = ctx.belief.models[part]
        classes = [str(c) for c in (ctx.net.variables.get(pvar) or ())] or [b.pose_class]
        xy = self.cell.area(area).slot_center(slot)[:2]
        gvar = next(
            (str(t[2]) for t in putdown.pre if isinstance(t, tuple) and t[0] == "holding"), ""
        )
        terms = self._own(ctx, putdown, gvar, pvar)
        grasps = [grasp_by_id(model, g) for g in sorted(grasp_ids)]
        fallback = None
        for cls in classes:
            pc = pose_class(model, cls)
            for k in range(round(2 * math.pi / REGRASP_YAW_STEP)):
                yaw = k * REGRASP_YAW_STEP
                T = placement_transform(pc, yaw, xy)
                pid = register_pose(
                    T, part=part, kind="placed", key=("placed", part, slot, cls, round(yaw, 6))
                )
                ctx.net.bindings[pvar] = pid
                ok = self._evaluate_all(ctx, putdown, terms, grasps, check_line=True)
                if ok and (not prefer or set(ok) & set(prefer)):
                    return ok
                if ok and fallback is None:
                    fallback = (pid, ok)
                del ctx.net.bindings[pvar]
        if fallback is not None:
            ctx.net.bindings[pvar] = fallback[0]
            return fallback[1]
        raise ExecutionPlanningError(
            f"{putdown.text}: no placement of {part} in {slot} ({', '.join(classes)}) "
            "is reachable with a permitted grasp"
        )

    def goal_of(self, ctx, pickup: PlannedAction, at_pose=()) -> Goal:
        """The action that consumes what ``pickup`` holds, and the grasps of the pickup's
        label set that its posted constraints admit (its pose chosen first when it is a
        putdown of the plan whose pose is still free)."""
        net = ctx.net
        consumer = net.consumer_of_holding(pickup)
        if consumer is None:
            raise ExecutionPlanningError(f"nothing in the plan uses what {pickup.text} holds")
        part, grasp_var = str(pickup.args[0]), str(pickup.args[1])
        labels = net.variables.get(grasp_var)
        if labels is None:
            raise ExecutionPlanningError(f"{grasp_var} has no label set")
        model = ctx.belief.models[part]
        terms = [c for c in ctx.constraints_of(consumer) if grasp_var_of(c) == grasp_var]
        if consumer.name == "putdown" and str(consumer.args[3]) not in net.bindings:
            ok = self.choose_placement(ctx, consumer, {str(g) for g in labels}, prefer=at_pose)
            return Goal(consumer, consumer.name, ok, str(consumer.args[3]))
        if not terms:  # nothing posted on the grasp: every permitted grasp will do
            return Goal(consumer, consumer.name, {str(g): (None, None) for g in labels}, "")
        gs = [grasp_by_id(model, str(g)) for g in labels]
        ok = self._evaluate_all(ctx, consumer, terms, gs, check_line=True, cache=True)
        target_var = str(terms[0][2]) if len(terms[0]) > 2 else ""
        return Goal(consumer, consumer.name, ok, target_var)

    # -- the decision ---------------------------------------------------------------------
    def spot_is_free(self, belief: Belief, part: str, spot: tuple[float, float]) -> bool:
        """True when no other part's footprint lies near the putdown ``spot``."""
        r = _radius(belief, part) + PUTDOWN_GAP
        x, y = spot
        for b in belief.parts.values():
            if b.name == part or b.T_world_part is None or b.state != "table":
                continue
            lo, hi = belief.aabb(b.name)
            if lo[0] - r < x < hi[0] + r and lo[1] - r < y < hi[1] + r:
                return False
        return True

    def line_ok(self, ctx, pickup: PlannedAction, terms, grasp_id: str) -> bool:
        """The straight approach line of one grasp at the part's pose is free too, and no
        other part lies between the jaws (they would close on two parts)."""
        part = str(pickup.args[0])
        b = ctx.belief[part]
        g = grasp_by_id(ctx.belief.models[part], grasp_id)
        if not jaws_clear(ctx.belief, part, g, b.T_world_part, self.cell.gripper):
            return False
        ok = self._evaluate_all(ctx, pickup, terms, [g], check_line=True)
        if grasp_id in ok:
            self.last_line = (part, grasp_id, *ok[grasp_id])
            return True
        return False

    def decide(self, ctx, pickup: PlannedAction) -> PickupDecision:
        """Instantiate ``pickup`` (and splice a regrasp chain when needed); see the module
        docstring. Binds the grasp variables and posts the arc constraints in the network.

        Raises:
            NoRegraspPath: no chain connects the part's pose with a permitted grasp.
            ExecutionPlanningError: no free spot for the regrasp chain, or nothing in the
                plan uses the part.
        """
        net, belief, q_ref = ctx.net, ctx.belief, ctx.q()
        part, grasp_var, pos_var = (str(a) for a in pickup.args)
        b = belief[part]
        model = belief.models[part]
        self.last_line = None
        net.bindings[pos_var] = b.pose_id
        own = self._own(ctx, pickup, grasp_var, pos_var)
        table = pickup_grasps(model, b.pose_class)
        at_pose = self._evaluate_all(ctx, pickup, own, table, check_line=False)
        # grasps whose pickup no opening of the jaws makes safe (eq. 11 over the part's box)
        # are left out while others remain: the chain starts with a grasp that can be taken
        unsafe = ctx.grasps_unsafe_to_pick(part, list(at_pose))
        if unsafe and len(unsafe) < len(at_pose):
            for g in unsafe:
                del at_pose[g]
        # the approach lines are checked only for the grasps about to be used (below)
        line_checked: dict[str, bool] = {}

        def usable(g: str) -> bool:
            if g not in line_checked:
                line_checked[g] = self.line_ok(ctx, pickup, own, g)
            return line_checked[g]

        labels = set(net.variables.get(grasp_var) or ())
        goal = self.goal_of(ctx, pickup, at_pose=[g for g in at_pose if g in labels])
        net.constrain_arc(grasp_var, pos_var, {(g, b.pose_id) for g in at_pose if g in labels})
        if goal.target_var:
            target = (
                net.bindings.get(goal.target_var)
                or (net.variables.get(goal.target_var) or (goal.target_var,))[0]
            )
            net.constrain_arc(grasp_var, goal.target_var, {(g, target) for g in goal.grasps})
        # a reduction strategy's grasps first (Sec. VIII item 5's second grasp of a pair),
        # then those that make the consumer's uncertainty check hold
        prefer = ctx.prefer_grasps.get(part) or set()
        candidates = [g for g in at_pose if g in goal.grasps]
        risky = ctx.grasps_failing_next_check(goal.action, part, candidates)
        both = sorted(
            candidates,
            key=lambda x: (x not in prefer, x in risky, _joint_cost(at_pose[x][0], q_ref)),
        )
        for g in both:
            if usable(g):
                net.bind(grasp_var, g)
                return PickupDecision(g, at_pose[g][0], at_pose[g][1], goal)
            del at_pose[g]
        slot = next(
            (
                s
                for s in ctx.free_slots(self.regrasp_area)
                if s in self.spots and self.spot_is_free(belief, part, self.spots[s])
            ),
            None,
        )
        if slot is None:
            raise ExecutionPlanningError(
                f"{part} needs a regrasp but every slot of {self.regrasp_area} is taken"
            )
        rp = self.regrasp_planner(part, model.name, slot)
        while True:  # each grasp that cannot be used here leaves the start set: this ends
            if not at_pose:
                raise NoRegraspPath(
                    part,
                    "every grasp reachable where it lies has its approach line blocked or "
                    "another part between the jaws",
                )
            chain = rp.search(b.T_world_part, at_pose.keys(), goal.grasps.keys())
            first = chain.steps[0][0] if chain.steps else chain.final_grasp
            if usable(first):
                break
            del at_pose[first]
        spot = self.spots[slot]
        steps = []
        for g, pl, _alts in chain.steps:
            pid = register_pose(
                pl.T_world_part, part=part, kind="placed", key=("regrasp", part, spot, pl.label)
            )
            steps.append(RegraspStep(g, pid, pl.pose_class, self.regrasp_area, slot))
        new_ids = net.splice_regrasp(pickup.id, steps) if steps else []
        net.bind(grasp_var, chain.final_grasp)
        if not steps:
            g = chain.final_grasp
            return PickupDecision(g, at_pose[g][0], at_pose[g][1], goal)
        first = chain.steps[0][0]
        return PickupDecision(first, at_pose[first][0], at_pose[first][1], goal, chain, new_ids)

    def set_down_for(self, ctx, consumer: PlannedAction, part: str, accept=None) -> list[str]:
        """Splice a putdown of the held ``part`` and a new pickup before ``consumer`` (the
        grasp it is held with does not serve ``consumer`` in the scene as it is now): a free
        slot of the regrasp area, a stable placement in which the held grasp is a table grasp,
        the first yaw at which the arm sets it down (and, with ``accept(T_world_part,
        pose_class) -> bool``, that it accepts). Returns the new action ids.

        Raises:
            ExecutionPlanningError: no free slot, or no placement the held grasp reaches.
        """
        b = ctx.belief[part]
        model = ctx.belief.models[part]
        grasp = grasp_by_id(model, b.grasp)
        approach = self.cell.approach_distances["table"]
        area = self.cell.area(self.regrasp_area)
        for slot in ctx.free_slots(self.regrasp_area):
            spot = area.slot_center(slot)
            if not self.spot_is_free(ctx.belief, part, (float(spot[0]), float(spot[1]))):
                continue
            for cls in stable_pose_classes(model):
                if grasp.id not in {g.id for g in pickup_grasps(model, cls)}:
                    continue
                for k in range(round(2 * math.pi / REGRASP_YAW_STEP)):
                    T = placement_transform(cls, k * REGRASP_YAW_STEP, spot[:2])
                    rr = release_reach(
                        self.robot, ctx.scene, grasp, T, approach, SETDOWN_CLEARANCE, ctx.q()
                    )
                    if rr.feasible[0] and (accept is None or accept(T, cls)):
                        pid = register_pose(T, part=part, kind="placed")
                        return ctx.net.splice_set_down(
                            consumer.id, part, self.regrasp_area, slot, cls.name, pid
                        )
        raise ExecutionPlanningError(
            f"{consumer.text}: {part} held with {grasp.id} cannot serve it, and no free spot of "
            f"{self.regrasp_area} takes it to regrasp"
        )

    def decide_unfixture(self, ctx, unfixture: PlannedAction) -> PickupDecision:
        """The grasp for ``unfixture(Part, Fixture, Grasp, FPos)``: one its posted constraints
        admit at the part's pose in the fixture (with what is mated with it in the scene)
        that the action consuming the held part admits too.

        Raises:
            ExecutionPlanningError: no permitted grasp serves both.
        """
        net = ctx.net
        part, _fixture, gvar, fvar = (str(x) for x in unfixture.args)
        b = ctx.belief[part]
        model = ctx.belief.models[part]
        net.bindings[fvar] = b.pose_id
        labels = [str(g) for g in (net.variables.get(gvar) or ())]
        if not labels:
            raise ExecutionPlanningError(f"{unfixture.text}: {gvar} has no label set")
        own = [c for c in ctx.constraints_of(unfixture) if grasp_var_of(c) == gvar]
        here = (
            self._evaluate_all(
                ctx, unfixture, own, [grasp_by_id(model, g) for g in labels], check_line=True
            )
            if own
            else {}
        )
        if not here:
            raise ExecutionPlanningError(
                f"{unfixture.text}: no grasp of {gvar} reaches {part} in the fixture"
            )
        consumer = net.consumer_of_holding_fluent(("holding", part, gvar, fvar), unfixture.id)
        ok = set(here)
        if consumer is not None and consumer.name == "putdown":
            ok &= set(self.choose_placement(ctx, consumer, set(here)))
        elif consumer is not None:
            terms = [c for c in ctx.constraints_of(consumer) if grasp_var_of(c) == gvar]
            gs = [grasp_by_id(model, g) for g in sorted(ok)]
            ok &= set(self._evaluate_all(ctx, consumer, terms, gs, check_line=True))
        if not ok:
            raise ExecutionPlanningError(
                f"{unfixture.text}: no grasp reaches {part} in the fixture and serves "
                f"{consumer.text if consumer is not None else 'what follows'}"
            )
        q_ref = ctx.q()
        g = min(sorted(ok), key=lambda x: _joint_cost(here[x][0], q_ref))
        net.bind(gvar, g)
        return PickupDecision(g, here[g][0], here[g][1], None)


def release_reach(robot, scene, grasp, T_place, approach, clearance: float, q_ref) -> ReachResult:
    """``reachable`` of the held part's ``grasp`` at the placement ``T_place`` raised by
    ``clearance`` (m; where a putdown lets go), approach line included."""
    T_release = np.array(T_place)
    T_release[2, 3] += clearance
    return reachable(
        robot, scene, [grasp], T_release, approach=approach, q_ref=q_ref, check_line=True
    )


def _radius(belief: Belief, part: str) -> float:
    b = np.asarray(belief.models[part].mesh.bounds)
    return float(np.linalg.norm(b[1, :2] - b[0, :2]) / 2.0)


def _joint_cost(q, q_ref) -> float:
    if q_ref is None:
        return 0.0
    return float(np.abs(np.asarray(q) - np.asarray(q_ref)).max())


def jaws_clear(
    belief: Belief, part: str, grasp, T_world_part, gripper, opening: float | None = None
) -> bool:
    """True when no other known part reaches into the space between the open jaw pads
    (TCP frame box: the pads' x and z extent, the pre-grasp opening, or ``opening`` (m),
    across), with a margin."""
    T_world_tcp = np.asarray(T_world_part) @ grasp.T_part_tcp
    T_tcp_world = np.linalg.inv(T_world_tcp)
    x0, x1 = gripper.pad_x
    z0, z1 = gripper.pad_z
    half = (grasp.pregrasp_opening if opening is None else opening) / 2.0 + PUTDOWN_GAP / 4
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
