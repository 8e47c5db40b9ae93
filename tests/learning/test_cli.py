"""`iras demo make`, `iras learn`, and goal files for `iras plan --goal`."""

from __future__ import annotations

import json

from iras.learning.goal_term import read_goal_file, same_goal
from tests.cli_helpers import run_cli


def test_learn_prints_writes_and_plans_the_goal(clamp_file, tmp_path):
    out = tmp_path / "g.pl"
    r = run_cli("learn", str(clamp_file), "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    obj = json.loads(r.stdout)
    assert obj["ok"] and same_goal(obj["goal"], "peg_in_block_clamp")
    assert {s["kind"] for s in obj["segments"]} == {"reach", "grasp", "transport", "release"}
    text = out.read_text()
    assert text.startswith("% goal learned") and text.rstrip().endswith(".")
    assert same_goal(read_goal_file(out), "peg_in_block_clamp")
    p = run_cli("plan", "--goal", str(out), "--json")
    assert p.returncode == 0, p.stderr
    names = sorted(a["name"] for a in json.loads(p.stdout)["actions"])
    assert names == ["assemble", "fixture", "locate", "locate", "pickup", "pickup"]


def test_demo_make_writes_a_demonstration(tmp_path):
    out = tmp_path / "d.jsonl"
    r = run_cli("demo", "make", "--scenario", "kpeg_1", "--seed", "3", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    obj = json.loads(r.stdout)
    assert obj["ok"] and obj["scenario"] == "kpeg_1" and obj["samples"] > 1000
    assert json.loads(out.read_text().splitlines()[0])["format"] == "iras-demo/1"


def test_a_demonstration_without_a_goal_writes_nothing(clamp_file, tmp_path):
    lines = clamp_file.read_text().splitlines()
    head = json.loads(lines[0])
    bad = tmp_path / "bad.jsonl"
    samples = [json.loads(x) for x in lines[1:]]
    for s in samples:  # the hand never closes
        s["flex"] = [10.0] * len(s["flex"])
    bad.write_text("\n".join(json.dumps(x) for x in [head, *samples]) + "\n")
    out = tmp_path / "g.pl"
    r = run_cli("learn", str(bad), "--out", str(out))
    assert r.returncode == 2
    assert r.stderr.startswith("iras: error: the demonstration does not determine a goal: at t = ")
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not out.exists()


def test_bad_files_are_one_line_errors(tmp_path):
    r = run_cli("learn", str(tmp_path / "none.jsonl"))
    assert r.returncode == 2 and "cannot be read" in r.stderr
    r = run_cli("plan", "--goal", str(tmp_path / "missing.pl"))
    assert r.returncode == 2 and "goal file" in r.stderr and "no such file" in r.stderr
    empty = tmp_path / "empty.pl"
    empty.write_text("% nothing here\n")
    r = run_cli("run", "--goal", str(empty), "--json")
    assert r.returncode == 2 and json.loads(r.stdout)["ok"] is False
    assert "holds no goal term" in r.stderr
