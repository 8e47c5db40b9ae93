"""The execution planner's plan network: regrasp splice accepted by the independent validator."""

from __future__ import annotations

import pytest

from iras.execution.network import ExecNetwork, RegraspStep, SpliceError
from iras.planning import plan_goal, validate


@pytest.fixture(scope="module")
def plan():
    p, _ = plan_goal("paper")
    return p


def _step(grasp, cls, slot):
    return RegraspStep(grasp, f"pose_{grasp}", cls, "regrasp_area", slot)


def test_two_regrasps_then_one_are_valid_and_scheduled_in_chain_order(plan):
    net = ExecNetwork(plan)
    block_pick = next(a.id for a in plan.actions if a.name == "pickup" and a.args[0] == "block")
    peg_pick = next(a.id for a in plan.actions if a.name == "pickup" and a.args[0] == "peg")
    new = net.splice_regrasp(
        block_pick,
        [
            _step("block_g90", "block_xneg", "regrasp_area_s1"),
            _step("block_g144", "block_bottom", "regrasp_area_s2"),
        ],
    )
    assert [net.actions[i].name for i in new] == ["pickup", "putdown", "pickup", "putdown"]
    net.splice_regrasp(peg_pick, [_step("peg_g1", "peg_bottom", "regrasp_area_s1")])
    assert validate(net.to_plan()) == []
    order = []
    while net.remaining():
        a = net.next_action()
        order.append(a)
        net.mark_done(a.id)
    names = [f"{a.name}:{a.args[0]}" for a in order]
    assert names.index("fixture:block") > names.index("putdown:block")
    assert names.index("putdown:peg") > names.index("fixture:block")
    assert names[-1] == "assemble:peg"
    # the original block pickup takes the block from the last regrasp pose
    last_put = [a for a in order if a.name == "putdown" and a.args[0] == "block"][-1]
    assert net.actions[block_pick].args[2] == last_put.args[3]


def test_a_putdown_without_its_pickup_freeing_the_slot_is_rejected(plan):
    # the validator is independent: a chain reusing a slot it never freed must fail
    net = ExecNetwork(plan)
    block_pick = next(a.id for a in plan.actions if a.name == "pickup" and a.args[0] == "block")
    net.splice_regrasp(block_pick, [_step("block_g90", "block_xneg", "regrasp_area_s1")])
    net.slot_of.clear()  # forget that the block lies in the slot: its pickup frees nothing
    peg_pick = next(a.id for a in plan.actions if a.name == "pickup" and a.args[0] == "peg")
    net.splice_regrasp(peg_pick, [_step("peg_g1", "peg_bottom", "regrasp_area_s1")])
    net.actions[block_pick] = net._retarget(
        net.actions[block_pick], net.actions[block_pick].args[2]
    )
    problems = validate(net.to_plan())
    assert problems and any("slot_free" in str(p) for p in problems)


def test_unsplice_restores_a_valid_plan(plan):
    net = ExecNetwork(plan)
    peg_pick = next(a.id for a in plan.actions if a.name == "pickup" and a.args[0] == "peg")
    before = net.actions[peg_pick].args
    net.splice_regrasp(peg_pick, [_step("peg_g1", "peg_bottom", "regrasp_area_s1")])
    assert net.actions[peg_pick].args != before
    gone = net.unsplice_pending("peg")
    assert len(gone) == 2
    assert net.actions[peg_pick].args == before
    assert validate(net.to_plan()) == []


def test_splice_refuses_what_is_not_a_pending_pickup(plan):
    net = ExecNetwork(plan)
    fixture = next(a.id for a in plan.actions if a.name == "fixture")
    with pytest.raises(SpliceError):
        net.splice_regrasp(fixture, [])
    with pytest.raises(SpliceError):
        net.splice_regrasp("a99", [])
