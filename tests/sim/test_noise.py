"""The simulator's declared errors (iras.sim.noise, docs/noise.md): drawn inside the NoiseSpec
bounds, reproducible per seed, nothing drawn or changed with the default spec; the cameras
render from their true poses and hand back the nominal models; the clamp stands where the
drawn error puts it; grasps shift and turn the part inside their bounds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.geometry.transforms import invert
from iras.interfaces.noise import NoiseSpec, parse_noise
from iras.sim.cell import KinematicCell
from iras.sim.noise import clip_grasp_shift, draw_episode_errors, fixture_true_pose
from iras.sim.truth_sensor import TruthSensor

from .scenario import block_into_clamp, make_cell

SPEC = parse_noise(
    "camera_xy_mm=2,camera_theta_deg=0.5,overhead_xy_mm=3,clamp_xy_mm=1.5,clamp_theta_deg=0.4,"
    "grasp_shift_mm=1,grasp_turn_deg=1"
)


def test_drawn_errors_inside_the_bounds_and_reproducible():
    for seed in range(40):
        d = draw_episode_errors(SPEC, np.random.default_rng(seed), ["clamp", "vise"])
        assert abs(d["camera"]["x_m"]) <= SPEC.camera_xy_m
        assert abs(d["camera"]["y_m"]) <= SPEC.camera_xy_m
        assert abs(d["camera"]["theta_rad"]) <= SPEC.camera_theta_rad
        assert max(abs(v) for v in d["overhead"].values()) <= SPEC.overhead_xy_m
        for f in d["fixtures"].values():
            assert abs(f["x_m"]) <= SPEC.clamp_xy_m and abs(f["y_m"]) <= SPEC.clamp_xy_m
            assert abs(f["theta_rad"]) <= SPEC.clamp_theta_rad
    a = KinematicCell(seed=7, noise=SPEC).noise_drawn
    b = KinematicCell(seed=7, noise=SPEC).noise_drawn
    c = KinematicCell(seed=8, noise=SPEC).noise_drawn
    assert a == b and a != c
    assert a["camera"]["x_m"] != 0.0 and a["fixtures"]["clamp"]["theta_rad"] != 0.0


def test_default_spec_draws_nothing_and_changes_nothing():
    a = KinematicCell(seed=3)
    b = KinematicCell(seed=3, noise=NoiseSpec())
    assert b.cell is b.cell_nominal  # no fixture moved: the very same layout
    assert [(e.t, e.kind, e.data) for e in a.events] == [(e.t, e.kind, e.data) for e in b.events]
    assert a.world.same_as(b.world)
    d = b.noise_drawn
    assert not any(d["camera"].values()) and not any(d["overhead"].values())
    assert d["grasps"] == []
    # the other streams are the ones they were: the same throw with any noise
    c = KinematicCell(seed=3, noise=SPEC)
    for p in a.parts:
        np.testing.assert_array_equal(a.world.T_world_part[p], c.world.T_world_part[p])


def test_gripper_camera_renders_from_the_true_pose_and_returns_the_nominal_model():
    from iras.sim.cameras import CameraRenderer

    cell = KinematicCell(seed=5, noise=parse_noise("camera_xy_mm=2,camera_theta_deg=0.5"))
    cell.place("block", "block_bottom", 0.70, 0.15, 0.2)
    cell.place("peg", "peg_shaft_tip", 0.75, -0.10, 0.3)
    src = CameraRenderer("gripper")
    cell.attach_camera("gripper", src)
    img = cell.take_image("gripper", at_xy=(0.70, 0.15))
    T_tcp = cell.robot.fk(cell.joint_positions(), "tcp")
    np.testing.assert_allclose(img.camera.T_world_camera, T_tcp, atol=1e-12)  # nominal
    e = cell.noise_drawn["camera"]
    from iras.sim.noise import T_camera_true_camera

    T_true = T_tcp @ T_camera_true_camera(e)
    ref = src.render(cell.scene_objects(), T_true, np.random.default_rng(0))
    nom = src.render(cell.scene_objects(), T_tcp, np.random.default_rng(0))
    same = np.mean(np.abs(img.pixels.astype(int) - ref.pixels.astype(int)) <= 12)
    assert same > 0.99  # the same picture as from the true pose (other sensor noise)
    assert np.mean(np.abs(img.pixels.astype(int) - nom.pixels.astype(int)) > 40) > 1e-3


def test_overhead_camera_moved_by_its_error_returns_the_nominal_model():
    from iras.sim.cameras import CameraRenderer

    cell = KinematicCell(seed=5, noise=parse_noise("overhead_xy_mm=3"))
    src = CameraRenderer("overhead")
    cell.attach_camera("overhead", src)
    img = cell.take_image("overhead")
    np.testing.assert_array_equal(img.camera.T_world_camera, src.T_world_camera)
    assert max(abs(v) for v in cell.noise_drawn["overhead"].values()) > 0


def test_clamp_stands_where_the_drawn_error_puts_it():
    spec = parse_noise("clamp_xy_mm=1.5,clamp_theta_deg=0.4")
    cell = KinematicCell(seed=0, noise=spec)  # the throw of make_cell()
    cell.place("block", "block_bottom", 0.70, 0.15, 0.2)
    cell.place("peg", "peg_shaft_tip", 0.75, -0.10, 0.3)
    e = cell.noise_drawn["fixtures"]["clamp"]
    assert math.hypot(e["x_m"], e["y_m"]) > 2e-4
    T_nom = cell.cell_nominal.fixture("clamp").T_world_fixture
    T_true = cell.cell.fixture("clamp").T_world_fixture
    np.testing.assert_allclose(T_true, fixture_true_pose(T_nom, e))
    np.testing.assert_allclose(T_true[:3, 3] - T_nom[:3, 3], [e["x_m"], e["y_m"], 0.0])
    turn = math.atan2(*(T_true[:3, :3] @ T_nom[:3, :3].T)[[1, 0], [0, 0]])
    assert turn == pytest.approx(e["theta_rad"], abs=1e-12)
    # the scene the cameras and the collision checks see holds the true clamp
    seen = next(o for o in cell.scene_objects() if o.name == "clamp")
    np.testing.assert_allclose(seen.T_world_object, T_true)
    # clamped: the block lies on the TRUE fixed jaw's face, not the nominal one's
    block_into_clamp(cell, clamp_it=True, release=False)
    w = cell.world
    assert w.clamped["clamp"]
    V = cell.parts["block"].mesh.vertices
    y_true = (V @ (invert(T_true) @ w.T_world_part["block"])[1, :3]) + (
        invert(T_true) @ w.T_world_part["block"]
    )[1, 3]
    y_nom = (V @ (invert(T_nom) @ w.T_world_part["block"])[1, :3]) + (
        invert(T_nom) @ w.T_world_part["block"]
    )[1, 3]
    assert y_true.min() == pytest.approx(0.0, abs=1e-9)
    assert abs(y_nom.min()) > 1e-4
    assert cell.violations() == []


def test_grasp_shift_and_turn_inside_their_bounds_and_physically_possible():
    from iras.geometry import pickup_grasps

    from .scenario import first_pick

    spec = parse_noise("grasp_shift_mm=2,grasp_turn_deg=2")
    held = []
    for seed in range(3):
        cell = make_cell(seed)
        cell._sim.noise = spec  # the grasp noise alone, on the placed parts of make_cell
        cls = cell.world.resting_class["block"]
        first_pick(cell, "block", pickup_grasps(cell.parts["block"], cls), lift=0.0)
        g = cell.noise_drawn["grasps"]
        assert len(g) == 1 and g[0]["part"] == "block"
        assert abs(g[0]["shift_m"]) <= spec.grasp_shift_m + 1e-15
        assert abs(g[0]["turn_rad"]) <= spec.grasp_turn_rad + 1e-15
        w = cell.world
        V = cell.parts["block"].mesh.vertices
        Tw = w.T_world_part["block"]
        assert float((V @ Tw[:3, :3].T + Tw[:3, 3])[:, 2].min()) >= -1e-9  # not in the table
        ev = [e for e in cell.events if e.kind == "grasp"][-1]
        assert ev.data["grasp_shift_m"] == g[0]["shift_m"]
        held.append(g[0])
    assert any(abs(h["shift_m"]) > 0 or abs(h["turn_rad"]) > 0 for h in held)


def test_clip_grasp_shift():
    V = np.array([[0.0, 0.0, -0.01], [0.0, 0.0, 0.02]])
    down = np.array([0.0, 0.0, -1.0])  # TCP z pointing down (a top grasp)
    # resting on the table: the part can only go up (towards the palm, -z), not into the palm
    assert clip_grasp_shift(V, down, -0.055, 0.0, 0.001, 0.002) == 0.0
    assert clip_grasp_shift(V, down, -0.055, 0.0, -0.001, 0.002) == -0.001
    assert clip_grasp_shift(V, down, -0.0105, 0.0, -0.001, 0.002) == pytest.approx(-0.0005)
    # a turn that digs 0.3 mm in needs at least 0.3 mm up; beyond the bound: none
    assert clip_grasp_shift(V, down, -0.055, -0.0003, 0.0, 0.002) == pytest.approx(-0.0003)
    assert clip_grasp_shift(V, down, -0.055, -0.0003, 0.0, 0.0002) is None
    # lifted off any support: the whole bound
    assert clip_grasp_shift(V, down, -0.055, math.inf, 0.0015, 0.002) == 0.0015


def test_truth_sensor_bounds_three_sigma():
    cell = make_cell(0)
    s = TruthSensor(cell, 0.001, 0.01, seed=4)
    truth = cell.world.T_world_part["block"]
    from iras.sim.truth_sensor import placement_of

    _, x, y, th = placement_of("block", truth)
    for _ in range(300):
        d = s.locate("block")
        lo, hi = d.bounds
        assert hi[0] - d.x == pytest.approx(0.003) and d.x - lo[0] == pytest.approx(0.003)
        assert hi[2] - d.theta == pytest.approx(0.03)
        assert lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]
        dth = math.remainder(th - d.theta, 2 * math.pi)
        assert -0.03 - 1e-12 <= dth <= 0.03 + 1e-12
    exact = TruthSensor(cell).locate("block")
    assert exact.bounds == ((exact.x, exact.y, exact.theta), (exact.x, exact.y, exact.theta))
