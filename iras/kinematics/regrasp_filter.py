"""Kinematic feasibility filter for the grasp-placement graph G* (:mod:`iras.geometry.gstar`).

G* asks, for every vertex (a placement of the part in the regrasp area) and every grasp,
whether the robot can both **put the part down** in that placement holding it with that grasp
and **pick it up** from it again. :func:`regrasp_area_filter` answers in one batch over all
vertices and grasps:

* **pick-up**: :func:`~iras.kinematics.reach.reachable`'s test: the approach pose (the grasp
  moved back ``approach`` m along the approach axis) and the grasp pose are reached in one
  configuration family within the joint limits, arm and gripper (opened to the pre-grasp
  opening) free of the table, pedestal and fixtures at both;
* **put-down**: the same two poses with the jaws closed on the part (its width) and the part
  held: the held part must be free of the cell at the approach and may touch only the table
  at the placement.

The part itself is not an obstacle of the pick-up test: geometry's grasps are free of their
own part (the gripper grown and swept along the approach). The filter sees the cell's fixed
obstacles only; other parts that may lie in the regrasp area are the execution planner's
business at run time.

All (vertex, grasp) pairs are solved in one closed-form IK batch and collision-checked in
batches, so a filter call for a part of ~300 grasps at 48 vertices takes under a second.
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

from iras.geometry.cell import CellModel, load_cell
from iras.kinematics.collision import CollisionScene
from iras.kinematics.model import Puma762, load_puma762, urdf_text
from iras.kinematics.reach import GraspSet, _constrain, approach_poses
from iras.kinematics.tolerances import APPROACH_DISTANCE, CONTACT_SHRINK

#: Bump when what the filter accepts changes for the same inputs.
FILTER_VERSION = 1


class RegraspAreaFilter:
    """G* feasibility filter: ``filter(part, grasps, T_world_part (V, 4, 4)) -> (V, G) bool``.

    Build it with :func:`regrasp_area_filter`.

    Attributes:
        id: identity string for G*'s cache key: the filter version, the approach distance,
            the put-down flag and hashes of the cell file, the URDF and the contact shrink.
        approach: approach distance (m).
        putdown: whether the put-down (held part) test is applied as well.
    """

    def __init__(self, robot: Puma762, cell: CellModel, approach: float, putdown: bool):
        self.robot = robot
        self.cell = cell
        self.approach = float(approach)
        self.putdown = bool(putdown)
        h = hashlib.sha256()
        h.update(cell.path.read_bytes() if cell.path.exists() else repr(cell).encode())
        h.update(urdf_text().encode())
        h.update(repr((CONTACT_SHRINK, self.approach, self.putdown)).encode())
        self.id = f"kinematics-regrasp-v{FILTER_VERSION}-{h.hexdigest()[:16]}"
        self._scene: CollisionScene | None = None

    def _fresh_scene(self) -> CollisionScene:
        if self._scene is None:
            self._scene = CollisionScene(self.robot, self.cell)
        scene = self._scene
        for name in list(scene.obstacle_names):
            if name.startswith("part/"):
                scene.remove_part(name[len("part/") :])
        if scene.held is not None:
            scene.release()
        return scene

    def __call__(self, part: Any, grasps: Any, T_world_part: np.ndarray) -> np.ndarray:
        """Mask (V, G): True where grasp g can put the part down at vertex v and pick it up.

        Args:
            part: the part (``name``, ``mesh``).
            grasps: its grasps (``id``, ``T_part_tcp``, ``width``, ``pregrasp_opening``).
            T_world_part: (V, 4, 4) the part's pose at every vertex.
        """
        T_world_part = np.asarray(T_world_part, dtype=float).reshape(-1, 4, 4)
        gs = GraspSet.of(grasps)
        V, G = len(T_world_part), len(gs)
        if V == 0 or G == 0:
            return np.zeros((V, G), dtype=bool)
        scene = self._fresh_scene()
        T_tgt = (T_world_part[:, None] @ gs.T_part_tcp[None]).reshape(-1, 4, 4)
        T_app = approach_poses(T_tgt, self.approach)
        ids = tuple(f"{v}:{g}" for v in range(V) for g in gs.ids)
        pre = np.tile(np.minimum(gs.pregrasp_opening, scene.max_opening), V)
        pick = _constrain(self.robot, scene, ids, T_tgt, T_app, pre, None, (), (), False)
        ok = pick.feasible.copy()
        if self.putdown and ok.any():
            sel = np.flatnonzero(ok)
            width = np.tile(np.minimum(gs.width, scene.max_opening), V)[sel]
            T_tcp_held = np.tile(np.linalg.inv(gs.T_part_tcp), (V, 1, 1))[sel]
            scene.hold(part.name, part.mesh, np.eye(4))
            try:
                put = _constrain(
                    self.robot,
                    scene,
                    tuple(ids[i] for i in sel),
                    T_tgt[sel],
                    T_app[sel],
                    width,
                    None,
                    (),
                    ("table",),
                    False,
                    T_tcp_held,
                )
            finally:
                scene.release()
            ok[sel] = put.feasible
        return ok.reshape(V, G)


def regrasp_area_filter(
    cell: CellModel | None = None,
    robot: Puma762 | None = None,
    approach: float = APPROACH_DISTANCE,
    putdown: bool = True,
) -> RegraspAreaFilter:
    """The kinematic feasibility filter of G* for placements in the regrasp area.

    Args:
        cell: the cell (the packaged one when omitted).
        robot: the arm (built from the cell when omitted).
        approach: approach distance (m) of the pick-up and put-down moves.
        putdown: also require the put-down with the part held (see the module docstring).

    Returns:
        A :class:`RegraspAreaFilter`; pass it to ``load_gstar(..., feasibility_filter=...)``.
    """
    cell = cell if cell is not None else load_cell()
    if robot is None:
        robot = load_puma762(cell)
    return RegraspAreaFilter(robot, cell, approach, putdown)
