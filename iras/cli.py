"""The ``iras`` command: ``iras <command> [--json]``.

Each command lives in ``iras/commands/<name>.py``. Every :class:`~iras.errors.IrasError`
becomes one line on stderr (``iras: error: ...``) and the error's exit code (2 for bad
input or environment, 1 for a run that failed); with ``--json`` the same error is also the
one JSON object on stdout (``{"ok": false, "error": ..., "type": ...}``).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from iras import __version__
from iras.commands._output import GuardedStream, OutputError
from iras.errors import IrasError


class UsageError(IrasError):
    """The command line itself is wrong (unknown option, missing or ill-typed argument).

    Args:
        prog: the (sub-)command whose arguments are wrong, e.g. ``"iras run"``.
        message: argparse's explanation.
    """

    def __init__(self, prog: str, message: str):
        self.prog, self.message = prog, message
        super().__init__(f"{prog}: {message} (see `{prog} --help`)")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are :class:`UsageError` (one line, exit 2, and the
    one JSON object with ``--json``) instead of argparse's usage text and ``SystemExit``."""

    def error(self, message: str):  # type: ignore[override]
        raise UsageError(self.prog, message)


#: Sub-command modules under ``iras.commands``, in the order ``--help`` lists them.
COMMANDS: tuple[str, ...] = ("doctor", "plan", "console", "cell", "run", "batch", "vision")
COMMANDS += ("demo", "learn")  # issue 13: learning goals from a demonstration


#: ``--data DIR`` of every command (see :mod:`iras.datafolders`); sub-sub-commands add it
#: again with ``default=argparse.SUPPRESS``.
DATA_ARGS = ("--data",)
DATA_OPTIONS: dict = {
    "action": "append",
    "metavar": "DIR",
    "help": "a data folder of your own (parts/, fixtures/, scenarios/, cell.json) used before "
    "the shipped data; repeatable; also read from IRAS_DATA",
}


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every sub-command registered."""
    parser = _Parser(
        prog="iras",
        description="IRAS: integrated robotic assembly with a PUMA 762 "
        "(task planning in SWI-Prolog, execution planning, monitoring, sensing).",
    )
    parser.add_argument("--version", action="version", version=f"iras {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"iras.commands.{name}")
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        p.add_argument(
            "--json", action="store_true", help="print exactly one JSON object on stdout"
        )
        p.add_argument(*DATA_ARGS, **DATA_OPTIONS)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the process exit code."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        _report(exc, "--json" in argv)
        return exc.exit_code
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return 2
    out, err = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = GuardedStream(out, "stdout"), GuardedStream(err, "stderr")
    try:
        return _run_guarded(args)
    except OutputError as exc:
        return _output_failed(exc, out, err)
    finally:
        sys.stdout, sys.stderr = out, err


def _output_failed(exc: OutputError, out, err) -> int:
    """The command's output could not be written: say so on stderr when stderr is not the
    failing stream, keep the interpreter's last flush quiet, exit 74."""
    if exc.stream == "stdout":
        with contextlib.suppress(OSError, ValueError):
            err.write(f"iras: error: {exc}\n")
            err.flush()
    for stream in (out, err) if exc.stream == "stderr" else (out,):
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), stream.fileno())
    return exc.exit_code


def _run_guarded(args) -> int:
    """The command, with every error made one message (see :func:`main`)."""
    try:
        from iras.datafolders import using_data_folders

        with using_data_folders(getattr(args, "data", None)):
            code = int(args._run(args) or 0)
        sys.stdout.flush()
        return code
    except OutputError:
        raise
    except IrasError as exc:
        _report(exc, getattr(args, "json", False))
        return exc.exit_code
    except KeyboardInterrupt:
        print("iras: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of stdout went away (``iras cell | head``): not an error of ours.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except Exception as exc:  # the last line of defence: never a raw traceback
        if os.environ.get("IRAS_DEBUG"):
            raise
        if isinstance(exc, OSError) and getattr(sys.stdout, "failed", False):
            raise OutputError("stdout", exc.strerror or str(exc)) from None
        log = _write_crash_log()
        where = _innermost_frame(exc)
        print(
            f"iras: internal error: {type(exc).__name__}: {_one_line(exc)} (at {where}); "
            f"this is a bug in iras: the traceback is in {log} (IRAS_DEBUG=1 shows it here)",
            file=sys.stderr,
        )
        if getattr(args, "json", False):
            from iras.commands._output import emit_json

            emit_json(
                {"ok": False, "error": _one_line(exc), "type": type(exc).__name__, "internal": True}
            )
        return INTERNAL_ERROR_EXIT


def _one_line(exc: BaseException) -> str:
    """The exception's message on one line (Prolog messages can span several)."""
    return " ".join(part.strip() for part in str(exc).splitlines() if part.strip())


def _report(exc: IrasError, as_json: bool) -> None:
    """One line on stderr and, with ``--json``, the error as the one JSON object on stdout."""
    text = _one_line(exc)
    print(f"iras: error: {text}", file=sys.stderr)
    if as_json:
        from iras.commands._output import emit_json

        emit_json({"ok": False, "error": text, "type": type(exc).__name__})


#: Exit code of an unexpected exception (a bug): EX_SOFTWARE of sysexits.h.
INTERNAL_ERROR_EXIT = 70


def _innermost_frame(exc: BaseException) -> str:
    """``file:line`` of the innermost frame of ``exc``'s traceback."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    if tb is None:
        return "unknown place"
    return f"{tb.tb_frame.f_code.co_filename}:{tb.tb_lineno}"


def _write_crash_log() -> Path:
    """Write the current exception's traceback to the per-user log folder; return its path."""
    from iras.cache import cache_root

    log_dir = Path(os.environ.get("IRAS_LOG_DIR") or cache_root() / "logs")
    path = log_dir / "last-internal-error.txt"
    try:
        log_dir.mkdir(parents=True, exist_ok=True)
        path.write_text(f"iras {__version__}, argv {sys.argv!r}\n{traceback.format_exc()}")
    except OSError:
        path = Path(os.devnull)
    return path
