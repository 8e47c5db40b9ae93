"""Watertight triangle meshes built from parametric shape descriptions, without booleans.

One shape kind covers the paper's parts: a rectangular box with a round feature on its top
face, either a boss (the peg's shaft) or a blind hole (the block's hole). Frame: the box
occupies x ∈ [-sx/2, sx/2], y ∈ [-sy/2, sy/2], z ∈ [0, sz]; the feature is centred on the
top face, its axis along +z; a boss spans z ∈ [sz, sz + h], a hole z ∈ [sz - d, sz].

Every triangle is oriented by an outward direction known from the construction, so the mesh
is consistently wound with outward normals. :func:`box_with_round_feature_contains` is the
exact point-membership test for the same solid (used where a surface-only collision check
would miss a primitive lying wholly inside the part).
"""

from __future__ import annotations

import math

import numpy as np


def _ring(radius: float, z: float, sections: int) -> np.ndarray:
    a = 2.0 * math.pi * np.arange(sections) / sections
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(sections, z)])


class _Builder:
    def __init__(self) -> None:
        self.vertices: list[np.ndarray] = []
        self.faces: list[tuple[int, int, int]] = []

    def add(self, pts: np.ndarray) -> list[int]:
        start = len(self.vertices)
        self.vertices.extend(np.atleast_2d(pts))
        return list(range(start, start + len(np.atleast_2d(pts))))

    def tri(self, a: int, b: int, c: int, outward: np.ndarray) -> None:
        va, vb, vc = self.vertices[a], self.vertices[b], self.vertices[c]
        n = np.cross(vb - va, vc - va)
        if float(np.dot(n, outward)) < 0.0:
            b, c = c, b
        self.faces.append((a, b, c))


def box_with_round_feature(
    size, radius: float, feature_height: float, sections: int = 32
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(N, 3)`` and triangles ``(M, 3)`` of a box with a boss or blind hole on top.

    Args:
        size: box edge lengths ``(sx, sy, sz)`` (m).
        radius: radius of the boss or hole (m); must fit inside the top face.
        feature_height: ``h > 0`` for a boss of height h, ``-d < 0`` for a hole of depth d
            (``d < sz``), 0 for a plain box (m).
        sections: number of sides of the polygon approximating the circle (multiple of 4).

    Raises:
        ValueError: inconsistent dimensions (the caller names the file).
    """
    sx, sy, sz = (float(v) for v in size)
    if min(sx, sy, sz) <= 0:
        raise ValueError(f"box size must be positive, got {list(size)}")
    if sections < 8 or sections % 4:
        raise ValueError(f"sections must be a multiple of 4 and >= 8, got {sections}")
    h = float(feature_height)
    b = _Builder()
    hx, hy = sx / 2.0, sy / 2.0
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])  # CCW from +x+y
    bottom = b.add(np.column_stack([corners, np.zeros(4)]))
    top = b.add(np.column_stack([corners, np.full(4, sz)]))
    down, up = np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0])
    b.tri(bottom[0], bottom[1], bottom[2], down)
    b.tri(bottom[0], bottom[2], bottom[3], down)
    for i in range(4):
        j = (i + 1) % 4
        mid = (corners[i] + corners[j]) / 2.0
        out = np.array([mid[0], mid[1], 0.0])
        b.tri(bottom[i], bottom[j], top[j], out)
        b.tri(bottom[i], top[j], top[i], out)
    if h == 0.0:
        b.tri(top[0], top[1], top[2], up)
        b.tri(top[0], top[2], top[3], up)
        return np.array(b.vertices), np.array(b.faces, dtype=np.int64)
    if radius <= 0 or radius >= min(hx, hy):
        raise ValueError(f"feature radius {radius} must be in (0, {min(hx, hy)})")
    if h < 0 and -h >= sz:
        raise ValueError(f"hole depth {-h} must be less than the box height {sz}")
    n = sections
    rim = b.add(_ring(radius, sz, n))
    # Annulus of the top face between the rectangle and the rim: each rim segment is fanned
    # to the corner of its quadrant; one triangle per rectangle edge joins two corners to the
    # rim vertex facing that edge (angles 0, 90, 180, 270 degrees are rim vertices).
    q = n // 4
    edge_rim = [0, q, 2 * q, 3 * q]  # rim vertex facing edge +x, +y, -x, -y
    corner_of_edge = [(3, 0), (0, 1), (1, 2), (2, 3)]  # corners bounding each edge, CCW
    for e in range(4):
        ca, cb = corner_of_edge[e]
        b.tri(top[ca], top[cb], rim[edge_rim[e]], up)
    for k in range(n):
        quadrant = k // q  # segment k..k+1 lies between edge rims quadrant and quadrant+1
        b.tri(rim[k], rim[(k + 1) % n], top[quadrant], up)
    far = b.add(_ring(radius, sz + h, n))
    centre = b.add(np.array([0.0, 0.0, sz + h]))[0]
    for k in range(n):
        k1 = (k + 1) % n
        a = 2.0 * math.pi * (k + 0.5) / n
        radial = np.array([math.cos(a), math.sin(a), 0.0])
        wall_out = radial if h > 0 else -radial
        b.tri(rim[k], rim[k1], far[k1], wall_out)
        b.tri(rim[k], far[k1], far[k], wall_out)
        b.tri(centre, far[k], far[k1], up)  # boss tip faces +z; hole floor faces +z (void)
    return np.array(b.vertices), np.array(b.faces, dtype=np.int64)


def box_with_round_feature_contains(
    points: np.ndarray, size, radius: float, feature_height: float, tol: float = 0.0
) -> np.ndarray:
    """Boolean mask of the points ``(N, 3)`` strictly inside the solid (by more than ``tol``).

    The exact solid (a circle, not the polygon of the mesh); used for the inside test.
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))
    sx, sy, sz = (float(v) for v in size)
    h = float(feature_height)
    r_xy = np.hypot(p[:, 0], p[:, 1])
    in_box = (
        (np.abs(p[:, 0]) < sx / 2 - tol)
        & (np.abs(p[:, 1]) < sy / 2 - tol)
        & (p[:, 2] > tol)
        & (p[:, 2] < sz - tol)
    )
    if h > 0:
        in_boss = (r_xy < radius - tol) & (p[:, 2] >= sz - tol) & (p[:, 2] < sz + h - tol)
        return in_box | in_boss
    if h < 0:
        in_hole = (r_xy < radius + tol) & (p[:, 2] > sz + h - tol)
        return in_box & ~in_hole
    return in_box
