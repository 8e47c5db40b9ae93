"""The parallel-jaw gripper of the simulated cell: ``open_gripper`` (fingers pushing loose
parts aside or blocked; letting a held part go into a fixture, a mate or onto the table),
``close_gripper`` (the jaws stop on the parts between the pads; grasp, double grasps, the slip
fault) and the jaw-width sensor with its noise. See ``docs/simulator.md``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from iras.geometry.transforms import invert
from iras.interfaces.errors import GripperBlocked, GripperRefused
from iras.sim import footprint as fp
from iras.sim.checks import mate_error
from iras.sim.contact import peg_hole_state
from iras.sim.fixtures import between_jaws
from iras.sim.mating import mating_of
from iras.sim.meshes import MESHES
from iras.sim.noise import T_tcp_grasp_error, clip_grasp_shift, grasp_error
from iras.sim.table import arm_hits_part, free_spot, let_fall
from iras.sim.tolerances import GRIPPER_TIME, JAW_CLOSED, JAW_WIDTH_NOISE, MATE_HOLD_DEPTH
from iras.types import Mat4

if TYPE_CHECKING:
    from iras.sim.state import SimState


def measure(s: SimState, width: float) -> float:
    """The jaw-width sensor's reading of ``width`` (m; Gaussian noise JAW_WIDTH_NOISE)."""
    return float(max(0.0, width + s.rng_noise.normal(0.0, JAW_WIDTH_NOISE)))


def open_gripper(s: SimState, opening: float | None = None) -> float:
    """Open the jaws to ``opening`` (m; fully when None) and return the measured opening (see
    :meth:`iras.sim.cell.KinematicCell.open_gripper`).

    Raises:
        GripperRefused: ``opening`` outside [0, max_opening].
        GripperBlocked: a finger would hit an obstacle.
    """
    w = s.w
    max_opening = s.max_opening
    target = max_opening if opening is None else opening
    if (
        not isinstance(target, int | float)
        or not math.isfinite(target)
        or not (0.0 <= target <= max_opening + 1e-12)
    ):
        s.log("gripper_refused", opening=str(target))
        raise GripperRefused(
            float(target) if isinstance(target, int | float) else math.nan, max_opening
        )
    target = float(min(target, max_opening))
    if w.held is not None and target <= w.gripper_opening + 1e-9:
        # the held part stops the jaws: nothing changes
        s.t += GRIPPER_TIME
        s.log("open", opening=w.gripper_opening, held=w.held, blocked_by=w.held)
        return measure(s, w.gripper_opening)
    held = w.held
    ignore = (f"part/{held}",) if held else ()
    sc = s.scene
    if held is not None:
        sc.release()
    changed = abs(target - w.gripper_opening) > 1e-12
    hits = sc.collisions(w.q, target, ignore=ignore, first_only=False)[0] if changed else []
    hits = [h for h in hits if h[0].startswith("gripper/")]
    if held is not None:
        assert w.T_tcp_held is not None  # a held part has its pose in the grasp
        sc.hold(held, s.held_mesh(), w.T_tcp_held)
    # opening fingers push loose parts lying on the table aside; anything else blocks them
    opening_up = target > w.gripper_opening
    pushed: dict[str, Mat4] = {}
    blocked = None
    for link, obstacle in hits:
        name = obstacle[len("part/") :] if obstacle.startswith("part/") else None
        if name in pushed:
            continue
        if not (opening_up and name is not None and w.resting_class.get(name)):
            blocked = (link, obstacle)
            break
        assert name is not None
        before = w.gripper_opening
        w.gripper_opening = target
        others = {n: T for n, T in s.obstacle_parts().items() if n != name and n != held}
        others.update(pushed)
        T_new = free_spot(s, name, w.T_world_part[name], others)
        w.gripper_opening = before
        if T_new is None:
            blocked = (link, obstacle)
            break
        pushed[name] = T_new
    if blocked is not None:
        s.log("gripper_refused", opening=target, link=blocked[0], obstacle=blocked[1])
        raise GripperBlocked(target, blocked[0], blocked[1])
    s.t += GRIPPER_TIME
    for name, T_new in pushed.items():
        shift = float(np.linalg.norm(T_new[:3, 3] - w.T_world_part[name][:3, 3]))
        w.T_world_part[name] = T_new
        s.log("pushed", part=name, by="opening jaws", shift=shift)
    w.gripper_opening = target
    s.log("open", opening=target)
    if held is not None:
        release(s, held)
    s.contact = None
    s.sync_scene()
    return measure(s, target)


def release(s: SimState, part: str) -> None:
    """The jaws let go of the held ``part``: it stays in a fixture when it rests between its
    jaws on the base plate, stays mated when its peg is at least MATE_HOLD_DEPTH in the hole
    within the clearance (it slides down onto its seat), else it drops onto the table."""
    w = s.w
    T = w.T_world_part[part]
    riders = s.riders(part)
    w.held, w.T_tcp_held = None, None
    s.slip_pending = None
    fx = w.fixture_of(part) or next(
        (f for f in s.cell.fixtures if between_jaws(s, f, part, T) is not None), None
    )
    if fx is not None and w.fixture_part.get(fx) in (None, part):
        T_rest = between_jaws(s, fx, part, T)
        if T_rest is not None:
            w.fixture_part[fx] = part
            w.T_world_part[part] = T_rest
            w.resting_class[part] = None
            s.move_riders(part, riders)
            s.log("release", part=part, into="fixture", fixture=fx)
            return
    m = mating_of(s, part)
    if m is not None:
        st = peg_hole_state(T, m.peg, w.T_world_part[m.partner], m.hole)
        if st.in_corridor and st.depth >= MATE_HOLD_DEPTH and st.fits:
            slide = (st.full_depth - st.depth) * -st.axis_out
            T_rest = T.copy()
            T_rest[:3, 3] += slide
            w.T_world_part[part] = T_rest
            w.mated[part] = m.partner
            w.resting_class[part] = None
            s.move_riders(part, riders)
            pe, ae = mate_error(s, part, m.partner, m.mate_id)
            s.log(
                "release",
                part=part,
                into="mate",
                partner=m.partner,
                position_error=pe,
                angle_error=ae,
            )
            return
    let_fall(s, part, T)


def close_gripper(s: SimState) -> float:
    """Close the jaws until they stop; returns the measured width (m) (see
    :meth:`iras.sim.cell.KinematicCell.close_gripper`)."""
    w = s.w
    s.t += GRIPPER_TIME
    if w.held is not None:
        s.log("close", width=w.gripper_opening, held=w.held)
        return measure(s, w.gripper_opening)
    T_tcp = s.T_world_tcp()
    found = []
    for name in sorted(s.obstacle_parts()):
        ext = extent_between_pads(s, name, T_tcp)
        if ext is not None:
            found.append((name, ext))
    if not found:
        w.gripper_opening = JAW_CLOSED
        s.log("close", width=JAW_CLOSED, held=None)
        s.sync_scene()
        return measure(s, JAW_CLOSED)
    # the jaws stop on the outermost points: the parts they touch are those reaching
    # the extent of everything between them
    lo = min(e[0] for _, e in found)
    hi = max(e[1] for _, e in found)
    touched = [(n, e) for n, e in found if e[0] <= lo + 1e-4 or e[1] >= hi - 1e-4]
    if len(touched) > 1:
        names = [n for n, _ in touched]
        s.double_grasps.append(
            f"the gripper closed on {len(names)} parts at once: {', '.join(names)} "
            f"(t = {s.t:.2f} s)"
        )
        s.log("double_grasp", parts=names)
    name, _ = max(touched, key=lambda f: f[1][1] - f[1][0])
    ymin, ymax = lo, hi
    width = ymax - ymin
    if s.faults.slip > 0 and s.rng_fault.random() < s.faults.slip:
        if s.rng_fault.random() < 0.5:
            # the part squirts out of the closing jaws onto the nearest spot free of the
            # fingers, open or closed
            T0 = w.T_world_part[name]
            others = {n: T for n, T in s.obstacle_parts().items() if n != name}
            w.gripper_opening = s.max_opening
            T1 = free_spot(s, name, T0, others)
            w.gripper_opening = JAW_CLOSED
            if T1 is not None and arm_hits_part(s, name, T1) is not None:
                T1 = free_spot(s, name, T1, others)
            if T1 is not None:
                w.T_world_part[name] = T1
            s.log(
                "slip",
                part=name,
                while_="closing",
                fault="slip",
                pushed=0.0 if T1 is None else float(np.linalg.norm(T1[:3, 3] - T0[:3, 3])),
            )
            s.sync_scene()
            return measure(s, JAW_CLOSED)
        s.slip_pending = float(T_tcp[2, 3])
    else:
        s.slip_pending = None
    # the fingers centre the part between them; a part resting on the table is not pushed
    # into it by a closing axis that points downwards: it slides along the table instead
    shift = -(ymin + ymax) / 2.0 * T_tcp[:3, 1]
    if shift[2] < 0.0 and w.resting_class.get(name) is not None:
        shift = shift.copy()
        shift[2] = 0.0
    T_part = w.T_world_part[name].copy()
    T_part[:3, 3] += shift
    extra: dict[str, float] = {}
    if s.noise.grasp_shift_m > 0.0 or s.noise.grasp_turn_rad > 0.0:
        T_part, extra = grasp_noise(s, name, T_tcp, T_part)
    w.T_world_part[name] = T_part
    w.held = name
    w.T_tcp_held = invert(T_tcp) @ T_part
    w.gripper_opening = width
    w.resting_class[name] = None
    s.log("grasp", part=name, width=width, centring=float(np.linalg.norm(shift)), **extra)
    s.sync_scene()
    return measure(s, width)


def grasp_noise(s: SimState, name: str, T_tcp: Mat4, T_part: Mat4) -> tuple[Mat4, dict[str, float]]:
    """The part's pose after the grasp's own error (the cell's ``NoiseSpec``): after the
    centring it turns about the TCP y (closing) axis by a uniform angle in ``±grasp_turn_rad``
    and slides along the TCP z (approach) axis by a uniform amount in ``±grasp_shift_m``
    (:func:`iras.sim.noise.T_tcp_grasp_error`), the shift clipped so that the part goes
    neither into the palm nor below the support it rested on
    (:func:`iras.sim.noise.clip_grasp_shift`; the clipped shift stays within ±grasp_shift_m,
    and the grasp is taken without the turn when no such shift makes the turn possible). The drawn and applied values are appended to ``s.drawn["grasps"]``.

    Returns:
        the new world pose and the event data (``shift_m``, ``turn_rad`` applied).
    """
    g = s.cell.gripper
    palm_z = float(g.palm_z_min + g.palm_size[2] - g.T_flange_tcp[2, 3])
    V_part = np.asarray(s.parts[name].mesh.vertices, dtype=float)
    T_tcp_part = invert(T_tcp) @ T_part
    low_before = float((V_part @ T_part[:3, :3].T + T_part[:3, 3])[:, 2].min())
    supported = s.w.resting_class.get(name) is not None or s.w.fixture_of(name) is not None
    drawn_shift, drawn_turn = grasp_error(s.noise, s.rng_grasp)
    for turn in (drawn_turn, 0.0):
        T_turned = T_tcp_grasp_error(0.0, turn) @ T_tcp_part
        V_tcp = V_part @ T_turned[:3, :3].T + T_turned[:3, 3]
        low = float((V_tcp @ T_tcp[:3, :3].T + T_tcp[:3, 3])[:, 2].min())
        room = low - low_before if supported else np.inf
        dz = clip_grasp_shift(V_tcp, T_tcp[:3, 2], palm_z, room, drawn_shift, s.noise.grasp_shift_m)
        if dz is not None:
            break
    else:
        turn, dz = 0.0, 0.0
    T_new = T_tcp @ T_tcp_grasp_error(dz, turn) @ T_tcp_part
    rec = {"shift_m": float(dz), "turn_rad": float(turn)}
    s.drawn["grasps"].append(
        {"part": name, **rec, "drawn_shift_m": drawn_shift, "drawn_turn_rad": drawn_turn}
    )
    return T_new, {"grasp_" + k: v for k, v in rec.items()}


def extent_between_pads(s: SimState, name: str, T_world_tcp: Mat4) -> tuple[float, float] | None:
    """The part's extent ``(y_min, y_max)`` along the closing axis inside the jaw pads'
    reach (TCP frame, m), or None when no part of it is between the pads."""
    g = s.cell.gripper
    x0, x1 = g.pad_x
    z0, z1 = g.pad_z
    half = s.w.gripper_opening / 2.0
    T = invert(T_world_tcp) @ s.w.T_world_part[name]
    mesh = s.parts[name].mesh
    lo, hi = MESHES.aabb(mesh, T)
    if np.any(lo > [x1, half, z1]) or np.any(hi < [x0, -half, z0]):
        return None
    tris = np.asarray(mesh.triangles) @ T[:3, :3].T + T[:3, 3]
    return fp.extent_in_box(tris, np.array([x0, -half, z0]), np.array([x1, half, z1]), 1)


__all__ = [
    "close_gripper",
    "extent_between_pads",
    "grasp_noise",
    "measure",
    "open_gripper",
    "release",
]
