"""The parametric meshes against their exact solids, the symmetry finder, and transforms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from iras.errors import InvalidValue
from iras.geometry.meshgen import box_with_round_feature, box_with_round_feature_contains
from iras.geometry.parts import winding_inside
from iras.geometry.symmetry import symmetry_rotations
from iras.geometry.transforms import (
    check_transform,
    invert,
    is_rotation,
    make_transform,
    perpendicular_basis,
    rot_axis,
    rotation_angle,
    rotz,
    rpy_to_matrix,
)


def test_mesh_matches_the_exact_solid(part):
    sh = part.shape
    lo, hi = part.mesh.bounds
    rng = np.random.default_rng(5)
    pts = rng.uniform(lo - 0.005, hi + 0.005, size=(3000, 3))
    exact = box_with_round_feature_contains(pts, sh["size"], sh["radius"], sh["height"], 0.0)
    mesh = winding_inside(part.mesh.triangles, pts)
    # the 32-gon differs from the circle by at most r (1 - cos(pi/32)) ~ 0.06 mm
    r = sh["radius"]
    rad = np.hypot(pts[:, 0], pts[:, 1])
    near_circle = np.abs(rad - r) < r * (1 - math.cos(math.pi / 32)) + 1e-9
    assert np.array_equal(mesh[~near_circle], exact[~near_circle])
    # volume: box ± cylinder, with the polygon's area
    sx, sy, sz = sh["size"]
    poly = 0.5 * 32 * r * r * math.sin(2 * math.pi / 32)
    assert part.mesh.volume == pytest.approx(sx * sy * sz + poly * sh["height"], rel=1e-9)


def test_bad_parametric_shapes():
    with pytest.raises(ValueError):
        box_with_round_feature(np.array([0.04, 0.04, 0.02]), 0.03, 0.01, 32)  # wider than box
    with pytest.raises(ValueError):
        box_with_round_feature(np.array([0.04, 0.04, 0.02]), 0.01, -0.03, 32)  # through


def test_symmetries_of_a_cube_and_a_block():
    import trimesh

    cube = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    assert len(symmetry_rotations(cube)) == 24
    brick = trimesh.creation.box(extents=(3.0, 2.0, 1.0))
    syms = symmetry_rotations(brick)
    assert len(syms) == 4  # identity and the three half-turns
    for S in syms:
        assert is_rotation(S, 1e-12)


def test_transforms():
    rng = np.random.default_rng(9)
    for _ in range(50):
        R = Rotation.random(random_state=rng).as_matrix()
        T = make_transform(R, rng.normal(size=3))
        assert np.allclose(invert(T) @ T, np.eye(4), atol=1e-12)
        axis, angle = rng.normal(size=3), rng.uniform(0, math.pi)
        Ra = rot_axis(axis, angle)
        ref = Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_matrix()
        assert np.allclose(Ra, ref, atol=1e-12)
        assert rotation_angle(Ra) == pytest.approx(angle, abs=1e-7)
        n = rng.normal(size=3)
        u, v = perpendicular_basis(n)
        assert np.allclose(np.cross(u, v), n / np.linalg.norm(n), atol=1e-12)
    rpy = (0.1, -0.2, 0.3)
    ref = Rotation.from_euler("xyz", rpy).as_matrix()  # extrinsic x, y, z = Rz Ry Rx
    assert np.allclose(rpy_to_matrix(rpy), ref, atol=1e-12)
    assert np.allclose(rotz(math.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    with pytest.raises(InvalidValue, match="shape"):
        check_transform(np.eye(3), "x")
    bad = np.eye(4)
    bad[3, 0] = 1
    with pytest.raises(InvalidValue, match="last row"):
        check_transform(bad, "x")
    with pytest.raises(InvalidValue, match="NaN"):
        check_transform(np.full((4, 4), np.nan), "x")
