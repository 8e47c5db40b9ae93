"""General execution (issue 10): every shipped scenario assembles, user actions run through
their executors, a plan with an action nothing carries out stops before any motion."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from iras.cli import main
from iras.execution.executors import ExecutorModuleError, MissingExecutor, load_registry
from iras.harness.episode import EpisodeRunner
from iras.harness.scenario import load_scenario, scenario_names

REPO = Path(__file__).resolve().parents[2]
INSPECT = REPO / "examples" / "inspect"
TOOL_RACK = REPO / "examples" / "rules" / "tool_rack.pl"

# one seed per scenario, not the seed the other tests use; kpeg_6 is the slowest (~3 s)
SEEDS = {name: 40 + i for i, name in enumerate(scenario_names())}


@pytest.mark.parametrize("name", scenario_names())
def test_every_shipped_scenario_assembles(name):
    runner = EpisodeRunner(load_scenario(name), sensor="truth")
    res = runner.run(SEEDS[name])
    assert res.success, res.reason
    # success is read from the goal: one check per goal condition, each judged true
    assert len(res.goal_checks) == len(runner.plan.goal)
    assert all(c["ok"] for c in res.goal_checks)
    assert not res.violations and not res.plan_problems


def test_the_stored_goal_unfixtures_and_stores_the_assembly():
    res = EpisodeRunner(load_scenario("peg_in_block_stored"), sensor="truth").run(3)
    assert res.success, res.reason
    names = [e["name"] for e in res.executed]
    assert names.index("unfixture") > names.index("assemble")
    assert names[-1] == "putdown" and "storage_bin" in res.executed[-1]["args"]
    placed = [c for c in res.goal_checks if c["condition"].startswith("placed(")]
    assert placed and placed[0]["ok"] and placed[0]["error"]["outside_mm"] == 0


def test_a_user_action_runs_through_its_executor_and_is_judged():
    sc = load_scenario(str(INSPECT / "inspect_block.json"))
    runner = EpisodeRunner(sc, sensor="truth")
    assert runner.registry.sources["inspect"].endswith("inspect.py")
    res = runner.run(5)
    assert res.success, res.reason
    assert "inspect" in [e["name"] for e in res.executed]
    checks = {c["condition"]: c for c in res.goal_checks}
    assert checks["inspected(block)"]["ok"]


def test_a_plan_needing_an_action_without_executor_stops_before_any_motion(capsys):
    code = main(
        [
            "run",
            "--json",
            "--sensor",
            "truth",
            "--rules",
            str(TOOL_RACK),
            "--goal",
            "fastened(block, clamp)",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 2 and out["type"] == "MissingExecutor"
    assert "tool_rack.pl" in out["error"] and (
        "fasten" in out["error"] or "change_tool" in out["error"]
    )
    assert "nothing was moved" in out["error"]


def test_a_constraint_kind_without_evaluator_is_named(tmp_path):
    rules = tmp_path / "probe.pl"
    rules.write_text((INSPECT / "inspect.pl").read_text())
    (tmp_path / "probe.py").write_text(
        "EXECUTORS = {'inspect': lambda ctx, a: 'looked'}\n"  # no evaluator for viewable/2
    )
    sc = dataclasses.replace(
        load_scenario(str(INSPECT / "inspect_block.json")), rules=(str(rules),)
    )
    with pytest.raises(MissingExecutor) as e:
        EpisodeRunner(sc, sensor="truth")
    assert "viewable/2" in str(e.value) and "probe" in str(e.value)


def test_a_broken_executor_module_names_its_file(tmp_path):
    rules = tmp_path / "bad.pl"
    rules.write_text("rule(x, y, z).\n")
    (tmp_path / "bad.py").write_text("EXECUTORS = ['not', 'a', 'dict']\n")
    with pytest.raises(ExecutorModuleError) as e:
        load_registry([rules])
    assert "bad.py" in str(e.value) and "EXECUTORS must be a dict" in str(e.value)
    (tmp_path / "bad.py").write_text("raise RuntimeError('boom')\n")
    with pytest.raises(ExecutorModuleError) as e:
        load_registry([rules])
    assert "boom" in str(e.value)


def test_a_blocked_regrasp_putdown_is_moved_not_given_up():
    # seed 10011: a peg located after the decision lies in the way of the first putdown
    res = EpisodeRunner(load_scenario("two_pegs_two_holes"), sensor="truth").run(10011)
    assert res.success, res.reason
    assert "putdown_moved" in [r["kind"] for r in res.recoveries]


def test_a_held_part_whose_grasp_no_longer_serves_the_mate_is_set_down_and_regrasped():
    # seed 10027, vision: peg_a is picked up before peg_b is seen; peg_b then lies where the
    # arm's wrist would be at the mate with that grasp
    res = EpisodeRunner(load_scenario("two_pegs_two_holes"), sensor="vision").run(10027)
    assert res.success, res.reason
    assert "regrasp_held" in [r["kind"] for r in res.recoveries]
    assert not res.plan_problems  # the augmented plan still validates
