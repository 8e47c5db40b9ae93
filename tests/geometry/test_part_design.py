"""Item 1, the design requirement: over the stable pose classes a throw can leave a part in,
some need no regrasp, some one and some two before the block fits the clamp (with the
paper's contact face pairs) and the peg fits the hole.

Counted here independently of G*: a regrasp is a put-down of the held part in another
stable pose class with the same grasp; the table is a plane, so whether a grasp is free in
a class does not depend on the yaw or position (reach is the kinematics' question).
"""

from __future__ import annotations

from iras.geometry import load_part, pickup_grasps, stable_pose_classes
from iras.geometry.grasp_sets import fixture_grasps, mate_grasps

PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]


def regrasps_needed(part_name: str, goal_grasps: set[str]) -> dict[str, int]:
    """Fewest put-downs from each class until a pickup grasp is also a goal grasp."""
    part = load_part(part_name)
    pick = {c.name: {g.id for g in pickup_grasps(part, c)} for c in stable_pose_classes(part)}
    need = {c: 0 for c, gs in pick.items() if gs & goal_grasps}
    frontier = list(need)
    while frontier:
        nxt = []
        for c in pick:
            if c in need:
                continue
            if any(pick[c] & pick[d] for d in frontier):
                need[c] = need[frontier[0]] + 1
                nxt.append(c)
        frontier = nxt
    return need


def test_block_needs_zero_one_and_two_regrasps():
    ok = {g.id for g in fixture_grasps("block", "clamp", PAIRS)}
    need = regrasps_needed("block", ok)
    classes = [c.name for c in stable_pose_classes(load_part("block"))]
    assert set(need) == set(classes), "every class must reach the clamp"
    assert set(need.values()) == {0, 1, 2}, need
    assert need["block_bottom"] == 0


def test_peg_needs_zero_or_one_regrasp():
    ok = {g.id for g in mate_grasps("peg", "peg_in_block_hole", "clamp", PAIRS)}
    need = regrasps_needed("peg", ok)
    classes = [c.name for c in stable_pose_classes(load_part("peg"))]
    assert set(need) == set(classes), "every class must reach the hole"
    assert set(need.values()) == {0, 1}, need


def test_each_part_has_three_classes_of_real_probability():
    for name in ("block", "peg"):
        classes = stable_pose_classes(load_part(name))
        assert sum(c.probability >= 0.1 for c in classes) >= 3, name
