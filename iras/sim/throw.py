"""The scenario commands of the simulated cell: ``throw`` (reset the cell and throw every
part onto the table) and ``place`` (put one part down where a test or demo wants it).

A throw draws each part's stable pose class by the classes' probabilities (geometry's
:func:`~iras.geometry.stable_poses.stable_pose_classes`), then x, y (centre of mass) and yaw
uniformly until its footprint lies inside the cell's ``throw_region``, THROW_MIN_GAP from the
parts already thrown and CLAMP_GAP from the clamp (rejection sampling, THROW_MAX_TRIES draws
per part; the class is not redrawn, so the class frequencies are exactly the probabilities).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from iras.errors import InvalidValue, IrasError, UnknownPart
from iras.geometry.stable_poses import placement_transform, stable_pose_classes
from iras.geometry.stable_poses import pose_class as find_pose_class
from iras.interfaces.errors import PlacementRefused
from iras.kinematics.model import Q_READY
from iras.sim.table import arm_hits_part, free_on_table
from iras.sim.tolerances import THROW_MAX_TRIES, THROW_MIN_GAP
from iras.types import Mat4

if TYPE_CHECKING:
    from iras.sim.state import SimState


def throw(s: SimState, seed: int | None = None) -> dict[str, tuple[str, float, float, float]]:
    """Throw every part onto the table and reset the cell (see
    :meth:`iras.sim.cell.KinematicCell.throw`); part -> ``(pose_class, x, y, theta)``."""
    rng = np.random.default_rng(seed) if seed is not None else s.rng_throw
    region = s.cell.area("throw_region")
    placed: dict[str, Mat4] = {}
    out: dict[str, tuple[str, float, float, float]] = {}
    for name, part in s.parts.items():
        classes = stable_pose_classes(part)
        probs = np.array([c.probability for c in classes])
        cls = classes[int(rng.choice(len(classes), p=probs / probs.sum()))]
        for _ in range(THROW_MAX_TRIES):
            x = float(rng.uniform(region.x_min, region.x_max))
            y = float(rng.uniform(region.y_min, region.y_max))
            theta = float(rng.uniform(-math.pi, math.pi))
            T = placement_transform(cls, theta, (x, y))
            if free_on_table(s, name, T, placed, THROW_MIN_GAP, region) is None:
                break
        else:
            raise InvalidValue("throw", list(s.parts), f"{name} found no free spot in throw_region")
        placed[name] = T
        out[name] = (cls.name, x, y, theta)
    w = s.w
    w.q = Q_READY.copy()
    w.gripper_opening = s.max_opening
    w.held, w.T_tcp_held = None, None
    w.T_world_part = placed
    w.resting_class = {n: out[n][0] for n in out}
    w.fixture_part = {n: None for n in s.cell.fixtures}
    w.clamped = {n: False for n in s.cell.fixtures}
    w.mated = {}
    s.fixture_open = {n: float(f.model.max_opening) for n, f in s.cell.fixtures.items()}
    s.slip_pending, s.contact = None, None
    s.sync_scene()
    s.log("throw", seed=seed, parts={n: list(v) for n, v in out.items()})
    return out


def place(s: SimState, part: str, pose_class: str, x: float, y: float, theta: float) -> None:
    """Put ``part`` on the table in ``pose_class`` (see
    :meth:`iras.sim.cell.KinematicCell.place`)."""
    if part not in s.parts:
        raise UnknownPart(part, list(s.parts))
    vals = [x, y, theta]
    if not all(isinstance(v, int | float) and math.isfinite(v) for v in vals):
        raise InvalidValue(f"placement of {part}", vals, "x, y, theta must be finite")
    try:
        cls = find_pose_class(s.parts[part], pose_class)
    except IrasError as e:
        raise InvalidValue(f"pose class of {part}", pose_class, str(e)) from None
    if s.w.held == part:
        raise PlacementRefused(part, "it is held by the gripper")
    if s.riders(part):
        raise PlacementRefused(part, f"{', '.join(s.riders(part))} is mated to it")
    T = placement_transform(cls, float(theta), (float(x), float(y)))
    others = {n: Tp for n, Tp in s.w.T_world_part.items() if n != part and not s.lost(n)}
    why = free_on_table(s, part, T, others, 0.0)
    if why is not None:
        other = next((n for n in others if why.endswith(n)), None)
        s.log("place_refused", part=part, reason=why)
        raise PlacementRefused(part, why, other)
    hit = arm_hits_part(s, part, T)
    if hit is not None:
        s.log("place_refused", part=part, reason=f"{hit[0]} would be inside it")
        raise PlacementRefused(part, f"the arm's {hit[0]} would be inside it", hit[0])
    s.detach(part)
    s.w.T_world_part[part] = T
    s.w.resting_class[part] = cls.name
    s.sync_scene()
    s.log("place", part=part, pose_class=cls.name, x=float(x), y=float(y), theta=float(theta))


__all__ = ["place", "throw"]
