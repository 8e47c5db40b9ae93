"""Fixtures of the simulator tests: fresh cells with the parts placed where a test needs."""

from __future__ import annotations

import pytest

from iras.sim.cell import KinematicCell

from .scenario import make_cell


@pytest.fixture
def cell() -> KinematicCell:
    return make_cell()
