"""Readings vision cannot tell apart (issue 11, item 2): the detection carries the alternatives,
and execution resolves them by the jaw width of a probing grasp instead of acting on a guess.

The part is a near-square block (50 x 49 x 40 mm): lying on its ``yneg`` side it shows the
same outline from above as lying on its ``xneg`` side turned a quarter, but the jaws closing
across it measure 50 mm, not 49 mm. A sensor that reports the wrong side (with the right one as
an alternative) stands for a vision module that could not decide.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from iras.datafolders import using_data_folders
from iras.interfaces.sensor import PartDetection

SX, SY, SZ = 0.050, 0.049, 0.040


def _block(name: str) -> dict:
    """The near-square block: partgen's block (a box with a round blind hole in its top,
    named faces, a fiducial on every face, the three parallel face pairs)."""
    from iras.geometry.partgen import block_part

    return block_part(name, (SX, SY, SZ), hole_radius=0.010, hole_depth=0.025)


@pytest.fixture
def sq_data(tmp_path):
    d = tmp_path / "data"
    (d / "parts").mkdir(parents=True)
    (d / "scenarios").mkdir()
    (d / "parts" / "sqb.json").write_text(json.dumps(_block("sqb")))
    (d / "scenarios" / "sqb_place.json").write_text(
        json.dumps(
            {
                "format": "iras-scenario/2",
                "goal": "placed(sqb, regrasp_area, sqb_bottom, _)",
                "parts": {"sqb": "sqb"},
            }
        )
    )
    with using_data_folders([d]):
        yield d


def _corners(T) -> np.ndarray:
    hx, hy = SX / 2, SY / 2
    c = np.array([[x, y, z, 1.0] for x in (-hx, hx) for y in (-hy, hy) for z in (0.0, SZ)])
    return (np.asarray(T) @ c.T).T[:, :3]


def look_alike_reading(model, true_cls: str, T_true, other_cls: str) -> tuple[float, float, float]:
    """The (x, y, theta) of class ``other_cls`` whose box corners come nearest those of the
    true pose: the reading a vision module fooled by the outline would give."""
    from iras.geometry import placement_transform
    from iras.geometry.stable_poses import pose_class

    cls = pose_class(model, other_cls)
    truth = _corners(T_true)
    best = None
    for deg in range(0, 360):
        th = math.radians(deg)
        T = placement_transform(cls, th, (0.0, 0.0))
        pts = _corners(T)
        shift = truth[:, :2].mean(axis=0) - pts[:, :2].mean(axis=0)
        pts[:, :2] += shift
        err = sum(float(np.min(np.linalg.norm(pts - p, axis=1))) for p in truth)
        if best is None or err < best[0]:
            best = (err, th, shift)
    _, th, shift = best  # placed at (0, 0), the centre of mass was there: now at the shift
    return float(shift[0]), float(shift[1]), th


class FooledSensor:
    """The truth sensor, except that whenever the part lies on a side it reports the other
    side (what the outline alone allows) with the truth as the alternative: looking again
    does not help, as with a vision module that cannot tell the two apart."""

    source = "fooled"

    def __init__(self, truth, model):
        self.truth, self.model, self.fooled = truth, model, 0

    def locate(self, part, hint_xy=None):
        d = self.truth.locate(part, hint_xy=hint_xy)
        sides = {"sqb_yneg": "sqb_xneg", "sqb_xneg": "sqb_yneg"}
        if d.pose_class not in sides:
            return d
        from iras.geometry import placement_transform
        from iras.geometry.stable_poses import pose_class

        T_true = placement_transform(pose_class(self.model, d.pose_class), d.theta, (d.x, d.y))
        x, y, th = look_alike_reading(self.model, d.pose_class, T_true, sides[d.pose_class])
        self.fooled += 1
        truth_reading = {"pose_class": d.pose_class, "x": d.x, "y": d.y, "theta": d.theta}
        return PartDetection(
            part,
            sides[d.pose_class],
            x,
            y,
            th,
            source="fooled",
            info={"alternatives": [truth_reading]},
        )


def test_reading_widths_tell_the_two_sides_apart(sq_data):
    from iras.execution.belief import reading_for_width, reading_widths
    from iras.geometry import load_part, pickup_grasps, placement_transform
    from iras.geometry.stable_poses import pose_class

    model = load_part("sqb")
    T_true = placement_transform(pose_class(model, "sqb_yneg"), 0.3, (0.6, -0.1))
    x, y, th = look_alike_reading(model, "sqb_yneg", T_true, "sqb_xneg")
    T_wrong = placement_transform(pose_class(model, "sqb_xneg"), th, (x, y))
    assert (
        np.max(
            np.abs(
                np.sort(_corners(T_wrong)[:, :2], axis=0) - np.sort(_corners(T_true)[:, :2], axis=0)
            )
        )
        < 0.002
    )
    truth = {"pose_class": "sqb_yneg", "x": 0.6, "y": -0.1, "theta": 0.3}
    # a grasp across the block from above under the wrong reading: 49 mm; really 50 mm
    across = [g for g in pickup_grasps(model, "sqb_xneg") if abs(g.width - SY) < 1e-6]
    assert across
    g = across[0]
    widths = reading_widths(model, [truth], g, T_wrong)
    assert len(widths) == 1 and widths[0][1] == pytest.approx(SX, abs=1e-6)
    assert reading_for_width(model, [truth], g, T_wrong, SX + 0.0001, 0.003) == truth
    assert reading_for_width(model, [truth], g, T_wrong, SY + 0.0001, 0.003) is None


def test_a_wrong_reading_is_resolved_by_a_probing_grasp(sq_data):
    from iras.geometry import load_part
    from iras.harness.episode import EpisodeRunner
    from iras.sim.truth_sensor import TruthSensor

    class Runner(EpisodeRunner):
        def make_sensor(self, cell, seed):
            super().make_sensor(cell, seed)
            self.fooled = FooledSensor(TruthSensor(cell, seed=seed), load_part("sqb"))
            return self.fooled

    runner = Runner("sqb_place", sensor="truth")
    resolved = 0
    for seed in range(60, 120):
        res = runner.run(seed)
        if not runner.fooled.fooled:
            continue
        kinds = [r["kind"] for r in res.recoveries]
        assert res.success, (seed, res.reason, kinds)
        if "ambiguity_resolved" in kinds:
            resolved += 1
            rec = next(r for r in res.recoveries if r["kind"] == "ambiguity_resolved")
            assert rec["is_"] != rec["read"] and rec["width_mm"] == pytest.approx(50, abs=1)
        if resolved >= 3:
            break
    assert resolved >= 3
