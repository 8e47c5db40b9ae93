"""The monitor's vectorized path densification gives the kinematics layer's configurations."""

from __future__ import annotations

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.execution.monitor import densify
from iras.execution.tolerances import FINE_PATH_RESOLUTION
from iras.kinematics.collision import interpolate_joint_path


@pytest.mark.parametrize("n", [1, 2, 3, 40])
def test_densify_equals_interpolate_joint_path(n):
    rng = np.random.default_rng(n)
    W = np.cumsum(rng.normal(0, 0.05, (n, 6)), axis=0)
    if n > 2:
        W[2] = W[1]  # a repeated waypoint (one step of zero length)
    a = densify(W, FINE_PATH_RESOLUTION)
    b = interpolate_joint_path(W, FINE_PATH_RESOLUTION)
    assert a.shape == b.shape and np.array_equal(a, b)
    assert np.abs(np.diff(a, axis=0)).max(initial=0) <= FINE_PATH_RESOLUTION + 1e-12


def test_densify_refuses_bad_paths():
    with pytest.raises(InvalidValue):
        densify(np.full((2, 6), np.nan))
    with pytest.raises(InvalidValue):
        densify(np.zeros((2, 5)))
    with pytest.raises(InvalidValue):
        densify(np.zeros((2, 6)), 0.0)
