"""``move`` and the episode checks look at a path at one resolution: a grazing contact that
the checks would find, ``move`` refuses."""

import math

import numpy as np
import pytest

from iras.geometry.transforms import make_transform
from iras.interfaces.errors import PathRefused
from iras.kinematics.collision import CollisionScene
from iras.kinematics.motion import densify
from iras.sim.tolerances import PATH_RESOLUTION

from .scenario import ik_near, joint_move, make_cell


def _tilted_tcp(z):
    c, s = math.cos(0.5), math.sin(0.5)
    R = np.diag([1.0, -1.0, -1.0]) @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    return make_transform(R, [0.55, 0.35, z])


def _grazing_wrist_turn(cell):
    """A configuration ``q`` and a wrist angle ``c`` such that turning joint 6 through
    ``q + c`` drags a finger tip through the table only over an interval of about 0.007 rad
    (tilted gripper, finger corner on a circle whose lowest point just dips in)."""
    scene = CollisionScene(cell.robot, cell.cell)
    opening = cell.world.gripper_opening

    def q_at(z):
        return ik_near(cell, _tilted_tcp(z))[0]

    def hits(q, th):
        Q = np.repeat(q[None], len(th), axis=0)
        Q[:, 5] += th
        return np.array([bool(h) for h in scene.collisions(Q, opening)])

    coarse = np.arange(0.0, 0.6, 2e-3)  # one of the two symmetric dips
    lo, hi = 0.0, 0.1  # the finger reaches the table at some wrist angle below lo
    assert hits(q_at(lo), coarse).any() and not hits(q_at(hi), coarse).any()
    for _ in range(25):
        m = (lo + hi) / 2
        lo, hi = (m, hi) if hits(q_at(m), coarse).any() else (lo, m)
    th = np.arange(0.0, 0.6, 1e-4)
    lo, hi = lo - 1e-3, hi  # wide contact at lo, none at hi: bisect on the contact's width
    for _ in range(40):
        m = (lo + hi) / 2
        q = q_at(m)
        h = hits(q, th)
        width = h.sum() * 1e-4
        if 0.0065 <= width <= 0.0085:
            break
        lo, hi = (m, hi) if width > 0.0085 else (lo, m)
    assert 0.0065 <= width <= 0.0085, width
    # one interval, not two
    assert np.ptp(th[h]) < width + 2e-4
    c = float(th[h].mean())
    return q, c


def test_path_resolution_is_fine_enough():
    assert PATH_RESOLUTION <= 0.005


def test_a_grazing_contact_between_coarse_samples_is_refused_by_move():
    cell = make_cell()
    q, c = _grazing_wrist_turn(cell)
    start, end = q.copy(), q.copy()
    start[5] += c - 0.055
    end[5] += c + 0.055  # at 0.01 rad the samples fall at c +- 0.005, both clear
    joint_move(cell, start)
    with pytest.raises(PathRefused) as e:
        cell.move(end[None])
    assert e.value.kind == "collision" and "table" in str(e.value)
    np.testing.assert_allclose(cell.joint_positions(), start)
    assert cell.violations() == []


def test_the_checks_see_the_configurations_move_checked():
    cell = make_cell()
    q = cell.joint_positions()
    goal = q + np.array([0.2, -0.1, 0.05, 0.3, 0.0, -0.2])
    cell.move(goal[None])
    Q = cell._sim.records[-1].Q
    assert np.max(np.abs(np.diff(Q, axis=0))) <= PATH_RESOLUTION + 1e-12
    assert densify(Q, PATH_RESOLUTION) is Q or np.array_equal(densify(Q, PATH_RESOLUTION), Q)
    assert cell.violations() == []
