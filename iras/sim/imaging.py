"""The cameras of the simulated cell: renderers attached by name, the scene they see
(:class:`~iras.sim.scene.SceneObject` of every part and fixture) and ``take_image`` — for the
gripper camera after moving the arm so that the TCP looks straight down on a table point.

The renderers themselves (:mod:`iras.sim.cameras`) meet the cell through the camera port
(:mod:`iras.interfaces.camera`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import trimesh

from iras.errors import InvalidValue, IrasError
from iras.geometry.transforms import make_transform, rotz
from iras.interfaces.errors import CameraUnavailable, PathRefused
from iras.kinematics.errors import KinematicsError
from iras.kinematics.ik import solve_batch
from iras.kinematics.motion import joint_path
from iras.sim.arm import move
from iras.sim.noise import T_camera_true_camera, overhead_true_pose
from iras.sim.scene import CameraSource, SceneObject
from iras.sim.tolerances import IMAGE_TIME
from iras.types import FloatArray, Mat4

if TYPE_CHECKING:
    from iras.sim.state import SimState

#: The TCP orientation of a gripper-camera view: approach axis (TCP z) straight down.
R_LOOK_DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])


@functools.lru_cache(maxsize=16)
def _fixture_mesh(fixture_model_name: str, opening_mm: float, boxes: tuple) -> Any:
    parts = [
        trimesh.creation.box(extents=np.asarray(size), transform=np.asarray(T)) for size, T in boxes
    ]
    return trimesh.util.concatenate(parts)


def attach_camera(s: SimState, name: str, source: CameraSource) -> None:
    """Attach a renderer (:class:`~iras.sim.scene.CameraSource`) to camera ``name``."""
    if not callable(getattr(source, "render", None)):
        raise InvalidValue(f"camera source for {name!r}", source, "has no render method")
    s.cameras[str(name)] = source


def scene_objects(s: SimState) -> list[SceneObject]:
    """What the cameras see: every part (not lost) and each fixture at its opening."""
    objs = [
        SceneObject(n, s.parts[n].mesh, s.w.T_world_part[n].copy(), s.parts[n])
        for n in s.parts
        if not s.lost(n)
    ]
    for name, fx in s.cell.fixtures.items():
        o = s.fixture_open[name]
        boxes = tuple(
            (tuple(map(float, size)), tuple(map(tuple, np.asarray(T).tolist())))
            for _, size, T in fx.model.boxes_at(o)
        )
        mesh = _fixture_mesh(fx.model.name, round(o * 1000, 6), boxes)
        objs.append(SceneObject(name, mesh, fx.T_world_fixture.copy(), None))
    return objs


def take_image(s: SimState, camera: str, at_xy: Sequence[float] | None = None) -> Any:
    """An image from ``camera`` (see :meth:`iras.sim.cell.KinematicCell.take_image`).

    Raises:
        CameraUnavailable: no source is attached for ``camera``.
        InvalidValue: ``at_xy`` missing or not finite for the gripper camera.
        PathRefused: no collision-free move to the viewing pose.
    """
    if camera not in s.cameras:
        s.log("image_refused", camera=camera, reason="no source attached")
        raise CameraUnavailable(camera, list(s.cameras))
    T_cam = None
    if camera == "gripper":
        if at_xy is None:
            raise InvalidValue("at_xy", at_xy, "the gripper camera needs a table point (x, y)")
        xy = np.asarray(at_xy, dtype=float).reshape(-1)
        if xy.shape != (2,) or not np.all(np.isfinite(xy)):
            raise InvalidValue("at_xy", list(np.atleast_1d(xy)), "must be two finite numbers (m)")
        T_cam = view_from_above(s, xy)
    s.t += IMAGE_TIME
    s.log("image", camera=camera, at_xy=None if at_xy is None else [float(v) for v in at_xy])
    source = s.cameras[camera]
    T_true = true_camera_pose(s, camera, source, T_cam)
    if T_true is None:
        return source.render(scene_objects(s), T_cam, s.rng_render)
    img = source.render(scene_objects(s), T_true, s.rng_render)
    T_nominal = T_cam if T_cam is not None else getattr(source, "T_world_camera", None)
    return img if T_nominal is None else with_nominal_camera(img, T_nominal)


def true_camera_pose(s: SimState, camera: str, source: Any, T_cam: Mat4 | None) -> Mat4 | None:
    """Where ``camera`` really is when its nominal pose is ``T_cam`` (the source's fixed pose
    when None): the gripper camera off its mount by the episode's drawn error (in its own
    frame), the overhead camera moved by its drawn world offset; None when the camera is
    where it is said to be (no error drawn, or a source without a fixed pose)."""
    if camera == "gripper" and T_cam is not None:
        e = s.drawn["camera"]
        if not any(e.values()):
            return None
        return np.asarray(T_cam, dtype=float) @ T_camera_true_camera(e)
    if camera == "overhead" and T_cam is None:
        e = s.drawn["overhead"]
        T_fixed = getattr(source, "T_world_camera", None)
        if not any(e.values()) or T_fixed is None:
            return None
        return overhead_true_pose(T_fixed, e)
    return None


def with_nominal_camera(img: Any, T_world_camera: Mat4) -> Any:
    """``img`` with the camera model it is handed back with at ``T_world_camera`` (the
    nominal pose: what the vision module knows) instead of the pose it was rendered from.
    An image that is not a dataclass with a ``camera`` model is returned as it is."""
    cam: Any = getattr(img, "camera", None)
    if not (dataclasses.is_dataclass(img) and dataclasses.is_dataclass(cam)):
        return img
    nominal = dataclasses.replace(
        cast(Any, cam), T_world_camera=np.array(T_world_camera, dtype=float)
    )
    return dataclasses.replace(cast(Any, img), camera=nominal)


def view_from_above(s: SimState, xy: FloatArray) -> Mat4:
    """Move the arm so that the TCP is at the gripper camera height straight above ``xy``,
    approach axis down (closed-form IK at yaws 0, ±90°, 180°, nearest the current
    configuration first, each a collision-checked move; then the same planned as the arm's
    moves are, rising first); the TCP pose reached.

    Raises:
        PathRefused: kind "unreachable" when no IK solution exists, else the last refusal.
    """
    h = float(s.cell.cameras.get("gripper_camera_height", 0.45))
    last: PathRefused | None = None
    candidates = []
    for yaw in (0.0, math.pi / 2, -math.pi / 2, math.pi):
        T = make_transform(rotz(yaw) @ R_LOOK_DOWN, np.array([xy[0], xy[1], h]))
        sol = solve_batch(s.robot.tcp_to_link6(T)[None], q_ref=s.w.q)
        for k in np.flatnonzero(sol.valid[0]):
            q = sol.q[0, k]
            candidates.append((float(np.max(np.abs(q - s.w.q))), yaw, q, T))
    if not candidates:
        s.refuse_move(
            PathRefused(
                0,
                f"no arm configuration puts the gripper camera {h:.3f} m above "
                f"({xy[0]:.3f}, {xy[1]:.3f})",
                tuple(s.w.q),
                "unreachable",
            )
        )
    candidates.sort(key=lambda c: c[0])
    for _, _, q, _T in candidates:
        try:
            move(s, q[None])
            return s.T_world_tcp()
        except PathRefused as e:
            last = e
    # the straight joint move is refused (the arm low beside parts): the cell's controller
    # plans the camera move as its arm moves are planned, rising first (joint_path)
    for _, _, q, _T in candidates:
        try:
            path = joint_path(s.scene, s.w.q, q, s.w.gripper_opening)
        except (KinematicsError, IrasError):
            continue
        try:
            move(s, path.q)
            return s.T_world_tcp()
        except PathRefused as e:
            last = e
    assert last is not None  # every candidate was tried and refused
    raise last


__all__ = [
    "R_LOOK_DOWN",
    "attach_camera",
    "scene_objects",
    "take_image",
    "true_camera_pose",
    "view_from_above",
    "with_nominal_camera",
]
