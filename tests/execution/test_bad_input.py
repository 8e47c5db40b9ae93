"""Bad input to ``iras run`` / ``iras batch`` and scenario files: exit 2, one clear line.

``SWIPL`` pointing at no usable SWI-Prolog runs the real ``iras`` program: the variable is read
once, when a process starts its one engine (this test process's engine may run already).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from iras.cli import main
from iras.errors import InvalidValue
from iras.harness.scenario import load_scenario
from tests.cli_helpers import run_program as _iras


def test_huge_trials_is_refused_at_once(capsys):
    t0 = time.perf_counter()
    assert main(["batch", "--trials", "99999999999999999999", "--json"]) == 2
    assert time.perf_counter() - t0 < 5.0  # no job list of 1e20 seeds is built
    d = json.loads(capsys.readouterr().out.strip())
    assert "--trials" in d["error"] and "1000000" in d["error"]


def test_too_many_jobs_is_refused(capsys):
    assert main(["batch", "--trials", "2", "--jobs", "65", "--json"]) == 2
    d = json.loads(capsys.readouterr().out.strip())
    assert "--jobs" in d["error"] and "64" in d["error"]


@pytest.fixture(scope="module")
def old_swipl(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("swipl") / "swipl"
    p.write_text("#!/bin/sh\necho 'PLVERSION=\"80402\";'\necho 'PLBASE=\"/nowhere\";'\n")
    p.chmod(0o755)
    return p


def test_run_without_swipl_is_a_setup_error():
    res = _iras("run", "--seed", "0", "--sensor", "truth", env={"SWIPL": "/nonexistent"})
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr
    assert res.stderr.strip().startswith("iras: error:") and "/nonexistent" in res.stderr
    assert "episode failed" not in res.stderr


def test_batch_with_too_old_swipl_is_a_setup_error(old_swipl):
    res = _iras("batch", "--trials", "2", "--json", env={"SWIPL": str(old_swipl)})
    assert res.returncode == 2, res.stderr
    d = json.loads(res.stdout.strip())
    assert d["ok"] is False and d["type"] == "SwiPrologTooOld" and "too old" in d["error"]


def test_nan_noise_names_the_file_and_key(tmp_path):
    f = tmp_path / "nan.json"
    f.write_text(
        '{"format": "iras-scenario/1", "name": "x", "goal": "peg_in_block_clamp", '
        '"parts": ["peg", "block"], "held": "peg", "base": "block", '
        '"sensor_noise": {"xy_m": 0.001, "theta_rad": NaN}}'
    )
    with pytest.raises(InvalidValue) as e:
        load_scenario(str(f))
    assert str(f) in str(e.value) and "sensor_noise.theta_rad" in str(e.value)


def test_a_batch_worker_that_cannot_start_ends_the_batch_with_its_message():
    # an initializer that raises is started again and again by multiprocessing's pool:
    # the worker keeps the error and its first task reports it
    import time

    from iras.commands.batch import WorkerStartFailed, run_batch

    t0 = time.perf_counter()
    with pytest.raises(WorkerStartFailed, match="a batch worker could not start: InvalidValue"):
        run_batch(
            4, jobs=2, scenario="peg_in_block_clamp", sensor="truth", progress=False, noise=""
        )
    assert time.perf_counter() - t0 < 120
