"""3×3 rotations and 3-vectors as tuples of floats (rows of tuples), the algebra of the
fixture pose solver (:mod:`iras.geometry.fixture_pose`): for single unit vectors, several
times faster than numpy's small-array calls."""

from __future__ import annotations

import math

import numpy as np

from iras.types import Mat4


def _rx(t: float):
    c, s = math.cos(t), math.sin(t)
    return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))


def _ry(t: float):
    c, s = math.cos(t), math.sin(t)
    return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))


def _rz(t: float):
    c, s = math.cos(t), math.sin(t)
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


def _mv(M, v):
    (a, b, c), (d, e, f), (g, h, i) = M
    x, y, z = v
    return (a * x + b * y + c * z, d * x + e * y + f * z, g * x + h * y + i * z)


def _mm(A, B):
    (a, b, c), (d, e, f), (g, h, i) = A
    (j, k, l), (m, n, o), (p, q, r) = B  # noqa: E741
    return (
        (a * j + b * m + c * p, a * k + b * n + c * q, a * l + b * o + c * r),
        (d * j + e * m + f * p, d * k + e * n + f * q, d * l + e * o + f * r),
        (g * j + h * m + i * p, g * k + h * n + i * q, g * l + h * o + i * r),
    )


def _tr(A):
    (a, b, c), (d, e, f), (g, h, i) = A
    return ((a, d, g), (b, e, h), (c, f, i))


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _unit(v):
    n = math.sqrt(_dot(v, v))
    return (v[0] / n, v[1] / n, v[2] / n)


def _rows4(R, t):
    (a, b, c), (d, e, f), (g, h, i) = R
    return ((a, b, c, t[0]), (d, e, f, t[1]), (g, h, i, t[2]), (0.0, 0.0, 0.0, 1.0))


def _transform(R, t) -> Mat4:
    return np.array(_rows4(R, t))


def _rows(A: np.ndarray):
    return tuple(map(tuple, A.tolist()))


def _solve3(rows, rhs):
    """x with rows · x = rhs for three float triples (Cramer's rule); rows independent."""
    a, b, c = rows
    bc, ca, ab = _cross(b, c), _cross(c, a), _cross(a, b)
    det = _dot(a, bc)
    r0, r1, r2 = rhs
    return (
        (r0 * bc[0] + r1 * ca[0] + r2 * ab[0]) / det,
        (r0 * bc[1] + r1 * ca[1] + r2 * ab[1]) / det,
        (r0 * bc[2] + r1 * ca[2] + r2 * ab[2]) / det,
    )
