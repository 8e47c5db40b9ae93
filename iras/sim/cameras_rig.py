"""A fixed scene in front of the two cameras: the part of a cell that taking images needs.

:class:`CameraRig` renders a given list of scene objects with the overhead and gripper
renderers and answers ``take_image("overhead")`` and ``take_image("gripper", at_xy=...)``
as :class:`iras.sim.cell.KinematicCell` does, without an arm: the gripper camera is put
straight above ``at_xy`` at the cell's camera height, its image x axis at one of the four
yaws the cell's arm uses. It is for what the cell refuses to set up (parts that overlap,
for the vision benchmark and tests) and for training pictures; it never moves anything.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.cell import load_cell
from iras.interfaces.errors import CameraUnavailable
from iras.interfaces.noise import NoiseSpec
from iras.sim.cameras import (
    CameraImage,
    CameraRenderer,
    gripper_camera_pose,
    settings_for_noise,
)
from iras.sim.imaging import with_nominal_camera
from iras.sim.noise import (
    T_camera_true_camera,
    calibration_rng,
    draw_episode_errors,
    overhead_true_pose,
)
from iras.sim.scene import SceneObject


class CameraRig:
    """Scene objects seen by the overhead and gripper cameras.

    Args:
        objects: what is on the table.
        seed: seed of the image noise and of the gripper camera's yaw.
        overhead, gripper: the renderers (``cameras.json`` defaults when None).
        camera_height: gripper camera height above the table (m; cell.json's when None).
        noise: the declared accuracy (:class:`~iras.interfaces.noise.NoiseSpec`): the camera
            errors are drawn as the cell draws them (:func:`iras.sim.noise.draw_episode_errors`
            from ``seed``'s calibration stream), the images rendered from the true poses and
            handed back with the nominal camera models; ``pixel_sigma`` and ``blur_px`` set
            the renderers made here.

    Attributes:
        drawn: the camera errors drawn (``camera``, ``overhead``), the truth for tests.
    """

    def __init__(
        self,
        objects: Sequence[SceneObject],
        seed: int = 0,
        overhead: CameraRenderer | None = None,
        gripper: CameraRenderer | None = None,
        camera_height: float | None = None,
        noise: NoiseSpec | None = None,
    ):
        self.objects = list(objects)
        self.rng = np.random.default_rng(seed)
        self.noise = noise if noise is not None else NoiseSpec()
        self.drawn = draw_episode_errors(self.noise, calibration_rng(seed), [])
        st = settings_for_noise(self.noise)
        self.renderers = {
            "overhead": overhead or CameraRenderer("overhead", st),
            "gripper": gripper or CameraRenderer("gripper", st),
        }
        if camera_height is None:
            camera_height = float(load_cell().cameras.get("gripper_camera_height", 0.45))
        self.camera_height = float(camera_height)
        self.images_taken = 0

    def take_image(self, camera: str, at_xy: Sequence[float] | None = None) -> CameraImage:
        """Render ``camera``'s image (see the module docstring)."""
        if camera not in self.renderers:
            raise CameraUnavailable(camera, list(self.renderers))
        T = None
        if camera == "gripper":
            if at_xy is None:
                raise InvalidValue("at_xy", at_xy, "the gripper camera needs a table point (x, y)")
            x, y = (float(v) for v in at_xy)
            if not (math.isfinite(x) and math.isfinite(y)):
                raise InvalidValue("at_xy", [x, y], "must be two finite numbers (m)")
            yaw = float(self.rng.choice([0.0, math.pi / 2, -math.pi / 2, math.pi]))
            T = gripper_camera_pose(x, y, self.camera_height, yaw)
        self.images_taken += 1
        r = self.renderers[camera]
        if camera == "gripper" and any(self.drawn["camera"].values()):
            assert T is not None
            img = r.render(self.objects, T @ T_camera_true_camera(self.drawn["camera"]), self.rng)
            return with_nominal_camera(img, T)
        if camera == "overhead" and any(self.drawn["overhead"].values()):
            T_fixed = r.T_world_camera
            assert T_fixed is not None  # the overhead camera has its fixed pose
            img = r.render(
                self.objects, overhead_true_pose(T_fixed, self.drawn["overhead"]), self.rng
            )
            return with_nominal_camera(img, T_fixed)
        return r.render(self.objects, T, self.rng)
