"""The simulator's side of the cell's declared accuracy (:class:`iras.interfaces.noise.NoiseSpec`):
the errors it draws inside those bounds and how they move the devices (issue 12, Sec. VI).

Every error is drawn uniformly inside its bound from the cell's own generators (spawned from
the episode seed beside, not instead of, the throw, fault, noise and render streams, so that
with the default :class:`NoiseSpec` every episode is bit for bit what it was without one):

* once per episode (:func:`draw_episode_errors`): the gripper camera's mount error (a
  translation ``(ex, ey)`` along the camera's image axes, a turn ``etheta`` about its optical
  axis), the overhead camera's world offset ``(dx, dy)``, and per fixture its placement error
  ``(dx, dy)`` along the world axes and ``dtheta`` about the vertical through its origin;
* at every grasp (:func:`grasp_error`): a shift along the TCP z (approach) axis and a turn
  about the TCP y (closing) axis, clipped so that the part goes neither into the palm nor
  below the support it rested on (:func:`clip_grasp_shift`).

Pure functions: numbers and transforms in, numbers and transforms out (the cell applies them:
:mod:`iras.sim.imaging`, :mod:`iras.sim.gripper`, :class:`iras.sim.cell.KinematicCell`). Lengths
are metres, angles radians. See ``docs/noise.md``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from iras.geometry.cell import CellModel, FixtureInstance
from iras.geometry.transforms import make_transform, rotz
from iras.interfaces.noise import NoiseSpec
from iras.types import FloatArray, Mat4

#: The child of the episode's SeedSequence that the declared errors are drawn from (children
#: 0-3 are the throw, fault, noise and render streams of :class:`iras.sim.state.SimState`; 5 the
#: grasps').
CALIBRATION_STREAM = 4
GRASP_STREAM = 5


def calibration_rng(seed: int) -> np.random.Generator:
    """The generator of the episode's once-drawn errors (camera, overhead, fixtures)."""
    return np.random.default_rng(np.random.SeedSequence(int(seed)).spawn(6)[CALIBRATION_STREAM])


def _uniform(rng: np.random.Generator, half: float, n: int = 1) -> FloatArray:
    """``n`` uniform draws in ``[-half, half]`` (zeros, without drawing, when ``half`` is 0)."""
    if half <= 0.0:
        return np.zeros(n)
    return rng.uniform(-half, half, size=n)


def draw_episode_errors(
    spec: NoiseSpec, rng: np.random.Generator, fixtures: list[str]
) -> dict[str, Any]:
    """The errors of one episode, drawn uniformly inside ``spec``'s bounds.

    Args:
        spec: the bounds.
        rng: the cell's calibration generator (drawn from in a fixed order: camera, overhead,
            then each fixture in the order of ``fixtures``).
        fixtures: the fixture names of the cell.

    Returns:
        ``{"camera": {"x_m", "y_m", "theta_rad"}, "overhead": {"x_m", "y_m"},
        "fixtures": {name: {"x_m", "y_m", "theta_rad"}}}`` (plain floats, JSON-ready).
    """
    cx, cy = _uniform(rng, spec.camera_xy_m, 2)
    (ct,) = _uniform(rng, spec.camera_theta_rad)
    ox, oy = _uniform(rng, spec.overhead_xy_m, 2)
    fx: dict[str, dict[str, float]] = {}
    for name in fixtures:
        dx, dy = _uniform(rng, spec.clamp_xy_m, 2)
        (dt,) = _uniform(rng, spec.clamp_theta_rad)
        fx[name] = {"x_m": float(dx), "y_m": float(dy), "theta_rad": float(dt)}
    return {
        "camera": {"x_m": float(cx), "y_m": float(cy), "theta_rad": float(ct)},
        "overhead": {"x_m": float(ox), "y_m": float(oy)},
        "fixtures": fx,
    }


def T_camera_true_camera(error: dict[str, float]) -> Mat4:
    """The gripper camera's mount error as a transform in the camera's own frame: the true
    camera is ``T_world_camera @ T_camera_true_camera`` (a turn by ``theta_rad`` about the
    optical axis z, and a translation ``(x_m, y_m, 0)`` along the image axes)."""
    return make_transform(
        rotz(float(error["theta_rad"])), np.array([error["x_m"], error["y_m"], 0.0])
    )


def overhead_true_pose(T_world_camera: Mat4, error: dict[str, float]) -> Mat4:
    """The overhead camera's true pose: its nominal pose moved by ``(x_m, y_m, 0)`` (world)."""
    T = np.array(T_world_camera, dtype=float)
    T[0, 3] += float(error["x_m"])
    T[1, 3] += float(error["y_m"])
    return T


def fixture_true_pose(T_world_fixture: Mat4, error: dict[str, float]) -> Mat4:
    """A fixture's true pose: its cell-database pose turned by ``theta_rad`` about the
    vertical through its origin, then moved by ``(x_m, y_m, 0)`` (world)."""
    T = np.array(T_world_fixture, dtype=float)
    out = np.eye(4)
    out[:3, :3] = rotz(float(error["theta_rad"])) @ T[:3, :3]
    out[:3, 3] = T[:3, 3] + np.array([error["x_m"], error["y_m"], 0.0])
    return out


def true_cell(cell: CellModel, fixture_errors: dict[str, dict[str, float]]) -> CellModel:
    """The cell as it really stands: ``cell`` with each fixture of ``fixture_errors`` at its
    true pose (:func:`fixture_true_pose`); ``cell`` itself when no fixture is off."""
    moved = {
        n: e
        for n, e in fixture_errors.items()
        if n in cell.fixtures and any(v != 0.0 for v in e.values())
    }
    if not moved:
        return cell
    fixtures = dict(cell.fixtures)
    for n, e in moved.items():
        fx = cell.fixtures[n]
        fixtures[n] = FixtureInstance(fx.name, fx.model, fixture_true_pose(fx.T_world_fixture, e))
    return dataclasses.replace(cell, fixtures=fixtures)


def grasp_error(spec: NoiseSpec, rng: np.random.Generator) -> tuple[float, float]:
    """``(shift_m, turn_rad)`` of one grasp, uniform in ``±grasp_shift_m``, ``±grasp_turn_rad``
    (zeros without drawing when the bounds are 0)."""
    (dz,) = _uniform(rng, spec.grasp_shift_m)
    (dt,) = _uniform(rng, spec.grasp_turn_rad)
    return float(dz), float(dt)


def T_tcp_grasp_error(shift_m: float, turn_rad: float) -> Mat4:
    """The grasp error in the TCP frame: ``Trans(0, 0, shift) Ry(turn)`` (the held variables
    ``hz``, ``hry`` of ``docs/uncertainty.md``): ``T_tcp_part = T_err @ T_tcp_part_ideal``."""
    c, s = np.cos(turn_rad), np.sin(turn_rad)
    R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return make_transform(R, np.array([0.0, 0.0, shift_m]))


def clip_grasp_shift(
    V_tcp: FloatArray,
    z_tcp_world: FloatArray,
    palm_z: float,
    room_m: float,
    shift_m: float,
    bound_m: float = np.inf,
) -> float | None:
    """The grasp shift (along TCP z, m) nearest ``shift_m`` that is physically possible.

    Args:
        V_tcp: the part's vertices in the TCP frame after the grasp's turn, (n, 3).
        z_tcp_world: the TCP z axis in world coordinates (3,).
        palm_z: the TCP z of the palm's face towards the fingers (m, negative): no vertex may
            come nearer the palm than it.
        room_m: how far the part's lowest vertex (after the turn) is above the support it
            rested on before the grasp (world z, m; negative when the turn alone would dig it
            in; inf when it rested on nothing): the jaws cannot push the part into the table or
            a fixture's base plate.
        shift_m: the drawn shift.
        bound_m: the declared bound of the shift (``grasp_shift_m``): the result stays within
            it.

    Returns:
        ``shift_m`` clipped into the interval where no vertex passes the palm, the lowest
        vertex stays on or above the support and the shift within ``±bound_m``; None when
        that interval is empty (the caller then takes the grasp without the turn).
    """
    lo = max(float(palm_z - V_tcp[:, 2].min()), -bound_m)  # the palm: z_v + shift >= palm_z
    hi = float(bound_m)
    dzw = float(z_tcp_world[2])  # world z change per metre of shift
    if np.isfinite(room_m):
        if abs(dzw) <= 1e-12:
            if room_m < 0.0:
                return None
        elif dzw < 0.0:
            hi = room_m / -dzw  # room + shift * dzw >= 0
        else:
            lo = max(lo, -room_m / dzw)
    if lo > hi:
        return None
    return float(min(max(shift_m, lo), hi))


__all__ = [
    "CALIBRATION_STREAM",
    "GRASP_STREAM",
    "T_camera_true_camera",
    "T_tcp_grasp_error",
    "calibration_rng",
    "clip_grasp_shift",
    "draw_episode_errors",
    "fixture_true_pose",
    "grasp_error",
    "overhead_true_pose",
    "true_cell",
]
