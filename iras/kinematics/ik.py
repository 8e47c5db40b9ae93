"""Closed-form inverse kinematics of the PUMA 762 (Paul & Zhang's decomposition).

The arm has a spherical wrist (joints 4-6 axes meet at the wrist centre, the origin of
``link6``), so the position of ``link6`` fixes joints 1-3 and its rotation fixes joints 4-6.

Joints 1-3 (wrist centre ``p`` in the base frame, shoulder offset d3, upper arm a2,
forearm a3/d4). From the DH table the wrist centre is::

    px = c1 X + s1 d3,   py = s1 X - c1 d3,   pz = Y
    X = a2 c2 + a3 c23 - d4 s23,   Y = a2 s2 + a3 s23 + d4 c23

so ``X = +-sqrt(px^2 + py^2 - d3^2)`` (arm branch), ``(c1, s1)`` follows from a 2x2 linear
system, and ``(X, Y)`` is a planar two-link problem with links a2 and L3 = hypot(a3, d4)
offset by gamma = atan2(d4, a3): ``cos(q3 + gamma) = (X^2 + Y^2 - a2^2 - L3^2) / (2 a2 L3)``
(elbow branch, the sign of the sine), then
``q2 = atan2(Y, X) - atan2(L3 sin(q3 + gamma), a2 + L3 cos(q3 + gamma))``.

Joints 4-6: with ``M = R_03^T R_06`` the wrist is ``M = Rz(q4) Ry(-q5) Rz(q6)``, a ZYZ Euler
triple: ``q4 = atan2(M12, M02)``, ``q5 = -atan2(hypot(M02, M12), M22)``, and q6 from the
first column of ``(Rz(q4) Ry(-q5))^T M``, which stays exact when the wrist is nearly
singular. The flipped wrist is ``(q4 + pi, -q5, q6 + pi)``.

Solutions are indexed ``k = 4 * arm + 2 * elbow + wrist`` (:data:`CONFIGS`):

* arm ``right`` (0) / ``left`` (1): X > 0 / X < 0, i.e. the wrist centre in front of / behind
  the plane through joint 1's axis perpendicular to the upper arm's plane of motion;
* elbow ``up`` (0) / ``down`` (1): the elbow above / below the shoulder-wrist line;
* wrist ``noflip`` (0) / ``flip`` (1): q5 >= 0 / q5 < 0.

Each angle is then replaced by the equivalent angle (mod 2 pi) nearest a reference
configuration that is inside the joint limits; a solution with a joint that has no such
equivalent, or a pose out of reach, is marked invalid (its angles are zeros, never NaN).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from iras.errors import InvalidValue
from iras.kinematics.model import DH_A, DH_D, JOINT_LOWER, JOINT_UPPER
from iras.kinematics.tolerances import IK_REACH_EPS, JOINT_LIMIT_EPS, WRIST_SINGULAR_EPS
from iras.types import FloatArray, Mat4, Mat4Batch, Vec6

TWO_PI = 2.0 * np.pi

#: (arm, elbow, wrist) of solution k.
CONFIGS: tuple[tuple[str, str, str], ...] = tuple(
    (arm, elbow, wrist)
    for arm in ("right", "left")
    for elbow in ("up", "down")
    for wrist in ("noflip", "flip")
)
#: ``"right-up-noflip"`` ... , the name of solution k.
CONFIG_NAMES: tuple[str, ...] = tuple("-".join(c) for c in CONFIGS)


@dataclass(frozen=True)
class ArmGeometry:
    """The lengths the closed form needs (m) and the joint limits (rad).

    Defaults are the PUMA 762 of :mod:`iras.kinematics.model`; another PUMA-type arm (the 560,
    with a3 != 0) is described by other values.
    """

    a2: float = float(DH_A[1])
    a3: float = float(DH_A[2])
    d3: float = float(DH_D[2])
    d4: float = float(DH_D[3])
    lower: tuple[float, ...] = tuple(JOINT_LOWER)
    upper: tuple[float, ...] = tuple(JOINT_UPPER)


PUMA762 = ArmGeometry()


@dataclass(frozen=True)
class IKSolutions:
    """All closed-form solutions of a batch of poses.

    Attributes:
        q: joint angles (K, 8, 6), rad; zeros where not ``valid`` (a transposed view of a
            joint-major array: copy it with ``np.ascontiguousarray`` if layout matters).
        valid: (K, 8) the solution reaches the pose and is within the joint limits.
        reached: (K, 8) the pose is within reach for this arm/elbow branch (limits ignored).
    """

    q: FloatArray
    valid: FloatArray
    reached: FloatArray

    def __len__(self) -> int:
        return len(self.q)


def _into_range(x: FloatArray, lo: float, hi: float) -> tuple[FloatArray, FloatArray]:
    """Map angles into [lo, lo + 2 pi) and flag those that land within [lo, hi].

    For a joint whose range spans less than 2 pi at most one equivalent angle is in range,
    so no reference is needed.
    """
    y = x - TWO_PI * np.floor((x - (lo - JOINT_LIMIT_EPS)) / TWO_PI)
    ok = y <= hi + JOINT_LIMIT_EPS
    return np.clip(y, lo, hi), ok


def _nearest_in_range(
    x: FloatArray, ref: FloatArray | float, lo: float, hi: float
) -> tuple[FloatArray, FloatArray]:
    """Return the angle equivalent to x nearest ref that lies within [lo, hi], and ok flags.

    Used for joints whose range exceeds 2 pi (joints 4 and 6, +-266 deg), where two
    equivalents may be in range.
    """
    y = x - TWO_PI * np.rint((x - ref) / TWO_PI)
    y = np.where(y > hi + JOINT_LIMIT_EPS, y - TWO_PI, y)
    y = np.where(y < lo - JOINT_LIMIT_EPS, y + TWO_PI, y)
    ok = (y >= lo - JOINT_LIMIT_EPS) & (y <= hi + JOINT_LIMIT_EPS)
    return np.clip(y, lo, hi), ok


def _nearest(x: FloatArray, ref: float) -> FloatArray:
    """The angle equivalent to x (mod 2 pi) nearest ``ref``."""
    return x - TWO_PI * np.rint((x - ref) / TWO_PI)


def _into_limits(y: FloatArray, lo: float, hi: float, ref: float) -> tuple[FloatArray, FloatArray]:
    """Angles within half a turn of ``ref`` moved by a turn into [lo, hi] where needed, and
    ok flags (the tail of :func:`_nearest_in_range`); nothing to do when a whole turn about
    the reference fits in the limits."""
    e = JOINT_LIMIT_EPS
    if lo - e <= ref - np.pi and ref + np.pi <= hi + e:
        return y, np.ones(y.shape, dtype=bool)
    if hi - lo < _TURN_MINUS:
        return _into_range(y, lo, hi)
    y = np.where(y > hi + e, y - TWO_PI, y)
    y = np.where(y < lo - e, y + TWO_PI, y)
    ok = (y >= lo - e) & (y <= hi + e)
    return np.clip(y, lo, hi), ok


def _wrap_joint(
    x: FloatArray, j: int, ref: FloatArray | float, lower: FloatArray, upper: FloatArray
) -> tuple[FloatArray, FloatArray]:
    lo, hi = float(lower[j]), float(upper[j])
    if hi - lo < _TURN_MINUS:
        return _into_range(x, lo, hi)
    return _nearest_in_range(x, ref, lo, hi)


def _ref_rows(ref: FloatArray, j: int, K: int, n: int) -> FloatArray | float:
    """Reference angle of joint j laid out (n, K) like the branch arrays (or a scalar)."""
    if ref.ndim == 1:
        return float(ref[j])
    if ref.ndim == 2:
        return ref[:, j][None, :]
    # (K, 8, 6): branch k of an (n, K) array covers solutions k * 8 / n ... ; take the first.
    step = 8 // n
    return ref[:, ::step, j].T


def solve_batch(
    T_base_link6: Mat4Batch,
    q_ref: FloatArray | None = None,
    arm: ArmGeometry = PUMA762,
) -> IKSolutions:
    """Solve the closed-form IK for a batch of ``link6`` poses in the base frame.

    Args:
        T_base_link6: target poses (K, 4, 4) or (4, 4): rotation and wrist-centre position.
        q_ref: reference configuration(s) (6,), (K, 6) or (K, 8, 6): joints 4 and 6, whose
            range exceeds a turn, take the equivalent angle nearest the reference (zeros
            when omitted); the other joints have at most one equivalent within limits.
        arm: lengths and limits.

    Returns:
        :class:`IKSolutions` with K rows (1 for a single (4, 4) pose).

    Raises:
        InvalidValue: a pose contains NaN or infinity.
    """
    T = np.asarray(T_base_link6, dtype=float)
    if T.ndim == 2:
        T = T[None]
    if not np.all(np.isfinite(T)):
        raise InvalidValue("IK target pose", "non-finite entries", "poses must be finite")
    K = len(T)
    ref = np.zeros(6) if q_ref is None else np.asarray(q_ref, dtype=float)
    lower = np.asarray(arm.lower)
    upper = np.asarray(arm.upper)
    a2, a3, d3, d4 = arm.a2, arm.a3, arm.d3, arm.d4
    L3 = math.hypot(a3, d4)
    gamma = math.atan2(d4, a3)
    # All branch arrays are laid out (branches, K), contiguous per branch.
    E = T[:, :3, :].reshape(K, 12).T.copy()
    R00, R01, R02, px, R10, R11, R12, py, R20, R21, R22, pz = E
    del R01, R11, R21

    r2 = px * px + py * py
    x2 = r2 - d3 * d3
    arm_ok = x2 >= -IK_REACH_EPS * max(d3 * d3, 1.0)
    Xa = np.sqrt(np.maximum(x2, 0.0))
    X = np.stack([Xa, -Xa])  # (2, K): right arm X > 0, left arm X < 0
    inv_r2 = 1.0 / np.where(r2 > 0.0, r2, 1.0)
    c1 = (X * px - d3 * py) * inv_r2
    s1 = (d3 * px + X * py) * inv_r2
    q1, ok1 = _wrap_joint(np.arctan2(s1, c1), 0, _ref_rows(ref, 0, K, 2), lower, upper)

    D = (x2 + pz * pz - a2 * a2 - L3 * L3) / (2.0 * a2 * L3)
    elbow_ok = np.abs(D) <= 1.0 + IK_REACH_EPS
    Dc = np.clip(D, -1.0, 1.0)
    S = np.sqrt((1.0 - Dc) * (1.0 + Dc))
    # elbow up: sign(X) * sin(q3 + gamma) < 0. Rows: right-up, right-down, left-up, left-down.
    # atan2 is odd in its first argument (signed zeros included): the elbow branches share
    # the arctangents of +S.
    sign4 = np.array([-1.0, 1.0, 1.0, -1.0])[:, None]
    t3 = np.arctan2(S, Dc)
    t2 = np.arctan2(L3 * S, a2 + L3 * Dc)
    # atan2(pz, -Xa) = atan2(pz, Xa) -+ pi: the left arm's angle from the right arm's (the
    # branch of pi is immaterial: joint 2 is wrapped into its limits, which span < a turn)
    atR = np.arctan2(pz, Xa)
    atL = np.where(atR >= 0.0, np.pi - atR, -np.pi - atR)
    q3r = sign4 * t3 - gamma
    q2r = np.stack([atR, atR, atL, atL]) - sign4 * t2
    q23 = q2r + q3r
    c23, s23 = np.cos(q23), np.sin(q23)
    q2, ok2 = _wrap_joint(q2r, 1, _ref_rows(ref, 1, K, 4), lower, upper)
    q3, ok3 = _wrap_joint(q3r, 2, _ref_rows(ref, 2, K, 4), lower, upper)
    c1_4, s1_4 = c1[[0, 0, 1, 1]], s1[[0, 0, 1, 1]]

    # M = R_03^T R: rows M0 = c23 A0 + s23 R2, M1 = A1, M2 = -s23 A0 + c23 R2 with
    # A0 = c1 R0 + s1 R1 and A1 = -s1 R0 + c1 R1 (R_i: rows of the target rotation).
    A00 = c1_4 * R00 + s1_4 * R10
    A02 = c1_4 * R02 + s1_4 * R12
    M02 = c23 * A02 + s23 * R22
    M12 = c1_4 * R12 - s1_4 * R02
    M22 = c23 * R22 - s23 * A02
    M00 = c23 * A00 + s23 * R20
    M10 = c1_4 * R10 - s1_4 * R00
    M20 = c23 * R20 - s23 * A00

    sb = np.hypot(M02, M12)
    b = np.arctan2(sb, M22)  # q5 of the noflip branch; the flip branch has q5 = -b
    singular = sb < WRIST_SINGULAR_EPS
    any_singular = bool(np.any(singular))
    if any_singular:
        ref4 = np.broadcast_to(_ref_rows(ref, 3, K, 4), sb.shape)
        q4f = np.where(singular, ref4, np.arctan2(M12, M02))
        c4, s4 = np.cos(q4f), np.sin(q4f)
    else:
        q4f = np.arctan2(M12, M02)
        inv_sb = 1.0 / sb
        c4, s4 = M02 * inv_sb, M12 * inv_sb
    u = c4 * M00 + s4 * M10
    v = c4 * M10 - s4 * M00
    # (M22, sb) is a unit vector up to rounding: atan2 needs no normalization
    q6f = np.arctan2(v, M22 * u - sb * M20)
    # noflip (q5 = b >= 0) is (q4 + pi, b, q6 + pi); at an exactly singular wrist both
    # branches keep the reference q4.
    q4_8 = np.empty((8, K))
    q5_8 = np.empty((8, K))
    q6_8 = np.empty((8, K))
    lo4, hi4 = float(lower[4]), float(upper[4])
    if lo4 == -hi4 and hi4 - lo4 < _TURN_MINUS:
        # joint 5 symmetric: |q5| = b in both wrist branches
        ok5_4 = b <= hi4 + JOINT_LIMIT_EPS
        b5 = np.minimum(b, hi4)
        q5_8[0::2], q5_8[1::2] = b5, -b5
        ok5 = np.repeat(ok5_4, 2, axis=0)
    else:
        q5_8[0::2], q5_8[1::2] = b, -b
        q5_8, ok5 = _wrap_joint(q5_8, 4, _ref_rows(ref, 4, K, 8), lower, upper)
    if ref.ndim == 1:
        # one reference for both wrist branches: the flip branch's equivalents nearest the
        # reference, the noflip branch's half a turn from them (towards the reference)
        q4_8[1::2], q6_8[1::2] = _nearest(q4f, float(ref[3])), _nearest(q6f, float(ref[5]))
        for Y, r in ((q4_8, float(ref[3])), (q6_8, float(ref[5]))):
            f = Y[1::2]
            Y[0::2] = np.where(f < r, f + np.pi, f - np.pi)
        if any_singular:
            s8 = np.repeat(singular, 2, axis=0)
            s8[1::2] = False
            q4_8[s8] = q4_8[1::2][singular]
            q6_8[s8] = q6_8[1::2][singular]
        q4, ok4 = _into_limits(q4_8, float(lower[3]), float(upper[3]), float(ref[3]))
        q6, ok6 = _into_limits(q6_8, float(lower[5]), float(upper[5]), float(ref[5]))
    else:
        shift = np.where(singular, 0.0, np.pi) if any_singular else np.pi
        q4_8[0::2], q4_8[1::2] = q4f + shift, q4f
        q6_8[0::2], q6_8[1::2] = q6f + shift, q6f
        q4, ok4 = _wrap_joint(q4_8, 3, _ref_rows(ref, 3, K, 8), lower, upper)
        q6, ok6 = _wrap_joint(q6_8, 5, _ref_rows(ref, 5, K, 8), lower, upper)
    q5 = q5_8

    reached4 = (arm_ok & elbow_ok)[None, :]
    ok_arm4 = ok1[[0, 0, 1, 1]] & ok2 & ok3 & reached4
    valid8 = np.repeat(ok_arm4, 2, axis=0) & ok4 & ok5 & ok6
    # assembled joint-major (6, 8, K) with contiguous writes; q is its transposed view
    Qj = np.empty((6, 8, K))
    Qj[0] = np.repeat(q1, 4, axis=0)
    Qj[1] = np.repeat(q2, 2, axis=0)
    Qj[2] = np.repeat(q3, 2, axis=0)
    Qj[3], Qj[4], Qj[5] = q4, q5, q6
    Qj *= valid8  # zeros where not valid
    Q = Qj.transpose(2, 1, 0)  # (K, 8, 6) view: no copy
    valid = valid8.T
    reached = np.broadcast_to((arm_ok & elbow_ok)[:, None], (K, 8)).copy()
    return IKSolutions(q=Q, valid=valid, reached=reached)


_TWO_PI_F = 2.0 * math.pi
_TURN_MINUS = _TWO_PI_F - 2.0 * JOINT_LIMIT_EPS
_INV_TWO_PI = 1.0 / _TWO_PI_F


_CONSTS: dict[int, tuple] = {}


def _scalar_consts(arm: ArmGeometry) -> tuple:
    """The constants :func:`solve_single` needs for ``arm``, computed once per arm object:
    ``(fast, a2, d3, L3, gamma, k_reach, c_D, limits)`` with per-joint limits
    ``(lo, hi, lo - eps, hi + eps)``. ``fast`` is True for limits of the PUMA's shape (joints
    1-3 and 5 span less than a turn, joint 5 symmetric, joints 4 and 6 more than a turn)."""
    hit = _CONSTS.get(id(arm))
    if hit is not None and hit[0] is arm:
        return hit[1]
    e = JOINT_LIMIT_EPS
    short = [hi - lo < _TURN_MINUS for lo, hi in zip(arm.lower, arm.upper, strict=True)]
    fast = (
        short[0]
        and short[1]
        and short[2]
        and short[4]
        and not short[3]
        and not short[5]
        and arm.lower[4] == -arm.upper[4]
    )
    L3 = math.hypot(arm.a3, arm.d4)
    consts = (
        fast,
        arm.a2,
        arm.d3,
        L3,
        math.atan2(arm.d4, arm.a3),
        -IK_REACH_EPS * max(arm.d3 * arm.d3, 1.0),
        arm.a2 * arm.a2 + L3 * L3,
        tuple((lo, hi, lo - e, hi + e) for lo, hi in zip(arm.lower, arm.upper, strict=True)),
    )
    _CONSTS[id(arm)] = (arm, consts)
    return consts


def solve_single(
    T_base_link6: Mat4, q_ref: Vec6 | None = None, arm: ArmGeometry = PUMA762
) -> list[tuple[int, tuple[float, ...]]]:
    """Solve one pose with scalar arithmetic (no numpy overhead): the same solutions as
    :func:`solve_batch`, returned as ``[(k, q), ...]`` for the valid ones, ascending k.

    The angle wrapping of :func:`solve_batch` is written out inline (it dominates the cost
    of a scalar solve): a joint whose range spans less than a turn maps its angle into
    ``[lo, lo + 2 pi)``; joints 4 and 6 take the equivalent nearest the reference. Arms whose
    limits do not have the PUMA's shape take a general (slower) path.

    Args:
        T_base_link6: target (4, 4) array or nested sequence.
        q_ref: reference configuration for wrapping (zeros when omitted).
        arm: lengths and limits.

    Raises:
        InvalidValue: the pose contains NaN or infinity.
    """
    rows = T_base_link6.tolist() if isinstance(T_base_link6, np.ndarray) else T_base_link6
    (R00, _, R02, px), (R10, _, R12, py), (R20, _, R22, pz) = rows[0], rows[1], rows[2]
    check = R00 + R02 + R10 + R12 + R20 + R22 + px + py + pz
    if check - check != 0.0:  # NaN or infinity somewhere (a finite sum stays finite here)
        raise InvalidValue("IK target pose", "non-finite entries", "poses must be finite")
    fast, a2, d3, L3, gamma, x2_min, c_D, lim = _scalar_consts(arm)
    if not fast:
        return _solve_single_general(rows, q_ref, arm)
    if q_ref is None:
        r3 = r5 = 0.0
    else:
        r3, r5 = float(q_ref[3]), float(q_ref[5])
    r2 = px * px + py * py
    x2 = r2 - d3 * d3
    if x2 < x2_min:
        return []
    D = (x2 + pz * pz - c_D) / (2.0 * a2 * L3)
    if abs(D) > 1.0 + IK_REACH_EPS:
        return []
    D = min(max(D, -1.0), 1.0)
    S = math.sqrt((1.0 - D) * (1.0 + D))
    Xa = math.sqrt(max(x2, 0.0))
    if r2 <= 0.0:
        r2 = 1.0
    out: list[tuple[int, tuple[float, ...]]] = []
    atan2, cos, sin, hypot, floor, pi = (
        math.atan2,
        math.cos,
        math.sin,
        math.hypot,
        math.floor,
        math.pi,
    )
    TP = _TWO_PI_F
    INV_TP = _INV_TWO_PI
    (l0, h0, l0e, h0e), (l1, h1, l1e, h1e), (l2, h2, l2e, h2e) = lim[0], lim[1], lim[2]
    (l3, h3, l3e, h3e), (_, h4, _, h4e), (l5, h5, l5e, h5e) = lim[3], lim[4], lim[5]
    # atan2 is odd in its first argument (signed zeros included), so the two elbow branches
    # (sine +S / -S) share these two arctangents
    # joints 4 and 6 span more than a turn: when a whole turn about the reference fits in the
    # limits, the equivalent nearest the reference is always inside them
    free46 = l3e <= r3 - pi and r3 + pi <= h3e and l5e <= r5 - pi and r5 + pi <= h5e
    singular_eps = WRIST_SINGULAR_EPS
    t3 = atan2(S, D)
    t2 = atan2(L3 * S, a2 + L3 * D)
    inv_r2 = 1.0 / r2
    for ia, X in ((0, Xa), (1, -Xa)):
        c1 = (X * px - d3 * py) * inv_r2
        s1 = (d3 * px + X * py) * inv_r2
        w1 = atan2(s1, c1)
        w1 -= TP * floor((w1 - l0e) * INV_TP)
        if w1 > h0e:
            continue
        w1 = l0 if w1 < l0 else (h0 if w1 > h0 else w1)
        A00 = c1 * R00 + s1 * R10
        A02 = c1 * R02 + s1 * R12
        M12 = c1 * R12 - s1 * R02
        M10 = c1 * R10 - s1 * R00
        at_pz_X = atan2(pz, X)
        # elbow up has sine -S on the right arm, +S on the left
        for ie, sg in ((0, -1.0 if ia == 0 else 1.0), (1, 1.0 if ia == 0 else -1.0)):
            q3 = sg * t3 - gamma
            w3 = q3 - TP * floor((q3 - l2e) * INV_TP)
            if w3 > h2e:
                continue
            q2 = at_pz_X - sg * t2
            w2 = q2 - TP * floor((q2 - l1e) * INV_TP)
            if w2 > h1e:
                continue
            w2 = l1 if w2 < l1 else (h1 if w2 > h1 else w2)
            w3 = l2 if w3 < l2 else (h2 if w3 > h2 else w3)
            q23 = q2 + q3
            c23, s23 = cos(q23), sin(q23)
            M02 = c23 * A02 + s23 * R22
            M22 = c23 * R22 - s23 * A02
            M00 = c23 * A00 + s23 * R20
            M20 = c23 * R20 - s23 * A00
            sb = hypot(M02, M12)
            b = atan2(sb, M22)
            if b > h4e:  # |q5| = b beyond joint 5's symmetric limit in both wrist branches
                continue
            w5 = h4 if b > h4 else b
            if sb < singular_eps:
                q4 = r3
                c4, s4 = cos(q4), sin(q4)
                singular = True
            else:
                q4 = atan2(M12, M02)
                c4, s4 = M02 / sb, M12 / sb
                singular = False
            u = c4 * M00 + s4 * M10
            v = c4 * M10 - s4 * M00
            # (M22, sb) is a unit vector up to rounding: no normalization needed in atan2
            q6 = atan2(v, M22 * u - sb * M20)
            # flip branch (q4, -b, q6) and noflip (q4 + pi, b, q6 + pi): the equivalents
            # nearest the reference, then moved by a turn into the limits where needed
            w4f = q4 - TP * floor((q4 - r3) * INV_TP + 0.5)
            w6f = q6 - TP * floor((q6 - r5) * INV_TP + 0.5)
            if singular:
                w4n, w6n = w4f, w6f
            else:
                w4n = w4f + pi if w4f < r3 else w4f - pi
                w6n = w6f + pi if w6f < r5 else w6f - pi
            base = 4 * ia + 2 * ie
            if free46:
                out.append((base, (w1, w2, w3, w4n, w5, w6n)))
                out.append((base + 1, (w1, w2, w3, w4f, -w5, w6f)))
                continue
            for iw, w4, w6, s5 in ((0, w4n, w6n, w5), (1, w4f, w6f, -w5)):
                if w4 > h3e:
                    w4 -= TP
                elif w4 < l3e:
                    w4 += TP
                if w4 < l3e or w4 > h3e:
                    continue
                if w6 > h5e:
                    w6 -= TP
                elif w6 < l5e:
                    w6 += TP
                if w6 < l5e or w6 > h5e:
                    continue
                w4 = l3 if w4 < l3 else (h3 if w4 > h3 else w4)
                w6 = l5 if w6 < l5 else (h5 if w6 > h5 else w6)
                out.append((base + iw, (w1, w2, w3, w4, s5, w6)))
    return out


def _wrap1(x: float, ref: float, lo: float, hi: float) -> float | None:
    """Scalar twin of :func:`_wrap_joint`; None when no equivalent angle is within limits."""
    if hi - lo < _TURN_MINUS:
        y = x - _TWO_PI_F * math.floor((x - lo + JOINT_LIMIT_EPS) / _TWO_PI_F)
        if y > hi + JOINT_LIMIT_EPS:
            return None
    else:
        y = x - _TWO_PI_F * round((x - ref) / _TWO_PI_F)
        if y > hi + JOINT_LIMIT_EPS:
            y -= _TWO_PI_F
        elif y < lo - JOINT_LIMIT_EPS:
            y += _TWO_PI_F
        if y < lo - JOINT_LIMIT_EPS or y > hi + JOINT_LIMIT_EPS:
            return None
    return lo if y < lo else (hi if y > hi else y)


def _solve_single_general(
    rows: list, q_ref: Vec6 | None, arm: ArmGeometry
) -> list[tuple[int, tuple[float, ...]]]:
    """:func:`solve_single` for arms whose limits do not have the PUMA's shape."""
    (R00, _, R02, px), (R10, _, R12, py), (R20, _, R22, pz) = rows[0], rows[1], rows[2]
    ref = (0.0,) * 6 if q_ref is None else tuple(float(v) for v in q_ref)
    a2, a3, d3, d4 = arm.a2, arm.a3, arm.d3, arm.d4
    L3 = math.hypot(a3, d4)
    gamma = math.atan2(d4, a3)
    lo, hi = arm.lower, arm.upper
    r2 = px * px + py * py
    x2 = r2 - d3 * d3
    if x2 < -IK_REACH_EPS * max(d3 * d3, 1.0):
        return []
    D = (x2 + pz * pz - a2 * a2 - L3 * L3) / (2.0 * a2 * L3)
    if abs(D) > 1.0 + IK_REACH_EPS:
        return []
    D = min(max(D, -1.0), 1.0)
    S = math.sqrt((1.0 - D) * (1.0 + D))
    Xa = math.sqrt(max(x2, 0.0))
    if r2 <= 0.0:
        r2 = 1.0
    out: list[tuple[int, tuple[float, ...]]] = []
    atan2, cos, sin, pi = math.atan2, math.cos, math.sin, math.pi
    for ia, X in ((0, Xa), (1, -Xa)):
        c1 = (X * px - d3 * py) / r2
        s1 = (d3 * px + X * py) / r2
        w1 = _wrap1(atan2(s1, c1), ref[0], lo[0], hi[0])
        if w1 is None:
            continue
        A00 = c1 * R00 + s1 * R10
        A02 = c1 * R02 + s1 * R12
        M12 = -s1 * R02 + c1 * R12
        M10 = -s1 * R00 + c1 * R10
        for ie, Sg in ((0, -S if ia == 0 else S), (1, S if ia == 0 else -S)):
            q3 = atan2(Sg, D) - gamma
            w3 = _wrap1(q3, ref[2], lo[2], hi[2])
            if w3 is None:
                continue
            q2 = atan2(pz, X) - atan2(L3 * Sg, a2 + L3 * D)
            w2 = _wrap1(q2, ref[1], lo[1], hi[1])
            if w2 is None:
                continue
            c23, s23 = cos(q2 + q3), sin(q2 + q3)
            M02 = c23 * A02 + s23 * R22
            M22 = -s23 * A02 + c23 * R22
            M00 = c23 * A00 + s23 * R20
            M20 = -s23 * A00 + c23 * R20
            sb = math.hypot(M02, M12)
            singular = sb < WRIST_SINGULAR_EPS
            q4 = ref[3] if singular else atan2(M12, M02)
            b = atan2(sb, M22)
            c4, s4 = cos(q4), sin(q4)
            u = c4 * M00 + s4 * M10
            v = -s4 * M00 + c4 * M10
            q6 = atan2(v, cos(b) * u - sin(b) * M20)
            base = 4 * ia + 2 * ie
            branches = (
                ((q4, b, q6), (q4, -b, q6)) if singular else ((q4 + pi, b, q6 + pi), (q4, -b, q6))
            )
            for iw, (t4, t5, t6) in enumerate(branches):
                w4 = _wrap1(t4, ref[3], lo[3], hi[3])
                w5 = _wrap1(t5, ref[4], lo[4], hi[4])
                w6 = _wrap1(t6, ref[5], lo[5], hi[5])
                if w4 is None or w5 is None or w6 is None:
                    continue
                out.append((base + iw, (w1, w2, w3, w4, w5, w6)))
    return out
