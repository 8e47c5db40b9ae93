"""``iras run`` and ``iras batch``: exit codes and the JSON they print."""

from __future__ import annotations

import json

from iras.cli import main


def _json(capsys) -> dict:
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    return json.loads(out[0])


def test_run_json_has_the_issue_keys(capsys):
    assert main(["run", "--seed", "0", "--sensor", "truth", "--json"]) == 0
    d = _json(capsys)
    for k in (
        "success",
        "executed",
        "regrasps",
        "sensing_requests",
        "timings_ms",
        "final_error",
        "faults",
        "recoveries",
    ):
        assert k in d
    assert d["success"] is True
    assert set(d["executed"][0]) == {"name", "args", "ms"}
    assert {"task_planning", "execution_planning", "sensing", "motion_checks", "total"} <= set(
        d["timings_ms"]
    )
    assert set(d["final_error"]) == {"position_mm", "angle_deg"}


def test_bad_fault_spec_is_bad_input(capsys):
    assert main(["run", "--faults", "slip=2", "--json"]) == 2
    d = _json(capsys)
    assert d["ok"] is False and "slip" in d["error"]


def test_unknown_scenario_is_bad_input(capsys):
    assert main(["run", "--scenario", "nope"]) == 2
    assert "scenario" in capsys.readouterr().err


def test_a_failed_episode_exits_1_with_its_reason(capsys):
    assert main(["run", "--seed", "3", "--sensor", "truth", "--faults", "slip=1", "--json"]) == 1
    d = _json(capsys)
    assert d["success"] is False and d["reason"]


def test_batch_summary(capsys):
    assert main(["batch", "--trials", "2", "--seed", "0", "--json"]) == 0
    d = _json(capsys)
    assert d["trials"] == 2 and d["success_rate"] == 1.0
    assert d["task_plan"]["computed_once"] is True
    assert set(d["episode_ms"]) == {"p50", "p90", "p99"}
    assert sum(d["regrasp_histogram"].values()) == 4  # two parts per throw
