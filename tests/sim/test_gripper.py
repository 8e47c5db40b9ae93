"""The gripper: grasp told by the measured width, release on the table or in mid-air."""

import math

import numpy as np
import pytest

from iras.geometry import pickup_grasps, stable_pose_classes
from iras.geometry.transforms import make_transform, rotx
from iras.interfaces.errors import GripperRefused
from iras.sim.resting import lowest_z
from iras.sim.table import arm_hits_part

from .scenario import go_above_and_down, ik_near, joint_move, line_to, offset, pick, tcp


def _first_pick(cell, part, cls):
    for g in pickup_grasps(cell.parts[part], cls):
        try:
            return g, pick(cell, part, g, lift=0.0)
        except Exception:
            continue
    raise AssertionError("no grasp worked")


def test_close_on_a_part_measures_its_width_and_holds_it(cell):
    g, width = _first_pick(cell, "peg", "peg_shaft_tip")
    assert width == pytest.approx(g.width, abs=1.5e-3)
    w = cell.world
    assert w.held == "peg" and w.resting_class["peg"] is None
    np.testing.assert_allclose(w.T_tcp_held, np.linalg.inv(g.T_part_tcp), atol=1e-9)
    assert cell.events[-1].kind == "grasp"
    # the part follows the TCP
    line_to(cell, offset(tcp(cell), dz=0.1))
    w = cell.world
    np.testing.assert_allclose(w.T_world_part["peg"], tcp(cell) @ w.T_tcp_held, atol=1e-12)
    assert cell.violations() == []


def test_close_on_nothing_measures_about_zero(cell):
    before = cell.world.T_world_part
    width = cell.close_gripper()
    assert width < 1e-3
    assert cell.world.held is None
    for n, T in cell.world.T_world_part.items():
        np.testing.assert_allclose(T, before[n])
    assert cell.events[-1].kind == "close" and cell.events[-1].data["held"] is None


def test_release_in_mid_air_falls_to_a_stable_pose(cell):
    _first_pick(cell, "peg", "peg_shaft_tip")
    # lift and tilt the part: it is no longer in its pose class when let go
    T = offset(tcp(cell), dz=0.15)
    T = T @ make_transform(rotx(0.6))
    line_to(cell, T)
    T_air = cell.world.T_world_part["peg"]
    com_air = T_air[:3, :3] @ cell.parts["peg"].center_mass + T_air[:3, 3]
    assert lowest_z(cell.parts["peg"], T_air) > 0.05
    cell.open_gripper()
    w = cell.world
    assert w.held is None and w.T_tcp_held is None
    cls = w.resting_class["peg"]
    assert cls in {c.name for c in stable_pose_classes(cell.parts["peg"])}
    T = w.T_world_part["peg"]
    assert abs(lowest_z(cell.parts["peg"], T)) < 1e-9
    com = T[:3, :3] @ cell.parts["peg"].center_mass + T[:3, 3]
    np.testing.assert_allclose(com[:2], com_air[:2], atol=1e-9)  # lands at its x, y
    fall = [e for e in cell.events if e.kind == "fall"]
    assert fall and fall[-1].data["pose_class"] == cls and fall[-1].data["height"] > 0.05
    # the contact face points down
    from iras.geometry.stable_poses import classify_orientation

    assert classify_orientation(cell.parts["peg"], T[:3, :3])[0].name == cls
    assert cell.violations() == []


def test_set_down_on_the_table_keeps_the_pose(cell):
    _first_pick(cell, "peg", "peg_shaft_tip")
    T0 = cell.world.T_world_part["peg"]
    cell.open_gripper()
    w = cell.world
    np.testing.assert_allclose(w.T_world_part["peg"], T0, atol=1e-9)
    assert w.resting_class["peg"] == "peg_shaft_tip"
    assert cell.events[-1].kind == "release"


@pytest.mark.parametrize("opening", [-0.01, 0.5, math.nan])
def test_gripper_opening_out_of_range_is_refused(cell, opening):
    before = cell.world
    with pytest.raises(GripperRefused):
        cell.open_gripper(opening)
    assert cell.world.same_as(before)


def test_gripper_closing_on_two_parts_is_a_violation():
    from iras.sim.cell import KinematicCell

    c = KinematicCell(seed=0)
    # block on its side (40 mm across the jaws) and peg on its head (40 mm), 4.5 mm apart
    c.place("block", "block_yneg", 0.70, 0.0, 0.0)
    c.place("peg", "peg_bottom", 0.70, 0.0445, 0.0)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # approach down, jaws closing along world y
    T[:3, 3] = [0.70, 0.02225, 0.025]
    c.open_gripper()
    go_above_and_down(c, T, 0.08)
    c.close_gripper()
    v = c.violations()
    assert any("two parts" in s or "2 parts" in s for s in v), v


def test_opening_less_than_a_held_part_keeps_it(cell):
    _first_pick(cell, "peg", "peg_shaft_tip")
    before = cell.world
    cell.open_gripper(0.01)
    w = cell.world
    assert w.held == "peg" and w.gripper_opening == pytest.approx(before.gripper_opening)


def test_released_off_the_table_the_part_is_lost():
    from iras.sim.cell import KinematicCell

    c = KinematicCell(seed=0)
    c.place("block", "block_bottom", 0.90, -0.25, 0.0)
    c.place("peg", "peg_shaft_tip", 0.55, -0.5, 0.0)
    _first_pick(c, "peg", "peg_shaft_tip")
    line_to(c, offset(tcp(c), dz=0.1))
    T = tcp(c)
    T[0, 3], T[1, 3] = 0.55, c.cell.table.y_min - 0.08  # beyond the table's edge
    joint_move(c, ik_near(c, T)[0])
    c.open_gripper()
    w = c.world
    assert w.resting_class["peg"] is None and w.held is None
    assert [e.kind for e in c.events][-1] == "lost"
    assert "peg" not in {o.name for o in c.scene_objects()}


def test_opening_jaws_push_a_loose_part_aside_but_not_the_table():
    from iras.interfaces.errors import GripperBlocked
    from iras.sim.cell import KinematicCell

    c = KinematicCell(seed=0)
    c.place("block", "block_bottom", 0.90, -0.25, 0.0)
    c.close_gripper()
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # approach down, jaws along world y
    T[:3, 3] = [0.70, 0.0, 0.03]
    joint_move(c, ik_near(c, T)[0])
    c.place("peg", "peg_bottom", 0.70, 0.037, 0.0)  # beside the closed fingers
    before = c.world.T_world_part["peg"]
    c.open_gripper()
    w = c.world
    assert w.gripper_opening == pytest.approx(c.cell.gripper.max_opening)
    pushed = [e for e in c.events if e.kind == "pushed"]
    assert pushed and pushed[-1].data["part"] == "peg"
    assert not np.allclose(w.T_world_part["peg"], before)
    assert w.resting_class["peg"] == "peg_bottom"
    assert arm_hits_part(c._sim, "peg", w.T_world_part["peg"]) is None
    assert c.violations() == []
    # fingers that would open into the clamp are blocked
    c2 = KinematicCell(seed=0)
    c2.close_gripper()
    fx = c2.cell.fixture("clamp")
    jaw_top = fx.T_world_fixture[:3, 3] + np.array([0.0, -0.01, 0.035])
    T2 = np.eye(4)
    T2[:3, :3] = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    T2[:3, 3] = jaw_top + np.array([0.0, 0.0, 0.015 + 0.02])  # fingertips 2 cm above the jaw
    T2[0, 3] += 0.07 + 0.02  # beside the jaw's end, jaws opening along world x
    joint_move(c2, ik_near(c2, T2)[0])
    T3 = tcp(c2)
    T3[2, 3] -= 0.03  # lower the closed fingers beside the jaw
    line_to(c2, T3)
    with pytest.raises(GripperBlocked) as e:
        c2.open_gripper()
    assert e.value.obstacle.startswith("clamp/")
