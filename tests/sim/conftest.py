"""Fixtures of the simulator tests: fresh cells with the parts placed where a test needs."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from iras.sim.cell import KinematicCell
from iras.sim.faults import FaultRates


def make_cell(seed: int = 0, faults: FaultRates | None = None) -> KinematicCell:
    """A cell with the block flat (hole up) and the peg standing on its shaft tip, apart."""
    c = KinematicCell(seed=seed, faults=faults)
    c.place("block", "block_bottom", 0.70, 0.15, 0.2)
    c.place("peg", "peg_shaft_tip", 0.75, -0.10, 0.3)
    return c


@pytest.fixture
def cell() -> KinematicCell:
    return make_cell()
