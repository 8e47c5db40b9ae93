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
opening, the fixture boxes and the table (:func:`_check_no_penetration`).

Nothing is memoized here: each call is a full solve. The Sec. V algebra runs on plain float
triples (tuples of rows), which for single unit vectors is several times faster than numpy's
small-array calls; numpy is used where there are many numbers (the part's vertices).
"""

from __future__ import annotations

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
    PARALLEL_NORMALS_TOL,
    TRIG_DOUBLE_ROOT_TOL,
)
from iras.geometry.transforms import check_rotation, check_vector, translation
from iras.types import Mat3, Mat4, Vec3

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
    return ((a * j + b * m + c * p, a * k + b * n + c * q, a * l + b * o + c * r),
            (d * j + e * m + f * p, d * k + e * n + f * q, d * l + e * o + f * r),
            (g * j + h * m + i * p, g * k + h * n + i * q, g * l + h * o + i * r))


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
    return [_unit(tuple(check_vector(v, f"{what}[{i}]", nonzero=True).tolist()))
            for i, v in enumerate(vs)]  # type: ignore[arg-type]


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


def _rotation(x1, x2, e1, e2, root):
    """R = R2 · R1 for unit, checked normals given as float triples (rows of tuples)."""
    R1 = _align_first(x1, e1, root)
    R_hat = _to_z(e1, root)
    s = _mv(R_hat, _mv(R1, x2))
    t = _mv(R_hat, (-e2[0], -e2[1], -e2[2]))
    psi = math.atan2(t[1], t[0]) - math.atan2(s[1], s[0])
    R2 = _mm(_mm(_tr(R_hat), _rz(psi)), R_hat)
    return _mm(R2, R1)


def _check_pairs(x1, x2, e1, e2, part: str = "object", fixture: str = "fixture",
                 pairs=None) -> None:
    if math.sqrt(_dot(*(_cross(x1, x2),) * 2)) < PARALLEL_NORMALS_TOL:
        raise CoplanarFacePairs(part, fixture, _listed(pairs),
                                "the two object faces have parallel normals, so the rotation "
                                "about them is not determined (coplanar pairs)")
    if math.sqrt(_dot(*(_cross(e1, e2),) * 2)) < PARALLEL_NORMALS_TOL:
        raise CoplanarFacePairs(part, fixture, _listed(pairs),
                                "the two fixture faces have parallel normals, so the rotation "
                                "about them is not determined (coplanar pairs)")
    cx, ce = _dot(x1, x2), _dot(e1, e2)
    if abs(cx - ce) > FACE_ANGLE_TOL:
        raise ImpossibleFacePairs(
            part, fixture, _listed(pairs),
            f"the object faces meet at {math.degrees(math.acos(max(-1, min(1, cx)))):.3f} deg "
            f"but the fixture faces at {math.degrees(math.acos(max(-1, min(1, ce)))):.3f} deg, "
            "so both pairs cannot touch at once")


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


def solve_fixture_pose(part: PartModel, fixture: FixtureInstance,
                       pairs: Sequence[tuple[str, str]],
                       R_world_part0: Mat3 | None = None, method: str = "brent"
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

    Raises:
        InvalidValue: ``R_world_part0`` is not a rotation (NaN, wrong shape, not
            orthonormal); an unknown method.
        FixturePoseError: not two pairs; a pair on a moving face whose part face would not
            touch it; the part wider than the fixture opens; the part would penetrate the
            fixture or reach below the table. Subclasses :class:`CoplanarFacePairs` and
            :class:`ImpossibleFacePairs` for parallel or incompatible normals.
        UnknownFace: a face id the part or fixture does not have.
    """
    root = _root_finder(method)
    pairs = tuple((str(a), str(b)) for a, b in pairs)
    model = fixture.model
    if len(pairs) != 2:
        raise FixturePoseError(part.name, fixture.name, list(pairs),
                               f"exactly two contact face pairs are needed, got {len(pairs)}")
    pfaces = [part.face(a) for a, _ in pairs]
    ffaces = [model.face(b) for _, b in pairs]
    for pf in pfaces:
        if pf.kind != "plane":
            raise FixturePoseError(part.name, fixture.name, list(pairs),
                                   f"part face {pf.id!r} is not planar")
    R0 = _EYE3 if R_world_part0 is None else _orientation(R_world_part0, part, fixture)
    Tw = fixture.rows_world_fixture
    M = _mm(_tr((Tw[0][:3], Tw[1][:3], Tw[2][:3])), _rows(R0))  # R_fixture_part0
    x1, x2 = (_unit(_mv(M, pf.normal_xyz)) for pf in pfaces)
    e1, e2 = (_unit(ff.normal_xyz) for ff in ffaces)
    _check_pairs(x1, x2, e1, e2, part.name, fixture.name, pairs)
    R = _rotation(x1, x2, e1, e2, root)
    R_fp = _mm(R, M)  # part orientation in the fixture frame, fixed by the pairs
    t, width = _placement(part, fixture, pairs, pfaces, ffaces, R_fp)
    # FTm and PTm in the world: T_world_fixture · (R_fp, t), PTm off the fixed jaw
    R_w = (Tw[0][:3], Tw[1][:3], Tw[2][:3])
    R_wp = _mm(R_w, R_fp)
    t_w = tuple(a + b for a, b in zip(_mv(R_w, t), (Tw[0][3], Tw[1][3], Tw[2][3]), strict=True))
    off = _mv(R_w, model.clamping_axis_xyz)
    t_wp = tuple(a + FIXTURE_PLACEMENT_OFFSET * b for a, b in zip(t_w, off, strict=True))
    Ts = np.array((_rows4(R_fp, t), _rows4(R_wp, t_wp), _rows4(R_wp, t_w)))
    Ts.setflags(write=False)  # and so its views
    R_arr = np.array(R)
    R_arr.setflags(write=False)
    return FixturePose(part=part.name, fixture=fixture.name, pairs=pairs, R=R_arr,
                       T_fixture_part=Ts[0], T_world_placed=Ts[1], T_world_fixtured=Ts[2],
                       width=width, open_opening=model.max_opening)


def _orientation(R: object, part: PartModel, fixture: FixtureInstance) -> Mat3:
    try:
        return check_rotation(R, "R_world_part0")
    except InvalidValue as exc:  # name its owner (the message is built only on failure)
        raise InvalidValue(f"R_world_part0 (orientation of {part.name} before "
                           f"{fixture.name})", exc.value, exc.why) from None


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
    return ((r0 * bc[0] + r1 * ca[0] + r2 * ab[0]) / det,
            (r0 * bc[1] + r1 * ca[1] + r2 * ab[1]) / det,
            (r0 * bc[2] + r1 * ca[2] + r2 * ab[2]) / det)


def _placement(part: PartModel, fixture: FixtureInstance, pairs: tuple[tuple[str, str], ...],
               pfaces: list[Face], ffaces: list[FixtureFace], R_fp) -> tuple[tuple, float]:
    """The translation t (fixture frame, m) of the fixtured pose with orientation ``R_fp``
    (rows of floats) and the width Wo: each part face in its fixture face's plane, centred
    on the datum along the free direction; checked against the opening, the fixture boxes
    and the table."""
    model = fixture.model
    # the part's vertices turned into the fixture axes (t = 0), projected on x, y, z and the
    # clamping axis in one product (row d of R_fp projects on the fixture's axis d, and
    # aᵀ·R_fp on a): their extents give the bounding box and Wo
    a0, a1, a2 = model.clamping_axis_xyz
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_fp
    along = (a0 * r00 + a1 * r10 + a2 * r20, a0 * r01 + a1 * r11 + a2 * r21,
             a0 * r02 + a1 * r12 + a2 * r22)
    proj = np.array((*R_fp, along)) @ part.vertices_T
    lo, hi = proj.min(axis=1).tolist(), proj.max(axis=1).tolist()
    width = hi[3] - lo[3]
    if width > model.max_opening - FIXTURE_PLACEMENT_OFFSET + 1e-12:
        raise FixturePoseError(part.name, fixture.name, list(pairs),
                               f"the part is {width * 1000:.1f} mm wide between the jaws; the "
                               f"{fixture.name} opens to {model.max_opening * 1000:.1f} mm, "
                               f"less the {FIXTURE_PLACEMENT_OFFSET * 1000:.1f} mm set-down gap")
    # planes the part must lie in: a pair on the moving jaw is replaced by the fixed jaw,
    # onto which the moving jaw pushes the part
    rows, rhs = [], []
    for pf, ff in zip(pfaces, ffaces, strict=True):
        if ff.moves:
            jaw = model.fixed_jaw
            if jaw is None:
                raise FixturePoseError(part.name, fixture.name, list(pairs),
                                       "the fixture has no fixed jaw opposite its moving jaw")
            far = float(_project(R_fp, tuple(-v for v in ff.normal_xyz), part).max())
            face_level = -_dot(ff.normal_xyz, _mv(R_fp, pf.point.tolist()))
            if abs(face_level - far) > 1e-6:  # the part's face towards the jaw is not pf
                raise FixturePoseError(part.name, fixture.name, list(pairs),
                                       f"part face {pf.id!r} is not the part's outermost face "
                                       "towards the moving jaw, so the jaw cannot touch it")
            rows.append(jaw.normal_xyz)
            rhs.append(model.offsets[jaw.id]
                       - float(_project(R_fp, jaw.normal_xyz, part).min()))
        else:
            rows.append(ff.normal_xyz)
            rhs.append(model.offsets[ff.id] + pf.offset)
    free = _unit(_cross(rows[0], rows[1]))
    com = _mv(R_fp, part.center_mass_xyz)
    datum = model.datum_xyz
    rows.append(free)
    rhs.append(_dot(free, (datum[0] - com[0], datum[1] - com[1], datum[2] - com[2])))
    t = _solve3(rows, rhs)
    _check_no_penetration(part, fixture, R_fp, t, lo[:3], hi[:3], width, list(pairs))
    return t, width


def _project(R_fp, n, part: PartModel) -> np.ndarray:
    """``n · (R_fp v)`` for every vertex v of the part (fixture frame, t = 0)."""
    return np.array(_mv(_tr(R_fp), n)) @ part.vertices_T


def _check_no_penetration(part: PartModel, fixture: FixtureInstance, R_fp, t,
                          lo: list[float], hi: list[float], width: float, pairs) -> None:
    """Raise when the part at (``R_fp``, ``t``) in the fixture frame reaches into a fixture
    box (each shrunk by :data:`CONTACT_SHRINK`, the jaws at ``width``) or below the table;
    ``lo``, ``hi`` bound its turned vertices before the translation ``t``.

    The boxes are axis-aligned in the fixture frame, so a box that the part's bounding box
    does not overlap is separated from it along a fixture axis; only an overlapping box
    goes to the exact test (python-fcl, and the part's inside test on the box centre)."""
    x0, y0, z0 = lo[0] + t[0], lo[1] + t[1], lo[2] + t[2]
    x1, y1, z1 = hi[0] + t[0], hi[1] + t[1], hi[2] + t[2]
    boxes = []
    for lo_b, hi_b in fixture.model.box_bounds(width, CONTACT_SHRINK):
        if (x1 > lo_b[0] and x0 < hi_b[0] and y1 > lo_b[1] and y0 < hi_b[1]
                and z1 > lo_b[2] and z0 < hi_b[2]):
            size = np.subtract(hi_b, lo_b)
            boxes.append((size, translation(np.add(hi_b, lo_b) / 2.0)))
    if boxes and part_collider(part).collides_at(_transform(R_fp, t), boxes):
        raise FixturePoseError(part.name, fixture.name, pairs,
                               "in that orientation the part would penetrate the fixture")
    up = fixture.rows_world_fixture[2]  # world z of a fixture point p: up[:3]·p + up[3]
    if up[:3] == (0.0, 0.0, 1.0):  # fixture upright on the table
        z_min = z0 + up[3]
    else:
        z_min = float(_project(R_fp, up[:3], part).min()) + _dot(up[:3], t) + up[3]
    if z_min < -CONTACT_SHRINK:
        raise FixturePoseError(part.name, fixture.name, pairs,
                               "in that orientation the part would reach below the table")
