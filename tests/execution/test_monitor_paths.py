"""The monitor densifies paths with the kinematics layer's vectorized interpolation, which gives
exactly the configurations of the per-segment definition."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.execution.tolerances import FINE_PATH_RESOLUTION
from iras.kinematics.motion import interpolate_joint_path as densify


def _per_segment(W, resolution):
    """The definition: each segment cut into the fewest equal steps no longer than resolution."""
    out = [W[:1]]
    for a, b in itertools.pairwise(W):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / resolution - 1e-12)))
        out.append(a + (np.arange(1, n + 1)[:, None] / n) * (b - a))
    return np.concatenate(out)


@pytest.mark.parametrize("n", [1, 2, 3, 40])
def test_densify_equals_interpolate_joint_path(n):
    rng = np.random.default_rng(n)
    W = np.cumsum(rng.normal(0, 0.05, (n, 6)), axis=0)
    if n > 2:
        W[2] = W[1]  # a repeated waypoint (one step of zero length)
    a = densify(W, FINE_PATH_RESOLUTION)
    b = _per_segment(W, FINE_PATH_RESOLUTION)
    assert a.shape == b.shape and np.array_equal(a, b)
    assert np.abs(np.diff(a, axis=0)).max(initial=0) <= FINE_PATH_RESOLUTION + 1e-12


def test_densify_refuses_bad_paths():
    with pytest.raises(InvalidValue):
        densify(np.full((2, 6), np.nan))
    with pytest.raises(InvalidValue):
        densify(np.zeros((2, 5)))
    with pytest.raises(InvalidValue):
        densify(np.zeros((2, 6)), 0.0)
