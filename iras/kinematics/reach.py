"""The kinematic constraints of the paper's Fig. 6, batched over sets of grasps.

``reachable(Grasp, Pos, ApproachPt)`` (Fig. 6 a, b): the arm reaches the approach pose and
the grasp pose of the part at ``Pos`` in **one configuration family** (same arm, elbow and
wrist flags), both within the joint limits, with arm and gripper (opened for the grasp) free
of the table, fixtures, pedestal and parts at both.

``mate_reachable(Grasp, FixPos, MateTm, Approach)`` (Fig. 6 c): holding a part with
``Grasp``, the arm reaches the mated pose ``T_world_fixed @ MateTm`` and the approach pose
``T_world_fixed @ translation(Approach) @ MateTm`` in one family, within limits, with arm,
gripper and held part free of the cell (the held part may touch the fixed part at the mate).

Both solve all approach and target poses of a grasp set in one closed-form IK batch, order
each grasp's common families by the joint distance of the approach configuration from a
reference configuration (the arm's current one), then collision-check the best family of
every still-undecided grasp in one batch per round. With ``check_line=True`` the straight
Cartesian line from approach to target is also solved (in the same family, every
``CARTESIAN_STEP``) and checked for continuity and collisions.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from iras.errors import InvalidValue
from iras.kinematics.collision import CollisionScene
from iras.kinematics.ik import CONFIG_NAMES, TWO_PI, solve_batch
from iras.kinematics.model import Puma762
from iras.kinematics.tolerances import (
    APPROACH_DISTANCE,
    CARTESIAN_MAX_JOINT_STEP,
    CARTESIAN_STEP,
    GRASP_CLEARANCE,
    JOINT_LIMIT_EPS,
)
from iras.types import FloatArray, Mat4, Vec3, Vec6


@dataclass(frozen=True)
class GraspSet:
    """Grasps as arrays: ids, ``T_part_tcp`` (G, 4, 4), jaw widths (G,) and the opening the
    gripper approaches with (G,), in metres."""

    ids: tuple[str, ...]
    T_part_tcp: FloatArray
    width: FloatArray
    pregrasp_opening: FloatArray

    @classmethod
    def of(cls, grasps: Sequence[Any] | GraspSet) -> GraspSet:
        """Build from objects with ``id``, ``T_part_tcp``, ``width`` and optionally
        ``pregrasp_opening`` (geometry's grasps; else width + ``GRASP_CLEARANCE``)."""
        if isinstance(grasps, GraspSet):
            return grasps
        grasps = list(grasps)
        if not grasps:
            return cls((), np.zeros((0, 4, 4)), np.zeros(0), np.zeros(0))
        width = np.array([float(g.width) for g in grasps])
        pre = np.array(
            [
                float(getattr(g, "pregrasp_opening", w + GRASP_CLEARANCE))
                for g, w in zip(grasps, width, strict=True)
            ]
        )
        return cls(
            tuple(str(g.id) for g in grasps),
            np.stack([np.asarray(g.T_part_tcp, dtype=float) for g in grasps]),
            width,
            pre,
        )

    def __len__(self) -> int:
        return len(self.ids)


@dataclass(frozen=True)
class ReachResult:
    """Outcome of a reachability query, one row per grasp.

    Attributes:
        ids: grasp ids.
        feasible: (G,) the constraint holds for the grasp.
        config: (G,) index of the configuration family used (into ``CONFIG_NAMES``), -1 if
            infeasible.
        q_approach: (G, 6) arm configuration at the approach pose (zeros if infeasible).
        q_target: (G, 6) arm configuration at the grasp (or mated) pose.
        opening: (G,) gripper opening used for the collision checks (m).
        reason: why each infeasible grasp fails (``""`` when feasible).
    """

    ids: tuple[str, ...]
    feasible: FloatArray
    config: FloatArray
    q_approach: FloatArray
    q_target: FloatArray
    opening: FloatArray
    reason: tuple[str, ...]

    def feasible_ids(self) -> list[str]:
        """Ids of the feasible grasps, in input order."""
        return [g for g, ok in zip(self.ids, self.feasible, strict=True) if ok]

    def rows(self) -> list[dict[str, Any]]:
        """The feasible grasps as plain dicts (for Prolog and logs)."""
        out = []
        for i in np.flatnonzero(self.feasible):
            out.append(
                {
                    "grasp": self.ids[i],
                    "config": CONFIG_NAMES[int(self.config[i])],
                    "q_approach": [float(v) for v in self.q_approach[i]],
                    "q_target": [float(v) for v in self.q_target[i]],
                }
            )
        return out


def _translate(v: Vec3) -> Mat4:
    T = np.eye(4)
    T[:3, 3] = v
    return T


def approach_poses(T_world_tcp: FloatArray, approach: float | Vec3) -> FloatArray:
    """Approach TCP poses (G, 4, 4) for grasp TCP poses (G, 4, 4).

    Args:
        approach: a distance (m): the approach pose is moved back along the TCP's approach
            axis (-z); or a world point (3,): the TCP at that point, oriented as at the grasp
            (the fixture's approach point of Fig. 5).
    """
    T = np.array(T_world_tcp, dtype=float)
    a = np.asarray(approach, dtype=float)
    if a.ndim == 0:
        if not np.isfinite(a) or a < 0:
            raise InvalidValue("approach distance", float(a), "must be a finite distance >= 0 m")
        T[:, :3, 3] -= float(a) * T[:, :3, 2]
    elif a.shape == (3,) and np.all(np.isfinite(a)):
        T[:, :3, 3] = a
    else:
        raise InvalidValue("approach", a.tolist(), "a distance (m) or a world point (3,)")
    return T


def _solve_two(
    robot: Puma762, T_app: FloatArray, T_tgt: FloatArray, q_ref: Vec6 | None
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """IK of approach and target poses; returns (qa, qt, common-valid (G, 8), cost (G, 8)).

    Both are solved in one batch with the reference ``q_ref``; then joints 4 and 6 of the
    target (ranges over a turn) take the equivalent nearest the approach solution of the same
    family when that is within the limits, so approach -> target never turns a wrist joint
    by a full turn needlessly.
    """
    G = len(T_app)
    poses = robot.tcp_to_link6(np.concatenate([T_app, T_tgt]))
    ref = np.zeros(6) if q_ref is None else np.asarray(q_ref, dtype=float)
    S = solve_batch(poses, q_ref=ref)
    qa, qt = S.q[:G], S.q[G:].copy()
    for j in (3, 5):
        shifted = qt[..., j] + TWO_PI * np.rint((qa[..., j] - qt[..., j]) / TWO_PI)
        inside = (shifted >= robot.lower[j] - JOINT_LIMIT_EPS) & (
            shifted <= robot.upper[j] + JOINT_LIMIT_EPS
        )
        qt[..., j] = np.where(inside, shifted, qt[..., j])
    both = S.valid[:G] & S.valid[G:]
    cost = np.abs(qa - ref).max(axis=2) + np.abs(qt - qa).max(axis=2)
    return qa, qt, both, np.where(both, cost, np.inf)


def _line_ok(
    robot: Puma762,
    scene: CollisionScene,
    T_app: FloatArray,
    T_tgt: FloatArray,
    qa: FloatArray,
    qt: FloatArray,
    k: FloatArray,
    opening: FloatArray,
    ignore: Collection[str],
    held_ignore: Collection[str],
    T_tcp_held: FloatArray | None,
) -> tuple[FloatArray, list[str]]:
    """Check the straight lines approach -> target of n grasps in their families k."""
    n = len(k)
    dist = np.linalg.norm(T_tgt[:, :3, 3] - T_app[:, :3, 3], axis=1)
    steps = max(1, int(np.ceil(dist.max() / CARTESIAN_STEP)))
    t = np.arange(1, steps) / steps
    if len(t) == 0:
        return np.ones(n, dtype=bool), [""] * n
    # the approach moves are translations (the orientation is the grasp's)
    P = T_app[:, None, :3, 3] + t[None, :, None] * (T_tgt[:, None, :3, 3] - T_app[:, None, :3, 3])
    T = np.repeat(T_tgt[:, None], len(t), axis=1)
    T[:, :, :3, 3] = P
    sol = solve_batch(
        robot.tcp_to_link6(T.reshape(-1, 4, 4)), q_ref=np.repeat(qa, len(t), axis=0).reshape(-1, 6)
    )
    rows = np.arange(n * len(t))
    kk = np.repeat(k, len(t))
    Q = sol.q[rows, kk].reshape(n, len(t), 6)
    valid = sol.valid[rows, kk].reshape(n, len(t))
    chain = np.concatenate([qa[:, None], Q, qt[:, None]], axis=1)
    jump = np.abs(np.diff(chain, axis=1)).max(axis=2).max(axis=1)
    ok = valid.all(axis=1) & (jump <= CARTESIAN_MAX_JOINT_STEP)
    reasons = ["" if o else "approach line leaves the family (limit or singularity)" for o in ok]
    idx = np.flatnonzero(ok)
    if len(idx):
        Qc = Q[idx].reshape(-1, 6)
        Th = None if T_tcp_held is None else np.repeat(T_tcp_held[idx], len(t), axis=0)
        hits = scene.collisions(
            Qc, np.repeat(opening[idx], len(t)), ignore, held_ignore, T_tcp_held=Th
        )
        for j, i in enumerate(idx):
            h = [x for x in hits[j * len(t) : (j + 1) * len(t)] if x]
            if h:
                ok[i] = False
                reasons[i] = f"approach line: {h[0][0][0]} collides with {h[0][0][1]}"
    return ok, reasons


def _constrain(
    robot: Puma762,
    scene: CollisionScene,
    ids: tuple[str, ...],
    T_tgt: FloatArray,
    T_app: FloatArray,
    opening: FloatArray,
    q_ref: Vec6 | None,
    ignore: Collection[str],
    held_ignore: Collection[str],
    check_line: bool,
    T_tcp_held: FloatArray | None = None,
) -> ReachResult:
    G = len(ids)
    if G == 0:
        z = np.zeros((0, 6))
        return ReachResult((), np.zeros(0, bool), np.zeros(0, int), z, z, np.zeros(0), ())
    qa, qt, both, cost = _solve_two(robot, T_app, T_tgt, q_ref)
    order = np.argsort(cost, axis=1, kind="stable")
    n_fam = both.sum(axis=1)
    feasible = np.zeros(G, dtype=bool)
    config = np.full(G, -1)
    reason = ["out of reach or outside the joint limits" if n == 0 else "" for n in n_fam]
    pending = np.flatnonzero(n_fam > 0)
    last_hit: dict[int, str] = {}
    Th_all = T_tcp_held
    # The tool (flange stub, gripper, held part) sits at the same pose in every family:
    # check it once per grasp, at the approach and at the target, without kinematics.
    if len(pending):
        Th = None if Th_all is None else Th_all[pending]
        op = opening[pending]
        n = len(pending)
        rows = np.arange(2 * n) >= n  # approach rows first, then target rows
        tool = scene.tool_collisions(
            np.concatenate([T_app[pending], T_tgt[pending]]),
            np.concatenate([op, op]),
            ignore,
            held_ignore,
            T_tcp_held=None if Th is None else np.concatenate([Th, Th]),
            held_ignore_rows=rows,
        )
        tool_a, tool_t = tool[:n], tool[n:]
        keep = []
        for j, g in enumerate(pending):
            if tool_a[j]:
                reason[g] = f"{tool_a[j][0][0]} collides with {tool_a[j][0][1]} at the approach"
            elif tool_t[j]:
                reason[g] = f"{tool_t[j][0][0]} collides with {tool_t[j][0][1]} at the target"
            else:
                keep.append(g)
        pending = np.array(keep, dtype=int)
    for r in range(8):
        pending = pending[n_fam[pending] > r]
        if len(pending) == 0:
            break
        k = order[pending, r]
        Qa, Qt = qa[pending, k], qt[pending, k]
        op = opening[pending]
        Th = None if Th_all is None else Th_all[pending]
        n = len(pending)
        hits = scene.collisions(
            np.concatenate([Qa, Qt]),
            np.concatenate([op, op]),
            ignore,
            held_ignore,
            T_tcp_held=None if Th is None else np.concatenate([Th, Th]),
            tool=False,
            held_ignore_rows=np.arange(2 * n) >= n,
        )
        hits_a, hits_t = hits[:n], hits[n:]
        free = np.array([not a and not t for a, t in zip(hits_a, hits_t, strict=True)])
        for j, g in enumerate(pending):
            if not free[j]:
                h, where = (hits_a[j], "approach") if hits_a[j] else (hits_t[j], "target")
                last_hit[g] = f"{h[0][0]} collides with {h[0][1]} at the {where}"
        if check_line and free.any():
            sel = np.flatnonzero(free)
            ok, why = _line_ok(
                robot,
                scene,
                T_app[pending[sel]],
                T_tgt[pending[sel]],
                Qa[sel],
                Qt[sel],
                k[sel],
                op[sel],
                ignore,
                held_ignore,
                None if Th is None else Th[sel],
            )
            for j, s in enumerate(sel):
                if not ok[j]:
                    free[s] = False
                    last_hit[pending[s]] = why[j]
        done = pending[free]
        feasible[done] = True
        config[done] = k[free]
        pending = pending[~free]
    for g, why in last_hit.items():
        if not feasible[g]:
            reason[g] = why
    qa_out = np.zeros((G, 6))
    qt_out = np.zeros((G, 6))
    f = np.flatnonzero(feasible)
    qa_out[f] = qa[f, config[f]]
    qt_out[f] = qt[f, config[f]]
    for g in f:
        reason[g] = ""
    return ReachResult(ids, feasible, config, qa_out, qt_out, opening, tuple(reason))


def reachable(
    robot: Puma762,
    scene: CollisionScene,
    grasps: Sequence[Any] | GraspSet,
    T_world_part: Mat4,
    approach: float | Vec3 = APPROACH_DISTANCE,
    q_ref: Vec6 | None = None,
    ignore: Collection[str] = (),
    held_ignore: Collection[str] = (),
    check_line: bool = False,
    opening: float | None = None,
) -> ReachResult:
    """``reachable(Grasp, Pos, ApproachPt)`` for every grasp of a set.

    Args:
        robot: the arm.
        scene: the collision scene as it is (other parts, fixture openings, a held part).
            The part being grasped is normally in it at ``T_world_part``: the gripper,
            opened to the grasp's pre-grasp opening, must clear it too.
        grasps: geometry's grasps (``id``, ``T_part_tcp``, ``width``) or a :class:`GraspSet`.
        T_world_part: the part's pose (``Pos``).
        approach: the approach (``ApproachPt``): a distance back along the approach axis (m)
            or a world point for the TCP (see :func:`approach_poses`).
        q_ref: the arm's current configuration, to prefer families near it (zeros if None).
        ignore: obstacles not checked (e.g. ``"part/<name>"`` when the part is held).
        held_ignore: obstacles the held part may touch at the target (for set-down poses).
        check_line: also check the straight line from approach to target.
        opening: the jaws' opening on the approach (m) for every grasp, instead of each
            grasp's pre-grasp opening (the uncertainty reasoning opens wider); at most the
            gripper's maximum.

    Returns:
        A :class:`ReachResult` with one row per grasp.
    """
    gs = GraspSet.of(grasps)
    T_tgt = np.asarray(T_world_part, dtype=float) @ gs.T_part_tcp
    T_app = approach_poses(T_tgt, approach)
    wide = gs.pregrasp_opening if opening is None else np.full(len(gs.ids), float(opening))
    widths = np.minimum(wide, scene.max_opening)
    return _constrain(
        robot, scene, gs.ids, T_tgt, T_app, widths, q_ref, ignore, held_ignore, check_line
    )


def mate_reachable(
    robot: Puma762,
    scene: CollisionScene,
    grasps: Sequence[Any] | GraspSet,
    T_world_fixed: Mat4,
    T_fixed_held: Mat4,
    approach: Vec3,
    fixed_name: str | None = None,
    held: tuple[str, Any] | None = None,
    q_ref: Vec6 | None = None,
    check_line: bool = False,
) -> ReachResult:
    """``mate_reachable(Grasp, FixPos, MateTm, Approach)`` for every grasp of the held part.

    Args:
        robot: the arm.
        scene: the collision scene (fixed part, clamp, other parts).
        grasps: grasps of the held part.
        T_world_fixed: pose of the fixed (fixtured) part, ``FixPos``.
        T_fixed_held: the mated pose of the held part in the fixed part's frame, ``MateTm``.
        approach: displacement (m) from the mated pose to the approach pose, in the fixed
            part's frame (e.g. ``[0, 0, 0.05]``: 5 cm above along the hole axis).
        fixed_name: the fixed part's name in the scene (``"block"``): the held part may touch
            it; the gripper must clear it.
        held: ``(name, mesh)`` of the held part: it is checked against the cell with each
            grasp's ``T_tcp_part = T_part_tcp^-1`` (the scene's held part is restored after).
            Without it, only the arm and gripper are checked.
        q_ref: current configuration, to prefer families near it.
        check_line: also check the straight line from approach to mate.
    """
    gs = GraspSet.of(grasps)
    a = np.asarray(approach, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InvalidValue("mate approach", a.tolist(), "must be a finite 3-vector (m)")
    T_world_held = np.asarray(T_world_fixed, dtype=float) @ np.asarray(T_fixed_held, float)
    T_world_held_app = (
        np.asarray(T_world_fixed, dtype=float) @ _translate(a) @ np.asarray(T_fixed_held, float)
    )
    T_tgt = T_world_held @ gs.T_part_tcp
    T_app = T_world_held_app @ gs.T_part_tcp
    # holding: the jaws are closed on the part, at its width
    opening = np.minimum(gs.width, scene.max_opening)
    held_ignore = () if fixed_name is None else (f"part/{fixed_name}",)
    if held is None:
        return _constrain(
            robot, scene, gs.ids, T_tgt, T_app, opening, q_ref, (), held_ignore, check_line
        )
    name, mesh = held
    previous = scene.held
    scene.hold(name, mesh, np.eye(4))
    try:
        T_tcp_held = np.linalg.inv(gs.T_part_tcp)
        return _constrain(
            robot,
            scene,
            gs.ids,
            T_tgt,
            T_app,
            opening,
            q_ref,
            (f"part/{name}",),
            held_ignore,
            check_line,
            T_tcp_held,
        )
    finally:
        if previous is None:
            scene.release()
        else:
            scene.hold(*previous)
