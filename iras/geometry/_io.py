"""Reading model files (JSON) with errors that name the file and the problem.

Helpers used by the cell, part and fixture loaders: every missing key, wrong type, NaN or
wrong length raises :class:`~iras.geometry.errors.ModelFileError` with the file path and the
JSON path of the offending value (``faces[3].normal``).
"""

from __future__ import annotations

import builtins
import math
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from iras.geometry.errors import ModelFileError
from iras.jsonfile import JsonFileError, parse_json, read_json_file


def read_json(path: Path) -> dict[str, Any]:
    """Parse ``path`` as a JSON object.

    Raises:
        ModelFileError: unreadable file, invalid JSON (with line and column), or a top-level
            value that is not an object.
    """
    try:
        return read_json_file(path, dict)
    except JsonFileError as exc:
        raise ModelFileError(path, exc.why) from None


def parse_json_text(path: Path, text: str) -> dict[str, Any]:
    """``text`` (of the file ``path``, e.g. merged data folders' cell files) as a JSON object.

    Raises:
        ModelFileError: invalid JSON, nested too deep, or not an object.
    """
    try:
        return parse_json(text, path, dict)
    except JsonFileError as exc:
        raise ModelFileError(path, exc.why) from None


class Reader:
    """Typed access to one JSON object of a model file, naming the file and key on error.

    Args:
        path: the file (for messages).
        data: the JSON object.
        where: the JSON path of ``data`` inside the file (``""`` for the top level).
    """

    def __init__(self, path: Path, data: Any, where: str = ""):
        self.path, self.where = path, where
        if not isinstance(data, dict):
            self.fail(f"{where or 'value'} must be an object")
        self.data: dict[str, Any] = data

    def _key(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, problem: builtins.str) -> NoReturn:
        """Raise :class:`ModelFileError` for this file."""
        raise ModelFileError(self.path, problem)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ...) -> Any:
        if key not in self.data:
            if default is ...:
                self.fail(f"missing key {self._key(key)!r}")
            return default
        return self.data[key]

    def sub(self, key: str) -> Reader:
        return Reader(self.path, self.raw(key), self._key(key))

    def items(self, key: str) -> list[Reader]:
        value = self.raw(key)
        if not isinstance(value, list):
            self.fail(f"{self._key(key)} must be a list")
        return [Reader(self.path, v, f"{self._key(key)}[{i}]") for i, v in enumerate(value)]

    def str(self, key: builtins.str, default: Any = ...) -> builtins.str:
        value = self.raw(key, default)
        if not isinstance(value, str) or not value:
            self.fail(f"{self._key(key)} must be a non-empty string, got {value!r}")
        return value

    def number(self, key: builtins.str, default: Any = ..., positive: bool = False) -> float:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(f"{self._key(key)} must be a number, got {value!r}")
        if not math.isfinite(value):
            self.fail(f"{self._key(key)} is {value!r}; must be finite")
        if positive and value <= 0:
            self.fail(f"{self._key(key)} must be positive, got {value!r}")
        return float(value)

    def integer(self, key: builtins.str, default: Any = ..., minimum: int | None = None) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(f"{self._key(key)} must be an integer, got {value!r}")
        if minimum is not None and value < minimum:
            self.fail(f"{self._key(key)} must be >= {minimum}, got {value}")
        return value

    def vector(
        self, key: builtins.str, n: int = 3, default: Any = ..., unit: bool = False
    ) -> np.ndarray:
        value = self.raw(key, default)
        return self.as_vector(value, self._key(key), n, unit)

    def as_vector(
        self, value: Any, name: builtins.str, n: int = 3, unit: bool = False
    ) -> np.ndarray:
        if (
            not isinstance(value, list)
            or len(value) != n
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
        ):
            self.fail(f"{name} must be a list of {n} numbers, got {value!r}")
        arr = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(arr)):
            self.fail(f"{name} contains NaN or infinity: {value!r}")
        if unit:
            norm = float(np.linalg.norm(arr))
            if norm < 1e-12:
                self.fail(f"{name} is the zero vector; a direction is needed")
            arr = arr / norm
        return arr
