"""A minimal PNG writer (8-bit grey or RGB) over :mod:`zlib`, for the ``iras vision show``
pictures; no imaging library is needed for that."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from iras.files import write_atomic


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (
        struct.pack(">I", len(data))
        + kind
        + data
        + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    )


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes of a ``uint8`` image ``(H, W)`` (grey) or ``(H, W, 3)`` (RGB)."""
    img = np.ascontiguousarray(image, dtype=np.uint8)
    if img.ndim == 2:
        colour = 0
    elif img.ndim == 3 and img.shape[2] == 3:
        colour = 2
    else:
        raise ValueError(f"image of shape {img.shape} is neither (H, W) nor (H, W, 3)")
    h, w = img.shape[:2]
    rows = img.reshape(h, -1)
    raw = np.hstack([np.zeros((h, 1), dtype=np.uint8), rows]).tobytes()
    header = struct.pack(">IIBBBBB", w, h, 8, colour, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + _chunk(b"IHDR", header)
        + _chunk(b"IDAT", zlib.compress(raw, 6))
        + _chunk(b"IEND", b"")
    )


def write_png(path: str | Path, image: np.ndarray) -> Path:
    """Write ``image`` as a PNG file; returns the path."""
    return write_atomic(path, encode_png(image))
