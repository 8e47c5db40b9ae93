"""Peg-in-hole mating: success within the clearance, jam beyond it, contact forces."""

import numpy as np
import pytest

from iras.interfaces.errors import MatingJammed
from iras.sim.faults import FaultRates
from iras.sim.tolerances import JAM_AXIAL_FORCE, SEAT_AXIAL_FORCE

from .scenario import carry_to, line_to, make_cell, mate_goal, offset, peg_for_mate, tcp

CLEARANCE = 0.013 - 0.012  # R_h - R_p of the block's hole and the peg's shaft


def _world_force(cell):
    ft = cell.read_force_torque()
    return tcp(cell)[:3, :3] @ ft[:3], ft


def test_mating_on_axis_seats_the_peg_and_it_stays_mated(cell):
    peg_for_mate(cell)
    carry_to(cell, mate_goal(cell), back=0.06, vertical=True)
    F, _ = _world_force(cell)
    np.testing.assert_allclose(F, [0, 0, SEAT_AXIAL_FORCE], atol=0.5)  # pushed back up
    pe, ae = cell.mate_error("peg", "block")
    assert pe < 1e-9 and ae < 1e-9
    cell.open_gripper()
    w = cell.world
    assert w.mated == {"peg": "block"} and w.held is None and w.resting_class["peg"] is None
    line_to(cell, offset(tcp(cell), dz=0.1))
    assert cell.world.mated == {"peg": "block"}
    assert np.linalg.norm(cell.read_force_torque()[:3]) < 0.5
    assert cell.violations() == []


def test_lateral_error_within_the_clearance_still_mates(cell):
    peg_for_mate(cell)
    carry_to(cell, mate_goal(cell, (0.6 * CLEARANCE, 0.0)), back=0.06, vertical=True)
    cell.open_gripper()
    assert cell.world.mated == {"peg": "block"}
    pe, ae = cell.mate_error("peg", "block")
    assert pe == pytest.approx(0.6 * CLEARANCE, abs=1e-6) and ae < 1e-6
    assert cell.violations() == []


def test_lateral_error_beyond_the_clearance_jams_at_the_entry(cell):
    peg_for_mate(cell)
    err = 1.5 * CLEARANCE
    with pytest.raises(MatingJammed) as e:
        carry_to(cell, mate_goal(cell, (0.0, err)), back=0.06, vertical=True)
    j = e.value
    assert (j.part, j.partner) == ("peg", "block")
    assert j.depth < 1e-3 and j.force == pytest.approx(JAM_AXIAL_FORCE)
    w = cell.world
    assert w.held == "peg"
    np.testing.assert_allclose(w.T_world_part["peg"], tcp(cell) @ w.T_tcp_held, atol=1e-12)
    jam = [x for x in cell.events if x.kind == "jam"][-1]
    assert jam.data["cause"] == "lateral error"
    assert jam.data["error"] > CLEARANCE
    F, ft = _world_force(cell)
    assert F[2] > 0.5 * JAM_AXIAL_FORCE  # the hole pushes the peg back up
    assert F[1] < 0.0  # and the wall pushes it back towards the axis (error was +y)
    assert np.linalg.norm(ft[3:]) > 0.01  # a torque about the TCP
    # the state is consistent: the arm backs off
    line_to(cell, offset(tcp(cell), dz=0.05))
    assert np.linalg.norm(cell.read_force_torque()[:3]) < 0.5
    assert cell.violations() == []


@pytest.mark.parametrize("rate", [0.0, 1.0])
def test_jam_fault_fires_at_rate_one_and_never_at_zero(rate):
    cell = make_cell(seed=4, faults=FaultRates(jam=rate))
    peg_for_mate(cell)
    if rate == 1.0:
        with pytest.raises(MatingJammed) as e:
            carry_to(cell, mate_goal(cell), back=0.06, vertical=True)
        assert 0.0 < e.value.depth < 0.025
        assert [x for x in cell.events if x.kind == "jam"][-1].data["fault"] == "jam"
        F, _ = _world_force(cell)
        assert F[2] > 0.5 * JAM_AXIAL_FORCE
    else:
        carry_to(cell, mate_goal(cell), back=0.06, vertical=True)
        assert not [x for x in cell.events if x.kind == "jam"]
    assert cell.violations() == []


def test_a_mated_assembly_is_carried_as_one_body():
    from iras.geometry.grasp_sets import fixture_grasps

    from .scenario import BLOCK_PAIRS, block_into_clamp, first_pick

    cell = make_cell(seed=0)
    block_into_clamp(cell)
    peg_for_mate(cell)
    carry_to(cell, mate_goal(cell), back=0.06, vertical=True)
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    cell.unclamp("clamp")
    w = cell.world
    T_block_peg = np.linalg.inv(w.T_world_part["block"]) @ w.T_world_part["peg"]
    first_pick(cell, "block", fixture_grasps("block", "clamp", BLOCK_PAIRS))
    w = cell.world
    assert w.held == "block" and w.fixture_part["clamp"] is None
    assert w.mated == {"peg": "block"}
    # set the assembly down in the regrasp area, block on its bottom
    T = w.T_world_part["block"].copy()
    T[:3, 3] = [0.70, -0.55, 0.0]
    carry_to(cell, T)
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    w = cell.world
    assert w.resting_class["block"] == "block_bottom" and w.mated == {"peg": "block"}
    np.testing.assert_allclose(
        np.linalg.inv(w.T_world_part["block"]) @ w.T_world_part["peg"], T_block_peg, atol=1e-9
    )
    pe, ae = cell.mate_error("peg", "block")
    assert pe < 1e-6 and ae < 1e-6
    assert cell.violations() == []
