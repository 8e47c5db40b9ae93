"""The simulated cameras as the vision training session sees them: the studio
(:class:`SimulatedStudio`, the :class:`~iras.interfaces.camera.TrainingStudio` port) with the
overhead camera's nominal pose, the calibration target planes of ``cameras.json`` and the
gripper camera's viewing poses. The renderers are :mod:`iras.sim.cameras`'.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh

from iras.interfaces.camera import CalibrationTarget, SceneObject
from iras.sim.cameras import (
    TARGET_PREFIX,
    CameraRenderer,
    PinholeCamera,
    camera_spec,
    gripper_camera_pose,
    load_camera_file,
)
from iras.types import Mat4


def calibration_targets(
    z: float, rows: int, cols: int, pitch: float, center: Sequence[float], marker_size: float
) -> tuple[SceneObject, np.ndarray]:
    """A planar grid of square markers at height ``z`` (m), as one scene object, and the
    world (x, y) of the marker centres ``(rows * cols, 2)``, row-major (rows along world x).
    """
    cx, cy = float(center[0]), float(center[1])
    xs = cx + (np.arange(rows) - (rows - 1) / 2) * pitch
    ys = cy + (np.arange(cols) - (cols - 1) / 2) * pitch
    centres = np.array([(x, y) for x in xs for y in ys])
    boxes = []
    for x, y in centres:
        b = trimesh.creation.box(extents=(marker_size, marker_size, 0.002))
        b.apply_translation((x, y, z - 0.001))
        boxes.append(b)
    mesh = trimesh.util.concatenate(boxes)
    return SceneObject(f"{TARGET_PREFIX}_z{z:.3f}", mesh, np.eye(4)), centres


class SimulatedStudio:
    """The simulated cameras as the vision training session sees them
    (:class:`iras.interfaces.camera.TrainingStudio`).

    Args:
        overhead, gripper: the renderers (``cameras.json``'s cameras when None).
    """

    def __init__(
        self, overhead: CameraRenderer | None = None, gripper: CameraRenderer | None = None
    ):
        self.overhead = overhead if overhead is not None else CameraRenderer("overhead")
        self.gripper = gripper if gripper is not None else CameraRenderer("gripper")

    def nominal_overhead_camera(self) -> PinholeCamera:
        """The overhead camera at its nominal pose (``cameras.json``'s position, looking
        straight down, without ``tilt_rpy``)."""
        return self.overhead.camera(camera_spec("overhead").T_world_camera_nominal)

    def calibration_targets(self) -> list[CalibrationTarget]:
        """The planes of ``cameras.json`` ``calibration``, in the file's order."""
        cfg = load_camera_file()["calibration"]
        out = []
        for plane in cfg["planes"]:
            obj, xy = calibration_targets(
                plane["z"],
                plane["rows"],
                plane["cols"],
                plane["pitch"],
                plane["center"],
                cfg["marker_size"],
            )
            out.append(CalibrationTarget(float(plane["z"]), obj, xy))
        return out

    def gripper_camera_pose(self, x: float, y: float, height: float, yaw: float = 0.0) -> Mat4:
        """:func:`gripper_camera_pose`."""
        return gripper_camera_pose(x, y, height, yaw)


__all__ = ["SimulatedStudio", "calibration_targets"]
