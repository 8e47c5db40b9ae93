"""The roots of ``F(θ) = a cos θ + b sin θ + c`` (eq. 2 of Sec. V): each elementary angle of
the fixture pose solver (:mod:`iras.geometry.fixture_pose`) is one.

F = r · cos(θ - φ) + c (r = hypot(a, b), φ = atan2(b, a)) is monotone between its extrema
θ = φ and θ = φ + π, so each half-turn brackets exactly one root: Brent's method
(``scipy.optimize.brentq``, called through its C routine while its private signature is the
one known) finds it; the closed form ``θ = φ ± acos(-c / r)`` is the independent check and
takes the double root |c| = r, which has no sign change.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from iras.errors import InvalidValue
from iras.geometry.tolerances import BRENT_XTOL, TRIG_DOUBLE_ROOT_TOL

TWO_PI = 2.0 * math.pi


class NoRoot(ArithmeticError):
    """a·cosθ + b·sinθ + c = 0 has no real root (|c| > hypot(a, b))."""


def _f(theta: float, a: float, b: float, c: float) -> float:
    return a * math.cos(theta) + b * math.sin(theta) + c


def _wrap(theta: float) -> float:
    t = math.fmod(theta, TWO_PI)
    return t + TWO_PI if t < 0 else t


#: |c| ≥ r·_SNAP is a double root up to rounding: acos(-c/r) there would turn a one-ulp
#: error of r into an angle error of ~1e-8 (the square root of it), so θ is the extremum.
_SNAP = 1.0 - 8.0 * float(np.finfo(float).eps)


def _trig_root(a: float, b: float, c: float, branch: int, brent: bool) -> float:
    """The root of F(θ) = a·cosθ + b·sinθ + c = r·cos(θ - φ) + c on half-turn ``branch``
    (see :func:`trig_root_brent`), by Brent's method (``brent``) or in closed form."""
    r = math.hypot(a, b)
    if r <= TRIG_DOUBLE_ROOT_TOL:
        if abs(c) <= TRIG_DOUBLE_ROOT_TOL:
            return 0.0  # F ≡ 0: every θ is a root
        raise NoRoot(a, b, c)
    if abs(c) > r + TRIG_DOUBLE_ROOT_TOL:
        raise NoRoot(a, b, c)
    phi = math.atan2(b, a)
    if abs(c) >= r * _SNAP:  # a double root up to rounding: θ at the extremum exactly
        return _wrap(phi if c < 0.0 else phi + math.pi)
    if brent and abs(c) < r - TRIG_DOUBLE_ROOT_TOL:
        lo = phi + branch * math.pi
        return _wrap(_brent(lo, lo + math.pi, (a, b, c)))
    delta = math.acos(max(-1.0, min(1.0, -c / r)))
    return _wrap(phi + delta if branch == 0 else phi - delta)


def trig_root_brent(a: float, b: float, c: float, branch: int) -> float:
    """One root in [0, 2π) of F(θ) = a·cosθ + b·sinθ + c = 0 by Brent's method.

    F = r·cos(θ - φ) + c (r = hypot(a, b), φ = atan2(b, a)) falls on [φ, φ + π] and rises
    on [φ + π, φ + 2π]; each half-turn brackets exactly one root. ``branch`` 0 takes the root
    where F falls (F'(θ) = b·cosθ - a·sinθ ≤ 0), 1 the root where it rises. A double root
    (|c| = r within :data:`TRIG_DOUBLE_ROOT_TOL`) has no sign change and is taken from the
    closed form; F ≡ 0 gives 0.

    Raises:
        NoRoot: |c| > r.
    """
    return _trig_root(a, b, c, branch, True)


def trig_root_closed_form(a: float, b: float, c: float, branch: int) -> float:
    """The same root as :func:`trig_root_brent`, from θ = φ ± acos(-c / r).

    Raises:
        NoRoot: |c| > r.
    """
    return _trig_root(a, b, c, branch, False)


_RTOL = 4.0 * float(np.finfo(float).eps)  # brentq's default relative tolerance
try:  # the C routine behind scipy.optimize.brentq, without its ~25 µs of argument checks
    from scipy.optimize._zeros import _brentq as _c_brentq
except ImportError:  # pragma: no cover - a scipy without the private name
    _c_brentq = None


def _brent(lo: float, hi: float, args: tuple[float, float, float]) -> float:
    """Root of :func:`_f` in the bracket [lo, hi] by Brent's method (scipy's brentq).

    Calls scipy's C routine directly while its private signature is the one known; the
    first call it refuses with a TypeError (another scipy) switches to the public
    :func:`scipy.optimize.brentq` for good.
    """
    global _c_brentq
    if _c_brentq is not None:
        try:
            return float(_c_brentq(_f, lo, hi, BRENT_XTOL, _RTOL, 100, args, False, True))
        except TypeError:
            _c_brentq = None
    return float(brentq(_f, lo, hi, args=args, xtol=BRENT_XTOL))


def _all_roots(root, a: float, b: float, c: float) -> list[float]:
    return sorted({round(root(a, b, c, k), 15) for k in (0, 1)})


def solve_trig_brent(a: float, b: float, c: float) -> list[float]:
    """All roots in [0, 2π) of a·cosθ + b·sinθ + c = 0 by Brent's method, ascending (one
    for a double root).

    Raises:
        NoRoot: |c| > hypot(a, b).
    """
    return _all_roots(trig_root_brent, a, b, c)


def solve_trig_closed_form(a: float, b: float, c: float) -> list[float]:
    """All roots in [0, 2π) of a·cosθ + b·sinθ + c = 0 in closed form, ascending.

    Raises:
        NoRoot: |c| > hypot(a, b).
    """
    return _all_roots(trig_root_closed_form, a, b, c)


_ROOTS = {"brent": trig_root_brent, "closed": trig_root_closed_form}


def _root_finder(method: str):
    try:
        return _ROOTS[method]
    except (KeyError, TypeError):
        raise InvalidValue("root finder method", method, "must be 'brent' or 'closed'") from None


def _root_fast(a: float, b: float, c: float, branch: int) -> float:
    """:func:`trig_root_brent` with its common case (two simple roots) in one call: the same
    half-turn bracket, the same Brent routine and tolerances, so the same root."""
    r = math.hypot(a, b)
    ac = abs(c)
    if r <= TRIG_DOUBLE_ROOT_TOL or ac >= r - TRIG_DOUBLE_ROOT_TOL:
        return _trig_root(a, b, c, branch, True)  # F ≡ 0, a double root or none
    lo = math.atan2(b, a) + branch * math.pi
    cb = _c_brentq
    if cb is not None:
        try:
            t = cb(_f, lo, lo + math.pi, BRENT_XTOL, _RTOL, 100, (a, b, c), False, True)
        except TypeError:
            t = _brent(lo, lo + math.pi, (a, b, c))
    else:
        t = _brent(lo, lo + math.pi, (a, b, c))
    t = math.fmod(t, TWO_PI)
    return t + TWO_PI if t < 0 else t
