"""The simulated cameras: pinhole model, rendering, noise from the seed."""

from __future__ import annotations

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.geometry import load_part
from iras.sim.cameras import (
    CameraRenderer,
    gripper_camera_pose,
    render_settings,
    triangle_occlusion,
)

from .conftest import part_object


def test_project_and_backproject_round_trip(overhead_renderer):
    cam = overhead_renderer.camera()
    rng = np.random.default_rng(0)
    p = np.column_stack(
        [rng.uniform(0.3, 1.3, 50), rng.uniform(-0.7, 0.7, 50), rng.uniform(0, 0.1, 50)]
    )
    uv, z = cam.project(p)
    assert np.all(z > 1.4)
    back = cam.backproject_to_plane(uv, p[:, 2])
    np.testing.assert_allclose(back, p, atol=1e-9)


def test_overhead_camera_sees_the_whole_table(overhead_renderer):
    cam = overhead_renderer.camera()
    corners = np.array([[0.25, -0.8, 0], [1.4, -0.8, 0], [0.25, 0.8, 0], [1.4, 0.8, 0]])
    uv, _ = cam.project(corners)
    assert np.all((uv[:, 0] > 0) & (uv[:, 0] < 639) & (uv[:, 1] > 0) & (uv[:, 1] < 479))


def test_render_is_uint8_and_seeded(gripper_renderer):
    obj = part_object("block", "block_bottom", 0.4, (0.7, 0.0))
    T = gripper_camera_pose(0.7, 0.0, 0.45)
    a = gripper_renderer.render([obj], T, np.random.default_rng(5))
    b = gripper_renderer.render([obj], T, np.random.default_rng(5))
    c = gripper_renderer.render([obj], T, np.random.default_rng(6))
    assert a.pixels.dtype == np.uint8 and a.pixels.shape == (480, 640)
    assert np.array_equal(a.pixels, b.pixels)
    assert not np.array_equal(a.pixels, c.pixels)
    assert a.camera.T_world_camera[2, 3] == pytest.approx(0.45)


def test_part_is_bright_hole_and_fiducial_dark(gripper_renderer):
    # block_bottom: the top face with its hole and its fiducial faces the camera.
    obj = part_object("block", "block_bottom", 0.0, (0.7, 0.0))
    img, depth = gripper_renderer.render_depth([obj], gripper_camera_pose(0.7, 0.0, 0.45))
    cam = img.camera
    px = img.pixels.astype(int)
    table = px[5, 5]
    ((u, v),), _ = cam.project(
        np.array([[0.7 + 0.025, 0.0, 0.04]])
    )  # on the top face, off the hole
    assert px[int(v), int(u)] > table + 80
    ((u, v),), _ = cam.project(np.array([[0.7, 0.0, 0.01]]))  # the hole's floor
    assert px[int(v), int(u)] < table + 10
    fid = load_part("block").fiducials[0]  # on the top face
    c = fid.vertices.mean(axis=0) + np.array([0.7, 0.0, 0.0])
    ((u, v),), _ = cam.project(c[None])
    assert px[round(v), round(u)] < table
    # The depth map measures the top face: camera 0.45 above the table, face at 0.04.
    ((u, v),), _ = cam.project(np.array([[0.7 + 0.03, 0.01, 0.04]]))
    assert depth[int(v), int(u)] == pytest.approx(0.41, abs=1e-4)


def test_noise_free_settings_give_a_clean_table(rng):
    r = CameraRenderer(
        "gripper",
        render_settings(noise_sigma=0.0, gain_jitter=0.0, gradient_jitter=0.0, vignetting=0.0),
    )
    img = r.render([], gripper_camera_pose(0.7, 0.0, 0.45), rng)
    assert img.pixels.min() == img.pixels.max()


def test_hole_occlusion_is_darker_than_top_face():
    part = load_part("block")
    occ = triangle_occlusion(part.mesh)
    floor = part.faces["hole_floor"].triangles
    top = part.faces["top"].triangles
    assert occ[floor].max() < 0.5 < occ[top].min()


def test_bad_inputs_are_refused(gripper_renderer):
    with pytest.raises(InvalidValue):
        gripper_renderer.camera(None)  # the gripper camera has no fixed pose
    with pytest.raises(InvalidValue):
        gripper_renderer.camera(np.full((4, 4), np.nan))
    with pytest.raises(InvalidValue):
        CameraRenderer("side")
    with pytest.raises(InvalidValue):
        render_settings(noise=1.0)
