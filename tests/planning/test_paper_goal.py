"""The paper's goal (Sec. VII) planned into Fig. 14(a), label sets of Fig. 14(b) from the
geometry."""

from __future__ import annotations

import numpy as np

from iras.planning import validate
from tests.planning.conftest import PAIRS, one


def test_actions_are_those_of_fig_14a(paper):
    plan, _ = paper
    got = sorted((a.name, a.args[0]) for a in plan.actions)
    assert got == sorted(
        [
            ("locate", "block"),
            ("pickup", "block"),
            ("fixture", "block"),
            ("locate", "peg"),
            ("pickup", "peg"),
            ("assemble", "peg"),
        ]
    )


def test_prior_to_is_exactly_what_is_needed(paper):
    plan, _ = paper
    lb, pb, fx = (
        one(plan, "locate", "block").id,
        one(plan, "pickup", "block").id,
        one(plan, "fixture").id,
    )
    lp, pp, asm = (
        one(plan, "locate", "peg").id,
        one(plan, "pickup", "peg").id,
        one(plan, "assemble").id,
    )
    # locate before pickup; the block is fixtured (gripper free again) before the peg is
    # picked up; the peg is picked up before it is mated. The two locates stay unordered.
    assert set(plan.prior_to) == {(lb, pb), (pb, fx), (fx, pp), (lp, pp), (pp, asm)}
    assert not plan.before(lb, lp) and not plan.before(lp, lb)
    assert not plan.before(lp, pb) and not plan.before(pb, lp)


def test_plan_is_valid(paper):
    assert validate(paper[0]) == []


def _union_pickup(part: str) -> set[str]:
    from iras.geometry import load_part, pickup_grasps, stable_pose_classes

    p = load_part(part)
    return {g.id for c in stable_pose_classes(p) for g in pickup_grasps(p, c)}


def test_grasp_label_sets_come_from_the_geometry(paper):
    from iras.geometry.grasp_sets import fixture_grasps, mate_grasps

    plan, _ = paper
    peg_grasp = one(plan, "pickup", "peg").args[1]
    block_grasp = one(plan, "pickup", "block").args[1]
    mate = {g.id for g in mate_grasps("peg", "peg_in_block_hole", "clamp", PAIRS)}
    ok = {g.id for g in fixture_grasps("block", "clamp", PAIRS)}
    # grasp_1: peg grasps that permit the mate (and a pickup from some stable pose)
    assert set(plan.variables[peg_grasp]) == mate & _union_pickup("peg")
    # grasp_2: block grasps that permit the fixture operation
    assert set(plan.variables[block_grasp]) == ok & _union_pickup("block")
    assert 0 < len(plan.variables[block_grasp]) < len(_union_pickup("block"))
    assert 0 < len(plan.variables[peg_grasp]) < len(_union_pickup("peg"))


def test_fixture_poses_are_ptm_and_ftm(paper):
    from iras.geometry.grasp_sets import fixture_pose_for

    plan, _ = paper
    fx = one(plan, "fixture")
    fpos0, fpos1 = fx.args[3], fx.args[4]
    assert (fpos0, fpos1) == ("fpos_0", "fpos_1")
    (ptm,), (ftm,) = plan.variables[fpos0], plan.variables[fpos1]
    fp = fixture_pose_for("block", "clamp", PAIRS)
    np.testing.assert_allclose(plan.poses[ptm], fp.T_world_placed, atol=1e-12)
    np.testing.assert_allclose(plan.poses[ftm], fp.T_world_fixtured, atol=1e-12)
    assert not np.allclose(plan.poses[ptm], plan.poses[ftm])


def test_located_poses_range_over_the_stable_pose_classes(paper):
    from iras.geometry import load_part, stable_pose_classes

    plan, _ = paper
    for part in ("peg", "block"):
        pos = one(plan, "locate", part).args[1]
        classes = {c.name for c in stable_pose_classes(load_part(part))}
        assert set(plan.variables[pos]) == classes


def test_kinematic_constraints_are_posted_for_execution(paper):
    plan, _ = paper
    kinds = {(a, c[0]) for a, c in plan.kinematic_constraints}
    assert (one(plan, "assemble").id, "mate_reachable") in kinds
    assert (one(plan, "fixture").id, "reachable") in kinds
    assert (one(plan, "pickup", "peg").id, "reachable") in kinds


def test_uncertainty_checks_name_the_fixture_data(paper):
    plan, _ = paper
    unc = one(plan, "fixture").uncertainty_check
    assert unc[0] == "uncertainty_check" and unc[1] == "fixture"
    args = unc[2][1:]
    assert args[0] == "clamp" and args[2] in plan.poses
    assert abs(float(args[3]) - 0.045) < 1e-9  # Wo: the block's width between the jaws


def test_plan_round_trips_through_json(paper):
    import json

    from iras.planning import Plan

    plan, _ = paper
    again = Plan.from_dict(json.loads(json.dumps(plan.to_dict())))
    assert again == plan


def test_rationale_records_the_promotion(paper):
    """The peg's pickup deletes gripper(open), which the start step gives the block's pickup:
    the planner promotes the peg's pickup after the block's pickup (Sec. IV declobbering)."""
    plan, _ = paper
    pp = one(plan, "pickup", "peg").id
    assert (pp, "promotion") in plan.declobbered
    assert plan.before(one(plan, "pickup", "block").id, pp)
    links = {(e, c, s) for e, c, s in plan.links}
    assert (one(plan, "fixture").id, ("gripper", "open"), pp) in links


def test_posted_kinematic_constraints_are_callable_by_execution(paper):
    """The fixture's posted reachable/3 is in the form of iras/logic/prolog/kinematics.pl: with its pose
    variable at its label (PTm) it enumerates feasible grasps, and some are in grasp_2's set."""
    from iras.logic.engine import PROLOG_DIR, get_engine
    from iras.planning.terms import to_json

    plan, _ = paper
    fx = one(plan, "fixture")
    (con,) = [c for a, c in plan.kinematic_constraints if a == fx.id]
    name, grasp, pos, approach = con
    assert name == "reachable"
    (ptm,) = plan.variables[pos]
    eng = get_engine()
    eng.consult(PROLOG_DIR / "kinematics.pl")
    res = eng.query_once(
        "atom_string(_P, P), findall(_G, kinematics:reachable(_G, _P, A), Gs)",
        P=ptm,
        A=to_json(approach),
    )
    feasible = set(res["Gs"]) & set(plan.variables[grasp])
    assert feasible, (ptm, approach)
