"""The bump fault: a resting part that a motion passes close to is pushed to a random nearby
pose of its stable class (``docs/simulator.md``, the fault model).

A part is a candidate when the bounding box of the gripper (and held part) comes within
:data:`~iras.sim.tolerances.BUMP_DISTANCE` of its bounding box somewhere along the densified
path but not at its first or last configuration; each candidate is bumped with probability
``faults.bump`` (:class:`~iras.sim.faults.FaultRates`), drawn from the cell's fault stream.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from iras.geometry.collision import box_corners
from iras.geometry.gripper import named_gripper_boxes
from iras.geometry.stable_poses import pose_class as find_pose_class
from iras.geometry.transforms import make_transform, rotz
from iras.sim.meshes import MESHES
from iras.sim.resting import com_world, yaw_of
from iras.sim.table import arm_hits_part, free_on_table
from iras.sim.tolerances import BUMP_DISTANCE, BUMP_MAX_SHIFT, BUMP_MAX_TURN
from iras.types import FloatArray

if TYPE_CHECKING:
    from iras.sim.state import SimState


def tool_aabbs(s: SimState, T_tcp: FloatArray) -> tuple[FloatArray, FloatArray]:
    """World AABBs (K, 3) of the gripper (and held part) along the TCP poses (K, 4, 4)."""
    pts = [
        box_corners(np.asarray(size), T)
        for _, size, T in named_gripper_boxes(s.cell.gripper, s.w.gripper_opening)
    ]
    if s.w.held is not None:
        Th = s.w.T_tcp_held
        assert Th is not None  # a held part has its pose in the grasp
        lo, hi = s.held_mesh().bounds
        c = np.array(
            [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        pts.append(c @ Th[:3, :3].T + Th[:3, 3])
    P = np.vstack(pts)  # TCP frame
    W = np.einsum("kij,nj->kni", T_tcp[:, :3, :3], P) + T_tcp[:, None, :3, 3]
    return W.min(axis=1), W.max(axis=1)


def bump_candidates(s: SimState, Q: FloatArray, T_tcp: FloatArray) -> list[str]:
    """Resting parts the motion ``Q`` (TCP poses ``T_tcp``) passes close to, not those it
    starts or ends at, each bumped with probability ``faults.bump``."""
    if s.faults.bump <= 0.0 or len(Q) < 3:
        return []
    lo, hi = tool_aabbs(s, T_tcp)
    out = []
    for name, T in sorted(s.resting_parts().items()):
        if name == s.w.held:
            continue
        plo, phi = MESHES.aabb(s.parts[name].mesh, T)
        plo, phi = plo - BUMP_DISTANCE, phi + BUMP_DISTANCE
        close = np.all((lo <= phi) & (hi >= plo), axis=1)
        passes = close.any() and not close[0] and not close[-1]
        if passes and s.rng_fault.random() < s.faults.bump:
            out.append(name)
    return out


def bump(s: SimState, name: str) -> None:
    """Push resting part ``name`` to a random nearby pose of its class, up to BUMP_MAX_SHIFT
    away and turned up to BUMP_MAX_TURN, free of the other parts, the clamp, the table edge
    and the arm (logged ``bump``; ``bump_blocked`` when 50 draws find none)."""
    w = s.w
    T0 = w.T_world_part[name]
    resting = w.resting_class[name]
    assert resting is not None  # only parts resting on the table are bumped
    cls = find_pose_class(s.parts[name], resting)
    others = {n: T for n, T in w.T_world_part.items() if n != name and not s.lost(n)}
    com0 = com_world(s.parts[name], T0)
    rng = s.rng_fault
    for _ in range(50):
        r = BUMP_MAX_SHIFT * math.sqrt(float(rng.random()))
        phi = float(rng.uniform(-math.pi, math.pi))
        dth = float(rng.uniform(-BUMP_MAX_TURN, BUMP_MAX_TURN))
        T = make_transform(rotz(dth)) @ T0
        T[:2, 3] += com0[:2] - com_world(s.parts[name], T)[:2]
        T[:2, 3] += r * np.array([math.cos(phi), math.sin(phi)])
        if free_on_table(s, name, T, others, 0.0) is None and arm_hits_part(s, name, T) is None:
            w.T_world_part[name] = T
            c = com_world(s.parts[name], T)
            s.log(
                "bump",
                part=name,
                fault="bump",
                pose_class=cls.name,
                x=float(c[0]),
                y=float(c[1]),
                theta=yaw_of(cls, T),
                shift=r,
                turn=dth,
            )
            return
    s.log("bump_blocked", part=name)


__all__ = ["bump", "bump_candidates", "tool_aabbs"]
