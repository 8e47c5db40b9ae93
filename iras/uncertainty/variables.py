"""Bounded uncertainty variables (paper Sec. VI, eq. 6-10, 12, 15) and their boxes.

Uncertain quantities are variables that take values in bounded intervals; a :class:`Box` is
a set of named intervals. Four kinds of uncertainty, each a fixed tuple of variable names:

- **object** (eq. 6-8), ``OBJECT_VARIABLES = (dx, dy, dz, dtheta)``: an object resting in a
  stable pose, relative to a reference frame whose z is vertical (the world for a part on the
  table, the actual fixture frame for a fixtured part):
  ``T_ref_object = T_Δo T_o R_Δo R_o`` with ``T_Δo`` the translation ``(dx, dy, dz)``,
  ``T_o`` the ideal location, ``R_Δo`` the rotation by ``dtheta`` about the reference z and
  ``R_o`` the ideal orientation: the object turns about the vertical through its origin;
- **gripper** (eq. 9), ``GRIPPER_VARIABLES = (dxg, dyg, dzg, dthetag)``: the TCP's error in
  its own frame, ``T_world_tcp = T_w^g T_Δg``, ``T_Δg = [Rz(dthetag), (dxg, dyg, dzg)]``;
- **fixture** (eq. 10), ``FIXTURE_VARIABLES = (dxf, dyf, dthetaf)``: the fixture's error in
  its own frame, ``T_world_fixture = T_w^f T_Δf``, ``T_Δf = [Rz(dthetaf), (dxf, dyf, 0)]``;
  a world displacement ΔO_f converts with ``[ΔXf ΔYf 0 1]^t = R_f^{-1} ΔO_f``
  (:func:`fixture_offsets_from_world`, :func:`fixture_box_from_world`);
- **held** (T_Δ of eq. 12 and 15), ``HELD_VARIABLES = (hx, hy, hz, hrx, hry, hrz)``: a part
  in the gripper, in the TCP frame: ``T_tcp_part = T_Δ T_tcp_part_ideal`` with
  ``T_Δ = Trans(hx, hy, hz) Rx(hrx) Ry(hry) Rz(hrz)`` (about the TCP's axes through its
  origin). ``hy`` is the slip along the jaw (closing) axis, ``hry`` the rotation about it;
  the others are whatever the pickup leaves (:mod:`iras.uncertainty.propagation`).

The transforms are functions of a point of a box, vectorized over many points: ``values`` is
``(N, k)`` (or ``(k,)``) in the kind's variable order, the result ``(N, 4, 4)`` (or
``(4, 4)``). Lengths in metres, angles in radians.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from iras.geometry.transforms import check_rotation, check_transform
from iras.types import FloatArray, Mat3, Mat4
from iras.uncertainty.errors import (
    DuplicateVariable,
    InvalidInterval,
    MissingVariables,
    UnknownVariables,
)

OBJECT_VARIABLES = ("dx", "dy", "dz", "dtheta")
GRIPPER_VARIABLES = ("dxg", "dyg", "dzg", "dthetag")
FIXTURE_VARIABLES = ("dxf", "dyf", "dthetaf")
HELD_VARIABLES = ("hx", "hy", "hz", "hrx", "hry", "hrz")

#: Every kind and its variables.
KINDS: dict[str, tuple[str, ...]] = {
    "object": OBJECT_VARIABLES,
    "gripper": GRIPPER_VARIABLES,
    "fixture": FIXTURE_VARIABLES,
    "held": HELD_VARIABLES,
}

#: The variables that are angles (rad); the others are lengths (m).
ANGLE_VARIABLES = frozenset({"dtheta", "dthetag", "dthetaf", "hrx", "hry", "hrz"})

Interval = tuple[float, float]


def _read_only(a: np.ndarray) -> FloatArray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Box:
    """Named closed intervals ``[lo_i, hi_i]``, each finite with ``lo_i <= hi_i``.

    Immutable: ``lo`` and ``hi`` are read-only arrays; every change returns a new box.

    Attributes:
        names: the variables, in order.
        lo: lower bounds, shape ``(len(names),)``.
        hi: upper bounds, shape ``(len(names),)``.

    Raises:
        InvalidInterval: a bound that is not a finite number, or ``lo > hi``.
        DuplicateVariable: a name given twice.
    """

    names: tuple[str, ...]
    lo: FloatArray
    hi: FloatArray

    def __post_init__(self) -> None:
        names = tuple(self.names)
        seen: dict[str, int] = {}
        for i, n in enumerate(names):
            if not isinstance(n, str) or not n:
                raise InvalidInterval(repr(n), None, None, "a variable name must be a string")
            if n in seen:
                raise DuplicateVariable(n, self._pair(seen[n]), self._pair(i))
            seen[n] = i
        lo, hi = self._bounds(names, self.lo), self._bounds(names, self.hi)
        for n, a, b in zip(names, lo.tolist(), hi.tolist(), strict=True):
            if not (math.isfinite(a) and math.isfinite(b)):
                raise InvalidInterval(n, a, b, "bounds must be finite")
            if a > b:
                raise InvalidInterval(n, a, b, "lo > hi")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "lo", _read_only(lo))
        object.__setattr__(self, "hi", _read_only(hi))

    def _pair(self, i: int) -> Any:
        try:
            return (self.lo[i], self.hi[i])
        except (TypeError, IndexError, KeyError):
            return None

    @staticmethod
    def _bounds(names: tuple[str, ...], v: Any) -> np.ndarray:
        try:
            a = np.asarray(v, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InvalidInterval(", ".join(names), v, v, "bounds must be numbers") from None
        if a.shape != (len(names),):
            raise InvalidInterval(
                ", ".join(names), v, v, f"expected {len(names)} bounds, got {a.size}"
            )
        return a

    @classmethod
    def from_intervals(cls, intervals: Mapping[str, Any]) -> Box:
        """A box from ``{name: (lo, hi)}`` or ``{name: half_width}`` (``[-h, h]``, h >= 0).

        Raises:
            InvalidInterval: a bound not finite, ``lo > hi``, a negative half-width.
        """
        names, lo, hi = [], [], []
        for n, v in intervals.items():
            a, b = _interval(n, v)
            names.append(n)
            lo.append(a)
            hi.append(b)
        return cls(tuple(names), np.array(lo, dtype=float), np.array(hi, dtype=float))

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Box):
            return NotImplemented
        return (
            self.names == other.names
            and np.array_equal(self.lo, other.lo)
            and np.array_equal(self.hi, other.hi)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        body = ", ".join(f"{n}=[{a:.6g}, {b:.6g}]" for n, a, b in self.items())
        return f"Box({body})"

    def items(self) -> Iterable[tuple[str, float, float]]:
        """``(name, lo, hi)`` of each variable, in order."""
        return zip(self.names, self.lo.tolist(), self.hi.tolist(), strict=True)

    def index(self, name: str) -> int:
        """Position of ``name``; raises :class:`MissingVariables`."""
        try:
            return self.names.index(name)
        except ValueError:
            raise MissingVariables("lookup", [name], self.names) from None

    def interval(self, name: str) -> Interval:
        """``(lo, hi)`` of ``name``; raises :class:`MissingVariables`."""
        i = self.index(name)
        return float(self.lo[i]), float(self.hi[i])

    @functools.cached_property
    def mid(self) -> FloatArray:
        """Midpoints (read-only)."""
        return _read_only((self.lo + self.hi) / 2.0)

    @functools.cached_property
    def radius(self) -> FloatArray:
        """Half-widths (read-only)."""
        return _read_only((self.hi - self.lo) / 2.0)

    @functools.cached_property
    def midrad(self) -> FloatArray:
        """``(2, len)``: the midpoints, then the half-widths (read-only)."""
        return _read_only(np.stack([self.mid, self.radius]))

    def as_dict(self) -> dict[str, Interval]:
        """``{name: (lo, hi)}``."""
        return {n: (a, b) for n, a, b in self.items()}

    def replace(self, intervals: Mapping[str, Any]) -> Box:
        """A new box with the intervals of ``intervals`` (``(lo, hi)`` or a half-width) set;
        names not in this box are appended."""
        d: dict[str, Any] = dict(self.as_dict())
        for n, v in intervals.items():
            d[n] = _interval(n, v)
        return Box.from_intervals(d)

    def select(self, names: Iterable[str], what: str = "selection") -> Box:
        """The sub-box of ``names`` in that order; raises :class:`MissingVariables`."""
        names = tuple(names)
        missing = [n for n in names if n not in self.names]
        if missing:
            raise MissingVariables(what, missing, self.names)
        idx = [self.names.index(n) for n in names]
        return Box(names, self.lo[idx], self.hi[idx])

    def merge(self, *others: Box) -> Box:
        """The box over the variables of this box and ``others`` (a name in several must
        have the same interval in each).

        Raises:
            DuplicateVariable: a name with two different intervals.
        """
        d = dict(self.as_dict())
        for o in others:
            for n, a, b in o.items():
                if n in d and d[n] != (a, b):
                    raise DuplicateVariable(n, d[n], (a, b))
                d[n] = (a, b)
        return Box.from_intervals(d)

    def __or__(self, other: Box) -> Box:
        return self.merge(other)

    def hull(self, other: Box) -> Box:
        """The smallest box holding this one and ``other`` (same names, any order)."""
        o = other.select(self.names, "hull")
        return Box(self.names, np.minimum(self.lo, o.lo), np.maximum(self.hi, o.hi))

    def contains(self, points: Any) -> np.ndarray:
        """Mask ``(N,)`` of the points ``(N, len)`` (names order) inside the closed box."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        return np.all((p >= self.lo) & (p <= self.hi), axis=1)

    def sample(self, rng: np.random.Generator, n: int) -> FloatArray:
        """``n`` points drawn uniformly from the box, shape ``(n, len)`` (names order)."""
        return self.lo + (self.hi - self.lo) * rng.random((n, len(self.names)))

    def vertices(self) -> FloatArray:
        """The box's vertices ``(2^k, len)``, k the number of intervals of nonzero width."""
        axes = [np.unique([a, b]) for a, b in zip(self.lo, self.hi, strict=True)]
        grids = np.meshgrid(*axes, indexing="ij") if axes else []
        return np.stack([g.reshape(-1) for g in grids], axis=1) if axes else np.zeros((1, 0))


def _interval(name: str, v: Any) -> Interval:
    """``(lo, hi)`` from a pair or a half-width; raises :class:`InvalidInterval`."""
    if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool):
        h = float(v)
        if not math.isfinite(h):
            raise InvalidInterval(name, -h, h, "bounds must be finite")
        if h < 0:
            raise InvalidInterval(name, -h, h, "a half-width must be >= 0")
        return -h, h
    try:
        a, b = (float(x) for x in v)
    except (TypeError, ValueError):
        raise InvalidInterval(name, v, v, "expected (lo, hi) or a half-width") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InvalidInterval(name, a, b, "bounds must be finite")
    if a > b:
        raise InvalidInterval(name, a, b, "lo > hi")
    return a, b


def kind_box(kind: str, **intervals: Any) -> Box:
    """A box over all the variables of ``kind`` (:data:`KINDS`), each ``(lo, hi)`` or a
    half-width; a variable not given is exactly 0 (``[0, 0]``).

    Raises:
        UnknownVariables: a name that ``kind`` lacks (or an unknown kind).
        InvalidInterval: a bad interval.
    """
    if kind not in KINDS:
        raise UnknownVariables(kind, [kind], list(KINDS))
    allowed = KINDS[kind]
    unknown = [n for n in intervals if n not in allowed]
    if unknown:
        raise UnknownVariables(kind, unknown, allowed)
    return Box.from_intervals({n: intervals.get(n, 0.0) for n in allowed})


def object_box(**intervals: Any) -> Box:
    """An object box (eq. 6-8): ``dx, dy, dz`` (m), ``dtheta`` (rad); see :func:`kind_box`."""
    return kind_box("object", **intervals)


def gripper_box(**intervals: Any) -> Box:
    """A gripper box (eq. 9): ``dxg, dyg, dzg`` (m), ``dthetag`` (rad)."""
    return kind_box("gripper", **intervals)


def fixture_box(**intervals: Any) -> Box:
    """A fixture box (eq. 10): ``dxf, dyf`` (m, fixture frame), ``dthetaf`` (rad)."""
    return kind_box("fixture", **intervals)


def held_box(**intervals: Any) -> Box:
    """A held box (T_Δ): ``hx, hy, hz`` (m, TCP frame), ``hrx, hry, hrz`` (rad)."""
    return kind_box("held", **intervals)


# --- the transforms as functions of points of a box ------------------------------------------


def _values(values: Any, k: int, what: str) -> tuple[np.ndarray, bool]:
    v = np.asarray(values, dtype=float)
    single = v.ndim == 1
    v = np.atleast_2d(v)
    if v.ndim != 2 or v.shape[1] != k:
        raise MissingVariables(what, [f"{k} columns"], [f"shape {np.shape(values)}"])
    return v, single


def _out(T: np.ndarray, single: bool) -> FloatArray:
    return T[0] if single else T


def rot_z_batch(theta: Any) -> FloatArray:
    """Rotations ``(N, 3, 3)`` by ``theta`` ``(N,)`` about z."""
    t = np.asarray(theta, dtype=float).reshape(-1)
    c, s = np.cos(t), np.sin(t)
    R = np.zeros((t.size, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


def rot_axis_batch(axis: int, theta: Any) -> FloatArray:
    """Rotations ``(N, 3, 3)`` by ``theta`` ``(N,)`` about coordinate axis 0, 1 or 2."""
    t = np.asarray(theta, dtype=float).reshape(-1)
    c, s = np.cos(t), np.sin(t)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.zeros((t.size, 3, 3))
    R[:, axis, axis] = 1.0
    R[:, i, i], R[:, i, j], R[:, j, i], R[:, j, j] = c, -s, s, c
    return R


def _homogeneous(R: np.ndarray, p: np.ndarray) -> FloatArray:
    T = np.zeros((R.shape[0], 4, 4))
    T[:, :3, :3], T[:, :3, 3], T[:, 3, 3] = R, p, 1.0
    return T


def object_delta(values: Any) -> tuple[FloatArray, FloatArray]:
    """``(T_Δo, R_Δo)`` of eq. 7 and 8 at points ``(N, 4)`` of an object box
    (``dx, dy, dz, dtheta``): the translation and the rotation about z, each ``(N, 4, 4)``."""
    v, single = _values(values, 4, "object transform")
    n = v.shape[0]
    T = _homogeneous(np.broadcast_to(np.eye(3), (n, 3, 3)), v[:, :3])
    R = _homogeneous(rot_z_batch(v[:, 3]), np.zeros((n, 3)))
    return _out(T, single), _out(R, single)


def object_pose(T_ref_object: Mat4, values: Any) -> FloatArray:
    """``T_Δo T_o R_Δo R_o`` (eq. 6): the object's possible poses in the reference frame at
    points ``(N, 4)`` of its box, ``T_ref_object`` its ideal pose; ``(N, 4, 4)``."""
    T0 = check_transform(T_ref_object, "ideal object pose")
    v, single = _values(values, 4, "object transform")
    R = rot_z_batch(v[:, 3]) @ T0[:3, :3]
    return _out(_homogeneous(R, T0[:3, 3] + v[:, :3]), single)


def gripper_delta(values: Any) -> FloatArray:
    """``T_Δg`` of eq. 9 at points ``(N, 4)`` of a gripper box; ``(N, 4, 4)``."""
    v, single = _values(values, 4, "gripper transform")
    return _out(_homogeneous(rot_z_batch(v[:, 3]), v[:, :3]), single)


def gripper_pose(T_world_tcp: Mat4, values: Any) -> FloatArray:
    """``T_w^g T_Δg``: the possible TCP poses for the ideal ``T_world_tcp``; ``(N, 4, 4)``."""
    T0 = check_transform(T_world_tcp, "ideal gripper pose")
    return T0 @ gripper_delta(values)


def fixture_delta(values: Any) -> FloatArray:
    """``T_Δf`` of eq. 10 at points ``(N, 3)`` of a fixture box (``dxf, dyf, dthetaf``)."""
    v, single = _values(values, 3, "fixture transform")
    p = np.column_stack([v[:, 0], v[:, 1], np.zeros(v.shape[0])])
    return _out(_homogeneous(rot_z_batch(v[:, 2]), p), single)


def fixture_pose(T_world_fixture: Mat4, values: Any) -> FloatArray:
    """``T_w^f T_Δf``: the fixture's possible poses for its ideal pose; ``(N, 4, 4)``."""
    T0 = check_transform(T_world_fixture, "ideal fixture pose")
    return T0 @ fixture_delta(values)


def held_delta(values: Any) -> FloatArray:
    """``T_Δ = Trans(hx, hy, hz) Rx(hrx) Ry(hry) Rz(hrz)`` at points ``(N, 6)`` of a held
    box (TCP frame); ``(N, 4, 4)``."""
    v, single = _values(values, 6, "held transform")
    R = rot_axis_batch(0, v[:, 3]) @ rot_axis_batch(1, v[:, 4]) @ rot_axis_batch(2, v[:, 5])
    return _out(_homogeneous(R, v[:, :3]), single)


def held_pose(T_tcp_part: Mat4, values: Any) -> FloatArray:
    """``T_Δ T_tcp_part``: the held part's possible poses in the actual TCP frame."""
    T0 = check_transform(T_tcp_part, "ideal held pose")
    return held_delta(values) @ T0


def fixture_offsets_from_world(dO_world: Any, R_world_fixture: Mat3) -> FloatArray:
    """``[ΔXf ΔYf] `` from world displacements ``(N, 3)`` (or ``(3,)``) of the fixture:
    ``[ΔXf ΔYf 0 1]^t = R_f^{-1} ΔO_f`` (Sec. VI), the z part dropped (the fixture stands on
    the table, so its height is known)."""
    R = check_rotation(R_world_fixture, "R_world_fixture")
    d = np.asarray(dO_world, dtype=float)
    out = d @ R  # row-wise R^T d
    return out[..., :2]


def fixture_box_from_world(dx_world: Any, dy_world: Any, dtheta: Any, R_world_fixture: Mat3) -> Box:
    """The fixture box enclosing a world-frame box of the fixture's displacement
    (``dx_world``, ``dy_world``, each ``(lo, hi)`` or a half-width) and rotation ``dtheta``
    about the vertical, converted by ``R_f^{-1}``: each of ``dxf``, ``dyf`` is a linear form of
    the world displacement, whose range over the world box is exact per component (the
    rotated rectangle is enclosed by its axis-aligned box in the fixture frame).
    """
    R = check_rotation(R_world_fixture, "R_world_fixture")
    (ax, bx), (ay, by) = _interval("dx_world", dx_world), _interval("dy_world", dy_world)
    mid = np.array([(ax + bx) / 2.0, (ay + by) / 2.0])
    rad = np.array([(bx - ax) / 2.0, (by - ay) / 2.0])
    M = R[:2, :2].T  # fixture x, y rows of R^T acting on world (x, y)
    c, r = M @ mid, np.abs(M) @ rad
    return fixture_box(
        dxf=(c[0] - r[0], c[0] + r[0]),
        dyf=(c[1] - r[1], c[1] + r[1]),
        dthetaf=_interval("dtheta", dtheta),
    )
