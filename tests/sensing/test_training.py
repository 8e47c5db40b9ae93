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
