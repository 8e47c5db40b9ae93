"""Whole episodes in the simulated cell, judged by the simulator's own checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.geometry import load_part, placement_transform
from iras.geometry.stable_poses import pose_class
from iras.harness.episode import EpisodeRunner
from iras.sim.cell import KinematicCell
from iras.sim.faults import FaultRates
from iras.sim.truth_sensor import TruthSensor


@pytest.fixture(scope="module")
def runner():
    return EpisodeRunner("peg_in_block_clamp", sensor="truth")


def test_seed_0_assembles_cleanly(runner):
    res = runner.run(0)
    assert res.success, res.reason
    assert res.violations == []
    assert res.plan_problems == []
    assert res.final_error["position_mm"] < 1.5
    names = [e["name"] for e in res.executed]
    assert names[0] == "locate" and names[-1] == "assemble"
    assert names.count("putdown") == sum(res.regrasps.values())
    # sensing only when needed: one request per part at most without faults
    assert res.sensing_requests <= 2


def test_always_slipping_grasps_fail_with_a_reason_not_a_crash(runner):
    res = runner.run(3, FaultRates(slip=1.0))
    assert not res.success
    assert res.reason
    assert any(r["kind"] == "pickup_failed" for r in res.recoveries)
    assert res.faults["injected"].get("slip", 0) >= 1


def test_truth_sensor_reports_the_pose_placement_transform_takes():
    cell = KinematicCell(parts=("block", "peg"), seed=5)
    w = cell.world
    det = TruthSensor(cell).locate("block")
    T = placement_transform(
        pose_class(load_part("block"), det.pose_class), det.theta, (det.x, det.y)
    )
    # the same solid (up to a symmetry of the block): same centre of mass and support
    com_true = w.T_world_part["block"][:3, :3] @ load_part("block").center_mass
    com_true = com_true + w.T_world_part["block"][:3, 3]
    com_seen = T[:3, :3] @ load_part("block").center_mass + T[:3, 3]
    np.testing.assert_allclose(com_seen, com_true, atol=1e-9)
    noisy = TruthSensor(cell, noise_xy_m=0.01, noise_theta_rad=0.1, seed=1).locate("block")
    assert math.hypot(noisy.x - det.x, noisy.y - det.y) > 0
    cell.place("peg", "peg_bottom", 0.7, 0.0, 0.0)
    assert TruthSensor(cell).locate("peg").pose_class == "peg_bottom"
