"""The clamp: nothing to clamp, set down in the jaws, clamping to the fixtured pose."""

import numpy as np
import pytest

from iras.geometry.transforms import invert
from iras.interfaces.errors import FixtureStateError, NothingToClamp, PathRefused

from .scenario import block_into_clamp, line_to, offset, tcp


def test_clamping_nothing_is_refused(cell):
    before = cell.world
    with pytest.raises(NothingToClamp) as e:
        cell.clamp("clamp")
    assert e.value.fixture == "clamp"
    assert cell.world.same_as(before)
    assert cell.events[-1].kind == "clamp_refused"
    with pytest.raises(FixtureStateError):
        cell.unclamp("clamp")


def test_block_set_down_in_the_clamp_and_clamped(cell):
    fpose = block_into_clamp(cell, clamp_it=True, release=False)
    w = cell.world
    assert w.clamped["clamp"] and w.fixture_part["clamp"] == "block"
    assert w.held == "block" and w.resting_class["block"] is None
    # the jaws pushed the block from its set-down pose onto the fixed jaw: the fixtured pose
    np.testing.assert_allclose(w.T_world_part["block"], fpose.T_world_fixtured, atol=1e-9)
    fx = cell.cell.fixture("clamp")
    V = cell.parts["block"].mesh.vertices
    T_f = invert(fx.T_world_fixture) @ w.T_world_part["block"]
    y = V @ T_f[1, :3] + T_f[1, 3]
    assert y.min() == pytest.approx(0.0, abs=1e-9)  # on the fixed jaw's face
    clamp_ev = [e for e in cell.events if e.kind == "clamp"][-1]
    assert clamp_ev.data["width"] == pytest.approx(fpose.width)
    assert clamp_ev.data["moved"] == pytest.approx(0.004, abs=1e-6)
    # the arm cannot pull a clamped part away
    before = cell.world
    with pytest.raises(PathRefused) as e:
        line_to(cell, offset(tcp(cell), dz=0.05))
    assert e.value.kind == "clamped"
    assert cell.world.same_as(before)
    with pytest.raises(FixtureStateError):
        cell.clamp("clamp")
    # let go: it stays in the fixture
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    w = cell.world
    assert w.held is None and w.fixture_part["clamp"] == "block"
    np.testing.assert_allclose(w.T_world_part["block"], fpose.T_world_fixtured, atol=1e-9)
    cell.unclamp("clamp")
    w = cell.world
    assert not w.clamped["clamp"] and w.fixture_part["clamp"] == "block"
    assert [e.kind for e in cell.events[-2:]] == ["move", "unclamp"]
    cell.clamp("clamp")  # a part resting in the open jaws can be clamped again
    assert cell.world.clamped["clamp"]
    assert cell.violations() == []


def test_released_in_the_open_jaws_it_stays_in_the_fixture(cell):
    fpose = block_into_clamp(cell, clamp_it=False, release=True)
    w = cell.world
    assert w.fixture_part["clamp"] == "block" and not w.clamped["clamp"]
    np.testing.assert_allclose(w.T_world_part["block"], fpose.T_world_placed, atol=1e-6)
    rel = [e for e in cell.events if e.kind == "release"][-1]
    assert rel.data["into"] == "fixture"
    assert cell.violations() == []


def test_clamping_squares_a_part_set_down_askew(cell):
    from iras.geometry import pickup_grasps
    from iras.geometry.grasp_sets import fixture_grasps, fixture_pose_for
    from iras.geometry.transforms import make_transform, rotation_angle, rotz

    from .scenario import BLOCK_PAIRS, carry_to, first_pick

    fpose = fixture_pose_for("block", "clamp", BLOCK_PAIRS)
    ok = {g.id for g in fixture_grasps("block", "clamp", BLOCK_PAIRS)}
    grasps = [g for g in pickup_grasps(cell.parts["block"], "block_bottom") if g.id in ok]
    first_pick(cell, "block", grasps)
    c = fpose.T_world_placed[:3, :3] @ cell.parts["block"].center_mass
    c += fpose.T_world_placed[:3, 3]
    turn = make_transform(rotz(0.05), c - rotz(0.05) @ c)  # 2.9 deg about the centre of mass
    T_askew = turn @ fpose.T_world_placed
    T_askew[1, 3] += 0.001  # and 1 mm further from the fixed jaw
    carry_to(cell, T_askew)
    cell.open_gripper()
    line_to(cell, offset(tcp(cell), dz=0.1))
    w = cell.world
    assert w.fixture_part["clamp"] == "block"
    assert rotation_angle(w.T_world_part["block"][:3, :3].T @ fpose.T_world_fixtured[:3, :3]) > 0.04
    cell.clamp("clamp")
    T = cell.world.T_world_part["block"]
    assert rotation_angle(T[:3, :3].T @ fpose.T_world_fixtured[:3, :3]) < 1e-9
    np.testing.assert_allclose(T[1:3, 3], fpose.T_world_fixtured[1:3, 3], atol=1e-9)
    assert abs(T[0, 3] - fpose.T_world_fixtured[0, 3]) < 0.003  # its place along the jaws
    assert cell.violations() == []
