"""The jam fault fires only during a mating motion, never on other descents of a held peg."""

import numpy as np
import pytest

from iras.interfaces.errors import MatingJammed
from iras.sim.faults import FaultRates

from .scenario import carry_to, line_to, make_cell, mate_goal, offset, peg_for_mate, tcp


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_putting_the_peg_down_away_from_the_block_never_jams(seed):
    cell = make_cell(seed=seed, faults=FaultRates(jam=1.0))
    T_peg0 = cell.world.T_world_part["peg"].copy()
    peg_for_mate(cell)
    T = T_peg0.copy()
    T[:2, 3] = [0.60, -0.30]  # on the table, far from the block's hole, standing as before
    carry_to(cell, T, vertical=True)  # a straight descent onto the table: no MatingJammed
    assert not [e for e in cell.events if e.kind == "jam"]
    np.testing.assert_allclose(cell.world.T_world_part["peg"][:3, 3], T[:3, 3], atol=1e-6)
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    assert cell.world.resting_class["peg"] == "peg_shaft_tip"
    assert cell.violations() == []


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_mate_at_jam_rate_one_always_jams(seed):
    cell = make_cell(seed=seed, faults=FaultRates(jam=1.0))
    peg_for_mate(cell)
    with pytest.raises(MatingJammed) as e:
        carry_to(cell, mate_goal(cell), back=0.06, vertical=True)
    assert e.value.depth > 0.0
    assert [x for x in cell.events if x.kind == "jam"][-1].data["fault"] == "jam"
    assert cell.violations() == []
