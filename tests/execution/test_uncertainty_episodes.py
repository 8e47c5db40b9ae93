"""The uncertainty reasoning in whole episodes: the checks before the actions, the strategies the
trace names, the switch, and an episode that ends before an action no strategy can make safe."""

from __future__ import annotations

import dataclasses

import pytest

from iras.harness.episode import EpisodeRunner
from iras.harness.scenario import load_scenario
from iras.interfaces.noise import NoiseSpec, parse_noise


@pytest.fixture(scope="module")
def truth_runner():
    return EpisodeRunner("peg_in_block_clamp", sensor="truth")


def test_every_pickup_fixture_and_assemble_is_checked_before_it(truth_runner):
    res = truth_runner.run(seed=3)
    assert res.success, res.reason
    kinds = [c["kind"] for c in res.uncertainty_checks]
    assert {"pickup", "fixture", "assemble"} <= set(kinds)
    done = [e["name"] for e in res.executed]
    assert kinds.count("pickup") >= done.count("pickup")
    for c in res.uncertainty_checks:
        assert "skipped" not in c, c  # the truth sensor reports its 3-sigma bounds
        if not c["holds"]:
            assert c.get("strategy"), c
    # the paper's peg, located to 1.5 mm (3 sigma of 0.5 mm) with 1 mm of clearance: the
    # assemble holds once a grasp squeezes out the error across the hole's axis
    last = [c for c in res.uncertainty_checks if c["kind"] == "assemble"][-1]
    assert last["holds"] or last.get("strategy", "").startswith("fine_motion")


def test_off_checks_nothing(truth_runner):
    off = EpisodeRunner("peg_in_block_clamp", sensor="truth", uncertainty=False)
    res = off.run(seed=3)
    assert res.success and res.uncertainty_checks == []


def test_a_pickup_no_strategy_makes_safe_ends_the_episode_before_it():
    # the truth sensor at 2 cm (sigma): its bounds (6 cm) exceed what opening the jaws to
    # the gripper's maximum covers, and a second look is no better
    sc = dataclasses.replace(load_scenario("peg_in_block_clamp"), noise_xy_m=0.02)
    res = EpisodeRunner(sc, sensor="truth").run(seed=3)
    assert not res.success
    assert res.reason.startswith("UncertaintyTooLarge: uncertainty: pickup(")
    assert "may reach" in res.reason and "where 5.00 mm is allowed" in res.reason
    assert "look_again" in res.reason
    assert not any(e["name"] == "pickup" for e in res.executed)
    strategies = [c.get("strategy") or "" for c in res.uncertainty_checks]
    assert any(s.startswith("look_again (open_wider: ") for s in strategies)
    assert [r["kind"] for r in res.recoveries].count("uncertainty_look_again") == 1


def test_vision_at_four_millimetres_of_camera_error_opens_wider_and_assembles():
    noise = parse_noise("camera_xy_mm=4,camera_theta_deg=1")
    assert isinstance(noise, NoiseSpec)
    res = EpisodeRunner("peg_in_block_clamp", sensor="vision", noise=noise).run(seed=1)
    assert res.success, res.reason
    strategies = [c.get("strategy", "") for c in res.uncertainty_checks]
    assert any(s.startswith("open_wider") for s in strategies)
    assert res.uncertainty_checks[-1]["kind"] == "assemble"
    assert res.uncertainty_checks[-1]["holds"]


def test_strategies_cannot_loop_when_a_regrasp_chain_is_spliced_again():
    # this throw once looked at the block again and again: each look re-spliced the regrasp
    # chain, whose pickups got new ids, and the look-again count was kept per pickup id
    noise = parse_noise("overhead_xy_mm=3,camera_xy_mm=3,camera_theta_deg=0.75")
    res = EpisodeRunner("peg_in_block_clamp", sensor="vision", noise=noise).run(seed=30001)
    looks = [r for r in res.recoveries if r["kind"] == "uncertainty_look_again"]
    assert len({r["part"] for r in looks}) == len(looks)  # at most one per part
    assert res.success or res.reason.startswith("UncertaintyTooLarge"), res.reason
