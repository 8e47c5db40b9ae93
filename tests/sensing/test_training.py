"""A short training session reproduces the stored exemplars; a part trains the same whichever
parts come with it; training some parts keeps the others' exemplars."""

from __future__ import annotations

import numpy as np

from iras.geometry.parts import known_parts
from iras.sensing import ExemplarSet
from iras.sensing.exemplars import alike_classes
from iras.sensing.training import train, train_exemplars


def test_short_training_agrees_with_stored_exemplars(studio, exemplars):
    got, calib = train_exemplars(
        studio, views_per_face=3, template_views=2, overhead_views=2, seed=9, parts=("peg",)
    )
    assert max(calib.rms_px) < 0.3
    assert {e.pose_class for e in got.exemplars} == {
        e.pose_class for e in exemplars.exemplars if e.part == "peg"
    }
    for e in got.exemplars:
        ref = exemplars.by_class(e.pose_class)
        assert e.mean[2] == ref.mean[2] and e.mean[3] == ref.mean[3]  # corners, holes
        assert abs(e.mean[0] / ref.mean[0] - 1) < 0.02  # area
        assert abs(e.mean[1] / ref.mean[1] - 1) < 0.02  # perimeter
        assert [t.face for t in e.templates] == [t.face for t in ref.templates]
        for t, r in zip(e.templates, ref.templates, strict=True):
            # Convex corners are fixed points of the part; concave ones (shaft against
            # shoulder) move with the viewpoint, and the pose fit leaves them out.
            assert np.array_equal(t.convex, r.convex)
            assert np.abs(t.corners - r.corners)[r.convex].max() < 0.0008
            assert np.abs(t.corners - r.corners).max() < 0.003
            assert np.abs(t.heights - r.heights)[r.convex].max() < 0.003
            assert np.linalg.norm(t.fiducial_xy - r.fiducial_xy) < 0.001


def test_stored_exemplars_hold_every_shipped_model(exemplars):
    assert exemplars.models == known_parts()
    assert set(exemplars.meta["seconds_per_part"]) == set(known_parts())
    alike = alike_classes(exemplars)
    # No two classes of one model look alike; peg and peg2 (block and block2, but for the
    # bottom classes' holes) have the same shape.
    assert all(a.split("_")[0] != b.split("_")[0] for a, b, _ in alike)
    pairs = {(a, b) for a, b, _ in alike}
    assert ("peg_yneg", "peg2_yneg") in pairs and ("block_top", "block2_top") in pairs
    assert ("block_bottom", "block2_bottom") not in pairs


def test_a_part_trains_the_same_whichever_parts_come_with_it(studio, calibration):
    kw = dict(views_per_face=2, template_views=2, overhead_views=1, seed=5, calibration=calibration)
    alone, _ = train_exemplars(studio, parts=("peg6",), **kw)
    again, _ = train_exemplars(studio, parts=("peg", "peg6"), **kw)
    for e in alone.exemplars:
        f = again.by_class(e.pose_class)
        assert np.array_equal(e.mean, f.mean) and np.array_equal(e.spread, f.spread)
        assert np.array_equal(e.templates[0].corners, f.templates[0].corners)


def test_training_some_parts_keeps_the_others(studio, calibration, exemplars, tmp_path):
    path = tmp_path / "exemplars.json"
    exemplars.save(path)
    got, _ = train(
        studio,
        views_per_face=2,
        exemplar_path=path,
        calibration_path=tmp_path / "calibration.json",
        parts=["peg6"],
        template_views=2,
        overhead_views=1,
        calibration=calibration,
    )
    stored = ExemplarSet.load(path)
    assert stored.models == exemplars.models
    for e in stored.exemplars:
        ref = exemplars.by_class(e.pose_class)
        if e.part == "peg6":
            assert e.n_views == 2 * len(e.templates) and e.n_views != ref.n_views
        else:
            assert np.array_equal(e.mean, ref.mean) and e.n_views == ref.n_views
    assert got.by_class("peg6_bottom").n_views == 2


def test_a_class_resting_on_an_edge_and_a_tip_is_trained_and_located(tmp_path, studio, rng):
    # A peg with a flat, wide head also rests tipped on a head edge and its shaft tip (pose
    # classes on convex-hull facets, no named face down): the fiducial looking most nearly up
    # is on a tilted face, and each facet the symmetries make equivalent is a face variant.
    import json
    import math

    from iras.datafolders import using_data_folders
    from iras.geometry import load_part, placement_transform, stable_pose_classes
    from iras.geometry.partgen import block_part, box_peg_part
    from iras.interfaces.camera import SceneObject
    from iras.sensing import analyse_gripper_image, classify, estimate_pose
    from iras.sensing.training import face_variants
    from iras.sim.cameras import gripper_camera_pose

    from .conftest import angle_error

    (tmp_path / "parts").mkdir()
    for spec in (
        box_peg_part("flatpeg", (0.05, 0.04, 0.02), 0.012, 0.02, block="flatblock"),
        block_part("flatblock", (0.08, 0.06, 0.036), 0.013, 0.025),
    ):
        (tmp_path / "parts" / f"{spec['name']}.json").write_text(json.dumps(spec))
    with using_data_folders([tmp_path]):
        part = load_part("flatpeg")
        hull = [c for c in stable_pose_classes(part) if c.face not in part.faces]
        assert hull and max(c.probability for c in hull) > 0.1
        got, _ = train_exemplars(
            studio, views_per_face=3, template_views=2, overhead_views=1, parts=("flatpeg",)
        )
        for cls in hull:
            ex = got.by_class(cls.name)
            assert [t.face for t in ex.templates] == [f for f, _ in face_variants(part, cls)]
        cls = max(hull, key=lambda c: c.probability)
        ex = got.by_class(cls.name)
        for face, S_hat in face_variants(part, cls):
            xy = np.array([0.74, -0.03])
            T = placement_transform(cls, 0.9, xy) @ S_hat
            img = studio.gripper.render(
                [SceneObject("flatpeg", part.mesh, T, part)],
                gripper_camera_pose(xy[0] + 0.004, xy[1] - 0.003, 0.45),
                rng,
            )
            obs = analyse_gripper_image(img.pixels)
            found, _, _ = classify(obs.features, got)
            assert found is not None and found.pose_class == cls.name
            pose = estimate_pose(obs, img.camera, found)
            assert pose is not None and pose.face == face
            assert np.linalg.norm(pose.xy - xy) < 0.002
            assert angle_error(pose.theta, 0.9) < math.radians(1.0)
