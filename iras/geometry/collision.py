"""Collision checks between the gripper's boxes, part meshes, fixture boxes and the table,
with python-fcl.

Boxes are ``(size (3,), T_frame_box (4, 4))``. Part meshes are fcl BVH models
(:func:`mesh_bvh`); because a BVH collides only at its surface, a box lying wholly inside a
part is caught separately by the part's exact inside test
(:meth:`iras.geometry.parts.PartModel.contains`) on the box centre.
The table is the half-space z < 0 of the world frame (its top is the world plane z = 0).
"""

from __future__ import annotations

import functools
import itertools

import fcl
import numpy as np

from iras.geometry.parts import PartModel
from iras.types import Mat4

Box = tuple[np.ndarray, np.ndarray]

_CORNERS = np.array(list(itertools.product((-0.5, 0.5), repeat=3)))


def box_corners(size: np.ndarray, T: Mat4) -> np.ndarray:
    """The 8 corners ``(8, 3)`` of a box of ``size`` at pose ``T``."""
    local = _CORNERS * np.asarray(size, dtype=float)
    return local @ T[:3, :3].T + T[:3, 3]


def grow_and_sweep(boxes: list[Box], margin: float, sweep: float) -> list[Box]:
    """Grow each box by ``margin`` on every side and extend it backwards by ``sweep`` along
    the frame's -z axis (the TCP approach axis): the volume the gripper occupies at the grasp
    and on its straight approach to it (boxes given in the TCP frame)."""
    out = []
    for size, T in boxes:
        s = np.asarray(size, dtype=float) + 2.0 * margin
        s[2] += sweep
        Tb = T.copy()
        Tb[:3, 3] = T[:3, 3] - 0.5 * sweep * T[:3, 2]
        out.append((s, Tb))
    return out


def transform_boxes(T: Mat4, boxes: list[Box]) -> list[Box]:
    """Boxes re-expressed through ``T`` (``T_a_b`` applied to boxes in frame ``b``)."""
    return [(s, T @ Tb) for s, Tb in boxes]


def mesh_bvh(mesh) -> fcl.BVHModel:
    """The fcl BVH model of a triangle mesh in its own frame: the one builder of mesh
    collision geometry in iras (parts, the arm's scene and the simulator use it).

    Args:
        mesh: anything with ``vertices`` ``(N, 3)`` (m) and ``faces`` ``(M, 3)`` (vertex
            indices), e.g. a :class:`trimesh.Trimesh`.
    """
    verts = np.asarray(mesh.vertices, dtype=float)
    tris = np.asarray(mesh.faces, dtype=np.int64)
    model = fcl.BVHModel()
    model.beginModel(len(verts), len(tris))
    model.addSubModel(verts, tris)
    model.endModel()
    return model


def _box_object(size: np.ndarray, T: Mat4) -> fcl.CollisionObject:
    return fcl.CollisionObject(
        fcl.Box(*map(float, size)), fcl.Transform(T[:3, :3].copy(), T[:3, 3].copy())
    )


def _collide(a: fcl.CollisionObject, b: fcl.CollisionObject) -> bool:
    return fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()) > 0


def boxes_collide(boxes_a: list[Box], boxes_b: list[Box]) -> bool:
    """True when any box of ``boxes_a`` overlaps any box of ``boxes_b`` (same frame)."""
    objs_b = [_box_object(s, T) for s, T in boxes_b]
    for s, T in boxes_a:
        oa = _box_object(s, T)
        if any(_collide(oa, ob) for ob in objs_b):
            return True
    return False


class PartCollider:
    """A part as an fcl BVH model in its own frame, with the exact inside test.

    Args:
        part: the part model.
    """

    def __init__(self, part: PartModel):
        self.part = part
        model = mesh_bvh(part.mesh)
        self._geom = model
        self._obj = fcl.CollisionObject(model, fcl.Transform())

    def collides(self, boxes_in_part: list[Box]) -> bool:
        """True when any box (given in the part frame) touches the part's surface or lies
        inside the part."""
        centres = np.array([T[:3, 3] for _, T in boxes_in_part])
        if self.part.contains(centres).any():
            return True
        return any(_collide(_box_object(s, T), self._obj) for s, T in boxes_in_part)

    def collides_at(self, T_frame_part: Mat4, boxes_in_frame: list[Box]) -> bool:
        """As :meth:`collides`, with the part at ``T_frame_part`` and boxes in that frame."""
        T_part_frame = np.linalg.inv(T_frame_part)
        return self.collides(transform_boxes(T_part_frame, boxes_in_frame))


@functools.lru_cache(maxsize=32)
def part_collider(part: PartModel) -> PartCollider:
    """The (cached) collider of ``part``."""
    return PartCollider(part)
