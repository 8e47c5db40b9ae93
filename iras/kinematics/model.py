"""The PUMA 762 arm: its Denavit-Hartenberg table, joint limits, the shipped URDF and the
Pinocchio model built from it, with the cell's base pose and gripper TCP.

Frames (see ``docs/kinematics.md``):

* ``world``: on the table top, z up (``iras/data/cell.json``).
* ``base``: the PUMA's DH frame 0, at the shoulder (joint 1 and joint 2 axes meet at its
  origin), z up along joint 1; placed by ``T_world_base``.
* ``link6``: DH frame 6, origin at the wrist centre (d6 = 0 in the arm).
* ``flange``: ``link6`` moved ``FLANGE_OFFSET`` along z (a fixed joint in the URDF).
* ``tcp``: the gripper's tool centre point, ``T_flange_tcp`` from the cell; z is the approach
  direction, y the jaws' closing direction.

Joint angles follow the standard DH convention of the table below (the one of Corke's
``Puma560`` model, with the 762's lengths); ``q = 0`` has the upper arm horizontal along x of
the base and the forearm pointing up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any

import numpy as np
import pinocchio as pin

from iras.datafolders import cell_data
from iras.errors import InvalidValue
from iras.geometry.cell import CellModel
from iras.geometry.transforms import xyz_rpy_to_transform
from iras.kinematics.errors import NotWithinJointLimits
from iras.kinematics.tolerances import JOINT_LIMIT_EPS
from iras.types import FloatArray, JointBatch, Mat4, Vec6

#: Standard DH table (Tz(d) Tx(a) Rx(alpha) after Rz(q)), metres and radians. Lengths from
#: Riley's and Pelitaris' PUMA 762 models (a2 = 650 mm, d3 = 190 mm shoulder offset,
#: d4 = 600 mm forearm), medium confidence; see ``docs/kinematics.md``.
DH_D = np.array([0.0, 0.0, 0.19, 0.60, 0.0, 0.0])
DH_A = np.array([0.0, 0.65, 0.0, 0.0, 0.0, 0.0])
DH_ALPHA = np.array([np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0.0])

#: Wrist centre to flange along z of link6 (m): Dolinsky/Pelitaris' d6 = 125 mm (low
#: confidence; Riley's commented-out tool is 188 mm).
FLANGE_OFFSET = 0.125

#: Joint limits (rad) in this module's DH convention, from Riley's 762 limits (theta2 +-110 deg
#: and theta3 +-135 deg about the upright home, theta1 +-160, theta4 +-266, theta5 +-100,
#: theta6 +-266 deg); medium confidence.
JOINT_LOWER = np.radians([-160.0, -20.0, -225.0, -266.0, -100.0, -266.0])
JOINT_UPPER = np.radians([160.0, 200.0, 45.0, 266.0, 100.0, 266.0])

JOINT_NAMES = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")

#: The arm upright (upper arm and forearm vertical), wrist straight: a safe, limit-free pose.
Q_READY = np.array([0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0])

#: Link frames of the URDF that carry collision shapes or are used as targets.
LINK_FRAMES = ("base_link", "link1", "link2", "link3", "link4", "link5", "link6", "flange")

URDF_RESOURCE = "puma762.urdf"


def urdf_text() -> str:
    """Return the shipped PUMA 762 URDF (``iras/kinematics/puma762.urdf``) as text."""
    return resources.files("iras.kinematics").joinpath(URDF_RESOURCE).read_text()


def pose_from_xyz_rpy(spec: dict[str, Any]) -> Mat4:
    """Return the 4x4 transform of a ``{"xyz": [...], "rpy": [...]}`` entry of cell.json.

    Roll-pitch-yaw are the URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll), the one
    :func:`iras.geometry.transforms.rpy_to_matrix` computes (the cell database reads the
    same entries with it, so both layers hold the same transforms).
    """
    xyz = np.array([float(v) for v in spec["xyz"]])
    rpy = np.array([float(v) for v in spec["rpy"]])
    return xyz_rpy_to_transform(xyz, rpy)


def _read_cell() -> dict[str, Any]:
    """The cell in force (shipped file and user overlays, :mod:`iras.datafolders`)."""
    return cell_data()[0]


def dh_transform(q: FloatArray, j: int) -> FloatArray:
    """Return the DH transform (..., 4, 4) of joint ``j`` (0-based) for angles ``q`` (...)."""
    q = np.asarray(q, dtype=float)
    c, s = np.cos(q), np.sin(q)
    ca, sa = np.cos(DH_ALPHA[j]), np.sin(DH_ALPHA[j])
    T = np.zeros((*q.shape, 4, 4))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 2], T[..., 0, 3] = c, -s * ca, s * sa, DH_A[j] * c
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2], T[..., 1, 3] = s, c * ca, -c * sa, DH_A[j] * s
    T[..., 2, 1], T[..., 2, 2], T[..., 2, 3] = sa, ca, DH_D[j]
    T[..., 3, 3] = 1.0
    return T


def dh_fk(Q: FloatArray) -> FloatArray:
    """Forward kinematics from the DH table alone, batched: ``T_base_link6`` (..., 4, 4).

    Independent of Pinocchio and of the URDF; the tests use it to check the URDF.
    """
    Q = np.asarray(Q, dtype=float)
    T = dh_transform(Q[..., 0], 0)
    for j in range(1, 6):
        T = T @ dh_transform(Q[..., j], j)
    return T


@dataclass(frozen=True)
class Puma762:
    """The PUMA 762 in the cell: Pinocchio model, limits, base pose and TCP.

    Build it with :func:`load_puma762`. The Pinocchio ``data`` it carries is scratch space
    for forward kinematics: one instance must not be used from two threads at once.

    Attributes:
        model: the Pinocchio model of the URDF, with an extra ``tcp`` frame.
        data: Pinocchio data for ``model``.
        T_world_base: pose of DH frame 0 in the world (4, 4).
        T_flange_tcp: the gripper's TCP in the flange frame (4, 4).
        T_link6_tcp: ``T_link6_flange @ T_flange_tcp``.
        lower, upper: joint limits (rad), shape (6,).
        gripper_max_opening: the jaws' largest opening (m).
        frame_ids: Pinocchio frame index of each name in ``LINK_FRAMES`` and ``"tcp"``.
    """

    model: Any
    data: Any
    T_world_base: Mat4
    T_flange_tcp: Mat4
    T_link6_tcp: Mat4
    T_base_world: Mat4
    T_tcp_link6: Mat4
    lower: FloatArray
    upper: FloatArray
    gripper_max_opening: float
    frame_ids: dict[str, int] = field(default_factory=dict)

    # -- forward kinematics ------------------------------------------------------------------
    def fk(self, q: Vec6, frame: str = "tcp") -> Mat4:
        """Return ``T_world_<frame>`` for joint angles ``q`` (rad), by Pinocchio."""
        q = np.asarray(q, dtype=float)
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return self.T_world_base @ self.data.oMf[self.frame_ids[frame]].homogeneous

    def fk_frames(self, q: Vec6, frames: tuple[str, ...] = LINK_FRAMES) -> list[Mat4]:
        """Return ``T_world_<frame>`` for each of ``frames`` at ``q``, one Pinocchio pass."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        pin.updateFramePlacements(self.model, self.data)
        oMf = self.data.oMf
        return [self.T_world_base @ oMf[self.frame_ids[f]].homogeneous for f in frames]

    def fk_batch(self, Q: JointBatch, frame: str = "tcp") -> FloatArray:
        """Return ``T_world_<frame>`` (K, 4, 4) for a batch of configurations (K, 6)."""
        Q = np.asarray(Q, dtype=float).reshape(-1, 6)
        fid = self.frame_ids[frame]
        out = np.empty((len(Q), 4, 4))
        for k, q in enumerate(Q):
            pin.framesForwardKinematics(self.model, self.data, q)
            out[k] = self.data.oMf[fid].homogeneous
        return self.T_world_base @ out

    # -- frames ------------------------------------------------------------------------------
    def tcp_to_link6(self, T_world_tcp: FloatArray) -> FloatArray:
        """Convert TCP targets in the world (..., 4, 4) to ``T_base_link6`` targets for IK."""
        return self.T_base_world @ np.asarray(T_world_tcp, dtype=float) @ self.T_tcp_link6

    # -- limits ------------------------------------------------------------------------------
    def within_limits(self, Q: FloatArray) -> FloatArray:
        """True where every joint of ``Q`` (..., 6) is within the limits (+ JOINT_LIMIT_EPS)."""
        Q = np.asarray(Q, dtype=float)
        ok = (self.lower - JOINT_LIMIT_EPS <= Q) & (self.upper + JOINT_LIMIT_EPS >= Q)
        return np.all(ok, axis=-1)

    def check_limits(self, q: Vec6) -> None:
        """Raise :class:`NotWithinJointLimits` for the first joint of ``q`` outside its limits.

        Raises:
            InvalidValue: ``q`` is not 6 finite numbers.
            NotWithinJointLimits: a joint is outside its limits.
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise InvalidValue("joint configuration", q.tolist(), "must be 6 finite angles (rad)")
        for j in range(6):
            if not (self.lower[j] - JOINT_LIMIT_EPS <= q[j] <= self.upper[j] + JOINT_LIMIT_EPS):
                raise NotWithinJointLimits(JOINT_NAMES[j], q[j], self.lower[j], self.upper[j])


def load_puma762(cell: CellModel | dict[str, Any] | None = None) -> Puma762:
    """Build the PUMA 762 of the cell from the shipped URDF.

    Args:
        cell: the cell (a :class:`~iras.geometry.cell.CellModel`, or the parsed cell
            description of ``iras/data/cell.json``); the cell in force when omitted. Its
            ``T_world_base`` places the arm and its gripper's ``T_flange_tcp`` defines the
            ``tcp`` frame.

    Returns:
        A new :class:`Puma762` (with its own Pinocchio data).
    """
    if isinstance(cell, CellModel):
        T_flange_tcp = np.array(cell.gripper.T_flange_tcp, dtype=float)
        T_world_base = np.array(cell.T_world_base, dtype=float)
        max_opening = float(cell.gripper.max_opening)
    else:
        spec = _read_cell() if cell is None else cell
        T_flange_tcp = pose_from_xyz_rpy(spec["gripper"]["T_flange_tcp"])
        T_world_base = pose_from_xyz_rpy(spec["robot"]["T_world_base"])
        max_opening = float(spec["gripper"]["max_opening"])
    model = pin.buildModelFromXML(urdf_text())
    flange_id = model.getFrameId("flange")
    flange = model.frames[flange_id]
    tcp = pin.Frame(
        "tcp",
        flange.parentJoint,
        flange_id,
        flange.placement * pin.SE3(T_flange_tcp[:3, :3], T_flange_tcp[:3, 3]),
        pin.FrameType.OP_FRAME,
    )
    model.addFrame(tcp)
    frame_ids = {name: model.getFrameId(name) for name in (*LINK_FRAMES, "tcp")}
    T_link6_flange = np.eye(4)
    T_link6_flange[2, 3] = FLANGE_OFFSET
    T_link6_tcp = T_link6_flange @ T_flange_tcp
    return Puma762(
        model=model,
        data=model.createData(),
        T_world_base=T_world_base,
        T_flange_tcp=T_flange_tcp,
        T_link6_tcp=T_link6_tcp,
        T_base_world=np.linalg.inv(T_world_base),
        T_tcp_link6=np.linalg.inv(T_link6_tcp),
        lower=np.array(model.lowerPositionLimit),
        upper=np.array(model.upperPositionLimit),
        gripper_max_opening=max_opening,
        frame_ids=frame_ids,
    )


@cache
def default_puma762() -> Puma762:
    """Return a shared :class:`Puma762` of the packaged cell (built on first use)."""
    return load_puma762()
