"""Slip and bump faults: at rate 1 they always fire, at rate 0 never; both are logged."""

import numpy as np
import pytest

from iras.sim.cell import KinematicCell
from iras.sim.faults import FaultRates
from iras.sim.tolerances import BUMP_MAX_SHIFT

from .scenario import line_to, make_cell, peg_for_mate, tcp


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_slip_at_rate_one_always_loses_the_part(seed):
    cell = make_cell(seed=seed, faults=FaultRates(slip=1.0))
    peg_for_mate(cell)  # closes, then lifts 10 cm
    w = cell.world
    assert w.held is None
    slips = [e for e in cell.events if e.kind == "slip"]
    assert len(slips) == 1 and slips[0].data["fault"] == "slip"
    assert cell.gripper_opening() < 1e-3
    assert w.resting_class["peg"] is not None  # back on the table
    assert cell.violations() == []


def test_slip_at_rate_zero_never_fires():
    for seed in range(3):
        cell = make_cell(seed=seed, faults=FaultRates(slip=0.0, bump=0.0, jam=0.0))
        peg_for_mate(cell)
        assert cell.world.held == "peg"
        assert not [e for e in cell.events if e.kind == "slip"]


def _sweep_past_the_peg(rate):
    cell = KinematicCell(seed=0, faults=FaultRates(bump=rate))
    cell.place("block", "block_bottom", 0.90, -0.25, 0.0)
    cell.place("peg", "peg_yneg", 0.70, 0.2, 0.0)
    T0 = np.eye(4)
    T0[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T0[:3, 3] = [0.50, 0.2, 0.07]
    from .scenario import ik_near, joint_move

    joint_move(cell, ik_near(cell, T0)[0])
    before = cell.world.T_world_part["peg"]
    T1 = tcp(cell)
    T1[0, 3] = 0.90
    line_to(cell, T1)  # the fingertips pass 15 mm above the peg
    return cell, before


def test_bump_at_rate_one_moves_a_part_passed_close_by():
    cell, before = _sweep_past_the_peg(1.0)
    bumps = [e for e in cell.events if e.kind == "bump"]
    assert len(bumps) == 1 and bumps[0].data["part"] == "peg"
    w = cell.world
    after = w.T_world_part["peg"]
    assert not np.allclose(after, before)
    assert w.resting_class["peg"] == "peg_yneg"
    shift = np.linalg.norm(after[:2, 3] - before[:2, 3])
    assert shift <= BUMP_MAX_SHIFT + 0.05  # turning about the centre of mass moves the origin
    assert cell.violations() == []


def test_bump_at_rate_zero_never_moves_a_part():
    cell, before = _sweep_past_the_peg(0.0)
    assert not [e for e in cell.events if e.kind == "bump"]
    np.testing.assert_allclose(cell.world.T_world_part["peg"], before)
