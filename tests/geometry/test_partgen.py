"""Generated part files (:mod:`iras.geometry.partgen`): they load and pass ``check_model``,
every triangle lies on one named face, their symmetry groups are those the head implies, the
fiducials fix the yaw and follow the symmetry, mesh-file parts are the same solids, and a
box-head and a hexagonal-head pair plan (an odd-gon head is refused with the planner's
reason)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from iras.geometry import load_part, part_symmetries, stable_pose_classes
from iras.geometry import partgen as pg
from iras.geometry.parts import check_model
from iras.geometry.transforms import rotz

BLOCK = (0.080, 0.050, 0.040)


def _spec(name: str, sides: int, mesh_file: bool = False, **kw) -> pg.PairSpec:
    head = kw.pop("head", (0.045, 0.040) if sides == 0 else (0.040,))
    return pg.PairSpec(
        name,
        sides,
        head,
        kw.pop("head_height", 0.032),
        kw.pop("shaft_radius", 0.010),
        kw.pop("shaft_length", 0.025),
        kw.pop("block_size", BLOCK),
        mesh_file=mesh_file,
        **kw,
    )


@pytest.fixture
def data_dir(tmp_path, monkeypatch):
    """A user data folder (IRAS_DATA) with a fresh cache."""
    monkeypatch.setenv("IRAS_DATA", str(tmp_path))
    monkeypatch.setenv("IRAS_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path


def _write(folder, spec: pg.PairSpec):
    paths = pg.write_pair(folder, spec)
    for key in ("block", "peg"):
        check_model(paths[key])  # the file, and that the mate names the block's hole
    return load_part(paths["block"]), load_part(paths["peg"]), paths


def _about_z(S) -> bool:
    return bool(np.allclose(S @ [0.0, 0.0, 1.0], [0.0, 0.0, 1.0], atol=1e-9))


def _contains(syms, R) -> bool:
    return any(np.allclose(S, R, atol=1e-9) for S in syms)


def _fiducials_follow_the_symmetry(part) -> None:
    """Each symmetry (about the centre of mass) maps the mark of a face onto the mark of the
    other face it maps that face to, and moves the mark of a face it maps onto itself (one mark
    fixes the yaw)."""
    c = part.center_mass
    marks = {f.face: f.vertices for f in part.fiducials}
    planes = [f for f in part.faces.values() if f.kind == "plane"]
    for S in part_symmetries(part):
        for face, v in marks.items():
            f = part.faces[face]
            n, p = S @ f.normal, S @ (f.point - c) + c
            (image,) = [
                g.id
                for g in planes
                if g.normal @ n > 1 - 1e-9 and abs(g.normal @ p - g.offset) < 1e-7
            ]
            assert image in marks, (part.name, face, image)
            moved = (v - c) @ S.T + c
            same = np.allclose(moved, marks[image], atol=1e-9)
            if image == face and not np.allclose(S, np.eye(3)):
                assert not same, (part.name, face)  # a face's own turn moves its mark
            else:
                assert same, (part.name, face, image)


def _up_faces_have_marks(part, odd_sides: bool = False) -> None:
    """In every pose class resting on a named face, a face looks up and carries a mark (but
    an odd-gon head on a side, which has an edge on top). (A class on a convex-hull facet of
    no named face, ``hull<k>``, has none; the parts here have no such class.)"""
    marked = {f.face for f in part.fiducials}
    for cls in stable_pose_classes(part):
        assert not cls.face.startswith("hull"), cls.name
        up = [
            fid
            for fid, f in part.faces.items()
            if f.kind == "plane" and np.dot(f.normal, cls.normal) < -1 + 1e-9
        ]
        if odd_sides and cls.face.startswith("side"):
            assert not up
            continue
        assert up and set(up) & marked, (cls.name, up)


# -- the parts -----------------------------------------------------------------------------


@pytest.mark.parametrize("mesh_file", [False, True])
def test_box_pair_loads_and_is_the_shipped_design(tmp_path, mesh_file):
    spec = pg.PairSpec(
        "bx", 0, (0.045, 0.040), 0.030, 0.012, 0.025, (0.090, 0.045, 0.040), mesh_file
    )
    block, peg, paths = _write(tmp_path, spec)
    shipped_block, shipped_peg = load_part("block"), load_part("peg")
    for mine, theirs in ((block, shipped_block), (peg, shipped_peg)):
        assert mine.mass == pytest.approx(theirs.mass, rel=1e-6)
        assert sorted(mine.faces) == sorted(theirs.faces)
        assert [c.probability for c in stable_pose_classes(mine)] == pytest.approx(
            [c.probability for c in stable_pose_classes(theirs)], abs=1e-4
        )
        assert len(part_symmetries(mine)) == 2
        assert len(mine.fiducials) == 6
        _fiducials_follow_the_symmetry(mine)
        _up_faces_have_marks(mine)
    assert (peg.mesh_file is not None) == mesh_file
    if mesh_file:
        assert paths["peg"].with_suffix(".stl").is_file()
        assert json.loads(paths["peg"].read_text())["shape"]["scale"] == 0.001


def test_square_block_and_head_turn_by_quarter_turns(tmp_path):
    spec = _spec("sq", 0, head=(0.036, 0.036), block_size=(0.060, 0.060, 0.050))
    block, peg, _ = _write(tmp_path, spec)
    for part in (block, peg):
        syms = part_symmetries(part)
        assert len(syms) == pg.block_rotations((0.06, 0.06)) == 4
        assert all(_about_z(S) for S in syms)
        assert _contains(syms, rotz(math.pi / 2))
        sides = [c for c in stable_pose_classes(part) if "xneg" in c.faces]
        assert len(sides) == 1 and sides[0].faces == ("xneg", "xpos", "yneg", "ypos")
        _fiducials_follow_the_symmetry(part)
        _up_faces_have_marks(part)


@pytest.mark.parametrize("n", range(3, 9))
def test_ngon_head_symmetry_classes_and_marks(tmp_path, n):
    # the head tall and the shaft long enough that the peg does not rest tipped on its
    # shoulder's edge and its shaft tip (a pose class on no named face)
    spec = _spec(
        f"g{n}",
        n,
        mesh_file=(n % 2 == 0),
        head=(0.040,),
        head_height=0.040,
        shaft_length=0.030,
        block_size=(0.080, 0.050, 0.045),
    )
    _, peg, _ = _write(tmp_path, spec)
    syms = part_symmetries(peg)
    assert len(syms) == pg.peg_rotations(n, (0.04,)) == n  # turns about the axis only
    assert all(_about_z(S) for S in syms)
    for k in range(n):
        assert _contains(syms, rotz(2 * math.pi * k / n))
    classes = {c.face: c for c in stable_pose_classes(peg)}
    assert classes["side0"].faces == tuple(sorted(f"side{k}" for k in range(n)))
    assert classes["bottom"].faces == ("bottom",)
    assert sum(c.probability for c in classes.values()) == pytest.approx(1.0, abs=1e-9)
    # every triangle on one named face (load_part checks it); the faces' triangles add up
    assert sum(len(f.triangles) for f in peg.faces.values()) == len(peg.mesh.faces)
    _fiducials_follow_the_symmetry(peg)
    _up_faces_have_marks(peg, odd_sides=bool(n % 2))
    features = {g.id: g for g in peg.grasp_features.values()}
    if n % 2 == 0:
        assert sorted(features) == sorted([f"pair{k}" for k in range(n // 2)] + ["shaft"])
    else:  # no parallel sides: across the head's height, or the shaft
        assert sorted(features) == ["shaft", "z_pair"]
        assert {f.face for f in peg.fiducials} == {"shoulder", "bottom"}


def test_the_shaft_sections_set_the_group(tmp_path):
    """gcd(n, sections) turns: an octagon on a 28-section shaft is only 4-fold, and its sides
    fall into two pose classes."""
    part = load_part(
        pg.write_part(
            tmp_path, pg.ngon_peg_part("oct28", 8, 0.040, 0.034, 0.010, 0.025, "b", sections=28)
        )
    )
    assert len(part_symmetries(part)) == pg.peg_rotations(8, (0.04,), 28) == 4
    sides = [c for c in stable_pose_classes(part) if c.face.startswith("side")]
    assert sorted(c.faces for c in sides) == [
        ("side0", "side2", "side4", "side6"),
        ("side1", "side3", "side5", "side7"),
    ]


@pytest.mark.parametrize(
    ("head", "shaft", "rotations", "angle"),
    [
        ((0.040, 0.036), (0.020, 0.012), 2, 0.0),
        ((0.040, 0.040), (0.016, 0.016), 4, 0.0),  # square head and shaft: quarter turns
        ((0.042, 0.036), (0.018, 0.012), 2, math.pi / 2),  # the pocket turned with the shaft
    ],
)
def test_rect_pair_loads_with_its_symmetry_and_marks(tmp_path, head, shaft, rotations, angle):
    spec = pg.PairSpec(
        "rp", 0, head, 0.032, 0.0, 0.024, (0.080, 0.050, 0.040), True, angle, rect_shaft=shaft
    )
    block, peg, _ = _write(tmp_path, spec)
    hole = block.mate_features["pocket"]
    assert hole.kind == "rect_hole" and peg.mate_features["shaft"].kind == "rect_peg"
    turned = (shaft[1], shaft[0]) if angle else shaft
    assert hole.size == pytest.approx((turned[0] + 0.002, turned[1] + 0.002))
    assert len(part_symmetries(peg)) == pg.peg_rotations(0, head, rect=shaft) == rotations
    assert len(part_symmetries(block)) == 2  # the 80 x 50 block with its pocket
    for part in (block, peg):
        assert all(_about_z(S) for S in part_symmetries(part))
        _fiducials_follow_the_symmetry(part)
        _up_faces_have_marks(part)


def test_mesh_file_is_the_same_solid(tmp_path):
    data = pg.ngon_peg_part("h6", 6, 0.040, 0.034, 0.010, 0.025, "b")
    inline = load_part(pg.write_part(tmp_path / "a", data))
    moved, stl = pg.with_mesh_file(data)
    assert moved["shape"] == {"kind": "mesh_file", "path": "h6.stl", "scale": 0.001}
    from_file = load_part(pg.write_part(tmp_path / "b", moved, stl))
    assert from_file.mesh.volume == pytest.approx(inline.mesh.volume, rel=1e-6)
    assert np.allclose(from_file.mesh.bounds, inline.mesh.bounds, atol=1e-8)
    assert {k: len(f.triangles) for k, f in from_file.faces.items()} == {
        k: len(f.triangles) for k, f in inline.faces.items()
    }
    with pytest.raises(ValueError, match="needs the mesh"):
        pg.write_part(tmp_path / "c", moved)


def test_bad_numbers_are_refused():
    with pytest.raises(ValueError, match="inside the head"):
        pg.ngon_peg_mesh(6, 0.020, 0.03, 0.010, 0.02)
    with pytest.raises(ValueError, match=r"3 \.\. 64"):
        pg.ngon_peg_mesh(2, 0.040, 0.03, 0.010, 0.02)
    with pytest.raises(ValueError):
        pg.block_part("b", (0.04, 0.04, 0.03), 0.025, 0.02)  # the hole is wider than the top
    with pytest.raises(ValueError, match="no room for a fiducial"):
        pg.block_part("b", (0.03, 0.03, 0.04), 0.0135, 0.02)  # no top left around the hole


def test_clamp_rule_and_goal_text():
    assert pg.fits_clamp((0.090, 0.076, 0.04))
    assert not pg.fits_clamp((0.091, 0.05, 0.04))  # pre-grasp 101 mm > the gripper's 100
    assert not pg.fits_clamp((0.08, 0.077, 0.04))  # 77 + 4 mm > the clamp's 80
    g = pg.mate_goal("p", "b", clamp=True)
    assert "fixture(clamp)" in g and "mate_transform(p_in_b_hole)" in g
    assert "placed_object(b, regrasp_area, b_bottom)" in pg.mate_goal("p", "b", clamp=False)


# -- planning ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "sides", "block_size", "rect"),
    [
        ("plan_box", 0, (0.080, 0.050, 0.040), None),  # the clamp
        ("plan_hex", 6, (0.080, 0.050, 0.040), None),
        ("plan_hex_table", 6, (0.110, 0.060, 0.040), None),  # too long for the clamp: the table
        ("plan_rect", 0, (0.080, 0.050, 0.040), (0.020, 0.012)),
    ],
)
def test_generated_pairs_plan(data_dir, name, sides, block_size, rect):
    from iras.planning import plan_goal

    spec = _spec(name, sides, mesh_file=(sides == 6), block_size=block_size, rect_shaft=rect)
    _write(data_dir, spec)
    goal = json.loads((data_dir / "scenarios" / f"{name}.json").read_text())["goal"]
    assert ("fixture(clamp)" in goal) == pg.fits_clamp(block_size)
    plan, _ = plan_goal(goal, use_cache=False)
    names = [a.name for a in plan.actions]
    assert "assemble" in names
    assert ("fixture" in names) == pg.fits_clamp(block_size)


def test_an_odd_gon_head_has_no_plan(data_dir):
    from iras.planning import PlanningFailed, plan_goal

    spec = _spec("plan_pent", 5)
    _write(data_dir, spec)
    with pytest.raises(PlanningFailed) as err:
        plan_goal(pg.mate_goal(spec.peg, spec.block, clamp=True), use_cache=False)
    assert f"no grasp of {spec.peg} permits the mate {spec.mate}" in err.value.reason
