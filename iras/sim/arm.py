"""The arm of the simulated cell: ``move`` — the checks of a joint-space path before anything
moves (input, joint limits, a clamped held part, collisions at PATH_RESOLUTION in kinematics'
:class:`~iras.kinematics.collision.CollisionScene`, a held peg against its partner's hole) —
and the execution of a checked path (the held part follows, a pending slip drops it, bumps,
fixture and mate bookkeeping, the clock, the motion record of the episode checks).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from iras.interfaces.errors import MatingJammed, PathRefused
from iras.kinematics.errors import NotWithinJointLimits
from iras.kinematics.model import JOINT_NAMES
from iras.kinematics.motion import densify
from iras.sim.bumps import bump, bump_candidates
from iras.sim.checks import MotionRecord
from iras.sim.contact import PegHoleState, peg_hole_state
from iras.sim.fixtures import between_jaws
from iras.sim.mating import Mating, check_mating, mating_for, mating_of
from iras.sim.table import let_fall
from iras.sim.tolerances import (
    JAW_CLOSED,
    JOINT_SPEED,
    PATH_RESOLUTION,
    SAME_CONFIG_TOL,
    SLIP_LIFT_HEIGHT,
)
from iras.types import FloatArray, JointBatch

if TYPE_CHECKING:
    from iras.sim.state import SimState


def move(s: SimState, path: JointBatch) -> None:
    """Check the path ``path`` (N, 6) from the arm's configuration and carry it out (see
    :meth:`iras.sim.cell.KinematicCell.move`).

    Raises:
        PathRefused: kind "input", "limit", "clamped" or "collision" (logged).
        MatingJammed: the held peg jammed entering the hole; the arm stopped at the contact.
    """
    try:
        P = np.atleast_2d(np.asarray(path, dtype=float))
    except (TypeError, ValueError):
        s.refuse_move(PathRefused(0, "the path is not an array of numbers", (), kind="input"))
    if P.ndim != 2 or P.shape[1] != 6 or len(P) == 0 or not np.all(np.isfinite(P)):
        s.refuse_move(
            PathRefused(
                0, f"the path must be (N, 6) finite angles, got shape {P.shape}", (), "input"
            )
        )
    robot = s.robot
    for i, wp in enumerate(P):
        try:
            robot.check_limits(wp)
        except NotWithinJointLimits as e:
            j = JOINT_NAMES.index(e.joint)
            s.refuse_move(
                PathRefused(
                    i,
                    str(e),
                    wp,
                    kind="limit",
                    joint=e.joint,
                    limits=(float(robot.lower[j]), float(robot.upper[j])),
                )
            )
    q0 = s.w.q
    if np.max(np.abs(P[0] - q0)) <= SAME_CONFIG_TOL:
        P = P[1:]
    waypoints = np.vstack([q0[None], P])
    Q = densify(waypoints, PATH_RESOLUTION)
    w = s.w
    if w.held is not None:
        fx = w.fixture_of(w.held)
        if fx is not None and w.clamped[fx] and np.max(np.abs(Q - q0)) > SAME_CONFIG_TOL:
            s.refuse_move(
                PathRefused(1, f"the held part {w.held} is clamped in the {fx}", Q[1], "clamped")
            )
    mating = None
    if w.held is not None:
        assert w.T_tcp_held is not None  # a held part has its pose in the grasp
        T_end = robot.fk(Q[-1], "tcp") @ w.T_tcp_held
        mating = mating_of(s, w.held, T_end)
    held_ignore = (f"part/{mating.partner}",) if mating is not None else ()
    hits = s.scene.collisions(Q, w.gripper_opening, held_ignore=held_ignore)
    for i, h in enumerate(hits):
        if h:
            link, obstacle = h[0]
            s.refuse_move(
                PathRefused(
                    i,
                    f"{link} collides with {obstacle}",
                    Q[i],
                    "collision",
                    link=link,
                    obstacle=obstacle,
                )
            )
    stop, jam = len(Q) - 1, None
    states: list[PegHoleState] | None = None
    if mating is not None:
        stop, jam, states = check_mating(s, cast(str, w.held), Q, mating)
    execute(s, Q[: stop + 1], mating, states, jam)
    if jam is not None and mating is not None and states is not None:
        st = states[stop]
        raise MatingJammed(cast(str, w.held), mating.partner, max(0.0, st.depth), jam)


def execute(
    s: SimState,
    Q: FloatArray,
    mating: Mating | None,
    states: list[PegHoleState] | None,
    jam: float | None,
) -> None:
    """Carry out a checked motion: the arm goes through ``Q``; the held part follows; a
    pending slip drops the part; bumps; fixture and mate bookkeeping."""
    w = s.w
    T_tcp = s.robot.fk_batch(Q, "tcp")
    s.records.append(
        MotionRecord(
            Q=Q.copy(),
            opening=w.gripper_opening,
            held=w.held,
            T_tcp_held=None if w.T_tcp_held is None else w.T_tcp_held.copy(),
            parts={n: T.copy() for n, T in s.obstacle_parts().items()},
            fixture_openings=dict(s.fixture_open),
            partner=mating.partner if mating is not None else None,
            held_mesh=s.held_mesh() if w.held is not None else None,
        )
    )
    duration = float(np.sum(np.max(np.abs(np.diff(Q, axis=0)), axis=1))) / JOINT_SPEED
    slip_at = None
    if w.held is not None and s.slip_pending is not None:
        rise = T_tcp[:, 2, 3] - s.slip_pending
        above = np.flatnonzero(rise > SLIP_LIFT_HEIGHT)
        if len(above):
            slip_at = int(above[0])
    bumped = bump_candidates(s, Q, T_tcp)
    s.t += duration
    w.q = Q[-1].copy()
    s.log(
        "move",
        n_points=len(Q),
        q_end=[float(v) for v in w.q],
        duration=duration,
        held=w.held,
    )
    if w.held is not None:
        part = w.held
        assert w.T_tcp_held is not None  # a held part has its pose in the grasp
        riders = s.riders(part)
        if slip_at is not None:
            T_drop = T_tcp[slip_at] @ w.T_tcp_held
            w.T_world_part[part] = T_drop
            s.move_riders(part, riders)
            w.held, w.T_tcp_held = None, None
            w.gripper_opening = JAW_CLOSED
            s.slip_pending = None
            s.log(
                "slip",
                part=part,
                while_="lifting",
                fault="slip",
                tcp_z=float(T_tcp[slip_at][2, 3]),
            )
            s.sync_scene()
            let_fall(s, part, T_drop)
        else:
            w.T_world_part[part] = T_tcp[-1] @ w.T_tcp_held
            s.move_riders(part, riders)
            leave_fixture_and_mate(s, part)
    for name in bumped:
        bump(s, name)
    s.contact = None
    if mating is not None and w.held is not None and states is not None:
        st = states[len(Q) - 1]
        if st.in_corridor and (st.inserted or jam is not None):
            s.contact = (st, jam is not None)
    s.sync_scene()


def leave_fixture_and_mate(s: SimState, part: str) -> None:
    """After a move of held ``part``: it left its fixture or mate if it is no longer there."""
    w = s.w
    fx = w.fixture_of(part)
    if fx is not None and between_jaws(s, fx, part, w.T_world_part[part]) is None:
        w.fixture_part[fx] = None
        s.log("left_fixture", part=part, fixture=fx)
    partner = w.mated.get(part)
    if partner is not None:
        m = mating_for(s.parts, part, partner)
        st = peg_hole_state(w.T_world_part[part], m.peg, w.T_world_part[partner], m.hole)
        if not st.inserted:
            del w.mated[part]
            s.log("unmated", part=part, partner=partner)


__all__ = ["execute", "leave_fixture_and_mate", "move"]
