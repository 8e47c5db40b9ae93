"""Output conventions shared by the commands: ``--json`` prints exactly one JSON object on
stdout; human text goes to stdout without ``--json``; diagnostics go to stderr.
"""

from __future__ import annotations

import json
import math
import sys
from typing import Any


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
