"""Regrasp planning (Sec. VIII): a shortest path from P0 to Pf in the grasp-placement graph.

G* is the geometry layer's (:mod:`iras.geometry.gstar`): vertices are placement-orientation
pairs (stable pose class, quantized yaw), edges the grasps feasible at both ends. The
execution layer supplies what only it knows:

* a **feasibility filter** for G*'s vertices at the putdown spot of the regrasp area (free
  table space reserved for regrasping): a grasp is kept at a vertex only when the arm reaches
  its approach and grasp poses there in one configuration family, collision-free with the
  cell's fixed obstacles (``reachable``). G* is built once per part and spot and cached on
  disk, so a worker process loads it in milliseconds;
* **P0**: the grasps reachable where the part lies now (with the other parts in the scene);
* **Pf**: the grasps the later action permits and the arm reaches at its target (the fixture's
  ``OkGrasps`` at the approach point, or the mate grasps under ``mate_reachable``).

:meth:`RegraspPlanner.search` returns the chain of Fig. 14 c: for each step a grasp to pick
the part up with and a placement to put it down in at the spot, then the final grasp.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from iras.geometry import load_part
from iras.geometry.errors import NoRegraspPath
from iras.geometry.gstar import GStar, load_gstar
from iras.geometry.gstar import Placement as GPlacement
from iras.kinematics.collision import CollisionScene
from iras.kinematics.model import Puma762
from iras.kinematics.reach import reachable
from iras.types import Mat4

#: Identity of the reach filter (part of G*'s cache key): change it when what it accepts does.
REACH_FILTER_ID = "execution-reach-v1"


class ReachFilter:
    """G* feasibility filter: ``reachable`` of each vertex's table-free grasps at the spot."""

    def __init__(self, robot: Puma762, cell=None, spot_xy=(0.0, 0.0)):
        self.robot = robot
        self.cell = cell
        self.id = f"{REACH_FILTER_ID}@{spot_xy[0]:.4f},{spot_xy[1]:.4f}"

    def __call__(self, part, grasps, T_world_part: np.ndarray) -> np.ndarray:
        from iras.geometry.grasps import table_free_mask

        scene = CollisionScene(self.robot, self.cell)
        mask = np.zeros((len(T_world_part), len(grasps)), dtype=bool)
        for v, T in enumerate(T_world_part):
            free = table_free_mask(list(grasps), T)
            idx = np.flatnonzero(free)
            if len(idx) == 0:
                continue
            scene.set_part(part.name, part.mesh, T)
            res = reachable(self.robot, scene, [grasps[i] for i in idx], T)
            mask[v, idx[res.feasible]] = True
        return mask


@dataclass(frozen=True)
class Placement:
    """A G* vertex instantiated at the putdown spot.

    Attributes:
        pose_class: the stable pose class.
        yaw: rotation about world Z (rad).
        label: G*'s symbol for the placement (``block_bottom_r030``).
        T_world_part: the placement pose at the spot.
    """

    pose_class: str
    yaw: float
    label: str
    T_world_part: Mat4 = field(repr=False, compare=False)


@dataclass(frozen=True)
class RegraspChain:
    """``steps[i] = (grasp, placement, alternatives)``: pick up with the grasp, put down at the
    placement; then ``final_grasp`` takes the part from the last placement to the goal."""

    part: str
    steps: tuple[tuple[str, Placement, tuple[str, ...]], ...]
    final_grasp: str
    final_alternatives: tuple[str, ...] = ()

    @property
    def regrasps(self) -> int:
        return len(self.steps)


class RegraspPlanner:
    """Regrasp search for one part with G* filtered by the arm's reach at the spot.

    Args:
        robot: the arm.
        part_name: the part.
        spot_xy: the putdown spot of the regrasp area (m, world).
        cell: the cell model.
    """

    def __init__(self, robot: Puma762, part_name: str, spot_xy, cell=None):
        self.robot = robot
        self.part_name = part_name
        self.part = load_part(part_name)
        self.spot_xy = (float(spot_xy[0]), float(spot_xy[1]))
        self._filter = ReachFilter(robot, cell, self.spot_xy)
        self._gstar: GStar | None = None

    @property
    def gstar(self) -> GStar:
        """G* of the part, filtered by reach at the spot (built once, cached on disk)."""
        if self._gstar is None:
            self._gstar = load_gstar(
                self.part_name, feasibility_filter=self._filter, regrasp_xy=self.spot_xy
            )
        return self._gstar

    def placement(self, p: GPlacement) -> Placement:
        T = self.gstar.T_world_part(p, xy=self.spot_xy)
        return Placement(p.cls, float(p.yaw), p.label, T)

    def search(
        self, T_world_part0: Mat4, start_grasps: Iterable[str], goal_grasps: Iterable[str]
    ) -> RegraspChain:
        """Shortest chain from P0 (the part at ``T_world_part0``, pickable with
        ``start_grasps``) to Pf (``goal_grasps``).

        Raises:
            NoRegraspPath: P0 and Pf are not connected.
        """
        start = tuple(start_grasps)
        goal = set(goal_grasps)
        if not start:
            raise NoRegraspPath(self.part_name, "no grasp is reachable where it lies")
        if not goal:
            raise NoRegraspPath(
                self.part_name, "no grasp the next action permits is reachable at its target"
            )
        path = self.gstar.regrasp_path(T_world_part0, goal, start_grasps=start)
        steps = tuple(
            (s.grasp, self.placement(s.placement), tuple(s.alternatives)) for s in path.steps
        )
        return RegraspChain(self.part_name, steps, path.final_grasp, tuple(path.final_alternatives))


__all__ = ["REACH_FILTER_ID", "Placement", "ReachFilter", "RegraspChain", "RegraspPlanner"]
