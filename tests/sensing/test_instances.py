"""Part instances: VisionSensor(cell, models=instance -> model) locates every instance of the
scenarios' cells, classifying against the cell's models only; instances of one model are
told apart by where the others are known to lie (avoid_xy)."""

from __future__ import annotations

import math

import pytest

from iras.errors import SensingFailure, UnknownPart
from iras.sensing import NoExemplars, VisionSensor
from iras.sim.cameras_rig import CameraRig

from .conftest import angle_error, part_object

KPEG3_BLOCK6 = {"block_kh": "block6", "peg_1": "peg6", "peg_2": "peg6", "peg_3": "peg6"}


def _aabb_centre(cell, name):
    T = cell.world.T_world_part[name]
    v = cell.parts[name].mesh.vertices @ T[:3, :3].T + T[:3, 3]
    return tuple((v.min(axis=0)[:2] + v.max(axis=0)[:2]) / 2)


@pytest.mark.parametrize("scenario", ["two_pegs_two_holes", "kpeg_3", "kpeg_3/block6"])
def test_every_instance_of_a_scenario_is_located(scenario, exemplars):
    from iras.geometry.cell import load_cell
    from iras.harness.scenario import load_scenario
    from iras.sim.cameras import gripper_camera, overhead_camera
    from iras.sim.cell import KinematicCell
    from iras.sim.truth_sensor import placement_of

    parts = KPEG3_BLOCK6 if scenario.endswith("block6") else dict(load_scenario(scenario).parts)
    for seed in (3, 8):
        cell = KinematicCell(load_cell(), parts=parts, seed=seed)
        cell.attach_camera("overhead", overhead_camera())
        cell.attach_camera("gripper", gripper_camera())
        vs = VisionSensor(cell, exemplars=exemplars, models=parts)
        truth = {p: placement_of(p, cell.world.T_world_part[p], cell.parts[p]) for p in parts}
        taken: dict[str, str] = {}  # instance asked for -> the thrown instance it was
        for inst, model in parts.items():
            # As the execution layer does: the bounding-box centres of the instances of this
            # model already located.
            avoid = [_aabb_centre(cell, taken[o]) for o in taken if parts[o] == model]
            d = vs.locate(inst, avoid_xy=avoid)
            assert d.part == inst and d.info["model"] == model
            err, hit = min(
                (math.hypot(d.x - t[1], d.y - t[2]), o)
                for o, t in truth.items()
                if parts[o] == model
            )
            assert hit not in taken.values(), f"{inst}: {hit} located twice"
            taken[inst] = hit
            cls, _, _, theta = truth[hit]
            assert d.pose_class == cls
            assert err < 0.001
            assert abs(math.remainder(d.theta - theta, d.info["theta_period"])) < math.radians(1)


def test_peg2_is_classified_against_the_cells_models(exemplars):
    rig = CameraRig([part_object("peg2", "peg2_bottom", 0.4, (0.72, 0.02))], seed=2)
    d = VisionSensor(rig, exemplars=exemplars, models={"peg_a": "peg2"}).locate("peg_a")
    assert (d.part, d.pose_class, d.info["model"]) == ("peg_a", "peg2_bottom", "peg2")
    assert d.info["look_alikes"] == []
    # Every model (models=None): peg and peg2 look alike; the one asked for is the one taken.
    vs = VisionSensor(rig, exemplars=exemplars)
    assert vs.locate("peg").pose_class == "peg_bottom"
    assert vs.last_trace is not None
    d = vs.locate("peg2")
    assert d.pose_class == "peg2_bottom" and d.info["look_alikes"] == ["peg_bottom"]


def test_avoid_xy_skips_the_instances_known_elsewhere(exemplars):
    a = part_object("peg6", "peg6_yneg", 0.3, (0.70, 0.05))
    b = part_object("peg6", "peg6_bottom", -1.2, (0.74, 0.06))  # in the same gripper view
    vs = VisionSensor(
        CameraRig([a, b], seed=4), exemplars=exemplars, models={"p1": "peg6", "p2": "peg6"}
    )
    first = vs.locate("p1", hint_xy=(0.70, 0.05))
    assert first.pose_class == "peg6_yneg" and math.dist((first.x, first.y), (0.70, 0.05)) < 1e-3
    second = vs.locate("p2", hint_xy=(0.70, 0.05), avoid_xy=[(first.x, first.y)])
    assert second.pose_class == "peg6_bottom"
    assert math.dist((second.x, second.y), (0.74, 0.06)) < 1e-3
    assert angle_error(second.theta, -1.2) < math.radians(0.5)
    with pytest.raises(SensingFailure) as e:
        vs.locate("p2", avoid_xy=[(first.x, first.y), (second.x, second.y)])
    assert e.value.reason == "not_found" and "other instances" in e.value.detail


def test_unknown_instance_and_untrained_model(exemplars):
    rig = CameraRig([part_object("peg6", "peg6_bottom", 0.0, (0.7, 0.0))], seed=5)
    with pytest.raises(UnknownPart):
        VisionSensor(rig, exemplars=exemplars, models={"p1": "peg6"}).locate("p2")
    vs = VisionSensor(rig, exemplars=exemplars.subset(["block6"]), models={"p1": "peg6"})
    assert vs.missing_models == ["peg6"]
    with pytest.raises(NoExemplars) as e:
        vs.locate("p1")
    assert isinstance(e.value, UnknownPart)
    assert "'peg6'" in str(e.value) and "iras vision train" in str(e.value)
