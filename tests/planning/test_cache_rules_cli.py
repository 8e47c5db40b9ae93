"""Plan reuse (the on-disk cache), user rule files, and the ``iras plan`` / ``iras console``
commands."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from iras.cli import main
from iras.errors import RuleFileError
from iras.planning import PlanningFailed, plan_goal, validate

REPO = Path(__file__).resolve().parents[2]
TOOL_RACK = REPO / "examples" / "rules" / "tool_rack.pl"
RULES = Path(__file__).resolve().parent / "rules"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    d = tmp_path / "plans"
    monkeypatch.setenv("IRAS_PLAN_CACHE", str(d))
    return d


def test_second_plan_is_a_cache_hit(cache):
    p1, i1 = plan_goal("kpeg_2")
    p2, i2 = plan_goal("kpeg_2")
    assert (i1.cache, i2.cache) == ("miss", "hit")
    assert p1 == p2 and i1.key == i2.key
    assert len(list(cache.glob("*.json"))) == 1


def test_key_depends_on_goal_and_rules(cache):
    _, a = plan_goal("kpeg_1")
    _, b = plan_goal("kpeg_2")
    _, c = plan_goal("kpeg_1", rules=[TOOL_RACK])
    assert len({a.key, b.key, c.key}) == 3
    assert c.cache == "miss"


def test_key_depends_on_rule_file_contents(cache, tmp_path):
    f = tmp_path / "rack.pl"
    shutil.copy(TOOL_RACK, f)
    _, a = plan_goal("kpeg_1", rules=[f])
    f.write_text(f.read_text() + "\n% edited\n")
    _, b = plan_goal("kpeg_1", rules=[f])
    assert a.key != b.key and b.cache == "miss"


def test_corrupt_cache_entry_is_a_miss(cache):
    _, i = plan_goal("kpeg_1")
    (cache / f"{i.key}.json").write_text("{not json")
    _, j = plan_goal("kpeg_1")
    assert j.cache == "miss"


def test_tool_rack_rule_file_adds_an_action_the_planner_uses(cache):
    goal = "fastened(block, clamp)"
    with pytest.raises(PlanningFailed):
        plan_goal(goal, use_cache=False)
    plan, _ = plan_goal(goal, rules=[TOOL_RACK], use_cache=False)
    names = sorted(a.name for a in plan.actions)
    assert names == ["change_tool", "fasten", "fixture", "locate", "pickup"]
    change = plan.by_name("change_tool")[0]
    assert change.args[0] == "screwdriver"
    # the tool is changed only with an empty hand: after the fixture released the block
    assert plan.before(plan.by_name("fixture")[0].id, change.id)
    assert validate(plan) == []


def test_rule_file_syntax_error_names_file_and_line():
    with pytest.raises(RuleFileError) as err:
        plan_goal("kpeg_1", rules=[RULES / "syntax_error.pl"], use_cache=False)
    assert err.value.line == 4 and "syntax_error.pl" in str(err.value)


def test_ill_formed_action_names_file_line_and_problem():
    with pytest.raises(RuleFileError) as err:
        plan_goal("kpeg_1", rules=[RULES / "ill_formed.pl"], use_cache=False)
    assert err.value.line == 6
    assert "ill_formed.pl" in str(err.value) and "precondition" in str(err.value)


def test_missing_rule_file():
    with pytest.raises(RuleFileError):
        plan_goal("kpeg_1", rules=[RULES / "nope.pl"], use_cache=False)


def test_cli_plan_json(cache, capsys):
    assert main(["plan", "paper", "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in (
        "actions",
        "prior_to",
        "variables",
        "kinematic_constraints",
        "planning_ms",
        "cache",
    ):
        assert key in out
    assert out["cache"] == "miss"
    assert all(set(a) == {"id", "name", "args"} for a in out["actions"])
    assert len(out["actions"]) == 6
    assert main(["plan", "paper", "--json"]) == 0
    again = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert again["cache"] == "hit" and again["actions"] == out["actions"]
    assert validate(out["plan"]) == []


def test_cli_plan_text(cache, capsys):
    assert main(["plan", "kpeg_1", "--validate"]) == 0
    out = capsys.readouterr().out
    assert "prior_to:" in out and "validator: valid" in out


def test_cli_no_plan_exit_1(capsys):
    assert main(["plan", "fastened(block, clamp)", "--no-cache", "--json"]) == 1
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["ok"] is False and "fastened" in out["error"]


@pytest.mark.parametrize("name,line", [("syntax_error.pl", 4), ("ill_formed.pl", 6)])
def test_cli_bad_rule_file_exit_2(capsys, name, line):
    assert main(["plan", "kpeg_1", "--no-cache", "--rules", str(RULES / name)]) == 2
    err = capsys.readouterr().err
    assert f"{name}:{line}" in err and "Traceback" not in err


def test_cli_bad_goal_exit_2(capsys):
    assert main(["plan", "assembled(", "--no-cache"]) == 2
    assert "bad goal" in capsys.readouterr().err


def test_cli_list(capsys):
    assert main(["plan", "--list", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "peg_in_block_clamp" in out["goals"] and "kpeg_6" in out["goals"]


def test_console_loads_everything_in_one_process(capsys):
    assert main(["console", "--json", "--rules", str(TOOL_RACK)]) == 0
    from iras.logic.engine import get_engine

    eng = get_engine()
    # the toplevel's module sees the planner, the goals and the user's action
    assert eng.holds("user:goal(peg_in_block_clamp, _G), user:plan(_G, _P)")
    assert eng.holds("user:plan([fastened(block, clamp)], _P)")


def test_cache_hit_in_a_new_process_restores_the_pose_ids(cache):
    """Pose ids (PTm, FTm) live in each process's pose table: a plan read from the cache in a
    fresh process must name the same poses there. The plan is made and stored here (this
    process's table already holds the poses of the tests before, so its ids are not those a
    fresh process would give), then read in one new process."""
    import os
    import subprocess
    import sys

    import numpy as np

    from iras.geometry.poses import pose_entry

    script = (
        "import json, numpy as np\n"
        "from iras.planning import plan_goal\n"
        "from iras.geometry.poses import pose_entry\n"
        "p, i = plan_goal('paper')\n"
        "ok = all(np.allclose(pose_entry(k).T_world_part, v) for k, v in p.poses.items())\n"
        "print(json.dumps({'cache': i.cache, 'ok': ok, 'n': len(p.poses)}))\n"
    )
    p, i = plan_goal("paper")
    here = {
        "cache": i.cache,
        "ok": all(np.allclose(pose_entry(k).T_world_part, v) for k, v in p.poses.items()),
        "n": len(p.poses),
    }
    env = {**os.environ, "IRAS_PLAN_CACHE": str(cache)}
    fresh = json.loads(
        subprocess.run(
            [sys.executable, "-c", script],
            env=env,
            cwd=REPO,
            capture_output=True,
            text=True,
            check=True,
        )
        .stdout.strip()
        .splitlines()[-1]
    )
    runs = [here, fresh]
    assert [r["cache"] for r in runs] == ["miss", "hit"]
    assert all(r["ok"] and r["n"] == 2 for r in runs)
