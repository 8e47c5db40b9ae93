"""The vision sensor's bounds (iras.sensing.bounds, docs/noise.md): the pure formula, and the
bounds of located parts holding the truth under the declared camera errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.interfaces.noise import parse_noise
from iras.sensing.bounds import calibration_half_widths, square_enclosure, vision_bounds


def test_square_enclosure():
    assert square_enclosure(1.0, 0.0, 0.0) == pytest.approx(1.0)
    assert square_enclosure(1.0, math.pi / 2, math.pi / 2) == pytest.approx(1.0)
    assert square_enclosure(1.0, 0.7, 0.9) == pytest.approx(math.sqrt(2))  # holds pi/4
    assert square_enclosure(1.0, 0.1, 0.2) == pytest.approx(math.cos(0.2) + math.sin(0.2))
    assert square_enclosure(0.0, 0.0, 1.0) == 0.0
    # the enclosure holds every turned corner
    rng = np.random.default_rng(0)
    for _ in range(200):
        lo = rng.uniform(-4, 4)
        hi = lo + rng.uniform(0, 0.3)
        h = square_enclosure(1.0, lo, hi)
        for u in np.linspace(lo, hi, 7):
            c, s = math.cos(u), math.sin(u)
            pts = np.array([[c * a - s * b, s * a + c * b] for a in (-1, 1) for b in (-1, 1)])
            assert np.abs(pts).max() <= h + 1e-12


def test_calibration_bound_holds_every_mount_error():
    """Back-projecting with the nominal camera errs by a turn about the optical axis and a
    translation: every drawn error stays inside the calibration half-widths."""
    from iras.sim.cameras import gripper_camera_pose
    from iras.sim.noise import T_camera_true_camera

    a, c = 0.002, math.radians(0.5)
    rng = np.random.default_rng(1)
    for _ in range(300):
        yaw = float(rng.choice([0.0, math.pi / 2, -math.pi / 2, math.pi]))
        T_nom = gripper_camera_pose(0.8, 0.1, 0.45, yaw)
        p_true = np.array([0.8, 0.1, 0.0]) + np.r_[rng.uniform(-0.06, 0.06, 2), 0.0]
        e = {"x_m": rng.uniform(-a, a), "y_m": rng.uniform(-a, a), "theta_rad": rng.uniform(-c, c)}
        T_true = T_nom @ T_camera_true_camera(e)
        # the point the nominal model reports: the true camera's view of it, seen as nominal
        p_rep = T_nom @ np.linalg.inv(T_true) @ np.r_[p_true, 1.0]
        hxy, hth = calibration_half_widths(p_rep[:2], T_nom, a, c)
        assert np.abs(p_rep[:2] - p_true[:2]).max() <= hxy
        assert hth == c


def test_bounds_contain_the_vision_pose_under_camera_errors():
    """A few located parts with camera mount errors and noisier images: the truth inside the
    bounds (the Monte-Carlo of docs/noise.md does this over many renders)."""
    from iras.errors import SensingFailure
    from iras.sensing import VisionSensor
    from iras.sim.cameras import CameraRenderer, settings_for_noise
    from iras.sim.cell import KinematicCell

    spec = parse_noise("camera_xy_mm=2,camera_theta_deg=0.5,pixel_sigma=6,blur_px=1.5")
    located = 0
    for seed in (3, 4):
        cell = KinematicCell(seed=seed, noise=spec)
        st = settings_for_noise(spec)
        cell.attach_camera("overhead", CameraRenderer("overhead", st))
        cell.attach_camera("gripper", CameraRenderer("gripper", st))
        vs = VisionSensor(cell, noise=spec)
        thrown = next(e for e in cell.events if e.kind == "throw").data["parts"]
        for part, (cls, x, y, th) in thrown.items():
            try:
                d = vs.locate(part)
            except SensingFailure:
                continue
            assert d.pose_class == cls
            (x_lo, y_lo, t_lo), (x_hi, y_hi, t_hi) = d.bounds
            assert x_lo <= x <= x_hi and y_lo <= y <= y_hi
            t = d.theta + math.remainder(th - d.theta, d.info["theta_period"])
            assert t_lo <= t <= t_hi
            # the calibration part is in: wider than the camera's own translation bound
            assert x_hi - d.x > spec.camera_xy_m
            located += 1
    assert located >= 3


def test_bounds_without_calibration_are_the_fit_alone():
    C = np.array([[0.0, 0.0], [0.04, 0.0], [0.04, 0.02], [0.0, 0.02]])
    T = np.eye(4)
    lo, hi = vision_bounds(0.02, 0.01, 0.3, C, 1e-5, T)
    assert hi[0] - 0.02 == pytest.approx(0.02 - lo[0])
    assert 0 < hi[0] - 0.02 < 0.001 and 0 < hi[2] - 0.3 < 0.01
