"""A pose of a symmetric part canonicalizes to the yaw it was placed at: the symmetries that
turn the part about its class's normal tie, and the tie goes to the identity, not to whichever
rounding favours (an 8-gon's 45-degree turn had cos 1.0000000000000002 and won, so vision
training refused the part)."""

from __future__ import annotations

import json
import math

import pytest

from iras.datafolders import using_data_folders
from iras.geometry import load_part, placement_transform, stable_pose_classes
from iras.geometry.partgen import ngon_peg_part
from iras.geometry.stable_poses import canonicalize


@pytest.mark.parametrize(
    "n, across, head, radius, length",
    [
        (8, 0.034, 0.028, 0.007, 0.020),
        (6, 0.036, 0.030, 0.008, 0.022),
        (5, 0.040, 0.030, 0.008, 0.02),
        (7, 0.038, 0.026, 0.007, 0.02),
    ],
)
def test_placed_poses_canonicalize_to_their_own_yaw(tmp_path, n, across, head, radius, length):
    (tmp_path / "parts").mkdir()
    name = f"tie{n}_peg"
    data = ngon_peg_part(name, n, across, head, radius, length, block="block")
    data["mates"] = []
    (tmp_path / "parts" / f"{name}.json").write_text(json.dumps(data))
    with using_data_folders([tmp_path]):
        part = load_part(name)
        for cls in stable_pose_classes(part):
            for k in range(12):
                yaw = -math.pi + (k + 0.37) * 2 * math.pi / 12
                T = placement_transform(cls, yaw, (0.6, -0.1))
                got_cls, got_yaw, _ = canonicalize(part, T)
                assert got_cls.name == cls.name
                assert math.isclose(
                    math.remainder(got_yaw - yaw, 2 * math.pi), 0.0, abs_tol=1e-9
                ), (cls.name, yaw, got_yaw)
