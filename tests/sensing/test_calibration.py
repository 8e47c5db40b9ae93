"""Two-plane calibration of the overhead camera and the inverse perspective transform."""

from __future__ import annotations

import numpy as np
import pytest

from iras.sensing.calibration import (
    CalibrationError,
    apply_homography,
    calibrate_two_plane,
    fit_homography,
)
from iras.sensing.training import calibrate_overhead


def test_homography_recovers_a_projective_map():
    H = np.array([[1.2, 0.1, 3.0], [-0.2, 0.9, -1.0], [1e-3, 2e-3, 1.0]])
    rng = np.random.default_rng(1)
    src = rng.uniform(-100, 100, (30, 2))
    dst = apply_homography(H, src)
    np.testing.assert_allclose(apply_homography(fit_homography(src, dst), src), dst, atol=1e-8)


def test_calibration_maps_pixels_to_world_points(studio, overhead_renderer):
    calib = calibrate_overhead(studio, seed=3)
    assert max(calib.rms_px) < 0.3
    # Ground truth from the renderer's (tilted) camera, which the calibration never saw.
    cam = overhead_renderer.camera()
    rng = np.random.default_rng(2)
    p = np.column_stack(
        [rng.uniform(0.3, 1.3, 40), rng.uniform(-0.7, 0.7, 40), rng.uniform(0, 0.1, 40)]
    )
    uv, _ = cam.project(p)
    xy = calib.to_plane(uv, p[:, 2])
    assert np.abs(xy - p[:, :2]).max() < 0.0015


def test_stored_calibration_matches_the_camera(calibration, overhead_renderer):
    cam = overhead_renderer.camera()
    p = np.array([[0.6, -0.2, 0.0], [0.9, 0.25, 0.03]])
    uv, _ = cam.project(p)
    np.testing.assert_allclose(calibration.to_plane(uv, p[:, 2]), p[:, :2], atol=0.0015)


def test_calibration_refuses_missing_markers(overhead_renderer):
    with pytest.raises(CalibrationError):
        calibrate_two_plane(
            [(0.0, np.zeros((480, 640), np.uint8), np.zeros((4, 2)), np.zeros((4, 2)))]
        )
    blank = np.full((480, 640), 50, np.uint8)
    with pytest.raises(CalibrationError):
        calibrate_two_plane(
            [
                (0.0, blank, np.zeros((4, 2)), np.zeros((4, 2))),
                (0.3, blank, np.zeros((4, 2)), np.zeros((4, 2))),
            ]
        )
