"""Helpers that drive a KinematicCell through pick, place, fixture and mate motions the way
an execution layer would: closed-form IK, joint moves (direct, else through the arm's ready
configuration) and straight Cartesian approach / retreat lines (kinematics' own functions).
"""

from __future__ import annotations

import numpy as np

from iras.interfaces.errors import PathRefused
from iras.kinematics.ik import solve_batch
from iras.kinematics.model import Q_READY
from iras.kinematics.motion import cartesian_line
from iras.sim.cell import KinematicCell
from iras.sim.faults import FaultRates


def ik_near(cell, T_world_tcp, q_ref=None):
    """Valid IK solutions for a TCP pose, nearest ``q_ref`` (the arm's configuration) first."""
    q_ref = cell.joint_positions() if q_ref is None else q_ref
    sol = solve_batch(cell.robot.tcp_to_link6(np.asarray(T_world_tcp))[None], q_ref=q_ref)
    qs = [sol.q[0, k] for k in np.flatnonzero(sol.valid[0])]
    return sorted(qs, key=lambda q: float(np.max(np.abs(q - q_ref))))


def joint_move(cell, q_goal):
    """Move to ``q_goal``: straight in joint space, else through the ready configuration."""
    try:
        cell.move(np.asarray(q_goal)[None])
    except PathRefused:
        cell.move(np.vstack([Q_READY, q_goal]))


def tcp(cell):
    return cell.robot.fk(cell.joint_positions(), "tcp")


def line_to(cell, T_goal):
    """Straight-line TCP move from where it is to ``T_goal``."""
    cell.move(cartesian_line(cell.robot, cell.joint_positions(), T_goal))


def offset(T, dz=0.0, along_approach=0.0):
    """``T`` raised by ``dz`` (world z) or moved back ``along_approach`` along its -z axis."""
    T = np.array(T, dtype=float)
    T[2, 3] += dz
    T[:3, 3] -= along_approach * T[:3, 2]
    return T


def go_above_and_down(cell, T_target, back=0.08, vertical=False):
    """IK-reach the pose ``back`` m behind ``T_target`` along its approach axis (straight
    above it when ``vertical``), then move straight onto ``T_target``. Tries each IK family
    until one works."""
    T_app = offset(T_target, dz=back) if vertical else offset(T_target, along_approach=back)
    last = None
    for q in ik_near(cell, T_app):
        q_before = cell.joint_positions()
        try:
            joint_move(cell, q)
            line_to(cell, T_target)
            return
        except PathRefused as e:
            last = e
            if not np.allclose(cell.joint_positions(), q_before):
                joint_move(cell, q_before)
    raise last if last is not None else AssertionError("no IK solution")


def pick(cell, part, grasp, back=0.08, lift=0.1):
    """Open for ``grasp``, approach, close; returns the measured width (then lifts)."""
    T_part = cell.world.T_world_part[part]
    cell.open_gripper(min(grasp.pregrasp_opening, cell.cell.gripper.max_opening))
    go_above_and_down(cell, T_part @ grasp.T_part_tcp, back)
    width = cell.close_gripper()
    if lift:
        line_to(cell, offset(tcp(cell), dz=lift))
    return width


def carry_to(cell, T_world_part_goal, back=0.08, vertical=False):
    """Bring the held part to ``T_world_part_goal`` (approach along the grasp's axis, or
    straight down when ``vertical``)."""
    w = cell.world
    T_tcp_goal = T_world_part_goal @ np.linalg.inv(w.T_tcp_held)
    go_above_and_down(cell, T_tcp_goal, back, vertical)


def first_pick(cell, part, grasps, lift=0.1):
    """Pick ``part`` with the first of ``grasps`` the arm can use; returns (grasp, width)."""
    last = None
    for g in grasps:
        try:
            return g, pick(cell, part, g, lift=lift)
        except PathRefused as e:
            last = e
    raise AssertionError(f"no grasp of {part} worked: {last}")


BLOCK_PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]


def block_into_clamp(cell, clamp_it=True, release=True):
    """Pick the block (lying on its bottom) and set it down in the clamp at its placement
    pose PTm; clamp and let go as asked. Returns the fixture pose."""
    from iras.geometry import pickup_grasps
    from iras.geometry.grasp_sets import fixture_grasps, fixture_pose_for

    fpose = fixture_pose_for("block", "clamp", BLOCK_PAIRS)
    ok = {g.id for g in fixture_grasps("block", "clamp", BLOCK_PAIRS)}
    cls = cell.world.resting_class["block"]
    grasps = [g for g in pickup_grasps(cell.parts["block"], cls) if g.id in ok]
    first_pick(cell, "block", grasps)
    carry_to(cell, fpose.T_world_placed)
    if clamp_it:
        cell.clamp("clamp")
    if release:
        cell.open_gripper()
        line_to(cell, offset(tcp(cell), dz=0.1))
    return fpose


def peg_for_mate(cell):
    """Pick the peg (standing on its shaft tip) with a grasp usable for the mate."""
    from iras.geometry import pickup_grasps
    from iras.geometry.grasp_sets import mate_grasps

    ok = {g.id for g in mate_grasps("peg", "peg_in_block_hole")}
    cls = cell.world.resting_class["peg"]
    grasps = [g for g in pickup_grasps(cell.parts["peg"], cls) if g.id in ok]
    return first_pick(cell, "peg", grasps)


def mate_goal(cell, lateral=(0.0, 0.0)):
    """The peg's mated pose on the block (MateTM), shifted ``lateral`` (m, world x, y)."""
    from iras.geometry.mates import mated_pose

    T = cell.world.T_world_part["block"] @ mated_pose("peg_in_block_hole").T_other_part
    T = T.copy()
    T[0, 3] += lateral[0]
    T[1, 3] += lateral[1]
    return T


def make_cell(seed: int = 0, faults: FaultRates | None = None) -> KinematicCell:
    """A cell with the block flat (hole up) and the peg standing on its shaft tip, apart."""
    c = KinematicCell(seed=seed, faults=faults)
    c.place("block", "block_bottom", 0.70, 0.15, 0.2)
    c.place("peg", "peg_shaft_tip", 0.75, -0.10, 0.3)
    return c
