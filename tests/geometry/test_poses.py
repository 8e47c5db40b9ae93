"""The pose id table and same-pose comparison."""

from __future__ import annotations

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.geometry.errors import UnknownName
from iras.geometry.poses import (
    adopt_pose,
    pose_id,
    pose_matrix,
    poses_equal,
    register_pose,
    resolve_pose,
)
from iras.geometry.transforms import make_transform, rotz


def test_register_and_look_up():
    T = make_transform(rotz(0.3), [0.5, 0.1, 0.02])
    a = register_pose(T, part="block", prefix="test_pose", key=("test", 1))
    b = register_pose(T, part="block", prefix="test_pose", key=("test", 1))
    c = register_pose(T, part="block", prefix="test_pose", key=("test", 2))
    # ids are content-addressed: the same pose (and part, kind, prefix) is the same id
    assert a == b == c == pose_id("test_pose", T, "block", "pose")
    assert a.startswith("test_pose_") and len(a) == len("test_pose_") + 10
    moved = make_transform(rotz(0.3), [0.5, 0.1, 0.021])
    assert register_pose(moved, part="block", prefix="test_pose") != a
    assert register_pose(T, part="peg", prefix="test_pose") != a
    assert register_pose(T, part="block", prefix="test_pose", kind="placed") != a
    # below the id's resolution (0.1 um) a pose is the same; -0.0 is 0.0
    nudged = T.copy()
    nudged[0, 3] += 1e-9
    assert pose_id("test_pose", nudged, "block") == a
    assert np.array_equal(pose_matrix(a), T)
    T2, part = resolve_pose(a)
    assert part == "block" and np.array_equal(T2, T)
    with pytest.raises(ValueError):
        pose_matrix(a)[0, 0] = 2.0  # read-only


def test_a_pose_named_in_another_process_is_adopted_under_its_id():
    """What a cached plan needs: the id is a function of the content, checked on adoption."""
    T = make_transform(rotz(-1.1), [0.7, -0.2, 0.0])
    pid = pose_id("tm_adopt_clamp", T, "block", "placed")
    assert adopt_pose(pid, T.tolist(), "block", "placed")
    assert np.allclose(pose_matrix(pid), T)
    assert resolve_pose(pid)[1] == "block"
    other = make_transform(rotz(-1.0), [0.7, -0.2, 0.0])
    assert not adopt_pose(pose_id("tm_adopt_clamp", other, "block", "placed"), T, "block", "placed")
    assert not adopt_pose("tm_adopt_clamp_0000000000", T, "block", "placed")
    assert not adopt_pose("noprefix", T)
    bad = np.eye(4)
    bad[0, 0] = 2.0
    assert not adopt_pose(pid, bad, "block", "placed")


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
