"""The bridge: finding SWI-Prolog, calling Python from Prolog, errors in both directions."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from iras.errors import (
    InvalidValue,
    PrologError,
    RuleFileError,
    SwiPrologNotFound,
    SwiPrologTooOld,
)
from iras.logic import swipl
from tests.cli_helpers import run_cli, run_program

FAKE_OLD = """#!/bin/sh
echo 'PLBASE="/usr/lib/swi-prolog";'
echo 'PLVERSION="90004";'
"""


@pytest.fixture
def old_swipl(tmp_path: Path) -> Path:
    exe = tmp_path / "bin" / "swipl"
    exe.parent.mkdir()
    exe.write_text(FAKE_OLD)
    exe.chmod(0o755)
    return exe


def test_engine_runs_on_a_recent_swipl(engine):
    assert engine.installation.version >= swipl.MIN_VERSION
    assert engine.query_once("X is 6*7")["X"] == 42


def test_prolog_rule_calls_python_and_gets_result(engine):
    assert engine.query_once("bridge:iras_call(hypot, [5, 12], H)")["H"] == pytest.approx(13.0)


def test_iras_error_from_python_predicate_comes_back_as_itself(engine):
    with pytest.raises(InvalidValue) as info:
        engine.query_once("bridge:iras_call(hypot, [nan, 1], _)")
    assert info.value.value == "nan"


def test_prolog_error_carries_the_term(engine):
    with pytest.raises(PrologError) as info:
        engine.query_once("atom_length(X, _)")
    assert "instantiation_error" in info.value.term


def test_syntax_error_in_rule_file_names_file_and_line(engine, tmp_path):
    bad = tmp_path / "bad_rules.pl"
    bad.write_text("ok(1).\nok(2).\nbroken(:- .\nok(3).\n")
    with pytest.raises(RuleFileError) as info:
        engine.load_rules(bad)
    assert info.value.path.endswith("bad_rules.pl")
    assert info.value.line == 3
    assert "bad_rules.pl:3" in str(info.value)


def test_good_rule_file_loads(engine, tmp_path):
    good = tmp_path / "good_rules.pl"
    good.write_text("iras_test_fact(7).\n")
    engine.load_rules(good)
    assert engine.query_once("iras_test_fact(X)")["X"] == 7


def test_missing_rule_file(engine, tmp_path):
    with pytest.raises(RuleFileError, match="no such rule file"):
        engine.load_rules(tmp_path / "absent.pl")


def test_plunit_failures_are_named(engine, tmp_path):
    plt = tmp_path / "demo.plt"
    plt.write_text(
        ":- begin_tests(iras_demo_unit).\n"
        "test(good) :- true.\n"
        "test(bad) :- 1 =:= 2.\n"
        "test(raises) :- atom_length(_, _).\n"
        ":- end_tests(iras_demo_unit).\n"
    )
    report = engine.run_test_file(plt)
    assert report["passed"] == 1
    assert sorted(report["failed"]) == ["iras_demo_unit:bad", "iras_demo_unit:raises"]


def test_too_old_swipl_named_by_env_is_refused(monkeypatch, old_swipl):
    monkeypatch.setenv("SWIPL", str(old_swipl))
    with pytest.raises(SwiPrologTooOld) as info:
        swipl.find_installation()
    assert info.value.found == "9.0.4"
    assert "9.1.12" in str(info.value)


def test_too_old_swipl_on_path_is_refused_without_setup_record(monkeypatch, tmp_path, old_swipl):
    monkeypatch.delenv("SWIPL", raising=False)
    monkeypatch.setattr(swipl, "record_path", lambda: tmp_path / "no-record.env")
    monkeypatch.setenv("PATH", str(old_swipl.parent))
    with pytest.raises(SwiPrologTooOld) as info:
        swipl.find_installation()
    assert info.value.source == "PATH"


def test_nothing_found(monkeypatch, tmp_path):
    monkeypatch.delenv("SWIPL", raising=False)
    monkeypatch.setattr(swipl, "record_path", lambda: tmp_path / "no-record.env")
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setenv("IRAS_CACHE_DIR", str(tmp_path / "cache"))
    with pytest.raises(SwiPrologNotFound):
        swipl.find_installation()


def _iras(*args: str, env: dict[str, str] | None = None):
    """``python -m iras ARGS`` in a new process (SWIPL matters only before an engine starts)."""
    return run_program(*args, env=env, program=(sys.executable, "-m", "iras"))


def test_cli_with_old_swipl_exits_cleanly(old_swipl):
    result = _iras("doctor", "--json", env={"SWIPL": str(old_swipl)})
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert "too old" in result.stderr
    out = json.loads(result.stdout)
    assert out["ok"] is False and out["type"] == "SwiPrologTooOld"


def test_cli_doctor_json_reports_everything():
    result = run_cli("doctor", "--json")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1
    out = json.loads(lines[0])
    assert out["ok"] is True
    major, minor, patch = map(int, out["swipl_version"].split("."))
    assert (major, minor, patch) >= (9, 1, 12)
    for key in ("janus_version", "numpy", "scipy", "pin", "python_fcl"):
        assert key in out
    assert all(out[k]["ok"] for k in ("numpy", "scipy", "pin", "python_fcl"))


def test_cli_version_and_help():
    assert _iras("--version").stdout.startswith("iras ")
    assert _iras("--help").returncode == 0
