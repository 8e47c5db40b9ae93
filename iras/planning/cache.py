"""The plan cache: a plan is the same for every throw, so it is computed once.

Plans are entries of kind ``plans`` of the one cache (:mod:`iras.cache`: JSON, under
``$IRAS_CACHE_DIR`` / ``$XDG_CACHE_HOME/iras`` / ``~/.cache/iras``; ``$IRAS_PLAN_CACHE``
names the plans folder itself, for tests and shared caches). The key is a digest of
everything the plan depends on: the goal text, the planner options, the planner's Prolog
sources (the cell database ``cell.pl`` among them), the model data of every data folder
(part files with their mesh files, fixture files, the cell file and its user overlays:
:mod:`iras.datafolders`), the geometry code that computes the label sets
(``iras/geometry/**/*.py``) and the contents of the user rule files. Changing any of them gives
another key (a miss).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from iras import cache
from iras.datafolders import cell_files as _cell_files
from iras.datafolders import files
from iras.geometry.parts import part_source_files
from iras.logic.engine import PROLOG_DIR

_SOURCES = ("actions.pl", "planner.pl", "cell.pl", "goals.pl", "plan_export.pl")
_GEOMETRY_DIR = Path(__file__).resolve().parents[1] / "geometry"
#: Bump when the stored form changes.
FORMAT = 3


def cache_dir(override: str | Path | None = None) -> Path:
    """The plans folder (not created here): ``override``, ``$IRAS_PLAN_CACHE`` or the one
    cache's ``plans`` folder."""
    if override is not None:
        return Path(override)
    env = os.environ.get("IRAS_PLAN_CACHE")
    return Path(env) if env else cache.kind_dir("plans")


def data_files() -> list[Path]:
    """The model files of every data folder a plan depends on, in a stable order."""
    out: list[Path] = []
    for p in files("parts"):
        out += part_source_files(p)
    return out + files("fixtures") + _cell_files()


def data_stamp() -> tuple:
    """The data folders and the (name, modification time, size) of their model files: a
    cheap signature that changes when a folder or a model file does."""
    out = []
    for p in data_files():
        try:
            st = p.stat()
            out.append((str(p), st.st_mtime_ns, st.st_size))
        except OSError:
            out.append((str(p), 0, -1))
    return tuple(out)


def plan_key(goal: str, cell_signature: str, rule_files: Sequence[str], options: dict) -> str:
    """The cache key of a plan."""
    return cache.content_key(
        {
            "format": FORMAT,
            "goal": goal,
            "cell": cell_signature,
            "options": sorted(options.items()),
        },
        cache.digest_files([PROLOG_DIR / s for s in _SOURCES]),
        cache.digest_files(data_files()),
        cache.digest_files(sorted(_GEOMETRY_DIR.rglob("*.py"))),
        cache.digest_files([Path(r) for r in rule_files]),
    )


def load(key: str, directory: str | Path | None = None) -> dict[str, Any] | None:
    """The stored entry for ``key``, or ``None`` (missing, or corrupt: reported, a miss)."""
    entry = cache.load_json("plans", key, cache_dir(directory))
    if not isinstance(entry, dict) or "plan" not in entry:
        return None
    return entry


def store(key: str, entry: dict[str, Any], directory: str | Path | None = None) -> Path | None:
    """Write ``entry`` atomically; a cache that cannot be written is skipped (returns None)."""
    return cache.store_json("plans", key, entry, cache_dir(directory))


def clear(directory: str | Path | None = None) -> int:
    """Delete every stored plan; return how many."""
    return cache.clear("plans", cache_dir(directory))
