"""Item 2: stable pose classes from the meshes, merged by symmetry; placements and
canonicalization."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from iras.geometry import (
    canonicalize,
    classify_orientation,
    load_part,
    load_parts,
    placement_transform,
    pose_class,
    stable_pose_classes,
)
from iras.geometry.errors import UnknownName
from iras.geometry.stable_poses import part_symmetries, placement_yaws
from iras.geometry.tolerances import PLACEMENT_YAW_STEP
from iras.geometry.transforms import make_transform, rotx, transform_points


def test_at_least_three_classes_with_probabilities(part):
    classes = stable_pose_classes(part)
    assert len(classes) >= 3
    assert sum(c.probability for c in classes) == pytest.approx(1.0, abs=1e-9)
    assert all(c.probability > 0 for c in classes)
    assert [c.probability for c in classes] == sorted(
        (c.probability for c in classes), reverse=True
    )
    names = [c.name for c in classes]
    assert len(set(names)) == len(names)
    for c in classes:
        assert c.name == f"{part.name}_{c.face}"
        assert c.face in part.faces and c.face in c.faces


def test_canonical_pose_rests_on_the_contact_face(part):
    for c in stable_pose_classes(part):
        T = c.T_table_part
        verts = transform_points(T, part.mesh.vertices)
        assert verts[:, 2].min() == pytest.approx(0.0, abs=1e-12)
        assert verts[:, 2].max() == pytest.approx(c.height, abs=1e-12)
        face = part.face(c.face)
        assert np.allclose(T[:3, :3] @ face.normal, [0, 0, -1], atol=1e-9)
        assert transform_points(T, face.point)[2] == pytest.approx(0.0, abs=1e-12)
        com = transform_points(T, part.center_mass)
        assert np.allclose(com[:2], 0.0, atol=1e-12)
        # stable: the centre of mass projects strictly inside the support polygon
        support = verts[np.abs(verts[:, 2]) < 1e-9][:, :2]
        hull = ConvexHull(support)
        margins = hull.equations[:, :2] @ com[:2] + hull.equations[:, 2]
        assert np.all(margins < -1e-4)


def test_symmetric_faces_are_merged():
    block = load_part("block")
    # the block (a box with a centred blind hole) has the half-turn about its hole axis
    syms = part_symmetries(block)
    assert len(syms) == 2
    assert np.allclose(syms[0], np.eye(3))
    classes = {c.name: c for c in stable_pose_classes(block)}
    # bottom and top differ (the hole), the long and short sides pair up
    assert "block_bottom" in classes and "block_top" in classes
    side_classes = [c for c in classes.values() if c.face not in ("top", "bottom")]
    assert sorted(f for c in side_classes for f in c.faces) == ["xneg", "xpos", "yneg", "ypos"]
    assert all(len(c.faces) == 2 for c in side_classes)


def test_probabilities_bound_by_direct_hits():
    """Independent check of the quasi-static probabilities: a random gravity direction whose
    ray from the centre of mass leaves the convex hull through a stable facet comes to rest
    on that facet, so the share of such directions is a lower bound of its class's
    probability (up to sampling noise)."""
    rng = np.random.default_rng(3)
    for part in load_parts().values():
        hull = part.mesh.convex_hull
        d = rng.normal(size=(3000, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        n = hull.face_normals
        off = np.einsum("ij,ij->i", n, hull.triangles[:, 0]) - n @ part.center_mass
        cos = d @ n.T
        t = np.where(cos > 1e-12, off[None, :] / np.maximum(cos, 1e-12), np.inf)
        hit = n[np.argmin(t, axis=1)]
        syms = part_symmetries(part)
        for cl in stable_pose_classes(part):
            share = np.mean(np.max([hit @ (S.T @ cl.normal) for S in syms], axis=0) > 1 - 1e-6)
            assert share <= cl.probability + 0.03, (part.name, cl.name, share, cl.probability)


def test_placement_and_canonicalize_round_trip(part):
    rng = np.random.default_rng(11)
    for c in stable_pose_classes(part):
        for yaw in rng.uniform(-math.pi, math.pi, size=8):
            xy = rng.uniform(0.5, 0.9, size=2)
            T = placement_transform(c, yaw, xy)
            assert transform_points(T, part.center_mass)[:2] == pytest.approx(xy)
            cls, yaw2, Tc = canonicalize(part, T)
            assert cls.name == c.name
            assert np.allclose(Tc, T, atol=1e-9)
            assert math.cos(yaw2 - yaw) == pytest.approx(1.0, abs=1e-12)


def test_canonicalize_symmetric_face():
    block = load_part("block")
    cls = pose_class(block, "block_bottom")
    # lying on ypos is the class whose representative is its symmetric partner
    side = next(c for c in stable_pose_classes(block) if "ypos" in c.faces)
    R = Rotation.align_vectors([[0, 0, -1]], [block.face("ypos").normal])[0].as_matrix()
    T = make_transform(R, [0.7, 0.0, 0.1])
    found, _, Tc = canonicalize(block, T)
    assert found.name == side.name
    # the canonical frame is the same solid: same vertex set, resting on the representative
    v1 = transform_points(T, block.mesh.vertices)
    v2 = transform_points(Tc, block.mesh.vertices)
    assert np.allclose(np.sort(v1, axis=0), np.sort(v2, axis=0), atol=1e-9)
    assert np.allclose(Tc[:3, :3] @ block.face(side.face).normal, [0, 0, -1], atol=1e-9)
    assert cls.name == "block_bottom"


def test_unstable_orientation_is_no_class():
    block = load_part("block")
    T = make_transform(rotx(math.radians(45)))
    assert classify_orientation(block, T[:3, :3]) is None
    with pytest.raises(UnknownName, match="stable pose"):
        canonicalize(block, T)
    with pytest.raises(UnknownName, match="pose class"):
        pose_class(block, "block_lid")


def test_placement_yaws_quantized_modulo_symmetry():
    block = load_part("block")
    full = round(2 * math.pi / PLACEMENT_YAW_STEP)
    bottom = placement_yaws(block, pose_class(block, "block_bottom"))
    # the half-turn about the hole axis makes yaw and yaw + π one placement
    assert len(bottom) == full // 2
    assert np.allclose(np.diff(bottom), PLACEMENT_YAW_STEP)
    # on a side, the half-turn symmetry flips the part over: every yaw is distinct
    side = next(c for c in stable_pose_classes(block) if c.face not in ("top", "bottom"))
    assert len(placement_yaws(block, side)) == full


def test_every_class_shows_a_fiducial_from_above(part):
    """Sec. IX: the pose in a class is measured from the fiducial mark seen from above, so
    in every class (and on every face equivalent to it) some mark faces up, unoccluded."""
    for c in stable_pose_classes(part):
        for face in c.faces:
            R = Rotation.align_vectors([[0, 0, -1]], [part.face(face).normal])[0].as_matrix()
            up = [f for f in part.fiducials if (R @ part.face(f.face).normal)[2] > 1 - 1e-9]
            assert up, (c.name, face)
            # nothing of the part lies above the mark: rays straight up from its corners
            # (moved 0.5 mm into the mark) stay outside the solid
            T = make_transform(R)
            verts = up[0].vertices
            inner = verts + 0.1 * (verts.mean(axis=0) - verts)
            heights = np.linspace(5e-4, 0.12, 60)
            pts_world = np.vstack(
                [transform_points(T, inner) + np.array([0, 0, h]) for h in heights]
            )
            pts_part = transform_points(np.linalg.inv(T), pts_world)
            assert not part.contains(pts_part).any(), (c.name, face)
