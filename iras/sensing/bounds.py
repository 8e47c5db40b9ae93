"""Bounds of the true planar pose of a part the vision module located (issue 12, Sec. VI):
what :attr:`iras.interfaces.sensor.PartDetection.bounds` of a vision detection holds.

From the sensor's own residuals and the cell's declared calibration only, never from the
simulator's truth. Two parts, added per axis (a sum of bounds bounds the sum of the errors):

1. **the fit** (:func:`fit_half_widths`). The pose fit (:func:`iras.sensing.exemplars.pose_fits`)
   places the class's template on the ``n`` observed corners; its RMS residual ``rms`` (m)
   measures how well they agree. With ``rho`` the RMS distance of the observed corners from
   their centroid and ``lever`` the distance from that centroid to the reported reference
   point (the centre of mass's table point),

       dtheta = K_FIT * rms / rho + THETA_FLOOR
       dxy    = K_FIT * rms / sqrt(n) + dtheta * lever + XY_FLOOR      (per axis)

   A turn of the template by ``e`` about the centroid moves its corners by ``e * rho`` RMS, a
   residual the fit would show; the mean of ``n`` corners errs by ``rms / sqrt(n)`` in each
   axis; the reference point sits ``lever`` from the centroid, so a turn error moves it by at
   most ``dtheta * lever``. The floors cover what the residual does not show (the same bias
   of every edge: blur, threshold, pixel quantization). ``K_FIT`` and the floors are measured
   (``docs/noise.md``: a Monte-Carlo over located parts at the default noise and at
   ``pixel_sigma=6, blur_px=1.5``, the bound must hold the truth in >= 99.9 %).
2. **the calibration** (:func:`calibration_half_widths`), exact for the declared bounds
   (:class:`iras.interfaces.noise.NoiseSpec`). The gripper camera's true pose is its nominal
   one composed with a mount error ``[Rz(phi), (ex, ey, 0)]`` in the camera frame (|ex|, |ey|
   <= ``camera_xy_m``, |phi| <= ``camera_theta_rad``); a point the nominal model back-projects
   is then the true point turned by ``-phi`` about the optical axis and moved by
   ``-Rz(-phi) (ex, ey)`` in the camera's image axes. Hence:

   * theta: at most ``camera_theta_rad``;
   * position, the turn: a point at distance ``r`` from the optical axis moves by at most
     ``2 r sin(c/2)`` (the chord of the turn), ``r`` the true point's distance from the
     optical axis: at most ``(r_rep + sqrt(2) (dxy_fit + a)) / (1 - 2 sin(c/2))`` with
     ``r_rep`` the reported point's distance from it, ``dxy_fit`` the fit's per-axis bound and
     ``a = camera_xy_m`` (the true point is within the fit's error, the translation and the
     chord of the reported one);
   * position, the translation: the square ``[-a, a]^2`` turned by the camera's yaw ``psi``
     (and by up to ``c`` more) about the vertical; per world axis its enclosure is
     ``a * max(|cos u| + |sin u|)`` over ``u`` in ``[psi - c, psi + c]`` (``a sqrt(2)`` at
     worst, ``a`` at the yaws 0, ±90°, 180° the cell's arm uses, for ``c = 0``).

   The overhead camera's calibration error (``overhead_xy_m``) is not in the bound: the pose
   comes from the gripper image alone; the overhead blob only says where to look.

Pure functions, numpy and ``math`` only. Lengths are metres, angles radians.
"""

from __future__ import annotations

import math

import numpy as np

from iras.sensing.tolerances import BOUND_K_FIT, BOUND_THETA_FLOOR, BOUND_XY_FLOOR

Bounds = tuple[tuple[float, float, float], tuple[float, float, float]]


def fit_half_widths(corners_world: np.ndarray, xy: np.ndarray, rms: float) -> tuple[float, float]:
    """``(dxy, dtheta)`` of the pose fit (see the module docstring): per-axis position
    half-width (m) and angle half-width (rad).

    Args:
        corners_world: the observed corners on their planes, (n, 2), m.
        xy: the reported reference point (m).
        rms: the fit's RMS corner residual (m).
    """
    C = np.asarray(corners_world, dtype=float).reshape(-1, 2)
    n = max(len(C), 1)
    c = C.mean(axis=0)
    rho = float(np.sqrt(np.mean(np.sum((C - c) ** 2, axis=1)))) if len(C) else 0.0
    lever = float(np.linalg.norm(np.asarray(xy, dtype=float) - c))
    rms = float(rms)
    dth = BOUND_K_FIT * rms / max(rho, 1e-6) + BOUND_THETA_FLOOR
    dxy = BOUND_K_FIT * rms / math.sqrt(n) + dth * lever + BOUND_XY_FLOOR
    return dxy, dth


def square_enclosure(half: float, u_lo: float, u_hi: float) -> float:
    """The largest per-axis extent of the square ``[-half, half]^2`` turned by an angle in
    ``[u_lo, u_hi]`` (rad): ``half * max(|cos u| + |sin u|)`` over the interval."""
    if half <= 0.0:
        return 0.0
    if u_hi - u_lo >= math.pi / 2:
        return half * math.sqrt(2.0)

    def g(u: float) -> float:
        return abs(math.cos(u)) + abs(math.sin(u))

    best = max(g(u_lo), g(u_hi))
    # the maxima of g are at pi/4 + k pi/2
    k = math.ceil((u_lo - math.pi / 4) / (math.pi / 2))
    if math.pi / 4 + k * math.pi / 2 <= u_hi:
        best = math.sqrt(2.0)
    return half * min(best, math.sqrt(2.0))


def calibration_half_widths(
    xy: np.ndarray,
    T_world_camera: np.ndarray,
    camera_xy_m: float,
    camera_theta_rad: float,
    dxy_fit: float = 0.0,
) -> tuple[float, float]:
    """``(dxy, dtheta)`` of the gripper camera's declared mount error for a part reported at
    ``xy`` (m) in an image taken from the nominal pose ``T_world_camera`` (see the module
    docstring); ``dxy_fit`` is the position's own bound (the true point is within it)."""
    a, c = float(camera_xy_m), float(camera_theta_rad)
    if a <= 0.0 and c <= 0.0:
        return 0.0, 0.0
    T = np.asarray(T_world_camera, dtype=float)
    psi = math.atan2(T[1, 0], T[0, 0])  # the camera x axis' yaw
    # the true point's distance from the optical axis: the reported one's plus the fit's
    # error, the translation and the chord itself (r <= (r_rep + d) / (1 - 2 sin(c/2)))
    chord = 2.0 * math.sin(c / 2.0)
    r_rep = float(np.linalg.norm(np.asarray(xy, dtype=float) - T[:2, 3]))
    r = (r_rep + math.sqrt(2.0) * (dxy_fit + a)) / max(1.0 - chord, 1e-9)
    turn = r * chord
    return square_enclosure(a, psi - c, psi + c) + turn, c


def vision_bounds(
    x: float,
    y: float,
    theta: float,
    corners_world: np.ndarray,
    rms: float,
    T_world_camera: np.ndarray,
    camera_xy_m: float = 0.0,
    camera_theta_rad: float = 0.0,
) -> Bounds:
    """``((x_lo, y_lo, theta_lo), (x_hi, y_hi, theta_hi))`` of a vision detection: the fit's
    half-widths plus the calibration's (see the module docstring; theta not wrapped)."""
    xy = np.array([x, y], dtype=float)
    dxy, dth = fit_half_widths(corners_world, xy, rms)
    cxy, cth = calibration_half_widths(xy, T_world_camera, camera_xy_m, camera_theta_rad, dxy)
    hx, ht = dxy + cxy, dth + cth
    return (
        (float(x - hx), float(y - hx), float(theta - ht)),
        (float(x + hx), float(y + hx), float(theta + ht)),
    )


__all__ = [
    "Bounds",
    "calibration_half_widths",
    "fit_half_widths",
    "square_enclosure",
    "vision_bounds",
]
