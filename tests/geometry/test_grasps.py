"""Item 3: quantized parallel-jaw grasps, stable ids, collision-free with the part and, per
stable pose class, with the table."""

from __future__ import annotations

import json
import re

import fcl
import numpy as np
import pytest

from iras.geometry import (
    grasp_by_id,
    grasps,
    gripper_collision_boxes,
    load_cell,
    load_part,
    pickup_grasps,
    placement_transform,
    stable_pose_classes,
)
from iras.geometry.collision import box_corners, part_collider, transform_boxes
from iras.geometry.errors import UnknownName
from iras.geometry.grasps import GraspQuantization, enumerate_grasps, grasp_is_free
from iras.geometry.parts import PART_DIR
from iras.geometry.tolerances import FINGER_PREGRASP_CLEARANCE
from iras.geometry.transforms import is_rotation


def test_grasp_ids_and_frames(part):
    gs = grasps(part)
    assert len(gs) >= 20
    assert [g.id for g in gs] == [f"{part.name}_g{k}" for k in range(1, len(gs) + 1)]
    gripper = load_cell().gripper
    for g in gs:
        assert re.fullmatch(rf"{part.name}_g\d+", g.id)
        T = g.T_part_tcp
        assert is_rotation(T[:3, :3], 1e-9) and np.allclose(T[3], [0, 0, 0, 1])
        assert abs(g.approach @ g.closing_axis) < 1e-12
        assert 0 < g.width < gripper.max_opening
        assert g.pregrasp_opening == pytest.approx(g.width + 2 * FINGER_PREGRASP_CLEARANCE)
        feat = part.grasp_features[g.feature]
        if feat.kind == "parallel_faces":
            f1, f2 = (part.face(f) for f in feat.faces)
            # the jaws close along the faces' normal, the TCP on their mid-plane
            assert abs(abs(g.closing_axis @ f1.normal) - 1) < 1e-12
            assert g.width == pytest.approx(f1.offset + f2.offset)
            assert f1.normal @ T[:3, 3] == pytest.approx((f1.offset - f2.offset) / 2)
            # both pads' centres project onto their faces
            for f, s in ((f1, 1), (f2, -1)):
                pad = T[:3, 3] + s * (g.width / 2) * (
                    g.closing_axis * np.sign(g.closing_axis @ f1.normal)
                )
                assert part.points_on_face(f.id, pad[None]).all()
        else:
            cyl = part.face(feat.faces[0])
            assert abs(g.closing_axis @ cyl.normal) < 1e-12
            assert g.width == pytest.approx(2 * cyl.radius)


def test_grasp_ids_are_stable_across_loads(tmp_path):
    part = load_part("peg")
    data = json.loads((PART_DIR / "peg.json").read_text())
    data["mates"] = []
    path = tmp_path / "peg.json"
    path.write_text(json.dumps(data))
    again = enumerate_grasps(load_part(path), load_cell().gripper)
    ref = grasps(part)
    assert [g.id.replace("peg_", "") for g in again] == [g.id.replace("peg_", "") for g in ref]
    for a, b in zip(again, ref, strict=True):
        assert np.array_equal(a.T_part_tcp, b.T_part_tcp)
    assert grasp_by_id(part, "peg_g7").T_part_tcp is ref[6].T_part_tcp
    with pytest.raises(UnknownName, match="grasp"):
        grasp_by_id(part, "peg_g100000")


def test_coarser_quantization_gives_fewer_grasps():
    part = load_part("block")
    coarse = grasps(part, GraspQuantization(position_step=0.03))
    assert 0 < len(coarse) < len(grasps(part))


def _fcl_box(size, T):
    return fcl.CollisionObject(fcl.Box(*map(float, size)), fcl.Transform(T[:3, :3], T[:3, 3]))


def test_grasps_are_free_of_the_part(part):
    """Independently of the grown boxes: the gripper at the closed width touches the part
    only with its pads, so the boxes shrunk by 1 mm do not collide with the mesh."""
    collider = part_collider(part)
    for g in grasps(part):
        boxes = gripper_collision_boxes(g.pregrasp_opening)
        shrunk = [(np.maximum(s - 0.002, 1e-4), T) for s, T in boxes]
        assert not collider.collides(transform_boxes(g.T_part_tcp, shrunk)), g.id


def test_pickup_grasps_per_class_are_free_of_the_table(part):
    cell = load_cell()
    size, T_table = cell.table.box
    table = _fcl_box(size, T_table)
    all_ids = {g.id for g in grasps(part)}
    for cls in stable_pose_classes(part):
        ok = pickup_grasps(part, cls)
        assert ok, f"no pickup grasp in {cls.name}"
        ok_ids = {g.id for g in ok}
        assert ok_ids < all_ids  # the table rules some out
        assert {g.id for g in pickup_grasps(part, cls.name)} == ok_ids
        T_world = placement_transform(cls, 0.4, (0.7, 0.0))
        for g in grasps(part):
            world = transform_boxes(T_world, list(g.boxes_part))
            hits = any(
                fcl.collide(_fcl_box(s, T), table, fcl.CollisionRequest(), fcl.CollisionResult())
                for s, T in world
            )
            assert hits == (g.id not in ok_ids), (cls.name, g.id)
            assert grasp_is_free(g, T_world) == (g.id in ok_ids)
        # every pickup approach comes from above the table
        for g in ok:
            corners = np.vstack(
                [box_corners(s, T) for s, T in transform_boxes(T_world, list(g.boxes_part))]
            )
            assert corners[:, 2].min() >= 0.0


def test_gripper_boxes_follow_the_opening():
    a = gripper_collision_boxes(0.02)
    b = gripper_collision_boxes(0.06)
    assert len(a) == 4
    # fingers at ±(opening/2 + thickness/2) along y
    dy = b[2][1][1, 3] - a[2][1][1, 3]
    assert dy == pytest.approx(0.02)
    assert b[3][1][1, 3] == pytest.approx(-b[2][1][1, 3])


def test_world_tcp_and_pregrasp_retreat():
    from iras.geometry import world_tcp
    from iras.geometry.tolerances import APPROACH_SWEEP

    part = load_part("block")
    cls = stable_pose_classes(part)[0]
    T_world = placement_transform(cls, 0.2, (0.7, -0.1))
    g = pickup_grasps(part, cls)[0]
    T = world_tcp(g, T_world)
    assert np.allclose(T, T_world @ g.T_part_tcp)
    pre = world_tcp(g, T_world, APPROACH_SWEEP)
    assert np.allclose(pre[:3, :3], T[:3, :3])
    assert np.allclose(T[:3, 3] - pre[:3, 3], APPROACH_SWEEP * T[:3, 2])
    # a pickup approaches from above: the pre-grasp TCP is higher than the grasp
    assert pre[2, 3] > T[2, 3]


def test_flipped_grasp_occupies_the_same_volume():
    part = load_part("peg")
    for g in grasps(part)[:20]:
        F = g.T_part_tcp_flipped
        assert np.allclose(F[:3, 2], g.approach) and np.allclose(F[:3, 1], -g.closing_axis)
        assert np.allclose(F[:3, 3], g.T_part_tcp[:3, 3])
        # the gripper boxes are symmetric under the half-turn: same corners
        a = np.vstack(
            [
                box_corners(s, g.T_part_tcp @ T)
                for s, T in gripper_collision_boxes(g.pregrasp_opening)
            ]
        )
        b = np.vstack(
            [box_corners(s, F @ T) for s, T in gripper_collision_boxes(g.pregrasp_opening)]
        )
        assert np.allclose(np.sort(a, axis=0), np.sort(b, axis=0), atol=1e-12)


def test_grasps_come_back_from_the_disk_cache_as_enumerated(tmp_path, monkeypatch):
    import numpy as np

    from iras.geometry.cell import load_cell
    from iras.geometry.grasps import _cached_grasps, enumerate_grasps
    from iras.geometry.gstar.key import grasps_key

    monkeypatch.setenv("IRAS_CACHE_DIR", str(tmp_path))
    part = load_part("peg")
    _cached_grasps.cache_clear()
    first = grasps(part)  # enumerated and stored
    (entry,) = (tmp_path / "grasps").iterdir()
    assert entry.name == f"{grasps_key(part, None)}.npz"
    _cached_grasps.cache_clear()
    again = grasps(part)  # read back
    fresh = enumerate_grasps(part, load_cell().gripper)
    for a, b, c in zip(again, first, fresh, strict=True):
        assert a.id == b.id == c.id and a.feature == c.feature and a.part == "peg"
        assert np.array_equal(a.T_part_tcp, c.T_part_tcp)
        assert a.width == c.width and a.pregrasp_opening == c.pregrasp_opening
        assert len(a.boxes_part) == len(c.boxes_part)
        for (s1, T1), (s2, T2) in zip(a.boxes_part, c.boxes_part, strict=True):
            assert np.array_equal(s1, s2) and np.array_equal(T1, T2)
    # a damaged entry is reported, enumerated again and stored over
    entry.write_bytes(entry.read_bytes()[:100])
    _cached_grasps.cache_clear()
    assert [g.id for g in grasps(part)] == [g.id for g in fresh]
    _cached_grasps.cache_clear()
