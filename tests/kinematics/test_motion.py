"""Joint transfers (direct, lifted, upright) and straight-line approach / retreat moves: every
returned configuration is free, within limits, continuous, and the lines are straight."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from iras.errors import InvalidValue
from iras.geometry import grasps, load_part, placement_transform, stable_pose_classes
from iras.kinematics.collision import CollisionScene
from iras.kinematics.errors import (
    CollisionError,
    DiscontinuousPath,
    NoFreePath,
    NotWithinJointLimits,
)
from iras.kinematics.ik import solve_batch
from iras.kinematics.model import Q_READY
from iras.kinematics.motion import (
    approach_path,
    cartesian_line,
    interpolate_joint_path,
    joint_path,
    lifted_configuration,
    linear_path,
    retreat_path,
)
from iras.kinematics.reach import reachable
from iras.kinematics.tolerances import (
    CARTESIAN_MAX_JOINT_STEP,
    LIFT_Z,
    LINE_REFINE_STEPS,
    PATH_JOINT_RESOLUTION,
)

DOWN = np.diag([1.0, -1.0, -1.0])


def _down_config(robot, xyz, q_ref=None):
    T = np.eye(4)
    T[:3, :3] = DOWN
    T[:3, 3] = xyz
    sol = solve_batch(robot.tcp_to_link6(T), q_ref=q_ref)
    ks = np.flatnonzero(sol.valid[0])
    # the right-arm elbow-up family (k 0/1) is the natural one over the table
    return sol.q[0, ks[0]]


def _assert_free_continuous(scene, Q, opening=0.0, step=PATH_JOINT_RESOLUTION + 1e-9):
    assert scene.robot.within_limits(Q).all()
    assert all(not h for h in scene.collisions(Q, opening))
    assert np.abs(np.diff(Q, axis=0)).max() <= step


@pytest.fixture()
def scene(robot):
    return CollisionScene(robot)


def test_direct_joint_path_when_nothing_is_in_the_way(robot, scene):
    qa = _down_config(robot, [0.7, -0.2, 0.2])
    qb = _down_config(robot, [0.7, 0.2, 0.2], q_ref=qa)
    p = joint_path(scene, qa, qb)
    assert p.kind == "direct"
    np.testing.assert_allclose(p.q[0], qa)
    np.testing.assert_allclose(p.q[-1], qb)
    _assert_free_continuous(scene, p.q)


def test_wall_between_forces_a_lifted_path(robot, scene):
    qa = _down_config(robot, [0.7, -0.2, 0.12])
    qb = _down_config(robot, [0.7, 0.2, 0.12], q_ref=qa)
    wall = trimesh.creation.box([0.5, 0.04, 0.25])
    T = np.eye(4)
    T[:3, 3] = [0.7, 0.0, 0.125]
    scene.set_part("wall", wall, T)
    # the direct interpolation sweeps the gripper through the wall
    direct = np.linspace(qa, qb, 50)
    assert any(scene.collisions(direct))
    p = joint_path(scene, qa, qb)
    assert p.kind in ("lifted", "upright")
    _assert_free_continuous(scene, p.q)
    z = robot.fk_batch(p.q, "tcp")[:, 2, 3]
    assert z.max() >= LIFT_Z - 1e-9
    np.testing.assert_allclose(p.q[-1], qb, atol=1e-12)


def _cage(scene, cx, cy, height, inner=0.2, wall=0.02):
    """Four walls ``height`` m tall around (cx, cy): open only at the top."""
    h = inner / 2 + wall / 2
    for n, (sx, sy, dx, dy) in enumerate(
        [
            (wall, inner + 2 * wall, h, 0),
            (wall, inner + 2 * wall, -h, 0),
            (inner + 2 * wall, wall, 0, h),
            (inner + 2 * wall, wall, 0, -h),
        ]
    ):
        T = np.eye(4)
        T[:3, 3] = [cx + dx, cy + dy, height / 2]
        scene.set_part(f"cage{n}", trimesh.creation.box([sx, sy, height]), T)


def test_goal_in_a_cage_is_entered_from_above_and_refused_without_the_lift(robot, scene):
    qa = _down_config(robot, [0.7, -0.25, 0.12])
    qb = _down_config(robot, [0.9, 0.25, 0.12], q_ref=qa)
    _cage(scene, 0.9, 0.25, 0.3)
    assert scene.collisions(np.array([qa, qb])) == [[], []]
    p = joint_path(scene, qa, qb)
    assert p.kind == "lifted"
    _assert_free_continuous(scene, p.q)
    T = robot.fk_batch(p.waypoints, "tcp")
    np.testing.assert_allclose(T[1:3, 2, 3], LIFT_Z, atol=1e-9)  # raised above both ends
    # with an unreachable lift height only the direct and upright candidates remain, and
    # both sweep the gripper through the cage
    with pytest.raises(NoFreePath) as err:
        joint_path(scene, qa, qb, lift_z=5.0)
    assert [a[0] for a in err.value.attempts] == ["direct", "upright"]
    assert all("cage" in a[1] for a in err.value.attempts)


def test_lift_first_rises_even_when_the_direct_path_is_free(robot, scene):
    qa = _down_config(robot, [0.7, -0.2, 0.12])
    qb = _down_config(robot, [0.7, 0.2, 0.12], q_ref=qa)
    assert joint_path(scene, qa, qb).kind == "direct"
    p = joint_path(scene, qa, qb, lift_first=True)
    assert p.kind == "lifted"
    _assert_free_continuous(scene, p.q)  # the vertical lines are interpolated too
    z = robot.fk_batch(p.q, "tcp")[:, 2, 3]
    assert z.max() >= LIFT_Z - 1e-9
    assert len(np.unique(p.q, axis=0)) == len(p.q)  # no configuration repeated at the corners
    # a floor above the lift height for the move across: through the arm upright instead
    up = joint_path(scene, qa, qb, lift_first=True, safe_z=LIFT_Z + 0.05)
    assert up.kind == "upright"
    _assert_free_continuous(scene, up.q)
    assert np.all(np.isclose(up.q[:, 1:3], Q_READY[1:3]), axis=1).any()


def test_bad_ends_are_refused(robot, scene):
    q_bad = Q_READY.copy()
    q_bad[4] = 2.0
    with pytest.raises(NotWithinJointLimits):
        joint_path(scene, Q_READY, q_bad)
    q_in_table = np.array([0.0, 0.0, -np.pi, 0.0, 0.0, 0.0])
    with pytest.raises(CollisionError):
        joint_path(scene, Q_READY, q_in_table)
    with pytest.raises(InvalidValue):
        joint_path(scene, Q_READY, [0.0] * 5)


def test_lifted_configuration_keeps_family_and_orientation(robot, scene):
    q = _down_config(robot, [0.8, 0.0, 0.1])
    ql = lifted_configuration(scene, q)
    T0, T1 = robot.fk(q), robot.fk(ql)
    np.testing.assert_allclose(T1[:3, :3], T0[:3, :3], atol=1e-9)
    np.testing.assert_allclose(T1[:3, 3], [0.8, 0.0, LIFT_Z], atol=1e-9)
    assert np.abs(ql - q).max() < 1.0
    assert lifted_configuration(scene, Q_READY) is not None


def test_approach_and_retreat_of_a_reachable_grasp(robot, scene):
    block = load_part("block")
    T_part = placement_transform(stable_pose_classes(block)[0], 0.3, (0.75, -0.1))
    scene.set_part("block", block.mesh, T_part)
    res = reachable(robot, scene, grasps(block), T_part, approach=0.1, q_ref=Q_READY)
    i = int(np.flatnonzero(res.feasible)[0])
    qa, qt, op = res.q_approach[i], res.q_target[i], float(res.opening[i])
    Q = approach_path(scene, qa, qt, opening=op)
    np.testing.assert_allclose(Q[0], qa)
    np.testing.assert_allclose(Q[-1], qt)
    _assert_free_continuous(scene, Q, op, step=0.15)
    P = robot.fk_batch(Q, "tcp")[:, :3, 3]
    a, b = P[0], P[-1]
    # every TCP position lies on the segment a-b
    u = (b - a) / np.linalg.norm(b - a)
    off = (P - a) - ((P - a) @ u)[:, None] * u
    assert np.abs(off).max() < 1e-9
    R = retreat_path(scene, qt, 0.1, opening=op)
    np.testing.assert_allclose(robot.fk(R[-1]), robot.fk(qa), atol=1e-9)
    up = retreat_path(scene, qt, 0.05, direction=[0.0, 0.0, 1.0], opening=op)
    np.testing.assert_allclose(
        robot.fk(up[-1])[:3, 3], robot.fk(qt)[:3, 3] + [0, 0, 0.05], atol=1e-9
    )
    with pytest.raises(InvalidValue):
        retreat_path(scene, qt, -0.1)
    with pytest.raises(InvalidValue):
        retreat_path(scene, qt, 0.1, direction=[0.0, 0.0, 0.0])


def test_linear_path_into_an_obstacle_is_refused(robot, scene):
    q = _down_config(robot, [0.8, 0.0, 0.2])
    T = robot.fk(q)
    goal = T.copy()
    goal[2, 3] = -0.05  # fingertips into the table
    with pytest.raises(CollisionError) as err:
        linear_path(scene, q, goal)
    assert err.value.obstacle == "table"
    goal[2, 3] = 0.05
    Q = linear_path(scene, q, goal)
    np.testing.assert_allclose(robot.fk(Q[-1]), goal, atol=1e-9)


def test_every_grasp_reachable_with_its_line_has_a_free_approach_path(robot, scene):
    """reachable(check_line=True) and approach_path agree: the monitor can execute every
    grasp the planner was told is reachable."""
    block = load_part("block")
    T_part = placement_transform(stable_pose_classes(block)[1], 1.0, (0.7, 0.1))
    scene.set_part("block", block.mesh, T_part)
    res = reachable(
        robot, scene, grasps(block), T_part, approach=0.08, q_ref=Q_READY, check_line=True
    )
    f = np.flatnonzero(res.feasible)
    assert len(f) >= 5
    for i in f:
        Q = approach_path(scene, res.q_approach[i], res.q_target[i], opening=res.opening[i])
        np.testing.assert_allclose(Q[-1], res.q_target[i])


def test_interpolation_resolution_and_bad_input():
    W = interpolate_joint_path([np.zeros(6), np.full(6, 0.1)], resolution=0.03)
    assert len(W) == 5
    np.testing.assert_allclose(W[0], 0.0)
    np.testing.assert_allclose(W[-1], 0.1)
    with pytest.raises(InvalidValue):
        interpolate_joint_path([np.zeros(5)])
    with pytest.raises(InvalidValue):
        interpolate_joint_path([np.zeros(6), np.full(6, np.nan)])


def test_cartesian_line_is_straight_and_stays_in_family(robot):
    T0 = np.eye(4)
    T0[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T0[:3, 3] = [0.8, 0.1, 0.25]
    sol = solve_batch(robot.tcp_to_link6(T0))
    k = int(np.flatnonzero(sol.valid[0])[0])
    q0 = sol.q[0, k]
    T1 = T0.copy()
    T1[2, 3] = 0.05
    Q = cartesian_line(robot, q0, T1)
    P = robot.fk_batch(Q, "tcp")
    np.testing.assert_allclose(P[:, :2, 3], np.broadcast_to(T0[:2, 3], (len(Q), 2)), atol=1e-9)
    np.testing.assert_allclose(P[-1], T1, atol=1e-9)
    np.testing.assert_allclose(P[:, :3, :3], np.broadcast_to(T0[:3, :3], (len(Q), 3, 3)), atol=1e-9)
    assert np.all(np.diff(P[:, 2, 3]) < 0)
    # a line out of the workspace is refused
    T2 = T0.copy()
    T2[:3, 3] = [2.5, 0.0, 0.25]
    with pytest.raises(DiscontinuousPath):
        cartesian_line(robot, q0, T2)


def test_cartesian_line_follows_fast_joints_through_finer_poses_but_not_a_wrist_flip(robot):
    q0 = np.array([0.3, 1.2, -1.2, 0.2, 0.8, 0.1])
    T0 = robot.fk(q0, "tcp")
    T1 = T0.copy()
    T1[1, 3] += 0.1
    # one 10 cm step moves joint 4 by about 0.4 rad, more than a step may: the line is
    # followed through LINE_REFINE_STEPS finer poses, each within the step
    Q = cartesian_line(robot, q0, T1, step=1.0, rot_step=10.0)
    assert len(Q) == LINE_REFINE_STEPS + 1
    assert np.abs(np.diff(Q, axis=0)).max() <= CARTESIAN_MAX_JOINT_STEP
    assert np.abs(Q[-1] - q0).max() > 2 * CARTESIAN_MAX_JOINT_STEP
    P = robot.fk_batch(Q, "tcp")
    np.testing.assert_allclose(
        P[:, [0, 2], 3], np.broadcast_to(T0[[0, 2], 3], (len(Q), 2)), atol=1e-9
    )
    np.testing.assert_allclose(P[:, :3, :3], np.broadcast_to(T0[:3, :3], (len(Q), 3, 3)), atol=1e-9)
    assert np.all(np.diff(P[:, 1, 3]) > 0)
    np.testing.assert_allclose(P[-1], T1, atol=1e-9)
    # joint 5 through zero in one family turns joints 4 and 6 by half a turn at once: no
    # subdivision makes that continuous
    q_flip = q0.copy()
    q_flip[4] = 0.1
    q_end = q_flip.copy()
    q_end[4] = -0.1
    with pytest.raises(DiscontinuousPath, match="would jump"):
        cartesian_line(robot, q_flip, robot.fk(q_end, "tcp"))
