"""Item 1: the part, fixture and cell files load, and malformed files raise ModelFileError
naming the file and the problem."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import trimesh

from iras.errors import IrasError, UnknownPart
from iras.geometry import load_cell, load_fixture, load_part, load_parts
from iras.geometry.errors import ModelFileError, UnknownFace, UnknownName
from iras.geometry.fixtures import FIXTURE_DIR
from iras.geometry.parts import PART_DIR, check_model


def _part_json(name: str) -> dict:
    return json.loads((PART_DIR / f"{name}.json").read_text())


def _write(tmp_path, data: dict, name: str | None = None):
    path = tmp_path / f"{name or data['name']}.json"
    path.write_text(json.dumps(data))
    return path


# -- the shipped database -------------------------------------------------------------------


def test_shipped_parts_load_and_are_watertight():
    parts = load_parts()
    assert set(parts) >= {"block", "peg"}
    for part in parts.values():
        check_model(part.name)
        assert part.mesh.is_watertight and part.mesh.volume > 0
        # every mesh triangle is on exactly one named face
        claimed = np.concatenate([f.triangles for f in part.faces.values()])
        assert sorted(claimed.tolist()) == list(range(len(part.mesh.faces)))
        # planar faces: every triangle of the face lies in its plane with its normal
        for f in part.plane_faces():
            tris = part.mesh.triangles[f.triangles]
            assert np.abs((tris - f.point) @ f.normal).max() < 1e-9
            assert np.allclose(part.mesh.face_normals[f.triangles] @ f.normal, 1.0)
        # fiducials sit on their faces
        assert len(part.fiducials) >= 3
        for fid in part.fiducials:
            face = part.face(fid.face)
            assert np.abs((fid.vertices - face.point) @ face.normal).max() < 1e-9
            assert part.points_on_face(fid.face, fid.vertices).all()


def test_part_dimensions_fit_the_gripper_and_clamp():
    cell = load_cell()
    block, peg = load_part("block"), load_part("peg")
    clamp = cell.fixture("clamp").model
    for part in (block, peg):
        ext = part.mesh.extents
        # some face pair narrower than the gripper opens
        assert min(ext) < cell.gripper.max_opening
    # the block's y width fits the clamp
    assert block.mesh.extents[1] < clamp.max_opening


def test_mate_features_and_clearance():
    block, peg = load_part("block"), load_part("peg")
    hole, shaft = block.mate_features["hole"], peg.mate_features["shaft"]
    assert hole.kind == "round_hole" and shaft.kind == "round_peg"
    assert 0 < hole.radius - shaft.radius <= 0.002  # clearance R_h - R_p, documented: 1 mm
    assert shaft.length <= hole.length
    # the hole is empty space: points on its axis inside the hole are outside the solid
    pts = hole.point - np.outer(np.linspace(0.001, hole.length - 0.001, 5), hole.axis)
    assert not block.contains(pts).any()
    # the shaft is material
    pts = shaft.point + np.outer(np.linspace(0.001, shaft.length - 0.001, 5), shaft.axis)
    assert peg.contains(pts).all()


def test_face_lookup_accepts_prefixed_ids_and_names_unknown_faces():
    block = load_part("block")
    assert block.face("block_bottom") is block.face("bottom")
    with pytest.raises(UnknownFace, match="no face 'side'"):
        block.face("side")


def test_unknown_part_and_fixture():
    with pytest.raises(UnknownPart):
        load_part("no_such_part")
    with pytest.raises(UnknownName, match="fixture"):
        load_cell().fixture("vice")
    with pytest.raises(UnknownName, match="fixture model"):
        load_fixture("vice")


def test_missing_part_file_and_reload_after_an_edit(tmp_path):
    missing = tmp_path / "block.json"
    with pytest.raises(ModelFileError, match="no such part file") as info:
        load_part(missing)
    assert str(missing) in str(info.value)
    data = _part_json("block")
    path = _write(tmp_path, data, "block")
    first = load_part(path)
    assert load_part(str(path)) is first and load_part("block") is not first  # per file
    data["density_kg_m3"] = 1000.0
    path.write_text(json.dumps(data, indent=1))  # another size: read again
    assert load_part(path).density == 1000.0 and load_part("block").density == 2700.0


def test_copy_of_a_part_file_is_a_new_part(tmp_path):
    data = _part_json("peg")
    data["name"] = "peg_copy"
    data["mates"] = []
    part = load_part(_write(tmp_path, data))
    assert part.name == "peg_copy"
    assert set(part.faces) == set(load_part("peg").faces)


def test_explicit_mesh_part(tmp_path):
    box = trimesh.creation.box(extents=(0.04, 0.03, 0.02))
    box.apply_translation([0, 0, 0.01])
    data = {
        "format": "iras-part/1",
        "name": "cube",
        "shape": {"kind": "mesh", "vertices": box.vertices.tolist(), "faces": box.faces.tolist()},
        "faces": [
            {"id": "bottom", "kind": "plane", "normal": [0, 0, -1], "point": [0, 0, 0]},
            {"id": "top", "kind": "plane", "normal": [0, 0, 1], "point": [0, 0, 0.02]},
            {"id": "xpos", "kind": "plane", "normal": [1, 0, 0], "point": [0.02, 0, 0.01]},
            {"id": "xneg", "kind": "plane", "normal": [-1, 0, 0], "point": [-0.02, 0, 0.01]},
            {"id": "ypos", "kind": "plane", "normal": [0, 1, 0], "point": [0, 0.015, 0.01]},
            {"id": "yneg", "kind": "plane", "normal": [0, -1, 0], "point": [0, -0.015, 0.01]},
        ],
        "fiducials": [],
        "grasp_features": [{"id": "x", "kind": "parallel_faces", "faces": ["xpos", "xneg"]}],
        "mate_features": [],
    }
    part = load_part(_write(tmp_path, data))
    assert part.mesh.volume == pytest.approx(0.04 * 0.03 * 0.02)
    assert part.contains(np.array([[0, 0, 0.01]])).all()
    # the inside test agrees with the exact box, with a margin from the surface
    rng = np.random.default_rng(7)
    pts = rng.uniform([-0.03, -0.02, -0.01], [0.03, 0.02, 0.03], size=(400, 3))
    exact = np.all(np.abs(pts - [0, 0, 0.01]) < [0.02, 0.015, 0.01], axis=1)
    assert np.array_equal(part.contains(pts), exact)
    centre = np.array([[0, 0, 0.01]])
    assert part.contains(centre, tol=0.009).all()  # 10 mm from the nearest face
    assert not part.contains(centre, tol=0.011).any()
    # an open box (one triangle removed) is not watertight
    data["shape"]["faces"] = box.faces[:-1].tolist()
    data["name"] = "open_cube"
    with pytest.raises(ModelFileError, match="not watertight") as info:
        load_part(_write(tmp_path, data))
    assert "open_cube.json" in str(info.value)


def _mutations():
    def dup_face(d):
        d["faces"].append(dict(d["faces"][0]))

    def nan_normal(d):
        d["faces"][0]["normal"] = [0, 0, math.nan]

    def missing_faces(d):
        del d["faces"]

    def wrong_format(d):
        d["format"] = "iras-part/0"

    def missing_face_for_triangles(d):
        d["faces"] = [f for f in d["faces"] if f["id"] != "top"]

    def face_off_mesh(d):
        d["faces"][0]["point"] = [0, 0, -0.01]

    def fiducial_off_face(d):
        d["fiducials"][0]["vertices"][0] = [0.042, 0.0195, 0.05]

    def fiducial_unknown_face(d):
        d["fiducials"][0]["face"] = "lid"

    def grasp_not_opposite(d):
        d["grasp_features"][0]["faces"] = ["xpos", "ypos"]

    def grasp_unknown_face(d):
        d["grasp_features"][0]["faces"] = ["xpos", "nope"]

    def bad_shape_kind(d):
        d["shape"]["kind"] = "sphere"

    def radius_string(d):
        d["shape"]["feature"]["radius"] = "13 mm"

    def hole_too_wide(d):
        d["shape"]["feature"]["radius"] = 0.03

    def mate_radius(d):
        d["mate_features"][0]["radius"] = 0.014

    def dup_grasp(d):
        d["grasp_features"].append(dict(d["grasp_features"][0]))

    def grasp_face_not_a_string(d):
        d["grasp_features"][0]["faces"] = [["xpos"], "xneg"]

    def too_many_sections(d):
        d["shape"]["sections"] = 10**6

    return [
        (dup_face, "named twice"),
        (nan_normal, "NaN"),
        (missing_faces, "missing key 'faces'"),
        (wrong_format, "format"),
        (missing_face_for_triangles, "lie on no named face"),
        (face_off_mesh, "matches no triangle"),
        (fiducial_off_face, "off the plane"),
        (fiducial_unknown_face, "not a planar face"),
        (grasp_not_opposite, "not opposite"),
        (grasp_unknown_face, "must be planar faces"),
        (bad_shape_kind, "shape.kind"),
        (radius_string, "must be a number"),
        (hole_too_wide, "shape"),
        (mate_radius, "differs from face"),
        (dup_grasp, "named twice"),
        (grasp_face_not_a_string, "two faces (strings)"),
        (too_many_sections, "sections must be <="),
    ]


@pytest.mark.parametrize(
    ("mutate", "message"), _mutations(), ids=lambda x: getattr(x, "__name__", x)
)
def test_malformed_part_file(tmp_path, mutate, message):
    data = copy.deepcopy(_part_json("block"))
    mutate(data)
    path = _write(tmp_path, data, "block")
    with pytest.raises(ModelFileError) as info:
        load_part(path)
    assert message in info.value.problem
    assert info.value.path == str(path.resolve())
    assert str(path.name) in str(info.value)


@pytest.mark.parametrize("faces", [[[0, 1, 1e308]], [["a", "b", "c"]], [[0, 1]]])
def test_malformed_explicit_mesh(tmp_path, faces):
    data = copy.deepcopy(_part_json("block2"))
    assert data["shape"]["kind"] == "mesh"
    data["shape"]["faces"] = faces
    with pytest.raises(ModelFileError, match="shape") as info:
        load_part(_write(tmp_path, data, "block2"))
    assert "block2.json" in str(info.value)


def test_invalid_json_names_line(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"format": "iras-part/1",\n "name": }')
    with pytest.raises(ModelFileError, match="line 2"):
        load_part(path)


def test_name_must_match_file(tmp_path):
    data = _part_json("block")
    with pytest.raises(ModelFileError, match="differs from the file name"):
        load_part(_write(tmp_path, data, "other"))


def test_malformed_fixture_file(tmp_path):
    base = json.loads((FIXTURE_DIR / "clamp.json").read_text())
    d = copy.deepcopy(base)
    d["faces"].append(dict(d["faces"][0]))
    (tmp_path / "c1.json").write_text(json.dumps(d))
    with pytest.raises(ModelFileError, match="named twice"):
        load_fixture(tmp_path / "c1.json")
    d = copy.deepcopy(base)
    d["faces"][0]["point"] = [0.0, 0.0, 0.5]
    (tmp_path / "c2.json").write_text(json.dumps(d))
    with pytest.raises(ModelFileError, match="does not lie on"):
        load_fixture(tmp_path / "c2.json")
    d = copy.deepcopy(base)
    d["max_opening"] = -1
    (tmp_path / "c3.json").write_text(json.dumps(d))
    with pytest.raises(ModelFileError, match="positive"):
        load_fixture(tmp_path / "c3.json")


def test_cell_file(tmp_path):
    cell = load_cell()
    clamp = cell.fixture("clamp")
    assert clamp.model.max_opening == pytest.approx(0.08)
    assert cell.area("regrasp_area").contains(cell.area("regrasp_area").center)
    for a in cell.areas.values():
        cx, _, _ = a.center
        assert cell.table.x_min <= cx <= cell.table.x_max
    data = json.loads(cell.path.read_text())
    data["robot"]["T_world_base"]["xyz"] = [0, 0]
    (tmp_path / "cell.json").write_text(json.dumps(data))
    with pytest.raises(ModelFileError, match="list of 3 numbers"):
        load_cell(tmp_path / "cell.json")
    assert issubclass(ModelFileError, IrasError)
