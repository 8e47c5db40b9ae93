"""Bad numbers into the placement, pose and grasp functions raise an InvalidValue that
names the input and its owner (never a raw numpy or math error, never a NaN result)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.geometry import (
    canonicalize,
    classify_orientation,
    grasp_is_free,
    grasps,
    mated_pose,
    mated_world_pose,
    placement_transform,
    placement_yaws,
    pose_class,
    world_tcp,
)
from iras.geometry.grasps import table_free_mask

NAN, INF = float("nan"), float("inf")


def _T_with(i, j, value):
    T = np.eye(4)
    T[i, j] = value
    return T


def test_placement_transform_and_yaws(block):
    cls = pose_class(block, "block_bottom")
    for yaw, xy, what in (
        (NAN, (0, 0), "yaw"),
        (INF, (0, 0), "yaw"),
        (0.0, (NAN, 0), "x"),
        (0.0, (0, INF), "y"),
        (0.0, (1,), "xy"),
        ("a", (0, 0), "yaw"),
    ):
        with pytest.raises(InvalidValue, match=f"placement {what} of block_bottom"):
            placement_transform(cls, yaw, xy)
    for step in (0.0, -0.1, NAN):
        with pytest.raises(InvalidValue, match="yaw step of block_bottom"):
            placement_yaws(block, cls, step)
    assert np.isfinite(placement_transform(cls, math.pi / 3, (0.5, 0.2))).all()


def test_orientations_and_poses(block):
    R = np.eye(3)
    R[0, 0] = NAN
    with pytest.raises(InvalidValue, match=r"orientation R_world_part of block.*NaN"):
        classify_orientation(block, R)
    with pytest.raises(InvalidValue, match="orthonormal"):
        classify_orientation(block, 1.5 * np.eye(3))
    for T, why in (
        (_T_with(0, 3, NAN), "NaN"),
        (_T_with(3, 0, 1.0), "last row"),
        (np.eye(3), "shape"),
    ):
        with pytest.raises(InvalidValue, match=f"pose T_world_part of block.*{why}"):
            canonicalize(block, T)


def test_grasp_and_mate_poses(block):
    g = grasps(block)[0]
    bad = _T_with(1, 3, NAN)
    with pytest.raises(InvalidValue, match=f"T_world_part for grasp {g.id}"):
        world_tcp(g, bad)
    with pytest.raises(InvalidValue, match=f"retreat from grasp {g.id}"):
        world_tcp(g, np.eye(4), NAN)
    with pytest.raises(InvalidValue, match=f"T_world_part for grasp {g.id}"):
        grasp_is_free(g, bad)
    with pytest.raises(InvalidValue, match="T_world_part of the grasped part"):
        table_free_mask([g], bad)
    m = mated_pose("peg_in_block_hole")
    with pytest.raises(InvalidValue, match="T_world_other of mate peg_in_block_hole"):
        mated_world_pose(m, bad)
    with pytest.raises(InvalidValue, match="retreat from mate"):
        mated_world_pose(m, np.eye(4), INF)
    # good input still works, and the result is a fresh array
    T = world_tcp(g, np.eye(4), 0.05)
    assert np.allclose(T[:3, 3], g.T_part_tcp[:3, 3] - 0.05 * g.T_part_tcp[:3, 2])
