"""The one cache of generated artefacts: plans, G* graphs, vision exemplars and calibrations.

Every entry lives in ``<root>/<kind>/<key>.<json|npz>``. The root is ``$IRAS_CACHE_DIR`` if
set, else ``$XDG_CACHE_HOME/iras``, else ``~/.cache/iras`` (the same root setup builds
SWI-Prolog into). A key is a digest of the content the artefact was made from
(:func:`content_key`): an edited part file, rule file or camera file gives another key, so
stale data is never used, whatever the files' dates.

Entries are stored in formats that cannot execute code when read: JSON, and numpy's npz
with pickling refused. Each entry records its key and a SHA-256 of its payload; an entry that
is unreadable, truncated, of another format or key, or whose payload does not match its
digest is reported in one line on stderr (``iras: cache: ... is corrupt (...); rebuilding``),
removed and treated as a miss, so the caller rebuilds it. Writes are atomic (a temporary
file renamed into place); a cache that cannot be written is skipped silently (the artefact
is still returned, just not kept).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import sys
import tempfile
import zipfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from iras.files import WriteFailed, write_atomic

#: The stored form of every entry; bump when it changes (older entries are then misses).
FORMAT = "iras-cache/1"

#: The kinds of artefact, each a sub-folder of the root.
KINDS = ("plans", "gstar", "grasps", "exemplars", "calibration")


def _to_stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


#: Called with the one line that reports a corrupt entry (stderr by default).
report: Callable[[str], None] = _to_stderr


def cache_root() -> Path:
    """The cache root (not created here): ``$IRAS_CACHE_DIR``, ``$XDG_CACHE_HOME/iras`` or
    ``~/.cache/iras``; when none of them names a usable place (``HOME`` empty or not an
    absolute path, say) a folder of the temporary directory, ``iras-cache-<uid>``, with one
    warning per process."""
    root = os.environ.get("IRAS_CACHE_DIR")
    if root:
        return Path(root)
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and Path(xdg).is_absolute():
        return Path(xdg) / "iras"
    home = os.environ.get("HOME", "")
    if home and Path(home).is_absolute() and Path(home).is_dir():
        return Path(home) / ".cache" / "iras"
    return _temporary_root(home)


_warned_home = False


def _temporary_root(home: str) -> Path:
    global _warned_home
    uid = os.getuid() if hasattr(os, "getuid") else 0
    path = Path(tempfile.gettempdir()) / f"iras-cache-{uid}"
    if not _warned_home:
        _warned_home = True
        report(
            f"iras: HOME is {home!r}, not a folder iras can keep its cache in; "
            f"using {path} (set IRAS_CACHE_DIR or XDG_CACHE_HOME to choose)"
        )
    return path


def kind_dir(kind: str, folder: str | Path | None = None) -> Path:
    """The folder of ``kind``'s entries: ``folder`` if given (a caller's override, e.g. a
    test's), else ``<root>/<kind>``."""
    if kind not in KINDS:
        raise ValueError(f"unknown cache kind {kind!r}; kinds: {', '.join(KINDS)}")
    return Path(folder) if folder is not None else cache_root() / kind


def content_key(*items: Any) -> str:
    """A hex key (32 digits of SHA-256) of ``items``: bytes as they are, a :class:`Path` as
    its name and bytes (``<missing>`` when unreadable), anything else as canonical JSON."""
    h = hashlib.sha256()
    for item in items:
        if isinstance(item, bytes | bytearray):
            h.update(b"b")
            h.update(len(item).to_bytes(8, "little"))
            h.update(item)
        elif isinstance(item, Path):
            h.update(b"p")
            h.update(str(item).encode())
            try:
                data = item.read_bytes()
            except OSError:
                data = b"<missing>"
            h.update(len(data).to_bytes(8, "little"))
            h.update(data)
        else:
            text = json.dumps(item, sort_keys=True, default=str).encode()
            h.update(b"j")
            h.update(len(text).to_bytes(8, "little"))
            h.update(text)
    return h.hexdigest()[:32]


def digest_files(paths: Iterable[Path]) -> bytes:
    """The SHA-256 of the names and bytes of ``paths`` (in the order given)."""
    h = hashlib.sha256()
    for p in paths:
        h.update(str(p).encode())
        try:
            h.update(p.read_bytes())
        except OSError:
            h.update(b"<missing>")
    return h.digest()


# -- JSON entries ---------------------------------------------------------------------------


def load_json(kind: str, key: str, folder: str | Path | None = None) -> Any | None:
    """The payload stored for ``key``, or None (a miss; a corrupt entry is reported and
    removed)."""
    path = kind_dir(kind, folder) / f"{key}.json"
    if not path.is_file():
        return None
    try:
        entry = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return _corrupt(path, f"not JSON: {exc}")
    if not isinstance(entry, dict) or entry.get("format") != FORMAT or "payload" not in entry:
        return _corrupt(path, "not an iras cache entry of this version")
    if entry.get("key") != key:
        return _corrupt(path, f"holds key {entry.get('key')!r}")
    if entry.get("sha256") != _json_digest(entry["payload"]):
        return _corrupt(path, "its payload does not match its digest")
    return entry["payload"]


def store_json(kind: str, key: str, payload: Any, folder: str | Path | None = None) -> Path | None:
    """Store ``payload`` (JSON-serialisable) for ``key``; the file, or None when the cache
    cannot be written."""
    entry = {"format": FORMAT, "key": key, "sha256": _json_digest(payload), "payload": payload}
    return _write(kind_dir(kind, folder) / f"{key}.json", json.dumps(entry).encode())


def _json_digest(payload: Any) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


# -- array entries --------------------------------------------------------------------------


def load_arrays(
    kind: str, key: str, folder: str | Path | None = None
) -> dict[str, np.ndarray] | None:
    """The arrays stored for ``key``, or None (a miss; a corrupt entry is reported and
    removed). Object arrays are refused (``allow_pickle=False``)."""
    path = kind_dir(kind, folder) / f"{key}.npz"
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {name: z[name] for name in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        return _corrupt(path, f"unreadable: {type(exc).__name__}: {exc}")
    meta = arrays.pop("__entry__", None)
    if meta is None:
        return _corrupt(path, "not an iras cache entry")
    try:
        info = json.loads(bytes(meta).decode())
    except (ValueError, UnicodeDecodeError):
        return _corrupt(path, "its header is not JSON")
    if info.get("format") != FORMAT or info.get("key") != key:
        return _corrupt(path, "of another version or key")
    if info.get("sha256") != _arrays_digest(arrays):
        return _corrupt(path, "its arrays do not match their digest")
    return arrays


def store_arrays(
    kind: str, key: str, arrays: Mapping[str, np.ndarray], folder: str | Path | None = None
) -> Path | None:
    """Store ``arrays`` (numeric or string arrays, no objects) for ``key``; the file, or None
    when the cache cannot be written."""
    arrays = {k: np.asarray(v) for k, v in arrays.items()}
    for k, v in arrays.items():
        if v.dtype == object:
            raise TypeError(f"cache entry {key}: array {k!r} holds Python objects")
    info = {"format": FORMAT, "key": key, "sha256": _arrays_digest(arrays)}
    buf = io.BytesIO()
    header = np.frombuffer(json.dumps(info).encode(), dtype=np.uint8)
    np.savez(buf, **{"__entry__": header, **arrays})
    return _write(kind_dir(kind, folder) / f"{key}.npz", buf.getvalue())


def _arrays_digest(arrays: Mapping[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


# -- files ----------------------------------------------------------------------------------


def _write(path: Path, data: bytes) -> Path | None:
    """:func:`iras.files.write_atomic`; None when the cache cannot be written (skipped)."""
    try:
        return write_atomic(path, data)
    except WriteFailed:
        return None


def _corrupt(path: Path, why: str) -> Any:
    """Report the corrupt entry ``path`` in one line, remove it; returns None (a miss)."""
    report(f"iras: cache: {path} is corrupt ({why}); rebuilding")
    path.unlink(missing_ok=True)
    return None


def clear(kind: str | None = None, folder: str | Path | None = None) -> int:
    """Delete the entries of ``kind`` (every kind when None; ``folder`` needs a kind);
    return how many."""
    n = 0
    for k in KINDS if kind is None else (kind,):
        d = kind_dir(k, folder)
        for p in list(d.glob("*.json")) + list(d.glob("*.npz")):
            p.unlink(missing_ok=True)
            n += 1
    return n


__all__ = [
    "FORMAT",
    "KINDS",
    "cache_root",
    "clear",
    "content_key",
    "digest_files",
    "kind_dir",
    "load_arrays",
    "load_json",
    "report",
    "store_arrays",
    "store_json",
]
