"""VisionSensor through the cell's cameras: located poses against the throw's truth, and
failures reported with their reasons."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from iras.errors import SensingFailure, UnknownPart
from iras.interfaces.sensor import PartDetection, Sensor
from iras.sensing import VisionSensor
from iras.sim.cameras import CameraRenderer
from iras.sim.cameras_rig import CameraRig
from iras.sim.scene import SceneObject

from .conftest import angle_error, part_object


@pytest.fixture(scope="module")
def cell():
    from iras.sim.cell import KinematicCell

    c = KinematicCell(seed=4)
    c.attach_camera("overhead", CameraRenderer("overhead"))
    c.attach_camera("gripper", CameraRenderer("gripper"))
    return c


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_locates_thrown_parts(cell, seed):
    truth = cell.throw(seed=seed)
    vs = VisionSensor(cell)
    assert isinstance(vs, Sensor)
    for part, (cls, x, y, theta) in truth.items():
        d = vs.locate(part)
        assert isinstance(d, PartDetection) and d.source == "vision" and d.part == part
        assert d.pose_class == cls
        assert math.hypot(d.x - x, d.y - y) < 0.001
        assert angle_error(d.theta, theta) < math.radians(0.5)
        assert d.ms > 0 and d.info["looks"] >= 1


def test_hint_picks_the_blob_first(cell):
    truth = cell.throw(seed=21)
    vs = VisionSensor(cell)
    _, x, y, _ = truth["peg"]
    d = vs.locate("peg", hint_xy=(x, y))
    assert d.info["looks"] == 1


def test_unknown_part(cell):
    with pytest.raises(UnknownPart):
        VisionSensor(cell).locate("washer")


def test_stacked_parts_are_reported_as_overlap():
    block = part_object("block", "block_bottom", 0.3, (0.75, 0.0))
    peg = part_object("peg", "peg_yneg", 1.2, (0.76, 0.005))
    peg.T_world_object[2, 3] += 0.04  # resting on the block's top face
    vs = VisionSensor(CameraRig([block, peg], seed=1))
    for part in ("block", "peg"):
        with pytest.raises(SensingFailure) as e:
            vs.locate(part)
        assert e.value.reason == "overlap"


def test_part_at_the_image_border_is_out_of_view():
    # Off the table's far edge, where the overhead image ends: the blob is cut.
    vs = VisionSensor(CameraRig([part_object("peg", "peg_bottom", 0.0, (1.44, 0.0))], seed=2))
    with pytest.raises(SensingFailure) as e:
        vs.locate("peg")
    assert e.value.reason == "out_of_view"


def test_unknown_object_is_no_match():
    box = trimesh.creation.box(extents=(0.03, 0.03, 0.02))
    box.apply_translation((0, 0, 0.01))
    obj = SceneObject(
        "box",
        box,
        np.eye(4) @ np.diag([1, 1, 1, 1.0])
        + np.array([[0, 0, 0, 0.7], [0, 0, 0, 0.1], [0, 0, 0, 0], [0, 0, 0, 0]]),
    )
    vs = VisionSensor(CameraRig([obj], seed=3))
    with pytest.raises(SensingFailure) as e:
        vs.locate("block")
    assert e.value.reason == "no_match"


def test_empty_table_is_not_found():
    with pytest.raises(SensingFailure) as e:
        VisionSensor(CameraRig([], seed=4)).locate("block")
    assert e.value.reason == "not_found"


def test_other_part_only_is_not_found():
    vs = VisionSensor(CameraRig([part_object("peg", "peg_xneg", 0.5, (0.7, 0.1))], seed=5))
    with pytest.raises(SensingFailure) as e:
        vs.locate("block")
    assert e.value.reason == "not_found"
    assert vs.locate("peg").pose_class == "peg_xneg"


def test_touching_parts_are_too_close_to_measure():
    # Block and peg side by side, 0.3 mm apart: their outlines cannot be measured apart.
    block = part_object("block", "block_bottom", 0.0, (0.75, 0.0))
    peg = part_object("peg", "peg_bottom", 0.0, (0.75 + 0.045 + 0.0225 + 0.0003, 0.0))
    vs = VisionSensor(CameraRig([block, peg], seed=6))
    for part in ("block", "peg"):
        with pytest.raises(SensingFailure) as e:
            vs.locate(part)
        assert e.value.reason == "overlap"


def test_parts_a_few_millimetres_apart_are_located():
    # As the cell throws them (at least 3 mm apart): one overhead blob, two in the gripper view.
    block = part_object("block", "block_bottom", 0.0, (0.75, 0.0))
    peg = part_object("peg", "peg_bottom", 0.0, (0.75 + 0.045 + 0.0225 + 0.004, 0.0))
    vs = VisionSensor(CameraRig([block, peg], seed=7))
    d = vs.locate("peg")
    assert d.pose_class == "peg_bottom"
    assert math.hypot(d.x - (0.75 + 0.0715), d.y) < 0.001


def test_camera_at_another_height_is_refused():
    obj = part_object("peg", "peg_bottom", 0.0, (0.7, 0.0))
    vs = VisionSensor(CameraRig([obj], seed=8, camera_height=0.50))
    with pytest.raises(SensingFailure) as e:
        vs.locate("peg")
    assert e.value.reason == "no_match" and "trained" in e.value.detail


def test_part_far_from_the_first_view_is_looked_at_again():
    # The overhead camera merges the two (6 mm apart): the gripper camera goes to the merged
    # centroid first, then straight above the peg, and measures it there.
    block = part_object("block", "block_bottom", math.radians(112.0), (0.800, -0.184))
    peg = part_object("peg", "peg_xneg", math.radians(-142.8), (0.856, -0.234))
    vs = VisionSensor(CameraRig([block, peg], seed=3))
    d = vs.locate("peg")
    assert d.info["looks"] == 2
    assert d.pose_class == "peg_xneg"
    assert math.hypot(d.x - 0.856, d.y + 0.234) < 0.001
    assert angle_error(d.theta, math.radians(-142.8)) < math.radians(0.5)
