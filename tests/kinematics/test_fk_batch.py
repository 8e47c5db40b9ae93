"""Vectorized forward kinematics: every frame agrees with Pinocchio, and the collision scene's
verdicts are the same as with Pinocchio forward kinematics per configuration."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from iras.errors import InvalidValue
from iras.geometry import load_part
from iras.kinematics.collision import BATCH_FK_MIN_K, CollisionScene
from iras.kinematics.fk_batch import BatchFK


def _pinocchio_frames(model, Q, fids):
    data = model.createData()
    out = np.empty((len(Q), len(fids), 4, 4))
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        for i, f in enumerate(fids):
            out[k, i] = data.oMf[f].homogeneous
    return out


def test_every_frame_agrees_with_pinocchio(robot):
    rng = np.random.default_rng(11)
    Q = rng.uniform(robot.lower, robot.upper, size=(2000, 6))
    fids = list(range(len(robot.model.frames)))  # all frames, joints and fixed ones
    got = BatchFK(robot.model, fids).frames(Q)
    want = _pinocchio_frames(robot.model, Q, fids)
    assert got.shape == (2000, len(fids), 4, 4)
    assert np.abs(got[..., :3, 3] - want[..., :3, 3]).max() <= 1e-12
    assert np.abs(got[..., :3, :3] - want[..., :3, :3]).max() <= 1e-12
    assert np.array_equal(got[..., 3, :], want[..., 3, :])


def test_unaligned_revolute_axis_agrees_with_pinocchio():
    model = pin.Model()
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    M = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 1.1), np.array([0.1, 0.2, 0.3]))
    j1 = model.addJoint(0, pin.JointModelRevoluteUnaligned(axis), M, "j1")
    j2 = model.addJoint(j1, pin.JointModelRY(), M, "j2")
    j3 = model.addJoint(j2, pin.JointModelRX(), M, "j3")
    model.addFrame(pin.Frame("tip", j3, 0, M, pin.FrameType.OP_FRAME))
    Q = np.random.default_rng(3).uniform(-np.pi, np.pi, size=(200, 3))
    fids = list(range(len(model.frames)))
    got = BatchFK(model, fids).frames(Q)
    assert np.abs(got - _pinocchio_frames(model, Q, fids)).max() <= 1e-12


def test_unsupported_joint_and_bad_batch_shape_are_refused(robot):
    model = pin.Model()
    model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slide")
    with pytest.raises(InvalidValue):
        BatchFK(model, [0])
    with pytest.raises(InvalidValue):
        BatchFK(robot.model, [0]).frames(np.zeros((3, 5)))


def test_scene_frames_and_verdicts_match_pinocchio_reference(robot):
    scene = CollisionScene(robot)
    T = np.eye(4)
    T[:3, 3] = [0.75, 0.0, 0.0]
    scene.set_part("peg", load_part("peg").mesh, T)
    scene.hold("block", load_part("block").mesh, np.eye(4))
    rng = np.random.default_rng(5)
    Q = rng.uniform(robot.lower, robot.upper, size=(500, 6))
    Q[:, 1] = rng.uniform(-0.35, 0.8, size=500)  # mostly low, reaching over the table
    assert len(Q) >= BATCH_FK_MIN_K
    ref = scene._frames_pinocchio(Q)
    assert np.abs(scene._frames_batch(Q) - ref).max() <= 1e-12
    got = scene.collisions(Q, opening=0.04, first_only=False)
    # reference: the same scene with Pinocchio frames for each configuration alone
    want = [scene.collisions(q[None], opening=0.04, first_only=False)[0] for q in Q]
    assert [sorted(g) for g in got] == [sorted(w) for w in want]
    assert sum(bool(w) for w in want) > 20
    assert sum(any(h[0] == "held/block" for h in w) for w in want) > 10


def test_world_poses_are_the_model_poses_moved_by_the_base(robot):
    Q = np.random.default_rng(8).uniform(robot.lower, robot.upper, size=(300, 6))
    fk = BatchFK(robot.model, list(robot.frame_ids.values()))
    got = fk.frames(Q, robot.T_world_base)
    assert np.abs(got - robot.T_world_base @ fk.frames(Q)).max() <= 1e-12
