"""The execution planner's handling of sensing: a failed locate is retried elsewhere and
reported with its reason; a theta known modulo a period is used canonically."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.errors import SensingFailure
from iras.execution.belief import Belief, canonical_theta
from iras.harness.episode import EpisodeResult, EpisodeRunner
from iras.interfaces.sensor import PartDetection
from iras.kinematics.collision import CollisionScene
from iras.sim.cell import KinematicCell


@pytest.fixture(scope="module")
def runner():
    return EpisodeRunner("peg_in_block_clamp", sensor="truth")


def _episode(runner, seed=0):
    cell = KinematicCell(runner.cell_model, parts=runner.scenario.parts, seed=seed)
    res = EpisodeResult(seed=seed, scenario=runner.scenario.name, sensor="truth")
    return runner.execution(cell, seed, res), cell, res


def test_a_failed_locate_is_retried_then_reported_with_its_reason(runner):
    ep, cell, res = _episode(runner)
    ep.sense("peg")  # on the table: found at the first look
    assert res.sensing_requests == 1
    cell._sim.w.held = "peg"  # the simulated truth: in the gripper, where no sensor sees it
    with pytest.raises(SensingFailure):
        ep.sense("peg")
    # looked again: where it was believed, then unaided
    assert res.sensing_requests == 3
    assert res.reason.startswith("sensing: not_found (peg, 2 look(s)")
    assert "sensing peg failed" in "\n".join(res.trace)


def test_the_episode_reason_is_the_sensing_reason(runner):
    ep, cell, res = _episode(runner, seed=1)
    cell._sim.w.held = "block"
    with pytest.raises(SensingFailure):
        ep.run()
    assert res.reason.startswith("sensing: not_found (block")


def test_canonical_theta():
    assert canonical_theta(3.0, math.pi) == pytest.approx(3.0 - math.pi)
    assert canonical_theta(-3.0, math.pi) == pytest.approx(math.pi - 3.0)
    assert canonical_theta(0.3, math.pi, near=0.3 + math.pi) == pytest.approx(
        0.3 + math.pi - 2 * math.pi
    )
    assert canonical_theta(0.3, 2 * math.pi, near=2.0) == pytest.approx(0.3)


def test_a_half_turn_symmetric_detection_keeps_one_pose(runner):
    scene = CollisionScene(runner.robot, runner.cell_model)
    belief = Belief(["block"], scene)
    cls = "block_bottom"  # a half turn about the vertical is a symmetry of the block here
    info = {"theta_period": math.pi}
    b = belief.sensed(PartDetection("block", cls, 0.6, 0.1, 3.0, info=info))
    T_first = b.T_world_part.copy()
    # the representative in [-pi/2, pi/2] was used, not 3.0
    b2 = Belief(["block"], scene).sensed(
        PartDetection("block", cls, 0.6, 0.1, 3.0 - math.pi, info=info)
    )
    assert np.allclose(T_first, b2.T_world_part)
    # sensed again, the tie falling the other way: the same pose as before
    b = belief.sensed(PartDetection("block", cls, 0.6, 0.1, 3.0 - math.pi + 0.001, info=info))
    yaw_first = math.atan2(T_first[1, 0], T_first[0, 0])
    yaw = math.atan2(b.T_world_part[1, 0], b.T_world_part[0, 0])
    assert abs(math.remainder(yaw - yaw_first, 2 * math.pi)) < 0.01
    # without a period, theta is taken as it is
    b3 = Belief(["block"], scene).sensed(PartDetection("block", cls, 0.6, 0.1, 3.0))
    assert not np.allclose(b3.T_world_part[:3, :3], T_first[:3, :3])


def test_a_period_that_is_no_symmetry_keeps_the_sensors_theta(runner):
    # block_xneg looks alike after a half turn, but the two placements differ (the hole)
    scene = CollisionScene(runner.robot, runner.cell_model)
    det = PartDetection("block", "block_xneg", 0.6, 0.1, 3.0, info={"theta_period": math.pi})
    b = Belief(["block"], scene).sensed(det)
    plain = Belief(["block"], scene).sensed(PartDetection("block", "block_xneg", 0.6, 0.1, 3.0))
    assert np.allclose(b.T_world_part, plain.T_world_part)
