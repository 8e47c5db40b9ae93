"""The ``iras`` command: ``iras <command> [--json]``.

Each command lives in ``iras/commands/<name>.py``. Every :class:`~iras.errors.IrasError`
becomes one line on stderr (``iras: error: ...``) and the error's exit code (2 for bad
input or environment, 1 for a run that failed); with ``--json`` the same error is also the
one JSON object on stdout (``{"ok": false, "error": ..., "type": ...}``).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from iras import __version__
from iras.errors import IrasError

#: Sub-command modules under ``iras.commands``, in the order ``--help`` lists them.
COMMANDS: tuple[str, ...] = ("doctor", "plan", "console", "cell", "run", "batch", "vision")


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every sub-command registered."""
    parser = argparse.ArgumentParser(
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
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args._run(args) or 0)
    except IrasError as exc:
        print(f"iras: error: {exc}", file=sys.stderr)
        if getattr(args, "json", False):
            from iras.commands._output import emit_json

            emit_json({"ok": False, "error": str(exc), "type": type(exc).__name__})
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
        log = _write_crash_log(args)
        where = _innermost_frame(exc)
        print(
            f"iras: internal error: {type(exc).__name__}: {exc} (at {where}); "
            f"this is a bug in iras: the traceback is in {log} (IRAS_DEBUG=1 shows it here)",
            file=sys.stderr,
        )
        if getattr(args, "json", False):
            from iras.commands._output import emit_json

            emit_json(
                {"ok": False, "error": str(exc), "type": type(exc).__name__, "internal": True}
            )
        return INTERNAL_ERROR_EXIT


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


def _write_crash_log(args: argparse.Namespace) -> Path:
    """Write the current exception's traceback to the per-user log folder; return its path."""
    log_dir = Path(os.environ.get("IRAS_LOG_DIR", Path.home() / ".cache" / "iras" / "logs"))
    path = log_dir / "last-internal-error.txt"
    try:
        log_dir.mkdir(parents=True, exist_ok=True)
        path.write_text(f"iras {__version__}, argv {sys.argv!r}\n{traceback.format_exc()}")
    except OSError:
        path = Path(os.devnull)
    return path
