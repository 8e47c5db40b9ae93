"""The camera port: what a renderer is given, what it returns, and what training asks of it.

Three parties meet here and nowhere else:

* the simulated cell (:mod:`iras.sim.cell`) hands a :class:`CameraSource` the
  :class:`SceneObject` list of the cell and a camera pose, and gets an image back;
* the renderers of :mod:`iras.sim.cameras` implement :class:`Renderer` (a
  :class:`CameraSource` that also gives its camera model and a depth map) and
  :class:`TrainingStudio`;
* the vision module (:mod:`iras.sensing`) sees only what ``render`` returns, a
  :class:`Snapshot` (pixels and the :class:`CameraModel` they were taken with). Its
  training session (:mod:`iras.sensing.training`), where truth is allowed in, places
  :class:`SceneObject` s itself and gets its renderers from a :class:`TrainingStudio`
  handed in by its caller, never by importing :mod:`iras.sim`.

Only dataclasses and protocols: no rendering code. Frames: OpenCV convention for the camera
(x right, y down, z forward); world frame of the cell (z up, table top at z = 0). Units:
metres, pixels, grey levels.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from iras.types import Mat4

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class SceneObject:
    """One rigid object in the cell, as a renderer sees it.

    Attributes:
        name: the object's name (a part name, ``"clamp"``, ...).
        mesh: its ``trimesh.Trimesh`` in its own frame (m).
        T_world_object: its pose (4x4, world frame, m).
        part: the part model (:class:`iras.geometry.parts.PartModel`) when the object is a
            part, carrying its faces and fiducial marks; None for fixtures and the like.
    """

    name: str
    mesh: Any
    T_world_object: Mat4
    part: Any = None


@runtime_checkable
class CameraModel(Protocol):
    """A pinhole camera without distortion, at one pose.

    Attributes:
        K: intrinsics (3x3): ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` (pixels).
        width, height: image size (pixels).
        T_world_camera: camera pose (4x4; x right, y down, z along the optical axis).
    """

    K: np.ndarray
    width: int
    height: int
    T_world_camera: Mat4

    def project(self, p_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates ``(N, 2)`` (u, v) and depths ``(N,)`` (camera z, m) of world
        points ``(N, 3)``."""
        ...

    def rays(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ray origin (3,) and unit directions ``(N, 3)`` in the world for pixels ``(N, 2)``."""
        ...

    def backproject_to_plane(self, uv: np.ndarray, z: float | np.ndarray) -> np.ndarray:
        """World points ``(N, 3)`` where the rays of pixels ``uv`` meet the planes ``z`` (m)."""
        ...


@runtime_checkable
class Snapshot(Protocol):
    """What a camera returns: the grey image and the camera it was taken with.

    Attributes:
        pixels: ``uint8`` array ``(height, width)``.
        camera: the camera model (intrinsics and the pose at the time of the shot).
        name: the camera's name (``"overhead"``, ``"gripper"``).
    """

    pixels: np.ndarray
    camera: CameraModel
    name: str


@runtime_checkable
class CameraSource(Protocol):
    """A renderer the cell can attach to a camera name."""

    def render(
        self,
        objects: Sequence[SceneObject],
        T_world_camera: Mat4 | None,
        rng: np.random.Generator,
    ) -> Snapshot:
        """Render the objects as seen from ``T_world_camera`` (None: the camera's own fixed
        pose, e.g. the overhead camera) and return the image with its camera model; noise and
        lighting are drawn from ``rng``."""
        ...


@runtime_checkable
class Renderer(CameraSource, Protocol):
    """A :class:`CameraSource` that also gives its camera model and, for training, depth."""

    def camera(self, T_world_camera: Mat4 | None = None) -> CameraModel:
        """The camera model at ``T_world_camera`` (the camera's fixed pose when None)."""
        ...

    def render_depth(
        self, objects: Sequence[SceneObject], T_world_camera: Mat4 | None = None
    ) -> tuple[Snapshot, np.ndarray]:
        """A noise-free image and the depth map ``(height, width)`` (camera z, m; inf where
        no object is seen). For training only: the run-time pipelines never get depth."""
        ...


@dataclass(frozen=True)
class CalibrationTarget:
    """One plane of markers of the overhead calibration, at a known height.

    Attributes:
        z: the height of the markers' top faces (m).
        object: the grid of markers as one scene object (its name starts with
            ``calibration_target``).
        marker_xy: world (x, y) of the marker centres ``(rows * cols, 2)``, row-major (rows
            along world x), the order in which the calibration matches detections.
    """

    z: float
    object: SceneObject
    marker_xy: np.ndarray


@runtime_checkable
class TrainingStudio(Protocol):
    """What the training session of the vision module needs from the simulated cameras.

    Attributes:
        overhead: the overhead camera (fixed pose, slightly tilted from the design).
        gripper: the gripper-held camera (its pose passed to every render).
    """

    overhead: Renderer
    gripper: Renderer

    def nominal_overhead_camera(self) -> CameraModel:
        """The overhead camera as designed (its nominal pose, without the tilt the real one
        has): what the calibration matches marker detections through."""
        ...

    def calibration_targets(self) -> Sequence[CalibrationTarget]:
        """The calibration planes, in the order the calibration uses them."""
        ...

    def gripper_camera_pose(self, x: float, y: float, height: float, yaw: float = 0.0) -> Mat4:
        """The gripper camera straight above ``(x, y)`` at ``height`` (m), looking down, its
        image x axis at ``yaw`` (rad) from world x."""
        ...
