"""More than the paper's example: the goal on the table, the stored assembly, two pegs, the
k-peg family; and the unsolvable goal."""

from __future__ import annotations

import pytest

from iras.planning import PlanningFailed, plan_goal, validate
from tests.planning.conftest import ids_by, one


def test_table_goal_needs_no_fixture(plan_of):
    plan = plan_of("peg_in_block_table")
    assert not plan.by_name("fixture")
    put = one(plan, "putdown", "block")
    assert put.args[1] == "regrasp_area"
    # the block is down (gripper free) before the peg is picked up
    assert plan.before(put.id, one(plan, "pickup", "peg").id)
    assert set(plan.variables[put.args[3]]) == {"block_bottom"}
    assert validate(plan) == []


def test_stored_goal_unfixtures_after_the_mate(plan_of):
    plan = plan_of("peg_in_block_stored")
    unfix = one(plan, "unfixture")
    assert plan.before(one(plan, "assemble").id, unfix.id)
    assert plan.before(unfix.id, one(plan, "putdown", "block").id)
    assert validate(plan) == []


def test_two_pegs_two_holes(plan_of):
    plan = plan_of("two_pegs_two_holes")
    assert len(plan.by_name("assemble")) == 2
    assert len(plan.by_name("fixture")) == 1
    pegs = sorted((a.args[0], a.args[2]) for a in plan.by_name("assemble"))
    assert pegs == [("peg_a", "peg2_in_block2_hole_1"), ("peg_b", "peg2_in_block2_hole_2")]
    assert one(plan, "fixture").args[0] == "block2"
    assert validate(plan) == []


def test_two_hole_label_sets_come_from_each_hole(plan_of):
    from iras.geometry import load_part, pickup_grasps, stable_pose_classes
    from iras.geometry.grasp_sets import fixture_grasps, mate_grasps

    plan = plan_of("two_pegs_two_holes")
    pairs = [("bottom", "base"), ("yneg", "fixed_jaw")]
    peg = load_part("peg2")
    table = {g.id for c in stable_pose_classes(peg) for g in pickup_grasps(peg, c)}
    for a in plan.by_name("assemble"):
        grasp = one(plan, "pickup", a.args[0]).args[1]
        mate = {g.id for g in mate_grasps("peg2", a.args[2], "clamp", pairs)}
        assert set(plan.variables[grasp]) == mate & table
    block_grasp = one(plan, "pickup", "block2").args[1]
    assert set(plan.variables[block_grasp]) <= {
        g.id for g in fixture_grasps("block2", "clamp", pairs)
    }


@pytest.mark.parametrize("k", [1, 2, 3, 4, 5, 6])
def test_kpeg_family(plan_of, k):
    plan = plan_of(f"kpeg_{k}")
    # one block: locate, pickup, fixture; each peg: locate, pickup, assemble
    assert len(plan.actions) == 3 + 3 * k
    assert len(plan.by_name("assemble")) == k
    fx = one(plan, "fixture").id
    for peg_pick in ids_by(plan, "pickup"):
        if plan.action(peg_pick).args[0] != plan.action(fx).args[0]:
            assert plan.before(fx, peg_pick)
    assert validate(plan) == []


def test_kpeg_locates_stay_unordered(plan_of):
    # One gripper serializes the pickup-assemble pairs, but sensing is free: every locate is
    # ordered only before its own pickup.
    plan = plan_of("kpeg_3")
    locs = [a for a in plan.by_name("locate")]
    assert len(locs) == 4
    for a in locs:
        pick = one(plan, "pickup", a.args[0]).id
        after = {b for (x, b) in plan.closure() if x == a.id}
        before = {x for (x, b) in plan.closure() if b == a.id}
        assert pick in after and not before
        assert after == {pick} | {b for (x, b) in plan.closure() if x == pick}


def test_missing_fixture_gives_no_plan_with_reason():
    goal = (
        "[assembled(x, gripper_held_object(peg), fixtured_object(block), mate_faces([]),"
        " mate_transform(peg_in_block_hole), mate_vector([0, 0, -1]), fixture(vise),"
        " contact_face_pairs([bottom-base]))]"
    )
    with pytest.raises(PlanningFailed) as err:
        plan_goal(goal, use_cache=False)
    assert "no_such_fixture(vise)" in err.value.reason


def test_unknown_part_gives_no_plan_with_reason():
    with pytest.raises(PlanningFailed) as err:
        plan_goal("[holding(gizmo, _, _)]", use_cache=False)
    assert "gizmo" in err.value.reason


def test_tight_bound_gives_no_plan_within_it():
    with pytest.raises(PlanningFailed) as err:
        plan_goal("paper", use_cache=False, options={"max_actions": 4})
    assert "max_actions(4)" in err.value.reason


def test_bad_goal_text():
    from iras.planning import BadGoal

    with pytest.raises(BadGoal):
        plan_goal("assembled(", use_cache=False)
