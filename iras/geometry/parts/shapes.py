"""The ``shape`` entry of a part file (:mod:`iras.geometry.parts`): a parametric solid
(:mod:`iras.geometry.meshgen`), an explicit mesh or a mesh file (STL, OBJ, PLY, times
``scale``), read into one watertight, consistently wound :class:`trimesh.Trimesh` of positive
volume; every problem raises :class:`~iras.geometry.errors.ModelFileError` naming the file."""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from iras.geometry._io import Reader
from iras.geometry.meshgen import box_with_box_feature, box_with_round_feature

#: Most polygon sections a parametric round feature may have (mesh size stays small).
MAX_SECTIONS = 256

#: Mesh file formats a ``mesh_file`` shape may name, by lower-case file suffix (trimesh's
#: loaders; the suffix picks the format).
MESH_FILE_TYPES = {".stl": "stl", ".obj": "obj", ".ply": "ply"}


def _stamp(path: str) -> tuple[int, int] | None:
    """(mtime_ns, size) of a file, or None when it cannot be stat'ed."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_mtime_ns, st.st_size)


def _read_shape(
    r: Reader, deps: list
) -> tuple[trimesh.Trimesh, dict[str, Any] | None, Path | None]:
    s = r.sub("shape")
    kind = s.str("kind")
    shape: dict[str, Any] | None = None
    mesh_file: Path | None = None
    what = "mesh"  # how the checks below name the mesh
    if kind == "box_with_round_feature":
        size = s.vector("size")
        feat = s.sub("feature")
        radius, height = feat.number("radius", positive=True), feat.number("height")
        sections = s.integer("sections", 32, minimum=8)
        if sections > MAX_SECTIONS:
            s.fail(f"shape.sections must be <= {MAX_SECTIONS}, got {sections}")
        try:
            vertices, tris = box_with_round_feature(size, radius, height, sections)
        except ValueError as exc:
            s.fail(f"shape: {exc}")
        shape = {"size": size, "radius": radius, "height": height}
    elif kind == "box_with_box_feature":
        size = s.vector("size")
        feat = s.sub("feature")
        fsize, height = feat.vector("size", n=2), feat.number("height")
        center = feat.vector("center", n=2, default=[0.0, 0.0])
        if min(fsize) <= 0:
            s.fail(f"shape.feature.size must be positive, got {fsize.tolist()}")
        try:
            vertices, tris = box_with_box_feature(size, fsize, height, center)
        except ValueError as exc:
            s.fail(f"shape: {exc}")
        # shape stays None: the inside test is the mesh's (winding number), as for a mesh
    elif kind == "mesh":
        try:
            vertices = np.asarray(s.raw("vertices"), dtype=float)
            tris = np.asarray(s.raw("faces"), dtype=np.int64)
        except (TypeError, ValueError, OverflowError):
            s.fail("shape.vertices and shape.faces must be arrays of numbers (faces: integers)")
        if vertices.ndim != 2 or vertices.shape[1] != 3 or tris.ndim != 2 or tris.shape[1] != 3:
            s.fail("shape.vertices must be (N, 3) and shape.faces (M, 3)")
        if not np.all(np.isfinite(vertices)):
            s.fail("shape.vertices contains NaN or infinity")
        if tris.min() < 0 or tris.max() >= len(vertices):
            s.fail("shape.faces refers to a vertex that does not exist")
    elif kind == "mesh_file":
        mesh_file, vertices, tris = _read_mesh_file(s, deps)
        what = f"the mesh of mesh file {str(s.raw('path'))!r} ({mesh_file})"
    else:
        s.fail(
            f"shape.kind {kind!r} is not 'box_with_round_feature', 'box_with_box_feature', "
            "'mesh' or 'mesh_file'"
        )
    mesh = trimesh.Trimesh(vertices, tris, process=True, validate=False)
    if len(mesh.faces) == 0:
        r.fail(f"{what} has no triangles")
    if not mesh.is_watertight:
        r.fail(f"{what} is not watertight (some edge is not shared by exactly two triangles)")
    if not mesh.is_winding_consistent:
        r.fail(f"{what}: the winding is not consistent")
    if mesh.volume <= 0:
        r.fail(f"{what} encloses no positive volume ({mesh.volume:.3g} m^3): normals point inward")
    return mesh, shape, mesh_file


def _mesh_file_path(part_file: Path, name: str) -> Path:
    """The mesh file ``name`` of a ``mesh_file`` shape: relative to the part file's folder
    (an absolute path is taken as it is)."""
    return (part_file.parent / name).resolve()


def _read_mesh_file(s: Reader, deps: list) -> tuple[Path, np.ndarray, np.ndarray]:
    """Vertices (m, times ``scale``) and triangles of the mesh file a ``mesh_file`` shape
    names; every problem raises :class:`ModelFileError` naming the part file, the mesh file
    and the problem."""
    name = s.str("path")
    scale = s.number("scale", 1.0, positive=True)
    path = _mesh_file_path(s.path, name)
    where = f"shape.path {name!r} ({path})"
    file_type = MESH_FILE_TYPES.get(path.suffix.lower())
    if file_type is None:
        s.fail(
            f"{where}: unknown mesh file type {path.suffix!r}; "
            f"expected one of {', '.join(sorted(MESH_FILE_TYPES))}"
        )
    stamp = _stamp(str(path))
    deps.append((str(path), stamp))
    if stamp is None or not path.is_file():
        s.fail(f"{where}: no such mesh file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        s.fail(f"{where}: cannot read the mesh file: {exc.strerror or exc}")
    if not data.strip():
        s.fail(f"{where}: the mesh file is empty")
    try:
        loaded = trimesh.load_mesh(io.BytesIO(data), file_type=file_type, process=False)
        vertices = np.asarray(loaded.vertices, dtype=float) * scale
        tris = np.asarray(loaded.faces, dtype=np.int64)
    except Exception as exc:  # a parser of user data may raise anything
        why = f"{type(exc).__name__}: {exc}".rstrip(": ")
        s.fail(f"{where}: cannot be read as {file_type.upper()}: {why}")
    if vertices.ndim != 2 or vertices.shape[1:] != (3,) or tris.ndim != 2 or tris.shape[1:] != (3,):
        s.fail(f"{where}: the mesh file holds no triangle mesh")
    if len(tris) == 0:
        s.fail(f"{where}: the mesh file holds no triangles")
    if not np.all(np.isfinite(vertices)):
        s.fail(f"{where}: the mesh file has a vertex with NaN or infinity")
    if tris.min() < 0 or tris.max() >= len(vertices):
        s.fail(f"{where}: a triangle of the mesh file refers to a vertex that does not exist")
    return path, vertices, tris
