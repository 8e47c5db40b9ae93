"""The overhead and gripper pipelines against the truth the test knows (the pipelines don't)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.geometry import load_part
from iras.geometry.stable_poses import canonicalize
from iras.sensing import analyse_gripper_image, analyse_overhead_image, classify, estimate_pose
from iras.sensing.contour import split_segments
from iras.sensing.image import otsu_threshold
from iras.sim.cameras import gripper_camera_pose

from .conftest import angle_error, cell_models, every_class, part_object


def test_otsu_separates_two_levels():
    img = np.full((100, 100), 50, np.uint8)
    img[30:60, 30:70] = 200
    img[0:10, :] = 5  # darker floor below the table mode: ignored
    t = otsu_threshold(img)
    assert 50 <= t < 200


def test_square_contour_has_four_corners():
    s = np.linspace(0, 1, 50, endpoint=False)
    sq = np.vstack(
        [
            np.column_stack([s * 100, 0 * s]),
            np.column_stack([100 + 0 * s, s * 100]),
            np.column_stack([100 - s * 100, 100 + 0 * s]),
            np.column_stack([0 * s, 100 - s * 100]),
        ]
    )
    poly = split_segments(sq + 10)
    assert len(poly.corners) == 4
    got = sorted(map(tuple, np.round(poly.corners).tolist()))
    assert got == [(10, 10), (10, 110), (110, 10), (110, 110)]


def test_overhead_blobs_are_where_the_parts_are(overhead_renderer, calibration, rng):
    a = part_object("block", "block_yneg", 0.3, (0.65, -0.15))
    b = part_object("peg", "peg_bottom", -1.0, (0.85, 0.2))
    _, blobs = analyse_overhead_image(
        overhead_renderer.render([a, b], None, rng).pixels, calibration, 700
    )
    assert len(blobs) == 2
    xy = sorted(b.xy for b in blobs)
    assert math.dist(xy[0], (0.65, -0.15)) < 0.012
    assert math.dist(xy[1], (0.85, 0.2)) < 0.012
    assert not any(b.overlap or b.touches_border for b in blobs)


@pytest.mark.parametrize(("part", "cls_name"), every_class())
def test_gripper_pipeline_finds_class_and_pose(part, cls_name, gripper_renderer, exemplars, rng):
    cell_set = exemplars.subset(cell_models(part))
    for yaw, off, cam_yaw in ((0.7, (0.006, -0.004), 0.0), (-2.4, (-0.009, 0.005), math.pi / 2)):
        xy = np.array([0.72, 0.05])
        obj = part_object(part, cls_name, yaw, xy)
        img = gripper_renderer.render([obj], gripper_camera_pose(*(xy + off), 0.45, cam_yaw), rng)
        obs = analyse_gripper_image(img.pixels)
        ex, d2, _ = classify(obs.features, cell_set)
        assert ex is not None and ex.pose_class == cls_name, (cls_name, d2)
        if part in ("block", "peg"):
            assert obs.n_fiducials == 1  # (block6's corner bisectors meet holes too)
        assert len(obs.marks_uv) == 1 + len(ex.templates[0].holes_xy)
        pose = estimate_pose(obs, img.camera, ex)
        assert np.linalg.norm(pose.xy - xy) < 0.001
        assert angle_error(pose.theta, yaw) < math.radians(0.5)
        assert pose.marks_unexplained == 0 and pose.holes_missing == 0


def test_symmetric_face_variant_gives_the_canonical_yaw(gripper_renderer, exemplars, rng):
    # The block resting on ypos is class block_yneg too; its canonical yaw differs by the
    # part's half-turn symmetry. Vision must report the canonical one.
    from iras.sensing.training import face_variants

    part = load_part("block")
    from iras.geometry import stable_pose_classes

    cls = next(c for c in stable_pose_classes(part) if c.name == "block_yneg")
    (_, _), (face, S_hat) = face_variants(part, cls)
    assert face == "ypos"
    from iras.geometry import placement_transform
    from iras.interfaces.camera import SceneObject

    T = placement_transform(cls, 1.1, (0.7, -0.1)) @ S_hat
    got_cls, yaw, _ = canonicalize(part, T)
    assert got_cls.name == "block_yneg"
    img = gripper_renderer.render(
        [SceneObject("block", part.mesh, T, part)], gripper_camera_pose(0.705, -0.1, 0.45), rng
    )
    obs = analyse_gripper_image(img.pixels)
    ex, _, _ = classify(obs.features, exemplars.subset(cell_models("block")))
    pose = estimate_pose(obs, img.camera, ex)
    assert pose.face == "ypos"
    assert angle_error(pose.theta, yaw) < math.radians(0.5)
    assert np.linalg.norm(pose.xy - [0.7, -0.1]) < 0.001


def test_stored_exemplars_cover_every_class(exemplars):
    names = {e.pose_class for e in exemplars.exemplars}
    assert names == {c for _, c in every_class()}
    holes = {e.pose_class: round(e.mean[3]) for e in exemplars.exemplars}
    assert holes["block_bottom"] == 1 and holes["block_top"] == 0
    assert holes["block2_bottom"] == 2 and holes["block6_bottom"] == 6
    for e in exemplars.exemplars:
        assert all(len(t.holes_xy) == holes[e.pose_class] for t in e.templates)
    # Only the xneg classes' two faces carry marks that a half turn maps onto each other.
    assert {e.pose_class for e in exemplars.exemplars if e.theta_period < 6} == {
        "block_xneg",
        "block2_xneg",
        "block6_xneg",
    }


@pytest.mark.parametrize(
    "settings", [{"noise_sigma": 5.0}, {"blur_sigma": 1.2}, {"ambient": 0.45, "gain_jitter": 0.15}]
)
def test_pipeline_copes_with_other_noise_blur_and_light(settings, exemplars, rng):
    from iras.sim.cameras import CameraRenderer, render_settings

    g = CameraRenderer("gripper", render_settings(**settings))
    for part, cls_name in (
        ("block", "block_bottom"),
        ("peg", "peg_yneg"),
        ("peg", "peg_shaft_tip"),
        ("block6", "block6_bottom"),
    ):
        xy = np.array([0.7, -0.05])
        img = g.render(
            [part_object(part, cls_name, 2.0, xy)], gripper_camera_pose(0.707, -0.046, 0.45), rng
        )
        obs = analyse_gripper_image(img.pixels)
        ex, _, _ = classify(obs.features, exemplars.subset(cell_models(part)))
        assert ex is not None and ex.pose_class == cls_name
        pose = estimate_pose(obs, img.camera, ex)
        assert np.linalg.norm(pose.xy - xy) < 0.001
        assert angle_error(pose.theta, 2.0) < math.radians(0.5)
