"""Output conventions shared by the commands: ``--json`` prints exactly one JSON object on
stdout; human text goes to stdout without ``--json``; diagnostics go to stderr.
"""

from __future__ import annotations

import json
import math
import sys
from typing import Any

from iras.errors import IrasError


class OutputError(IrasError):
    """Writing iras's own output failed (a full disk, a closed pipe, a device error).

    Args:
        stream: ``"stdout"`` or ``"stderr"``.
        why: the operating system's reason.
    """

    exit_code = 74  # EX_IOERR

    def __init__(self, stream: str, why: str):
        self.stream, self.why = stream, why
        super().__init__(f"cannot write to {stream}: {why}")


class GuardedStream:
    """A text stream whose failing writes raise :class:`OutputError` (the CLI installs one
    over stdout and stderr for the length of a command: the error handler then knows it is
    the output that failed, and never writes its report to the failing stream)."""

    def __init__(self, stream: Any, name: str):
        self._stream, self._name = stream, name
        self.failed = False

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            raise  # the reader went away (``iras cell | head``): not an error of ours
        except OSError as exc:
            self.failed = True
            raise OutputError(self._name, exc.strerror or str(exc)) from None

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            self.failed = True
            raise OutputError(self._name, exc.strerror or str(exc)) from None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _clean(value: Any) -> Any:
    # JSON has no NaN/Infinity: report them as null rather than emit invalid JSON.
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "tolist"):
        return _clean(value.tolist())
    return value


def emit_json(obj: dict[str, Any]) -> None:
    """Print ``obj`` as one JSON object (one line) on stdout."""
    if not isinstance(obj, dict):
        raise TypeError("emit_json takes a dict: --json prints exactly one JSON object")
    sys.stdout.write(json.dumps(_clean(obj), sort_keys=False, allow_nan=False) + "\n")
    sys.stdout.flush()


def say(*parts: Any) -> None:
    """Print human-readable text on stdout."""
    print(*parts)


def warn(*parts: Any) -> None:
    """Print a diagnostic on stderr."""
    print(*parts, file=sys.stderr)
