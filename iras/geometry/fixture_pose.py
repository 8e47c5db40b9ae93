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
is the part's extent along the clamping axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from iras.geometry.cell import FixtureInstance
from iras.geometry.collision import part_collider
from iras.geometry.errors import CoplanarFacePairs, FixturePoseError, ImpossibleFacePairs
from iras.geometry.parts import PartModel
from iras.geometry.tolerances import (
    BRENT_XTOL,
    CONTACT_SHRINK,
    FACE_ANGLE_TOL,
    FIXTURE_PLACEMENT_OFFSET,
    PARALLEL_NORMALS_TOL,
    TRIG_DOUBLE_ROOT_TOL,
)
from iras.geometry.transforms import make_transform
from iras.types import Mat3, Mat4, Vec3

TWO_PI = 2.0 * math.pi


class NoRoot(ArithmeticError):
    """a·cosθ + b·sinθ + c = 0 has no real root (|c| > hypot(a, b))."""


def _f(theta: float, a: float, b: float, c: float) -> float:
    return a * math.cos(theta) + b * math.sin(theta) + c


def _wrap(theta: float) -> float:
    t = math.fmod(theta, TWO_PI)
    return t + TWO_PI if t < 0 else t


def _degenerate(a: float, b: float, c: float) -> tuple[float, float] | None:
    """(r, phi) of F = r·cos(θ - φ) + c, or None when F ≡ c ≡ 0 (every θ is a root)."""
    r = math.hypot(a, b)
    if r <= TRIG_DOUBLE_ROOT_TOL:
        if abs(c) <= TRIG_DOUBLE_ROOT_TOL:
            return None
        raise NoRoot(a, b, c)
    if abs(c) > r + TRIG_DOUBLE_ROOT_TOL:
        raise NoRoot(a, b, c)
    return r, math.atan2(b, a)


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
    rp = _degenerate(a, b, c)
    if rp is None:
        return 0.0
    r, phi = rp
    if abs(c) >= r - TRIG_DOUBLE_ROOT_TOL:
        return trig_root_closed_form(a, b, c, branch)
    lo = phi + branch * math.pi
    return _wrap(_brent(lo, lo + math.pi, (a, b, c)))


_RTOL = 4.0 * float(np.finfo(float).eps)  # brentq's default relative tolerance
try:  # the C routine behind scipy.optimize.brentq, without its ~25 µs of argument checks
    from scipy.optimize._zeros import _brentq as _c_brentq
except ImportError:  # pragma: no cover - a scipy without the private name
    _c_brentq = None


def _brent(lo: float, hi: float, args: tuple[float, float, float]) -> float:
    """Root of :func:`_f` in the bracket [lo, hi] by Brent's method (scipy's brentq)."""
    if _c_brentq is not None:
        try:
            return float(_c_brentq(_f, lo, hi, BRENT_XTOL, _RTOL, 100, args, False, True))
        except (TypeError, ValueError):  # signature changed: fall back to the public call
            pass
    return float(brentq(_f, lo, hi, args=args, xtol=BRENT_XTOL))


def trig_root_closed_form(a: float, b: float, c: float, branch: int) -> float:
    """The same root as :func:`trig_root_brent`, from θ = φ ± acos(-c / r).

    Raises:
        NoRoot: |c| > r.
    """
    rp = _degenerate(a, b, c)
    if rp is None:
        return 0.0
    r, phi = rp
    delta = math.acos(max(-1.0, min(1.0, -c / r)))
    return _wrap(phi + delta if branch == 0 else phi - delta)


def solve_trig_brent(a: float, b: float, c: float) -> list[float]:
    """All roots in [0, 2π) of a·cosθ + b·sinθ + c = 0 by Brent's method, ascending (one
    for a double root).

    Raises:
        NoRoot: |c| > hypot(a, b).
    """
    roots = {round(trig_root_brent(a, b, c, k), 15) for k in (0, 1)}
    return sorted(roots)


def solve_trig_closed_form(a: float, b: float, c: float) -> list[float]:
    """All roots in [0, 2π) of a·cosθ + b·sinθ + c = 0 in closed form, ascending.

    Raises:
        NoRoot: |c| > hypot(a, b).
    """
    roots = {round(trig_root_closed_form(a, b, c, k), 15) for k in (0, 1)}
    return sorted(roots)


_ROOTS = {"brent": trig_root_brent, "closed": trig_root_closed_form}

# 3x3 rotations as tuples of row tuples of floats: Sec. V works on single unit vectors, where
# plain float arithmetic is several times faster than numpy's small-array calls.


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
    x, y, z = v
    (m0, m1, m2) = M
    return (m0[0] * x + m0[1] * y + m0[2] * z, m1[0] * x + m1[1] * y + m1[2] * z,
            m2[0] * x + m2[1] * y + m2[2] * z)


def _mm(A, B):
    (a0, a1, a2), (b0, b1, b2) = A, B
    return (
        (a0[0] * b0[0] + a0[1] * b1[0] + a0[2] * b2[0], a0[0] * b0[1] + a0[1] * b1[1]
         + a0[2] * b2[1], a0[0] * b0[2] + a0[1] * b1[2] + a0[2] * b2[2]),
        (a1[0] * b0[0] + a1[1] * b1[0] + a1[2] * b2[0], a1[0] * b0[1] + a1[1] * b1[1]
         + a1[2] * b2[1], a1[0] * b0[2] + a1[1] * b1[2] + a1[2] * b2[2]),
        (a2[0] * b0[0] + a2[1] * b1[0] + a2[2] * b2[0], a2[0] * b0[1] + a2[1] * b1[1]
         + a2[2] * b2[1], a2[0] * b0[2] + a2[1] * b1[2] + a2[2] * b2[2]),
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


def align_first_pair(xi1: Vec3, eta1: Vec3, method: str = "brent") -> Mat3:
    """R1 of Sec. V: a rotation with ``R1 ξ_1 = -η_1`` (unit vectors, fixture frame)."""
    xi = _unit(tuple(float(v) for v in xi1))
    eta = _unit(tuple(float(v) for v in eta1))
    return np.array(_align_first(xi, eta, _ROOTS[method]))


def fixture_rotation(xi: Sequence[Vec3], eta: Sequence[Vec3], method: str = "brent") -> Mat3:
    """The rotation R (fixture frame) with ``-η_i = R ξ_i`` for two contact pairs (Sec. V).

    Args:
        xi: the two object face normals ξ_1, ξ_2, expressed in the fixture frame.
        eta: the two fixture face normals η_1, η_2 (fixture frame).
        method: ``"brent"`` (the paper's method) or ``"closed"`` (closed-form roots).

    Raises:
        CoplanarFacePairs: ξ_1 ∥ ξ_2 or η_1 ∥ η_2 (the rotation about them is not fixed).
        ImpossibleFacePairs: the angle between ξ_1 and ξ_2 differs from that between η_1
            and η_2, so both pairs cannot touch at once.
    """
    x1, x2 = (_unit(_floats(v)) for v in xi)
    e1, e2 = (_unit(_floats(v)) for v in eta)
    _check_pairs(x1, x2, e1, e2)
    return np.array(_rotation(x1, x2, e1, e2, _ROOTS[method]))


def _floats(v) -> tuple[float, float, float]:
    if isinstance(v, np.ndarray):
        return tuple(v.tolist())
    return tuple(float(c) for c in v)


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
        raise CoplanarFacePairs(part, fixture, pairs,
                                "the two object faces have parallel normals, so the rotation "
                                "about them is not determined (coplanar pairs)")
    if math.sqrt(_dot(*(_cross(e1, e2),) * 2)) < PARALLEL_NORMALS_TOL:
        raise CoplanarFacePairs(part, fixture, pairs,
                                "the two fixture faces have parallel normals, so the rotation "
                                "about them is not determined (coplanar pairs)")
    cx, ce = _dot(x1, x2), _dot(e1, e2)
    if abs(cx - ce) > FACE_ANGLE_TOL:
        raise ImpossibleFacePairs(
            part, fixture, pairs,
            f"the object faces meet at {math.degrees(math.acos(max(-1, min(1, cx)))):.3f} deg "
            f"but the fixture faces at {math.degrees(math.acos(max(-1, min(1, ce)))):.3f} deg, "
            "so both pairs cannot touch at once")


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

    Args:
        part: the part.
        fixture: the fixture in the cell (its model and ``T_world_fixture``).
        pairs: two ``(part_face_id, fixture_face_id)`` pairs.
        R_world_part0: the part's current orientation R_0 (world); identity if None. The
            resulting pose does not depend on it (two pairs fix the orientation), only ``R``.
        method: root finder for Sec. V's angles, ``"brent"`` or ``"closed"``.

    Raises:
        FixturePoseError: not two pairs; a pair on a moving face whose part face would not
            touch it; the part wider than the fixture opens; the part would penetrate the
            fixture. Subclasses :class:`CoplanarFacePairs` and :class:`ImpossibleFacePairs`
            for parallel or incompatible normals.
        UnknownFace: a face id the part or fixture does not have.
    """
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
    R_f = fixture.T_world_fixture[:3, :3]
    R0 = np.eye(3) if R_world_part0 is None else np.asarray(R_world_part0, dtype=float)
    M = R_f.T @ R0
    x1, x2 = (_unit(_floats(M @ pf.normal)) for pf in pfaces)
    e1, e2 = (_unit(_floats(ff.normal)) for ff in ffaces)
    _check_pairs(x1, x2, e1, e2, part.name, fixture.name, list(pairs))
    R = np.array(_rotation(x1, x2, e1, e2, _ROOTS[method]))
    R_fp = R @ R_f.T @ R0  # part orientation in the fixture frame
    T_fp, width, T_placed, T_fixtured = _placement(part, fixture, pairs, R_fp)
    return FixturePose(part=part.name, fixture=fixture.name, pairs=pairs, R=R,
                       T_fixture_part=T_fp, T_world_placed=T_placed,
                       T_world_fixtured=T_fixtured, width=width,
                       open_opening=model.max_opening)


#: Memo of :func:`_placement_uncached` (its result or its error) by part, fixture and
#: pairs, valid while the orientation R_fp matches: R_fp is fixed by the two pairs whatever
#: R_0 was, so the planes, the width and the penetration checks are computed once per
#: contact configuration (a different R_fp, from a changed model, recomputes).
_PLACEMENTS: dict[tuple, tuple] = {}
_PLACEMENTS_MAX = 512


def _placement(part: PartModel, fixture: FixtureInstance, pairs: tuple[tuple[str, str], ...],
               R_fp: Mat3) -> tuple[Mat4, float, Mat4, Mat4]:
    """``(T_fixture_part, Wo, PTm, FTm)``, read-only, memoized (see :data:`_PLACEMENTS`)."""
    Tw = fixture.T_world_fixture
    key = (id(part), id(fixture.model), fixture.name, pairs, Tw.tobytes())
    hit = _PLACEMENTS.get(key)
    if (hit is None or hit[0] is not part or hit[1] is not fixture.model
            or float(np.abs(hit[2] - R_fp).max()) > 1e-9):
        try:
            T_fp, width = _placement_uncached(part, fixture, pairs, R_fp)
            T_placed_f = T_fp.copy()
            T_placed_f[:3, 3] += FIXTURE_PLACEMENT_OFFSET * fixture.model.clamping_axis
            result: tuple | FixturePoseError = (T_fp, width, Tw @ T_placed_f, Tw @ T_fp)
            for T in result[::2] + result[3:]:
                T.setflags(write=False)
        except FixturePoseError as exc:
            result = exc
        if len(_PLACEMENTS) >= _PLACEMENTS_MAX:
            _PLACEMENTS.clear()
        hit = _PLACEMENTS[key] = (part, fixture.model, R_fp.copy(), result)
    result = hit[3]
    if isinstance(result, FixturePoseError):
        raise type(result)(result.part, result.fixture, result.pairs, result.reason)
    return result


def _placement_uncached(part: PartModel, fixture: FixtureInstance,
                        pairs: tuple[tuple[str, str], ...], R_fp: Mat3) -> tuple[Mat4, float]:
    """The fixtured pose T_fixture_part with orientation ``R_fp`` and the width Wo: each
    part face in its fixture face's plane, centred on the datum along the free direction;
    checked against the opening, the fixture boxes and the table."""
    model = fixture.model
    pfaces = [part.face(a) for a, _ in pairs]
    ffaces = [model.face(b) for _, b in pairs]
    axis = model.clamping_axis
    verts = np.asarray(part.mesh.vertices) @ R_fp.T
    width = float(np.ptp(verts @ axis))
    fixed_jaws = [f for f in model.faces.values()
                  if not f.moves and float(f.normal @ axis) > 1 - 1e-9]
    # planes the part must lie in: a pair on the moving jaw is replaced by the fixed jaw,
    # onto which the moving jaw pushes the part
    rows, rhs = [], []
    for pf, ff in zip(pfaces, ffaces, strict=True):
        if ff.moves:
            if not fixed_jaws:
                raise FixturePoseError(part.name, fixture.name, list(pairs),
                                       "the fixture has no fixed jaw opposite its moving jaw")
            far = float((verts @ (-ff.normal)).max())  # the part's face towards the jaw
            face_level = float(-ff.normal @ (R_fp @ pf.point))
            if abs(face_level - far) > 1e-6:
                raise FixturePoseError(part.name, fixture.name, list(pairs),
                                       f"part face {pf.id!r} is not the part's outermost face "
                                       "towards the moving jaw, so the jaw cannot touch it")
            jaw = fixed_jaws[0]
            rows.append(jaw.normal)
            rhs.append(float(jaw.normal @ jaw.point) - float((verts @ jaw.normal).min()))
        else:
            rows.append(ff.normal)
            rhs.append(float(ff.normal @ ff.point) + pf.offset)
    free = np.cross(rows[0], rows[1])
    free /= np.linalg.norm(free)
    rows.append(free)
    rhs.append(float(free @ (model.datum - R_fp @ part.center_mass)))
    t = np.linalg.solve(np.array(rows), np.array(rhs))
    T_fp = make_transform(R_fp, t)
    if width > model.max_opening - FIXTURE_PLACEMENT_OFFSET + 1e-12:
        raise FixturePoseError(part.name, fixture.name, list(pairs),
                               f"the part is {width * 1000:.1f} mm wide between the jaws; the "
                               f"{fixture.name} opens to {model.max_opening * 1000:.1f} mm, "
                               f"less the {FIXTURE_PLACEMENT_OFFSET * 1000:.1f} mm set-down gap")
    _check_no_penetration(part, fixture, T_fp, width, list(pairs))
    return T_fp, width


def _check_no_penetration(part: PartModel, fixture: FixtureInstance, T_fp: Mat4, width: float,
                          pairs) -> None:
    collider = part_collider(part)
    boxes = [(np.maximum(s - 2 * CONTACT_SHRINK, 1e-6), T)
             for _, s, T in fixture.model.boxes_at(width)]
    if collider.collides_at(T_fp, boxes):
        raise FixturePoseError(part.name, fixture.name, pairs,
                               "in that orientation the part would penetrate the fixture")
    verts = np.asarray(part.mesh.vertices) @ T_fp[:3, :3].T + T_fp[:3, 3]
    if verts[:, 2].min() < -CONTACT_SHRINK:
        raise FixturePoseError(part.name, fixture.name, pairs,
                               "in that orientation the part would reach below the table")
