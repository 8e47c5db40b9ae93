"""The learner: the goal of a demonstration, from the demonstration and the cell database only."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from iras.harness.scenario import load_scenario
from iras.learning.errors import LearnError
from iras.learning.goal_term import normalized_goal, same_goal
from iras.learning.learner import learn, mate_faces
from iras.learning.segment import segment
from iras.learning.synthetic import make_demonstration


def test_the_paper_goal_is_learned_from_its_demonstration(clamp_demo):
    demo, _ = clamp_demo
    g = learn(dataclasses.replace(demo, source={}))  # the provenance is never read
    assert same_goal(g.text, "peg_in_block_clamp")
    (m,) = g.mates
    assert m["mate"] == "peg_in_block_hole" and m["held"] == "peg" and m["base"] == "block"
    assert m["error_mm"] < 0.5 and m["error_deg"] < 0.5
    conf = g.elements[0]["confidence"]
    assert set(conf) >= {"mate_transform", "mate_vector", "contact_face_pairs", "fixture"}
    assert all(0.0 <= v <= 1.0 for v in conf.values()) and conf["contact_face_pairs"] > 0.5
    assert "assembled(peg_in_block, gripper_held_object(peg), fixtured_object(block)" in g.text


@pytest.mark.parametrize(
    ("scenario", "seed"),
    [("two_pegs_two_holes", 12), ("peg_in_block_stored", 13), ("peg_in_block_table", 14)],
)
def test_multi_part_stored_and_table_goals_are_learned(scenario, seed):
    demo, _ = make_demonstration(scenario, seed)
    g = learn(demo)
    assert normalized_goal(g.text) == normalized_goal(load_scenario(scenario).goal)


def test_a_wrong_goal_would_be_told_apart():
    """The comparison is not vacuous: another fixture face, mate or instance differs."""
    goal = normalized_goal("peg_in_block_clamp")
    text = goal[0].replace("'$assembly'", "x")
    assert normalized_goal(text.replace("yneg-fixed_jaw", "ypos-fixed_jaw")) != goal
    assert normalized_goal(text) == goal
    assert normalized_goal("two_pegs_two_holes") != normalized_goal(
        "[" + ",".join(normalized_goal("two_pegs_two_holes")).replace("hole_1", "hole_2") + "]"
    )


def test_segments_follow_the_holds(clamp_demo):
    demo, info = clamp_demo
    seg = segment(demo)
    assert len(seg.holds) == info["tasks"] + info["regrasps"] + info["put_downs"]
    kinds = [s.kind for s in seg.segments]
    assert kinds == ["reach", "grasp", "transport", "release"] * len(seg.holds)
    for h in seg.holds:  # still windows: the wrist barely moves
        w = demo.wrist[h.release, :3]
        assert np.ptp(w, axis=0).max() < 0.004


def test_mate_faces_come_from_the_models():
    assert mate_faces("peg_in_block_hole") == (("shaft_side", "hole_wall"), ("shoulder", "top"))
    assert mate_faces("peg6_in_block6_hole_4") == (
        ("shaft_side", "hole_4_wall"),
        ("shoulder", "top"),
    )


def _last_hold(demo):
    return segment(demo).holds[-1]


def _shifted(demo, idx, dxyz):
    w = demo.wrist.copy()
    w[idx, :3] += np.asarray(dxyz)
    return dataclasses.replace(demo, wrist=w)


def test_a_part_released_in_mid_air_names_the_moment(clamp_demo):
    demo, _ = clamp_demo
    h = _last_hold(demo)
    after = np.arange(h.transport[len(h.transport) // 2], len(demo.t))
    bad = _shifted(demo, after, [0.0, 0.0, 0.06])
    with pytest.raises(LearnError) as e:
        learn(bad)
    assert "mid-air" in str(e.value) and "peg" in str(e.value)
    assert e.value.t == pytest.approx(float(demo.t[h.i_open]), abs=0.05)
    assert e.value.exit_code == 2


def test_a_pose_that_matches_no_mate_is_an_error(clamp_demo):
    demo, _ = clamp_demo
    h = _last_hold(demo)
    after = np.arange(h.transport[0] + 1, len(demo.t))
    with pytest.raises(
        LearnError, match=r"matches no mate: the nearest, peg_in_block_hole, is [4-8]\.\d mm"
    ):
        learn(_shifted(demo, after, [0.006, 0.0, 0.0]))


def test_parts_never_brought_into_contact_is_an_error(clamp_demo):
    demo, _ = clamp_demo
    first = segment(demo).holds[0]
    # the demonstration stops one second after the block was released in the clamp
    keep = demo.t <= demo.t[first.i_open] + 1.0
    cut = dataclasses.replace(demo, t=demo.t[keep], wrist=demo.wrist[keep], flex=demo.flex[keep])
    with pytest.raises(LearnError, match="no two parts were brought into contact"):
        learn(cut)


def test_a_hand_that_never_closes_is_an_error(clamp_demo):
    demo, _ = clamp_demo
    flat = dataclasses.replace(demo, flex=np.full_like(demo.flex, 10.0))
    with pytest.raises(LearnError, match="never grasps"):
        learn(flat)
