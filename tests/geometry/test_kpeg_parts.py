"""The k-peg parts: ``block6`` (six blind holes) and ``peg6`` (one mate per hole), made by
``scripts/make_block6.py``; the goals ``kpeg_1`` .. ``kpeg_6`` put ``peg_i`` into ``hole_i``
of ``block_kh``.

Checked: the shipped files are what the script writes and pass ``iras cell --check``; the
mesh generator's solid; the models (mates, stable poses, pickup grasps, the clamp pose with
the goal's contact pairs, regrasps); ``iras plan kpeg_K`` names K different mates; the arm
reaches every hole in the real cell with the block in the clamp and the pegs of the earlier
holes (or of all the other holes) in place; the simulator throws the seven parts.
"""

from __future__ import annotations

import importlib.util
import json
import math

import numpy as np
import pytest

from iras.cli import main
from iras.geometry import load_cell, load_part, pickup_grasps, stable_pose_classes
from iras.geometry.grasp_sets import fixture_grasps, fixture_pose_for, mate_grasps
from iras.geometry.mates import mated_pose
from iras.geometry.meshgen import box_with_hole_grid, box_with_hole_grid_contains
from tests.conftest import REPO
from tests.geometry.test_part_design import regrasps_needed

PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]
HOLES = range(1, 7)
INSTANCES = {"block_kh": "block6", **{f"peg_{i}": "peg6" for i in HOLES}}


def _mate(i: int) -> str:
    return f"peg6_in_block6_hole_{i}"


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("make_block6", REPO / "scripts/make_block6.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# -- the files and the generator ------------------------------------------------------------


def test_shipped_files_are_what_the_script_writes(script):
    for data in (script.block6(), script.peg6()):
        path = REPO / "iras/data/parts" / f"{data['name']}.json"
        assert path.read_text() == script.dumps(data), f"run scripts/make_block6.py ({path})"
    assert script.main(["--check"]) == 0


@pytest.mark.parametrize("name", ["block6", "peg6"])
def test_cell_check_passes(capsys, name):
    path = REPO / "iras/data/parts" / f"{name}.json"
    assert main(["cell", "--check", str(path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["ok"] and d["part"]["name"] == name


def test_hole_grid_mesh_is_the_solid(script):
    size, xs, ys = script.BLOCK_SIZE, script.HOLE_XS, script.HOLE_YS
    r, depth, n = script.HOLE_RADIUS, script.HOLE_DEPTH, script.SECTIONS
    part = load_part("block6")
    polygon = 0.5 * n * r * r * math.sin(2 * math.pi / n)
    assert part.mesh.volume == pytest.approx(np.prod(size) - len(xs) * len(ys) * polygon * depth)
    # away from the walls the mesh's inside is the exact solid's
    rng = np.random.default_rng(0)
    pts = rng.uniform([-0.05, -0.04, -0.005], [0.05, 0.04, 0.045], size=(4000, 3))
    near_wall = np.zeros(len(pts), dtype=bool)
    for x in xs:
        for y in ys:
            near_wall |= np.abs(np.hypot(pts[:, 0] - x, pts[:, 1] - y) - r) < 5e-4
    exact = box_with_hole_grid_contains(pts, size, xs, ys, r, depth)
    assert exact.sum() > 1000
    assert np.array_equal(part.contains(pts)[~near_wall], exact[~near_wall])
    with pytest.raises(ValueError, match="leaves its cell"):
        box_with_hole_grid(size, [-0.04, 0.0, 0.04], ys, r, depth)
    # blind holes leave a sphere-like closed surface: V - E + F = 2 with E = 3F/2
    for v, f in (
        box_with_hole_grid(size, xs, ys, r, depth, n),
        box_with_hole_grid((0.05, 0.04, 0.02), [0.0], [0.0], 0.01, 0.01, 16),
    ):
        assert len(f) == 2 * (len(v) - 2)


# -- the models -------------------------------------------------------------------------------


def test_models_mates_poses_grasps_and_fixture():
    block, peg = load_part("block6"), load_part("peg6")
    assert set(block.mate_features) == {f"hole_{i}" for i in HOLES}
    assert set(peg.mates) == {_mate(i) for i in HOLES}
    top = block.face("top").point[2]
    for i in HOLES:
        m = mated_pose(_mate(i))
        hole = block.mate_features[f"hole_{i}"]
        assert m.clearance == pytest.approx(0.001)  # R_h - R_p as peg and block
        assert peg.mate_features["shaft"].length < hole.length
        np.testing.assert_allclose(m.insertion, [0, 0, -1], atol=1e-12)
        T = m.T_other_part
        # shaft axis on the hole axis, shoulder on the top face, peg x along block -x
        np.testing.assert_allclose(T[:3, 3], [*hole.point[:2], top + 0.03], atol=1e-12)
        np.testing.assert_allclose(T[:3, :3], np.diag([-1.0, 1.0, -1.0]), atol=1e-12)
    for part in (block, peg):
        classes = stable_pose_classes(part)
        assert len(classes) == 4 and sum(c.probability for c in classes) == pytest.approx(1)
        assert all(pickup_grasps(part, c) for c in classes), part.name
    fp = fixture_pose_for("block6", "clamp", PAIRS)
    assert fp.width == pytest.approx(0.07) and fp.open_opening <= 0.08 + 1e-12
    ok = {g.id for g in fixture_grasps("block6", "clamp", PAIRS)}
    assert ok
    # every throw of the block reaches the clamp, after at most one regrasp
    need = regrasps_needed("block6", ok)
    assert set(need) == {c.name for c in stable_pose_classes(block)}
    assert max(need.values()) <= 1 and need["block6_bottom"] == 0


# -- the goals --------------------------------------------------------------------------------


@pytest.mark.parametrize("k", [1, 2, 3, 4, 5, 6])
def test_iras_plan_kpeg_names_k_different_mates(capsys, k):
    assert main(["plan", f"kpeg_{k}", "--json", "--no-cache", "--validate"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["ok"] and d["valid"]
    assemble = [a["args"] for a in d["actions"] if a["name"] == "assemble"]
    assert sorted((a[0], a[1], a[2]) for a in assemble) == [
        (f"peg_{i}", "block_kh", _mate(i)) for i in range(1, k + 1)
    ]
    fixture = [a["args"] for a in d["actions"] if a["name"] == "fixture"]
    assert [f[0] for f in fixture] == ["block_kh"]
    # the pegs go in in the order 1 .. K (the design of block6 and peg6 counts on it)
    from iras.planning import plan_goal

    plan = plan_goal(f"kpeg_{k}", use_cache=False)[0]
    ids = {a.args[0]: a.id for a in plan.by_name("assemble")}
    for i in range(1, k):
        assert plan.before(ids[f"peg_{i}"], ids[f"peg_{i + 1}"])


# -- the arm in the cell ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def cell_scene():
    """The robot, a scene with block6 fixtured in the clamp (jaws closed on it), and a
    function giving the grasps of peg i the arm reaches into hole i with the given holes
    already holding a peg (put in the scene as the belief puts parts)."""
    from iras.kinematics.collision import CollisionScene
    from iras.kinematics.model import load_puma762
    from iras.kinematics.reach import mate_reachable

    cell, robot = load_cell(), load_puma762()
    block, peg = load_part("block6"), load_part("peg6")
    fp = fixture_pose_for("block6", "clamp", PAIRS)
    scene = CollisionScene(robot, cell)
    scene.set_fixture_opening("clamp", fp.width)
    scene.set_part("block_kh", block.mesh, fp.T_world_fixtured)
    table = {g.id for c in stable_pose_classes(peg) for g in pickup_grasps(peg, c)}

    def reach(i: int, filled, approach: float = 0.05, retreat: bool = False) -> list[str]:
        """Ids of the grasps that mate peg i; with ``retreat`` only those from which the
        arm then also backs off 8 cm along the approach, the jaws open, as the executor does
        after letting go (``iras.execution.builtin.run_assemble``)."""
        for j in HOLES:
            scene.remove_part(f"peg_{j}")
        for j in filled:
            T = fp.T_world_fixtured @ mated_pose(_mate(j)).T_other_part
            scene.set_part(f"peg_{j}", peg.mesh, T)
        m = mated_pose(_mate(i))
        gs = [g for g in mate_grasps("peg6", _mate(i), "clamp", PAIRS) if g.id in table]
        res = mate_reachable(
            robot,
            scene,
            gs,
            fp.T_world_fixtured,
            m.T_other_part,
            approach=-m.insertion * approach,
            fixed_name="block_kh",
            held=(f"peg_{i}", peg.mesh),
            check_line=True,
        )
        ok = [int(n) for n in np.flatnonzero(res.feasible)]
        if retreat:
            scene.set_part(f"peg_{i}", peg.mesh, fp.T_world_fixtured @ m.T_other_part)
            ok = [n for n in ok if _backs_off(scene, res.q_target[n], gs[n].pregrasp_opening)]
            scene.remove_part(f"peg_{i}")
        return [res.ids[n] for n in ok]

    return robot, scene, fp, reach


def _backs_off(scene, q, opening: float, distance: float = 0.08) -> bool:
    from iras.errors import IrasError
    from iras.kinematics.motion import linear_path

    T = scene.robot.fk(q, "tcp")
    goal = T.copy()
    goal[:3, 3] -= distance * T[:3, 2]
    try:
        linear_path(scene, q, goal, opening)
    except IrasError:
        return False
    return True


def test_the_arm_puts_the_block_in_the_clamp(cell_scene):
    from iras.kinematics.reach import reachable

    robot, scene, fp, _ = cell_scene
    for j in HOLES:
        scene.remove_part(f"peg_{j}")
    gs = fixture_grasps("block6", "clamp", PAIRS)
    res = reachable(
        robot,
        scene,
        gs,
        fp.T_world_placed,
        approach=load_cell().fixture("clamp").approach_point_world,
        ignore=("part/block_kh",),
        check_line=True,
    )
    assert res.feasible.sum() >= 1


@pytest.mark.parametrize("approach", [0.04, 0.05])
def test_each_hole_is_reached_with_the_earlier_holes_filled(cell_scene, approach):
    """The plan's order: peg_i goes in with the pegs of holes 1 .. i-1 in place. Every
    grasp that does, when it is picked up straight from the table (from a peg lying on a
    side), also lets the arm back off afterwards, and there is such a grasp for every hole
    (from a peg lying on its xneg side)."""
    *_, reach = cell_scene
    peg = load_part("peg6")
    side = {
        g.id
        for c in stable_pose_classes(peg)
        if c.name != "peg6_shaft_tip"
        for g in pickup_grasps(peg, c)
    }
    for i in HOLES:
        ids = reach(i, range(1, i), approach)
        assert ids, i
        need = regrasps_needed("peg6", set(ids))
        assert need["peg6_xneg"] == 0, (i, ids)
        assert set(need) == {c.name for c in stable_pose_classes(peg)}
        direct = set(ids) & side
        assert set(reach(i, range(1, i), approach, retreat=True)) >= direct, (i, direct)


def test_each_hole_is_reached_with_all_other_holes_filled(cell_scene):
    """Any order: with the five other pegs in place a grasp still goes in (for the middle
    column only straight down the shaft, picked from the peg standing on its shaft)."""
    *_, reach = cell_scene
    for i in HOLES:
        ids = reach(i, [j for j in HOLES if j != i])
        assert ids, i
        need = regrasps_needed("peg6", set(ids))
        assert set(need) == {c.name for c in stable_pose_classes(load_part("peg6"))}


# -- the simulator ----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_the_simulator_throws_block6_and_six_pegs(seed):
    from iras.sim.cell import KinematicCell

    cell = load_cell()
    sim = KinematicCell(cell, parts=INSTANCES, seed=seed)
    assert {n: m.name for n, m in sim.parts.items()} == INSTANCES
    region = cell.area("throw_region")
    w = sim.world
    for name, model in INSTANCES.items():
        x, y = w.T_world_part[name][:2, 3]
        assert region.x_min <= x <= region.x_max and region.y_min <= y <= region.y_max
        assert w.resting_class[name] in {c.name for c in stable_pose_classes(load_part(model))}
