"""The G* feasibility filter: the same answers as per-vertex reachable, the put-down test with
the held part, and its use by geometry's G* builder."""

from __future__ import annotations

import numpy as np
import pytest

from iras.geometry import grasps, load_cell, load_part, placement_transform, stable_pose_classes
from iras.geometry.gstar import load_gstar
from iras.kinematics.collision import CollisionScene
from iras.kinematics.reach import reachable
from iras.kinematics.regrasp_filter import regrasp_area_filter


@pytest.fixture(scope="module")
def peg():
    return load_part("peg")


@pytest.fixture(scope="module")
def cell():
    return load_cell()


def _vertex_poses(part, xy, yaws=(0.0, 1.0, 2.5)):
    return np.array(
        [placement_transform(c, y, xy) for c in stable_pose_classes(part) for y in yaws]
    )


def test_pickup_mask_equals_reachable_per_vertex(robot, cell, peg):
    c = cell.area("regrasp_area").center
    T = _vertex_poses(peg, c[:2])
    gs = grasps(peg)
    f = regrasp_area_filter(cell, robot, putdown=False)
    mask = f(peg, gs, T)
    assert mask.shape == (len(T), len(gs))
    scene = CollisionScene(robot, cell)
    want = np.array([reachable(robot, scene, gs, Tv).feasible for Tv in T])
    np.testing.assert_array_equal(mask, want)
    assert mask.any(axis=1).all()  # every placement in the regrasp area can be regrasped
    assert not mask.all()  # grasps from below are not


def test_putdown_rejects_a_placement_where_the_held_part_hits_the_clamp(robot, cell, peg):
    fx = cell.fixture("clamp")
    # the peg "placed" standing on the clamp's jaws: the held part intersects them
    T_jaw = fx.T_world_fixture[:3, 3]
    T = _vertex_poses(peg, T_jaw[:2])
    gs = grasps(peg)
    pick = regrasp_area_filter(cell, robot, putdown=False)(peg, gs, T)
    both = regrasp_area_filter(cell, robot, putdown=True)(peg, gs, T)
    assert (both <= pick).all()
    assert pick.sum() > 0 and both.sum() < pick.sum()
    # in the open regrasp area the held part is free: put-down changes nothing there
    c = cell.area("regrasp_area").center
    Tr = _vertex_poses(peg, c[:2], yaws=(0.5,))
    np.testing.assert_array_equal(
        regrasp_area_filter(cell, robot, putdown=False)(peg, gs, Tr),
        regrasp_area_filter(cell, robot, putdown=True)(peg, gs, Tr),
    )


def test_out_of_reach_placement_and_empty_inputs(robot, cell, peg):
    f = regrasp_area_filter(cell, robot)
    T = _vertex_poses(peg, (1.39, 0.79))
    assert not f(peg, grasps(peg), T).any()
    assert f(peg, [], T).shape == (len(T), 0)
    assert f(peg, grasps(peg), np.zeros((0, 4, 4))).shape == (0, len(grasps(peg)))


def test_identity_names_what_the_filter_accepts(robot, cell):
    a = regrasp_area_filter(cell, robot)
    assert a.id == regrasp_area_filter(cell, robot).id
    assert a.id != regrasp_area_filter(cell, robot, approach=0.05).id
    assert a.id != regrasp_area_filter(cell, robot, putdown=False).id


def test_gstar_built_with_the_filter(robot, cell, peg, tmp_path, monkeypatch):
    monkeypatch.setenv("IRAS_CACHE_DIR", str(tmp_path))
    c = cell.area("regrasp_area").center
    f = regrasp_area_filter(cell, robot)
    gs = load_gstar("peg", feasibility_filter=f, regrasp_xy=(float(c[0]), float(c[1])))
    T = gs.vertex_poses((float(c[0]), float(c[1])))
    mask = f(peg, grasps(peg), T)
    for v in (0, len(T) // 2, len(T) - 1):
        feasible = set(gs.feasible_grasps(v))
        assert feasible <= {g.id for g, ok in zip(grasps(peg), mask[v], strict=True) if ok}
