"""The on-disk plan cache: a plan is the same for every throw, so it is computed once.

A plan is stored as JSON under ``~/.cache/iras/plans/<key>.json`` (``$IRAS_PLAN_CACHE``
overrides the directory). The key is a SHA-256 of everything the plan depends on: the goal
text, the planner options, the planner's Prolog sources (the cell database ``prolog/cell.pl``
among them), the model data (``iras/data/**``), the geometry code that computes the label
sets (``iras/geometry/*.py``) and the contents of the user rule files. Changing any of them gives another key (a miss).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

_ROOT = Path(__file__).resolve().parents[2]
_SOURCES = (
    "prolog/actions.pl",
    "prolog/planner.pl",
    "prolog/cell.pl",
    "prolog/goals.pl",
    "prolog/plan_export.pl",
    "iras/geometry/predicates.py",
)
#: Bump when the stored form changes.
FORMAT = 1


def cache_dir(override: str | Path | None = None) -> Path:
    """The cache directory (not created here)."""
    if override is not None:
        return Path(override)
    env = os.environ.get("IRAS_PLAN_CACHE")
    if env:
        return Path(env)
    return Path.home() / ".cache" / "iras" / "plans"


def _digest_files(h: Any, paths: Sequence[Path]) -> None:
    for p in paths:
        h.update(str(p.relative_to(_ROOT) if p.is_relative_to(_ROOT) else p).encode())
        h.update(p.read_bytes() if p.is_file() else b"<missing>")


def plan_key(goal: str, cell_signature: str, rule_files: Sequence[str], options: dict) -> str:
    """The cache key of a plan."""
    h = hashlib.sha256()
    h.update(
        json.dumps(
            {
                "format": FORMAT,
                "goal": goal,
                "cell": cell_signature,
                "options": sorted(options.items()),
            }
        ).encode()
    )
    data = sorted(
        f
        for f in (_ROOT / "iras" / "data").rglob("*")
        if f.suffix.lower() in (".json", ".stl", ".obj", ".ply")  # parts and their mesh files
    )
    data += sorted((_ROOT / "iras" / "geometry").glob("*.py"))
    _digest_files(h, [_ROOT / s for s in _SOURCES] + data)
    _digest_files(h, [Path(r) for r in rule_files])
    return h.hexdigest()[:32]


def load(key: str, directory: str | Path | None = None) -> dict[str, Any] | None:
    """The stored entry for ``key``, or ``None`` (missing or unreadable: a miss)."""
    path = cache_dir(directory) / f"{key}.json"
    try:
        entry = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(entry, dict) or entry.get("format") != FORMAT or "plan" not in entry:
        return None
    return entry


def store(key: str, entry: dict[str, Any], directory: str | Path | None = None) -> Path | None:
    """Write ``entry`` atomically; a cache that cannot be written is skipped (returns None)."""
    d = cache_dir(directory)
    try:
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump({"format": FORMAT, **entry}, f)
        path = d / f"{key}.json"
        os.replace(tmp, path)
        return path
    except OSError:
        return None


def clear(directory: str | Path | None = None) -> int:
    """Delete every stored plan; return how many."""
    n = 0
    for p in cache_dir(directory).glob("*.json"):
        p.unlink(missing_ok=True)
        n += 1
    return n
