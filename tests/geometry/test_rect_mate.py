"""The second mate kind: a prismatic (rectangular) peg into a rectangular hole.

A rect peg and block are written as part files (shape ``box_with_box_feature``) into a user
data folder (``IRAS_DATA``); each test names its parts afresh, since geometry caches grasp
sets by part and mate name.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh

from iras.cli import main
from iras.geometry import grasps, load_part
from iras.geometry.collision import part_collider
from iras.geometry.errors import ModelFileError
from iras.geometry.grasp_sets import (
    mate_grasp_alternatives,
    mate_grasps,
    mate_ok_grasps,
    mate_pose_for_grasp,
    mate_poses_for_grasp,
)
from iras.geometry.grasps import grasp_is_free
from iras.geometry.mates import (
    mate_alternatives,
    mated_pose,
    rect_angular_clearance,
    symmetry_angles,
)
from iras.geometry.meshgen import box_with_box_feature
from iras.geometry.parts import PART_DIR, check_model
from iras.geometry.transforms import is_rotation, rotation_angle, transform_points

PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]

#: the peg's head and shaft (m): a 40 x 36 x 30 mm head, a 20 x 12 mm shaft 25 mm long
HEAD, SHAFT, LENGTH = (0.040, 0.036, 0.030), (0.020, 0.012), 0.025
#: the block and its pocket: 90 x 45 x 40 mm, a 22 x 14 mm pocket 30 mm deep (1 mm a side)
BODY, POCKET, DEPTH = (0.090, 0.045, 0.040), (0.022, 0.014), 0.030


def rect_peg_data(
    name: str,
    block: str,
    head=HEAD,
    shaft=SHAFT,
    length=LENGTH,
    angle: float = 0.0,
    other_feature: str = "pocket",
) -> dict:
    """A peg: a box head (origin at the centre of its bottom face) with a rectangular
    shaft along +z (its ``wx`` side along x), mated into ``block``'s pocket."""
    hx, hy, hz = head
    wx, wy = shaft
    walls = [
        ("shaft_xpos", [1, 0, 0], [wx / 2, 0, hz + length / 2]),
        ("shaft_xneg", [-1, 0, 0], [-wx / 2, 0, hz + length / 2]),
        ("shaft_ypos", [0, 1, 0], [0, wy / 2, hz + length / 2]),
        ("shaft_yneg", [0, -1, 0], [0, -wy / 2, hz + length / 2]),
    ]
    return {
        "format": "iras-part/1",
        "name": name,
        "description": f"A rect peg: a box head and a {wx * 1000:g} x {wy * 1000:g} mm shaft.",
        "shape": {
            "kind": "box_with_box_feature",
            "size": list(head),
            "feature": {"size": list(shaft), "height": length},
        },
        "faces": [
            {"id": "bottom", "kind": "plane", "normal": [0, 0, -1], "point": [0, 0, 0]},
            {"id": "shoulder", "kind": "plane", "normal": [0, 0, 1], "point": [0, 0, hz]},
            {"id": "xpos", "kind": "plane", "normal": [1, 0, 0], "point": [hx / 2, 0, hz / 2]},
            {"id": "xneg", "kind": "plane", "normal": [-1, 0, 0], "point": [-hx / 2, 0, hz / 2]},
            {"id": "ypos", "kind": "plane", "normal": [0, 1, 0], "point": [0, hy / 2, hz / 2]},
            {"id": "yneg", "kind": "plane", "normal": [0, -1, 0], "point": [0, -hy / 2, hz / 2]},
            *({"id": i, "kind": "plane", "normal": n, "point": p} for i, n, p in walls),
            {
                "id": "shaft_tip",
                "kind": "plane",
                "normal": [0, 0, 1],
                "point": [0, 0, hz + length],
            },
        ],
        "fiducials": [],
        "grasp_features": [
            {"id": "x_pair", "kind": "parallel_faces", "faces": ["xpos", "xneg"]},
            {"id": "y_pair", "kind": "parallel_faces", "faces": ["ypos", "yneg"]},
        ],
        "mate_features": [
            {
                "id": "shaft",
                "kind": "rect_peg",
                "faces": [w[0] for w in walls],
                "base_point": [0, 0, hz],
                "axis": [0, 0, 1],
                "x_axis": [1, 0, 0],
                "size": list(shaft),
                "length": length,
            }
        ],
        "mates": [
            {
                "id": f"{name}_in_{block}",
                "feature": "shaft",
                "other_part": block,
                "other_feature": other_feature,
                "angle": angle,
                "description": "The shaft in the pocket, shoulder on the block's top.",
            }
        ],
    }


def rect_block_data(name: str, body=BODY, pocket=POCKET, depth=DEPTH, center=(0.0, 0.0)) -> dict:
    """A block (origin at the centre of its bottom face) with a rectangular pocket in its
    top face, centred at ``center``, its ``Wx`` side along x."""
    bx, by, bz = body
    px, py = pocket
    cx, cy = center
    zw = bz - depth / 2
    walls = [  # a pocket's walls face the void: their outward normals point at its axis
        ("pocket_xpos", [-1, 0, 0], [cx + px / 2, cy, zw]),
        ("pocket_xneg", [1, 0, 0], [cx - px / 2, cy, zw]),
        ("pocket_ypos", [0, -1, 0], [cx, cy + py / 2, zw]),
        ("pocket_yneg", [0, 1, 0], [cx, cy - py / 2, zw]),
    ]
    return {
        "format": "iras-part/1",
        "name": name,
        "description": f"A block with a {px * 1000:g} x {py * 1000:g} mm pocket in its top.",
        "shape": {
            "kind": "box_with_box_feature",
            "size": list(body),
            "feature": {"size": list(pocket), "height": -depth, "center": list(center)},
        },
        "faces": [
            {"id": "bottom", "kind": "plane", "normal": [0, 0, -1], "point": [0, 0, 0]},
            {"id": "top", "kind": "plane", "normal": [0, 0, 1], "point": [0, 0, bz]},
            {"id": "xpos", "kind": "plane", "normal": [1, 0, 0], "point": [bx / 2, 0, bz / 2]},
            {"id": "xneg", "kind": "plane", "normal": [-1, 0, 0], "point": [-bx / 2, 0, bz / 2]},
            {"id": "ypos", "kind": "plane", "normal": [0, 1, 0], "point": [0, by / 2, bz / 2]},
            {"id": "yneg", "kind": "plane", "normal": [0, -1, 0], "point": [0, -by / 2, bz / 2]},
            *({"id": i, "kind": "plane", "normal": n, "point": p} for i, n, p in walls),
            {
                "id": "pocket_floor",
                "kind": "plane",
                "normal": [0, 0, 1],
                "point": [cx, cy, bz - depth],
            },
        ],
        "fiducials": [],
        "grasp_features": [
            {"id": "x_pair", "kind": "parallel_faces", "faces": ["xpos", "xneg"]},
            {"id": "y_pair", "kind": "parallel_faces", "faces": ["ypos", "yneg"]},
            {"id": "z_pair", "kind": "parallel_faces", "faces": ["top", "bottom"]},
        ],
        "mate_features": [
            {
                "id": "pocket",
                "kind": "rect_hole",
                "faces": [w[0] for w in walls],
                "entry_point": [cx, cy, bz],
                "axis": [0, 0, 1],
                "x_axis": [1, 0, 0],
                "size": list(pocket),
                "depth": depth,
            }
        ],
        "mates": [],
    }


def write_part(folder, data) -> str:
    """Write ``data`` as ``<folder>/parts/<name>.json``; returns the path."""
    d = folder / "parts"
    d.mkdir(exist_ok=True)
    path = d / f"{data['name']}.json"
    path.write_text(json.dumps(data))
    return str(path)


def write_pair(folder, peg: str, block: str, **peg_kw) -> str:
    """A rect peg ``peg`` and block ``block`` in the data folder; returns the mate id."""
    block_kw = {k: peg_kw.pop(k) for k in ("pocket", "center", "depth") if k in peg_kw}
    write_part(folder, rect_block_data(block, **block_kw))
    write_part(folder, rect_peg_data(peg, block, **peg_kw))
    return f"{peg}_in_{block}"


@pytest.fixture
def data(tmp_path, monkeypatch):
    """A user data folder (IRAS_DATA) the test writes its parts into."""
    monkeypatch.setenv("IRAS_DATA", str(tmp_path))
    return tmp_path


# -- the mesh -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("height", "center"), [(0.025, (0.0, 0.0)), (-0.03, (0.02, -0.005)), (0.0, (0.0, 0.0))]
)
def test_box_with_box_feature_is_a_closed_solid(height, center):
    v, f = box_with_box_feature((0.09, 0.045, 0.04), (0.022, 0.014), height, center)
    m = trimesh.Trimesh(v, f, process=True, validate=False)
    assert m.is_watertight and m.is_winding_consistent
    expected = 0.09 * 0.045 * 0.04 + 0.022 * 0.014 * height
    assert m.volume == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (((0.09, 0.045, 0.04), (0.0, 0.014), 0.01), "feature size must be positive"),
        (((0.09, 0.045, 0.04), (0.05, 0.014), 0.01, (0.03, 0.0)), "must lie inside"),
        (((0.09, 0.045, 0.04), (0.02, 0.014), -0.04), "pocket depth"),
        (((0.09, -0.045, 0.04), (0.02, 0.014), 0.01), "box size must be positive"),
    ],
)
def test_box_with_box_feature_refuses_bad_sizes(args, message):
    with pytest.raises(ValueError, match=message):
        box_with_box_feature(*args)


# -- the part file --------------------------------------------------------------------------
def test_rect_features_are_read(data):
    write_pair(data, "rp_read", "rb_read")
    peg, block = load_part("rp_read"), load_part("rb_read")
    shaft, pocket = peg.mate_features["shaft"], block.mate_features["pocket"]
    assert shaft.kind == "rect_peg" and pocket.kind == "rect_hole"
    assert shaft.is_rect and pocket.is_rect
    assert shaft.size == SHAFT and pocket.size == POCKET
    assert shaft.faces == ("shaft_xpos", "shaft_xneg", "shaft_ypos", "shaft_yneg")
    assert shaft.face == "shaft_xpos"
    np.testing.assert_allclose(shaft.x_axis, [1, 0, 0])
    np.testing.assert_allclose(pocket.y_axis, [0, 1, 0])
    assert shaft.radius == pytest.approx(math.hypot(*SHAFT) / 2)
    assert (shaft.length, pocket.length) == (LENGTH, DEPTH)
    # the shipped round features keep their (single) face
    hole = load_part("block").mate_features["hole"]
    assert hole.faces == ("hole_wall",) and hole.size is None and not hole.is_rect
    check_model(str(data / "parts" / "rp_read.json"))


def _edit_feature(data_dict, **changes):
    f = data_dict["mate_features"][0]
    for k, v in changes.items():
        if v is None:
            f.pop(k, None)
        else:
            f[k] = v
    return data_dict


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"size": [0.020, 0.0]}, "mate_features[0].size must be two positive lengths"),
        ({"size": [-0.02, 0.012]}, "mate_features[0].size must be two positive lengths"),
        ({"size": [0.02]}, "mate_features[0].size must be a list of 2 numbers"),
        ({"size": [float("nan"), 0.012]}, "mate_features[0].size contains NaN"),
        ({"x_axis": [1, 0, 0.2]}, "mate_features[0].x_axis [0.980581, 0.0, 0.196116] is not "),
        ({"x_axis": [0, 0, 0]}, "mate_features[0].x_axis is the zero vector"),
        ({"x_axis": None}, "missing key 'mate_features[0].x_axis'"),
        ({"axis": [float("inf"), 0, 1]}, "mate_features[0].axis contains NaN or infinity"),
        ({"length": -0.025}, "mate_features[0].length must be positive"),
        ({"size": [0.018, 0.012]}, "wall face 'shaft_xpos' lies 10.000 mm from the axis"),
        ({"faces": ["shaft_xpos", "bottom"]}, "wall face 'bottom' is not parallel to the axis"),
        ({"faces": ["shaft_side"]}, "'shaft_side' is not a planar face of the part"),
        ({"faces": []}, "must name one to four wall faces"),
        ({"face": "shaft_xpos"}, "needs its wall faces: 'faces' (a list of face ids) or one"),
        ({"kind": "rect_pin"}, "kind 'rect_pin' is not one of 'round_hole', 'round_peg'"),
    ],
)
def test_bad_rect_features_name_the_file_and_key(data, changes, message):
    path = write_part(data, _edit_feature(rect_peg_data("rp_bad", "rb_bad"), **changes))
    with pytest.raises(ModelFileError, match=r"rp_bad\.json") as err:
        load_part(path)
    assert message in str(err.value)


def test_a_hole_wall_must_face_the_axis(data):
    d = rect_block_data("rb_wall")
    wall = next(f for f in d["faces"] if f["id"] == "pocket_xpos")
    d["mate_features"][0]["faces"] = ["xpos"]  # the block's outer side: 45 mm out, facing away
    path = write_part(data, d)
    with pytest.raises(ModelFileError, match=r"wall face 'xpos' lies 45\.000 mm from the axis"):
        load_part(path)
    assert wall["normal"] == [-1, 0, 0]


def test_a_slot_is_a_hole_with_an_open_side(data):
    """A slot open at one side: a rect_hole naming only its walls that exist."""
    d = rect_block_data("rb_slot")
    d["mate_features"][0]["faces"] = ["pocket_xpos", "pocket_ypos", "pocket_yneg"]
    load_part(write_part(data, d))


@pytest.mark.parametrize(
    ("peg_kind", "hole_kind"), [("rect_peg", "round_hole"), ("round_peg", "rect_hole")]
)
def test_a_mate_pairs_round_with_round_and_rect_with_rect(data, capsys, peg_kind, hole_kind):
    if peg_kind == "rect_peg":  # a rect peg into the shipped block's round hole
        d = rect_peg_data("rp_mix", "block", other_feature="hole")
        mate_id = "rp_mix_in_block"
    else:  # the shipped peg into a rect block's pocket
        write_part(data, rect_block_data("rb_mix"))
        d = json.loads((PART_DIR / "peg.json").read_text())
        d["name"] = "rp_mix"
        d["mates"][0].update(id="rp_mix_in_rb_mix", other_part="rb_mix", other_feature="pocket")
        mate_id = "rp_mix_in_rb_mix"
    path = write_part(data, d)
    load_part(path)  # the file alone is fine: the partner is read by check_model
    with pytest.raises(ModelFileError) as err:
        check_model(path)
    msg = str(err.value)
    assert "rp_mix.json" in msg
    assert f"the {peg_kind} feature 'shaft'" in msg and f"the {hole_kind} feature" in msg
    with pytest.raises(ModelFileError, match=f"{peg_kind}.*{hole_kind}"):
        mated_pose(mate_id)
    assert main(["cell", "--check", path, "--json"]) == 2
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert f"cannot mate with the {hole_kind}" in out["error"]


def test_a_box_with_box_feature_shape_is_checked(data):
    d = rect_block_data("rb_shape")
    d["shape"]["feature"]["size"] = [0.1, 0.014]
    with pytest.raises(ModelFileError, match=r"rb_shape\.json: shape: feature .* must lie inside"):
        load_part(write_part(data, d))
    d["shape"]["feature"]["size"] = [0.0, 0.014]
    with pytest.raises(ModelFileError, match=r"shape\.feature\.size must be positive"):
        load_part(write_part(data, d))


# -- mate resolution --------------------------------------------------------------------------
def test_rect_mate_puts_the_shaft_in_the_pocket(data):
    mate_id = write_pair(data, "rp_res", "rb_res")
    m = mated_pose(mate_id)
    peg, block = load_part("rp_res"), load_part("rb_res")
    shaft, pocket = peg.mate_features["shaft"], block.mate_features["pocket"]
    T = m.T_other_part
    assert is_rotation(T[:3, :3], 1e-12)
    assert m.kind == "rect" and m.angle == 0.0
    np.testing.assert_allclose(T[:3, :3] @ shaft.axis, -pocket.axis, atol=1e-12)
    np.testing.assert_allclose(T[:3, :3] @ shaft.x_axis, pocket.x_axis, atol=1e-12)
    np.testing.assert_allclose(transform_points(T, shaft.point), pocket.point, atol=1e-12)
    np.testing.assert_allclose(m.insertion, [0, 0, -1])
    assert m.clearances == pytest.approx((0.001, 0.001), abs=1e-12)
    assert m.clearance == pytest.approx(0.001, abs=1e-12)
    # the turned section's corners touch the walls at the angular clearance
    ac = m.angular_clearance
    assert 0 < ac < math.pi / 4
    c, s = math.cos(ac), math.sin(ac)
    ex, ey = c * SHAFT[0] + s * SHAFT[1], s * SHAFT[0] + c * SHAFT[1]
    assert min(POCKET[0] - ex, POCKET[1] - ey) == pytest.approx(0.0, abs=1e-12)
    # no part of the peg is inside the block
    inside = block.contains(transform_points(T, peg.mesh.vertices), tol=1e-6)
    assert not inside.any()


def test_rect_mate_at_a_quarter_turn(data):
    # 20 x 12 mm into 22 x 22 mm: fits a quarter turn round, clearance (22 - 20) / 2
    mate_id = write_pair(data, "rp_quarter", "rb_quarter", angle=math.pi / 2, pocket=(0.022, 0.022))
    m = mated_pose(mate_id)
    np.testing.assert_allclose(m.T_other_part[:3, :3] @ [1, 0, 0], [0, -1, 0], atol=1e-12)
    assert m.clearances == pytest.approx((0.005, 0.001), abs=1e-12)
    assert m.clearance == pytest.approx(0.001, abs=1e-12)


def test_a_peg_that_does_not_fit_is_refused_with_the_numbers(data):
    mate_id = write_pair(data, "rp_wide", "rb_wide", angle=math.pi / 2)
    with pytest.raises(ModelFileError) as err:
        mated_pose(mate_id)
    msg = str(err.value)
    assert "rp_wide.json" in msg
    assert "the peg section [20.00, 12.00] mm turned 90.0 deg spans [12.00, 20.00] mm" in msg
    assert "does not fit the hole [22.00, 14.00] mm (clearances [5.00, -3.00] mm)" in msg
    mate_id = write_pair(data, "rp_long", "rb_long", length=0.035)
    with pytest.raises(ModelFileError, match=r"shaft length 0\.035 m exceeds hole depth 0\.03 m"):
        mated_pose(mate_id)


# -- symmetry ---------------------------------------------------------------------------------
def test_a_rectangular_section_has_two_equivalent_angles(data):
    mate_id = write_pair(data, "rp_sym2", "rb_sym2", angle=0.3, pocket=(0.030, 0.030))
    m = mated_pose(mate_id)
    assert m.symmetry_angles == pytest.approx((0.3, 0.3 - math.pi))
    alts = mate_alternatives(mate_id)
    assert [a.angle for a in alts] == list(m.symmetry_angles)
    np.testing.assert_array_equal(alts[0].T_other_part, m.T_other_part)
    # the alternative is the peg turned half a turn about the common axis: same place
    R = alts[0].T_other_part[:3, :3].T @ alts[1].T_other_part[:3, :3]
    assert rotation_angle(R) == pytest.approx(math.pi)
    np.testing.assert_allclose(alts[1].T_other_part[:3, 3], m.T_other_part[:3, 3], atol=1e-12)
    assert all(a.clearance == pytest.approx(m.clearance, abs=1e-12) for a in alts)


def test_a_square_section_has_four(data):
    mate_id = write_pair(data, "rp_sym4", "rb_sym4", shaft=(0.014, 0.014), pocket=(0.016, 0.016))
    alts = mate_alternatives(mate_id)
    assert [a.angle for a in alts] == pytest.approx([0, math.pi / 2, math.pi, -math.pi / 2])
    assert all(a.clearances == pytest.approx((0.001, 0.001), abs=1e-12) for a in alts)
    shaft = load_part("rp_sym4").mate_features["shaft"]
    assert len(symmetry_angles(shaft, 0.0)) == 4
    # nearly square is still a rectangle
    mate_id = write_pair(
        data, "rp_sym4b", "rb_sym4b", shaft=(0.014, 0.01399), pocket=(0.016, 0.016)
    )
    assert len(mate_alternatives(mate_id)) == 2


def test_the_round_mate_keeps_its_declared_angle():
    m = mated_pose("peg_in_block_hole")
    assert m.kind == "round" and m.symmetry_angles == (0.0,) and m.clearances is None
    (alt,) = mate_alternatives("peg_in_block_hole")
    np.testing.assert_array_equal(alt.T_other_part, m.T_other_part)
    (alt,) = mate_alternatives("peg6_in_block6_hole_1")
    assert alt.angle == pytest.approx(math.pi)


def test_angular_clearance_closed_form():
    # a 20 x 12 mm section in a 22 x 14 mm hole: the y side limits it
    ac = rect_angular_clearance((0.02, 0.012), (0.022, 0.014), 0.0)
    r = math.hypot(0.02, 0.012)
    assert ac == pytest.approx(math.atan2(0.02, 0.012) - math.acos(0.014 / r))
    assert rect_angular_clearance((0.02, 0.012), (0.022, 0.014), math.pi / 2) == 0.0
    assert rect_angular_clearance((0.01, 0.01), (0.03, 0.03), 0.0) == pytest.approx(math.pi / 4)


# -- grasps -----------------------------------------------------------------------------------
def test_mate_grasps_with_alternatives_contain_those_without(data):
    # a long head over a pocket near the block's +x end: it overhangs that end, so the two
    # equivalent mates (the head turned half a turn) leave different grasps free
    mate_id = write_pair(data, "rp_gr", "rb_gr", head=(0.070, 0.036, 0.030), center=(0.031, 0.0))
    without = {g.id for g in mate_grasps("rp_gr", mate_id, alternatives=False)}
    with_alt = {g.id for g in mate_grasps("rp_gr", mate_id)}
    assert without and without < with_alt
    per = mate_grasp_alternatives("rp_gr", mate_id)
    assert set(per) == with_alt
    assert {g for g, ks in per.items() if 0 in ks} == without
    alts = mate_alternatives(mate_id)
    other = part_collider(load_part("rb_gr"))
    peg = load_part("rp_gr")
    by_id = {g.id: g for g in grasps(peg)}
    only_second = [g for g, ks in per.items() if ks == (1,)]
    assert only_second
    for gid in only_second:
        m = mate_pose_for_grasp(mate_id, gid)
        assert m.angle == alts[1].angle
        assert grasp_is_free(by_id[gid], m.T_other_part, table=False, parts=[(other, np.eye(4))])
        assert not grasp_is_free(
            by_id[gid], alts[0].T_other_part, table=False, parts=[(other, np.eye(4))]
        )
    both = [g for g, ks in per.items() if ks == (0, 1)]
    assert both and [m.angle for m in mate_poses_for_grasp(mate_id, both[0])] == [
        a.angle for a in alts
    ]
    # with the block in the clamp, a subset of those
    clamp = {g.id for g in mate_grasps("rp_gr", mate_id, "clamp", PAIRS)}
    clamp_without = {g.id for g in mate_grasps("rp_gr", mate_id, "clamp", PAIRS, False)}
    assert clamp_without < clamp <= with_alt
    # mate_ok_grasps of each alternative is the per-alternative set
    assert {g.id for g in mate_ok_grasps(peg, alts[1])} == {g for g, ks in per.items() if 1 in ks}


def test_round_mate_grasps_are_unchanged():
    ids = [g.id for g in mate_grasps("peg", "peg_in_block_hole")]
    assert ids == [g.id for g in mate_grasps("peg", "peg_in_block_hole", alternatives=False)]
    assert set(mate_grasp_alternatives("peg", "peg_in_block_hole").values()) == {(0,)}
    g = ids[0]
    assert mate_pose_for_grasp("peg_in_block_hole", g).angle == 0.0


# -- iras cell -----------------------------------------------------------------------------
def test_cell_check_reports_the_rect_mate(data, capsys):
    mate_id = write_pair(data, "rp_cli", "rb_cli")
    path = str(data / "parts" / "rp_cli.json")
    assert main(["cell", "--check", path, "--json"]) == 0
    d = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    (m,) = d["part"]["mates"]
    assert m["id"] == mate_id and m["kind"] == "rect" and m["grasps"] > 0
    assert m["peg_size_m"] == list(SHAFT) and m["hole_size_m"] == list(POCKET)
    assert m["clearance_m"] == pytest.approx(0.001)
    assert len(m["symmetry_angles_rad"]) == 2
    assert main(["cell", "--check", path]) == 0
    out = capsys.readouterr().out
    assert f"mate {mate_id} (rect, 20.0 x 12.0 mm into 22.0 x 14.0 mm, clearance 1.0 mm" in out
    assert main(["cell", "--json"]) == 0
    d = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    mates = {m["id"]: m for m in d["mates"]}
    assert mates[mate_id]["kind"] == "rect"
    assert mates[mate_id]["clearances_m"] == pytest.approx([0.001, 0.001])
    round_mate = mates["peg_in_block_hole"]
    assert round_mate["kind"] == "round"
    assert {"peg_radius_m", "hole_radius_m", "clearance_m", "mate_vector"} <= set(round_mate)
    assert main(["cell"]) == 0
    out = capsys.readouterr().out
    assert f"mate {mate_id} (rect): rp_cli (20.0 x 12.0 mm) into rb_cli (22.0 x 14.0 mm)" in out
    assert "mate peg_in_block_hole: peg (R_p = 12.0 mm) into block (R_h = 13.0 mm)" in out


def test_cell_check_of_a_copy_outside_the_database(tmp_path, data, capsys):
    write_pair(data, "rp_copy", "rb_copy")
    copy = tmp_path / "elsewhere"
    copy.mkdir()
    d = rect_peg_data("rp_copy2", "rb_copy")
    (copy / "rp_copy2.json").write_text(json.dumps(d))
    assert main(["cell", "--check", str(copy / "rp_copy2.json"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    (m,) = out["part"]["mates"]
    assert m["kind"] == "rect" and m["grasps"] > 0


# -- the task planner ---------------------------------------------------------------------------
def _rect_goal(peg: str, block: str) -> str:
    return (
        f"[assembled({peg}_on_{block}, gripper_held_object({peg}), fixtured_object({block}), "
        "mate_faces([shaft_xpos-pocket_xpos, shoulder-top]), "
        f"mate_transform({peg}_in_{block}), mate_vector([0, 0, -1]), fixture(clamp), "
        "contact_face_pairs([bottom-base, yneg-fixed_jaw]))]"
    )


def test_planner_assembles_the_rect_pair(data):
    from iras.planning import plan_goal

    write_pair(data, "rp_plan", "rb_plan")
    plan, _ = plan_goal(_rect_goal("rp_plan", "rb_plan"), use_cache=False)
    names = [a.name for a in plan.actions]
    assert "assemble" in names and "fixture" in names
