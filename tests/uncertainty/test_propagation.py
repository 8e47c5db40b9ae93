"""How the actions change the boxes (propagation.py): each rule against its physical model at
sampled points, and the paper's assembly (Fig. 9-13, Sec. VIII item 5) step by step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from iras.errors import InvalidValue
from iras.geometry import load_cell, load_part
from iras.geometry.grasp_sets import fixture_ok_grasps, fixture_pose_for
from iras.geometry.grasps import grasp_by_id, pickup_grasps
from iras.geometry.stable_poses import placement_transform, pose_class
from iras.geometry.transforms import invert, make_transform, perpendicular_basis, rotx, rotz, unit
from iras.uncertainty import (
    FIXTURE_VARIABLES,
    GRIPPER_VARIABLES,
    HELD_VARIABLES,
    OBJECT_VARIABLES,
    MateSetup,
    RotationTooLarge,
    UnsupportedGeometry,
    after_assemble,
    after_fixture,
    after_locate,
    after_pickup,
    after_putdown,
    after_unfixture,
    check,
    fixture_box,
    fixture_condition_for,
    fixture_point_of,
    fixture_pose,
    fixtured_world_box,
    gripper_box,
    gripper_pose,
    held_box,
    held_pose,
    mate_condition,
    object_box,
    object_pose,
    pickup_condition_for,
)
from iras.uncertainty.tolerances import CLAMP_CENTERING_ERROR, JAW_CENTERING_ERROR

from .cases import random_box, random_grasp

N = 5000


def _cols(box, names, pts):
    return pts[:, [box.index(n) for n in names]]


def _twist(R: np.ndarray, axis) -> np.ndarray:
    """The twist angles (rad) about ``axis`` of rotations ``(N, 3, 3)`` (swing-twist, from
    scipy's quaternions)."""
    q = Rotation.from_matrix(R).as_quat()  # x, y, z, w
    return 2.0 * np.arctan2(q[:, :3] @ np.asarray(axis, float), q[:, 3])


def _contains(box, names, values):
    pts = np.column_stack(values)
    sub = box.select(names)
    assert sub.contains(pts).all(), (sub, pts.min(0), pts.max(0))


def test_after_locate_centres_the_box_on_the_measurement():
    box = after_locate([0.5, 0.2, 3.1], [0.498, 0.199, 3.08], [0.503, 0.2015, -3.12])
    assert_allclose(box.interval("dx"), (-0.002, 0.003), atol=1e-12)
    assert_allclose(box.interval("dy"), (-0.001, 0.0015), atol=1e-12)
    # θ bounds across ±π are taken about the measurement
    lo, hi = box.interval("dtheta")
    assert lo == pytest.approx(-0.02) and hi == pytest.approx(-0.02 + 2 * math.pi - 6.2)


@pytest.mark.parametrize("kind", ["parallel_faces", "cylinder"])
def test_after_pickup_holds_every_squeezed_pose(kind, rng):
    """The held box holds the part's pose in the actual gripper at every sampled point: the
    grasp point's x and z, y within the jaws' own error, and the rotation the jaws leave (the
    twist about y for faces; for a cylinder, whatever aligns its axis with the pads)."""
    for _ in range(8):
        T_wo = make_transform(rotz(rng.uniform(-3, 3)), [*rng.uniform(0.2, 0.8, 2), 0.03])
        T_pt, _, _ = random_grasp(rng)
        obj = random_box(rng, OBJECT_VARIABLES)
        grip = random_box(rng, GRIPPER_VARIABLES, 0.3)
        held = after_pickup(T_wo, obj, T_pt, grip, kind)
        assert held.interval("hy") == (-JAW_CENTERING_ERROR, JAW_CENTERING_ERROR)
        pts = (obj | grip).sample(rng, N)
        Obj = object_pose(T_wo, _cols(obj | grip, OBJECT_VARIABLES, pts))
        G = gripper_pose(T_wo @ T_pt, _cols(obj | grip, GRIPPER_VARIABLES, pts))
        T_rel = np.linalg.inv(G) @ Obj @ T_pt
        R = T_rel[:, :3, :3]
        jaw = rng.uniform(-JAW_CENTERING_ERROR, JAW_CENTERING_ERROR, N)
        if kind == "parallel_faces":
            psi = _twist(R, [0, 1, 0])
            angles = [np.zeros(N), psi, np.zeros(N)]
        else:
            c = np.array([1.0, 0.0, 0.0])  # the cylinder's axis along the TCP's x
            v = R @ c
            t = v - v[:, 1:2] * np.array([0.0, 1.0, 0.0])
            t /= np.linalg.norm(t, axis=1, keepdims=True)
            axis = np.cross(v, t)
            ang = np.arcsin(np.clip(np.linalg.norm(axis, axis=1), 0, 1))
            rv = (
                axis
                / np.maximum(np.linalg.norm(axis, axis=1, keepdims=True), 1e-300)
                * ang[:, None]
            )
            Rres = Rotation.from_rotvec(rv).as_matrix() @ R
            assert_allclose((Rres @ c)[:, 1], 0.0, atol=1e-12)
            angles = list(Rotation.from_matrix(Rres).as_euler("XYZ").T)
        _contains(held, HELD_VARIABLES, [T_rel[:, 0, 3], jaw, T_rel[:, 2, 3], *angles])


def test_a_top_grasp_keeps_no_pivot_and_the_jaws_remove_the_sensing_error():
    """Sec. VIII item 5: a block sensed within ±3 mm and ±2° and grasped from above with the
    jaws closing along its x: the held error along the closing axis is only the jaws' own, the
    twist about it is zero (the part turned about the vertical, which the jaws straighten),
    and the sensing error stays along the pads (x) only."""
    block = load_part("block")
    cls = pose_class(block, "block_bottom")
    T_wo = placement_transform(cls, 0.3, (0.5, 0.2))
    g = next(g for g in pickup_grasps(block, cls) if g.T_part_tcp[2, 2] < -0.99)
    obj = object_box(dx=0.003, dy=0.003, dtheta=math.radians(2))
    held = after_pickup(T_wo, obj, g.T_part_tcp, gripper_box())
    assert held.interval("hy") == (-JAW_CENTERING_ERROR, JAW_CENTERING_ERROR)
    assert max(map(abs, held.interval("hry"))) < 1e-9
    assert held.interval("hrx") == held.interval("hrz") == (0.0, 0.0)
    hi = held.interval("hx")[1]
    assert 0.003 < hi < 0.003 * math.sqrt(2) + 0.001  # the world's x and y error, projected
    assert max(map(abs, held.interval("hz"))) < 1e-9  # the part's height is known


def test_after_putdown_holds_every_settled_pose(rng):
    """The object box on the table holds the part's origin and its twist about the vertical
    at every sampled point; with a tilt, ``settle_lever`` widens the box by the chord."""
    for _ in range(8):
        T_wt = make_transform(rotx(math.pi) @ rotz(rng.uniform(-3, 3)), [0.5, 0.3, 0.1])
        T_pt, _, _ = random_grasp(rng)
        held = random_box(rng, HELD_VARIABLES)
        grip = random_box(rng, GRIPPER_VARIABLES, 0.3)
        T_wo, obj = after_putdown(T_wt, held, grip, T_pt)
        assert_allclose(T_wo, T_wt @ invert(T_pt))
        box = held | grip
        pts = box.sample(rng, N)
        G = gripper_pose(T_wt, _cols(box, GRIPPER_VARIABLES, pts))
        W = G @ held_pose(invert(T_pt), _cols(box, HELD_VARIABLES, pts))
        theta = _twist(W[:, :3, :3] @ T_wo[:3, :3].T, [0, 0, 1])
        d = W[:, :3, 3] - T_wo[:3, 3]
        _contains(obj, ("dx", "dy", "dtheta"), [d[:, 0], d[:, 1], theta])
        assert obj.interval("dz") == (0.0, 0.0)
    _, wide = after_putdown(T_wt, held, grip, T_pt, settle_lever=0.05)
    assert wide.interval("dx")[1] > obj.interval("dx")[1]


def test_after_fixture_holds_every_clamped_pose(rng):
    """After the clamp closes: the error along the clamping axis is the clamp's own, along the
    jaws it is the fixture point's at placement, and the rotation is gone."""
    block = load_part("block")
    clamp = load_cell().fixture("clamp")
    pose = fixture_pose_for("block", "clamp", (("bottom", "base"), ("yneg", "fixed_jaw")))
    grasp = fixture_ok_grasps(block, pose)[0]
    P_o = fixture_point_of(pose, clamp)
    T_fp = invert(clamp.T_world_fixture) @ pose.T_world_placed
    k = clamp.model.clamping_axis
    for _ in range(6):
        held = random_box(rng, HELD_VARIABLES)
        grip = random_box(rng, GRIPPER_VARIABLES, 0.3)
        fix = random_box(rng, FIXTURE_VARIABLES, 0.3)
        obj = after_fixture(T_fp, pose.T_fixture_part, grasp.T_part_tcp, P_o, k, held, grip, fix)
        assert obj.interval("dtheta") == obj.interval("dz") == (0.0, 0.0)
        assert obj.interval("dy") == pytest.approx((-CLAMP_CENTERING_ERROR, CLAMP_CENTERING_ERROR))
        box = held | grip | fix
        pts = box.sample(rng, N)
        F = fixture_pose(clamp.T_world_fixture, _cols(box, FIXTURE_VARIABLES, pts))
        G = gripper_pose(
            clamp.T_world_fixture @ T_fp @ grasp.T_part_tcp, _cols(box, GRIPPER_VARIABLES, pts)
        )
        part = (
            np.linalg.inv(F)
            @ G
            @ held_pose(invert(grasp.T_part_tcp), _cols(box, HELD_VARIABLES, pts))
        )
        P = part[:, :3, :3] @ P_o + part[:, :3, 3]
        P_ff = pose.T_fixture_part[:3, :3] @ P_o + pose.T_fixture_part[:3, 3]
        along = P[:, 0] - P_ff[0]  # the jaws run along the fixture's x
        a = rng.uniform(-CLAMP_CENTERING_ERROR, CLAMP_CENTERING_ERROR, N)
        _contains(obj, ("dx", "dy"), [along, a])


def test_fixtured_world_box_and_unfixture(rng):
    clamp = load_cell().fixture("clamp")
    T_wf = clamp.T_world_fixture @ make_transform(rotz(0.7))
    T_fo = make_transform(rotz(0.2), [0.01, 0.0225, 0.01])
    for _ in range(5):
        obj = random_box(rng, OBJECT_VARIABLES)
        fix = random_box(rng, FIXTURE_VARIABLES)
        T_wo, world = fixtured_world_box(T_wf, T_fo, obj, fix)
        box = obj | fix
        pts = box.sample(rng, N)
        W = fixture_pose(T_wf, _cols(box, FIXTURE_VARIABLES, pts)) @ object_pose(
            T_fo, _cols(box, OBJECT_VARIABLES, pts)
        )
        d = W[:, :3, 3] - T_wo[:3, 3]
        theta = _twist(W[:, :3, :3] @ T_wo[:3, :3].T, [0, 0, 1])
        _contains(world, OBJECT_VARIABLES, [d[:, 0], d[:, 1], d[:, 2], theta])
    T_pt = make_transform(rotx(math.pi), [0, 0, 0.03])
    grip = gripper_box(dxg=0.0002)
    held = after_unfixture(T_wf, T_fo, obj, fix, T_pt, grip)
    assert held == after_pickup(T_wo, world, T_pt, grip)
    with pytest.raises(UnsupportedGeometry):
        fixtured_world_box(make_transform(rotx(0.1)), T_fo, obj, fix)


def test_after_assemble_holds_every_mated_pose(round_mate, rect_mates, rng):
    """The mated peg's box (in the base's reference frame) holds its origin and twist for
    every sampled pre-insertion state and every lateral position within the clearance."""
    for mate in [round_mate, *rect_mates]:
        for _ in range(3):
            T_ref_base = make_transform(rotz(rng.uniform(-3, 3)), [0.0, 0.0225, 0.01])
            T_peg_tcp = make_transform(rotx(math.pi) @ rotz(rng.uniform(-3, 3)), [0, 0, 0.03])
            setup = MateSetup(mate, T_ref_base, T_peg_tcp, in_fixture=True)
            box = (
                random_box(rng, OBJECT_VARIABLES, 0.3)
                | random_box(rng, FIXTURE_VARIABLES, 0.3)
                | random_box(rng, GRIPPER_VARIABLES, 0.3)
                | random_box(rng, HELD_VARIABLES, 0.3)
            )
            T_rp, peg = after_assemble(setup, box)
            assert_allclose(T_rp, T_ref_base @ mate.T_other_part)
            pts = box.sample(rng, N)
            F = fixture_pose(np.eye(4), _cols(box, FIXTURE_VARIABLES, pts))
            B = F @ object_pose(T_ref_base, _cols(box, OBJECT_VARIABLES, pts))
            T_target = T_ref_base @ mate.T_other_part @ T_peg_tcp
            Pg = gripper_pose(T_target, _cols(box, GRIPPER_VARIABLES, pts)) @ held_pose(
                invert(T_peg_tcp), _cols(box, HELD_VARIABLES, pts)
            )
            rel = np.linalg.inv(B) @ Pg
            a = unit(mate.hole.axis)
            tau = _twist(rel[:, :3, :3] @ mate.T_other_part[:3, :3].T, a)
            if mate.kind == "rect":
                u = unit(mate.hole.x_axis)
                v = np.cross(a, u)
                cx, cy = mate.clearances
                tau = np.clip(tau, -mate.angular_clearance, mate.angular_clearance)
                lat = np.column_stack([rng.uniform(-cx, cx, N), rng.uniform(-cy, cy, N)])
            else:
                u, v = perpendicular_basis(a)
                r = mate.clearance * np.sqrt(rng.random(N))
                t = rng.uniform(-np.pi, np.pi, N)
                lat = np.column_stack([r * np.cos(t), r * np.sin(t)])
            T_bh = make_transform(np.column_stack([u, v, a]), mate.hole.point)
            T_hp = invert(T_bh) @ mate.T_other_part
            # the base's pose relative to its reference frame (the fixture's variables stay
            # with the fixture), the peg seated at a lateral offset and twist
            Bref = object_pose(T_ref_base, _cols(box, OBJECT_VARIABLES, pts))
            M = np.zeros((N, 4, 4))
            Rz = Rotation.from_rotvec(np.outer(tau, [0, 0, 1])).as_matrix()
            M[:, :3, :3], M[:, 3, 3] = Rz, 1.0
            M[:, 0, 3], M[:, 1, 3] = lat[:, 0], lat[:, 1]
            P = Bref @ T_bh @ M @ T_hp
            d = P[:, :3, 3] - T_rp[:3, 3]
            theta = _twist(P[:, :3, :3] @ T_rp[:3, :3].T, [0, 0, 1])
            _contains(peg, OBJECT_VARIABLES, [d[:, 0], d[:, 1], d[:, 2], theta])


def test_bad_propagation_input():
    T = np.eye(4)
    with pytest.raises(InvalidValue):
        after_pickup(T, object_box(), T, gripper_box(), grasp_kind="suction")
    with pytest.raises(InvalidValue):
        after_pickup(T, object_box(), T, gripper_box(), jaw_centering=-1e-4)
    with pytest.raises(UnsupportedGeometry):
        after_fixture(T, T, T, [0, 0, 0], [0, 0, 1], held_box(), gripper_box(), fixture_box())
    with pytest.raises(RotationTooLarge):
        after_putdown(T, held_box(hrx=(3.0, 3.3)), gripper_box(), T)  # may reach half a turn


def test_the_paper_assembly_step_by_step(round_mate):
    """The block and the peg of Sec. III through locate, pickup, fixture, pickup and assemble,
    with the checks of the actions that need one (Sec. VIII item 5): the jaws and the clamp
    squeeze out the sensing error along their axes; the mate cannot be guaranteed with the
    block's box the fixture action leaves, and a look at the fixtured block makes it safe."""
    block, peg = load_part("block"), load_part("peg")
    clamp = load_cell().fixture("clamp")
    grip = gripper_box(dxg=0.0001, dyg=0.0001, dzg=0.0001, dthetag=math.radians(0.1))
    fix = fixture_box(dxf=0.0003, dyf=0.0003, dthetaf=math.radians(0.2))
    # the block on the table, sensed within ±2 mm and ±1° (locate)
    cls = pose_class(block, "block_bottom")
    T_wb = placement_transform(cls, 0.0, (0.45, 0.15))
    x, y, d = T_wb[0, 3], T_wb[1, 3], math.radians(1.0)
    obj = after_locate([x, y, 0.0], [x - 0.002, y - 0.002, -d], [x + 0.002, y + 0.002, d])
    pose = fixture_pose_for("block", "clamp", (("bottom", "base"), ("yneg", "fixed_jaw")))
    grasp = grasp_by_id(block, "block_g9")  # from above, the jaws along the block's x
    assert grasp.id in {g.id for g in fixture_ok_grasps(block, pose)}
    assert check(pickup_condition_for(T_wb, grasp), obj | grip).holds
    held = after_pickup(T_wb, obj, grasp.T_part_tcp, grip)
    # the jaws removed the error along the block's x; its y error is along the pads
    assert held.interval("hy") == (-JAW_CENTERING_ERROR, JAW_CENTERING_ERROR)
    assert held.interval("hx")[1] > 0.002
    assert check(fixture_condition_for(pose, clamp, grasp), held | grip | fix).holds
    T_fp = invert(clamp.T_world_fixture) @ pose.T_world_placed
    in_clamp = after_fixture(
        T_fp,
        pose.T_fixture_part,
        grasp.T_part_tcp,
        fixture_point_of(pose, clamp),
        clamp.model.clamping_axis,
        held,
        grip,
        fix,
    )
    # the clamp removed the error along its axis (the block's y, the pads' direction)
    assert in_clamp.interval("dy") == pytest.approx((-CLAMP_CENTERING_ERROR, CLAMP_CENTERING_ERROR))
    assert in_clamp.interval("dx")[1] < 0.001
    # the peg, standing on its shaft's tip, sensed within ±0.2 mm and ±0.3°, grasped from above
    T_wp = placement_transform(pose_class(peg, "peg_shaft_tip"), 0.0, (0.3, 0.3))
    pg = grasp_by_id(peg, "peg_g5")
    e = math.radians(0.3)
    pobj = after_locate([0, 0, 0], [-0.0002, -0.0002, -e], [0.0002, 0.0002, e])
    pheld = after_pickup(T_wp, pobj, pg.T_part_tcp, grip)
    setup = MateSetup(round_mate, pose.T_fixture_part, pg.T_part_tcp, in_fixture=True)
    res = check(mate_condition(setup), in_clamp | fix | grip | pheld)
    assert not res.holds and res.margin.min() < 0
    # locate the fixtured block (world frame, ±0.2 mm, ±0.3°): now the mate is guaranteed
    T_w_block = clamp.T_world_fixture @ pose.T_fixture_part
    seen = after_locate([0, 0, 0], [-0.0002, -0.0002, -e], [0.0002, 0.0002, e])
    setup = MateSetup(round_mate, T_w_block, pg.T_part_tcp, in_fixture=False)
    res = check(mate_condition(setup), seen | grip | pheld)
    assert res.holds, res.as_dict()
    # the mated peg follows the block: its box is the block's plus the clearance
    T_wpeg, mated = after_assemble(setup, seen | grip | pheld)
    assert_allclose(T_wpeg, T_w_block @ round_mate.T_other_part)
    lo, hi = mated.interval("dx")
    c = round_mate.clearance
    assert -0.0002 - c - 1e-4 < lo < -c and c < hi < 0.0002 + c + 1e-4
    assert mated.interval("dz") == pytest.approx((0.0, 0.0), abs=1e-9)
