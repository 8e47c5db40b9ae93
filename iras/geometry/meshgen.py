"""Watertight triangle meshes built from parametric shape descriptions, without booleans.

One shape kind covers the paper's parts: a rectangular box with a round feature on its top
face, either a boss (the peg's shaft) or a blind hole (the block's hole). Frame: the box
occupies x ∈ [-sx/2, sx/2], y ∈ [-sy/2, sy/2], z ∈ [0, sz]; the feature is centred on the
top face, its axis along +z; a boss spans z ∈ [sz, sz + h], a hole z ∈ [sz - d, sz].
:func:`box_with_box_feature` is the same box with a rectangular boss or pocket (the shaft
and hole of a prismatic mate), its sides along x and y.
:func:`box_with_hole_grid` makes the same box with a grid of blind holes (the six-hole
``block6`` of the k-peg goals, written out as an explicit mesh by
``scripts/make_block6.py``).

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


def box_with_box_feature(
    size, feature_size, feature_height: float, center=(0.0, 0.0)
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(N, 3)`` and triangles ``(M, 3)`` of a box with a rectangular boss or
    pocket on top.

    The box occupies x ∈ [-sx/2, sx/2], y ∈ [-sy/2, sy/2], z ∈ [0, sz]; the feature, a
    rectangle ``fx`` × ``fy`` with its sides along x and y centred at ``center`` on the top
    face, is a boss spanning z ∈ [sz, sz + h] (``h > 0``) or a pocket z ∈ [sz + h, sz]
    (``h < 0``, ``-h < sz``). The top face around the feature is four trapezoids (two
    triangles each); each wall and the boss's tip (the pocket's floor) two triangles.

    Args:
        size: box edge lengths ``(sx, sy, sz)`` (m).
        feature_size: the feature's sides ``(fx, fy)`` (m); it must lie strictly inside the
            top face.
        feature_height: ``h > 0`` for a boss of height h, ``-d < 0`` for a pocket of depth d,
            0 for a plain box (m).
        center: the feature's centre ``(cx, cy)`` on the top face (m).

    Raises:
        ValueError: inconsistent dimensions (the caller names the file).
    """
    sx, sy, sz = (float(v) for v in size)
    if min(sx, sy, sz) <= 0:
        raise ValueError(f"box size must be positive, got {list(size)}")
    h = float(feature_height)
    if h == 0.0:
        return box_with_round_feature(size, 0.0, 0.0)
    fx, fy = (float(v) for v in feature_size)
    cx, cy = (float(v) for v in center)
    if min(fx, fy) <= 0:
        raise ValueError(f"feature size must be positive, got {list(feature_size)}")
    hx, hy = sx / 2.0, sy / 2.0
    if abs(cx) + fx / 2.0 >= hx or abs(cy) + fy / 2.0 >= hy:
        raise ValueError(
            f"feature {fx} x {fy} at ({cx}, {cy}) must lie inside the {sx} x {sy} top face"
        )
    if h < 0 and -h >= sz:
        raise ValueError(f"pocket depth {-h} must be less than the box height {sz}")
    b = _Builder()
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])  # CCW from +x+y
    inner = np.array([[fx, fy], [-fx, fy], [-fx, -fy], [fx, -fy]]) / 2.0 + [cx, cy]
    bottom = b.add(np.column_stack([corners, np.zeros(4)]))
    top = b.add(np.column_stack([corners, np.full(4, sz)]))
    rim = b.add(np.column_stack([inner, np.full(4, sz)]))
    far = b.add(np.column_stack([inner, np.full(4, sz + h)]))
    down, up = np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0])
    b.tri(bottom[0], bottom[1], bottom[2], down)
    b.tri(bottom[0], bottom[2], bottom[3], down)
    sides = [np.array([0.0, 1.0, 0.0]), np.array([-1.0, 0.0, 0.0])]
    sides += [-sides[0], -sides[1]]  # the side between corners i and i + 1: +y, -x, -y, +x
    for i in range(4):
        j = (i + 1) % 4
        out = sides[i]
        b.tri(bottom[i], bottom[j], top[j], out)
        b.tri(bottom[i], top[j], top[i], out)
        b.tri(top[i], top[j], rim[j], up)  # the trapezoid of the top face on this side
        b.tri(top[i], rim[j], rim[i], up)
        wall_out = out if h > 0 else -out
        b.tri(rim[i], rim[j], far[j], wall_out)
        b.tri(rim[i], far[j], far[i], wall_out)
    b.tri(far[0], far[1], far[2], up)  # boss tip faces +z; pocket floor faces +z (void)
    b.tri(far[0], far[2], far[3], up)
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


def box_with_hole_grid(
    size, xs, ys, radius: float, depth: float, sections: int = 32
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(N, 3)`` and triangles ``(M, 3)`` of a box with a grid of blind round holes.

    The box occupies x ∈ [-sx/2, sx/2], y ∈ [-sy/2, sy/2], z ∈ [0, sz]; a blind hole of
    ``radius`` and ``depth`` opens in the top face at every ``(x, y)`` of ``xs`` × ``ys``
    (axis +z, floor at z = sz - depth). The top face is cut into one rectangular cell per
    hole, bounded by the midlines between neighbouring holes and by the box's edges, and each
    cell is triangulated as :func:`box_with_round_feature` triangulates its top face (each
    rim quarter fanned to its cell corner, one triangle per cell edge): a hole need not be
    centred in its cell. Neighbouring cells share their corners, so the mesh is watertight;
    each side face is fanned from a bottom corner to the cell corners along its top edge.

    Args:
        size: box edge lengths ``(sx, sy, sz)`` (m).
        xs, ys: the hole centres' x and y coordinates (m), each strictly increasing.
        radius: hole radius (m); every hole must lie strictly inside its cell.
        depth: hole depth (m), ``0 < depth < sz``.
        sections: sides of the polygon approximating each circle (multiple of 4, >= 8).

    Raises:
        ValueError: inconsistent dimensions.
    """
    sx, sy, sz = (float(v) for v in size)
    if min(sx, sy, sz) <= 0:
        raise ValueError(f"box size must be positive, got {list(size)}")
    if sections < 8 or sections % 4:
        raise ValueError(f"sections must be a multiple of 4 and >= 8, got {sections}")
    r, d = float(radius), float(depth)
    if r <= 0 or not 0 < d < sz:
        raise ValueError(f"need radius > 0 and 0 < depth < {sz}, got {r}, {d}")
    hx, hy = sx / 2.0, sy / 2.0
    cuts = []
    for name, cs, h in (("xs", xs, hx), ("ys", ys, hy)):
        c = np.asarray(cs, dtype=float)
        if c.ndim != 1 or len(c) == 0 or np.any(np.diff(c) <= 0):
            raise ValueError(f"{name} must be a strictly increasing list, got {list(cs)}")
        g = np.concatenate([[-h], (c[1:] + c[:-1]) / 2.0, [h]])
        if np.any(c - r <= g[:-1]) or np.any(c + r >= g[1:]):
            raise ValueError(f"a hole of radius {r} at {name} = {c.tolist()} leaves its cell")
        cuts.append((c, g))
    (cx, gx), (cy, gy) = cuts
    nx, ny = len(cx), len(cy)
    b = _Builder()
    down, up = np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0])
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])  # CCW from +x+y
    bottom = b.add(np.column_stack([corners, np.zeros(4)]))
    b.tri(bottom[0], bottom[1], bottom[2], down)
    b.tri(bottom[0], bottom[2], bottom[3], down)
    # top grid points (the cell corners), index [i][j] for (gx[i], gy[j])
    top = [[b.add(np.array([gx[i], gy[j], sz]))[0] for j in range(ny + 1)] for i in range(nx + 1)]
    # side faces: each from its two bottom corners to the cell corners along its top edge
    sides = (
        (np.array([1.0, 0.0, 0.0]), bottom[3], bottom[0], [top[nx][j] for j in range(ny + 1)]),
        (np.array([0.0, 1.0, 0.0]), bottom[0], bottom[1], [top[i][ny] for i in range(nx, -1, -1)]),
        (np.array([-1.0, 0.0, 0.0]), bottom[1], bottom[2], [top[0][j] for j in range(ny, -1, -1)]),
        (np.array([0.0, -1.0, 0.0]), bottom[2], bottom[3], [top[i][0] for i in range(nx + 1)]),
    )
    for out, b0, b1, edge in sides:
        b.tri(b0, b1, edge[-1], out)
        for k in range(len(edge) - 1):
            b.tri(b0, edge[k + 1], edge[k], out)
    n, q = sections, sections // 4
    ring = _ring(r, 0.0, n)[:, :2]
    for i in range(nx):
        for j in range(ny):
            centre_xy = np.array([cx[i], cy[j]])
            cell = [top[i + 1][j + 1], top[i][j + 1], top[i][j], top[i + 1][j]]  # as corners
            rim = b.add(np.column_stack([ring + centre_xy, np.full(n, sz)]))
            edge_rim = [0, q, 2 * q, 3 * q]  # rim vertex facing edge +x, +y, -x, -y
            corner_of_edge = [(3, 0), (0, 1), (1, 2), (2, 3)]
            for e in range(4):
                ca, cb = corner_of_edge[e]
                b.tri(cell[ca], cell[cb], rim[edge_rim[e]], up)
            for k in range(n):
                b.tri(rim[k], rim[(k + 1) % n], cell[k // q], up)
            far = b.add(np.column_stack([ring + centre_xy, np.full(n, sz - d)]))
            centre = b.add(np.array([cx[i], cy[j], sz - d]))[0]
            for k in range(n):
                k1 = (k + 1) % n
                a = 2.0 * math.pi * (k + 0.5) / n
                inward = -np.array([math.cos(a), math.sin(a), 0.0])  # the wall faces the void
                b.tri(rim[k], rim[k1], far[k1], inward)
                b.tri(rim[k], far[k1], far[k], inward)
                b.tri(centre, far[k], far[k1], up)
    return np.array(b.vertices), np.array(b.faces, dtype=np.int64)


def box_with_hole_grid_contains(
    points: np.ndarray, size, xs, ys, radius: float, depth: float, tol: float = 0.0
) -> np.ndarray:
    """Boolean mask of the points ``(N, 3)`` strictly inside the solid of
    :func:`box_with_hole_grid` (by more than ``tol``), with exact circles."""
    p = np.atleast_2d(np.asarray(points, dtype=float))
    sx, sy, sz = (float(v) for v in size)
    inside = (
        (np.abs(p[:, 0]) < sx / 2 - tol)
        & (np.abs(p[:, 1]) < sy / 2 - tol)
        & (p[:, 2] > tol)
        & (p[:, 2] < sz - tol)
    )
    in_hole = np.zeros(len(p), dtype=bool)
    for x in xs:
        for y in ys:
            in_hole |= np.hypot(p[:, 0] - x, p[:, 1] - y) < radius + tol
    return inside & ~(in_hole & (p[:, 2] > sz - depth - tol))
