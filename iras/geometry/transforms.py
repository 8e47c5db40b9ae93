"""Homogeneous transforms and rotations as plain functions over numpy arrays.

Rotations are ``(3, 3)`` arrays, transforms ``(4, 4)``; a transform named ``T_a_b`` maps
coordinates in frame ``b`` to frame ``a`` (``p_a = T_a_b @ p_b``). Angles in radians,
lengths in metres.
"""

from __future__ import annotations

import math

import numpy as np

from iras.errors import InvalidValue
from iras.types import Mat3, Mat4, Vec3


def rotx(theta: float) -> Mat3:
    """Rotation by ``theta`` (rad) about the x axis."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def roty(theta: float) -> Mat3:
    """Rotation by ``theta`` (rad) about the y axis."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotz(theta: float) -> Mat3:
    """Rotation by ``theta`` (rad) about the z axis."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_axis(axis: Vec3, theta: float) -> Mat3:
    """Rotation by ``theta`` (rad) about the unit vector ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(theta) * K + (1.0 - math.cos(theta)) * (K @ K)


def rpy_to_matrix(rpy: Vec3) -> Mat3:
    """Rotation from roll, pitch, yaw (rad) as URDF defines them: ``Rz(y) @ Ry(p) @ Rx(r)``."""
    r, p, y = (float(v) for v in rpy)
    return rotz(y) @ roty(p) @ rotx(r)


def make_transform(R: Mat3 | None = None, p: Vec3 | None = None) -> Mat4:
    """Transform with rotation ``R`` (identity if None) and translation ``p`` (m, zero if None)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def translation(p: Vec3) -> Mat4:
    """Pure translation by ``p`` (m)."""
    return make_transform(None, p)


def xyz_rpy_to_transform(xyz: Vec3, rpy: Vec3) -> Mat4:
    """Transform from a position (m) and URDF roll-pitch-yaw angles (rad)."""
    return make_transform(rpy_to_matrix(rpy), np.asarray(xyz, dtype=float))


def invert(T: Mat4) -> Mat4:
    """Inverse of a rigid transform (uses the transpose of its rotation)."""
    R, p = T[:3, :3], T[:3, 3]
    Ti = np.eye(4)
    Ti[:3, :3] = R.T
    Ti[:3, 3] = -R.T @ p
    return Ti


def transform_points(T: Mat4, points: np.ndarray) -> np.ndarray:
    """Apply ``T`` to points of shape ``(N, 3)`` (or one point ``(3,)``)."""
    pts = np.asarray(points, dtype=float)
    return pts @ T[:3, :3].T + T[:3, 3]


def rotation_angle(R: Mat3) -> float:
    """Angle (rad, in [0, π]) of the rotation ``R``."""
    c = (np.trace(R) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, c)))


def is_rotation(R: Mat3, tol: float = 1e-9) -> bool:
    """True when ``R`` is orthonormal with determinant +1 to ``tol``."""
    R = np.asarray(R, dtype=float)
    return (
        R.shape == (3, 3)
        and bool(np.all(np.isfinite(R)))
        and np.allclose(R.T @ R, np.eye(3), atol=tol)
        and abs(np.linalg.det(R) - 1.0) < tol
    )


def _shown(value: object) -> object:
    """An array-like value as nested lists, so that the message stays on one line."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _finite_array(value: object, what: str, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float array of ``shape`` with no NaN or infinity, or InvalidValue."""
    try:
        A = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        A = None
    dims = "x".join(map(str, shape))
    if A is None or A.shape != shape:
        got = "" if A is None else f", got shape {A.shape}"
        raise InvalidValue(what, _shown(value), f"expected a {dims} array of numbers{got}")
    if not np.isfinite(A).all():
        raise InvalidValue(what, _shown(value), "contains NaN or infinity")
    return A


def check_transform(T: object, what: str, tol: float = 1e-6) -> Mat4:
    """Return ``T`` as a float ``(4, 4)`` array, or raise if it is not a rigid transform.

    Args:
        T: anything array-like (a list of 4 rows from Prolog, an ndarray).
        what: how to name it in the error, e.g. ``"pose tm_block_clamp_fe2e4764f0"``.
        tol: tolerance on orthonormality and on the last row.

    Raises:
        InvalidValue: wrong shape, NaN/inf, bottom row not ``[0 0 0 1]``, or a rotation part
            that is not orthonormal with determinant +1.
    """
    A = _finite_array(T, what, (4, 4))
    if not np.allclose(A[3], [0.0, 0.0, 0.0, 1.0], atol=tol):
        raise InvalidValue(what, _shown(T), "last row is not [0, 0, 0, 1]")
    if not is_rotation(A[:3, :3], tol):
        raise InvalidValue(what, _shown(T), "rotation part is not orthonormal with det +1")
    return A


def check_rotation(R: object, what: str, tol: float = 1e-6) -> Mat3:
    """Return ``R`` as a float ``(3, 3)`` array, or raise if it is not a rotation.

    Cheap enough for every call of a solver (plain floats for the orthonormality test).

    Args:
        R: anything array-like.
        what: how to name it in the error, e.g. ``"R_world_part0 of block"``.
        tol: tolerance on orthonormality and on the determinant.

    Raises:
        InvalidValue: wrong shape, NaN/inf, or not orthonormal with determinant +1.
    """
    if isinstance(R, np.ndarray) and R.dtype == np.float64 and R.shape == (3, 3):
        A = R  # the common case, checked on plain floats below
    else:
        A = _finite_array(R, what, (3, 3))
    (a, b, c), (d, e, f), (g, h, i) = A.tolist()
    if not all(map(math.isfinite, (a, b, c, d, e, f, g, h, i))):
        raise InvalidValue(what, _shown(R), "contains NaN or infinity")
    gram = (
        a * a + d * d + g * g - 1.0,
        b * b + e * e + h * h - 1.0,
        c * c + f * f + i * i - 1.0,
        a * b + d * e + g * h,
        a * c + d * f + g * i,
        b * c + e * f + h * i,
    )
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if max(map(abs, gram)) > tol or abs(det - 1.0) > tol:
        raise InvalidValue(what, _shown(R), "not orthonormal with det +1")
    return A


def check_vector(v: object, what: str, n: int = 3, nonzero: bool = False) -> np.ndarray:
    """Return ``v`` as a finite float ``(n,)`` array, or raise.

    Raises:
        InvalidValue: not ``n`` numbers, NaN/inf, or (``nonzero``) the zero vector.
    """
    if isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (n,):
        a = v  # the common case, checked on plain floats below
    else:
        a = _finite_array(v, what, (n,))
    vals = a.tolist()
    if not all(map(math.isfinite, vals)):
        raise InvalidValue(what, _shown(v), "contains NaN or infinity")
    if nonzero and not any(vals):
        raise InvalidValue(what, _shown(v), "is the zero vector; a direction is needed")
    return a


def check_finite(x: object, what: str, positive: bool = False) -> float:
    """Return ``x`` as a float, or raise if it is not a finite (``positive``: > 0) number.

    Raises:
        InvalidValue: not a number, NaN/inf, or not positive when asked.
    """
    if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise InvalidValue(what, x, "must be a number")
    v = float(x)
    if not math.isfinite(v):
        raise InvalidValue(what, x, "must be finite")
    if positive and v <= 0.0:
        raise InvalidValue(what, x, "must be positive")
    return v


def check_finite_transform(T: object, what: str) -> Mat4:
    """Return ``T`` as a float ``(4, 4)`` array, or raise if it has another shape or holds
    NaN/inf (the cheap guard of hot paths; :func:`check_transform` also checks rigidity).

    Raises:
        InvalidValue: wrong shape or NaN/inf.
    """
    return _finite_array(T, what, (4, 4))


def unit(v: Vec3) -> Vec3:
    """``v`` divided by its norm."""
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def perpendicular_basis(n: Vec3) -> tuple[Vec3, Vec3]:
    """Two unit vectors ``(u, v)`` with ``(u, v, n)`` right-handed and orthonormal.

    Deterministic: ``u`` is the cross product of ``n`` with the coordinate axis least aligned
    with it, so the same ``n`` always gives the same basis.
    """
    n = unit(n)
    e = np.zeros(3)
    e[int(np.argmin(np.abs(n)))] = 1.0
    u = unit(np.cross(e, n))
    v = np.cross(n, u)
    return u, v


def matrix_rows(T: Mat4) -> list[list[float]]:
    """``T`` as a list of row lists of floats (the form Prolog receives)."""
    return [[float(x) for x in row] for row in np.asarray(T)]
