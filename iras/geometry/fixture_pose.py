"""Object pose in a fixture from contact face pairs (paper Sec. V, Fig. 7, 8).

Given two contact pairs (object face f_i^o touching fixture face f_i^f) with fixture normals
η_i and object normals ξ_i, both in the fixture frame, find the rotation R with
``-η_i = R ξ_i`` (eq. 1, 4) as the paper does, ``R = R2 · R1``:

- R1 aligns the first pair: ``R1 = rot(y, β) · R̂1``, where R̂1 turns ξ_1 about x (or z) so
  that its y component equals -η_1y, and rot(y, β) then matches the x and z components;
- R2 turns about η_1 so that ξ'_2 = R1 ξ_2 meets -η_2: ``R2 = R̂2⁻¹ · rot(z, ψ) · R̂2``
  (eq. 5), where R̂2 takes η_1 to the z axis and ψ is an inverse tangent.

Each elementary angle is a root of ``F(θ) = a cos θ + b sin θ + c`` (eq. 2), found by Brent's
method (``scipy.optimize.brentq``) on a bracketing interval: F = hypot(a, b) · cos(θ - φ) + c
is monotone between its extrema θ = φ and θ = φ + π, so each half-turn between them brackets
exactly one root. The closed form ``θ = φ ± acos(-c / hypot(a, b))`` is the independent check
(``method="closed"``) and handles the double root |c| = hypot(a, b), which has no sign change.

Step 1 of R1 (the paper: rotate about x or z) can fail when ξ_1 is far from both planes it
would sweep; then ξ_1 is first turned about z into the y-z plane (again a root of eq. 2),
after which the rotation about x always exists. This is recorded in ``docs/geometry.md``.

The translation then puts each object face in the plane of its fixture face and centres the
part's centre of mass on the fixture datum along the direction left free; the fixtured pose
(FTm, jaws closed) has the part on the fixed jaw, the placement pose (PTm, jaws open) the same
orientation :data:`FIXTURE_PLACEMENT_OFFSET` off it. The object width between the jaws (Wo)
is the part's extent along the clamping axis. The part at FTm is then checked against the
opening, the fixture boxes and the table (:func:`_check_no_penetration`). With
``check_contact`` (the planner's and executor's :func:`iras.geometry.grasp_sets.fixture_pose_for`
asks for it) each part face must also overlap its fixture face by
:data:`MIN_FIXTURE_CONTACT_AREA` (:func:`contact_areas`, :func:`check_contact_areas`): faces
that meet only along an edge cannot hold the part.

Nothing is memoized here: each call is a full solve. The Sec. V algebra runs on plain float
triples (tuples of rows), which for single unit vectors is several times faster than numpy's
small-array calls; numpy is used where there are many numbers (the part's vertices). What
does not depend on a solve's inputs is computed once per part and fixture instance
(:func:`_part_constants`, :func:`_fixture_constants`): the part's convex-hull vertices
(where a linear function's extremes over the part are), the fixture's rows, unit normals
and shrunk boxes.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from iras.errors import InvalidValue
from iras.geometry.cell import FixtureInstance
from iras.geometry.collision import part_collider
from iras.geometry.errors import CoplanarFacePairs, FixturePoseError, ImpossibleFacePairs
from iras.geometry.fixtures import FixtureFace
from iras.geometry.parts import Face, PartModel
from iras.geometry.tolerances import (
    BRENT_XTOL,
    CONTACT_SHRINK,
    FACE_ANGLE_TOL,
    FIXTURE_PLACEMENT_OFFSET,
    MIN_FIXTURE_CONTACT_AREA,
    PARALLEL_NORMALS_TOL,
    TRIG_DOUBLE_ROOT_TOL,
)
from iras.geometry.transforms import check_rotation, check_vector, translation
from iras.types import Mat3, Mat4, Vec3

TWO_PI = 2.0 * math.pi


class NoRoot(ArithmeticError):
    """a·cosθ + b·sinθ + c = 0 has no real root (|c| > hypot(a, b))."""


class InsufficientContact(FixturePoseError):
    """A contact pair's part face overlaps its fixture face by less than
    :data:`MIN_FIXTURE_CONTACT_AREA` at the solved pose (e.g. they meet only along an edge).

    Attributes:
        areas: ``{(part_face, fixture_face): area in m²}`` of the pairs refused.
        minimum: the area a pair needs (m²).
    """

    def __init__(self, part: str, fixture: str, pairs, areas: dict, minimum: float):
        self.areas, self.minimum = dict(areas), float(minimum)
        reason = "; ".join(
            f"contact pair {pf}-{ff}: the part face overlaps the fixture face by "
            f"{a * 1e6:.1f} mm^2, less than the {minimum * 1e6:.1f} mm^2 a contact needs"
            for (pf, ff), a in self.areas.items()
        )
        super().__init__(part, fixture, pairs, reason + " (MIN_FIXTURE_CONTACT_AREA)")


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

# 3x3 rotations as tuples of row tuples of floats (see the module docstring).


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


def _first_step(xi, eta, root):
    """R̂1: turn ξ about x (or z, or z then x) so that its y component is -η_y."""
    x, y, z = xi
    ty = -eta[1]
    if ty * ty <= y * y + z * z + 1e-12:  # about x: y' = y cosθ - z sinθ
        return _rx(root(y, -z, -ty, 0))
    if ty * ty <= x * x + y * y + 1e-12:  # about z: y' = x sinθ + y cosθ
        return _rz(root(y, x, -ty, 0))
    Rz = _rz(root(x, -y, 0.0, 0))  # about z so that x' = x cosγ - y sinγ = 0
    w = _mv(Rz, xi)
    return _mm(_rx(root(w[1], -w[2], -ty, 0)), Rz)


def _align_first(xi, eta, root):
    R_hat = _first_step(xi, eta, root)
    vx, _, vz = _mv(R_hat, xi)
    if math.hypot(vx, vz) <= TRIG_DOUBLE_ROOT_TOL:
        return R_hat  # ξ already along ±y and equal to -η
    # about y: x' = vx cosβ + vz sinβ = -η_x; z' = vz cosβ - vx sinβ = F'(β) must be -η_z,
    # so its sign picks the half-turn that holds the root
    branch = 0 if -eta[2] <= 0.0 else 1
    return _mm(_ry(root(vx, vz, eta[0], branch)), R_hat)


def _to_z(eta, root):
    """R̂2: a rotation taking the unit vector η to +z (about x, then about y)."""
    _, ey, ez = eta
    Rx = _rx(root(ey, -ez, 0.0, 0)) if math.hypot(ey, ez) > TRIG_DOUBLE_ROOT_TOL else _rx(0.0)
    wx, _, wz = _mv(Rx, eta)
    # x' = wx cosφ + wz sinφ = 0 with z' = F'(φ) > 0: the rising half-turn
    return _mm(_ry(root(wx, wz, 0.0, 1)), Rx)


def _root_finder(method: str):
    try:
        return _ROOTS[method]
    except (KeyError, TypeError):
        raise InvalidValue("root finder method", method, "must be 'brent' or 'closed'") from None


def _unit_normals(vs: object, what: str) -> list[tuple[float, float, float]]:
    """Two nonzero, finite 3-vectors as unit float triples, or :class:`InvalidValue`."""
    try:
        n = len(vs)  # type: ignore[arg-type]
    except TypeError:
        n = -1
    if n != 2:
        raise InvalidValue(what, vs, "two normals are needed")
    return [
        _unit(tuple(check_vector(v, f"{what}[{i}]", nonzero=True).tolist()))
        for i, v in enumerate(vs)
    ]  # type: ignore[arg-type]


def align_first_pair(xi1: Vec3, eta1: Vec3, method: str = "brent") -> Mat3:
    """R1 of Sec. V: a rotation with ``R1 ξ_1 = -η_1`` (nonzero vectors, fixture frame).

    Raises:
        InvalidValue: a vector that is not three finite numbers or is zero; an unknown method.
    """
    xi = _unit(tuple(check_vector(xi1, "object normal xi_1", nonzero=True).tolist()))
    eta = _unit(tuple(check_vector(eta1, "fixture normal eta_1", nonzero=True).tolist()))
    return np.array(_align_first(xi, eta, _root_finder(method)))


def fixture_rotation(xi: Sequence[Vec3], eta: Sequence[Vec3], method: str = "brent") -> Mat3:
    """The rotation R (fixture frame) with ``-η_i = R ξ_i`` for two contact pairs (Sec. V).

    Args:
        xi: the two object face normals ξ_1, ξ_2, expressed in the fixture frame.
        eta: the two fixture face normals η_1, η_2 (fixture frame).
        method: ``"brent"`` (the paper's method) or ``"closed"`` (closed-form roots).

    Raises:
        InvalidValue: not two normals of each, a normal that is not three finite numbers or
            is zero, or an unknown method.
        CoplanarFacePairs: ξ_1 ∥ ξ_2 or η_1 ∥ η_2 (the rotation about them is not fixed).
        ImpossibleFacePairs: the angle between ξ_1 and ξ_2 differs from that between η_1
            and η_2, so both pairs cannot touch at once.
    """
    root = _root_finder(method)
    x1, x2 = _unit_normals(xi, "object normals xi")
    e1, e2 = _unit_normals(eta, "fixture normals eta")
    _check_pairs(x1, x2, e1, e2)
    return np.array(_rotation(x1, x2, e1, e2, root))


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


def _rotation(x1, x2, e1, e2, root):
    """R = R2 · R1 for unit, checked normals given as float triples (rows of tuples).

    The algebra of :func:`_first_step`, :func:`_align_first` and :func:`_to_z` written out
    on plain floats in one function (the solver's inner loop; the regression test keeps the
    two forms equal): R̂1, then rot(y, β), then R̂2 and ψ of eq. 5.
    """
    if root is trig_root_brent:
        root = _root_fast
    cos, sin = math.cos, math.sin
    x, y, z = x1
    ty = -e1[1]
    # R̂1 (see _first_step) and v = R̂1 ξ_1
    if ty * ty <= y * y + z * z + 1e-12:  # about x
        th = root(y, -z, -ty, 0)
        c, s = cos(th), sin(th)
        H = ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))
    elif ty * ty <= x * x + y * y + 1e-12:  # about z
        th = root(y, x, -ty, 0)
        c, s = cos(th), sin(th)
        H = ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))
    else:  # about z into the y-z plane, then about x
        Rz = _rz(root(x, -y, 0.0, 0))
        w = _mv(Rz, x1)
        H = _mm(_rx(root(w[1], -w[2], -ty, 0)), Rz)
    (h00, h01, h02), _, (h20, h21, h22) = H
    vx, vz = h00 * x + h01 * y + h02 * z, h20 * x + h21 * y + h22 * z
    if math.hypot(vx, vz) <= TRIG_DOUBLE_ROOT_TOL:
        R1 = H
    else:  # about y (see _align_first)
        th = root(vx, vz, e1[0], 0 if -e1[2] <= 0.0 else 1)
        c, s = cos(th), sin(th)
        R1 = (
            (c * h00 + s * h20, c * h01 + s * h21, c * h02 + s * h22),
            H[1],
            (-s * h00 + c * h20, -s * h01 + c * h21, -s * h02 + c * h22),
        )
    # R̂2 (see _to_z): η_1 to +z, about x, then about y
    _, ey, ez = e1
    if math.hypot(ey, ez) > TRIG_DOUBLE_ROOT_TOL:
        th = root(ey, -ez, 0.0, 0)
        cx, sx = cos(th), sin(th)
    else:
        cx, sx = 1.0, 0.0
    wx, wz = e1[0], sx * ey + cx * ez
    th = root(wx, wz, 0.0, 1)
    cy, sy = cos(th), sin(th)
    # R̂2 = rot(y) · rot(x) written out
    Q = ((cy, sy * sx, sy * cx), (0.0, cx, -sx), (-sy, cy * sx, cy * cx))
    s_ = _mv(Q, _mv(R1, x2))
    t_ = _mv(Q, (-e2[0], -e2[1], -e2[2]))
    psi = math.atan2(t_[1], t_[0]) - math.atan2(s_[1], s_[0])
    return _mm(_mm(_mm(_tr(Q), _rz(psi)), Q), R1)


def _check_pairs(
    x1, x2, e1, e2, part: str = "object", fixture: str = "fixture", pairs=None
) -> None:
    a0, a1, a2 = x1
    b0, b1, b2 = x2
    c0, c1, c2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    if math.sqrt(c0 * c0 + c1 * c1 + c2 * c2) < PARALLEL_NORMALS_TOL:
        raise CoplanarFacePairs(
            part,
            fixture,
            _listed(pairs),
            "the two object faces have parallel normals, so the rotation "
            "about them is not determined (coplanar pairs)",
        )
    a0, a1, a2 = e1
    b0, b1, b2 = e2
    c0, c1, c2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    if math.sqrt(c0 * c0 + c1 * c1 + c2 * c2) < PARALLEL_NORMALS_TOL:
        raise CoplanarFacePairs(
            part,
            fixture,
            _listed(pairs),
            "the two fixture faces have parallel normals, so the rotation "
            "about them is not determined (coplanar pairs)",
        )
    cx, ce = _dot(x1, x2), _dot(e1, e2)
    if abs(cx - ce) > FACE_ANGLE_TOL:
        raise ImpossibleFacePairs(
            part,
            fixture,
            _listed(pairs),
            f"the object faces meet at {math.degrees(math.acos(max(-1, min(1, cx)))):.3f} deg "
            f"but the fixture faces at {math.degrees(math.acos(max(-1, min(1, ce)))):.3f} deg, "
            "so both pairs cannot touch at once",
        )


def _listed(pairs):
    return None if pairs is None else [tuple(p) for p in pairs]


@dataclass(frozen=True)
class FixturePose:
    """The pose of a part in a fixture for given contact pairs.

    Attributes:
        part: part name.
        fixture: fixture name (in the cell).
        pairs: ``((part_face, fixture_face), ...)`` as solved.
        R: the rotation of Sec. V (fixture frame) for the given ``R_world_part0``.
        T_fixture_part: part pose in the fixture frame, jaws closed (fixtured).
        T_world_placed: PTm, the placement pose (jaws open, part clear of the fixed jaw).
        T_world_fixtured: FTm, the fixtured pose (jaws closed on the part).
        width: Wo, the part's extent between the jaws (m).
        open_opening: jaw opening when the part is set down (the fixture's maximum), m.
        contact_areas: per pair, the area (m²) over which the part face overlaps its fixture
            face at FTm, when the solve checked it (``check_contact``), else ``None``.
    """

    part: str
    fixture: str
    pairs: tuple[tuple[str, str], ...]
    R: Mat3 = field(repr=False)
    T_fixture_part: Mat4 = field(repr=False)
    T_world_placed: Mat4 = field(repr=False)
    T_world_fixtured: Mat4 = field(repr=False)
    width: float = 0.0
    open_opening: float = 0.0
    contact_areas: tuple[float, ...] | None = None


def solve_fixture_pose(
    part: PartModel,
    fixture: FixtureInstance,
    pairs: Sequence[tuple[str, str]],
    R_world_part0: Mat3 | None = None,
    method: str = "brent",
    check_contact: bool = False,
) -> FixturePose:
    """Placement and fixtured poses of ``part`` in ``fixture`` for two contact face pairs.

    Nothing is memoized: every call solves R of Sec. V, the translation and the checks
    (callers that ask again for the same pairs cache the result, e.g.
    :func:`iras.geometry.grasp_sets.fixture_pose_for`).

    Args:
        part: the part.
        fixture: the fixture in the cell (its model and ``T_world_fixture``).
        pairs: two ``(part_face_id, fixture_face_id)`` pairs.
        R_world_part0: the part's current orientation R_0 (world); identity if None. The
            resulting pose does not depend on it (two pairs fix the orientation), only ``R``.
        method: root finder for Sec. V's angles, ``"brent"`` or ``"closed"``.
        check_contact: also require each part face to overlap its fixture face by
            :data:`MIN_FIXTURE_CONTACT_AREA` at FTm (:func:`check_contact_areas`; the result's
            ``contact_areas``). Off by default: the bare solve (timed by
            ``benchmarks/bench_geometry.py``, used by the simulator to find where the jaws
            push a part) does not measure areas.

    Raises:
        InvalidValue: ``R_world_part0`` is not a rotation (NaN, wrong shape, not
            orthonormal); an unknown method.
        FixturePoseError: not two pairs; a pair on a moving face whose part face would not
            touch it; the part wider than the fixture opens; the part would penetrate the
            fixture or reach below the table. Subclasses :class:`CoplanarFacePairs` and
            :class:`ImpossibleFacePairs` for parallel or incompatible normals,
            :class:`InsufficientContact` (with ``check_contact``) for a pair whose faces
            overlap too little.
        UnknownFace: a face id the part or fixture does not have.
    """
    root = _root_finder(method)
    if not (
        type(pairs) is tuple
        and len(pairs) == 2
        and type(pairs[0]) is tuple
        and type(pairs[1]) is tuple
        and len(pairs[0]) == 2
        and len(pairs[1]) == 2
        and type(pairs[0][0]) is str
        and type(pairs[0][1]) is str
        and type(pairs[1][0]) is str
        and type(pairs[1][1]) is str
    ):
        pairs = tuple((str(a), str(b)) for a, b in pairs)
    if len(pairs) != 2:
        raise FixturePoseError(
            part.name,
            fixture.name,
            list(pairs),
            f"exactly two contact face pairs are needed, got {len(pairs)}",
        )
    (a1, b1), (a2, b2) = pairs
    pc = _part_constants(part)
    fc = _fixture_constants(fixture)
    faces, ffs = pc.faces, fc.faces
    p1 = faces[a1] if a1 in faces else part.face(a1)
    p2 = faces[a2] if a2 in faces else part.face(a2)
    f1 = ffs[b1] if b1 in ffs else fixture.model.face(b1)
    f2 = ffs[b2] if b2 in ffs else fixture.model.face(b2)
    for pf in (p1, p2):
        if pf.kind != "plane":
            raise FixturePoseError(
                part.name, fixture.name, list(pairs), f"part face {pf.id!r} is not planar"
            )
    R0 = _rotation_rows(R_world_part0, part, fixture)
    M = R0 if fc.upright_identity else _mm(fc.RwT, R0)  # R_fixture_part0
    x1, x2 = _unit(_mv(M, p1.normal_xyz)), _unit(_mv(M, p2.normal_xyz))
    units = fc.unit_normals
    e1 = units[b1] if b1 in units else _unit(f1.normal_xyz)
    e2 = units[b2] if b2 in units else _unit(f2.normal_xyz)
    _check_pairs(x1, x2, e1, e2, part.name, fixture.name, pairs)
    R = _rotation(x1, x2, e1, e2, root)
    R_fp = _mm(R, M)  # part orientation in the fixture frame, fixed by the pairs
    t, width = _placement(part, fixture, pc, fc, pairs, (p1, p2), (f1, f2), R_fp)
    # FTm and PTm in the world: T_world_fixture · (R_fp, t), PTm off the fixed jaw
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_fp
    t0, t1, t2 = t
    if fc.upright_identity:
        R_wp, (tw0, tw1, tw2) = R_fp, t
    else:
        R_wp = _mm(fc.Rw_rows, R_fp)
        tw0, tw1, tw2 = _mv(fc.Rw_rows, t)
    p0, p1_, p2_ = fc.tw
    tw0, tw1, tw2 = tw0 + p0, tw1 + p1_, tw2 + p2_
    o0, o1, o2 = fc.off
    (w00, w01, w02), (w10, w11, w12), (w20, w21, w22) = R_wp
    (q00, q01, q02), (q10, q11, q12), (q20, q21, q22) = R
    flat = np.array(
        (
            r00,
            r01,
            r02,
            t0,
            r10,
            r11,
            r12,
            t1,
            r20,
            r21,
            r22,
            t2,
            0.0,
            0.0,
            0.0,
            1.0,
            w00,
            w01,
            w02,
            tw0 + FIXTURE_PLACEMENT_OFFSET * o0,
            w10,
            w11,
            w12,
            tw1 + FIXTURE_PLACEMENT_OFFSET * o1,
            w20,
            w21,
            w22,
            tw2 + FIXTURE_PLACEMENT_OFFSET * o2,
            0.0,
            0.0,
            0.0,
            1.0,
            w00,
            w01,
            w02,
            tw0,
            w10,
            w11,
            w12,
            tw1,
            w20,
            w21,
            w22,
            tw2,
            0.0,
            0.0,
            0.0,
            1.0,
            q00,
            q01,
            q02,
            q10,
            q11,
            q12,
            q20,
            q21,
            q22,
        )
    )
    flat.setflags(write=False)  # and so its views
    Ts = flat[:48].reshape(3, 4, 4)
    pose = FixturePose(
        part=part.name,
        fixture=fixture.name,
        pairs=pairs,
        R=flat[48:].reshape(3, 3),
        T_fixture_part=Ts[0],
        T_world_placed=Ts[1],
        T_world_fixtured=Ts[2],
        width=width,
        open_opening=fc.max_opening,
    )
    if check_contact:
        areas = check_contact_areas(part, fixture, pose)
        pose = dataclasses.replace(pose, contact_areas=areas)
    return pose


def fixture_face_rectangle(
    fixture: FixtureInstance, face_id: str, opening: float
) -> tuple[int, tuple[int, int], float, np.ndarray, np.ndarray]:
    """The rectangle of fixture face ``face_id`` (fixture frame, jaws at ``opening``): the
    axis ``k`` its normal runs along, the two other axes ``(i, j)``, the plane's coordinate
    along ``k`` and the rectangle's lower and upper corners on ``(i, j)`` (m). Fixture boxes
    are axis-aligned, so each face is the whole side of its box."""
    model = fixture.model
    f = model.face(face_id)
    box = next(b for b in model.boxes if b.id == f.box)
    k = int(np.argmax(np.abs(f.normal)))
    ij = tuple(a for a in range(3) if a != k)
    center = box.center + (opening * model.clamping_axis if box.moves else 0.0)
    half = box.size / 2.0
    plane = float(center[k] + np.sign(f.normal[k]) * half[k])
    idx = list(ij)
    return k, ij, plane, center[idx] - half[idx], center[idx] + half[idx]


def contact_areas(
    part: PartModel, fixture: FixtureInstance, pose: FixturePose
) -> tuple[float, ...]:
    """For each contact pair of ``pose``, the area (m²) over which the part face, at the
    fixtured pose (FTm, jaws closed at ``pose.width``), overlaps its fixture face.

    The part face's mesh triangles are carried into the fixture frame; those lying in the
    fixture face's plane (to :data:`CONTACT_SHRINK`) are clipped against the face's rectangle
    (:func:`clipped_triangle_areas`) and the clipped areas summed.
    """
    T = pose.T_fixture_part
    out = []
    for pf_id, ff_id in pose.pairs:
        pf = part.face(pf_id)
        k, ij, plane, lo, hi = fixture_face_rectangle(fixture, ff_id, pose.width)
        tris = part.mesh.triangles[pf.triangles] @ T[:3, :3].T + T[:3, 3]  # (K, 3, 3)
        on_plane = np.all(np.abs(tris[:, :, k] - plane) <= CONTACT_SHRINK, axis=1)
        flat = tris[on_plane][:, :, list(ij)]
        out.append(float(clipped_triangle_areas(flat, lo, hi).sum()))
    return tuple(out)


def check_contact_areas(
    part: PartModel,
    fixture: FixtureInstance,
    pose: FixturePose,
    minimum: float = MIN_FIXTURE_CONTACT_AREA,
) -> tuple[float, ...]:
    """:func:`contact_areas` of ``pose``, each at least ``minimum`` (m²).

    Raises:
        InsufficientContact: a pair overlaps less, naming each such pair and its area.
    """
    areas = contact_areas(part, fixture, pose)
    small = {p: a for p, a in zip(pose.pairs, areas, strict=True) if a < minimum}
    if small:
        raise InsufficientContact(part.name, fixture.name, list(pose.pairs), small, minimum)
    return areas


def clipped_triangle_areas(tris: np.ndarray, lo, hi) -> np.ndarray:
    """Area of each 2-D triangle ``(K, 3, 2)`` inside the axis-aligned rectangle
    [lo, hi] (Sutherland–Hodgman clipping against the rectangle's four sides, vectorized).

    Each side's clip keeps a vertex inside and the crossing point of every edge that crosses
    the side, as Sutherland–Hodgman does, but moves a vertex outside onto the side instead of
    dropping it: the polygon's stretches outside are then replaced by stretches along the side
    line, which enclose no area, so every polygon keeps a fixed vertex count (doubling per
    side) and the shoelace formula gives the clipped area."""
    P = np.asarray(tris, dtype=float).reshape(-1, 3, 2)
    if len(P) == 0:
        return np.zeros(0)
    for axis, bound, sign in ((0, lo[0], 1.0), (0, hi[0], -1.0), (1, lo[1], 1.0), (1, hi[1], -1.0)):
        Q = np.roll(P, -1, axis=1)  # each vertex's successor
        dp, dq = sign * (P[..., axis] - bound), sign * (Q[..., axis] - bound)
        kept = P.copy()
        kept[..., axis] = np.where(dp >= 0.0, P[..., axis], bound)
        crosses = (dp >= 0.0) != (dq >= 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(crosses, dp / (dp - dq), 0.0)
        cut = P + s[..., None] * (Q - P)
        cut[..., axis] = np.where(crosses, bound, kept[..., axis])
        cut = np.where(crosses[..., None], cut, kept)
        P = np.stack((kept, cut), axis=2).reshape(len(P), -1, 2)
    x, y = P[..., 0], P[..., 1]
    return 0.5 * np.abs((x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1))


@dataclass(frozen=True)
class _PartConstants:
    """What the solver needs of a part, computed once per part object (nothing here depends
    on a solve's inputs)."""

    faces: dict
    #: the convex hull's vertices as a (3, K) array: a linear function's extremes over the
    #: part are attained there, so the extents use these instead of every mesh vertex
    hull_cols: np.ndarray


@dataclass(frozen=True)
class _FixtureConstants:
    """What the solver needs of a fixture instance, computed once per instance."""

    faces: dict
    unit_normals: dict  # face id -> its normal as a unit float triple
    Rw_rows: tuple  # rotation of T_world_fixture, rows
    RwT: tuple  # its transpose
    tw: tuple  # translation of T_world_fixture
    upright_identity: bool  # T_world_fixture has the identity rotation
    off: tuple  # the clamping axis in the world
    up: tuple  # world z row of T_world_fixture (4 floats)
    axis: tuple  # clamping axis (fixture frame)
    max_opening: float
    static_boxes: tuple  # (lo, hi) shrunk by CONTACT_SHRINK, boxes that do not move
    moving_boxes: tuple  # the same at opening 0 for the moving boxes


_CONSTANTS: dict[int, tuple[object, object]] = {}  # id(model object) -> (object, constants)


def _constants(obj, build):
    hit = _CONSTANTS.get(id(obj))
    if hit is not None and hit[0] is obj:
        return hit[1]
    if len(_CONSTANTS) > 256:
        _CONSTANTS.clear()
    value = build(obj)
    _CONSTANTS[id(obj)] = (obj, value)  # the object is kept, so its id is not reused
    return value


def _build_part_constants(part: PartModel) -> _PartConstants:
    V = part.vertices_T
    try:
        from scipy.spatial import ConvexHull

        idx = np.sort(ConvexHull(V.T).vertices)
        hull = np.ascontiguousarray(V[:, idx])
    except (ValueError, RuntimeError):  # a flat mesh (QhullError): every vertex is exact too
        hull = V
    hull.setflags(write=False)
    return _PartConstants(faces=dict(part.faces), hull_cols=hull)


def _build_fixture_constants(fixture: FixtureInstance) -> _FixtureConstants:
    model = fixture.model
    Tw = fixture.rows_world_fixture
    Rw = (Tw[0][:3], Tw[1][:3], Tw[2][:3])
    static, moving = [], []
    for lo, hi, moves in _static_bounds(model):
        (moving if moves else static).append((lo, hi))
    return _FixtureConstants(
        faces=dict(model.faces),
        unit_normals={k: _unit(f.normal_xyz) for k, f in model.faces.items()},
        Rw_rows=Rw,
        RwT=_tr(Rw),
        tw=(Tw[0][3], Tw[1][3], Tw[2][3]),
        upright_identity=Rw == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
        off=_mv(Rw, model.clamping_axis_xyz),
        up=Tw[2],
        axis=model.clamping_axis_xyz,
        max_opening=model.max_opening,
        static_boxes=tuple(static),
        moving_boxes=tuple(moving),
    )


def _static_bounds(model):
    """(lo, hi, moves) of each box shrunk by CONTACT_SHRINK at opening 0, as
    :meth:`FixtureModel.box_bounds` computes them."""
    return [
        (tuple((b.center - h).tolist()), tuple((b.center + h).tolist()), b.moves)
        for b in model.boxes
        for h in [np.maximum(b.size / 2.0 - CONTACT_SHRINK, 5e-7)]
    ]


def _part_constants(part: PartModel) -> _PartConstants:
    return _constants(part, _build_part_constants)


def _fixture_constants(fixture: FixtureInstance) -> _FixtureConstants:
    return _constants(fixture, _build_fixture_constants)


def _rotation_rows(R: object, part: PartModel, fixture: FixtureInstance):
    """``R_world_part0`` as rows of floats (identity if None), checked as
    :func:`check_rotation` checks it (which names the problem when it fails)."""
    if R is None:
        return ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    if type(R) is np.ndarray and R.shape == (3, 3) and R.dtype == np.float64:
        rows = (a, b, c), (d, e, f), (g, h, i) = R.tolist()
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
        # NaN or infinity fails a comparison and goes to check_rotation, which raises
        if (
            abs(a * a + d * d + g * g - 1.0) <= _ROT_TOL
            and abs(b * b + e * e + h * h - 1.0) <= _ROT_TOL
            and abs(c * c + f * f + i * i - 1.0) <= _ROT_TOL
            and abs(a * b + d * e + g * h) <= _ROT_TOL
            and abs(a * c + d * f + g * i) <= _ROT_TOL
            and abs(b * c + e * f + h * i) <= _ROT_TOL
            and abs(det - 1.0) <= _ROT_TOL
        ):
            return rows
    return _rows(_orientation(R, part, fixture))


_ROT_TOL = 1e-6  # check_rotation's default tolerance


def _orientation(R: object, part: PartModel, fixture: FixtureInstance) -> Mat3:
    try:
        return check_rotation(R, "R_world_part0")
    except InvalidValue as exc:  # name its owner (the message is built only on failure)
        raise InvalidValue(
            f"R_world_part0 (orientation of {part.name} before {fixture.name})", exc.value, exc.why
        ) from None


def _rows4(R, t):
    (a, b, c), (d, e, f), (g, h, i) = R
    return ((a, b, c, t[0]), (d, e, f, t[1]), (g, h, i, t[2]), (0.0, 0.0, 0.0, 1.0))


def _transform(R, t) -> Mat4:
    return np.array(_rows4(R, t))


_EYE3 = np.eye(3)
_EYE3.setflags(write=False)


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


def _placement(
    part: PartModel,
    fixture: FixtureInstance,
    pc: _PartConstants,
    fc: _FixtureConstants,
    pairs: tuple[tuple[str, str], ...],
    pfaces: tuple[Face, Face],
    ffaces: tuple[FixtureFace, FixtureFace],
    R_fp,
) -> tuple[tuple, float]:
    """The translation t (fixture frame, m) of the fixtured pose with orientation ``R_fp``
    (rows of floats) and the width Wo: each part face in its fixture face's plane, centred
    on the datum along the free direction; checked against the opening, the fixture boxes
    and the table."""
    model = fixture.model
    # the part's (hull) vertices turned into the fixture axes (t = 0), projected on x, y, z
    # and the clamping axis and on minus those, in one product (row d of R_fp projects on
    # the fixture's axis d, and aᵀ·R_fp on a): the maxima give the bounding box and Wo
    a0, a1, a2 = fc.axis
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_fp
    l0, l1, l2 = (
        a0 * r00 + a1 * r10 + a2 * r20,
        a0 * r01 + a1 * r11 + a2 * r21,
        a0 * r02 + a1 * r12 + a2 * r22,
    )
    ext = (
        (
            np.array(
                (
                    (r00, r01, r02),
                    (r10, r11, r12),
                    (r20, r21, r22),
                    (l0, l1, l2),
                    (-r00, -r01, -r02),
                    (-r10, -r11, -r12),
                    (-r20, -r21, -r22),
                    (-l0, -l1, -l2),
                )
            )
            @ pc.hull_cols
        )
        .max(axis=1)
        .tolist()
    )
    hx, hy, hz, ha = ext[0], ext[1], ext[2], ext[3]
    lx, ly, lz, la = -ext[4], -ext[5], -ext[6], -ext[7]
    width = ha - la
    if width > fc.max_opening - FIXTURE_PLACEMENT_OFFSET + 1e-12:
        raise FixturePoseError(
            part.name,
            fixture.name,
            list(pairs),
            f"the part is {width * 1000:.1f} mm wide between the jaws; the "
            f"{fixture.name} opens to {model.max_opening * 1000:.1f} mm, "
            f"less the {FIXTURE_PLACEMENT_OFFSET * 1000:.1f} mm set-down gap",
        )
    # planes the part must lie in: a pair on the moving jaw is replaced by the fixed jaw,
    # onto which the moving jaw pushes the part
    rows, rhs = [], []
    offsets = model.offsets
    for pf, ff in zip(pfaces, ffaces, strict=True):
        if ff.moves:
            jaw = model.fixed_jaw
            if jaw is None:
                raise FixturePoseError(
                    part.name,
                    fixture.name,
                    list(pairs),
                    "the fixture has no fixed jaw opposite its moving jaw",
                )
            far = float(_project(R_fp, tuple(-v for v in ff.normal_xyz), pc).max())
            face_level = -_dot(ff.normal_xyz, _mv(R_fp, pf.point.tolist()))
            if abs(face_level - far) > 1e-6:  # the part's face towards the jaw is not pf
                raise FixturePoseError(
                    part.name,
                    fixture.name,
                    list(pairs),
                    f"part face {pf.id!r} is not the part's outermost face "
                    "towards the moving jaw, so the jaw cannot touch it",
                )
            rows.append(jaw.normal_xyz)
            rhs.append(offsets[jaw.id] - float(_project(R_fp, jaw.normal_xyz, pc).min()))
        else:
            rows.append(ff.normal_xyz)
            rhs.append(offsets[ff.id] + pf.offset)
    free = _unit(_cross(rows[0], rows[1]))
    c0, c1, c2 = part.center_mass_xyz
    d0, d1, d2 = model.datum_xyz
    rows.append(free)
    rhs.append(
        free[0] * (d0 - (r00 * c0 + r01 * c1 + r02 * c2))
        + free[1] * (d1 - (r10 * c0 + r11 * c1 + r12 * c2))
        + free[2] * (d2 - (r20 * c0 + r21 * c1 + r22 * c2))
    )
    t = _solve3(rows, rhs)
    _check_no_penetration(part, fixture, fc, R_fp, t, (lx, ly, lz), (hx, hy, hz), width, pairs)
    return t, width


def _project(R_fp, n, pc: _PartConstants) -> np.ndarray:
    """``n · (R_fp v)`` for every hull vertex v of the part (fixture frame, t = 0)."""
    return np.array(_mv(_tr(R_fp), n)) @ pc.hull_cols


def _check_no_penetration(
    part: PartModel,
    fixture: FixtureInstance,
    fc: _FixtureConstants,
    R_fp,
    t,
    lo,
    hi,
    width: float,
    pairs,
) -> None:
    """Raise when the part at (``R_fp``, ``t``) in the fixture frame reaches into a fixture
    box (each shrunk by :data:`CONTACT_SHRINK`, the jaws at ``width``) or below the table;
    ``lo``, ``hi`` bound its turned vertices before the translation ``t``.

    The boxes are axis-aligned in the fixture frame, so a box that the part's bounding box
    does not overlap is separated from it along a fixture axis; only an overlapping box
    goes to the exact test (python-fcl, and the part's inside test on the box centre)."""
    t0, t1, t2 = t
    x0, y0, z0 = lo[0] + t0, lo[1] + t1, lo[2] + t2
    x1, y1, z1 = hi[0] + t0, hi[1] + t1, hi[2] + t2
    boxes = None
    dx, dy, dz = width * fc.axis[0], width * fc.axis[1], width * fc.axis[2]
    for moves, group in ((False, fc.static_boxes), (True, fc.moving_boxes)):
        for lo_b, hi_b in group:
            if moves:
                lo_b = (lo_b[0] + dx, lo_b[1] + dy, lo_b[2] + dz)
                hi_b = (hi_b[0] + dx, hi_b[1] + dy, hi_b[2] + dz)
            if (
                x1 > lo_b[0]
                and x0 < hi_b[0]
                and y1 > lo_b[1]
                and y0 < hi_b[1]
                and z1 > lo_b[2]
                and z0 < hi_b[2]
            ):
                if boxes is None:
                    boxes = []
                boxes.append((np.subtract(hi_b, lo_b), translation(np.add(hi_b, lo_b) / 2.0)))
    if boxes and part_collider(part).collides_at(_transform(R_fp, t), boxes):
        raise FixturePoseError(
            part.name,
            fixture.name,
            list(pairs),
            "in that orientation the part would penetrate the fixture",
        )
    up = fc.up  # world z of a fixture point p: up[:3]·p + up[3]
    if up[0] == 0.0 and up[1] == 0.0 and up[2] == 1.0:  # fixture upright on the table
        z_min = z0 + up[3]
    else:
        z_min = float(_project(R_fp, up[:3], _part_constants(part)).min()) + _dot(up[:3], t) + up[3]
    if z_min < -CONTACT_SHRINK:
        raise FixturePoseError(
            part.name,
            fixture.name,
            list(pairs),
            "in that orientation the part would reach below the table",
        )
