"""The execution's boxes (iras/execution/uncertainty.py): what a locate, a pickup, a putdown, a
fixture and an assemble leave of the pose errors, the checks before the actions, and the pair of
grasps that squeezes out the error the first grasp left (Sec. VIII item 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.execution.uncertainty import UncertaintyTooLarge, UncertaintyTracker
from iras.geometry import load_cell, load_part
from iras.geometry.grasp_sets import fixture_grasps, fixture_pose_for, mate_grasps
from iras.geometry.grasps import pickup_grasps
from iras.geometry.mates import mated_pose
from iras.geometry.stable_poses import placement_transform, pose_class
from iras.interfaces.noise import NoiseSpec
from iras.interfaces.sensor import PartDetection

PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]


def _located(tr: UncertaintyTracker, part: str, cls_name: str, xy, theta, e_xy, e_th):
    model = load_part(part)
    cls = pose_class(model, cls_name)
    T = placement_transform(cls, theta, xy)
    det = PartDetection(
        part,
        cls_name,
        xy[0],
        xy[1],
        theta,
        bounds=(
            (xy[0] - e_xy, xy[1] - e_xy, theta - e_th),
            (xy[0] + e_xy, xy[1] + e_xy, theta + e_th),
        ),
    )
    tr.located(det, T, model.center_mass)
    return model, cls, T


def _block_fixtured(tr: UncertaintyTracker, e_xy: float):
    block, cls, T = _located(tr, "block", "block_bottom", (0.62, 0.1), 0.4, e_xy, 0.01)
    fp = fixture_pose_for("block", "clamp", PAIRS)
    ok = {g.id for g in fixture_grasps("block", "clamp", PAIRS)}
    g = next(g for g in pickup_grasps(block, cls) if g.id in ok)
    assert tr.check_pickup("pickup(block)", "block", g, T).holds
    tr.picked("block", block, g, T)
    assert tr.check_fixture("fixture(block)", "block", g, fp).holds
    tr.fixtured("block", g, fp)
    return fp


def test_locate_widens_the_translation_by_the_turn_about_the_centre_of_mass():
    tr = UncertaintyTracker(NoiseSpec(), load_cell())
    model, _, T = _located(tr, "peg", "peg_yneg", (0.8, -0.1), 1.0, 0.001, 0.02)
    pb = tr.parts["peg"]
    c = T[:3, :3] @ model.center_mass + T[:3, 3]
    r = math.hypot(*(T[:2, 3] - c[:2]))
    assert r > 0.005  # the peg's origin is not its centre of mass
    _, hi = pb.box.interval("dx")
    assert hi == pytest.approx(0.001 + 2 * r * math.sin(0.01))
    assert pb.box.interval("dtheta") == pytest.approx((-0.02, 0.02))
    # a detection without bounds leaves nothing known: the check says so
    tr.located(PartDetection("peg", "peg_yneg", 0.8, -0.1, 1.0), T, model.center_mass)
    rec = tr.check_pickup("pickup(peg)", "peg", pickup_grasps(model, "peg_yneg")[0], T)
    assert rec.holds is None and "no bounds" in rec.skipped


def test_pickup_check_fails_past_half_the_spare_opening_and_says_by_how_much():
    peg = load_part("peg")
    cls = pose_class(peg, "peg_yneg")
    g = pickup_grasps(peg, cls)[0]
    spare = (g.pregrasp_opening - g.width) / 2
    for e, holds in ((0.5 * spare, True), (1.5 * spare, False)):
        tr = UncertaintyTracker(NoiseSpec(), load_cell())
        _, _, T = _located(tr, "peg", "peg_yneg", (0.8, -0.1), 0.3, e, 0.0)
        rec = tr.check_pickup("pickup(peg, g, pos)", "peg", g, T)
        assert rec.holds is holds
    err = rec.too_large(["look_again"])
    assert isinstance(err, UncertaintyTooLarge)
    assert err.values["tolerance"] == pytest.approx(spare, rel=1e-6)
    assert abs(err.values["bound"]) > spare
    assert "pickup(peg, g, pos)" in str(err) and "look_again" in str(err)


def test_the_jaws_squeeze_their_axis_and_the_clamp_keeps_the_block_exact():
    tr = UncertaintyTracker(NoiseSpec(), load_cell())
    fp = _block_fixtured(tr, 0.003)
    pb = tr.parts["block"]
    assert pb.state == "fixtured" and pb.fixture == "clamp"
    # grasped across one axis and clamped across the other: both sensing errors are gone
    for v in ("dx", "dy"):
        lo, hi = pb.box.interval(v)
        assert max(abs(lo), abs(hi)) < 0.0005
    # relative to the fixture frame, at FTm
    T_wf = load_cell().fixture("clamp").T_world_fixture
    np.testing.assert_allclose(T_wf @ pb.T_ref_part, fp.T_world_fixtured, atol=1e-12)


def test_a_pair_of_grasps_squeezes_out_what_the_first_left():
    tr = UncertaintyTracker(NoiseSpec(), load_cell())
    _block_fixtured(tr, 0.003)
    peg, cls, T = _located(tr, "peg", "peg_yneg", (0.85, -0.15), 0.7, 0.0025, 0.005)
    mate = mated_pose("peg_in_block_hole")
    serving = {g.id for g in mate_grasps("peg", "peg_in_block_hole", "clamp", PAIRS)}
    grasps = [g for g in pickup_grasps(peg, cls) if g.id in serving]
    held = {}
    for g in grasps:
        tr.parts.pop("peg")
        _located(tr, "peg", "peg_yneg", (0.85, -0.15), 0.7, 0.0025, 0.005)
        tr.picked("peg", peg, g, T)
        held[g.id] = tr.check_assemble("assemble(peg, block)", "peg", "block", mate)
    # the grasps that leave the sensing error across the hole axis fail (2.5 mm against
    # 1 mm of clearance), those whose jaws squeeze it hold
    failing = [g for g in grasps if held[g.id].holds is False]
    holding = [g for g in grasps if held[g.id].holds]
    assert failing and holding
    first = failing[0]
    assert tr.lateral_bound(held[first.id], mate.clearance) > 0.002
    tr.parts.pop("peg")
    _located(tr, "peg", "peg_yneg", (0.85, -0.15), 0.7, 0.0025, 0.005)
    tr.picked("peg", peg, first, T)
    # put down where it was and picked up again with a second grasp: some make it hold
    place = placement_transform(cls, 0.7, (0.85, -0.15))
    preds = [
        tr.predicted_mate_after_regrasp("peg", "block", mate, peg, first, place, g)
        for g in grasps
        if g.id != first.id
    ]
    assert any(p is not None and p.holds for p in preds)
    # the prediction leaves the tracker as it was
    assert tr.check_assemble("assemble(peg, block)", "peg", "block", mate).holds is False


def test_declared_clamp_and_grasp_errors_widen_the_boxes():
    quiet = UncertaintyTracker(NoiseSpec(), load_cell())
    noisy = UncertaintyTracker(
        NoiseSpec(clamp_xy_m=0.002, clamp_theta_rad=0.01, grasp_shift_m=0.001, grasp_turn_rad=0.02),
        load_cell(),
    )
    fb = noisy.fixture_box("clamp")
    assert max(abs(x) for x in fb.interval("dxf")) >= 0.002
    assert fb.interval("dthetaf") == pytest.approx((-0.01, 0.01))
    assert quiet.fixture_box("clamp").interval("dxf") == (0.0, 0.0)
    for tr in (quiet, noisy):
        peg, cls, T = _located(tr, "peg", "peg_yneg", (0.85, -0.15), 0.7, 0.001, 0.005)
        tr.picked("peg", peg, pickup_grasps(peg, cls)[0], T)
    q, n = quiet.parts["peg"].box, noisy.parts["peg"].box
    assert n.interval("hz")[1] == pytest.approx(q.interval("hz")[1] + 0.001)
    assert n.interval("hry")[1] == pytest.approx(q.interval("hry")[1] + 0.02)
