"""Arm motions: refusals (table, limits, bad input) leave the cell unchanged and say why."""

import numpy as np
import pytest

from iras.interfaces.errors import CommandRefused, PathRefused
from iras.kinematics.model import Q_READY

from .scenario import ik_near, tcp


def _down_through_table(cell):
    """A joint goal whose TCP is 5 cm below the table top, in front of the robot."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [0.6, -0.45, -0.05]
    return ik_near(cell, T)[0]


def test_move_through_the_table_is_refused_and_changes_nothing(cell):
    before = cell.world
    n_events = len(cell.events)
    t0 = cell.time
    with pytest.raises(PathRefused) as e:
        cell.move(_down_through_table(cell)[None])
    err = e.value
    assert isinstance(err, CommandRefused)
    assert err.kind == "collision"
    assert err.obstacle == "table" and err.link
    assert err.index > 0 and len(err.config) == 6
    assert "table" in str(err)
    assert cell.world.same_as(before)
    assert cell.time == t0
    ev = cell.events[n_events:]
    assert [x.kind for x in ev] == ["move_refused"]
    assert ev[0].data["kind"] == "collision"


def test_waypoint_outside_joint_limits_is_refused(cell):
    before = cell.world
    q = Q_READY.copy()
    q[2] = cell.robot.upper[2] + 0.05
    with pytest.raises(PathRefused) as e:
        cell.move(np.vstack([Q_READY, Q_READY + 0.01, q]))
    assert e.value.kind == "limit"
    assert e.value.joint == "joint3"
    assert e.value.index == 2
    lo, hi = e.value.limits
    assert hi == pytest.approx(cell.robot.upper[2]) and lo == pytest.approx(cell.robot.lower[2])
    assert cell.world.same_as(before)


@pytest.mark.parametrize(
    "path", [np.zeros((2, 5)), np.full((1, 6), np.nan), np.zeros((0, 6)), [[0, 1, "x", 0, 0, 0]]]
)
def test_malformed_path_is_refused(cell, path):
    before = cell.world
    with pytest.raises(PathRefused) as e:
        cell.move(path)
    assert e.value.kind == "input"
    assert cell.world.same_as(before)


def test_free_move_changes_only_the_arm_and_is_logged(cell):
    before = cell.world
    goal = Q_READY + np.array([0.3, -0.2, 0.1, 0.2, 0.3, -0.4])
    cell.move(np.vstack([Q_READY, goal]))  # first waypoint = current configuration
    w = cell.world
    np.testing.assert_allclose(w.q, goal)
    np.testing.assert_allclose(cell.joint_positions(), goal)
    for n in w.T_world_part:
        np.testing.assert_allclose(w.T_world_part[n], before.T_world_part[n])
    ev = cell.events[-1]
    assert ev.kind == "move" and ev.data["duration"] > 0
    assert cell.time > 0
    np.testing.assert_allclose(tcp(cell), cell.robot.fk(goal, "tcp"))
    assert cell.violations() == []
