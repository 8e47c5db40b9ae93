"""The simulator's own checks of an episode, independent of the checks ``move`` made:
:func:`violations` (every executed motion re-checked in a collision scene of its own, the
joint limits, the held peg against its partner's hole, double grasps, the final state) and
:func:`mate_error` (a held part against the mate transform MateTM).

Every executed motion is kept as a :class:`MotionRecord` (by :func:`iras.sim.arm.move`):
the configurations the arm went through and the scene it moved in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from iras.errors import InvalidValue, UnknownPart
from iras.geometry.mates import mate_alternatives
from iras.geometry.stable_poses import part_symmetries
from iras.geometry.transforms import invert, make_transform, rotation_angle
from iras.kinematics.collision import CollisionScene
from iras.kinematics.motion import densify
from iras.sim.contact import peg_hole_state
from iras.sim.mating import mating_for, matings
from iras.sim.meshes import MESHES
from iras.sim.resting import lowest_z
from iras.sim.state import update_held, update_scene
from iras.sim.tolerances import MATE_SEAT_TOL, PATH_RESOLUTION
from iras.types import FloatArray, Mat4

if TYPE_CHECKING:
    from iras.sim.state import SimState


@dataclass
class MotionRecord:
    """One executed motion, for the episode checks: the configurations the arm went through
    and the scene it moved in."""

    Q: FloatArray
    opening: float
    held: str | None
    T_tcp_held: Mat4 | None
    parts: dict[str, Mat4]
    fixture_openings: dict[str, float]
    partner: str | None
    held_mesh: Any = None


def violations(s: SimState) -> list[str]:
    """Independent checks of the whole episode; an empty list means clean (see
    :meth:`iras.sim.cell.KinematicCell.violations`)."""
    out: list[str] = list(s.double_grasps)
    if not s.records:
        return out + final_state_problems(s)
    scene = CollisionScene(s.robot, s.cell)
    placed: dict[Any, Any] = {}
    for k, rec in enumerate(s.records):
        Q = densify(rec.Q, PATH_RESOLUTION)
        bad = np.logical_not(s.robot.within_limits(Q))
        if bad.any():
            i = int(np.argmax(bad))
            out.append(
                f"motion {k}: configuration {i} is outside the joint limits: "
                f"{np.round(Q[i], 4).tolist()}"
            )
        update_scene(scene, s.parts, rec.parts, rec.fixture_openings, placed)
        update_held(scene, rec.held, rec.held_mesh, rec.T_tcp_held)
        held_ignore = (f"part/{rec.partner}",) if rec.partner else ()
        hits = scene.collisions(Q, rec.opening, held_ignore=held_ignore)
        for i, h in enumerate(hits):
            if h:
                out.append(
                    f"motion {k}: {h[0][0]} collides with {h[0][1]} at "
                    f"q = {np.round(Q[i], 4).tolist()}"
                )
                break
        if rec.partner and rec.held and rec.T_tcp_held is not None:
            out += _mating_problems(s, k, rec, Q, rec.held, rec.partner, rec.T_tcp_held)
    return out + final_state_problems(s)


def _mating_problems(
    s: SimState, k: int, rec: MotionRecord, Q: FloatArray, held: str, partner: str, T_tcp_held
) -> list[str]:
    """The first problem of the held peg against its partner along motion ``k`` (or none)."""
    m = mating_for(s.parts, held, partner)
    T_peg = s.robot.fk_batch(Q, "tcp") @ T_tcp_held
    T_hole = rec.parts[partner]
    hmesh, pmesh = s.parts[held].mesh, s.parts[partner].mesh
    lo_p, hi_p = MESHES.aabb(pmesh, T_hole)
    lo_h, hi_h = MESHES.aabbs(hmesh, T_peg)
    near = np.all(lo_h <= hi_p, axis=1) & np.all(hi_h >= lo_p, axis=1)
    for i in np.flatnonzero(near).tolist():
        T = T_peg[i]
        st = peg_hole_state(T, m.peg, T_hole, m.hole)
        if (
            st.inserted
            and st.in_corridor
            and (st.error > st.clearance + 1e-9 or st.depth > st.full_depth + MATE_SEAT_TOL)
        ):
            return [
                f"motion {k}: {held} pressed into the wall or floor of "
                f"{partner}'s hole (error {st.error * 1000:.2f} mm, "
                f"depth {st.depth * 1000:.2f} mm)"
            ]
        if not st.in_corridor and MESHES.collide(hmesh, T, pmesh, T_hole):
            return [
                f"motion {k}: {held} collides with {partner} at q = {np.round(Q[i], 4).tolist()}"
            ]
    return []


def final_state_problems(s: SimState) -> list[str]:
    """At the end: a free part reaching below the table top, two free parts (not mated to
    each other) interpenetrating."""
    w = s.w
    out = []
    free = [n for n in s.parts if n != w.held and not s.lost(n)]
    for n in free:
        z = lowest_z(s.parts[n], w.T_world_part[n])
        if z < -1e-4:
            out.append(f"{n} reaches {-z * 1000:.2f} mm below the table top")
    for i, a in enumerate(free):
        for b in free[i + 1 :]:
            if w.mated.get(a) == b or w.mated.get(b) == a:
                continue
            if MESHES.collide(
                s.parts[a].mesh, w.T_world_part[a], s.parts[b].mesh, w.T_world_part[b]
            ):
                out.append(f"{a} and {b} interpenetrate")
    return out


def mate_error(
    s: SimState, held_part: str, other_part: str, mate_id: str | None = None
) -> tuple[float, float]:
    """Position error (m) and angle error (rad) of ``held_part`` against the mate transform
    relative to ``other_part`` (see :meth:`iras.sim.cell.KinematicCell.mate_error`).

    Raises:
        UnknownPart: a part not in the cell.
        InvalidValue: no mate joins the two parts (or ``mate_id`` does not).
    """
    for n in (held_part, other_part):
        if n not in s.parts:
            raise UnknownPart(n, list(s.parts))
    p = s.parts[held_part]
    ids = [m.mate_id for m in matings(s.parts, held_part, other_part)]
    if mate_id is None:
        if not ids:
            raise InvalidValue("mate", (held_part, other_part), "no mate joins these parts")
        mate_id = ids[0]
    elif mate_id not in ids:
        raise InvalidValue("mate", mate_id, f"does not join {held_part} to {other_part}")
    T_act = invert(s.w.T_world_part[other_part]) @ s.w.T_world_part[held_part]
    c = p.center_mass
    best = (math.inf, math.inf)
    for alt in mate_alternatives(mate_id):
        T_exp = alt.T_other_part
        for S in part_symmetries(p):
            S_hat = make_transform(S, c - S @ c)
            Ta = T_act @ invert(S_hat)
            pe = float(np.linalg.norm(Ta[:3, 3] - T_exp[:3, 3]))
            ae = rotation_angle(T_exp[:3, :3].T @ Ta[:3, :3])
            if pe + ae * 0.01 < best[0] + best[1] * 0.01:
                best = (pe, ae)
    return best


__all__ = ["MotionRecord", "final_state_problems", "mate_error", "violations"]
