"""Footprints of objects on the table: convex polygons in the world XY plane, and the
separation tests that keep thrown, placed, fallen and bumped parts apart.

Pure numpy functions; polygons are ``(M, 2)`` arrays of vertices in counter-clockwise order.
"""

from __future__ import annotations

import numpy as np

from iras.types import FloatArray, Mat4


def convex_hull_2d(points: FloatArray) -> FloatArray:
    """Convex hull (counter-clockwise, no repeated vertex) of ``(N, 2)`` points (Andrew's
    monotone chain)."""
    P = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    if len(P) < 3:
        return P

    def half(pts):
        out: list = []
        for p in pts:
            while len(out) >= 2:
                a, b = out[-2], out[-1]
                if (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) > 1e-15:
                    break
                out.pop()
            out.append(p)
        return out

    lower = half(P)
    upper = half(P[::-1])
    return np.array(lower[:-1] + upper[:-1])


def footprint(vertices: FloatArray, T_world_object: Mat4) -> FloatArray:
    """The footprint (convex hull of the XY projection) of ``vertices`` (object frame) placed
    at ``T_world_object``."""
    T = np.asarray(T_world_object, dtype=float)
    v = np.asarray(vertices, dtype=float) @ T[:3, :3].T + T[:3, 3]
    return convex_hull_2d(v[:, :2])


def _edge_normals(P: FloatArray) -> FloatArray:
    e = np.roll(P, -1, axis=0) - P
    n = np.column_stack([e[:, 1], -e[:, 0]])
    length = np.linalg.norm(n, axis=1)
    return n[length > 1e-15] / length[length > 1e-15, None]


def separated(P: FloatArray, Q: FloatArray, gap: float = 0.0) -> bool:
    """True when some edge normal of the convex polygons ``P`` or ``Q`` separates their
    projections by more than ``gap`` (m): then they are at least ``gap`` apart.

    Conservative: two polygons slightly more than ``gap`` apart only across a corner may be
    reported as not separated.
    """
    axes = np.vstack([_edge_normals(P), _edge_normals(Q)])
    pp, qq = P @ axes.T, Q @ axes.T  # (M, A), (N, A)
    return bool(np.any((pp.min(0) - qq.max(0) > gap) | (qq.min(0) - pp.max(0) > gap)))


def inside_rect(
    P: FloatArray, x_min: float, x_max: float, y_min: float, y_max: float, margin: float = 0.0
) -> bool:
    """True when every vertex of ``P`` lies in the rectangle shrunk by ``margin`` (m)."""
    return bool(
        P[:, 0].min() >= x_min + margin
        and P[:, 0].max() <= x_max - margin
        and P[:, 1].min() >= y_min + margin
        and P[:, 1].max() <= y_max - margin
    )


def clip_polygon(poly: FloatArray, normal: FloatArray, offset: float) -> FloatArray:
    """The part of the convex polygon ``poly`` (M, 3) where ``normal · p >= offset``
    (Sutherland-Hodgman, one plane)."""
    if len(poly) == 0:
        return poly
    d = poly @ normal - offset
    out = []
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        da, db = d[i], d[(i + 1) % n]
        if da >= 0:
            out.append(a)
        if (da >= 0) != (db >= 0):
            out.append(a + (b - a) * (da / (da - db)))
    return np.array(out).reshape(-1, 3)


def extent_in_box(
    triangles: FloatArray, lo: FloatArray, hi: FloatArray, axis: int
) -> tuple[float, float] | None:
    """The extent ``(min, max)`` along coordinate ``axis`` of the triangles (T, 3, 3) clipped
    to the axis-aligned box ``[lo, hi]``, or None when no triangle reaches into it.

    For a closed surface this is the extent of the solid inside the box.
    """
    tris = np.asarray(triangles, dtype=float)
    tlo, thi = tris.min(axis=1), tris.max(axis=1)
    keep = np.all((tlo <= hi) & (thi >= lo), axis=1)
    best_lo, best_hi = np.inf, -np.inf
    eye = np.eye(3)
    for tri in tris[keep]:
        poly = tri
        for k in range(3):
            poly = clip_polygon(poly, eye[k], float(lo[k]))
            poly = clip_polygon(poly, -eye[k], -float(hi[k]))
            if len(poly) == 0:
                break
        if len(poly):
            best_lo = min(best_lo, float(poly[:, axis].min()))
            best_hi = max(best_hi, float(poly[:, axis].max()))
    if best_lo > best_hi:
        return None
    return best_lo, best_hi
