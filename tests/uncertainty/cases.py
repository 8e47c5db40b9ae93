"""Random cases of the four success conditions and their direct geometric checks.

Each case is a condition, a box and a function that says, from 4x4 matrices built by
:mod:`iras.uncertainty.variables` (not from the expressions the bounds use), where the contact
points or the peg really are at sampled points of the box.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from iras.geometry.mates import (
    MatedPose,
    rect_angular_clearance,
    rect_clearances,
    rect_extents,
)
from iras.geometry.parts.model import Mate, MateFeature
from iras.geometry.transforms import invert, make_transform, rotx, roty, rotz, unit
from iras.uncertainty import (
    FIXTURE_VARIABLES,
    GRIPPER_VARIABLES,
    HELD_VARIABLES,
    OBJECT_VARIABLES,
    Box,
    Condition,
    MateSetup,
    fixture_condition,
    fixture_pose,
    gripper_pose,
    held_pose,
    object_pose,
    pickup_condition,
    rect_mate_condition,
    round_mate_condition,
)

#: Largest half-widths of the random boxes: translations (m), angles (rad).
MAX_TRANSLATION = 0.003
MAX_ANGLE = math.radians(3.0)


@dataclass
class Case:
    """A condition over a box, and the geometric truth at points of the box.

    Attributes:
        condition: the condition.
        box: the box.
        truth: points ``(N, len(box))`` -> mask ``(N,)`` of points where the action really
            succeeds (contact points between the jaws, peg within the clearance).
        direct: points -> the condition's expressions computed from 4x4 matrices
            ``(N, len(expressions))``.
    """

    condition: Condition
    box: Box
    truth: Callable[[np.ndarray], np.ndarray]
    direct: Callable[[np.ndarray], np.ndarray]


def random_interval(rng: np.random.Generator, scale: float) -> tuple[float, float]:
    """An interval about 0 (sometimes off centre, sometimes a single value)."""
    r = rng.random()
    if r < 0.1:
        return 0.0, 0.0
    if r < 0.2:
        v = scale * rng.uniform(-1, 1)
        return v, v
    a, b = sorted(scale * rng.uniform(-1.0, 1.0, 2))
    if r < 0.6:
        h = scale * rng.random()
        return -h, h
    return min(a, 0.0), max(b, 0.0)


def random_box(rng: np.random.Generator, names: tuple[str, ...], scale: float = 1.0) -> Box:
    """A box over ``names`` with random intervals (angles up to MAX_ANGLE, lengths up to
    MAX_TRANSLATION, times ``scale``)."""
    iv = {}
    for n in names:
        is_angle = n.startswith("dtheta") or n in ("hrx", "hry", "hrz")
        iv[n] = random_interval(rng, scale * (MAX_ANGLE if is_angle else MAX_TRANSLATION))
    return Box.from_intervals(iv)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation."""
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _cols(box: Box, names: tuple[str, ...], pts: np.ndarray) -> np.ndarray:
    return pts[:, [box.index(n) for n in names]]


def _apply(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``T`` ``(N, 4, 4)`` applied to the point ``p`` ``(3,)`` -> ``(N, 3)``."""
    return T[:, :3, :3] @ p + T[:, :3, 3]


def random_grasp(rng: np.random.Generator) -> tuple[np.ndarray, float, float]:
    """A grasp ``T_part_tcp`` (approach down or tilted), width, pre-grasp opening."""
    tilt = rng.choice([0.0, math.pi / 4, -math.pi / 4])
    R = rotx(math.pi) @ rotx(tilt) @ rotz(rng.choice([0.0, math.pi / 2]))
    p = np.array([rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(0.01, 0.05)])
    width = rng.uniform(0.03, 0.09)
    return make_transform(R, p), width, width + 2 * rng.uniform(0.003, 0.008)


def pickup_case(rng: np.random.Generator, scale: float = 1.0) -> Case:
    """Eq. 11 for a random object pose on the table and a random grasp."""
    T_wo = make_transform(rotz(rng.uniform(-math.pi, math.pi)), [*rng.uniform(0.2, 0.8, 2), 0.02])
    T_pt, width, opening = random_grasp(rng)
    cond = pickup_condition(T_wo, T_pt, width, opening)
    box = random_box(rng, OBJECT_VARIABLES, scale) | random_box(rng, GRIPPER_VARIABLES, scale)
    T_wt = T_wo @ T_pt
    y_part = T_pt[:3, 1]

    def in_gripper(pts: np.ndarray, p: np.ndarray) -> np.ndarray:
        Obj = object_pose(T_wo, _cols(box, OBJECT_VARIABLES, pts))
        G = gripper_pose(T_wt, _cols(box, GRIPPER_VARIABLES, pts))
        return _apply(np.linalg.inv(G) @ Obj, p)

    def truth(pts: np.ndarray) -> np.ndarray:
        ok = np.ones(len(pts), bool)
        for s in (-1.0, 1.0):
            y = in_gripper(pts, T_pt[:3, 3] + s * width / 2 * y_part)[:, 1]
            ok &= np.abs(y) < opening / 2
        return ok

    def direct(pts: np.ndarray) -> np.ndarray:
        return in_gripper(pts, T_pt[:3, 3])[:, 1:2]

    return Case(cond, box, truth, direct)


def fixture_case(rng: np.random.Generator, scale: float = 1.0) -> Case:
    """Eq. 12-13 for a random clamp yaw, part orientation (a turn about the vertical) and
    grasp; the clamp as the shipped one (fixed jaw y = 0, opening along +y)."""
    T_wf = make_transform(rotz(rng.uniform(-math.pi, math.pi)), [0.75, 0.55, 0.0])
    width, opening = rng.uniform(0.02, 0.06), 0.08
    off = rng.uniform(0.002, 0.006)
    R_fp = rotz(rng.choice([0.0, math.pi / 2, math.pi]))
    T_ff = make_transform(R_fp, [rng.uniform(-0.01, 0.01), width / 2, 0.01])
    T_fp = make_transform(R_fp, T_ff[:3, 3] + [0.0, off, 0.0])
    T_pt, _, _ = random_grasp(rng)
    P_f = np.array([T_ff[0, 3], width / 2, 0.02])
    P_o = (invert(T_ff) @ np.append(P_f, 1.0))[:3]
    k = np.array([0.0, 1.0, 0.0])
    cond = fixture_condition(T_fp, T_pt, P_o, k, 0.0, opening, width)
    box = (
        random_box(rng, FIXTURE_VARIABLES, scale)
        | random_box(rng, GRIPPER_VARIABLES, scale)
        | random_box(rng, HELD_VARIABLES, scale)
    )
    k_part = T_ff[:3, :3].T @ k

    def in_fixture(pts: np.ndarray, p: np.ndarray) -> np.ndarray:
        F = fixture_pose(T_wf, _cols(box, FIXTURE_VARIABLES, pts))
        G = gripper_pose(T_wf @ T_fp @ T_pt, _cols(box, GRIPPER_VARIABLES, pts))
        part = G @ held_pose(invert(T_pt), _cols(box, HELD_VARIABLES, pts))
        return _apply(np.linalg.inv(F) @ part, p)

    def truth(pts: np.ndarray) -> np.ndarray:
        ok = np.ones(len(pts), bool)
        for s in (-1.0, 1.0):
            y = in_fixture(pts, P_o + s * width / 2 * k_part)[:, 1]
            ok &= (y > 0.0) & (y < opening)
        return ok

    def direct(pts: np.ndarray) -> np.ndarray:
        return in_fixture(pts, P_o)[:, 1:2]

    return Case(cond, box, truth, direct)


def rect_mated_pose(
    peg_size=(0.028, 0.018), hole_size=(0.030, 0.020), angle: float = 0.0
) -> MatedPose:
    """A rect mate built by hand: a hole opening up (+z) at (0, 0, 0.03) of the base part,
    the peg's shaft hanging down (-z) from its base point at the peg's origin."""
    hole = MateFeature(
        "hole",
        "rect_hole",
        "w1",
        np.array([0.0, 0.0, 0.03]),
        np.array([0.0, 0.0, 1.0]),
        math.hypot(*hole_size) / 2,
        0.025,
        tuple(hole_size),
        np.array([1.0, 0.0, 0.0]),
    )
    peg = MateFeature(
        "shaft",
        "rect_peg",
        "s1",
        np.array([0.0, 0.0, 0.0]),
        np.array([0.0, 0.0, -1.0]),
        math.hypot(*peg_size) / 2,
        0.02,
        tuple(peg_size),
        np.array([1.0, 0.0, 0.0]),
    )
    mate = Mate("rect_test", "rpeg", "shaft", "rblock", "hole", angle)
    cx, cy = rect_clearances(peg_size, hole_size, angle)
    return MatedPose(
        mate=mate,
        peg=peg,
        hole=hole,
        T_other_part=make_transform(rotz(angle), hole.point),
        insertion=np.array([0.0, 0.0, -1.0]),
        clearance=min(cx, cy),
        kind="rect",
        angle=angle,
        symmetry_angles=(angle,),
        clearances=(cx, cy),
        angular_clearance=rect_angular_clearance(peg_size, hole_size, angle),
    )


def _mate_frames(rng: np.random.Generator, mate: MatedPose, in_fixture: bool):
    T_ref_base = make_transform(
        rotz(rng.uniform(-math.pi, math.pi)),
        [rng.uniform(-0.01, 0.01), rng.uniform(0.0, 0.03), 0.01]
        if in_fixture
        else [*rng.uniform(0.2, 0.8, 2), 0.0],
    )
    R = rotx(math.pi) @ rotz(rng.uniform(-math.pi, math.pi)) @ roty(rng.uniform(-0.3, 0.3))
    T_peg_tcp = make_transform(R, [0.0, 0.0, rng.uniform(0.0, 0.02)])
    T_world_ref = (
        make_transform(rotz(rng.uniform(-math.pi, math.pi)), [0.75, 0.55, 0.0])
        if in_fixture
        else np.eye(4)
    )
    return T_world_ref, MateSetup(mate, T_ref_base, T_peg_tcp, in_fixture)


def _mate_box(rng: np.random.Generator, in_fixture: bool, scale: float) -> Box:
    box = (
        random_box(rng, OBJECT_VARIABLES, scale)
        | random_box(rng, GRIPPER_VARIABLES, scale)
        | random_box(rng, HELD_VARIABLES, scale)
    )
    return box | random_box(rng, FIXTURE_VARIABLES, scale) if in_fixture else box


def _peg_in_base(box: Box, T_world_ref, setup: MateSetup, in_fixture: bool):
    """points -> (base part actual)^-1 (peg actual), ``(N, 4, 4)``, from matrices."""
    mate = setup.mate

    def f(pts: np.ndarray) -> np.ndarray:
        T_ref = (
            fixture_pose(T_world_ref, _cols(box, FIXTURE_VARIABLES, pts))
            if in_fixture
            else np.broadcast_to(T_world_ref, (len(pts), 4, 4))
        )
        B = T_ref @ object_pose(setup.T_ref_base, _cols(box, OBJECT_VARIABLES, pts))
        T_target = T_world_ref @ setup.T_ref_base @ mate.T_other_part @ setup.T_peg_tcp
        G = gripper_pose(T_target, _cols(box, GRIPPER_VARIABLES, pts))
        peg = G @ held_pose(invert(setup.T_peg_tcp), _cols(box, HELD_VARIABLES, pts))
        return np.linalg.inv(B) @ peg

    return f


def _peg_points(mate: MatedPose) -> list[np.ndarray]:
    base = np.asarray(mate.peg.point, dtype=float)
    return [base, base + mate.peg.length * unit(mate.peg.axis)]


def round_mate_case(rng: np.random.Generator, mate: MatedPose, scale: float = 0.3) -> Case:
    """Eq. 14-15 for the given round mate, base fixtured or on the table at random."""
    in_fixture = bool(rng.random() < 0.7)
    T_world_ref, setup = _mate_frames(rng, mate, in_fixture)
    cond = round_mate_condition(setup)
    box = _mate_box(rng, in_fixture, scale)
    rel = _peg_in_base(box, T_world_ref, setup, in_fixture)
    a = unit(mate.hole.axis)
    h = np.asarray(mate.hole.point, dtype=float)

    def lateral(pts: np.ndarray) -> list[np.ndarray]:
        T = rel(pts)
        out = []
        for p in _peg_points(mate):
            d = _apply(T, p) - h
            out.append(d - np.outer(d @ a, a))
        return out

    def truth(pts: np.ndarray) -> np.ndarray:
        return np.all([np.linalg.norm(d, axis=1) < mate.clearance for d in lateral(pts)], axis=0)

    def direct(pts: np.ndarray) -> np.ndarray:
        # the condition's expressions: n_k . d for the base, then the tip
        K = len(cond.expressions) // 2
        from iras.geometry.transforms import perpendicular_basis

        u, v = perpendicular_basis(a)
        cols = []
        for d in lateral(pts):
            for j in range(K):
                t = 2 * math.pi * j / K
                cols.append(d @ (math.cos(t) * u + math.sin(t) * v))
        return np.column_stack(cols)

    return Case(cond, box, truth, direct)


def rect_mate_case(rng: np.random.Generator, mate: MatedPose, scale: float = 0.3) -> Case:
    """The rect mate's condition, base fixtured or on the table at random."""
    in_fixture = bool(rng.random() < 0.7)
    T_world_ref, setup = _mate_frames(rng, mate, in_fixture)
    cond = rect_mate_condition(setup)
    box = _mate_box(rng, in_fixture, scale)
    rel = _peg_in_base(box, T_world_ref, setup, in_fixture)
    a = unit(mate.hole.axis)
    hx = unit(mate.hole.x_axis)
    hy = np.cross(a, hx)
    h = np.asarray(mate.hole.point, dtype=float)
    u0 = mate.T_other_part[:3, :3] @ unit(mate.peg.x_axis)
    w0 = np.cross(a, u0)
    Wx, Wy = mate.hole.size

    def state(pts: np.ndarray):
        T = rel(pts)
        d = T[:, :3, :3] @ unit(mate.peg.x_axis)
        twist = np.arctan2(d @ w0, d @ u0)
        lat = [(_apply(T, p) - h) @ np.column_stack([hx, hy]) for p in _peg_points(mate)]
        return twist, lat

    def truth(pts: np.ndarray) -> np.ndarray:
        twist, lat = state(pts)
        ok = np.abs(twist) < mate.angular_clearance
        for i, phi in enumerate(mate.angle + twist):
            ex, ey = rect_extents(mate.peg.size, float(phi))
            for e in lat:
                ok[i] &= abs(e[i, 0]) < (Wx - ex) / 2 and abs(e[i, 1]) < (Wy - ey) / 2
        return ok

    def direct(pts: np.ndarray) -> np.ndarray:
        T = rel(pts)
        cols = []
        for e in [(_apply(T, p) - h) for p in _peg_points(mate)]:
            cols += [e @ hx, e @ hy]
        d = T[:, :3, :3] @ unit(mate.peg.x_axis)
        dl = RECT_DELTA(mate)
        for sgn in (1.0, -1.0):
            cols.append(sgn * math.cos(dl) * (d @ w0) - math.sin(dl) * (d @ u0))
        return np.column_stack(cols)

    return Case(cond, box, truth, direct)


def RECT_DELTA(mate: MatedPose) -> float:
    """The default twist allowance of :func:`rect_mate_condition`."""
    from iras.uncertainty.tolerances import RECT_TWIST_SHARE

    return RECT_TWIST_SHARE * mate.angular_clearance


def witness_extremes(condition: Condition | Callable, box: Box, angle_steps: int = 3) -> np.ndarray:
    """Lower estimates of each expression's true ``(min, max)`` over ``box``, shape
    ``(2, len(expressions))`` (``condition`` a :class:`Condition` or a function
    ``(points, names) -> values``), at real points of the box: every angle on a grid of
    ``angle_steps`` values across its interval, and for each grid point and expression the
    translations at the corner that extremizes it (the expressions are affine in the
    translations for fixed angles, so that corner is exact)."""
    names = box.names
    values = condition.values if isinstance(condition, Condition) else condition
    angles = [i for i, n in enumerate(names) if _is_angle(n) and box.hi[i] > box.lo[i]]
    trans = [i for i, n in enumerate(names) if not _is_angle(n) and box.hi[i] > box.lo[i]]
    grids = np.meshgrid(
        *[np.linspace(box.lo[i], box.hi[i], angle_steps) for i in angles], indexing="ij"
    )
    base = np.tile(box.mid, (grids[0].size if angles else 1, 1))
    for i, gr in zip(angles, grids, strict=True):
        base[:, i] = gr.reshape(-1)
    f0 = values(base, names)
    coef = []
    for i in trans:
        p = base.copy()
        p[:, i] += box.radius[i]
        coef.append((values(p, names) - f0) / box.radius[i])
    out = np.empty((2, f0.shape[1]))
    for side, sgn in ((0, -1.0), (1, 1.0)):
        best = np.full(f0.shape[1], -np.inf)
        for e in range(f0.shape[1]):
            p = np.repeat(base, 1, axis=0)
            for i, cf in zip(trans, coef, strict=True):
                p[:, i] = box.mid[i] + sgn * np.sign(cf[:, e]) * box.radius[i]
            best[e] = np.max(sgn * values(p, names)[:, e])
        out[side] = sgn * best
    return out


def _is_angle(name: str) -> bool:
    return name.startswith("dtheta") or name in ("hrx", "hry", "hrz")
