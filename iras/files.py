"""Writing files whole or not at all: every file iras writes (cache entries, exemplars,
calibrations, images, generated parts) goes to a temporary name in its folder and is renamed
into place (``os.replace``, atomic on one file system), so a full disk or a kill leaves the
old file or none, never a truncated one."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from iras.errors import IrasError


class WriteFailed(IrasError):
    """A file could not be written (the old one, if any, is unchanged).

    Args:
        path: the file.
        why: the operating system's reason.
    """

    exit_code = 73  # EX_CANTCREAT

    def __init__(self, path: str | Path, why: str):
        self.path, self.why = str(path), why
        super().__init__(f"cannot write {path}: {why}")


def write_atomic(path: str | Path, data: bytes | str, encoding: str = "utf-8") -> Path:
    """Write ``data`` to ``path`` through a temporary file renamed into place (the parent
    folders are made); returns the path.

    Raises:
        WriteFailed: the folder cannot be made or written, the disk is full, ...; the
            temporary file is removed.
    """
    p = Path(path)
    raw = data.encode(encoding) if isinstance(data, str) else bytes(data)
    tmp = None
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.stem[:8]}-", suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
        os.replace(tmp, p)
        return p
    except OSError as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise WriteFailed(p, exc.strerror or str(exc)) from None


__all__ = ["WriteFailed", "write_atomic"]
