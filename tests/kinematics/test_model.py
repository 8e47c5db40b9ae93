"""The shipped URDF, loaded by Pinocchio, is the DH table of the model module."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from iras.kinematics.errors import NotWithinJointLimits
from iras.kinematics.model import (
    FLANGE_OFFSET,
    JOINT_LOWER,
    JOINT_NAMES,
    JOINT_UPPER,
    Q_READY,
    dh_fk,
    pose_from_xyz_rpy,
    urdf_text,
)


def test_urdf_fk_equals_dh_table(robot, random_q):
    T_pin = robot.fk_batch(random_q, "link6")
    T_dh = robot.T_world_base @ dh_fk(random_q)
    np.testing.assert_allclose(T_pin, T_dh, atol=1e-12)


def test_urdf_limits_are_the_model_limits(robot):
    np.testing.assert_allclose(robot.lower, JOINT_LOWER, atol=1e-15)
    np.testing.assert_allclose(robot.upper, JOINT_UPPER, atol=1e-15)
    root = ET.fromstring(urdf_text())
    names = [j.get("name") for j in root.iter("joint") if j.get("type") == "revolute"]
    assert tuple(names) == JOINT_NAMES


def test_flange_and_tcp_frames(robot, random_q):
    for q in random_q[:50]:
        T6 = robot.fk(q, "link6")
        Tf = robot.fk(q, "flange")
        Tt = robot.fk(q, "tcp")
        np.testing.assert_allclose(Tf[:3, 3], T6[:3, 3] + FLANGE_OFFSET * T6[:3, 2], atol=1e-12)
        np.testing.assert_allclose(Tt, Tf @ robot.T_flange_tcp, atol=1e-12)


def test_cell_places_the_base_at_shoulder_height(robot):
    cell_base = pose_from_xyz_rpy({"xyz": [0.0, 0.0, 0.55], "rpy": [0.0, 0.0, 0.0]})
    np.testing.assert_allclose(robot.T_world_base, cell_base)
    # shoulder (joint 2 axis) at the base origin, whatever joint 1 does
    for q1 in (-2.0, 0.0, 1.0):
        T1 = robot.fk_frames(np.array([q1, 0, 0, 0, 0, 0]), ("link2",))[0]
        np.testing.assert_allclose(T1[:3, 3], [0.0, 0.0, 0.55], atol=1e-12)


def test_zero_and_ready_postures(robot):
    # q = 0: upper arm along x (0.65 m), shoulder offset d3 = 0.19 m along -y, forearm up 0.6 m
    np.testing.assert_allclose(
        robot.fk(np.zeros(6), "link6")[:3, 3], [0.65, -0.19, 1.15], atol=1e-12
    )
    # ready: arm straight up, wrist centre 1.25 m above the shoulder
    np.testing.assert_allclose(robot.fk(Q_READY, "link6")[:3, 3], [0.0, -0.19, 1.80], atol=1e-12)


def test_check_limits_names_the_joint(robot):
    q = Q_READY.copy()
    robot.check_limits(q)
    q[4] = np.radians(101.0)
    with pytest.raises(NotWithinJointLimits) as info:
        robot.check_limits(q)
    assert info.value.joint == "joint5"
    assert info.value.upper == pytest.approx(np.radians(100.0))
    assert not robot.within_limits(q)
    assert robot.within_limits(Q_READY)
