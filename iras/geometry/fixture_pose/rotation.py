"""The rotation of Sec. V (:mod:`iras.geometry.fixture_pose`): ``R = R2 · R1`` with
``-η_i = R ξ_i`` for two contact pairs, and the checks that the pairs fix it (normals not
parallel, the same angle between the object faces as between the fixture faces).

R1 aligns the first pair: ``R1 = rot(y, β) · R̂1``, where R̂1 turns ξ_1 about x (or z, or z
into the y-z plane then x) so that its y component equals -η_1y; R2 turns about η_1 so that
R1 ξ_2 meets -η_2: ``R2 = R̂2⁻¹ · rot(z, ψ) · R̂2`` (eq. 5). Every angle is a root of eq. 2
(:mod:`~iras.geometry.fixture_pose.trig`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.errors import CoplanarFacePairs, ImpossibleFacePairs
from iras.geometry.fixture_pose.rows import _dot, _mm, _mv, _rx, _ry, _rz, _tr, _unit
from iras.geometry.fixture_pose.trig import _root_fast, _root_finder, trig_root_brent
from iras.geometry.tolerances import FACE_ANGLE_TOL, PARALLEL_NORMALS_TOL, TRIG_DOUBLE_ROOT_TOL
from iras.geometry.transforms import check_vector
from iras.types import Mat3, Vec3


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


def _unit_normals(vs: Any, what: str) -> list[tuple[float, float, float]]:
    """Two nonzero, finite 3-vectors as unit float triples, or :class:`InvalidValue`."""
    try:
        n = len(vs)
    except TypeError:
        n = -1
    if n != 2:
        raise InvalidValue(what, vs, "two normals are needed")
    out: list[tuple[float, float, float]] = []
    for i, v in enumerate(vs):
        x, y, z = (float(c) for c in check_vector(v, f"{what}[{i}]", nonzero=True))
        out.append(_unit((x, y, z)))
    return out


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


def _cross_norm(u, v) -> float:
    """|u x v| of two 3-vectors (plain floats)."""
    a0, a1, a2 = u
    b0, b1, b2 = v
    c0, c1, c2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    return math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)


def _check_pairs(
    x1, x2, e1, e2, part: str = "object", fixture: str = "fixture", pairs=None
) -> None:
    for which, u, v in (("object", x1, x2), ("fixture", e1, e2)):
        if _cross_norm(u, v) < PARALLEL_NORMALS_TOL:
            raise CoplanarFacePairs(
                part,
                fixture,
                _listed(pairs),
                f"the two {which} faces have parallel normals, so the rotation "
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
