"""Vectorized forward kinematics of a serial Pinocchio model over a batch of configurations.

Built once from a loaded ``pin.Model``: each joint's placement in its parent joint
(``model.jointPlacements``), its revolute axis (``JointModelRX/RY/RZ`` or
``JointModelRevoluteUnaligned``) and configuration index, and the fixed placements of the
requested frames in their parent joints (``model.frames[i].placement``). Nothing is
hard-coded: a change of the URDF changes the result. Evaluation is one batched matrix
product per joint over the whole batch ``(K, 4, 4)`` plus an in-place rotation of two
columns by the joint angle, then one product per frame.

Frames: every pose is ``T_model_frame`` (the Pinocchio model's world, i.e. the robot base
frame of the URDF); lengths in metres, angles in radians.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from iras.errors import InvalidValue
from iras.types import FloatArray

#: column pairs (a, b) a revolute joint about x, y, z mixes: R = [.. c*e_a + s*e_b ..]
_AXIS_COLUMNS = {"JointModelRX": (1, 2), "JointModelRY": (2, 0), "JointModelRZ": (0, 1)}


def _homogeneous(se3) -> FloatArray:
    return np.array(se3.homogeneous, dtype=float)


class BatchFK:
    """Forward kinematics of chosen frames of a Pinocchio model, batched in numpy.

    Args:
        model: a ``pin.Model`` whose joints (other than the universe) are all single-DoF
            revolute joints (aligned or unaligned).
        frame_ids: Pinocchio frame ids to return, in this order.

    Raises:
        InvalidValue: a joint type this evaluator does not support.
    """

    def __init__(self, model, frame_ids: Sequence[int]):
        self.nq = int(model.nq)
        self._joints: list[
            tuple[int, FloatArray, int, tuple[int, int] | None, FloatArray | None]
        ] = []
        for j in range(1, model.njoints):
            jm = model.joints[j]
            kind = jm.shortname()
            placement = _homogeneous(model.jointPlacements[j])
            if kind in _AXIS_COLUMNS:
                cols, axis = _AXIS_COLUMNS[kind], None
            elif kind == "JointModelRevoluteUnaligned":
                cols, axis = None, np.array(jm.extract().axis, dtype=float).ravel()
            else:
                raise InvalidValue("joint type", kind, "BatchFK supports revolute joints only")
            self._joints.append((int(model.parents[j]), placement, int(jm.idx_q), cols, axis))
        self._frames: list[tuple[int, FloatArray | None]] = []
        for f in frame_ids:
            placement = _homogeneous(model.frames[f].placement)
            identity = np.array_equal(placement, np.eye(4))
            self._frames.append((int(model.frames[f].parentJoint), None if identity else placement))

    def joint_poses(
        self, Q: FloatArray, T_world_model: FloatArray | None = None
    ) -> list[FloatArray]:
        """Poses ``oMi`` (K, 4, 4) of every joint (index 0 the universe), in the model frame,
        or in the world when the model's pose ``T_world_model`` (4, 4) is given."""
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.nq:
            raise InvalidValue("configuration batch shape", Q.shape, f"must be (K, {self.nq})")
        K = len(Q)
        root = np.eye(4) if T_world_model is None else np.asarray(T_world_model, dtype=float)
        oMi: list[FloatArray] = [np.broadcast_to(root, (K, 4, 4))]
        for parent, placement, iq, cols, axis in self._joints:
            # (K, 4, 4), a new array; a child of the universe needs no batched product
            if parent == 0:
                T = np.repeat((root @ placement)[None], K, axis=0)
            else:
                T = oMi[parent] @ placement
            c, s = np.cos(Q[:, iq]), np.sin(Q[:, iq])
            if cols is not None:
                a, b = cols
                Ta, Tb = T[:, :3, a].copy(), T[:, :3, b]
                T[:, :3, a] = c[:, None] * Ta + s[:, None] * Tb
                T[:, :3, b] = c[:, None] * Tb - s[:, None] * Ta
            else:
                R = _axis_angle(axis, c, s)
                T[:, :3, :3] = T[:, :3, :3] @ R
            oMi.append(T)
        return oMi

    def frames(self, Q: FloatArray, T_world_model: FloatArray | None = None) -> FloatArray:
        """Poses (K, F, 4, 4) of the frames given at construction, in the model frame or,
        with ``T_world_model`` (4, 4), in the world."""
        oMi = self.joint_poses(Q, T_world_model)
        out = np.empty((len(oMi[0]), len(self._frames), 4, 4))
        for i, (joint, placement) in enumerate(self._frames):
            if placement is None:  # the frame is its joint's frame
                out[:, i] = oMi[joint]
            else:
                np.matmul(oMi[joint], placement, out=out[:, i])
        return out


def _axis_angle(axis: FloatArray, c: FloatArray, s: FloatArray) -> FloatArray:
    """Rotations (K, 3, 3) about the unit ``axis`` by angles with cosines ``c``, sines ``s``."""
    x, y, z = axis
    C = 1.0 - c
    R = np.empty((len(c), 3, 3))
    R[:, 0, 0] = c + x * x * C
    R[:, 0, 1] = x * y * C - z * s
    R[:, 0, 2] = x * z * C + y * s
    R[:, 1, 0] = y * x * C + z * s
    R[:, 1, 1] = c + y * y * C
    R[:, 1, 2] = y * z * C - x * s
    R[:, 2, 0] = z * x * C - y * s
    R[:, 2, 1] = z * y * C + x * s
    R[:, 2, 2] = c + z * z * C
    return R
