"""fcl collision objects and bounds of part meshes, built once per mesh per process.

The simulator's mesh-mesh checks (a held peg against its partner in ``move``, the episode
checks, the final interpenetration check) use :data:`MESHES`. Part meshes are loaded once
(:func:`iras.geometry.parts.load_part`), so their BVHs (kinematics'
:func:`~iras.geometry.collision.mesh_bvh`) are built once, not per call, per waypoint or per
episode.
"""

from __future__ import annotations

from typing import Any

import fcl
import numpy as np

from iras.geometry.collision import mesh_bvh
from iras.types import FloatArray, Mat4


class MeshCache:
    """fcl collision objects and part-frame bounds of meshes, built once per mesh object
    (keyed by identity; the cache keeps each mesh alive so its id stays unique)."""

    def __init__(self) -> None:
        self._objs: dict[int, tuple[Any, fcl.BVHModel, fcl.CollisionObject]] = {}
        self._bounds: dict[int, tuple[Any, FloatArray, FloatArray]] = {}
        self.builds = 0

    def _entry(self, mesh):
        hit = self._objs.get(id(mesh))
        if hit is None or hit[0] is not mesh:
            if len(self._objs) >= 64:  # merged held meshes come and go
                self._objs.clear()
                self._bounds.clear()
            self.builds += 1
            bvh = mesh_bvh(mesh)
            hit = (mesh, bvh, fcl.CollisionObject(bvh, fcl.Transform()))
            self._objs[id(mesh)] = hit
        return hit

    def bvh(self, mesh) -> fcl.BVHModel:
        """The mesh's BVH (part frame)."""
        return self._entry(mesh)[1]

    def obj(self, mesh, T: Mat4) -> fcl.CollisionObject:
        """The mesh's collision object, placed at ``T`` (world)."""
        o = self._entry(mesh)[2]
        o.setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
        return o

    def bounds(self, mesh) -> tuple[FloatArray, FloatArray]:
        """``(lo, hi)`` of the mesh in its own frame."""
        hit = self._bounds.get(id(mesh))
        if hit is None or hit[0] is not mesh:
            b = np.asarray(mesh.bounds, dtype=float)
            hit = (mesh, b[0].copy(), b[1].copy())
            self._bounds[id(mesh)] = hit
        return hit[1], hit[2]

    def aabb(self, mesh, T: Mat4) -> tuple[FloatArray, FloatArray]:
        """World axis-aligned box of the mesh at ``T``."""
        lo, hi = self.bounds(mesh)
        c, h = T[:3, :3] @ ((lo + hi) / 2) + T[:3, 3], np.abs(T[:3, :3]) @ ((hi - lo) / 2)
        return c - h, c + h

    def aabbs(self, mesh, T: FloatArray) -> tuple[FloatArray, FloatArray]:
        """World axis-aligned boxes (K, 3) of the mesh at poses ``T`` (K, 4, 4)."""
        lo, hi = self.bounds(mesh)
        R = T[:, :3, :3]
        c = R @ ((lo + hi) / 2) + T[:, :3, 3]
        h = np.abs(R) @ ((hi - lo) / 2)
        return c - h, c + h

    def collide(self, mesh_a, T_a: Mat4, mesh_b, T_b: Mat4) -> bool:
        """True when the two meshes at their world poses intersect."""
        a = self.obj(mesh_a, T_a)
        if mesh_b is mesh_a:  # one object cannot stand in two places
            b = fcl.CollisionObject(self.bvh(mesh_a), fcl.Transform(T_b[:3, :3], T_b[:3, 3]))
        else:
            b = self.obj(mesh_b, T_b)
        return bool(fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()))


#: Shared by every cell of the process.
MESHES = MeshCache()

__all__ = ["MESHES", "MeshCache"]
