"""Running ``iras`` from a test: in this process (fast), or as the real program (slow).

:func:`run_cli` calls :func:`iras.cli.main` in the test process, as the ``iras`` program
would run it: stdin reads nothing, and stdout and stderr are captured at the file-descriptor
level, so what SWI-Prolog (or any C library) writes there is caught as well as what Python
prints; ``IRAS_DEBUG`` is unset for the call, and a call that takes longer than
:data:`TIMEOUT_S` raises :class:`CliTimeout` (a hang fails the test). It returns a :class:`CliResult` with the same
``returncode``, ``stdout`` and ``stderr`` as :func:`run_program`, which spawns the real
``iras`` (``.venv/bin/iras``) like a user's shell does, for what only a process shows: the exit
status of the program, stdout at the process level, a process-wide setting such as ``SWIPL``
that matters only before the one SWI-Prolog engine of a process starts.
"""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import tempfile
import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from pathlib import Path

#: The ``iras`` program of this venv.
IRAS = Path(sys.executable).with_name("iras")
#: Seconds a spawned ``iras`` may take.
TIMEOUT_S = 120


@dataclass(frozen=True)
class CliResult:
    """What one ``iras`` call left: its exit code and everything it wrote on stdout and
    stderr (text)."""

    args: tuple[str, ...]
    returncode: int
    stdout: str
    stderr: str


class CliTimeout(BaseException):
    """``iras`` run in this process did not finish in time (a ``BaseException``, so that the
    CLI's own ``except Exception`` does not turn it into an internal error)."""


@contextmanager
def _time_limit(seconds: float, what: str) -> Iterator[None]:
    """Raise :class:`CliTimeout` in the block after ``seconds`` (main thread only; a wait
    inside C code ends when that code returns to Python)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_alarm(signum, frame):
        raise CliTimeout(f"{what} did not finish in {seconds} s")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@contextmanager
def _unset_iras_debug() -> Iterator[None]:
    saved = os.environ.pop("IRAS_DEBUG", None)
    try:
        yield
    finally:
        if saved is not None:
            os.environ["IRAS_DEBUG"] = saved


@contextmanager
def _process_stdio() -> Iterator[dict[str, str]]:
    """File descriptors 0, 1, 2 are /dev/null and two temporary files, and ``sys.stdin``,
    ``sys.stdout``, ``sys.stderr`` read and write those descriptors, until the block ends; then
    the yielded dict holds what was written (``"stdout"``, ``"stderr"``)."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    captured: dict[str, str] = {}
    with (
        tempfile.TemporaryFile() as out,
        tempfile.TemporaryFile() as err,
        open(os.devnull, "rb") as null,
    ):
        saved_fds = {fd: os.dup(fd) for fd in (0, 1, 2)}
        saved_streams = (sys.stdin, sys.stdout, sys.stderr)
        ours: list[io.TextIOWrapper] = []
        try:
            os.dup2(null.fileno(), 0)
            os.dup2(out.fileno(), 1)
            os.dup2(err.fileno(), 2)
            ours += [
                open(0, encoding="utf-8", closefd=False),  # noqa: SIM115
                open(1, "w", encoding="utf-8", closefd=False),  # noqa: SIM115
                open(  # noqa: SIM115
                    2, "w", encoding="utf-8", errors="backslashreplace", closefd=False, buffering=1
                ),
            ]
            sys.stdin, sys.stdout, sys.stderr = ours
            try:
                yield captured
            finally:
                _flush_prolog()
                for stream in (sys.stdout, sys.stderr, *ours[1:]):
                    with suppress(BrokenPipeError, ValueError):
                        stream.flush()
        finally:
            sys.stdin, sys.stdout, sys.stderr = saved_streams
            for stream in ours:
                with suppress(OSError):
                    stream.close()
            for fd, saved in saved_fds.items():
                os.dup2(saved, fd)
                os.close(saved)
        for name, f in (("stdout", out), ("stderr", err)):
            f.seek(0)
            captured[name] = f.read().decode("utf-8", errors="backslashreplace")


def _flush_prolog() -> None:
    """Flush SWI-Prolog's own output buffers (a process would at exit), if it runs."""
    from iras.logic import engine

    if engine._engine is not None:
        engine._engine.query_once("flush_output(user_output), flush_output(user_error)")


def run_cli(*args: str) -> CliResult:
    """Run ``iras ARGS`` in this process; return its exit code and output.

    A ``SystemExit`` (``--help``, ``--version``) gives its code as a process would; any other
    exception escaping :func:`iras.cli.main` propagates (a process would print a traceback).
    """
    from iras.cli import main

    with _unset_iras_debug(), _process_stdio() as captured:
        try:
            with _time_limit(TIMEOUT_S, f"iras {' '.join(args)}"):
                code = main(list(args))
        except SystemExit as exc:
            if exc.code is None or isinstance(exc.code, int):
                code = exc.code or 0
            else:
                print(exc.code, file=sys.stderr)
                code = 1
    return CliResult(tuple(args), code, captured["stdout"], captured["stderr"])


def run_program(
    *args: str,
    env: Mapping[str, str] | None = None,
    cwd: Path | None = None,
    program: tuple[str, ...] = (str(IRAS),),
) -> CliResult:
    """Run the real ``iras ARGS`` (or ``program ARGS``) in a new process, stdin from
    /dev/null, ``IRAS_DEBUG`` unset unless ``env`` sets it; return its exit code and output."""
    full_env = dict(os.environ)
    full_env.pop("IRAS_DEBUG", None)
    full_env.update(env or {})
    res = subprocess.run(
        [*program, *args],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        env=full_env,
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        check=False,
    )
    return CliResult(tuple(args), res.returncode, res.stdout, res.stderr)
