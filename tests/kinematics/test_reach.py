"""reachable / mate_reachable over grasp sets: the configurations returned reach the poses in
one family within limits and free of the cell; grasps through the clamp jaw, out of reach or
only reachable outside the joint limits are rejected."""

from __future__ import annotations

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.geometry import grasps, load_cell, load_part, stable_pose_classes
from iras.geometry.collision import boxes_collide
from iras.geometry.gripper import named_gripper_boxes
from iras.geometry.stable_poses import placement_transform
from iras.geometry.transforms import translation
from iras.kinematics.collision import CollisionScene
from iras.kinematics.ik import ArmGeometry, solve_batch
from iras.kinematics.model import FLANGE_OFFSET, Q_READY
from iras.kinematics.reach import GraspSet, approach_poses, mate_reachable, reachable
from iras.kinematics.tolerances import CONTACT_SHRINK

UNLIMITED = ArmGeometry(lower=(-50.0,) * 6, upper=(50.0,) * 6)


@pytest.fixture(scope="module")
def cell():
    return load_cell()


@pytest.fixture(scope="module")
def block():
    return load_part("block")


@pytest.fixture(scope="module")
def peg():
    return load_part("peg")


def _check_feasible_rows(robot, scene, res, T_tgt, T_app, ignore=()):
    """Every feasible row: FK hits target and approach, same family, limits, collision-free."""
    f = np.flatnonzero(res.feasible)
    assert len(f) > 0
    qa, qt = res.q_approach[f], res.q_target[f]
    np.testing.assert_allclose(robot.fk_batch(qt, "tcp"), T_tgt[f], atol=1e-9)
    np.testing.assert_allclose(robot.fk_batch(qa, "tcp"), T_app[f], atol=1e-9)
    assert robot.within_limits(qa).all() and robot.within_limits(qt).all()
    # the configuration family (arm, elbow, wrist) is the same at both
    for Q, T in ((qa, T_app[f]), (qt, T_tgt[f])):
        sol = solve_batch(robot.tcp_to_link6(T), q_ref=Q)
        k = res.config[f]
        d = np.abs(sol.q[np.arange(len(f)), k] - Q).max(axis=1)
        assert (d < 1e-9).all()
    for q in (qa, qt):
        hits = scene.collisions(q, res.opening[f], ignore=ignore)
        assert all(not h for h in hits)


def test_block_on_the_table_grasps_reach_target_and_approach(robot, cell, block):
    scene = CollisionScene(robot, cell)
    cls = stable_pose_classes(block)[0]
    T_part = placement_transform(cls, 0.4, (0.75, -0.05))
    scene.set_part("block", block.mesh, T_part)
    gs = grasps(block)
    res = reachable(robot, scene, gs, T_part, approach=0.1, q_ref=Q_READY)
    assert len(res.ids) == len(gs)
    T_tgt = T_part @ GraspSet.of(gs).T_part_tcp
    T_app = approach_poses(T_tgt, 0.1)
    np.testing.assert_allclose(T_app[:, :3, 3], T_tgt[:, :3, 3] - 0.1 * T_tgt[:, :3, 2])
    _check_feasible_rows(robot, scene, res, T_tgt, T_app)
    # grasps from below (approach axis pointing up) put the gripper in the table
    up = T_tgt[:, 2, 2] > 0.5
    assert up.any() and not res.feasible[up].any()
    rows = res.rows()
    assert {r["grasp"] for r in rows} == set(res.feasible_ids())
    assert all(len(r["q_approach"]) == 6 for r in rows)
    for i in np.flatnonzero(~res.feasible):
        assert res.reason[i]


def test_grasps_through_the_clamp_jaw_are_rejected(robot, cell, block):
    """Block standing in the clamp against the fixed jaw: every grasp whose gripper (at its
    pre-grasp opening) overlaps the fixed jaw, by geometry's own box test, is infeasible."""
    fx = cell.fixture("clamp")
    scene = CollisionScene(robot, cell)
    lo, _ = block.mesh.bounds
    T_part = fx.T_world_fixture @ translation([0.0, -lo[1] + 0.0005, 0.01 - lo[2]])
    scene.set_part("block", block.mesh, T_part)
    gs = grasps(block)
    res = reachable(robot, scene, gs, T_part, q_ref=Q_READY)
    (jaw,) = [
        (size - 2 * CONTACT_SHRINK, fx.T_world_fixture @ T)
        for name, size, T in fx.model.boxes_at(fx.model.max_opening)
        if name == "fixed_jaw"
    ]
    through_jaw = np.array(
        [
            boxes_collide(
                [
                    (s, T_part @ g.T_part_tcp @ T)
                    for _, s, T in named_gripper_boxes(
                        cell.gripper, min(g.pregrasp_opening, cell.gripper.max_opening)
                    )
                ],
                [jaw],
            )
            for g in gs
        ]
    )
    assert through_jaw.sum() >= 5
    assert not res.feasible[through_jaw].any()
    reasons = [res.reason[i] for i in np.flatnonzero(through_jaw)]
    assert any("clamp/fixed_jaw" in r for r in reasons)
    # grasps from above the clamp remain
    assert res.feasible[~through_jaw].sum() >= 5


def test_part_out_of_reach_has_no_feasible_grasp(robot, cell, peg):
    scene = CollisionScene(robot, cell)
    T_part = translation([1.38, 0.78, 0.0])
    shoulder = robot.T_world_base[:3, 3]
    # wrist centre at full stretch, plus flange, TCP offset and the part's own size
    reach = np.hypot(0.65 + 0.6, 0.19) + FLANGE_OFFSET + robot.T_flange_tcp[2, 3] + 0.1
    assert np.linalg.norm(T_part[:3, 3] - shoulder) > reach
    res = reachable(robot, scene, grasps(peg), T_part)
    assert not res.feasible.any()
    assert set(res.reason) == {"out of reach or outside the joint limits"}
    assert (res.config == -1).all()
    assert np.all(res.q_target == 0.0)


def test_joint_limits_are_enforced(robot, cell):
    """TCP poses of random configurations drawn from twice the joint ranges: a pose whose
    closed-form solutions all lie outside the limits is never feasible, and every feasible
    answer is inside them."""
    scene = CollisionScene(robot, cell)
    rng = np.random.default_rng(3)
    mid, half = (robot.lower + robot.upper) / 2, (robot.upper - robot.lower) / 2
    Q = rng.uniform(mid - 2 * half, mid + 2 * half, size=(400, 6))
    Q[:, 1] = rng.uniform(-1.2, 0.0, size=400)  # joint 2 often below its -20 deg limit
    T = robot.fk_batch(Q, "tcp")
    gs = GraspSet(tuple(f"g{i}" for i in range(len(T))), T, np.zeros(len(T)), np.zeros(len(T)))
    everything = tuple(scene.obstacle_names)
    res = reachable(robot, scene, gs, np.eye(4), approach=0.0, ignore=everything)
    raw = solve_batch(robot.tcp_to_link6(T), arm=UNLIMITED)
    assert raw.valid.all()
    lim = solve_batch(robot.tcp_to_link6(T))
    none_in_limits = ~lim.valid.any(axis=1)
    assert none_in_limits.sum() >= 20
    assert not res.feasible[none_in_limits].any()
    assert all(
        res.reason[i] == "out of reach or outside the joint limits"
        for i in np.flatnonzero(none_in_limits)
    )
    f = res.feasible
    assert f.sum() >= 100
    assert robot.within_limits(res.q_target[f]).all()
    # infeasible despite an in-limit solution: only through a self-collision
    for i in np.flatnonzero(~f & ~none_in_limits):
        assert "collides" in res.reason[i]


def test_family_nearest_the_reference_is_preferred(robot, cell):
    scene = CollisionScene(robot, cell)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [0.8, 0.1, 0.2]
    sol = solve_batch(robot.tcp_to_link6(T))
    gs = GraspSet(("down",), T[None], np.zeros(1), np.zeros(1))
    free = []
    for k in np.flatnonzero(sol.valid[0]):
        if not scene.collisions(sol.q[0, k])[0]:
            free.append(k)
    assert len(free) >= 2
    for k in free:
        res = reachable(robot, scene, gs, np.eye(4), approach=0.0, q_ref=sol.q[0, k])
        assert res.config[0] == k


def test_approach_point_form_and_bad_approach(robot, cell, peg):
    scene = CollisionScene(robot, cell)
    T_part = translation([0.75, 0.1, 0.0])
    p = np.array([0.75, 0.1, 0.3])
    res = reachable(robot, scene, grasps(peg), T_part, approach=p, q_ref=Q_READY)
    f = np.flatnonzero(res.feasible)
    assert len(f)
    np.testing.assert_allclose(
        robot.fk_batch(res.q_approach[f], "tcp")[:, :3, 3],
        np.broadcast_to(p, (len(f), 3)),
        atol=1e-9,
    )
    with pytest.raises(InvalidValue):
        reachable(robot, scene, grasps(peg), T_part, approach=-0.1)
    with pytest.raises(InvalidValue):
        reachable(robot, scene, grasps(peg), T_part, approach=[0.0, 1.0])


def test_empty_grasp_set(robot, cell):
    scene = CollisionScene(robot, cell)
    res = reachable(robot, scene, [], np.eye(4))
    assert res.ids == () and res.feasible.shape == (0,)


def test_mate_reachable_holds_the_part_and_checks_it(robot, cell, block, peg):
    fx = cell.fixture("clamp")
    scene = CollisionScene(robot, cell)
    lo, _ = block.mesh.bounds
    T_block = fx.T_world_fixture @ translation([0.0, -lo[1] + 0.0005, 0.01 - lo[2]])
    scene.set_part("block", block.mesh, T_block)
    top = float(block.mesh.bounds[1][2])
    T_block_peg = translation([0.0, 0.0, top])  # peg standing on the block's top
    gs = grasps(peg)
    res = mate_reachable(
        robot,
        scene,
        gs,
        T_block,
        T_block_peg,
        [0.0, 0.0, 0.05],
        fixed_name="block",
        held=("peg", peg.mesh),
        q_ref=Q_READY,
    )
    G = GraspSet.of(gs)
    T_tgt = T_block @ T_block_peg @ G.T_part_tcp
    T_app = T_block @ translation([0, 0, 0.05]) @ T_block_peg @ G.T_part_tcp
    _check_feasible_rows(robot, scene, res, T_tgt, T_app, ignore=("part/block",))
    np.testing.assert_allclose(res.opening, np.minimum(G.width, cell.gripper.max_opening))
    assert scene.held is None  # restored
    # a "mate" 15 cm beside a block lying on the table, 2 cm into the table top: the held
    # peg collides with the table at the target; without the held part some grasps (high on
    # the peg, fingers above the table) would pass
    scene.remove_part("block")
    T_fixed = translation([0.75, -0.1, 0.0])
    scene.set_part("block", block.mesh, T_fixed)
    T_into = translation([0.15, 0.0, -0.02])
    args = (robot, scene, gs, T_fixed, T_into, [0.0, 0.0, 0.05])
    loose = mate_reachable(*args, fixed_name="block", q_ref=Q_READY)
    held = mate_reachable(*args, fixed_name="block", held=("peg", peg.mesh), q_ref=Q_READY)
    assert loose.feasible.sum() >= 3
    assert not held.feasible.any()
    assert all(
        held.reason[i] == "held/peg collides with table at the target"
        for i in np.flatnonzero(loose.feasible)
    )
    with pytest.raises(InvalidValue):
        mate_reachable(robot, scene, gs, T_block, T_block_peg, [0.0, 0.05])
