"""A held peg against its partner's hole in the simulated cell: which mate joins two part
instances, the contact along a motion (where the arm stops, jams, refusals at the seat and
outside the entry corridor), and the wrist force/torque sensor that reads the contact.

The contact model itself (depth, lateral error, corridor, wrench) is :mod:`iras.sim.contact`;
this module applies it to the cell's state (:class:`~iras.sim.state.SimState`). The jam fault
(:class:`~iras.sim.faults.FaultRates` ``jam``) is drawn here, per mating motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import fcl
import numpy as np

from iras.errors import InvalidValue
from iras.geometry.parts import MateFeature, PartModel
from iras.interfaces.errors import PathRefused
from iras.sim.contact import PegHoleState, contact_wrench, peg_hole_state
from iras.sim.meshes import MESHES
from iras.sim.tolerances import (
    FT_FORCE_NOISE,
    FT_TORQUE_NOISE,
    JAM_AXIAL_FORCE,
    JAM_CORRIDOR_CLEARANCES,
    MATE_SEAT_TOL,
)
from iras.types import FloatArray, Mat4

if TYPE_CHECKING:
    from iras.sim.state import SimState


@dataclass(frozen=True)
class Mating:
    """A held part's peg feature against a partner's hole feature."""

    mate_id: str
    partner: str
    peg: MateFeature
    hole: MateFeature


def matings(parts: dict[str, PartModel], held: str, partner: str) -> list[Mating]:
    """Every mate of instance ``held``'s peg with instance ``partner``'s holes."""
    p, o = parts[held], parts[partner]
    out = []
    for mate_id, m in p.mates.items():
        if m.other_part == o.name and m.other_feature in o.mate_features:
            out.append(
                Mating(
                    mate_id, partner, p.mate_features[m.feature], o.mate_features[m.other_feature]
                )
            )
    return out


def mating_for(parts: dict[str, PartModel], held: str, partner: str) -> Mating:
    """The first mate of ``held`` with ``partner``.

    Raises:
        InvalidValue: no mate joins the two parts.
    """
    found = matings(parts, held, partner)
    if not found:
        raise InvalidValue("mate", (held, partner), "no mate joins these parts")
    return found[0]


def mating_of(s: SimState, part: str, T: Mat4 | None = None) -> Mating | None:
    """The mate of ``part`` whose hole is nearest its peg tip with the part at ``T`` (where
    it is when None), or None."""
    best, best_d = None, math.inf
    T = s.w.T_world_part[part] if T is None else T
    for other in s.parts:
        if other == part:
            continue
        for m in matings(s.parts, part, other):
            tip = T[:3, :3] @ (m.peg.point + m.peg.length * m.peg.axis) + T[:3, 3]
            To = s.w.T_world_part[other]
            entry = To[:3, :3] @ m.hole.point + To[:3, 3]
            d = float(np.linalg.norm(tip - entry))
            if d < best_d:
                best, best_d = m, d
    return best


def check_mating(
    s: SimState, held: str, Q: FloatArray, m: Mating
) -> tuple[int, float | None, list[PegHoleState]]:
    """Peg-hole contact of the held part ``held`` along ``Q``: (index where the arm stops,
    axial force of a jam or None, states along Q). Refuses (``PathRefused``, logged)
    collisions of the held part with the partner outside the corridor and pushes past the
    seat; draws the jam fault of a mating motion."""
    w = s.w
    assert w.T_tcp_held is not None  # a held part has its pose in the grasp
    T_tcp = s.robot.fk_batch(Q, "tcp")
    T_peg = T_tcp @ w.T_tcp_held
    T_hole = w.T_world_part[m.partner]
    states = [peg_hole_state(T, m.peg, T_hole, m.hole) for T in T_peg]
    hmesh, pmesh = s.parts[held].mesh, s.parts[m.partner].mesh
    ph = MESHES.obj(pmesh, T_hole)
    hobj = fcl.CollisionObject(MESHES.bvh(hmesh), fcl.Transform())
    lo_p, hi_p = MESHES.aabb(pmesh, T_hole)
    lo_h, hi_h = MESHES.aabbs(hmesh, T_peg)
    near = np.all(lo_h <= hi_p, axis=1) & np.all(hi_h >= lo_p, axis=1)
    for i, st in enumerate(states):
        if st.in_corridor:
            if st.depth > st.full_depth + MATE_SEAT_TOL:
                s.refuse_move(
                    PathRefused(
                        i,
                        f"the shoulder of {held} would be pushed "
                        f"{(st.depth - st.full_depth) * 1000:.1f} mm past its seat in "
                        f"{m.partner}",
                        Q[i],
                        "collision",
                        link=f"held/{held}",
                        obstacle=f"part/{m.partner}",
                    )
                )
            continue
        if near[i]:
            hobj.setTransform(fcl.Transform(T_peg[i][:3, :3], T_peg[i][:3, 3]))
            if fcl.collide(hobj, ph, fcl.CollisionRequest(), fcl.CollisionResult()):
                s.refuse_move(
                    PathRefused(
                        i,
                        f"held/{held} collides with part/{m.partner}",
                        Q[i],
                        "collision",
                        link=f"held/{held}",
                        obstacle=f"part/{m.partner}",
                    )
                )
    depth0 = states[0].depth
    for i, st in enumerate(states):
        if st.in_corridor and st.inserted and not st.fits:
            stop = max(0, i - 1)
            s.log(
                "jam",
                part=held,
                partner=m.partner,
                cause="lateral error",
                error=st.error,
                clearance=st.clearance,
                depth=max(0.0, states[stop].depth),
            )
            return stop, JAM_AXIAL_FORCE, states
    # a jam fault needs a mating motion: the peg pushed in along the hole's axis while in
    # its entry corridor, close to the axis (not just any descent while the hole's part
    # is in the cell, e.g. a putdown on the table)
    mating_idx = [
        i
        for i, st in enumerate(states)
        if st.in_corridor and st.error <= JAM_CORRIDOR_CLEARANCES * st.clearance
    ]
    deepest = max((states[i].depth for i in mating_idx), default=-math.inf)
    entering = s.faults.jam > 0 and deepest > max(depth0, 0.0) + 1e-3
    if entering and s.rng_fault.random() < s.faults.jam:
        target = max(depth0, 0.0) + float(s.rng_fault.uniform(0.2, 0.8)) * (
            deepest - max(depth0, 0.0)
        )
        stop = next(i for i in mating_idx if states[i].depth >= target)
        s.log(
            "jam",
            part=held,
            partner=m.partner,
            cause="fault",
            depth=states[stop].depth,
            fault="jam",
        )
        return stop, JAM_AXIAL_FORCE, states
    return len(Q) - 1, None, states


def read_force_torque(s: SimState) -> FloatArray:
    """The wrist wrench ``(fx, fy, fz, tx, ty, tz)`` on the tool in the TCP frame (N, N·m),
    from the contact model (zero away from contact), with sensor noise."""
    wrench = np.zeros(6)
    if s.contact is not None and s.w.held is not None:
        st, jammed = s.contact
        wrench = contact_wrench(st, jammed, s.T_world_tcp())
    noise = np.concatenate(
        [
            s.rng_noise.normal(0.0, FT_FORCE_NOISE, 3),
            s.rng_noise.normal(0.0, FT_TORQUE_NOISE, 3),
        ]
    )
    return wrench + noise


__all__ = ["Mating", "check_mating", "mating_for", "mating_of", "matings", "read_force_torque"]
