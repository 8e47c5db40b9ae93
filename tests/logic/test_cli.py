"""The CLI's last line of defence: no raw traceback for a bug or a closed pipe.

A bug is raised in this process; the closed pipe needs the real ``iras`` program (what a
process writes at exit, and its exit status, only a process shows).
"""

from __future__ import annotations

import json
import subprocess

from iras import cli
from tests.cli_helpers import IRAS


def _boom(args):
    raise RuntimeError("deliberate failure for the test")


def test_unexpected_exception_is_one_line_with_a_log(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("IRAS_LOG_DIR", str(tmp_path))
    monkeypatch.delenv("IRAS_DEBUG", raising=False)
    parser = cli.build_parser()
    args = parser.parse_args(["doctor", "--json"])
    args._run = _boom
    monkeypatch.setattr(cli.argparse.ArgumentParser, "parse_args", lambda self, argv=None: args)
    code = cli.main(["doctor", "--json"])
    out, err = capsys.readouterr()
    assert code == cli.INTERNAL_ERROR_EXIT
    assert "Traceback" not in err
    assert "RuntimeError: deliberate failure for the test" in err
    assert "test_cli.py:" in err  # names where it happened
    log = tmp_path / "last-internal-error.txt"
    assert "Traceback" in log.read_text() and str(log) in err
    obj = json.loads(out)
    assert obj["ok"] is False and obj["internal"] is True and obj["type"] == "RuntimeError"


def test_closed_stdout_pipe_is_not_a_traceback():
    # `iras plan` (SWI-Prolog started, a plan printed on stdout) rather than `iras cell`, whose
    # grasp enumeration of every part costs a fresh process about 6 s of CPU for the same path
    proc = subprocess.Popen([str(IRAS), "plan"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader goes away before iras writes
    _, err = proc.communicate(timeout=120)
    assert b"Traceback" not in err and b"BrokenPipeError" not in err
    assert proc.returncode in (0, 141)
