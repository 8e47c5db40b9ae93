"""Proper rotational symmetries of a part: rotations about its centre of mass that map the
mesh onto itself.

Stable poses that such a rotation carries onto one another are one pose class (the part looks
and behaves the same), so :mod:`iras.geometry.stable_poses` merges them. Candidates are the 24
signed axis permutations of the part frame and the rotations by 2π/k (k = 2 … 12) about each
principal axis of inertia; a candidate is kept when every vertex lands on a vertex.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from iras.geometry.tolerances import SYMMETRY_TOL
from iras.geometry.transforms import rot_axis
from iras.types import Mat3


def _signed_permutations() -> list[Mat3]:
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            M = np.zeros((3, 3))
            for row, (col, s) in enumerate(zip(perm, signs, strict=True)):
                M[row, col] = s
            if np.linalg.det(M) > 0:
                out.append(M)
    return out


def symmetry_rotations(
    mesh: trimesh.Trimesh, center: np.ndarray | None = None, tol: float = SYMMETRY_TOL
) -> list[Mat3]:
    """The rotations ``S`` (part frame) with ``S (v - c) + c`` a vertex for every vertex ``v``.

    Args:
        mesh: the part mesh.
        center: the centre ``c`` (m); the centre of mass if None.
        tol: how close each mapped vertex must land (m).

    Returns:
        The symmetry rotations, identity first, without duplicates.
    """
    c = np.asarray(mesh.center_mass if center is None else center, dtype=float)
    rel = np.asarray(mesh.vertices, dtype=float) - c
    tree = cKDTree(rel)
    candidates = _signed_permutations()
    try:
        axes = np.asarray(mesh.principal_inertia_vectors, dtype=float)
    except (ValueError, np.linalg.LinAlgError):
        axes = np.eye(3)
    for axis in axes:
        for k in range(2, 13):
            candidates.append(rot_axis(axis, 2 * math.pi / k))
    found: list[Mat3] = []
    for S in candidates:
        if any(np.allclose(S, F, atol=1e-9) for F in found):
            continue
        dist, _ = tree.query(rel @ S.T, distance_upper_bound=10 * tol)
        if np.all(dist <= tol):
            found.append(S)
    found.sort(key=lambda S: -np.trace(S))  # identity (trace 3) first
    return found
