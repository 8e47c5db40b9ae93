"""Issue 11, item 6: a part file may name an STL, OBJ or PLY mesh file (relative to the part
file) instead of inlining its mesh: ``"shape": {"kind": "mesh_file", "path": ..., "scale": ...}``.

The mesh files are written here with trimesh into ``tmp_path``: the block (a box with a blind
hole) in millimetres with ``scale`` 0.001, or in metres. A part loaded from them has the stable
pose classes, grasps and pickup grasps of the same mesh inlined; a bad mesh file raises
``ModelFileError`` naming the part file, the mesh file and the problem; an edited mesh file is
a changed part (read again, other content bytes).
"""

from __future__ import annotations

import copy
import json
import os

import numpy as np
import pytest
import trimesh

from iras.geometry import grasps, load_part, pickup_grasps, stable_pose_classes
from iras.geometry.errors import ModelFileError
from iras.geometry.parts import PART_DIR, part_content, part_source_files

#: (suffix, scale): the file's units times scale are metres.
FORMATS = [("stl", 0.001), ("obj", 0.001), ("ply", 1.0), ("STL", 1.0)]


def _block_json() -> dict:
    return json.loads((PART_DIR / "block.json").read_text())


def _write_part(tmp_path, name: str, shape: dict) -> os.PathLike:
    data = _block_json()
    data["name"], data["shape"] = name, shape
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(data))
    return path


def _write_mesh(path, mesh: trimesh.Trimesh, scale: float = 1.0) -> None:
    m = trimesh.Trimesh(np.asarray(mesh.vertices) / scale, np.asarray(mesh.faces), process=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    m.export(path, file_type=path.suffix[1:].lower())


@pytest.fixture(scope="module")
def block_mesh() -> trimesh.Trimesh:
    return load_part("block").mesh


@pytest.fixture(scope="module")
def inline(block_mesh, tmp_path_factory):
    """The block's mesh inlined (``"kind": "mesh"``)."""
    shape = {
        "kind": "mesh",
        "vertices": block_mesh.vertices.tolist(),
        "faces": block_mesh.faces.tolist(),
    }
    return load_part(_write_part(tmp_path_factory.mktemp("inline"), "blk", shape))


def _bare(name: str, part) -> str:
    return name.removeprefix(part.name + "_")


@pytest.mark.parametrize(("suffix", "scale"), FORMATS)
def test_a_mesh_file_part_equals_the_inlined_mesh(tmp_path, block_mesh, inline, suffix, scale):
    # the mesh file lies in a subfolder, named relative to the part file
    _write_mesh(tmp_path / "meshes" / f"blk.{suffix}", block_mesh, scale)
    shape = {"kind": "mesh_file", "path": f"meshes/blk.{suffix}"}
    if scale != 1.0:
        shape["scale"] = scale
    part = load_part(_write_part(tmp_path, f"blk_{suffix}", shape))
    assert part.mesh_file == (tmp_path / "meshes" / f"blk.{suffix}").resolve()
    assert part.source_files == (part.path, part.mesh_file)
    assert part.shape is None  # an explicit mesh: the inside test is the mesh's
    assert part.mesh.volume == pytest.approx(inline.mesh.volume, rel=1e-6)
    assert np.allclose(part.center_mass, inline.center_mass, atol=1e-7)
    assert set(part.faces) == set(inline.faces)
    for fid, f in inline.faces.items():
        assert len(part.faces[fid].triangles) == len(f.triangles)
    # stable pose classes: the same faces, probabilities and canonical poses
    a, b = stable_pose_classes(part), stable_pose_classes(inline)
    assert [_bare(c.name, part) for c in a] == [_bare(c.name, inline) for c in b]
    for ca, cb in zip(a, b, strict=True):
        assert ca.probability == pytest.approx(cb.probability, abs=1e-6)
        assert np.allclose(ca.T_table_part, cb.T_table_part, atol=1e-6)
    # grasps: the same ids, poses and widths; the same pickup grasps per class
    ga, gb = grasps(part), grasps(inline)
    assert [_bare(g.id, part) for g in ga] == [_bare(g.id, inline) for g in gb]
    for x, y in zip(ga, gb, strict=True):
        assert np.allclose(x.T_part_tcp, y.T_part_tcp, atol=1e-6)
        assert x.width == pytest.approx(y.width, abs=1e-6)
    for ca, cb in zip(a, b, strict=True):
        assert [_bare(g.id, part) for g in pickup_grasps(part, ca)] == [
            _bare(g.id, inline) for g in pickup_grasps(inline, cb)
        ]


def test_an_edited_mesh_file_is_a_changed_part(tmp_path, block_mesh):
    mesh_path = tmp_path / "blk.stl"
    _write_mesh(mesh_path, block_mesh, 0.001)
    path = _write_part(tmp_path, "blk", {"kind": "mesh_file", "path": "blk.stl", "scale": 0.001})
    first = load_part(path)
    assert load_part(path) is first  # cached while neither file changes
    assert part_source_files(path) == [path.resolve(), mesh_path.resolve()]
    assert part_source_files(first) == [first.path, first.mesh_file]
    content = part_content(path)
    assert content.startswith(path.read_bytes()) and mesh_path.read_bytes() in content
    # an edit that keeps the solid (the triangles in another order): new bytes, read again
    m = trimesh.Trimesh(block_mesh.vertices * 1000.0, block_mesh.faces[::-1], process=False)
    m.export(mesh_path)
    os.utime(mesh_path, ns=(0, 10**9))  # a different modification time even on coarse clocks
    second = load_part(path)
    assert second is not first and second.mesh.volume == pytest.approx(first.mesh.volume)
    assert part_content(path) != content
    # an edited mesh file whose solid no longer fits the named faces is reported
    m = trimesh.Trimesh(block_mesh.vertices * 1000.0 * 1.1, block_mesh.faces, process=False)
    m.export(mesh_path)
    os.utime(mesh_path, ns=(0, 2 * 10**9))
    with pytest.raises(ModelFileError, match=r"check shape\.scale") as info:
        load_part(path)
    assert str(path.resolve()) in str(info.value)


def _error(tmp_path, shape: dict, name: str = "bad") -> ModelFileError:
    path = _write_part(tmp_path, name, shape)
    with pytest.raises(ModelFileError) as info:
        load_part(path)
    assert info.value.path == str(path.resolve())  # the part file is named ...
    return info.value


def test_mesh_file_errors_name_the_part_file_the_mesh_file_and_the_problem(tmp_path, block_mesh):
    def problem(shape, name="bad"):
        return _error(tmp_path, shape, name).problem

    mesh = {"kind": "mesh_file", "path": "blk.stl", "scale": 0.001}
    # ... and the mesh file and the problem
    p = problem(mesh, "missing")
    assert "'blk.stl'" in p and str(tmp_path / "blk.stl") in p and "no such mesh file" in p
    (tmp_path / "dir.ply").mkdir()
    assert "no such mesh file" in problem({"kind": "mesh_file", "path": "dir.ply"}, "a_dir")
    p = problem({"kind": "mesh_file", "path": "blk.step"}, "suffix")
    assert "unknown mesh file type '.step'" in p and ".obj, .ply, .stl" in p
    (tmp_path / "empty.obj").write_text("")
    assert "is empty" in problem({"kind": "mesh_file", "path": "empty.obj"}, "empty")
    (tmp_path / "junk.ply").write_text("ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1\n")
    p = problem({"kind": "mesh_file", "path": "junk.ply"}, "junk_ply")
    assert "'junk.ply'" in p and "cannot be read as PLY" in p
    (tmp_path / "junk.stl").write_bytes(b"not an stl file at all, just some text" * 4)
    p = problem({"kind": "mesh_file", "path": "junk.stl"}, "junk_stl")
    assert "'junk.stl'" in p and ("no triangles" in p or "cannot be read as STL" in p)
    (tmp_path / "points.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    assert "no triangles" in problem({"kind": "mesh_file", "path": "points.obj"}, "points")
    # the checks of an inline mesh, naming the mesh file
    _write_mesh(tmp_path / "open.stl", trimesh.Trimesh(block_mesh.vertices, block_mesh.faces[1:]))
    p = problem({"kind": "mesh_file", "path": "open.stl"}, "open")
    assert "mesh file 'open.stl'" in p and "not watertight" in p
    inside_out = trimesh.Trimesh(block_mesh.vertices, block_mesh.faces[:, ::-1], process=False)
    _write_mesh(tmp_path / "inside_out.obj", inside_out)
    p = problem({"kind": "mesh_file", "path": "inside_out.obj"}, "inside_out")
    assert "mesh file 'inside_out.obj'" in p and "no positive volume" in p
    # a wrong scale: the named faces miss the mesh, and the message says how big it is
    _write_mesh(tmp_path / "blk.stl", block_mesh, 0.001)
    p = problem({"kind": "mesh_file", "path": "blk.stl"}, "unscaled")
    assert "matches no triangle" in p and "check shape.scale" in p and "45.0" in p
    # the keys of the shape
    for bad, words in [
        ({"kind": "mesh_file"}, "missing key 'shape.path'"),
        ({"kind": "mesh_file", "path": ""}, "shape.path must be a non-empty string"),
        ({"kind": "mesh_file", "path": "blk.stl", "scale": -1}, "shape.scale must be positive"),
        ({"kind": "mesh_file", "path": "blk.stl", "scale": "mm"}, "shape.scale must be a number"),
        ({"kind": "mesh_files", "path": "blk.stl"}, "'mesh_file'"),
    ]:
        assert words in problem(bad)


def test_a_mesh_file_part_passes_the_cell_check(tmp_path, block_mesh):
    """``check_model`` (what ``iras cell --check`` runs) takes a mesh-file part."""
    from iras.geometry.parts import check_model

    _write_mesh(tmp_path / "blk.ply", block_mesh)
    data = copy.deepcopy(_block_json())
    data["name"], data["shape"] = "blk_ply", {"kind": "mesh_file", "path": "blk.ply"}
    path = tmp_path / "blk_ply.json"
    path.write_text(json.dumps(data))
    check_model(path)
