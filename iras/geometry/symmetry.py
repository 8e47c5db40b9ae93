"""Proper rotational symmetries of a part: rotations about its centre of mass that map the
mesh onto itself.

Stable poses that such a rotation carries onto one another are one pose class (the part looks
and behaves the same), so :mod:`iras.geometry.stable_poses` merges them.

The rotations mapping a finite point set onto itself (about a fixed centre) form a finite
group, and the search below finds all of it, for any shape (a prism of any number of sides; a
round shaft approximated by N sections is exactly N-fold, as the mesh says). The point set is
the mesh's corners (:func:`corner_vertices`): vertices that only triangulate a flat patch or
a straight edge would otherwise hide a symmetry of the solid.

1. Two *anchor* corners ``a`` and ``b`` (off the centre, far from collinear with it) are
   chosen, each from a small *shell* (corners at the same distance from the centre, within
   :data:`~iras.geometry.tolerances.SYMMETRY_TOL`). A symmetry ``S`` must carry ``a`` to a
   corner ``a'`` of a's shell and ``b`` to a corner ``b'`` of b's shell with
   ``a'·b' = a·b``; the pair ``(a', b')`` fixes ``S``. Every admissible pair is a candidate,
   so no symmetry is missed. (The search this replaces tried only the signed axis
   permutations and the turns by 2π/k about the principal axes of inertia: it missed the
   turns by 2πj/k, j > 1, e.g. 240° and 300° of a hexagonal prism, and the half-turns about
   axes that are neither part axes nor principal axes, which for a regular prism are
   arbitrary in the plane where the inertia is degenerate.)
2. A candidate is kept when every corner lands within ``SEARCH_FACTOR · SYMMETRY_TOL`` of a
   corner and, once the rotation is refit (Kabsch) to that correspondence, within
   ``SYMMETRY_TOL`` of it. A result within rounding of a signed axis permutation is made
   exact.
3. The set is closed under composition (a product not yet found is verified the same way);
   with the exhaustive candidates this only guards against tolerance effects.

Cost: a KD-tree query of a few corners per candidate pair, of all corners only for those that
pass: 2-6 ms for the shipped parts, about 10 ms for a 32-section cylinder (64 rotations).
"""

from __future__ import annotations

import math

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from iras.geometry.tolerances import SYMMETRY_TOL
from iras.types import Mat3

#: Candidates are screened with a tolerance this many times ``tol`` (the rotation fixed by two
#: anchor vertices is only as exact as those vertices), then refit and verified with ``tol``.
SEARCH_FACTOR = 10.0

#: An anchor pair is well conditioned when the sine of the angle between the two anchors (seen
#: from the centre) is at least this.
_ANCHOR_SINE = 0.5

#: Vertices screened per candidate before the whole vertex set is checked.
_SCREEN_VERTICES = 16


def _frames(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Orthonormal frames ``(..., 3, 3)`` (columns: û, the part of v normal to û, their
    cross product) of the vector pairs ``u``, ``v`` ``(..., 3)``."""
    e1 = u / np.linalg.norm(u, axis=-1, keepdims=True)
    w = v - np.sum(v * e1, axis=-1, keepdims=True) * e1
    e2 = w / np.linalg.norm(w, axis=-1, keepdims=True)
    return np.stack([e1, e2, np.cross(e1, e2)], axis=-1)


def _shell_counts(r: np.ndarray, tol: float) -> np.ndarray:
    """For each radius, how many radii lie within ``tol`` of it."""
    rs = np.sort(r)
    return np.searchsorted(rs, r + tol, side="right") - np.searchsorted(rs, r - tol, side="left")


def _anchors(rel: np.ndarray, tol: float) -> tuple[int, int] | None:
    """Two vertex indices ``(a, b)`` off the centre, not collinear with it, each from a small
    shell (fewest candidate images); None when all vertices lie on one line through the
    centre (no solid)."""
    r = np.linalg.norm(rel, axis=1)
    counts = _shell_counts(r, tol)
    off = r > max(SEARCH_FACTOR * tol, 1e-3 * float(r.max()))
    idx = np.flatnonzero(off)
    a = int(idx[np.lexsort((-r[idx], counts[idx]))[0]])
    sine = np.linalg.norm(np.cross(rel[a], rel), axis=1) / (r[a] * np.maximum(r, 1e-300))
    good = np.flatnonzero(off & (sine >= _ANCHOR_SINE))
    if len(good) == 0:  # a very flat point set: take the best-conditioned partner
        best = float(sine[off].max())
        if best < 1e-6:
            return None
        good = np.flatnonzero(off & (sine >= 0.5 * best))
    b = int(good[np.lexsort((-(r[good] * sine[good]), counts[good]))[0]])
    return a, b


def corner_vertices(mesh: trimesh.Trimesh, tol: float = SYMMETRY_TOL) -> np.ndarray:
    """Indices of the vertices that are corners of the solid, not artefacts of its
    triangulation.

    A vertex is dropped when all its edges are flat (it lies inside a planar patch, e.g. the
    centre of a fan-triangulated cap) or when exactly two of them are creases and it lies
    within ``tol`` of the straight line through their other ends (a point inside a straight
    edge, e.g. where an annulus meets a polygon). An edge is a crease when the third vertex
    of either of its triangles lies more than ``tol`` off the plane of the other. A mesh that
    is not watertight (or has fewer than four corners) keeps all its vertices.
    """
    v = np.asarray(mesh.vertices, dtype=float)
    every = np.arange(len(v))
    if len(v) < 5 or not mesh.is_watertight:
        return every
    edges = np.asarray(mesh.face_adjacency_edges)
    pairs = np.asarray(mesh.face_adjacency)
    unshared = np.asarray(mesh.face_adjacency_unshared)
    normals = np.asarray(mesh.face_normals)
    base = v[edges[:, 0]]
    # how far each triangle's third vertex lies off the plane of the other triangle
    off = np.maximum(
        np.abs(np.einsum("ij,ij->i", normals[pairs[:, 0]], v[unshared[:, 1]] - base)),
        np.abs(np.einsum("ij,ij->i", normals[pairs[:, 1]], v[unshared[:, 0]] - base)),
    )
    crease = edges[off > tol]
    count = np.bincount(crease.ravel(), minlength=len(v))
    keep = count > 0
    two = np.flatnonzero(count == 2)
    if len(two):
        ends = np.concatenate([crease, crease[:, ::-1]])  # (vertex, other end)
        ends = ends[np.argsort(ends[:, 0], kind="stable")]
        start = np.searchsorted(ends[:, 0], two)
        u, w = v[ends[start, 1]], v[ends[start + 1, 1]]
        d = w - u
        off = np.linalg.norm(np.cross(v[two] - u, d), axis=1) / np.linalg.norm(d, axis=1)
        between = np.einsum("ij,ij->i", v[two] - u, v[two] - w) < 0
        keep[two[(off <= tol) & between]] = False
    corners = np.flatnonzero(keep)
    return corners if len(corners) >= 4 else every


def _snap(R: np.ndarray) -> np.ndarray:
    """The rotations ``(K, 3, 3)``, each made exact when it is a signed axis permutation up
    to rounding."""
    E = np.round(R)
    exact = np.all(np.abs(R - E) < 1e-9, axis=(1, 2)) & np.all(np.abs(E).sum(axis=1) == 1, axis=1)
    out = R.copy()
    out[exact] = E[exact] + 0.0  # + 0.0: no negative zeros
    return out


class _Group:
    """The symmetries found so far, each with the anchor images that identify it."""

    def __init__(self, rel: np.ndarray, tol: float, a: int, b: int) -> None:
        self.rel, self.tol, self.a, self.b = rel, tol, a, b
        self.tree = cKDTree(rel)
        self.mats: list[Mat3] = []
        self.images: list[tuple[int, int]] = []  # (vertex of S a, vertex of S b)
        self.perms: list[np.ndarray] = []  # vertex i goes to vertex perm[i]
        self._seen: set[tuple[int, int]] = set()

    def _query(self, S: np.ndarray, bound: float) -> tuple[np.ndarray, np.ndarray]:
        """Nearest vertex (distance, index) ``(C, N)`` of every vertex turned by each ``S``."""
        mapped = np.einsum("cij,pj->cpi", S, self.rel).reshape(-1, 3)
        dist, idx = self.tree.query(mapped, distance_upper_bound=2.0 * bound)
        return dist.reshape(len(S), -1), idx.reshape(len(S), -1)

    def verify(self, S: np.ndarray) -> int:
        """Add the candidates ``S`` ``(C, 3, 3)`` that are symmetries: every vertex lands
        within ``SEARCH_FACTOR · tol`` of a vertex, and within ``tol`` of that same vertex
        once the rotation is refit (Kabsch) to this correspondence. Returns how many were
        new."""
        added = 0
        chunk = max(1, (1 << 18) // len(self.rel))
        for start in range(0, len(S), chunk):
            dist, idx = self._query(S[start : start + chunk], SEARCH_FACTOR * self.tol)
            idx = idx[np.all(dist <= SEARCH_FACTOR * self.tol, axis=1)]
            if not len(idx):
                continue
            U, _, Vt = np.linalg.svd(np.einsum("kpi,pj->kij", self.rel[idx], self.rel))
            U[:, :, 2] *= np.sign(np.linalg.det(U @ Vt))[:, None]  # proper rotations only
            R = _snap(U @ Vt)
            miss = np.linalg.norm(np.einsum("kij,pj->kpi", R, self.rel) - self.rel[idx], axis=2)
            for k in np.flatnonzero(np.all(miss <= self.tol, axis=1)):
                key = (int(idx[k, self.a]), int(idx[k, self.b]))
                if key not in self._seen:
                    self._seen.add(key)
                    self.mats.append(R[k])
                    self.images.append(key)
                    self.perms.append(idx[k])
                    added += 1
        return added

    def close(self) -> None:
        """Add the products of found symmetries that are not found yet (verified like any
        candidate), until the set is closed under composition."""
        while True:
            P = np.asarray(self.perms)
            n = len(self.rel)
            # (S_i S_j) a = S_i (S_j a): the image of a under the product is P[i, P[j, a]]
            code = P[:, P[:, self.a]] * n + P[:, P[:, self.b]]
            known = np.array([ia * n + ib for ia, ib in self.images])
            i, j = np.nonzero(~np.isin(code, known))
            if not len(i):
                return
            G = np.asarray(self.mats)
            if not self.verify(np.einsum("kij,kjl->kil", G[i], G[j])):
                return  # products off by more than the tolerance: keep what verified


def _sort_key(S: Mat3) -> tuple:
    """Identity first, then by rotation angle, then by matrix entries (deterministic)."""
    angle = math.acos(max(-1.0, min(1.0, (float(np.trace(S)) - 1.0) / 2.0)))
    return (round(angle, 9), *(-round(float(x), 9) for x in S.ravel()))


def symmetry_rotations(
    mesh: trimesh.Trimesh, center: np.ndarray | None = None, tol: float = SYMMETRY_TOL
) -> list[Mat3]:
    """The rotations ``S`` (part frame) with ``S (v - c) + c`` a vertex for every corner
    ``v`` of the mesh (:func:`corner_vertices`).

    Args:
        mesh: the part mesh.
        center: the centre ``c`` (m); the centre of mass if None.
        tol: how close each mapped vertex must land (m).

    Returns:
        All such rotations (a finite group), identity first, then by increasing rotation
        angle, without duplicates.
    """
    c = np.asarray(mesh.center_mass if center is None else center, dtype=float)
    rel = np.asarray(mesh.vertices, dtype=float)[corner_vertices(mesh, tol)] - c
    if len(rel) < 3 or float(np.linalg.norm(rel, axis=1).max()) <= SEARCH_FACTOR * tol:
        return [np.eye(3)]
    anchors = _anchors(rel, tol)
    if anchors is None:
        return [np.eye(3)]
    a, b = anchors
    r = np.linalg.norm(rel, axis=1)
    group = _Group(rel, tol, a, b)
    group.verify(np.eye(3)[None])
    # every symmetry takes a into its shell and b into its shell, keeping a·b
    shell_a = np.flatnonzero(np.abs(r - r[a]) <= tol)
    shell_b = np.flatnonzero(np.abs(r - r[b]) <= tol)
    dot_tol = 2.0 * (tol * (r[a] + r[b]) + tol * tol)
    dots = rel[shell_a] @ rel[shell_b].T
    ia, ib = np.nonzero(np.abs(dots - float(rel[a] @ rel[b])) <= dot_tol)
    ia, ib = shell_a[ia], shell_b[ib]
    ok = np.linalg.norm(np.cross(rel[ia], rel[ib]), axis=1) > 0.0
    ia, ib = ia[ok], ib[ok]
    if len(ia):
        # S F_ab = F_a'b' for the anchor frames: S = F_a'b' F_abᵀ
        cand = _frames(rel[ia], rel[ib]) @ _frames(rel[a], rel[b]).T
        # screen on a few vertices spread over the part before the full check
        probe = rel[:: max(1, len(rel) // _SCREEN_VERTICES)][:_SCREEN_VERTICES]
        mapped = np.einsum("cij,pj->cpi", cand, probe).reshape(-1, 3)
        bound = SEARCH_FACTOR * tol
        dist, _ = group.tree.query(mapped, distance_upper_bound=2.0 * bound)
        group.verify(cand[np.all(dist.reshape(len(cand), -1) <= bound, axis=1)])
    group.close()
    found = sorted(group.mats, key=_sort_key)
    return found if found and np.array_equal(found[0], np.eye(3)) else [np.eye(3), *found]
