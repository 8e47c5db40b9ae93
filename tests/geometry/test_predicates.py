"""Item 6 from the Python side: the registered predicates, through the registry's dispatch
(as Prolog calls them); the geometry wall is tested in test_walls.py."""

from __future__ import annotations

import numpy as np
import pytest

from iras.errors import InvalidValue, IrasError
from iras.geometry import load_part, pickup_grasps, stable_pose_classes
from iras.geometry.grasp_sets import fixture_grasps, fixture_pose_for
from iras.geometry.poses import pose_matrix
from iras.logic.registry import PROVIDERS, dispatch, registry

PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]
CALLED_BY_ACTIONS = {
    "pose_classes": 1,
    "pickup_grasps": 2,
    "fixture_poses": 3,
    "fixture_grasps": 3,
    "mate_grasps": 4,
    "approach_point": 1,
}


def test_registered_with_the_arities_actions_pl_uses():
    assert "iras.geometry.predicates" in PROVIDERS
    reg = registry()
    for name, n in CALLED_BY_ACTIONS.items():
        spec = reg[name]
        assert spec.func.__module__ == "iras.geometry.predicates"
        assert len([a for a in spec.args if not a.startswith("-")]) == n, name
    for name in ("in_pose_class", "same_pose", "pose_matrix", "part_grasps"):
        assert name in reg


def test_results_agree_with_the_geometry():
    block = load_part("block")
    assert dispatch("pose_classes", ["block"]) == [c.name for c in stable_pose_classes(block)]
    assert dispatch("pickup_grasps", ["block", "block_top"]) == [
        g.id for g in pickup_grasps(block, "block_top")
    ]
    ptm, ftm, wo = dispatch("fixture_poses", ["block", "clamp", PAIRS])
    fp = fixture_pose_for("block", "clamp", PAIRS)
    assert np.array_equal(pose_matrix(ptm), fp.T_world_placed)
    assert np.array_equal(pose_matrix(ftm), fp.T_world_fixtured)
    assert wo == pytest.approx(fp.width)
    assert dispatch("fixture_grasps", ["block", "clamp", PAIRS]) == [
        g.id for g in fixture_grasps("block", "clamp", PAIRS)
    ]
    assert dispatch("same_pose", [ftm, ftm]) is True
    assert dispatch("same_pose", [ptm, ftm]) is False
    assert dispatch("in_pose_class", [ftm, ["block_bottom"]]) is True
    assert dispatch("in_pose_class", [ftm, ["block_top"]]) is False


def test_bad_arguments_raise_iras_errors():
    with pytest.raises(InvalidValue):
        dispatch("fixture_poses", ["block", "clamp", ["bottom"]])
    with pytest.raises(InvalidValue):
        dispatch("placement_pose", ["block", "block_bottom", float("nan"), 0.0, 0.0])
    with pytest.raises(IrasError, match="unknown part"):
        dispatch("pose_classes", ["anvil"])
    with pytest.raises(IrasError):
        dispatch("mate_grasps", ["peg", "no_mate", "none", []])
