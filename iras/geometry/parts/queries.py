"""Pure numpy queries on a part's triangles (:mod:`iras.geometry.parts`): which points are
inside a closed triangle soup (generalized winding number), how far points are from a mesh's
surface (python-fcl), which points project into a planar face."""

from __future__ import annotations

import numpy as np
import trimesh

from iras.geometry.transforms import perpendicular_basis
from iras.types import Vec3


def winding_inside(triangles: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Mask of the points ``(N, 3)`` inside the closed, outward-wound triangle soup
    ``triangles`` ``(M, 3, 3)``: the generalized winding number (the sum of the solid
    angles of the triangles seen from the point, over 4π) is 1 inside and 0 outside."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    out = np.zeros(len(pts), dtype=bool)
    for start in range(0, len(pts), 256):  # bound the (N, M, 3) temporaries
        p = pts[start : start + 256]
        a, b, c = (triangles[None, :, k, :] - p[:, None, :] for k in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=2) for v in (a, b, c))
        det = np.einsum("nmi,nmi->nm", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("nmi,nmi->nm", a, b) * lc
            + np.einsum("nmi,nmi->nm", b, c) * la
            + np.einsum("nmi,nmi->nm", c, a) * lb
        )
        w = np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)
        out[start : start + 256] = w > 0.5
    return out


def surface_distance(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Distance (m) of each point ``(N, 3)`` to the surface of ``mesh`` (python-fcl)."""
    import fcl

    from iras.geometry.collision import mesh_bvh

    surface = fcl.CollisionObject(mesh_bvh(mesh), fcl.Transform())
    out = []
    for p in np.atleast_2d(points):
        probe = fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(np.asarray(p, float)))
        res = fcl.DistanceResult()
        out.append(max(0.0, fcl.distance(surface, probe, fcl.DistanceRequest(), res)))
    return np.asarray(out)


def _points_in_planar_triangles(tris: np.ndarray, normal: Vec3, pts: np.ndarray) -> np.ndarray:
    u, v = perpendicular_basis(normal)
    basis = np.column_stack([u, v])
    t2 = tris @ basis  # (K, 3, 2)
    p2 = pts @ basis  # (N, 2)
    a, b, c = t2[:, 0], t2[:, 1], t2[:, 2]
    v0, v1 = b - a, c - a
    d00 = np.einsum("ij,ij->i", v0, v0)
    d01 = np.einsum("ij,ij->i", v0, v1)
    d11 = np.einsum("ij,ij->i", v1, v1)
    den = d00 * d11 - d01 * d01
    w = p2[:, None, :] - a[None, :, :]  # (N, K, 2)
    d20 = np.einsum("nkj,kj->nk", w, v0)
    d21 = np.einsum("nkj,kj->nk", w, v1)
    beta = (d11 * d20 - d01 * d21) / den
    gamma = (d00 * d21 - d01 * d20) / den
    eps = 1e-12
    inside = (beta >= -eps) & (gamma >= -eps) & (beta + gamma <= 1 + eps)
    return inside.any(axis=1)
