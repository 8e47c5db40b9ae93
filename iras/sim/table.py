"""Parts on the table of the simulated cell: where a part may lie (inside the table or the
throw region, clear of the other parts, the clamp and the arm), the nearest free spot, and
where a part that is let go or drops comes to rest (:func:`let_fall`).

Footprints are convex hulls on the table (:mod:`iras.sim.footprint`); the resting pose of a
dropped part is :func:`iras.sim.resting.settle`'s.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from iras.sim import footprint as fp
from iras.sim.mating import mating_for
from iras.sim.resting import com_world, lowest_z, settle, yaw_of
from iras.sim.tolerances import CLAMP_GAP, MATE_CORRIDOR_ANGLE, SETDOWN_TOL
from iras.types import FloatArray, Mat4

if TYPE_CHECKING:
    from iras.geometry.cell import Area
    from iras.sim.state import SimState


def footprint(s: SimState, name: str, T: Mat4) -> FloatArray:
    """The convex footprint (M, 2) on the table of part ``name`` at ``T``."""
    return fp.footprint(s.parts[name].mesh.vertices, T)


def fixture_footprints(s: SimState) -> dict[str, FloatArray]:
    """Each fixture's convex footprint on the table, its jaws fully open (computed once)."""
    if s.fixture_fp is not None:
        return s.fixture_fp
    out = {}
    for name, fx in s.cell.fixtures.items():
        corners = []
        for _, size, T in fx.model.boxes_at(fx.model.max_opening):
            h = np.asarray(size) / 2.0
            c = np.array([[sx, sy, 0.0] for sx in (-h[0], h[0]) for sy in (-h[1], h[1])])
            corners.append(c + T[:3, 3])
        pts = np.vstack(corners) @ fx.T_world_fixture[:3, :3].T + fx.T_world_fixture[:3, 3]
        out[name] = fp.convex_hull_2d(pts[:, :2])
    s.fixture_fp = out
    return out


def free_on_table(
    s: SimState,
    name: str,
    T: Mat4,
    others: dict[str, Mat4],
    gap: float,
    region: Area | None = None,
) -> str | None:
    """Why ``name`` cannot rest at ``T`` on the table (None when it can): its footprint
    inside the table (or ``region``), CLAMP_GAP from each fixture, ``gap`` from ``others``."""
    P = footprint(s, name, T)
    box = region if region is not None else s.cell.table
    if not fp.inside_rect(P, box.x_min, box.x_max, box.y_min, box.y_max):
        where = "the throw region" if region is not None else "the table"
        return f"its footprint leaves {where}"
    for fx, F in fixture_footprints(s).items():
        if not fp.separated(P, F, CLAMP_GAP):
            return f"it would be within {CLAMP_GAP * 1000:.0f} mm of the {fx}"
    for other, To in others.items():
        if other == name:
            continue
        if not fp.separated(P, footprint(s, other, To), gap):
            return f"it would overlap {other}"
    return None


def arm_hits_part(s: SimState, name: str, T: Mat4) -> tuple[str, str] | None:
    """A collision of the arm at its current configuration with part ``name`` at ``T``."""
    sc, w = s.probe_scene(), s.w
    for n in s.parts:
        sc.remove_part(n)
    sc.set_part(name, s.parts[name].mesh, T)
    if w.held is not None and w.held != name:
        assert w.T_tcp_held is not None  # a held part has its pose in the grasp
        sc.hold(w.held, s.held_mesh(), w.T_tcp_held)
    elif sc.held is not None:
        sc.release()
    hits = sc.collisions(w.q, w.gripper_opening, first_only=False)[0]
    hits = [h for h in hits if h[1] == f"part/{name}"]
    return hits[0] if hits else None


def free_spot(s: SimState, part: str, T: Mat4, others: dict[str, Mat4]) -> Mat4 | None:
    """``T`` or the nearest shift of it (rings of 5 mm) where the part rests free."""
    for r in np.arange(0.0, 0.3, 0.005):
        n = 1 if r == 0 else max(8, int(2 * math.pi * r / 0.005))
        for k in range(n):
            a = 2 * math.pi * k / n
            Tc = T.copy()
            Tc[:2, 3] += r * np.array([math.cos(a), math.sin(a)])
            if free_on_table(s, part, Tc, others, 0.0) is None and (
                arm_hits_part(s, part, Tc) is None
            ):
                return Tc
    return None


def let_fall(s: SimState, part: str, T: Mat4) -> None:
    """``part`` (no longer held) drops from ``T`` onto the table. Parts mated to it stay
    in it when their hole still opens upwards (within MATE_CORRIDOR_ANGLE), else they
    fall out."""
    w = s.w
    w.T_world_part[part] = T
    riders = s.riders(part)
    s.detach(part)
    c = com_world(s.parts[part], T)
    tb = s.cell.table
    if not (tb.x_min <= c[0] <= tb.x_max and tb.y_min <= c[1] <= tb.y_max):
        T_floor = T.copy()
        T_floor[2, 3] += s.cell.pedestal_bottom_z - lowest_z(s.parts[part], T)
        w.T_world_part[part] = T_floor
        w.resting_class[part] = None
        s.move_riders(part, riders)
        s.log("lost", part=part, x=float(c[0]), y=float(c[1]))
        return
    height = lowest_z(s.parts[part], T)
    cls, T_rest = settle(s.parts[part], T, 0.0)
    others = {
        n: To for n, To in w.T_world_part.items() if n != part and n not in riders and not s.lost(n)
    }
    T_free = free_spot(s, part, T_rest, others)
    if T_free is None:
        T_free = T_rest
        s.log("fall_blocked", part=part)
    w.T_world_part[part] = T_free
    w.resting_class[part] = cls.name
    cf = com_world(s.parts[part], T_free)
    kind = "fall" if height > SETDOWN_TOL else "release"
    s.log(
        kind,
        part=part,
        into="table",
        pose_class=cls.name,
        x=float(cf[0]),
        y=float(cf[1]),
        theta=yaw_of(cls, T_free),
        height=height,
        slid=float(np.linalg.norm(T_free[:2, 3] - T_rest[:2, 3])),
    )
    s.move_riders(part, riders)
    for r in riders:
        base = w.mated.get(r)
        if base is None:
            continue
        m = mating_for(s.parts, r, base)
        Tb = w.T_world_part[base]
        up = float((Tb[:3, :3] @ m.hole.axis)[2])
        if up < math.cos(MATE_CORRIDOR_ANGLE):
            del w.mated[r]
            s.log("unmated", part=r, partner=base, cause="fell out")
            let_fall(s, r, w.T_world_part[r])


__all__ = ["arm_hits_part", "fixture_footprints", "free_on_table", "free_spot", "let_fall"]
