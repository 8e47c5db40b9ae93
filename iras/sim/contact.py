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

A rect peg (``rect_peg`` in a ``rect_hole``, :func:`rect_peg_hole_state`) is modelled alike,
with the rectangle in place of the circle: its section ``wx`` × ``wy``, turned by the twist φ
between the peg's ``x_axis`` and the hole's (seen along the hole axis), spans
``ex = |cos φ| wx + |sin φ| wy`` and ``ey = |sin φ| wx + |cos φ| wy`` along the hole's x and
y; at the tip and at the entry plane its offset ``(dx, dy)`` from the hole axis must stay
within ``((Wx - ex) / 2, (Wy - ey) / 2)`` per axis. So the peg fits while its lateral error
per axis is within the clearance per axis, shrunk by its rotation error about the axis, and
that rotation error is within the angular clearance the sizes allow
(:func:`iras.geometry.mates.rect_angular_clearance`); it jams otherwise. Its state's
``clearance`` is the smaller per-axis clearance at the nearest aligned orientation the peg
fits in, and its ``error`` that clearance plus the larger per-axis excess, so that ``fits``
(``error <= clearance``), the jam's lateral force and the checks read it as a round one's.
The round model is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from iras.geometry.mates import rect_angular_clearance, rect_clearances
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


@dataclass(frozen=True)
class RectPegHoleState(PegHoleState):
    """A :class:`PegHoleState` of a rect peg in a rect hole (see the module docstring).

    Attributes:
        lateral: the offsets ``(dx, dy)`` (m) of the peg's axis from the hole's along the
            hole's x and y axes, at the point (tip or entry plane) with the larger excess.
        twist: the rotation error (rad) about the hole axis: the twist of the peg's
            ``x_axis`` from the nearest aligned orientation (a quarter turn multiple) the
            peg fits in.
        clearances: the per-axis clearances (m) at the actual twist (negative: the turned
            section is wider than the hole there).
        angular_clearance: the twist (rad) a centred peg may have at that orientation
            before it touches the walls.
    """

    lateral: tuple[float, float] = (0.0, 0.0)
    twist: float = 0.0
    clearances: tuple[float, float] = (0.0, 0.0)
    angular_clearance: float = 0.0


def _radial(p: Vec3, entry: Vec3, a: Vec3) -> Vec3:
    r = p - entry
    return r - (r @ a) * a


def peg_hole_state(
    T_world_peg: Mat4, peg: MateFeature, T_world_hole_part: Mat4, hole: MateFeature
) -> PegHoleState:
    """The :class:`PegHoleState` of the peg feature at ``T_world_peg`` against the hole
    feature of the part at ``T_world_hole_part`` (a :class:`RectPegHoleState` for a rect
    peg, :func:`rect_peg_hole_state`)."""
    if peg.kind == "rect_peg":
        return rect_peg_hole_state(T_world_peg, peg, T_world_hole_part, hole)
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


def rect_peg_hole_state(
    T_world_peg: Mat4, peg: MateFeature, T_world_hole_part: Mat4, hole: MateFeature
) -> RectPegHoleState:
    """The :class:`RectPegHoleState` of the rect peg feature at ``T_world_peg`` against the
    rect hole feature of the part at ``T_world_hole_part`` (see the module docstring)."""
    Tp, Th = np.asarray(T_world_peg, dtype=float), np.asarray(T_world_hole_part, dtype=float)
    u = Tp[:3, :3] @ peg.axis
    base = Tp[:3, :3] @ peg.point + Tp[:3, 3]
    tip = base + peg.length * u
    a = Th[:3, :3] @ hole.axis
    hx = Th[:3, :3] @ hole.x_axis
    hy = np.cross(a, hx)
    entry = Th[:3, :3] @ hole.point + Th[:3, 3]
    depth = float(a @ (entry - tip))
    angle = math.acos(max(-1.0, min(1.0, float(-u @ a))))
    px = Tp[:3, :3] @ peg.x_axis
    phi = math.atan2(float(px @ hy), float(px @ hx))
    # the nearest aligned orientation (a quarter-turn multiple) the centred peg fits in
    quarters = sorted(range(-2, 3), key=lambda k: abs(phi - k * math.pi / 2.0))
    fitting = [
        k for k in quarters if min(rect_clearances(peg.size, hole.size, k * math.pi / 2)) > 0
    ]
    ref = (fitting or quarters)[0] * math.pi / 2.0
    c_ref = max(0.0, min(rect_clearances(peg.size, hole.size, ref)))
    cx, cy = rect_clearances(peg.size, hole.size, phi)
    r_tip = _radial(tip, entry, a)
    points = [r_tip]
    if depth > 0.0:
        du = float(-u @ a)
        s = min(peg.length, depth / du) if du > 1e-9 else peg.length
        points.append(_radial(tip - s * u, entry, a))
    worst = None
    for r in points:
        d = (float(r @ hx), float(r @ hy))
        gx, gy = abs(d[0]) - cx, abs(d[1]) - cy
        g = max(gx, gy)
        if worst is None or g > worst[0]:
            axis_dir = hx if gx >= gy else hy
            comp = d[0] if gx >= gy else d[1]
            worst = (g, d, math.copysign(1.0, comp) * axis_dir if comp != 0.0 else np.zeros(3))
    excess, lateral, e_dir = worst
    in_corridor = (
        angle <= MATE_CORRIDOR_ANGLE
        and depth >= -MATE_CORRIDOR_HEIGHT
        and float(np.linalg.norm(r_tip)) < hole.radius + peg.radius
    )
    return RectPegHoleState(
        depth=depth,
        full_depth=float(peg.length),
        error=max(0.0, c_ref + excess),
        error_dir=e_dir,
        angle=angle,
        clearance=c_ref,
        in_corridor=bool(in_corridor),
        tip=tip,
        axis_out=a,
        lateral=lateral,
        twist=float(math.remainder(phi - ref, 2.0 * math.pi)),
        clearances=(cx, cy),
        angular_clearance=rect_angular_clearance(peg.size, hole.size, ref),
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
