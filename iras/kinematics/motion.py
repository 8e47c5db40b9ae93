"""Arm motions of the PUMA 762: joint-space path interpolation, straight Cartesian TCP lines
and the collision-checked motions, joint-space transfers and straight-line approach / retreat
moves. One implementation of each, used by the execution monitor, its recoveries and the
simulated cell alike.

* :func:`interpolate_joint_path` cuts each segment of a joint-space path into equal steps no
  larger than a resolution; :func:`densify` does so only when a path is not fine enough.
* :func:`cartesian_line` moves the TCP on a straight line (position linear, orientation
  geodesic, :func:`tcp_line_poses`) every :data:`~iras.kinematics.tolerances.CARTESIAN_STEP`
  m / :data:`~iras.kinematics.tolerances.CARTESIAN_ROT_STEP` rad, the poses solved in closed
  form in one batch and followed in the start's configuration family (no collision check).
* :func:`joint_path` moves between two configurations by straight joint interpolation; when
  that collides it goes through **lifted** via configurations: the TCP raised on a vertical
  line to :data:`~iras.kinematics.tolerances.LIFT_Z` above the start and above the goal
  (same configuration family, same orientation), then, if that still collides, also the arm
  upright (joints 2 and 3 of ``Q_READY``) in between. The first candidate whose every
  configuration is free is returned. A cautious transfer takes the lifted candidate first
  (``lift_first``, with a lowest TCP height ``safe_z`` for its move across).
* :func:`linear_path` is :func:`cartesian_line` collision-checked (optionally interpolated
  to a resolution first); :func:`approach_path` and :func:`retreat_path` are its two uses.

Every returned path is an (N, 6) array of configurations (rad) no more than the resolution
(:data:`~iras.kinematics.tolerances.PATH_JOINT_RESOLUTION` by default) apart in any joint for
transfers, vertical lines included, starting at the start configuration and ending at the
goal; every configuration on it has been checked against the scene as it is (parts, fixture
openings, held part).
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from iras.errors import InvalidValue
from iras.kinematics.errors import CollisionError, DiscontinuousPath, NoFreePath
from iras.kinematics.ik import TWO_PI, solve_batch
from iras.kinematics.model import JOINT_NAMES, Q_READY, Puma762
from iras.kinematics.tolerances import (
    CARTESIAN_MAX_JOINT_STEP,
    CARTESIAN_ROT_STEP,
    CARTESIAN_STEP,
    LIFT_Z,
    LINE_REFINE_STEPS,
    PATH_JOINT_RESOLUTION,
)
from iras.types import FloatArray, JointBatch, Mat4, Vec3, Vec6

if TYPE_CHECKING:
    from iras.kinematics.collision import CollisionScene


# -- paths in joint space and straight TCP lines -----------------------------------------------
def interpolate_joint_path(
    waypoints: JointBatch, resolution: float = PATH_JOINT_RESOLUTION
) -> FloatArray:
    """Densify a joint-space path so no joint moves more than ``resolution`` (rad) per step.

    Returns:
        (N, 6) configurations, the first and last waypoint included.
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    if W.ndim != 2 or W.shape[1] != 6 or not np.all(np.isfinite(W)):
        raise InvalidValue("joint path", W.shape, "must be (N, 6) finite angles (rad)")
    if not resolution > 0:
        raise InvalidValue("path resolution", resolution, "must be > 0 rad")
    if len(W) < 2:
        return W.copy()
    # Segment i is cut into n_i equal steps; all segments in one vectorized pass.
    D = np.diff(W, axis=0)
    n = np.maximum(1, np.ceil(np.abs(D).max(axis=1) / resolution - 1e-12).astype(np.int64))
    seg = np.repeat(np.arange(len(D)), n)
    k = np.arange(1, len(seg) + 1) - np.repeat(np.cumsum(n) - n, n)
    t = (k / n[seg])[:, None]
    return np.concatenate([W[:1], W[seg] + t * D[seg]])


def tcp_line_poses(
    T0: Mat4, T1: Mat4, step: float = CARTESIAN_STEP, rot_step: float = CARTESIAN_ROT_STEP
) -> FloatArray:
    """TCP poses (n + 1, 4, 4) on the straight line from ``T0`` to ``T1``: the position
    linear, the rotation along the geodesic (``R0 exp(t w)``, ``w = log(R0^T R1)``), in the
    fewest equal steps no longer than ``step`` m and ``rot_step`` rad; the first pose is
    ``T0``, the last ``T1`` (to rounding)."""
    R0, R1 = T0[:3, :3], T1[:3, :3]
    w = pin.log3(R0.T @ R1)
    theta = float(np.linalg.norm(w))
    dist = float(np.linalg.norm(T1[:3, 3] - T0[:3, 3]))
    n = max(1, int(np.ceil(max(dist / step, theta / rot_step) - 1e-12)))
    t = np.linspace(0.0, 1.0, n + 1)
    out = np.repeat(np.eye(4)[None], n + 1, axis=0)
    for i, ti in enumerate(t):
        out[i, :3, :3] = R0 @ pin.exp3(ti * w)
    out[:, :3, 3] = (1 - t)[:, None] * T0[:3, 3] + t[:, None] * T1[:3, 3]
    return out


def cartesian_line(
    robot: Puma762,
    q_start: Vec6,
    T_world_tcp_goal: Mat4,
    step: float = CARTESIAN_STEP,
    rot_step: float = CARTESIAN_ROT_STEP,
    max_joint_step: float = CARTESIAN_MAX_JOINT_STEP,
) -> FloatArray:
    """Joint configurations that move the TCP on a straight line from ``fk(q_start)`` to
    ``T_world_tcp_goal``, staying in ``q_start``'s configuration family. The one Cartesian
    line planner: the execution monitor's approach, retreat and lifted moves, the recovery's
    fine motions and the transfers' vertical lines all use it.

    The poses (:func:`tcp_line_poses`, no more than ``step`` m and ``rot_step`` rad apart) are
    solved in closed form in one batch. When the start's family is valid all along and no
    joint moves more than ``max_joint_step`` between poses, its solutions are the line (one
    vectorized check). Otherwise the line is followed pose by pose: joints 4 and 6 (ranges
    over a turn) move by whole turns towards the previous configuration, the solution nearest
    it is kept, and it must be within ``max_joint_step`` rad in every joint.

    Returns:
        (N, 6) configurations from ``q_start`` to the goal.

    Raises:
        DiscontinuousPath: the line leaves the workspace or the joint limits, or crosses a
            singularity (a joint would jump).
    """
    q_start = np.asarray(q_start, dtype=float)
    T0 = robot.fk(q_start, "tcp")
    T1 = np.asarray(T_world_tcp_goal, dtype=float)
    poses = robot.tcp_to_link6(tcp_line_poses(T0, T1, step, rot_step))
    n = len(poses) - 1
    sol = solve_batch(poses, q_ref=q_start)
    Qs, valid, reached = sol.q, sol.valid, sol.reached
    # the start's own family, when it is continuous all along
    d0 = np.abs(Qs[0] - q_start).max(axis=1)
    d0[~valid[0]] = np.inf
    k = int(np.argmin(d0))
    if d0[k] < 1e-6 and valid[:, k].all():
        Q = Qs[:, k].copy()
        Q[0] = q_start
        if np.abs(np.diff(Q, axis=0)).max(initial=0.0) <= max_joint_step:
            return Q
    # else pose by pose, from the solution nearest the previous configuration
    lo46, hi46 = robot.lower[[3, 5]] - 1e-9, robot.upper[[3, 5]] + 1e-9

    def nearest(Q_i: FloatArray, valid_i: FloatArray, q: FloatArray) -> tuple[FloatArray, float]:
        cand = np.array(Q_i)
        w = cand[:, [3, 5]]
        shifted = w + TWO_PI * np.rint((q[[3, 5]] - w) / TWO_PI)
        cand[:, [3, 5]] = np.where((shifted >= lo46) & (shifted <= hi46), shifted, w)
        d = np.abs(cand - q).max(axis=1)
        d[np.logical_not(valid_i)] = np.inf
        k = int(np.argmin(d))
        return cand[k], float(d[k])

    path = [q_start]
    q = q_start
    for i in range(1, n + 1):
        if not valid[i].any():
            why = "out of reach" if not reached[i].any() else "outside the joint limits"
            raise DiscontinuousPath(i / n, why)
        q_next, jump = nearest(Qs[i], valid[i], q)
        if jump > max_joint_step:
            # Near a singularity a joint turns fast but continuously: finer poses between
            # these two tell that from a jump (a flip of the wrist, a limit), which no
            # subdivision removes.
            sub = _refine(poses[i - 1], poses[i], q, max_joint_step, nearest)
            if sub is None:
                j = int(np.argmax(np.abs(q_next - q)))
                raise DiscontinuousPath(
                    i / n, f"{JOINT_NAMES[j]} would jump {jump:.3f} rad (singularity or limit)"
                )
            path.extend(sub[:-1])
            q_next = sub[-1]
        q = q_next
        path.append(q)
    return np.array(path)


def _refine(
    T0_link6: Mat4,
    T1_link6: Mat4,
    q: FloatArray,
    max_joint_step: float,
    nearest: Callable[[FloatArray, FloatArray, FloatArray], tuple[FloatArray, float]],
) -> list[FloatArray] | None:
    """Configurations through :data:`LINE_REFINE_STEPS` link-6 poses evenly between two
    neighbours of a Cartesian line (the last at ``T1_link6``), each within
    ``max_joint_step`` of the one before, starting from ``q`` at ``T0_link6``; None when
    a joint still jumps (or a pose is out of reach)."""
    t = np.linspace(0.0, 1.0, LINE_REFINE_STEPS + 1)[1:]
    R0 = T0_link6[:3, :3]
    w = pin.log3(R0.T @ T1_link6[:3, :3])
    mids = np.repeat(np.eye(4)[None], len(t), axis=0)
    for k, tk in enumerate(t):
        mids[k, :3, :3] = R0 @ pin.exp3(tk * w)
    mids[:, :3, 3] = (1 - t)[:, None] * T0_link6[:3, 3] + t[:, None] * T1_link6[:3, 3]
    sol = solve_batch(mids, q_ref=q)
    out = []
    for k in range(len(t)):
        if not sol.valid[k].any():
            return None
        q, jump = nearest(sol.q[k], sol.valid[k], q)
        if jump > max_joint_step:
            return None
        out.append(q)
    return out


def densify(Q: JointBatch, resolution: float) -> FloatArray:
    """The path through the waypoints ``Q`` (N, 6) so that no joint moves more than
    ``resolution`` (rad) between neighbours: ``Q`` itself when it already is, else each
    segment cut into equal steps (the configurations of :func:`interpolate_joint_path`,
    computed in one batch)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    if len(Q) < 2 or np.abs(np.diff(Q, axis=0)).max() <= resolution:
        return Q
    return interpolate_joint_path(Q, resolution)


# -- collision-checked motions ----------------------------------------------------------------
@dataclass(frozen=True)
class JointPath:
    """A checked joint-space path.

    Attributes:
        q: (N, 6) configurations (rad), start first, goal last, at most the resolution
            (``PATH_JOINT_RESOLUTION`` by default) apart in any joint; none repeated.
        waypoints: (M, 6) the start, the ends of the pieces (vertical lines, joint moves)
            and the goal.
        kind: ``"direct"``, ``"lifted"`` (via the raised TCP) or ``"upright"`` (via the arm
            upright above start and goal).
    """

    q: FloatArray
    waypoints: FloatArray
    kind: str


def _six(q: Vec6, what: str) -> FloatArray:
    q = np.asarray(q, dtype=float)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise InvalidValue(what, np.asarray(q).tolist(), "must be 6 finite joint angles (rad)")
    return q


def lifted_configuration(scene: CollisionScene, q: Vec6, z: float = LIFT_Z) -> FloatArray | None:
    """The configuration of ``q``'s family with the TCP raised on a vertical line to world
    height ``z`` (``q`` itself if already higher), orientation unchanged; None when the line
    leaves the reach or the limits. Collisions are not checked here."""
    q = _six(q, "configuration to lift")
    if scene.robot.fk(q, "tcp")[2, 3] >= z:
        return q.copy()
    line = _rise(scene, q, z)
    return None if line is None else line[-1]


def _rise(scene: CollisionScene, q: FloatArray, z: float) -> FloatArray | None:
    """The straight vertical TCP line from ``fk(q)`` up to height ``z`` (to its own height
    when it is higher: a line of no length), configurations with ``q`` first; None when it
    cannot be followed in q's family."""
    T = scene.robot.fk(q, "tcp")
    goal = T.copy()
    goal[2, 3] = max(T[2, 3], z)
    try:
        return cartesian_line(scene.robot, q, goal)
    except DiscontinuousPath:
        return None


def upright_configuration(q: Vec6) -> FloatArray:
    """``q`` with joints 2 and 3 of ``Q_READY`` (upper arm and forearm vertical)."""
    out = np.array(q, dtype=float)
    out[1:3] = Q_READY[1:3]
    return out


def _first_hit(
    scene: CollisionScene,
    Q: FloatArray,
    opening: float,
    ignore: Collection[str],
    held_ignore: Collection[str],
) -> tuple[int, tuple[str, str]] | None:
    hits = scene.collisions(Q, opening, ignore, held_ignore)
    for i, h in enumerate(hits):
        if h:
            return i, h[0]
    return None


def joint_path(
    scene: CollisionScene,
    q_start: Vec6,
    q_goal: Vec6,
    opening: float = 0.0,
    ignore: Collection[str] = (),
    held_ignore: Collection[str] = (),
    resolution: float = PATH_JOINT_RESOLUTION,
    lift_z: float = LIFT_Z,
    lift_first: bool = False,
    safe_z: float | None = None,
) -> JointPath:
    """A collision-free joint path from ``q_start`` to ``q_goal``: the one transfer planner
    (the execution monitor's transfers, the simulated cell's camera moves).

    Tries, in order: the straight joint interpolation ("direct"); a vertical straight TCP
    line up to ``lift_z`` above the start, a joint move to the same height above the goal,
    and the vertical line down to the goal ("lifted"); the same with the arm upright (joints
    2 and 3 of ``Q_READY``) between the two raised configurations ("upright"; a vertical
    line that cannot be followed is left out). With ``lift_first`` the lifted candidate comes
    first, and with ``safe_z`` it goes through the arm upright when the joint move between
    the raised configurations would take the TCP below ``safe_z`` (a cautious transfer, away
    from where unseen parts may lie).

    Start and goal should be free configurations (an approach pose, not a grasp with the
    fingers around a part: leave that with :func:`retreat_path` first).

    Args:
        scene: the cell as it is (a held part is carried along).
        q_start, q_goal: configurations (rad), within the joint limits.
        opening: gripper opening during the move (m).
        ignore: obstacles not checked.
        held_ignore: obstacles the held part may touch (e.g. the table at a pick-up).
        resolution: largest joint step between checked configurations (rad); the vertical
            lines are interpolated to it too.
        lift_z: world height (m) of the raised TCP.
        lift_first: try the lifted candidate before the direct one.
        safe_z: lowest TCP height (m) of the first lifted candidate's joint move (``lift_first``
            only), sampled every fifth configuration; None: no such limit.

    Returns:
        The first free candidate as a :class:`JointPath`.

    Raises:
        InvalidValue: a configuration is not 6 finite angles.
        NotWithinJointLimits: the start or the goal is outside the limits.
        CollisionError: the start or the goal itself collides.
        NoFreePath: every candidate collides (each one's first collision is listed).
    """
    robot = scene.robot
    qs, qg = _six(q_start, "start configuration"), _six(q_goal, "goal configuration")
    robot.check_limits(qs)
    robot.check_limits(qg)
    ends = scene.collisions(np.array([qs, qg]), opening, ignore, held_ignore)
    for q, h in zip((qs, qg), ends, strict=True):
        if h:
            raise CollisionError(h[0][0], h[0][1], q)
    attempts: list[tuple[str, str]] = []
    lines: dict[str, FloatArray | None] = {}

    def ups() -> tuple[FloatArray | None, FloatArray | None]:
        """The vertical lines up from start and goal, interpolated to ``resolution`` (solved
        only when a via is needed)."""
        if not lines:
            for key, q in (("s", qs), ("g", qg)):
                line = _rise(scene, q, lift_z)
                lines[key] = None if line is None else interpolate_joint_path(line, resolution)
        return lines["s"], lines["g"]

    Candidate = tuple[str, list[tuple[str, FloatArray]]]

    def direct() -> Candidate:
        return "direct", [("joint", np.array([qs, qg]))]

    def lifted(limit_z: float | None = None) -> Candidate | None:
        up_s, up_g = ups()
        if up_s is None or up_g is None:
            return None
        a, b = up_s[-1], up_g[-1]
        via = np.array([a, b])
        kind = "lifted"
        if limit_z is not None:
            mid = interpolate_joint_path(via, resolution)
            if robot.fk_batch(mid[::5], "tcp")[:, 2, 3].min() < limit_z:
                via = np.array([a, upright_configuration(a), upright_configuration(b), b])
                kind = "upright"
        return kind, [("line", up_s), ("joint", via), ("line", up_g[::-1])]

    def upright() -> Candidate:
        up_s, up_g = ups()
        a = qs if up_s is None else up_s[-1]
        b = qg if up_g is None else up_g[-1]
        pieces: list[tuple[str, FloatArray]] = []
        if up_s is not None:
            pieces.append(("line", up_s))
        pieces.append(
            ("joint", np.array([a, upright_configuration(a), upright_configuration(b), b]))
        )
        if up_g is not None:
            pieces.append(("line", up_g[::-1]))
        return "upright", pieces

    candidates: list[tuple[str, Callable[[], Candidate | None]]] = [
        ("direct", direct),
        ("lifted", lifted),
        ("upright", upright),
    ]
    if lift_first:
        candidates.insert(0, ("lifted", lambda: lifted(safe_z)))
    # each candidate: its pieces, each ("joint", waypoints) or ("line", configurations),
    # joined without repeating the configuration they share
    for name, make in candidates:
        made = make()
        if made is None:
            continue
        kind, parts = made
        joint_w = np.concatenate([w for k, w in parts if k == "joint"])
        if not robot.within_limits(joint_w).all():
            attempts.append((name, "a via configuration is outside the joint limits"))
            continue
        pieces = [w if k == "line" else interpolate_joint_path(w, resolution) for k, w in parts]
        Q = np.concatenate([pieces[0], *(p[1:] for p in pieces[1:])])
        hit = _first_hit(scene, Q, opening, ignore, held_ignore)
        if hit is None:
            corners = [qs] + [w[-1] for _, w in parts]
            return JointPath(Q, np.array(corners), kind)
        i, (obj, obs) = hit
        attempts.append((name, f"{obj} collides with {obs} at step {i} of {len(Q)}"))
    raise NoFreePath(attempts)


def linear_path(
    scene: CollisionScene,
    q_start: Vec6,
    T_world_tcp_goal: Mat4,
    opening: float = 0.0,
    ignore: Collection[str] = (),
    held_ignore: Collection[str] = (),
    step: float = CARTESIAN_STEP,
    rot_step: float = CARTESIAN_ROT_STEP,
    resolution: float | None = None,
) -> FloatArray:
    """Configurations (N, 6) that move the TCP in a straight line from ``fk(q_start)`` to
    ``T_world_tcp_goal`` in ``q_start``'s configuration family (:func:`cartesian_line`), every
    one collision-checked.

    Args:
        resolution: when given (rad), the line's configurations are first interpolated so
            that no joint moves more than this between neighbours (the configurations a cell
            checks at that resolution are then the ones checked here).

    Raises:
        DiscontinuousPath: the line leaves the reach or the limits, or crosses a singularity.
        CollisionError: the first configuration on the line that collides.
    """
    qs = _six(q_start, "start configuration")
    scene.robot.check_limits(qs)
    T_goal = np.asarray(T_world_tcp_goal, dtype=float)
    if T_goal.shape != (4, 4) or not np.all(np.isfinite(T_goal)):
        raise InvalidValue("straight-line goal pose", T_goal.shape, "must be a finite 4x4")
    Q = cartesian_line(scene.robot, qs, T_goal, step, rot_step)
    if resolution is not None:
        Q = interpolate_joint_path(Q, resolution)
    hit = _first_hit(scene, Q, opening, ignore, held_ignore)
    if hit is not None:
        i, (obj, obs) = hit
        raise CollisionError(obj, obs, Q[i])
    return Q


def approach_path(
    scene: CollisionScene,
    q_approach: Vec6,
    q_target: Vec6,
    opening: float = 0.0,
    ignore: Collection[str] = (),
    held_ignore: Collection[str] = (),
    resolution: float | None = None,
) -> FloatArray:
    """The straight TCP line from the approach configuration to the target (grasp or mate)
    configuration, e.g. ``ReachResult.q_approach[i]`` -> ``q_target[i]``.

    The line is solved in ``q_approach``'s family and must end at ``q_target`` (the same
    family, the same angles), otherwise :class:`DiscontinuousPath` is raised.
    ``resolution`` as for :func:`linear_path`.
    """
    qa, qt = _six(q_approach, "approach configuration"), _six(q_target, "target configuration")
    T_target = scene.robot.fk(qt, "tcp")
    Q = linear_path(scene, qa, T_target, opening, ignore, held_ignore, resolution=resolution)
    if np.abs(Q[-1] - qt).max() > 1e-6:
        raise DiscontinuousPath(1.0, "the line ends in another configuration than the target")
    Q[-1] = qt
    return Q


def retreat_path(
    scene: CollisionScene,
    q: Vec6,
    distance: float,
    direction: Vec3 | None = None,
    opening: float = 0.0,
    ignore: Collection[str] = (),
    held_ignore: Collection[str] = (),
    resolution: float | None = None,
) -> FloatArray:
    """Move the TCP ``distance`` m in a straight line from ``fk(q)``, orientation kept.

    Args:
        direction: world direction of the move; None moves back along the approach axis
            (-z of the TCP), the reverse of :func:`approach_path`.
        resolution: as for :func:`linear_path`.
    """
    q = _six(q, "start configuration")
    if not (np.isfinite(distance) and distance >= 0):
        raise InvalidValue("retreat distance", distance, "must be a finite distance >= 0 m")
    T = scene.robot.fk(q, "tcp")
    d = -T[:3, 2] if direction is None else np.asarray(direction, dtype=float)
    n = float(np.linalg.norm(d)) if d.shape == (3,) else 0.0
    if not (n > 0 and np.isfinite(n)):
        raise InvalidValue("retreat direction", np.asarray(d).tolist(), "a nonzero 3-vector")
    goal = T.copy()
    goal[:3, 3] += distance * d / n
    return linear_path(scene, q, goal, opening, ignore, held_ignore, resolution=resolution)
