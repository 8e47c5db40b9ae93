"""Collision checking of the arm, gripper and held part against the cell: known colliding and
free configurations, the AABB prefilter against brute-force fcl, limits and paths."""

from __future__ import annotations

import fcl
import numpy as np
import pytest
import trimesh

from iras.errors import InvalidValue
from iras.geometry import load_cell, load_part
from iras.kinematics.collision import CollisionScene
from iras.kinematics.errors import CollisionError, NotWithinJointLimits
from iras.kinematics.ik import solve_batch
from iras.kinematics.model import Q_READY
from iras.kinematics.tolerances import PATH_JOINT_RESOLUTION

#: Upper arm horizontal along +x (elbow over the table at x = 0.65 m), forearm straight down:
#: the wrist centre is 0.6 m below the shoulder (z = -0.05 m), under the table top.
Q_FOREARM_IN_TABLE = np.array([0.0, 0.0, -np.pi, 0.0, 0.0, 0.0])
#: The same, upper arm raised 0.5 rad: the fingertips stay above the table.
Q_FOREARM_ABOVE_TABLE = np.array([0.0, 0.5, -np.pi, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def scene(robot):
    return CollisionScene(robot)


@pytest.fixture(scope="module")
def cell():
    return load_cell()


def test_ready_configuration_is_free(scene):
    assert scene.collisions(Q_READY) == [[]]
    assert not scene.in_collision(Q_READY)


def test_forearm_pointing_into_the_table_collides(robot, scene):
    T_wrist = robot.fk(Q_FOREARM_IN_TABLE, "link6")
    assert T_wrist[2, 3] < 0.0  # the premise: the wrist centre is under the table top
    hits = scene.collisions(Q_FOREARM_IN_TABLE, first_only=False)[0]
    assert ("link4/forearm_end", "table") in hits
    assert all(obstacle == "table" for _, obstacle in hits)
    with pytest.raises(CollisionError) as err:
        scene.check(Q_FOREARM_IN_TABLE)
    assert err.value.obstacle == "table"


def test_raised_forearm_is_free_and_a_lower_one_touches_with_the_gripper(robot, scene):
    assert robot.fk(Q_FOREARM_ABOVE_TABLE, "tcp")[2, 3] > 0.05
    assert scene.collisions(Q_FOREARM_ABOVE_TABLE) == [[]]
    q = Q_FOREARM_ABOVE_TABLE.copy()
    q[1] = 0.3  # TCP at z = -0.08 m: the gripper is in the table, the forearm is not
    assert robot.fk(q, "tcp")[2, 3] < 0.0
    hits = scene.collisions(q, first_only=False)[0]
    assert hits and all(obj.startswith("gripper/") and obs == "table" for obj, obs in hits)


def test_fingertips_on_the_table_top_touch_but_do_not_collide(robot, scene, cell):
    """Gripper pointing straight down with the fingertips exactly at z = 0 (contact), then
    1 mm lower (collision): the table check is exact to the contact shrink."""
    tip = cell.gripper.finger_z_min + cell.gripper.finger_size[2] - cell.gripper.T_flange_tcp[2, 3]
    for dz, expect in ((0.0, False), (-0.001, True), (0.001, False)):
        T = np.eye(4)
        T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # z of the TCP down
        T[:3, 3] = [0.8, -0.1, tip + dz]
        sol = solve_batch(robot.tcp_to_link6(T))
        q = sol.q[0][sol.valid[0]][0]
        np.testing.assert_allclose(robot.fk(q, "tcp"), T, atol=1e-9)
        hits = scene.collisions(q, first_only=False)[0]
        assert bool(hits) == expect, (dz, hits)
        if expect:
            assert {h[1] for h in hits} == {"table"}
            assert {h[0] for h in hits} <= {"gripper/finger_pos", "gripper/finger_neg"}


def test_gripper_folded_back_onto_the_trunk_collides_with_it_and_the_pedestal(robot, scene):
    # upper arm pointing down behind the shoulder, forearm folded up, wrist turned back
    q = np.array([1.56, 3.35, 0.75, -3.21, -1.33, 1.27])
    assert robot.within_limits(q)
    hits = scene.collisions(q, first_only=False)[0]
    assert ("link1/trunk", "gripper/palm") in hits  # self-collision, reported object/object
    assert ("gripper/palm", "pedestal") in hits
    # the trunk stands on the pedestal: that pair is never reported
    assert ("link1/trunk", "pedestal") not in hits


def _brute_force(scene, Q, opening):
    """All colliding (object, obstacle) pairs by fcl without any prefilter."""
    T = scene._shape_poses(np.full(len(Q), opening), None, Q=Q)
    names, _, _, objs, allowed, _ = scene._obstacle_arrays()
    out = []
    for k in range(len(Q)):
        hits = set()
        for s, shape in enumerate(scene._shapes):
            o = fcl.CollisionObject(shape.geom, fcl.Transform(T[k, s, :3, :3], T[k, s, :3, 3]))
            for j, name in enumerate(names):
                if allowed[s, j] and fcl.collide(
                    o, objs[j], fcl.CollisionRequest(), fcl.CollisionResult()
                ):
                    hits.add((shape.name, name))
        out.append(hits)
    return out


def test_aabb_prefilter_misses_no_collision(robot, cell):
    """Random configurations near the table: the batched check (AABB prefilter + fcl) finds
    exactly the pairs that brute-force fcl finds."""
    scene = CollisionScene(robot)
    peg = load_part("peg")
    T = np.eye(4)
    T[:3, 3] = [0.75, 0.0, 0.0]
    scene.set_part("peg", peg.mesh, T)
    rng = np.random.default_rng(7)
    Q = rng.uniform(robot.lower, robot.upper, size=(300, 6))
    Q[:, 1] = rng.uniform(-0.35, 0.8, size=300)  # mostly low, reaching over the table
    got = scene.collisions(Q, opening=0.04, first_only=False)
    want = _brute_force(scene, Q, 0.04)
    world = [{h for h in g if h[1] in scene.obstacle_names} for g in got]
    assert world == want
    assert sum(bool(w) for w in want) > 20  # the sample does exercise collisions
    # with a held part (a mesh: its bounding box is not tight, no shortcut may apply)
    scene.hold("block", load_part("block").mesh, np.eye(4))
    got = scene.collisions(Q, opening=0.04, first_only=False)
    want = _brute_force(scene, Q, 0.04)
    assert [{h for h in g if h[1] in scene.obstacle_names} for g in got] == want
    assert sum(any(h[0] == "held/block" for h in w) for w in want) > 10


def test_tool_collisions_agree_with_full_collisions(robot, scene):
    rng = np.random.default_rng(11)
    Q = rng.uniform(robot.lower, robot.upper, size=(200, 6))
    Q[:, 1] = rng.uniform(-0.35, 0.8, size=200)
    full = scene.collisions(Q, first_only=False)
    T_tcp = robot.fk_batch(Q, "tcp")
    tool = scene.tool_collisions(T_tcp, first_only=False)
    tool_names = {n for n in scene.object_names if n.startswith(("gripper/", "link6/"))}
    for f, t in zip(full, tool, strict=True):
        assert {h for h in f if h[0] in tool_names and h[1] in scene.obstacle_names} == set(t)


def test_part_on_the_table_collides_with_the_gripper_and_can_be_ignored(robot, cell):
    scene = CollisionScene(robot)
    box = trimesh.creation.box([0.04, 0.04, 0.04])
    box.apply_translation([0, 0, 0.02])
    T_part = np.eye(4)
    T_part[:3, 3] = [0.8, -0.1, 0.0]
    # gripper down, closed, TCP 1 cm into the top of the cube
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [0.8, -0.1, 0.03]
    sol = solve_batch(robot.tcp_to_link6(T))
    q = sol.q[0][sol.valid[0]][0]
    assert scene.collisions(q) == [[]]
    scene.set_part("cube", box, T_part)
    hits = scene.collisions(q, first_only=False)[0]
    assert hits and {h[1] for h in hits} == {"part/cube"}
    assert scene.collisions(q, ignore=("part/cube",)) == [[]]
    # jaws opened wider than the cube straddle it: the fingers clear it, the palm is above
    assert scene.collisions(q, opening=0.06) == [[]]
    assert scene.collisions(q, opening=0.035)[0]  # fingers at +-0.0175..0.0295 m hit it
    scene.remove_part("cube")
    assert scene.collisions(q) == [[]]


def test_fixture_opening_moves_the_jaw(robot, cell):
    scene = CollisionScene(robot, fixture_openings={"clamp": 0.0})
    fx = cell.fixture("clamp")
    # closed fingertips (y 0.002 .. 0.026 m, fixture) pointing down, 2 cm above the table: inside the
    # moving jaw when the clamp is closed, in the gap between the jaws when it is open
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    tip = cell.gripper.finger_z_min + cell.gripper.finger_size[2] - cell.gripper.T_flange_tcp[2, 3]
    p = fx.T_world_fixture @ np.array([0.0, 0.014, 0.02 + tip, 1.0])
    T[:3, 3] = p[:3]
    sol = solve_batch(robot.tcp_to_link6(T))
    q = sol.q[0][sol.valid[0]][0]
    hits = scene.collisions(q, first_only=False)[0]
    assert {h[1] for h in hits} == {"clamp/moving_jaw"}
    scene.set_fixture_opening("clamp", fx.model.max_opening)
    assert scene.collisions(q, first_only=False) == [[]]
    with pytest.raises(InvalidValue):
        scene.set_fixture_opening("clamp", fx.model.max_opening + 0.01)


def test_held_part_collides_and_may_touch_what_it_is_set_down_on(robot):
    scene = CollisionScene(robot)
    box = trimesh.creation.box([0.04, 0.04, 0.04])
    T_tcp_part = np.eye(4)
    T_tcp_part[2, 3] = 0.0  # the cube's centre at the TCP
    scene.hold("cube", box, T_tcp_part)
    assert "held/cube" in scene.object_names
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [0.8, -0.1, 0.01]  # cube bottom 1 cm into the table, fingers above it
    sol = solve_batch(robot.tcp_to_link6(T))
    q = sol.q[0][sol.valid[0]][0]
    hits = scene.collisions(q, opening=0.04, first_only=False)[0]
    assert ("held/cube", "table") in hits
    assert (
        scene.collisions(q, opening=0.04, held_ignore=("table",))[0]
        == [h for h in hits if h[0] != "held/cube"][:1]
    )
    scene.release()
    assert "held/cube" not in scene.object_names


def test_joint_path_limits_and_collisions(robot, scene):
    with pytest.raises(NotWithinJointLimits) as err:
        q = Q_READY.copy()
        q[4] = np.radians(110.0)
        scene.check_joint_path([Q_READY, q])
    assert err.value.joint == "joint5"
    # from the free raised pose down through the table and back up: collides in between
    q_mid = Q_FOREARM_IN_TABLE
    a, b = Q_FOREARM_ABOVE_TABLE.copy(), Q_FOREARM_ABOVE_TABLE.copy()
    a[0], b[0] = -0.2, 0.2
    W = scene.check_joint_path([Q_READY, a])
    assert np.abs(np.diff(W, axis=0)).max() <= PATH_JOINT_RESOLUTION + 1e-12
    with pytest.raises(CollisionError) as cerr:
        scene.check_joint_path([a, q_mid, b])
    assert cerr.value.obstacle == "table"


def test_shapes_ride_on_pinocchio_link_frames(robot, scene, random_q):
    """The scene's frame placement (joint placements + fixed TCP) equals Pinocchio's frame
    placements of the same links."""
    Q = random_q[:50]
    F = scene._frames_batch(Q)
    for k, q in enumerate(Q):
        want = robot.fk_frames(q, tuple(scene._frames))
        np.testing.assert_allclose(F[k], np.array(want), atol=1e-12)
