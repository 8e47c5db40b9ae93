"""Fixtures of the uncertainty tests: a seeded generator and the paper's mate."""

from __future__ import annotations

import numpy as np
import pytest

from iras.geometry.mates import mated_pose

from .cases import rect_mated_pose


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12)


@pytest.fixture(scope="session")
def round_mate():
    """The paper's mate: the peg's round shaft in the block's round hole (R_h - R_p = 1 mm)."""
    return mated_pose("peg_in_block_hole")


@pytest.fixture(scope="session")
def rect_mates():
    """Two rect mates built by hand: a 28 x 18 mm shaft in a 31 x 21 mm hole, and a square
    18 mm shaft in a 20 mm hole at a quarter turn."""
    return [
        rect_mated_pose((0.028, 0.018), (0.031, 0.021)),
        rect_mated_pose((0.018, 0.018), (0.020, 0.020), np.pi / 2),
    ]
