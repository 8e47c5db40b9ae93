"""One way to read a JSON file: bytes bounded, decoded as UTF-8, parsed with its nesting
bounded, every problem one line naming the file (issue 17). The typed readers of each format
(:mod:`iras.geometry._io` for parts, fixtures and the cell; the scenario reader) work on what
this returns."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from iras.errors import IrasError

#: A JSON file iras reads is at most this large (bytes): a part with an inline mesh of some
#: hundred thousand triangles fits; a stray log file does not.
MAX_JSON_BYTES = 64 * 1024 * 1024
#: A value quoted in an error message is cut to this many characters.
QUOTE_CHARS = 80


class JsonFileError(IrasError):
    """A JSON file that cannot be read: unreadable, too large, not UTF-8, not JSON, nested
    too deep, or of the wrong top-level type.

    Args:
        path: the file.
        why: the problem (one line).
    """

    exit_code = 2

    def __init__(self, path: str | Path, why: str):
        self.path, self.why = str(path), why
        super().__init__(f"{path}: {why}")


def quote(value: Any, limit: int = QUOTE_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters (with ``...`` and the full length)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def parse_json(
    raw: bytes | str,
    path: str | Path = "<text>",
    top: type | None = None,
    object_pairs_hook=None,
) -> Any:
    """Parse ``raw`` (bytes decoded as UTF-8) as JSON.

    Raises:
        JsonFileError: not UTF-8 (with the byte offset), too large, invalid JSON (line and
            column), nested deeper than Python's JSON reader follows (about a thousand
            levels: a RecursionError, caught), or (with ``top``) a top level of another type.
            ``object_pairs_hook`` is :func:`json.loads`'s (its own errors pass through).
    """
    if len(raw) > MAX_JSON_BYTES:
        raise JsonFileError(path, f"{len(raw)} bytes: larger than {MAX_JSON_BYTES} bytes")
    if isinstance(raw, bytes):
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise JsonFileError(
                path, f"not UTF-8 text (byte {exc.start}: {raw[exc.start : exc.start + 1]!r})"
            ) from None
    else:
        text = raw
    try:
        data = json.loads(text, object_pairs_hook=object_pairs_hook)
    except json.JSONDecodeError as exc:
        raise JsonFileError(
            path, f"invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
        ) from None
    except RecursionError:
        raise JsonFileError(
            path, "arrays or objects nested deeper than the JSON reader follows"
        ) from None
    if top is not None and not isinstance(data, top):
        kind = "an object" if top is dict else "an array" if top is list else top.__name__
        raise JsonFileError(path, f"the top level must be {kind}, not {type(data).__name__}")
    return data


def read_json_file(path: str | Path, top: type | None = None, object_pairs_hook=None) -> Any:
    """:func:`parse_json` of the file's bytes (at most :data:`MAX_JSON_BYTES` read).

    Raises:
        JsonFileError: the file cannot be read (the reason), or see :func:`parse_json`.
    """
    p = Path(path)
    try:
        with p.open("rb") as fh:
            raw = fh.read(MAX_JSON_BYTES + 1)
    except OSError as exc:
        raise JsonFileError(p, f"cannot read: {exc.strerror or exc}") from None
    return parse_json(raw, p, top, object_pairs_hook)


__all__ = [
    "MAX_JSON_BYTES",
    "JsonFileError",
    "parse_json",
    "quote",
    "read_json_file",
]
