"""MateTM and the mate vector, and the grasps usable in the fixture and in the mate."""

from __future__ import annotations

import numpy as np
import pytest

from iras.geometry import grasps, load_cell, load_part
from iras.geometry.collision import part_collider
from iras.geometry.errors import UnknownName
from iras.geometry.grasp_sets import (
    fixture_boxes_world,
    fixture_grasps,
    fixture_pose_for,
    mate_grasps,
)
from iras.geometry.grasps import grasp_is_free
from iras.geometry.mates import mated_pose
from iras.geometry.transforms import is_rotation, transform_points

GOAL_PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]


def test_mate_transform_puts_the_shaft_in_the_hole():
    m = mated_pose("peg_in_block_hole")
    peg, block = load_part("peg"), load_part("block")
    T = m.T_other_part
    assert is_rotation(T[:3, :3], 1e-12)
    hole = block.mate_features["hole"]
    shaft = peg.mate_features["shaft"]
    # peg axis runs into the hole (opposite the hole's outward axis), base point on the entry
    assert np.allclose(T[:3, :3] @ shaft.axis, -hole.axis, atol=1e-12)
    assert np.allclose(transform_points(T, shaft.point), hole.point, atol=1e-12)
    # the mate vector is the insertion direction, into the hole
    assert np.allclose(m.insertion, -hole.axis)
    assert m.clearance == pytest.approx(hole.radius - shaft.radius)
    assert 0 < m.clearance < 0.005
    # the shaft's tip is inside the hole, above its floor
    tip = transform_points(T, shaft.point + shaft.length * shaft.axis)
    floor = hole.point - hole.length * hole.axis
    assert (tip - floor) @ hole.axis > 0
    # the shoulder sits on the block's top face: the head does not overlap the block
    head_pts = transform_points(T, np.asarray(peg.mesh.vertices))
    assert head_pts[:, 2].min() >= hole.point[2] - shaft.length - 1e-12
    inside = block.contains(transform_points(T, peg.mesh.vertices[::7]), tol=1e-6)
    assert not inside.any()


def test_unknown_mate():
    with pytest.raises(UnknownName, match="mate"):
        mated_pose("no_such_mate")


def test_fixture_grasps_are_free_of_clamp_open_and_closed():
    block = load_part("block")
    fp = fixture_pose_for("block", "clamp", GOAL_PAIRS)
    ok = fixture_grasps("block", "clamp", GOAL_PAIRS)
    assert ok, "some grasp must place the block in the clamp"
    ok_ids = {g.id for g in ok}
    clamp = load_cell().fixture("clamp")
    closed = fixture_boxes_world(clamp, fp.width)
    opened = fixture_boxes_world(clamp, fp.open_opening)
    rejected = 0
    for g in grasps(block):
        free = grasp_is_free(g, fp.T_world_placed, boxes=opened) and grasp_is_free(
            g, fp.T_world_fixtured, boxes=closed
        )
        assert free == (g.id in ok_ids), g.id
        rejected += not free
    assert rejected > 0, "the clamp jaws must rule out some grasps"
    # approach from above: every OkGrasp's approach points down in the world
    for g in ok:
        a_world = fp.T_world_fixtured[:3, :3] @ g.approach
        assert a_world[2] < 0


def test_fixture_grasps_accept_prefixed_face_ids():
    a = [g.id for g in fixture_grasps("block", "clamp", GOAL_PAIRS)]
    b = [
        g.id
        for g in fixture_grasps(
            "block", "clamp", [("block_bottom", "base"), ("block_yneg", "fixed_jaw")]
        )
    ]
    assert a == b


def test_mate_grasps_free_of_the_block():
    peg, block = load_part("peg"), load_part("block")
    m = mated_pose("peg_in_block_hole")
    free = mate_grasps("peg", "peg_in_block_hole")
    assert free
    ids = {g.id for g in free}
    collider = part_collider(block)
    n_blocked = 0
    for g in grasps(peg):
        ok = grasp_is_free(g, m.T_other_part, table=False, parts=[(collider, np.eye(4))])
        assert ok == (g.id in ids)
        n_blocked += not ok
    assert n_blocked > 0, "grasps on the shaft must collide with the block"
    # no grasp closes on the shaft once it is in the hole
    assert all(g.feature != "shaft" for g in free)
    # with the block fixtured the clamp removes more (or the same)
    fixtured = {g.id for g in mate_grasps("peg", "peg_in_block_hole", "clamp", GOAL_PAIRS)}
    assert fixtured <= ids


def test_mated_world_pose_and_retreat():
    from iras.geometry import mated_world_pose

    m = mated_pose("peg_in_block_hole")
    fp = fixture_pose_for("block", "clamp", GOAL_PAIRS)
    T = mated_world_pose(m, fp.T_world_fixtured)
    assert np.allclose(T, fp.T_world_fixtured @ m.T_other_part)
    pre = mated_world_pose(m, fp.T_world_fixtured, retreat=0.05)
    v_world = fp.T_world_fixtured[:3, :3] @ m.insertion
    assert np.allclose(pre[:3, 3] - T[:3, 3], -0.05 * v_world)
    assert v_world[2] == pytest.approx(-1.0)  # straight down into the fixtured block
    # backed out farther than the shaft is long, the peg is clear of the block
    block = load_part("block")
    peg = load_part("peg")
    out = mated_world_pose(m, fp.T_world_fixtured, retreat=m.peg.length + 0.002)
    pts = transform_points(out, peg.mesh.vertices)
    in_block = transform_points(np.linalg.inv(fp.T_world_fixtured), pts)
    assert not block.contains(in_block).any()
