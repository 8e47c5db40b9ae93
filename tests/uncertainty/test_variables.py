"""Boxes and the uncertainty transforms of eq. 6-10 and T_Δ (variables.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from iras.errors import IrasError
from iras.geometry.transforms import make_transform, rotx, roty, rotz, translation
from iras.uncertainty import (
    OBJECT_VARIABLES,
    Box,
    DuplicateVariable,
    InvalidInterval,
    MissingVariables,
    UnknownVariables,
    fixture_box,
    fixture_box_from_world,
    fixture_delta,
    fixture_offsets_from_world,
    gripper_box,
    gripper_delta,
    held_box,
    held_delta,
    held_pose,
    object_box,
    object_delta,
    object_pose,
)


def test_box_from_intervals_and_half_widths():
    b = Box.from_intervals({"a": (-1.0, 2.0), "b": 0.5, "c": 0})
    assert b.names == ("a", "b", "c")
    assert_allclose(b.lo, [-1.0, -0.5, 0.0])
    assert_allclose(b.hi, [2.0, 0.5, 0.0])
    assert_allclose(b.mid, [0.5, 0.0, 0.0])
    assert_allclose(b.radius, [1.5, 0.5, 0.0])
    assert b.interval("a") == (-1.0, 2.0)
    assert b.vertices().shape == (4, 3)  # c has zero width


def test_box_is_immutable():
    b = object_box(dx=0.001)
    with pytest.raises(ValueError):
        b.lo[0] = 5.0


@pytest.mark.parametrize(
    ("intervals", "why"),
    [
        ({"dx": (0.002, 0.001)}, "lo > hi"),
        ({"dx": (float("nan"), 0.001)}, "finite"),
        ({"dx": (0.0, float("inf"))}, "finite"),
        ({"dx": -0.001}, "half-width"),
        ({"dx": "wide"}, "expected"),
    ],
)
def test_invalid_intervals_carry_their_values(intervals, why):
    with pytest.raises(InvalidInterval) as e:
        Box.from_intervals(intervals)
    assert e.value.name == "dx"
    assert why in e.value.why
    assert isinstance(e.value, IrasError)


def test_box_constructor_checks_names_and_shapes():
    with pytest.raises(DuplicateVariable) as e:
        Box(("a", "a"), np.zeros(2), np.ones(2))
    assert e.value.name == "a"
    with pytest.raises(InvalidInterval):
        Box(("a", "b"), np.zeros(3), np.ones(3))
    with pytest.raises(InvalidInterval):
        Box(("a",), np.array([1.0]), np.array([0.0]))


def test_kind_boxes_name_their_variables():
    assert object_box().names == OBJECT_VARIABLES
    assert gripper_box(dthetag=0.01).interval("dthetag") == (-0.01, 0.01)
    assert fixture_box().names == ("dxf", "dyf", "dthetaf")
    assert held_box(hy=(0.0, 1e-4)).interval("hy") == (0.0, 1e-4)
    with pytest.raises(UnknownVariables) as e:
        object_box(dxg=0.001)
    assert e.value.unknown == ["dxg"] and "dx" in e.value.allowed


def test_merge_select_replace_hull():
    b = object_box(dx=0.001) | gripper_box(dxg=0.002)
    assert len(b) == 8 and "dxg" in b
    with pytest.raises(DuplicateVariable):
        b.merge(object_box(dx=0.005))
    assert b.merge(object_box(dx=0.001)) == b
    with pytest.raises(MissingVariables) as e:
        b.select(["dx", "hx"])
    assert e.value.missing == ["hx"]
    r = b.replace({"dx": (0.0, 0.003)})
    assert r.interval("dx") == (0.0, 0.003) and b.interval("dx") == (-0.001, 0.001)
    h = object_box(dx=(0.0, 0.001)).hull(object_box(dx=(-0.002, -0.001)))
    assert h.interval("dx") == (-0.002, 0.001)


def test_sample_and_contains(rng):
    b = object_box(dx=0.001, dy=(0.0, 0.002), dtheta=0.1)
    pts = b.sample(rng, 1000)
    assert b.contains(pts).all()
    assert not b.contains([[0.002, 0.0, 0.0, 0.0]]).any()


def test_object_pose_is_eq_6(rng):
    """T_w^{o+Δ} = T_Δo T_o R_Δo R_o: translate, then turn about the vertical through the
    object's origin."""
    R_o = rotx(0.3) @ roty(-0.2)
    p_o = np.array([0.4, 0.1, 0.05])
    T_wo = make_transform(R_o, p_o)
    v = object_box(dx=0.01, dy=0.01, dz=0.01, dtheta=0.2).sample(rng, 20)
    T_d, R_d = object_delta(v)
    expected = T_d @ translation(p_o) @ R_d @ make_transform(R_o)
    assert_allclose(object_pose(T_wo, v), expected, atol=1e-15)
    assert_allclose(R_d[3, :3, :3], rotz(v[3, 3]), atol=1e-15)


def test_gripper_fixture_held_deltas():
    g = gripper_delta([0.001, 0.002, 0.003, 0.1])
    assert_allclose(g, make_transform(rotz(0.1), [0.001, 0.002, 0.003]), atol=1e-15)
    f = fixture_delta([0.001, 0.002, -0.1])
    assert_allclose(f, make_transform(rotz(-0.1), [0.001, 0.002, 0.0]), atol=1e-15)
    h = held_delta([0.001, 0.002, 0.003, 0.1, 0.2, 0.3])
    assert_allclose(h, make_transform(rotx(0.1) @ roty(0.2) @ rotz(0.3), [0.001, 0.002, 0.003]))
    T = make_transform(rotz(0.5), [0.0, 0.0, 0.1])
    assert_allclose(held_pose(T, np.zeros(6)), T)


def test_fixture_offsets_convert_with_the_inverse_rotation(rng):
    """[ΔXf ΔYf 0 1]^t = R_f^-1 ΔO_f, and the box conversion encloses every converted point."""
    R_f = rotz(0.7)
    dO = np.array([0.002, -0.001, 0.0])
    assert_allclose(fixture_offsets_from_world(dO, R_f), (R_f.T @ dO)[:2])
    box = fixture_box_from_world(0.002, (-0.001, 0.003), 0.01, R_f)
    world = np.column_stack([rng.uniform(-0.002, 0.002, 500), rng.uniform(-0.001, 0.003, 500)])
    local = fixture_offsets_from_world(np.column_stack([world, np.zeros(500)]), R_f)
    pts = np.column_stack([local, np.zeros(500)])
    assert box.contains(pts).all()
    assert box.interval("dthetaf") == (-0.01, 0.01)
    # a quarter turn swaps the axes exactly
    q = fixture_box_from_world(0.002, (-0.001, 0.003), 0.0, rotz(math.pi / 2))
    assert_allclose(q.interval("dxf"), (-0.001, 0.003), atol=1e-15)
    assert_allclose(q.interval("dyf"), (-0.002, 0.002), atol=1e-15)
