"""A failing stdout ends a command with exit 74 and one line, never a traceback; an unusable HOME
moves the cache to the temporary directory with a warning (issue 17 item 5)."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from iras import cache
from iras.cli import main


class FullDisk(io.StringIO):
    def write(self, text):
        raise OSError(28, "No space left on device")

    def flush(self):
        raise OSError(28, "No space left on device")


@pytest.mark.parametrize("argv", [["cell", "--json"], ["cell"]])
def test_a_full_stdout_is_exit_74_with_one_line(monkeypatch, capsys, argv):
    err = io.StringIO()
    monkeypatch.setattr(sys, "stdout", FullDisk())
    monkeypatch.setattr(sys, "stderr", err)
    monkeypatch.setattr("os.dup2", lambda *_a: None)  # keep the test's own fds
    assert main(argv) == 74
    lines = err.getvalue().splitlines()
    assert lines[-1] == "iras: error: cannot write to stdout: No space left on device"
    assert "Traceback" not in err.getvalue()


def test_dev_full_from_a_real_process():
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full here")
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [sys.executable, "-m", "iras", "cell", "--json"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            check=False,
        )
    assert proc.returncode == 74
    assert proc.stderr.strip() == "iras: error: cannot write to stdout: No space left on device"


@pytest.mark.parametrize("home", ["", "relative/dir", "/no/such/home"])
def test_an_unusable_home_keeps_the_cache_in_the_temporary_directory(monkeypatch, home):
    said = []
    monkeypatch.delenv("IRAS_CACHE_DIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", home)
    monkeypatch.setattr(cache, "report", said.append)
    monkeypatch.setattr(cache, "_warned_home", False)
    root = cache.cache_root()
    assert root.name.startswith("iras-cache-") and root.is_absolute()
    assert len(said) == 1 and repr(home) in said[0]
    cache.cache_root()
    assert len(said) == 1  # once per process
