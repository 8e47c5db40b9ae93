"""The contact model of peg-in-hole mating: how far a held peg is in a hole, how far its axis
is off the hole's, and the wrench the wrist force/torque sensor reads.

Frames: the peg feature (base point, axis from the base towards the tip, radius R_p, shaft
length) is given in the peg's part frame, the hole feature (entry point, axis pointing out of
the hole, radius R_h, depth) in the other part's frame (:class:`iras.geometry.parts.MateFeature`).

Model (``docs/simulator.md``):

* depth: how far the shaft's tip is below the hole's entry plane, along the hole axis (m);
  seated at depth = shaft length, when the shoulder sits on the face around the hole;
* lateral error: the largest distance of the inserted part of the peg's axis from the hole's
  axis (at the tip and at the entry plane); the shaft fits while it is at most the clearance
  ``c = R_h - R_p``;
* the peg is in the hole's entry corridor when the axes are within
  :data:`~iras.sim.tolerances.MATE_CORRIDOR_ANGLE`, the tip is no more than
  :data:`~iras.sim.tolerances.MATE_CORRIDOR_HEIGHT` above the entry plane and its axis meets
  the opening (tip within R_h + R_p of the hole axis). There the contact model, not the
  meshes, decides: entering the hole with an error beyond ``c`` jams;
* the wrench on the tool: lateral ``K (e - c)`` against the error direction at a jam, an axial
  push back out of the hole (:data:`~iras.sim.tolerances.JAM_AXIAL_FORCE` at a jam,
  :data:`~iras.sim.tolerances.SEAT_AXIAL_FORCE` when seated), applied at the tip and moved to
  the TCP; the sensor is tared with the held part's weight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from iras.geometry.parts import MateFeature
from iras.sim.tolerances import (
    JAM_AXIAL_FORCE,
    LATERAL_STIFFNESS,
    MATE_CORRIDOR_ANGLE,
    MATE_CORRIDOR_HEIGHT,
    MATE_SEAT_TOL,
    SEAT_AXIAL_FORCE,
)
from iras.types import FloatArray, Mat4, Vec3


@dataclass(frozen=True)
class PegHoleState:
    """Where a peg is relative to a hole (world frame vectors, metres, radians).

    Attributes:
        depth: tip depth below the entry plane along the hole axis (negative: above).
        full_depth: the depth at which the peg is seated (the shaft length).
        error: lateral error of the inserted axis (at the tip when above the plane).
        error_dir: unit vector (world, perpendicular to the hole axis) of that error.
        angle: angle between the peg's insertion direction and the hole's (rad).
        clearance: R_h - R_p.
        in_corridor: the contact model governs peg-hole contact (see the module docstring).
        tip: the shaft tip (world).
        axis_out: the hole axis (world, pointing out of the hole).
    """

    depth: float
    full_depth: float
    error: float
    error_dir: Vec3
    angle: float
    clearance: float
    in_corridor: bool
    tip: Vec3
    axis_out: Vec3

    @property
    def inserted(self) -> bool:
        """The tip is below the entry plane."""
        return self.depth > 0.0

    @property
    def fits(self) -> bool:
        """The lateral error is within the clearance."""
        return self.error <= self.clearance

    @property
    def seated(self) -> bool:
        """The peg is at full depth (within MATE_SEAT_TOL)."""
        return self.depth >= self.full_depth - MATE_SEAT_TOL


def _radial(p: Vec3, entry: Vec3, a: Vec3) -> Vec3:
    r = p - entry
    return r - (r @ a) * a


def peg_hole_state(
    T_world_peg: Mat4, peg: MateFeature, T_world_hole_part: Mat4, hole: MateFeature
) -> PegHoleState:
    """The :class:`PegHoleState` of the peg feature at ``T_world_peg`` against the hole
    feature of the part at ``T_world_hole_part``."""
    Tp, Th = np.asarray(T_world_peg, dtype=float), np.asarray(T_world_hole_part, dtype=float)
    u = Tp[:3, :3] @ peg.axis
    base = Tp[:3, :3] @ peg.point + Tp[:3, 3]
    tip = base + peg.length * u
    a = Th[:3, :3] @ hole.axis
    entry = Th[:3, :3] @ hole.point + Th[:3, 3]
    depth = float(a @ (entry - tip))
    angle = math.acos(max(-1.0, min(1.0, float(-u @ a))))
    r_tip = _radial(tip, entry, a)
    if depth > 0.0:
        # the axis point at the entry plane (or the base, when the base is below it)
        du = float(-u @ a)
        s = min(peg.length, depth / du) if du > 1e-9 else peg.length
        r_top = _radial(tip - s * u, entry, a)
        r = r_tip if np.linalg.norm(r_tip) >= np.linalg.norm(r_top) else r_top
    else:
        r = r_tip
    e = float(np.linalg.norm(r))
    e_dir = r / e if e > 1e-12 else np.zeros(3)
    in_corridor = (
        angle <= MATE_CORRIDOR_ANGLE
        and depth >= -MATE_CORRIDOR_HEIGHT
        and float(np.linalg.norm(r_tip)) < hole.radius + peg.radius
    )
    return PegHoleState(
        depth=depth,
        full_depth=float(peg.length),
        error=e,
        error_dir=e_dir,
        angle=angle,
        clearance=float(hole.radius - peg.radius),
        in_corridor=bool(in_corridor),
        tip=tip,
        axis_out=a,
    )


def contact_wrench(state: PegHoleState, jammed: bool, T_world_tcp: Mat4) -> FloatArray:
    """The wrench ``(fx, fy, fz, tx, ty, tz)`` the environment exerts on the tool, in the TCP
    frame (N, N·m, torque about the TCP), for a peg in ``state``.

    Zero unless the peg is jammed (lateral wall force beyond the clearance and the axial
    push) or seated (axial push only).
    """
    F = np.zeros(3)
    if jammed:
        over = max(0.0, state.error - state.clearance)
        F = -LATERAL_STIFFNESS * over * state.error_dir + JAM_AXIAL_FORCE * state.axis_out
    elif state.seated and state.in_corridor:
        F = SEAT_AXIAL_FORCE * state.axis_out
    T = np.asarray(T_world_tcp, dtype=float)
    tau = np.cross(state.tip - T[:3, 3], F)
    R = T[:3, :3]
    return np.concatenate([R.T @ F, R.T @ tau])
