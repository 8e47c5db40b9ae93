"""Camera images through attached renderers, the event log, determinism, clean episodes."""

import numpy as np
import pytest

from iras.interfaces.errors import CameraUnavailable
from iras.sim.faults import FaultRates

from .scenario import (
    block_into_clamp,
    carry_to,
    line_to,
    make_cell,
    mate_goal,
    offset,
    peg_for_mate,
    tcp,
)


class Recorder:
    """A renderer that returns what it was given (the test's stand-in for pixels)."""

    def render(self, objects, T_world_camera, rng):
        return {
            "names": sorted(o.name for o in objects),
            "poses": {o.name: np.array(o.T_world_object) for o in objects},
            "parts": {o.name: o.part for o in objects},
            "T": None if T_world_camera is None else np.array(T_world_camera),
            "noise": float(rng.random()),
        }


def test_take_image_needs_an_attached_source(cell):
    with pytest.raises(CameraUnavailable) as e:
        cell.take_image("overhead")
    assert e.value.camera == "overhead" and e.value.known == []


def test_overhead_image_gets_every_part_and_the_clamp(cell):
    cell.attach_camera("overhead", Recorder())
    img = cell.take_image("overhead")
    assert img["names"] == ["block", "clamp", "peg"]
    assert img["T"] is None
    w = cell.world
    for n in ("block", "peg"):
        np.testing.assert_allclose(img["poses"][n], w.T_world_part[n])
        assert img["parts"][n].name == n
    assert img["parts"]["clamp"] is None
    assert cell.events[-1].kind == "image"


def test_gripper_image_moves_the_camera_above_the_point(cell):
    cell.attach_camera("gripper", Recorder())
    with pytest.raises(Exception) as e:
        cell.take_image("gripper")
    assert "at_xy" in str(e.value)
    img = cell.take_image("gripper", at_xy=(0.70, 0.15))
    T = img["T"]
    np.testing.assert_allclose(T, tcp(cell), atol=1e-9)
    h = cell.cell.cameras["gripper_camera_height"]
    np.testing.assert_allclose(T[:3, 3], [0.70, 0.15, h], atol=1e-9)
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-9)  # looking down
    kinds = [e.kind for e in cell.events[-2:]]
    assert kinds == ["move", "image"]


def _episode(seed, faults=None):
    cell = make_cell(seed=seed, faults=faults)
    block_into_clamp(cell)
    peg_for_mate(cell)
    carry_to(cell, mate_goal(cell), back=0.06, vertical=True)
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    return cell


def test_a_clean_assembly_episode_is_logged_and_has_no_violations():
    cell = _episode(0)
    w = cell.world
    assert w.mated == {"peg": "block"} and w.fixture_part["clamp"] == "block"
    assert w.clamped["clamp"] and w.held is None
    kinds = [e.kind for e in cell.events]
    for k in ("throw", "place", "open", "move", "grasp", "clamp", "release"):
        assert k in kinds
    assert kinds.index("clamp") < kinds.index("release")
    times = [e.t for e in cell.events]
    assert times == sorted(times)
    rel = [e for e in cell.events if e.kind == "release"]
    assert [r.data["into"] for r in rel] == ["fixture", "mate"]
    assert cell.violations() == []
    pe, ae = cell.mate_error("peg", "block")
    assert pe < 1e-6 and ae < 1e-6


def test_same_seed_same_commands_same_events():
    f = FaultRates(slip=0.0, bump=0.5, jam=0.0)
    a, b = make_cell(seed=7, faults=f), make_cell(seed=7, faults=f)
    for c in (a, b):
        peg_for_mate(c)
        c.open_gripper()
    assert [(e.kind, e.t) for e in a.events] == [(e.kind, e.t) for e in b.events]
    assert a.world.same_as(b.world)
    np.testing.assert_allclose(a.read_force_torque(), b.read_force_torque())
