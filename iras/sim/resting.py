"""Where a released part comes to rest: the stable pose nearest its orientation.

A part let go above a support (the table top, a fixture's base plate) drops straight down
and turns onto the stable pose class whose contact face is nearest to facing down (over the
part's symmetries), by the smallest rotation that brings that face down, keeping the centre
of mass above the same table point and the yaw it had. This is the simulator's whole model of
a fall: no bouncing, no rolling.
"""

from __future__ import annotations

import math

import numpy as np

from iras.geometry.parts import PartModel
from iras.geometry.stable_poses import StablePoseClass, part_symmetries, stable_pose_classes
from iras.geometry.transforms import make_transform, rot_axis
from iras.types import Mat3, Mat4

DOWN = np.array([0.0, 0.0, -1.0])


def nearest_class(part: PartModel, R_world_part: Mat3) -> tuple[StablePoseClass, np.ndarray]:
    """The stable pose class whose contact face is nearest to facing down, and that face's
    outward normal in the part frame (one of the class's symmetric equivalents)."""
    d = np.asarray(R_world_part, dtype=float).T @ DOWN
    best = None
    for c in stable_pose_classes(part):
        for S in part_symmetries(part):
            n_part = S.T @ c.normal
            cosang = float(d @ n_part)
            if best is None or cosang > best[0] + 1e-12:
                best = (cosang, c, n_part)
    return best[1], best[2]


def align_rotation(a, b) -> Mat3:
    """The smallest rotation taking unit vector ``a`` onto unit vector ``b``."""
    a = np.asarray(a, dtype=float) / np.linalg.norm(a)
    b = np.asarray(b, dtype=float) / np.linalg.norm(b)
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(a @ b)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        e = np.eye(3)[int(np.argmin(np.abs(a)))]
        axis = np.cross(a, e)
        return rot_axis(axis, math.pi)
    return rot_axis(axis / s, math.atan2(s, c))


def settle(
    part: PartModel, T_world_part: Mat4, support_z: float = 0.0
) -> tuple[StablePoseClass, Mat4]:
    """The resting pose of ``part`` released at ``T_world_part`` above the plane
    ``z = support_z`` (m): ``(class, T_world_part_rest)``."""
    T = np.asarray(T_world_part, dtype=float)
    cls, n_part = nearest_class(part, T[:3, :3])
    R = align_rotation(T[:3, :3] @ n_part, DOWN) @ T[:3, :3]
    com = part.center_mass
    com_world = T[:3, :3] @ com + T[:3, 3]
    v = np.asarray(part.mesh.vertices) @ R.T
    t = np.array([com_world[0] - R[0] @ com, com_world[1] - R[1] @ com, support_z - v[:, 2].min()])
    return cls, make_transform(R, t)


def yaw_of(cls: StablePoseClass, T_world_part: Mat4) -> float:
    """Yaw (rad) of a resting pose of class ``cls``, as :func:`placement_transform` counts it
    (for poses in the class's own frame; a symmetric equivalent gives the equivalent yaw)."""
    M = np.asarray(T_world_part)[:3, :3] @ cls.T_table_part[:3, :3].T
    return math.atan2(M[1, 0], M[0, 0])


def lowest_z(part: PartModel, T_world_part: Mat4) -> float:
    """Height of the part's lowest point (m)."""
    T = np.asarray(T_world_part, dtype=float)
    return float((np.asarray(part.mesh.vertices) @ T[2, :3]).min() + T[2, 3])


def com_world(part: PartModel, T_world_part: Mat4) -> np.ndarray:
    """The part's centre of mass in the world (m)."""
    T = np.asarray(T_world_part, dtype=float)
    return T[:3, :3] @ part.center_mass + T[:3, 3]


__all__ = ["align_rotation", "com_world", "lowest_z", "nearest_class", "settle", "yaw_of"]
