"""The goal judge: each goal condition against the simulated cell's own world state.

The cells are driven to their states the way ``tests/sim`` does (pick, clamp, mate, carry):
no episodes, no planning beyond reading the named goals.
"""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from iras.geometry import load_cell, pickup_grasps
from iras.geometry.grasp_sets import fixture_grasps, fixture_pose_for
from iras.geometry.stable_poses import placement_transform, pose_class
from iras.geometry.transforms import make_transform, rotx
from iras.harness import judge as judge_mod
from iras.harness.judge import GoalCheck, judge_goal, resting_class
from iras.planning.terms import LIST, to_text
from iras.sim.cell import KinematicCell
from iras.sim.world import WorldState
from tests.sim.scenario import (
    BLOCK_PAIRS,
    block_into_clamp,
    carry_to,
    first_pick,
    line_to,
    make_cell,
    mate_goal,
    offset,
    peg_for_mate,
    tcp,
)

CLEARANCE = 0.013 - 0.012  # R_h - R_p of the block's hole and the peg's shaft
#: A storage bin the arm surely reaches (the shipped cell's may lie elsewhere, or be missing).
BIN = (0.60, 0.80, -0.65, -0.45)


def pairs_term(*pairs):
    return (LIST, *(("-", a, b) for a, b in pairs))


def fixtured(obj="block", fixture="clamp", pairs=BLOCK_PAIRS):
    return ("fixtured", obj, fixture, pairs_term(*pairs), "fpos_0", "fpos_1")


def placed(obj, area, cls, pose="pos_v"):
    return ("placed", obj, area, cls, pose)


@pytest.fixture(scope="module")
def goals():
    from iras.planning import plan_goal

    return {n: plan_goal(n)[0] for n in ("peg_in_block_clamp", "peg_in_block_stored")}


def table_goal():
    """The goal ``peg_in_block_table`` (as goals.pl writes it)."""
    return (
        (
            "assembled",
            "peg_on_block_assembly",
            ("gripper_held_object", "peg"),
            ("placed_object", "block", "regrasp_area", "block_bottom"),
            ("mate_faces", pairs_term(("shaft_side", "hole_wall"), ("shoulder", "top"))),
            ("mate_transform", "peg_in_block_hole"),
            ("mate_vector", (LIST, 0, 0, -1)),
        ),
    )


def mate_peg(cell, lateral=(0.0, 0.0)):
    """Insert the peg into the block's hole (``lateral`` off the axis), let go, retreat."""
    peg_for_mate(cell)
    carry_to(cell, mate_goal(cell, lateral), back=0.06, vertical=True)
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    assert cell.world.mated == {"peg": "block"}


def assembled_in_clamp(seed=0):
    cell = make_cell(seed=seed)
    block_into_clamp(cell)
    mate_peg(cell)
    return cell


def cell_with_bin():
    base = load_cell()
    x0, x1, y0, y1 = BIN
    area = dataclasses.replace(
        base.area("regrasp_area"), name="storage_bin", x_min=x0, x_max=x1, y_min=y0, y_max=y1
    )
    return dataclasses.replace(base, areas={**base.areas, "storage_bin": area})


@pytest.fixture(scope="module")
def assembled():
    """Block clamped in the clamp, peg mated in its hole, gripper away (not to be changed)."""
    return assembled_in_clamp()


@pytest.fixture(scope="module")
def stored():
    """The assembly of ``assembled``, unclamped, carried and set down in the storage bin."""
    cell = KinematicCell(cell_with_bin(), parts=("block", "peg"), seed=0)
    cell.place("block", "block_bottom", 0.70, 0.15, 0.2)
    cell.place("peg", "peg_shaft_tip", 0.75, -0.10, 0.3)
    block_into_clamp(cell)
    mate_peg(cell)
    cell.unclamp("clamp")
    first_pick(cell, "block", fixture_grasps("block", "clamp", BLOCK_PAIRS))
    T = cell.world.T_world_part["block"].copy()
    T[:3, 3] = [(BIN[0] + BIN[1]) / 2, (BIN[2] + BIN[3]) / 2, 0.0]
    carry_to(cell, T)
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    return cell


@pytest.fixture(scope="module")
def on_table():
    """The block standing on its bottom in the regrasp area, the peg mated in its hole."""
    cell = KinematicCell(parts=("block", "peg"), seed=0)
    cell.place("block", "block_bottom", 0.70, -0.55, 0.2)
    cell.place("peg", "peg_shaft_tip", 0.75, -0.10, 0.3)
    mate_peg(cell)
    return cell


# -- GoalCheck ------------------------------------------------------------------------------------
def test_goal_check_json():
    c = GoalCheck("placed(a, b, c, d)", False, {"outside_mm": 2.5}, "outside b")
    assert c.to_json() == {
        "condition": "placed(a, b, c, d)",
        "ok": False,
        "error": {"outside_mm": 2.5},
        "detail": "outside b",
    }
    assert GoalCheck("x", True).to_json() == {
        "condition": "x",
        "ok": True,
        "error": None,
        "detail": "",
    }


# -- assembled/8 ----------------------------------------------------------------------------------
def test_assembled_in_the_clamp_is_satisfied(assembled, goals):
    goal = goals["peg_in_block_clamp"].goal
    [check] = judge_goal(goal, assembled)
    assert check.condition == to_text(goal[0])
    assert check.ok, check.detail
    assert set(check.error) == {"position_mm", "angle_deg"}
    assert check.error["position_mm"] < 0.01 and check.error["angle_deg"] < 0.01
    assert "clamped in the clamp" in check.detail


def test_assembled_fails_while_the_peg_is_not_mated(goals):
    cell = make_cell()
    block_into_clamp(cell)
    [check] = judge_goal(goals["peg_in_block_clamp"].goal, cell)
    assert not check.ok
    assert "peg is not mated with block" in check.detail
    assert check.error["position_mm"] > 1.5  # measured all the same: the peg is elsewhere
    assert "clamp" not in check.detail  # the block is properly fixtured


def test_assembled_fails_when_the_fixture_is_open(goals):
    cell = assembled_in_clamp()
    goal = goals["peg_in_block_clamp"].goal
    assert judge_goal(goal, cell)[0].ok
    cell.unclamp("clamp")
    [check] = judge_goal(goal, cell)
    assert not check.ok
    assert "the clamp is not clamped" in check.detail
    assert "mate error" not in check.detail  # the mate itself is still fine
    [fx] = judge_goal([fixtured()], cell)
    assert not fx.ok and "not clamped" in fx.detail


def test_assembled_fails_beyond_the_mate_tolerance(goals, monkeypatch):
    cell = make_cell()
    block_into_clamp(cell)
    mate_peg(cell, lateral=(0.6 * CLEARANCE, 0.0))  # seated 0.6 mm off the axis
    goal = goals["peg_in_block_clamp"].goal
    [check] = judge_goal(goal, cell)
    assert check.ok, check.detail
    assert check.error["position_mm"] == pytest.approx(0.6, abs=1e-3)
    monkeypatch.setattr(judge_mod, "FINAL_POSITION_TOL", 0.0003)
    [check] = judge_goal(goal, cell)
    assert not check.ok
    assert "beyond tolerance (0.3 mm" in check.detail
    assert check.error["position_mm"] == pytest.approx(0.6, abs=1e-3)


# -- assembled/8 with the base part taken out of the fixture -------------------------------------------
def test_stored_goal_is_satisfied_in_the_bin(stored, goals):
    plan = goals["peg_in_block_stored"]
    w = stored.world
    # the simulator records the class of a part that carries a mated part
    assert w.resting_class["block"] == "block_bottom" and w.mated == {"peg": "block"}
    mate, bin_ = judge_goal(plan.goal, stored, variables=plan.variables)
    assert mate.ok, mate.detail
    assert "judged by placed(block, storage_bin" in mate.detail
    assert bin_.ok, bin_.detail
    assert bin_.error == {"outside_mm": 0.0}
    [peg] = judge_goal([placed("peg", "storage_bin", "peg_shaft_tip")], stored)
    assert not peg.ok and "peg is mated into block" in peg.detail
    # without the placed condition the same state fails: the block is no longer clamped
    [alone] = judge_goal(goals["peg_in_block_clamp"].goal, stored)
    assert not alone.ok and "block is not in the clamp" in alone.detail


def test_stored_goal_fails_while_the_block_is_still_clamped(assembled, goals):
    plan = goals["peg_in_block_stored"]
    mate, bin_ = judge_goal(plan.goal, assembled, variables=plan.variables)
    assert mate.ok, mate.detail
    assert not bin_.ok
    assert "block is in the clamp" in bin_.detail


# -- assembled/6 ----------------------------------------------------------------------------------
def test_assembled_on_the_table_is_satisfied(on_table):
    [check] = judge_goal(table_goal(), on_table)
    assert check.ok, check.detail
    assert check.error["position_mm"] < 0.01
    assert "block rests in block_bottom" in check.detail


def test_assembled_on_the_table_fails_in_another_class_or_area(on_table):
    (g,) = table_goal()
    wrong_class = (*g[:3], ("placed_object", "block", "regrasp_area", "block_top"), *g[4:])
    wrong_area = (*g[:3], ("placed_object", "block", "throw_region", "block_bottom"), *g[4:])
    c1, c2 = judge_goal([wrong_class], on_table), judge_goal([wrong_area], on_table)
    assert not c1[0].ok and "rests in block_bottom, not block_top" in c1[0].detail
    assert not c2[0].ok and "outside throw_region" in c2[0].detail
    # and unmated: the block alone on the table
    cell = KinematicCell(parts=("block", "peg"), seed=0)
    cell.place("block", "block_bottom", 0.70, -0.55, 0.2)
    [c3] = judge_goal(table_goal(), cell)
    assert not c3.ok and "peg is not mated with block" in c3.detail
    assert "block rests" not in c3.detail  # the block's own place is fine


# -- fixtured/5 -----------------------------------------------------------------------------------
def test_fixtured_is_satisfied_when_clamped_in_its_fixtured_pose(assembled):
    [check] = judge_goal([fixtured()], assembled)
    assert check.ok, check.detail
    assert set(check.error) == {"across_mm", "along_jaws_mm", "angle_deg"}
    assert check.error["across_mm"] < 1e-3 and check.error["angle_deg"] < 1e-3


def test_fixtured_fails_for_other_contact_faces_or_fixture(assembled):
    # the block's half turn about its vertical maps yneg onto ypos: the same pose
    [same] = judge_goal([fixtured(pairs=[("bottom", "base"), ("ypos", "fixed_jaw")])], assembled)
    assert same.ok, same.detail
    [flip] = judge_goal([fixtured(pairs=[("top", "base"), ("yneg", "fixed_jaw")])], assembled)
    assert not flip.ok
    assert "turned 180.00 deg from its fixtured pose" in flip.detail
    assert flip.error["angle_deg"] == pytest.approx(180.0, abs=1e-6)
    [wide] = judge_goal([fixtured(pairs=[("bottom", "base"), ("xneg", "fixed_jaw")])], assembled)
    assert not wide.ok and wide.detail.startswith("no fixtured pose of block")
    [vise] = judge_goal([fixtured(fixture="vise")], assembled)
    assert not vise.ok and "vise" in vise.detail
    [peg] = judge_goal([fixtured(obj="peg")], assembled)
    assert not peg.ok and "peg is not in the clamp (it holds block)" in peg.detail


def test_fixtured_fails_when_set_down_in_the_open_jaws():
    cell = make_cell()
    fpose = block_into_clamp(cell, clamp_it=False, release=True)
    [check] = judge_goal([fixtured()], cell)
    assert not check.ok
    assert "the clamp is not clamped" in check.detail
    # it lies at the placement pose PTm, clear of the fixed jaw: measured against FTm
    gap = np.linalg.norm(fpose.T_world_placed[:3, 3] - fpose.T_world_fixtured[:3, 3])
    assert check.error["across_mm"] == pytest.approx(gap * 1e3, abs=1e-3)


def test_fixtured_reads_the_model_of_a_part_instance():
    cell = KinematicCell(parts={"blk": "block", "pin": "peg"}, seed=0)
    cell.place("blk", "block_bottom", 0.70, 0.15, 0.2)
    cell.place("pin", "peg_shaft_tip", 0.75, -0.10, 0.3)
    fpose = fixture_pose_for("block", "clamp", BLOCK_PAIRS)
    ok = {g.id for g in fixture_grasps("block", "clamp", BLOCK_PAIRS)}
    first_pick(
        cell, "blk", [g for g in pickup_grasps(cell.parts["blk"], "block_bottom") if g.id in ok]
    )
    carry_to(cell, fpose.T_world_placed)
    cell.clamp("clamp")
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    [check] = judge_goal([fixtured(obj="blk")], cell)
    assert check.ok, check.detail
    [placed_check] = judge_goal([placed("pin", "throw_region", "peg_shaft_tip")], cell)
    assert placed_check.ok, placed_check.detail


# -- placed/4 -------------------------------------------------------------------------------------
@pytest.fixture
def loose():
    return make_cell()  # block on its bottom at (0.70, 0.15), peg on its tip at (0.75, -0.10)


def test_placed_is_satisfied_in_the_area_and_class(loose):
    [check] = judge_goal([placed("block", "throw_region", "block_bottom")], loose)
    assert check.ok, check.detail
    assert check.error == {"outside_mm": 0.0}
    assert "block rests in block_bottom at (0.7000, 0.1500) m" in check.detail


def test_placed_fails_in_another_class(loose):
    [check] = judge_goal([placed("block", "throw_region", "block_top")], loose)
    assert not check.ok
    assert "block rests in block_bottom, not block_top" in check.detail


def test_placed_fails_outside_the_area(loose):
    [check] = judge_goal([placed("block", "regrasp_area", "block_bottom")], loose)
    assert not check.ok
    assert "outside regrasp_area" in check.detail
    y_max = load_cell().area("regrasp_area").y_max
    assert check.error["outside_mm"] == pytest.approx((0.15 - y_max) * 1e3, abs=1e-6)


def test_placed_fails_for_an_area_the_cell_lacks(loose):
    [check] = judge_goal([placed("block", "no_such_area", "block_bottom")], loose)
    assert not check.ok
    assert "no area no_such_area in the cell" in check.detail


def test_placed_fails_while_held(loose):
    grasps = pickup_grasps(loose.parts["block"], "block_bottom")
    first_pick(loose, "block", grasps)
    [check] = judge_goal([placed("block", "throw_region", "block_bottom")], loose)
    assert not check.ok
    assert "block is held by the gripper" in check.detail


def test_placed_class_may_be_a_plan_variable(loose):
    goal = [placed("block", "throw_region", "pos_c")]
    either = {"pos_c": ("block_top", "block_bottom")}
    assert judge_goal(goal, loose, variables=either)[0].ok
    assert judge_goal(goal, loose, variables={"pos_c": None})[0].ok
    [top] = judge_goal(goal, loose, variables={"pos_c": ("block_top",)})
    assert not top.ok and "not block_top" in top.detail
    [bare] = judge_goal(goal, loose)  # not known as a variable: an unknown class name
    assert not bare.ok and "not pos_c" in bare.detail


def test_resting_class_falls_back_to_the_pose():
    """A part the simulator records no class for is classified by the face pointing down."""
    from iras.geometry.parts import load_part

    part = load_part("block")
    T_top = placement_transform(pose_class(part, "block_top"), 0.3, (0.70, 0.10))
    T_tilted = make_transform(rotx(0.5)) @ T_top
    world = WorldState(
        q=np.zeros(6),
        gripper_opening=0.08,
        T_world_part={"block": T_top},
        resting_class={"block": None},
        fixture_part={"clamp": None},
        clamped={"clamp": False},
    )
    fake = SimpleNamespace(world=world, parts={"block": part}, cell=load_cell())
    assert resting_class(fake, "block") == "block_top"
    [check] = judge_goal([placed("block", "throw_region", "block_top")], fake)
    assert check.ok, check.detail
    world.T_world_part["block"] = T_tilted
    assert resting_class(fake, "block") is None
    [tilted] = judge_goal([placed("block", "throw_region", "block_top")], fake)
    assert not tilted.ok and "rests on no stable face" in tilted.detail


# -- other fluents ---------------------------------------------------------------------------------
def test_a_fluent_without_a_judge_is_not_satisfied(assembled):
    on, done, num = judge_goal([("on", "peg", "block"), "done", 42], assembled)
    assert not on.ok and on.detail == "no judge for on/2: on(peg, block)"
    assert on.condition == "on(peg, block)"
    assert not done.ok and done.detail.startswith("no judge for done/0")
    assert not num.ok and num.detail.startswith("not a goal fluent")


def test_a_malformed_builtin_condition_is_not_satisfied(assembled):
    bad = ("assembled", "x", "peg", "block", "f", "m", "v", "clamp", "pairs")
    [check] = judge_goal([bad], assembled)
    assert not check.ok
    assert check.detail.startswith("malformed assembled/8 condition")


def test_a_user_judge_decides_its_fluent(assembled):
    calls = []

    def on(term, cell):
        calls.append(term)
        _, top, bottom = term
        return GoalCheck(to_text(term), cell.world.mated.get(top) == bottom, detail="mated?")

    goal = [("on", "peg", "block"), ("on", "block", "peg")]
    yes, no = judge_goal(goal, assembled, {"on/2": on})
    assert calls == goal
    assert yes.ok and not no.ok and yes.detail == "mated?"


def test_a_user_judge_replaces_a_builtin_and_its_failures_are_reported(loose):
    term = placed("block", "regrasp_area", "block_bottom")  # false by the built-in judge
    [mine] = judge_goal([term], loose, {"placed/4": lambda t, c: GoalCheck(to_text(t), True)})
    assert mine.ok

    def broken(term, cell):
        return 1 / 0

    [boom] = judge_goal([("on", "a", "b")], loose, {"on/2": broken})
    assert not boom.ok and "raised ZeroDivisionError" in boom.detail
    [odd] = judge_goal([("on", "a", "b")], loose, {"on/2": lambda t, c: True})
    assert not odd.ok and "returned bool, not a GoalCheck" in odd.detail


def test_alike_instances_are_matched_one_to_one():
    # two pegs of one model: the goal's peg_a may be whichever of them went there
    cell = KinematicCell(parts={"peg_a": "peg2", "peg_b": "peg2", "block2": "block2"}, seed=0)
    cell.place("peg_b", "peg2_bottom", 0.70, -0.55, 0.2)  # in the regrasp area
    cell.place("peg_a", "peg2_bottom", 0.75, 0.0, 0.3)  # in the throw region
    goal = (
        placed("peg_a", "regrasp_area", "peg2_bottom"),
        placed("peg_b", "throw_region", "peg2_bottom", pose="pos_w"),
    )
    checks = judge_goal(goal, cell)
    assert [c.ok for c in checks] == [True, True]
    assert "alike instances: peg_a as peg_b" in checks[0].detail
    assert checks[0].condition.startswith("placed(peg_a")
    # one to one: both conditions cannot take the same peg
    goal2 = (
        placed("peg_a", "regrasp_area", "peg2_bottom"),
        placed("peg_b", "regrasp_area", "peg2_bottom", pose="pos_w"),
    )
    assert [c.ok for c in judge_goal(goal2, cell)] == [True, False]
    # a part of another model is never taken for it
    goal3 = (placed("block2", "regrasp_area", "block2_bottom"),)
    assert not judge_goal(goal3, cell)[0].ok
