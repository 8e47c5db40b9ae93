"""The executors of the six IRAS actions (Fig. 5), in every role the task planner gives them.

Each is ``fn(ctx, action) -> note | None`` (see :mod:`iras.execution.executors`); ``ctx`` is
the running :class:`~iras.execution.session.Execution`. What they do, through the cell
interface only (the monitor, :mod:`iras.execution.monitor`, turns them into commands):

* ``locate(Part, Pos)``: ask the sensor, unless the part's pose is known and undisturbed;
* ``pickup(Part, Grasp, Pos)``: from wherever the part lies loose (thrown, in an area slot);
  the execution planner first instantiates the grasp (arc constraints of the posted
  ``reachable`` constraints, a regrasp chain when no permitted grasp serves both);
* ``putdown(Part, Area, Slot, Pos)``: at the slot's spot, in the pose class the plan names,
  released a little above its resting pose; a regrasp step, a placement the goal asks for
  (before a mate on the table, into the storage bin) alike;
* ``fixture(Part, Fixture, Pairs, Pos, FPos)``: down from the fixture's approach point to the
  placement pose, clamp, open, retreat;
* ``unfixture(Part, Fixture, Grasp, FPos)``: grasp the part in the fixture (what is mated
  with it comes along), unclamp, rise to the approach point;
* ``assemble(Held, Base, MateTm, MateVector)``: to the mate's approach pose, along the mate
  vector, F/T check, release, retreat; a jam starts the fine-motion search.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from iras.errors import IrasError
from iras.execution.belief import reading_widths
from iras.execution.monitor import ActionFailed, PickupFailed
from iras.execution.planner import jaws_clear, pairs_of, release_reach
from iras.execution.recovery import insert_with_search, spiral_tries
from iras.execution.tolerances import (
    FINE_MOTION_MAX_RADIUS,
    LOOK_AGAIN_MAX,
    MATE_STOP_SHORT,
    OPEN_WIDER_MARGIN,
    REGRASP_YAW_STEP,
    RETREAT_DISTANCE,
    SETDOWN_CLEARANCE,
    SPIRAL_MAX_RADIUS,
)
from iras.geometry import grasp_by_id, pickup_grasps
from iras.geometry.errors import NoRegraspPath
from iras.geometry.grasp_sets import fixture_pose_for
from iras.geometry.mates import mated_pose
from iras.geometry.poses import pose_entry, register_pose
from iras.geometry.transforms import rotz
from iras.interfaces.errors import MatingJammed, PathRefused
from iras.kinematics.reach import mate_reachable, reachable
from iras.planning.plan import PlannedAction


def table_approach(ctx) -> float:
    """The cell database's approach distance for pickups and putdowns (m)."""
    return float(ctx.cell_model.approach_distances["table"])


def run_locate(ctx, a: PlannedAction) -> str:
    part, var = str(a.args[0]), str(a.args[1])
    if ctx.fresh(part):
        note = "pose known, not sensed again"
    else:
        ctx.sense(part)
        note = "sensed"
    b = ctx.belief[part]
    if b.state == "table":
        ctx.net.bind(var, b.pose_id, b.pose_class)
    else:  # held, fixtured or mated: its pose is known, not a stable pose class
        ctx.net.bindings[var] = b.pose_id
    return note


def run_pickup(ctx, a: PlannedAction) -> str | None:
    part, gvar, pvar = (str(x) for x in a.args)
    net = ctx.net
    if not ctx.fresh(part):
        why = "disturbed by an earlier motion" if ctx.belief[part].stale else "pose unknown"
        ctx.relocate(part, pvar, why)
        if net.unsplice_pending(part):
            ctx.decided.clear()
            return None
        ctx.decided.pop(a.id, None)
        if a.id not in net.spliced:
            net.bindings.pop(gvar, None)
    checked = None  # the line-checked reach of the grasp just decided, if any
    if gvar not in net.bindings:
        ctx.reveal_near(part)
        try:
            with ctx.timing("execution_planning"):
                dec = ctx.planner.decide(ctx, a)
        except NoRegraspPath as e:
            # alike instances are interchangeable: another one lying free may be picked instead
            other = ctx.swap_for_alike(part)
            if other is None:
                raise
            ctx.recover("swap_alike", part=part, other=other, why=str(e))
            ctx.net.bindings[pvar] = ctx.belief[part].pose_id
            return None
        ctx.decided[a.id] = dec
        ctx.res.regrasps.setdefault(part, 0)
        if dec.chain is not None and dec.chain.regrasps:
            ctx.log(
                f"     regrasp for {part}: {dec.chain.regrasps} step(s) "
                f"{[(g, pl.label) for g, pl, _ in dec.chain.steps]}, final "
                f"{dec.chain.final_grasp}; spliced "
                f"{', '.join(net.actions[i].text for i in dec.spliced)}"
            )
            return None
        checked = ctx.planner.last_line
    grasp_id = str(net.bindings[gvar])
    grasp = grasp_by_id(ctx.belief.models[part], grasp_id)
    b = ctx.belief[part]
    if checked is not None and checked[:2] == (part, grasp_id):
        # decided just now, nothing moved since: the decision checked this grasp's
        # approach line and its jaw space in this scene from this configuration
        q_approach, q_grasp = checked[2], checked[3]
    else:
        with ctx.timing("execution_planning"):
            rr = reachable(
                ctx.robot,
                ctx.scene,
                [grasp],
                b.T_world_part,
                approach=ctx.posted_approach(a, "reachable", 3, table_approach(ctx)),
                q_ref=ctx.q(),
                check_line=True,
            )
            clear = jaws_clear(ctx.belief, part, grasp, b.T_world_part, ctx.cell_model.gripper)
        if not rr.feasible[0] or not clear:
            # the grasp chosen is not usable any more (the scene changed): plan anew
            why = rr.reason[0] if not rr.feasible[0] else "another part lies between the jaws"
            ctx.recover("replan_pickup", part=part, grasp=grasp_id, why=why)
            ctx.reset_part(part, gvar)
            return None
        q_approach, q_grasp = rr.q_approach[0], rr.q_target[0]
    opening = None  # the jaws' opening on the approach when the reasoning widens it
    rec = ctx.uncertainty_check("pickup", a, part, grasp, b.T_world_part)
    if rec is not None and rec.holds is False:
        approach = ctx.posted_approach(a, "reachable", 3, table_approach(ctx))
        opening, why_not = _wider_opening(
            ctx, rec, part, grasp, b.T_world_part, approach, q_approach
        )
        if opening is None:
            # Sec. VIII item 5: look again (a fresh look bounds the pose anew), once per part
            # and located pose (a regrasp chain spliced anew gives its pickups new ids)
            tried = [f"open_wider ({why_not})"]
            if ctx.looked_again.get(part, 0) >= LOOK_AGAIN_MAX:
                raise rec.too_large([*tried, "look_again"])
            ctx.looked_again[part] = ctx.looked_again.get(part, 0) + 1
            ctx.note_strategy(rec, f"look_again (open_wider: {why_not})")
            ctx.recover("uncertainty_look_again", part=part, worst=rec.violation()[0])
            ctx.relocate(part, pvar, "uncertainty: look again")
            ctx.reset_part(part, gvar)
            return None
        q_approach, q_grasp = opening[1], opening[2]
        opening = opening[0]
    believed = (np.array(b.T_world_part), b.alternatives, b.pose_class)
    rivals = [
        w for _, w in reading_widths(ctx.belief.models[part], b.alternatives, grasp, believed[0])
    ]
    try:
        ctx.monitor.pickup(
            part, grasp, q_approach, q_grasp, a.text, rival_widths=rivals, opening=opening
        )
    except PickupFailed as e:
        ctx.recover("pickup_failed", part=part, reason=e.reason)
        ctx.reset_part(part, gvar, lost=True)
        if believed[1] and "width" in e.values:
            ctx.reinterpret(part, grasp, believed, float(e.values["width"]))
        return None
    ctx.left_slot(part)
    ctx.prefer_grasps.pop(part, None)
    if ctx.unc is not None:
        ctx.unc.picked(part, ctx.belief.models[part], grasp, believed[0])
    return f"grasp {grasp_id}, jaw width ok"


def _wider_opening(ctx, rec, part, grasp, T_world_part, approach, q_ref):
    """Eq. 11's tolerance is half the spare opening of the jaws: open them wider, so that
    the bound of the grasp point's offset along the closing axis fits with
    ``OPEN_WIDER_MARGIN`` to spare, when the gripper opens that far, the wider pads clear
    the other parts and the arm still reaches the grasp along a free line. Returns
    ``((opening, q_approach, q_grasp), "")`` (the strategy is noted), or ``(None, why)``."""
    from iras.uncertainty import check, pickup_condition

    need = grasp.width + 2.0 * (
        max(abs(float(rec.result.inf.min())), abs(float(rec.result.sup.max()))) + OPEN_WIDER_MARGIN
    )
    if need > ctx.cell_model.gripper.max_opening:
        return None, f"{need * 1000:.1f} mm is more than the gripper opens"
    cond = pickup_condition(T_world_part, grasp.T_part_tcp, grasp.width, need)
    unc = ctx.unc.parts.get(part)
    if unc is None or not check(cond, unc.box | ctx.unc.grip).holds:
        return None, f"eq. 11 fails even at {need * 1000:.1f} mm"
    if not jaws_clear(ctx.belief, part, grasp, T_world_part, ctx.cell_model.gripper, need):
        return None, f"another part lies between the jaws at {need * 1000:.1f} mm"
    with ctx.timing("execution_planning"):
        rr = reachable(
            ctx.robot,
            ctx.scene,
            [grasp],
            T_world_part,
            approach=approach,
            q_ref=q_ref,
            check_line=True,
            opening=need,
        )
    if not rr.feasible[0]:
        return None, f"at {need * 1000:.1f} mm: {rr.reason[0]}"
    ctx.note_strategy(rec, f"open_wider (to {need * 1000:.1f} mm)")
    return (need, rr.q_approach[0], rr.q_target[0]), ""


def run_putdown(ctx, a: PlannedAction) -> str | None:
    part, _area, slot, pvar = (str(x) for x in a.args)
    b = ctx.belief[part]
    if b.state != "held":
        raise ActionFailed(a.text, f"{part} is not held (it is {b.state})")
    grasp = grasp_by_id(ctx.belief.models[part], b.grasp)
    if pvar not in ctx.net.bindings:
        with ctx.timing("execution_planning"):
            ctx.planner.choose_placement(ctx, a, {b.grasp})
    pose_id = ctx.net.bindings[pvar]
    T = pose_entry(pose_id).T_world_part
    cls = ctx.net.variables[pvar][0] if ctx.net.variables.get(pvar) else b.pose_class
    approach = ctx.posted_approach(a, "reachable", 3, table_approach(ctx))
    moved = _reachable_slot(ctx, a, grasp, T, approach)
    if moved is not None:
        slot, T = moved
        a = ctx.net.actions[a.id]
        pose_id = ctx.net.bindings[pvar]
    for k in range(3):
        # released a little above its resting pose; higher again when the cell finds the
        # part (held a little lower in the hand than sensed) would touch the table
        rr = _release_reach(ctx, grasp, T, approach, SETDOWN_CLEARANCE * (1 + k))
        if not rr.feasible[0]:
            raise IrasError(f"putdown of {part} at {pose_id} is not reachable: {rr.reason[0]}")
        try:
            ctx.monitor.putdown(part, grasp, T, str(cls), rr.q_approach[0], rr.q_target[0])
            break
        except PathRefused as e:
            if not (str(e.link or "").startswith("held/") and e.obstacle == "table") or k == 2:
                raise
            ctx.recover(
                "higher_release",
                part=part,
                clearance_mm=round(SETDOWN_CLEARANCE * (2 + k) * 1000, 2),
            )
    ctx.net.bindings[pvar] = ctx.belief[part].pose_id
    if ctx.unc is not None:
        ctx.unc.put_down(part, grasp, T)
    ctx.occupy_slot(slot, part)
    if a.id in ctx.net.spliced:
        ctx.res.regrasps[part] = ctx.res.regrasps.get(part, 0) + 1
    return f"{cls} in {slot}"


def _release_reach(ctx, grasp, T_place, approach, clearance: float):
    """``reachable`` of the held part's grasp at ``T_place`` raised by ``clearance`` (m)."""
    with ctx.timing("execution_planning"):
        return release_reach(ctx.robot, ctx.scene, grasp, T_place, approach, clearance, ctx.q())


def _reachable_slot(ctx, a: PlannedAction, grasp, T, approach):
    """When the putdown pose is not reachable in the scene as it is now (a part located since
    the decision lies in the way), the same stable placement turned about the vertical
    through its centre of mass, in this slot or another free slot of the area, that is: the
    action is moved there (``(slot, T)`` returned); None when no move is needed or none
    helps (the putdown then reports why). The next pickup checks its grasp again and plans
    anew from wherever the part now lies."""
    part, area, slot, _pvar = (str(x) for x in a.args)

    def ok(T_place) -> bool:
        return bool(_release_reach(ctx, grasp, T_place, approach, SETDOWN_CLEARANCE).feasible[0])

    if ok(T):
        return None
    area_model = ctx.cell_model.area(area)
    here = area_model.slot_center(slot)
    com = T[:3, :3] @ ctx.belief.models[part].center_mass + T[:3, 3]
    slots = [slot] + [s for s in ctx.free_slots(area) if s != slot]
    for other in slots:
        shift = (area_model.slot_center(other) - here)[:2]
        for k in range(12):
            if other == slot and k == 0:
                continue
            yaw = (k + 1) // 2 * REGRASP_YAW_STEP * (1 if k % 2 else -1)
            R = rotz(yaw)
            T2 = np.array(T)
            T2[:3, :3] = R @ T[:3, :3]
            T2[:3, 3] = R @ (T[:3, 3] - com) + com
            T2[:2, 3] += shift
            if ok(T2):
                pid = register_pose(T2, part=part, kind="placed")
                ctx.net.move_putdown(a.id, other, pid)
                ctx.recover(
                    "putdown_moved",
                    part=part,
                    slot=other,
                    turned_deg=round(float(np.degrees(yaw)), 1),
                    why=f"the placement in {slot} is not reachable now",
                )
                return other, T2
    return None


def run_fixture(ctx, a: PlannedAction) -> str:
    part, fixture = str(a.args[0]), str(a.args[1])
    fp = fixture_pose_for(ctx.belief.models[part].name, fixture, pairs_of(a.args[2]))
    b = ctx.belief[part]
    grasp = grasp_by_id(ctx.belief.models[part], b.grasp)
    T_release = np.array(fp.T_world_placed)
    T_release[2, 3] += SETDOWN_CLEARANCE
    with ctx.timing("execution_planning"):
        rr = reachable(
            ctx.robot,
            ctx.scene,
            [grasp],
            T_release,
            approach=ctx.posted_approach(
                a, "reachable", 3, ctx.cell_model.fixture(fixture).approach_point_world
            ),
            q_ref=ctx.q(),
            check_line=True,
        )
    if not rr.feasible[0]:
        raise IrasError(f"fixture of {part} with {grasp.id} not reachable: {rr.reason[0]}")
    rec = ctx.uncertainty_check("fixture", a, part, grasp, fp)
    if rec is not None and rec.holds is False:
        # held, the part cannot be looked at again; no strategy of this cell narrows the
        # clamp's placement: the episode ends before the fixture is tried
        raise rec.too_large([])
    ctx.monitor.fixture(
        part,
        grasp,
        fixture,
        fp.T_world_placed,
        fp.T_world_fixtured,
        fp.width,
        rr.q_approach[0],
        rr.q_target[0],
    )
    # Pos is the placement pose of the plan; FPos is where the part is believed clamped
    ctx.net.bindings[str(a.args[3])] = str(ctx.net.plan.variables[str(a.args[3])][0])
    ctx.net.bindings[str(a.args[4])] = ctx.belief[part].pose_id
    if ctx.unc is not None:
        ctx.unc.fixtured(part, grasp, fp)
    return f"clamped in {fixture}"


def run_unfixture(ctx, a: PlannedAction) -> str:
    part, fixture, _gvar, _fvar = (str(x) for x in a.args)
    b = ctx.belief[part]
    if b.state not in ("fixtured", "mated") or b.T_world_part is None:
        raise ActionFailed(a.text, f"{part} is not in {fixture} (it is {b.state})")
    with ctx.timing("execution_planning"):
        dec = ctx.planner.decide_unfixture(ctx, a)
    grasp = grasp_by_id(ctx.belief.models[part], dec.grasp)
    ctx.monitor.unfixture(part, grasp, fixture, dec.q_approach, dec.q_grasp, a.text)
    if ctx.unc is not None:
        ctx.unc.unfixtured(part, ctx.belief.models[part], grasp)
    return f"grasp {dec.grasp}, out of {fixture}"


def run_assemble(ctx, a: PlannedAction) -> str | None:
    held, fixed, mate_id = str(a.args[0]), str(a.args[1]), str(a.args[2])
    b = ctx.belief[held]
    model = ctx.belief.models[held]
    grasp = grasp_by_id(model, b.grasp)
    T_fixed = ctx.belief[fixed].T_world_part
    approach = ctx.posted_approach(
        a, "mate_reachable", 4, ctx.cell_model.approach_distances["mate"]
    )
    # a rect mate's equivalent mated poses in which the grasp is free, in the order
    # eval_mate_reachable tried them: the first the arm reaches is the one (a round mate:
    # its declared mated pose alone)
    mate = mated_pose(mate_id)
    if len(mate.symmetry_angles) > 1:
        from iras.geometry.grasp_sets import mate_poses_for_grasp

        candidates = mate_poses_for_grasp(mate_id, grasp.id)
    else:
        candidates = [mate]
    for mate in candidates:
        with ctx.timing("execution_planning"):
            rr = mate_reachable(
                ctx.robot,
                ctx.scene,
                [grasp],
                T_fixed,
                mate.T_other_part,
                approach=-mate.insertion * approach if np.ndim(approach) == 0 else approach,
                fixed_name=fixed,
                held=(held, model.mesh),
                q_ref=ctx.q(),
                check_line=True,
            )
        if rr.feasible[0]:
            break
    if not rr.feasible[0]:
        # the scene changed since the grasp was chosen (a part located since lies in the
        # way): set the part down and pick it up again with a grasp that serves the mate
        tries = ctx.decided.get(("set_down", a.id), 0)
        if tries >= 2:
            raise IrasError(f"mate of {held} with {grasp.id} not reachable: {rr.reason[0]}")
        ctx.decided[("set_down", a.id)] = tries + 1
        with ctx.timing("execution_planning"):
            new = ctx.planner.set_down_for(ctx, a, held)
        ctx.recover("regrasp_held", part=held, grasp=grasp.id, why=rr.reason[0])
        ctx.log(f"     spliced {', '.join(ctx.net.actions[i].text for i in new)}")
        return None
    search_radius = None  # the fine-motion search's extent when the reasoning sets it
    rec = ctx.uncertainty_check("assemble", a, held, fixed, mate)
    if rec is not None and rec.holds is False:
        search_radius = _reduce_for_mate(ctx, a, rec, held, fixed, mate, grasp)
        if search_radius is None:
            return None  # a pair of grasps is spliced: the peg is put down and regrasped
    # the hole axis out of the hole, in the world
    axis_out = -(T_fixed[:3, :3] @ mate.insertion)
    T_mated = T_fixed @ mate.T_other_part
    T_tcp_mated = T_mated @ grasp.T_part_tcp
    # the insertion stops short of the seat by MATE_STOP_SHORT: the part's place in the
    # hand is known only to the sensing error; released there, it slides onto its seat
    T_tcp_stop = T_tcp_mated.copy()
    T_tcp_stop[:3, 3] += axis_out * MATE_STOP_SHORT
    m = ctx.monitor
    # the last stretch to the mate's approach pose is a vertical descent, so the peg
    # cannot swing into the hole's corridor on the way
    m.transfer(rr.q_approach[0], acting_on=held, lifted=True)
    note = "seated"
    try:
        m.move_checked(m.line(T_tcp_stop, held_ignore=(f"part/{fixed}",)), held)
    except PathRefused as e:
        # refused before it began (the cell is unchanged): a part execution did not know lies
        # in the way; located, the mate is planned again from the approach pose
        obstacle = str(e.obstacle or "")
        other = obstacle.split("/", 1)[1] if obstacle.startswith("part/") else None
        if other is None or other == fixed or other not in ctx.belief.parts:
            raise
        ctx.on_refused(other, str(e), m.where(e))
        return None
    except MatingJammed as jam:
        seen = ctx.res.faults.setdefault("injected", {})
        seen["jam_seen"] = seen.get("jam_seen", 0) + 1
        ctx.recover("mate_jammed", depth_mm=round(jam.depth * 1000, 2), force_n=round(jam.force, 1))
        try:
            radius, tries = SPIRAL_MAX_RADIUS, 40  # the search's usual reach
            if search_radius is not None and search_radius > SPIRAL_MAX_RADIUS:
                radius, tries = search_radius, spiral_tries(search_radius) + 5
            search = insert_with_search(
                m,
                held,
                fixed,
                T_tcp_stop,
                axis_out,
                jam,
                mate.peg.length - MATE_STOP_SHORT,
                max_tries=tries,
                max_radius=radius,
            )
        except IrasError as e:
            raise ActionFailed(a.text, f"mating error not recovered: {e}") from None
        ctx.res.recoveries[-1].update(
            tries=len(search.tried),
            jams=search.jams,
            offset_mm=[round(v * 1000, 2) for v in search.found or []],
        )
        note = f"seated after a fine-motion search ({len(search.tried)} tries)"
    ok, wr = m.check_seated(axis_out)
    if not ok:
        raise ActionFailed(
            a.text,
            f"force/torque reading {np.round(wr[:3], 1).tolist()} N does not show a seated peg",
        )
    m.open_to(min(grasp.pregrasp_opening, ctx.cell_model.gripper.max_opening))
    ctx.belief.mated(held, fixed, T_mated)
    if ctx.unc is not None:
        ctx.unc.assembled(held, fixed, mate)
    m.leave(RETREAT_DISTANCE, acting_on=held)
    return note


def _reduce_for_mate(ctx, a: PlannedAction, rec, held, fixed, mate, grasp) -> float | None:
    """The strategy for a mate whose uncertainty check fails (Sec. VIII item 5). The paper's
    is the fine-motion search, and it is taken when the bound of the peg's lateral error is
    within the search's usual reach (``SPIRAL_MAX_RADIUS``). Beyond that, a pair of distinct
    grasps first (put the peg down and pick it up again with a grasp predicted to make the
    check hold: the second grasp's jaws squeeze out the error the first left across them),
    once per assemble; else the search out to the bound, up to ``FINE_MOTION_MAX_RADIUS``.
    Returns None when the pair was spliced, else the search radius (m).

    Raises:
        UncertaintyTooLarge: the bound exceeds what the search reaches.
    """
    radius = ctx.unc.lateral_bound(rec, float(mate.clearance))
    if radius <= SPIRAL_MAX_RADIUS:
        ctx.note_strategy(rec, f"fine_motion (search out to {radius * 1000:.2f} mm)")
        return radius
    tried = []
    if not ctx.decided.get(("grasp_pair", a.id)):
        ctx.decided[("grasp_pair", a.id)] = True
        model = ctx.belief.models[held]
        found: dict[str, set[str]] = {}

        def accept(T_place, cls) -> bool:
            ok = set()
            for g in pickup_grasps(model, cls):
                if g.id == grasp.id:
                    continue
                pred = ctx.unc.predicted_mate_after_regrasp(
                    held, fixed, mate, model, grasp, T_place, g
                )
                if pred is not None and pred.holds:
                    ok.add(g.id)
            found["ok"] = ok
            return bool(ok)

        try:
            with ctx.timing("execution_planning"):
                new = ctx.planner.set_down_for(ctx, a, held, accept=accept)
        except IrasError:
            tried.append("grasp_pair (no placement and second grasp make it hold)")
        else:
            ctx.prefer_grasps[held] = found["ok"]
            ctx.note_strategy(rec, "grasp_pair")
            ctx.recover("uncertainty_grasp_pair", part=held, worst=rec.violation()[0])
            ctx.log(f"     spliced {', '.join(ctx.net.actions[i].text for i in new)}")
            return None
    if radius <= FINE_MOTION_MAX_RADIUS:
        ctx.note_strategy(rec, f"fine_motion (search out to {radius * 1000:.2f} mm)")
        return radius
    raise rec.too_large([*tried, f"fine_motion (reaches {FINE_MOTION_MAX_RADIUS * 1000:.1f} mm)"])


#: the executors of the six actions of Fig. 5, by action name
BUILTIN_EXECUTORS: Mapping[str, object] = {
    "locate": run_locate,
    "pickup": run_pickup,
    "putdown": run_putdown,
    "fixture": run_fixture,
    "unfixture": run_unfixture,
    "assemble": run_assemble,
}

__all__ = [
    "BUILTIN_EXECUTORS",
    "run_assemble",
    "run_fixture",
    "run_locate",
    "run_pickup",
    "run_putdown",
    "run_unfixture",
]
