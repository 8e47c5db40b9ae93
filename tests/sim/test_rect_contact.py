"""The contact model of a rect peg in a rect hole: fits within the clearance per axis and
the angular clearance, jams beyond; in the simulated cell and in a whole episode."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from iras.geometry.mates import rect_angular_clearance
from iras.geometry.parts import MateFeature
from iras.geometry.transforms import make_transform, rotx, rotz
from iras.interfaces.errors import MatingJammed
from iras.sim.contact import (
    PegHoleState,
    RectPegHoleState,
    contact_wrench,
    peg_hole_state,
)
from iras.sim.tolerances import JAM_AXIAL_FORCE, SEAT_AXIAL_FORCE
from tests.geometry.test_rect_mate import write_pair

from .scenario import carry_to, first_pick, ik_near, line_to, offset, tcp

SHAFT, POCKET = (0.020, 0.012), (0.022, 0.014)
C = 0.001  # the clearance per side

#: the peg's shaft (base at the head's top, z = 30 mm, axis +z) and the block's pocket
#: (entry on the top face, z = 40 mm, axis +z out of it)
PEG = MateFeature(
    "shaft",
    "rect_peg",
    "shaft_xpos",
    np.array([0.0, 0.0, 0.03]),
    np.array([0.0, 0.0, 1.0]),
    math.hypot(*SHAFT) / 2,
    0.025,
    size=SHAFT,
    x_axis=np.array([1.0, 0.0, 0.0]),
)
HOLE = MateFeature(
    "pocket",
    "rect_hole",
    "pocket_xpos",
    np.array([0.0, 0.0, 0.04]),
    np.array([0.0, 0.0, 1.0]),
    math.hypot(*POCKET) / 2,
    0.03,
    size=POCKET,
    x_axis=np.array([1.0, 0.0, 0.0]),
)
SQUARE_PEG = MateFeature(**{**PEG.__dict__, "size": (0.014, 0.014)})
SQUARE_HOLE = MateFeature(**{**HOLE.__dict__, "size": (0.016, 0.016)})


def _peg_pose(dx=0.0, dy=0.0, twist=0.0, lift=0.0, tilt=0.0) -> np.ndarray:
    """The peg mated in the hole (block at the origin), shifted ``dx``, ``dy``, turned
    ``twist`` about the hole axis, raised ``lift`` and tilted ``tilt`` about x at its base."""
    R = rotz(twist) @ rotx(math.pi + tilt)  # shaft axis down into the hole
    base = np.array([dx, dy, 0.04 + lift])
    return make_transform(R, base - R @ PEG.point)


def _state(peg=PEG, hole=HOLE, **kw) -> RectPegHoleState:
    st = peg_hole_state(_peg_pose(**kw), peg, np.eye(4), hole)
    assert isinstance(st, RectPegHoleState)
    return st


def test_seated_on_axis():
    st = _state()
    assert st.seated and st.inserted and st.in_corridor and st.fits
    assert st.clearance == pytest.approx(C) and st.error == pytest.approx(0.0, abs=1e-12)
    assert st.clearances == pytest.approx((C, C)) and st.twist == pytest.approx(0.0)
    assert st.angular_clearance == pytest.approx(rect_angular_clearance(SHAFT, POCKET, 0.0))
    assert st.depth == pytest.approx(0.025) and st.full_depth == 0.025


@pytest.mark.parametrize(
    ("kw", "fits"),
    [
        ({"dx": 0.9 * C}, True),
        ({"dx": 1.1 * C}, False),
        ({"dy": -0.9 * C}, True),
        ({"dy": -1.1 * C}, False),
        # per axis: 0.9 mm both ways fits, though 1.27 mm off the axis (a round peg would jam)
        ({"dx": 0.9 * C, "dy": 0.9 * C}, True),
        ({"twist": 0.9 * rect_angular_clearance(SHAFT, POCKET, 0.0)}, True),
        ({"twist": -1.1 * rect_angular_clearance(SHAFT, POCKET, 0.0)}, False),
        # each within its clearance alone, not together: the turned section is wider
        ({"twist": 0.05, "dx": 0.9 * C}, False),
        ({"twist": 0.05, "dx": 0.5 * C}, True),
        # half a turn is the equivalent alignment, a quarter turn does not fit
        ({"twist": math.pi}, True),
        ({"twist": math.pi / 2}, False),
    ],
)
def test_fits_within_the_clearance_per_axis_and_the_angular_clearance(kw, fits):
    st = _state(**kw)
    assert st.in_corridor and st.inserted
    assert st.fits is fits
    assert (st.error <= st.clearance) is fits
    assert st.lateral == pytest.approx((kw.get("dx", 0.0), kw.get("dy", 0.0)), abs=1e-12)


def test_twist_is_measured_from_the_nearest_fitting_alignment():
    assert _state(twist=0.03).twist == pytest.approx(0.03)
    assert abs(_state(twist=math.pi - 0.03).twist) == pytest.approx(0.03)
    # a quarter turn does not fit (12 x 20 mm in 22 x 14 mm): the error is a quarter turn
    st = _state(twist=math.pi / 2 + 0.01)
    assert abs(st.twist) == pytest.approx(math.pi / 2 - 0.01)
    assert st.clearances[1] < 0 and not st.fits


def test_a_square_peg_fits_at_every_quarter_turn():
    for k in range(4):
        st = _state(SQUARE_PEG, SQUARE_HOLE, twist=k * math.pi / 2 + 0.01)
        assert st.fits and st.twist == pytest.approx(0.01)
    assert not _state(SQUARE_PEG, SQUARE_HOLE, twist=math.pi / 4).fits


def test_above_the_entry_and_tilted():
    st = _state(lift=0.028)
    assert not st.inserted and st.depth == pytest.approx(-0.003)
    assert st.in_corridor and st.fits
    # tilted about x: the tip swings along y, beyond the clearance at full depth
    st = _state(tilt=0.1)
    assert st.angle == pytest.approx(0.1) and not st.fits
    assert abs(st.lateral[1]) > C


def test_jam_wrench_pushes_back_towards_the_axis():
    st = _state(dx=1.5 * C)
    assert not st.fits
    np.testing.assert_allclose(st.error_dir, [1, 0, 0], atol=1e-12)
    assert st.error - st.clearance == pytest.approx(0.5 * C)
    w = contact_wrench(st, True, np.eye(4))
    assert w[0] < 0 and w[2] == pytest.approx(JAM_AXIAL_FORCE)
    seated = contact_wrench(_state(), False, np.eye(4))
    np.testing.assert_allclose(seated[:3], [0, 0, SEAT_AXIAL_FORCE], atol=1e-12)


def test_the_round_model_is_unchanged():
    from iras.geometry import load_part
    from iras.geometry.mates import mated_pose

    m = mated_pose("peg_in_block_hole")
    st = peg_hole_state(m.T_other_part, m.peg, np.eye(4), m.hole)
    assert type(st) is PegHoleState
    assert st.clearance == 0.013 - 0.012 and st.fits and st.seated
    assert load_part("peg").mate_features["shaft"].kind == "round_peg"


# -- in the simulated cell ----------------------------------------------------------------
PEG_NAME, BLOCK_NAME = "rp_sim", "rb_sim"


@pytest.fixture
def rect_cell(tmp_path, monkeypatch):
    """A cell with the rect block flat (pocket up) and the rect peg on its side."""
    from iras.sim.cell import KinematicCell

    monkeypatch.setenv("IRAS_DATA", str(tmp_path))
    write_pair(tmp_path, PEG_NAME, BLOCK_NAME)
    c = KinematicCell(parts=(BLOCK_NAME, PEG_NAME), seed=0)
    c.place(BLOCK_NAME, f"{BLOCK_NAME}_bottom", 0.70, 0.15, 0.2)
    c.place(PEG_NAME, f"{PEG_NAME}_xneg", 0.75, -0.10, 0.3)
    return c


def _pick_for_mate(cell):
    from iras.geometry import pickup_grasps
    from iras.geometry.grasp_sets import mate_grasps

    mate_id = f"{PEG_NAME}_in_{BLOCK_NAME}"
    ok = {g.id for g in mate_grasps(PEG_NAME, mate_id)}
    cls = cell.world.resting_class[PEG_NAME]
    gs = [g for g in pickup_grasps(cell.parts[PEG_NAME], cls) if g.id in ok]
    # those the arm reaches at the mate and above it
    gs = [
        g
        for g in gs
        if ik_near(cell, T := _goal(cell, g.id) @ g.T_part_tcp) and ik_near(cell, offset(T, 0.06))
    ]
    return first_pick(cell, PEG_NAME, gs)


def _goal(cell, grasp_id, dx=0.0, twist=0.0):
    """The peg's mated pose for the grasp (the alternative in which it is free), shifted
    ``dx`` along world x and turned ``twist`` about the hole axis."""
    from iras.geometry.grasp_sets import mate_pose_for_grasp

    m = mate_pose_for_grasp(f"{PEG_NAME}_in_{BLOCK_NAME}", grasp_id)
    T_block = cell.world.T_world_part[BLOCK_NAME]
    T = T_block @ make_transform(rotz(twist)) @ m.T_other_part
    T[0, 3] += dx
    return T


def test_the_rect_peg_goes_in_and_stays(rect_cell):
    cell = rect_cell
    g, _ = _pick_for_mate(cell)
    carry_to(cell, _goal(cell, g.id), back=0.06, vertical=True)
    F = tcp(cell)[:3, :3] @ cell.read_force_torque()[:3]
    np.testing.assert_allclose(F, [0, 0, SEAT_AXIAL_FORCE], atol=0.5)
    pe, ae = cell.mate_error(PEG_NAME, BLOCK_NAME)
    assert pe < 1e-9 and ae < 1e-9
    cell.open_gripper()
    assert cell.world.mated == {PEG_NAME: BLOCK_NAME}
    line_to(cell, offset(tcp(cell), dz=0.1))
    assert cell.violations() == []


@pytest.mark.parametrize(
    ("kw", "what"),
    [({"dx": 1.5 * C}, "lateral"), ({"twist": 0.15}, "twist")],
)
def test_the_rect_peg_jams_beyond_its_clearances(rect_cell, kw, what):
    cell = rect_cell
    g, _ = _pick_for_mate(cell)
    with pytest.raises(MatingJammed) as e:
        carry_to(cell, _goal(cell, g.id, **kw), back=0.06, vertical=True)
    assert (e.value.part, e.value.partner) == (PEG_NAME, BLOCK_NAME)
    assert e.value.depth < 1e-3
    jam = [x for x in cell.events if x.kind == "jam"][-1]
    assert jam.data["cause"] == "lateral error" and jam.data["error"] > jam.data["clearance"]
    line_to(cell, offset(tcp(cell), dz=0.05))
    assert cell.violations() == []


def test_within_the_clearances_it_mates(rect_cell):
    cell = rect_cell
    g, _ = _pick_for_mate(cell)
    carry_to(cell, _goal(cell, g.id, dx=0.6 * C, twist=0.02), back=0.06, vertical=True)
    cell.open_gripper()
    assert cell.world.mated == {PEG_NAME: BLOCK_NAME}
    pe, ae = cell.mate_error(PEG_NAME, BLOCK_NAME)
    assert pe < 1.5 * C and ae == pytest.approx(0.02, abs=1e-6)
    assert cell.violations() == []


# -- a whole episode ------------------------------------------------------------------------
def _scenario(folder, peg: str, block: str) -> str:
    goal = (
        f"[assembled({peg}_on_{block}, gripper_held_object({peg}), fixtured_object({block}), "
        "mate_faces([shaft_xpos-pocket_xpos, shoulder-top]), "
        f"mate_transform({peg}_in_{block}), mate_vector([0, 0, -1]), fixture(clamp), "
        "contact_face_pairs([bottom-base, yneg-fixed_jaw]))]"
    )
    d = folder / "scenarios"
    d.mkdir(exist_ok=True)
    path = d / "rect_clamp.json"
    path.write_text(
        json.dumps(
            {
                "format": "iras-scenario/2",
                "name": "rect_clamp",
                "description": "A rect peg into the rect pocket of a block in the clamp.",
                "goal": goal,
                "parts": {block: block, peg: peg},
                "sensor_noise": {"xy_m": 0.0005, "theta_rad": 0.005},
            }
        )
    )
    return str(path)


def test_an_episode_assembles_the_rect_pair(tmp_path, monkeypatch):
    from iras.harness.episode import EpisodeRunner

    monkeypatch.setenv("IRAS_DATA", str(tmp_path))
    monkeypatch.setenv("IRAS_CACHE_DIR", str(tmp_path / "cache"))
    write_pair(tmp_path, "rp_ep", "rb_ep")
    runner = EpisodeRunner(_scenario(tmp_path, "rp_ep", "rb_ep"), sensor="truth")
    assert "assemble" in [a.name for a in runner.plan.actions]
    res = runner.run(1)
    assert res.success, res


# -- execution: the alternative a grasp is free in -------------------------------------------
def test_mate_reachable_evaluates_each_grasp_at_the_alternative_it_is_free_in(
    tmp_path, monkeypatch
):
    """``mate_reachable`` as execution evaluates it: a grasp free only in the second
    equivalent mate (the head turned half a turn) is reached there, one free in both at the
    declared one; ``run_assemble`` tries the same list (``mate_poses_for_grasp``)."""
    from types import SimpleNamespace

    from iras.execution.constraints import eval_mate_reachable
    from iras.geometry import load_part, placement_transform, stable_pose_classes
    from iras.geometry.grasp_sets import mate_grasp_alternatives, mate_grasps
    from iras.geometry.mates import mate_alternatives
    from iras.kinematics.collision import CollisionScene
    from iras.kinematics.model import Q_READY, load_puma762
    from iras.planning.plan import PlannedAction

    monkeypatch.setenv("IRAS_DATA", str(tmp_path))
    peg, block = "rp_exe", "rb_exe"
    mate_id = write_pair(tmp_path, peg, block, head=(0.070, 0.036, 0.030), center=(0.031, 0.0))
    robot = load_puma762()
    scene = CollisionScene(robot)
    cls = next(c for c in stable_pose_classes(load_part(block)) if c.face == "bottom")
    T_block = placement_transform(cls, 0.3, (0.70, 0.15))
    scene.set_part(block, load_part(block).mesh, T_block)
    ctx = SimpleNamespace(
        robot=robot,
        belief=SimpleNamespace(scene=scene, models={peg: load_part(peg)}),
        pose_of=lambda var: T_block,
        q=lambda: Q_READY,
    )
    action = PlannedAction("a1", "assemble", (peg, block, mate_id, "[0, 0, -1]"))
    term = ("mate_reachable", "grasp_1", "pos_2", mate_id, 0.06)
    gs = mate_grasps(peg, mate_id)
    ok = eval_mate_reachable(ctx, action, term, gs, check_line=True)
    per = mate_grasp_alternatives(peg, mate_id)
    alts = mate_alternatives(mate_id)
    by_id = {g.id: g for g in gs}
    seen = set()
    for gid, (_q_app, q_target) in ok.items():
        k = per[gid][0]  # the first alternative it is free in, unless only a later one reaches
        T_tcp = robot.fk(q_target, "tcp")
        at = [
            j
            for j in per[gid]
            if np.allclose(T_tcp, T_block @ alts[j].T_other_part @ by_id[gid].T_part_tcp, atol=1e-6)
        ]
        assert at, gid
        seen.add(at[0])
        if at[0] != k:
            assert per[gid] == (0, 1) and at[0] == 1
    assert seen == {0, 1}, "grasps reached at the declared and at the turned mate"
    assert any(per[g] == (1,) for g in ok)
