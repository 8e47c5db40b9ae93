"""Fixtures of the kinematics tests: the arm and random configurations within limits."""

from __future__ import annotations

import numpy as np
import pytest

from iras.kinematics.model import load_puma762


@pytest.fixture(scope="session")
def robot():
    return load_puma762()


@pytest.fixture(scope="session")
def random_q(robot):
    """3000 random configurations within the joint limits (fixed seed)."""
    rng = np.random.default_rng(20261201)
    return rng.uniform(robot.lower, robot.upper, size=(3000, 6))
