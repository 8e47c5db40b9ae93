"""A short training session reproduces the stored exemplars."""

from __future__ import annotations

import numpy as np

from iras.sensing.training import train_exemplars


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
