"""The pose id table and same-pose comparison."""

from __future__ import annotations

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.geometry.errors import UnknownName
from iras.geometry.poses import pose_matrix, poses_equal, register_pose, resolve_pose
from iras.geometry.transforms import make_transform, rotz


def test_register_and_look_up():
    T = make_transform(rotz(0.3), [0.5, 0.1, 0.02])
    a = register_pose(T, part="block", prefix="test_pose", key=("test", 1))
    b = register_pose(T, part="block", prefix="test_pose", key=("test", 1))
    c = register_pose(T, part="block", prefix="test_pose", key=("test", 2))
    assert a == b != c
    assert a.startswith("test_pose_")
    assert np.array_equal(pose_matrix(a), T)
    T2, part = resolve_pose(a)
    assert part == "block" and np.array_equal(T2, T)
    with pytest.raises(ValueError):
        pose_matrix(a)[0, 0] = 2.0  # read-only


def test_bad_pose_ids_and_matrices():
    with pytest.raises(UnknownName, match="pose"):
        pose_matrix("no_such_pose")
    with pytest.raises(InvalidValue):
        register_pose(np.eye(3))
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(InvalidValue, match="orthonormal"):
        register_pose(bad)


def test_poses_equal_with_symmetry():
    T = make_transform(rotz(0.3), [0.5, 0.1, 0.02])
    assert poses_equal(T, T.copy())
    moved = T.copy()
    moved[0, 3] += 1e-3
    assert not poses_equal(T, moved)
    flipped = T @ make_transform(rotz(np.pi))
    assert not poses_equal(T, flipped)
    assert poses_equal(T, flipped, symmetries=[rotz(np.pi)], center=np.zeros(3))
