"""Finding and loading part files (:mod:`iras.geometry.parts`): :func:`load_part` reads and
checks a file (cached per file, read again when it or its mesh file changes), and
:func:`part_source_files` / :func:`part_content` give the files and bytes a cache keyed by a
part's content digests."""

from __future__ import annotations

import contextlib
import os
from collections import OrderedDict
from pathlib import Path
from stat import S_ISREG

import numpy as np

from iras.datafolders import find_file, names, shipped_folder
from iras.errors import UnknownPart
from iras.geometry._io import Reader, read_json
from iras.geometry.errors import ModelFileError
from iras.geometry.parts.features import (
    _read_faces,
    _read_fiducials,
    _read_grasp_features,
    _read_mate_features,
    _read_mates,
)
from iras.geometry.parts.model import PartModel
from iras.geometry.parts.shapes import _mesh_file_path, _read_shape, _stamp
from iras.jsonfile import JsonFileError, read_json_file

#: Where the shipped part files live (user data folders come first: :mod:`iras.datafolders`).
PART_DIR = shipped_folder() / "parts"

#: The format a part file names in its ``format`` entry.
FORMAT = "iras-part/1"


def part_path(name: str) -> Path:
    """Path of the part file for ``name``: the first data folder holding
    ``parts/<name>.json`` (:func:`iras.datafolders.find_file`), else where the shipped one
    would be."""
    found = find_file("parts", name)
    return found if found is not None else PART_DIR / f"{name}.json"


def known_parts() -> list[str]:
    """Names of the part files present in every data folder."""
    return names("parts")


def load_part(name_or_path: str | Path) -> PartModel:
    """Load a part by name (``"block"``) or from a file path; cached per file (a part file
    or its mesh file that changed on disk, by modification time or size, is read again).

    Raises:
        UnknownPart: no part file of that name.
        ModelFileError: the file is malformed, naming the file and the problem.
    """
    if str(name_or_path).endswith(".json"):
        path = str(Path(name_or_path).resolve())
    else:
        path = str(part_path(str(name_or_path)))
    try:
        stat = os.stat(path)
    except (OSError, ValueError):
        stat = None
    if stat is None or not S_ISREG(stat.st_mode):
        if str(name_or_path).endswith(".json"):
            raise ModelFileError(path, "no such part file")
        raise UnknownPart(str(name_or_path), known_parts())
    stamp = (stat.st_mtime_ns, stat.st_size)
    hit = _CACHE.get(path)
    if hit is not None and hit[0] == stamp and all(_stamp(f) == s for f, s in hit[1]):
        with contextlib.suppress(KeyError):  # another thread may have dropped it meanwhile
            _CACHE.move_to_end(path)
        return hit[2]
    deps: list[tuple[str, tuple[int, int] | None]] = []
    model = _load_part(path, deps)
    _CACHE[path] = (stamp, tuple(deps), model)
    while len(_CACHE) > _CACHE_SIZE:
        with contextlib.suppress(KeyError):
            _CACHE.popitem(last=False)
    return model


def load_parts() -> dict[str, PartModel]:
    """All parts of the database by name."""
    return {name: load_part(name) for name in known_parts()}


#: Loaded models: part file -> ((mtime_ns, size), ((mesh file, its stamp), ...), model).
_CACHE: OrderedDict[str, tuple[tuple[int, int], tuple, PartModel]] = OrderedDict()
_CACHE_SIZE = 32


def _load_part(path_str: str, deps: list) -> PartModel:
    """Read and check the part file; appends ``(file, stamp)`` of each other file read (the
    mesh file, stamped before it is read) to ``deps``."""
    path = Path(path_str)
    r = Reader(path, read_json(path))
    if r.str("format") != FORMAT:
        r.fail(f"format is {r.raw('format')!r}, expected {FORMAT!r}")
    name = r.str("name")
    if name != path.stem:
        r.fail(f"name {name!r} differs from the file name {path.stem!r}")
    mesh, shape, mesh_file = _read_shape(r, deps)
    hint = ""
    if mesh_file is not None:  # a face off a mesh file's mesh is often a wrong scale
        lo, hi = (np.round(b, 6).tolist() for b in mesh.bounds)
        hint = f" (the mesh file's mesh spans {lo} to {hi} m; check shape.scale)"
    faces = _read_faces(r, mesh, hint)
    fiducials = _read_fiducials(r, faces, mesh)
    grasp_features = _read_grasp_features(r, faces)
    mate_features = _read_mate_features(r, faces)
    mates = _read_mates(r, name, mate_features)
    mesh.vertices.flags.writeable = False
    mesh.faces.flags.writeable = False
    return PartModel(
        name=name,
        path=path,
        description=r.str("description", "-"),
        mesh=mesh,
        faces=faces,
        fiducials=fiducials,
        grasp_features=grasp_features,
        mate_features=mate_features,
        mates=mates,
        density=r.number("density_kg_m3", 2700.0, positive=True),
        shape=shape,
        mesh_file=mesh_file,
    )


def part_source_files(name_or_path: str | Path | PartModel) -> list[Path]:
    """The files a part's model is made from, without loading it: the part file and, for a
    ``mesh_file`` shape, the mesh file (which may be missing). A cache keyed by a part's
    content digests these (or :func:`part_content`)."""
    if isinstance(name_or_path, PartModel):
        return list(name_or_path.source_files)
    path = Path(name_or_path)
    if path.suffix != ".json":
        path = part_path(str(name_or_path))
    path = path.resolve()
    out = [path]
    try:
        shape = read_json_file(path, dict).get("shape")
    except JsonFileError:
        return out
    if isinstance(shape, dict) and shape.get("kind") == "mesh_file":
        name = shape.get("path")
        if isinstance(name, str) and name:
            out.append(_mesh_file_path(path, name))
    return out


def part_content(name_or_path: str | Path | PartModel) -> bytes:
    """The content a part's model is made from, as bytes: the part file's bytes and, for a
    ``mesh_file`` shape, the mesh file's name and bytes (``<missing>`` when it cannot be
    read). Editing either file changes it; it does not load the part.

    Raises:
        OSError: the part file cannot be read.
    """
    files = part_source_files(name_or_path)
    chunks = [files[0].read_bytes()]
    for f in files[1:]:
        try:
            body = f.read_bytes()
        except OSError:
            body = b"<missing>"
        chunks.append(b"\0mesh_file\0" + f.name.encode() + b"\0" + body)
    return b"".join(chunks)
