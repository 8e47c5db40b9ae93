"""Part models: mesh, named faces, fiducial marks, grasp features and mate features.

A part file (``iras/data/parts/<name>.json``, format ``iras-part/1``, described in
``docs/geometry.md``) holds, in the part frame (metres):

- ``shape``: a parametric solid (``box_with_round_feature``, ``box_with_box_feature``,
  :mod:`iras.geometry.meshgen`), an explicit ``mesh`` (``vertices``, ``faces``), or a ``mesh_file``: an STL, OBJ or PLY file
  named by ``path`` relative to the part file, its coordinates times ``scale`` (default 1)
  giving metres in the part frame;
- ``faces``: named faces, ``plane`` (outward unit normal, a point) or ``cylinder`` (axis
  point, axis, radius, length); every mesh triangle must lie on exactly one named face;
- ``fiducials``: triangular marks (three vertices on a named planar face), Fig. 15;
- ``grasp_features``: ``parallel_faces`` (two opposite planar faces) or ``cylinder``;
- ``mate_features``: ``round_hole`` / ``round_peg`` axes and radii, ``rect_hole`` /
  ``rect_peg`` axes, cross-sections (``size``) and ``x_axis``; ``mates`` join a peg feature
  of this part with a hole feature of the same shape (round or rect) of another part.

:func:`load_part` validates all of it and raises :class:`ModelFileError` naming the file and
the problem (missing key, NaN, a face named twice, a non-watertight mesh, a face the mesh does
not have, a mesh triangle on no named face, a mesh file that is missing or unreadable, ...).
A mesh file is part of the part's content: :func:`load_part` reads the part again when either
file changes, and :func:`part_content` / :func:`part_source_files` give the bytes and files a
cache keyed by a part's content must digest.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import os
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from stat import S_ISREG
from typing import Any

import numpy as np
import trimesh

from iras.datafolders import find_file, names, shipped_folder
from iras.errors import UnknownPart
from iras.geometry._io import Reader, read_json
from iras.geometry.errors import ModelFileError, UnknownFace
from iras.geometry.meshgen import (
    box_with_box_feature,
    box_with_round_feature,
    box_with_round_feature_contains,
)
from iras.geometry.tolerances import DIRECTION_TOL, MATE_AXES_TOL, MODEL_FACE_TOL
from iras.geometry.transforms import perpendicular_basis
from iras.types import Vec3

#: Where the shipped part files live (user data folders come first: :mod:`iras.datafolders`).
PART_DIR = shipped_folder() / "parts"

FORMAT = "iras-part/1"

#: Most polygon sections a parametric round feature may have (mesh size stays small).
MAX_SECTIONS = 256

#: Mesh file formats a ``mesh_file`` shape may name, by lower-case file suffix (trimesh's
#: loaders; the suffix picks the format).
MESH_FILE_TYPES = {".stl": "stl", ".obj": "obj", ".ply": "ply"}

#: The hole kind each peg kind of a mate feature mates with (a round peg into a round hole,
#: a rect peg into a rect hole, never across).
HOLE_KIND_OF_PEG = {"round_peg": "round_hole", "rect_peg": "rect_hole"}

#: Every mate feature kind.
MATE_FEATURE_KINDS = ("round_hole", "round_peg", "rect_hole", "rect_peg")


@dataclass(frozen=True)
class Face:
    """A named face of a part (part frame, m).

    Attributes:
        id: face id, unique within the part (``"bottom"``).
        kind: ``"plane"`` or ``"cylinder"``.
        normal: outward unit normal (plane) or the unit axis (cylinder).
        point: a point on the plane, or the axis point at the start of the cylinder.
        radius: cylinder radius (0 for a plane).
        length: cylinder length along ``normal`` from ``point`` (0 for a plane).
        triangles: indices of the mesh triangles that make up the face.
    """

    id: str
    kind: str
    normal: Vec3
    point: Vec3
    radius: float = 0.0
    length: float = 0.0
    triangles: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64), repr=False)

    @functools.cached_property
    def offset(self) -> float:
        """Plane offset ``d`` of ``normal · x = d`` (m)."""
        return float(self.normal @ self.point)

    @functools.cached_property
    def normal_xyz(self) -> tuple[float, float, float]:
        """``normal`` as three floats (for the plain-float solvers)."""
        return tuple(self.normal.tolist())


@dataclass(frozen=True)
class Fiducial:
    """A triangular fiducial mark (Fig. 15): three vertices on a planar face (part frame, m).

    The first vertex is the right-angle corner; the mark points from it along its two legs.
    """

    face: str
    vertices: np.ndarray


@dataclass(frozen=True)
class GraspFeature:
    """Where the parallel jaws may close: two opposite planar faces, or one cylinder.

    Attributes:
        id: feature id (``"x_pair"``).
        kind: ``"parallel_faces"`` or ``"cylinder"``.
        faces: the face ids (two for a pair, one for a cylinder).
    """

    id: str
    kind: str
    faces: tuple[str, ...]


@dataclass(frozen=True)
class MateFeature:
    """A round or rectangular (prismatic) hole or peg (part frame, m).

    Attributes:
        id: feature id.
        kind: ``"round_hole"``, ``"round_peg"``, ``"rect_hole"`` or ``"rect_peg"``.
        face: the cylindrical face it is made of (round), or the first of its wall faces
            (rect).
        point: hole entry point (on the face around the hole) or peg base point (where the
            shaft leaves the shoulder).
        axis: unit axis: out of the hole, or from the peg's base towards its tip.
        radius: R_h or R_p; for a rect feature the radius of the circle through the
            rectangle's corners (half its diagonal).
        length: hole depth or shaft length.
        size: a rect feature's cross-section ``(wx, wy)``: ``wx`` along ``x_axis``, ``wy``
            along ``axis × x_axis``; ``None`` for a round one.
        x_axis: a rect feature's unit direction of its ``wx`` side, perpendicular to
            ``axis``; ``None`` for a round one.
        faces: a rect feature's wall faces (planar; a slot's open side has none); ``(face,)``
            for a round one.
    """

    id: str
    kind: str
    face: str
    point: Vec3
    axis: Vec3
    radius: float
    length: float
    size: tuple[float, float] | None = None
    x_axis: Vec3 | None = field(default=None, repr=False)
    faces: tuple[str, ...] = ()

    @property
    def is_rect(self) -> bool:
        """A rectangular (prismatic) feature: ``rect_peg`` or ``rect_hole``."""
        return self.kind in ("rect_peg", "rect_hole")

    @property
    def y_axis(self) -> Vec3 | None:
        """A rect feature's direction of its ``wy`` side: ``axis × x_axis``."""
        return None if self.x_axis is None else np.cross(self.axis, self.x_axis)


@dataclass(frozen=True)
class Mate:
    """A mate of this part's feature with another part's feature.

    Attributes:
        id: mate id, unique across parts (``"peg_in_block_hole"``).
        part: this (the held, inserted) part.
        feature: this part's peg feature (``round_peg`` or ``rect_peg``).
        other_part: the part with the hole.
        other_feature: that part's hole feature (``round_hole`` or ``rect_hole``, the same
            shape as the peg).
        angle: rotation of this part about the common axis (rad), from the alignment of the
            two part frames' x axes.
        description: one sentence.
    """

    id: str
    part: str
    feature: str
    other_part: str
    other_feature: str
    angle: float
    description: str = ""


@dataclass(frozen=True, eq=False)
class PartModel:
    """A part of the model database (see the module docstring for the file format).

    Attributes:
        name: part name (the file's stem).
        path: the file.
        description: what the part is.
        mesh: watertight triangle mesh in the part frame (m); do not modify it.
        faces: named faces by id.
        fiducials: fiducial marks.
        grasp_features: grasp features by id.
        mate_features: mate features by id.
        mates: mates by id.
        density: kg/m³ (uniform).
        shape: the parametric shape entry of the file (``None`` for an explicit mesh).
        mesh_file: the mesh file a ``mesh_file`` shape names (resolved), else ``None``.
    """

    name: str
    path: Path
    description: str
    mesh: trimesh.Trimesh = field(repr=False)
    faces: dict[str, Face] = field(repr=False)
    fiducials: tuple[Fiducial, ...] = field(repr=False)
    grasp_features: dict[str, GraspFeature] = field(repr=False)
    mate_features: dict[str, MateFeature] = field(repr=False)
    mates: dict[str, Mate] = field(repr=False)
    density: float = 2700.0
    shape: dict[str, Any] | None = field(default=None, repr=False)
    mesh_file: Path | None = field(default=None, repr=False)

    @property
    def source_files(self) -> tuple[Path, ...]:
        """The files the model was read from: the part file, then its mesh file if any."""
        return (self.path,) if self.mesh_file is None else (self.path, self.mesh_file)

    @functools.cached_property
    def center_mass(self) -> Vec3:
        """Centre of mass (part frame, m), uniform density; read-only."""
        c = np.array(self.mesh.center_mass, dtype=float)
        c.setflags(write=False)
        return c

    @functools.cached_property
    def center_mass_xyz(self) -> tuple[float, float, float]:
        """``center_mass`` as three floats (for the plain-float solvers)."""
        return tuple(self.center_mass.tolist())

    @functools.cached_property
    def vertices_T(self) -> np.ndarray:
        """The mesh vertices as a plain, read-only ``(3, N)`` array (part frame, m): rows x,
        y, z, so that ``A @ vertices_T`` projects every vertex on the rows of ``A``."""
        v = np.ascontiguousarray(np.asarray(self.mesh.vertices, dtype=float).T)
        v.setflags(write=False)
        return v

    @property
    def mass(self) -> float:
        """Mass (kg)."""
        return float(self.mesh.volume * self.density)

    def face(self, face_id: str) -> Face:
        """The face ``face_id`` (``"bottom"`` or the prefixed ``"block_bottom"``).

        Raises:
            UnknownFace: no such face.
        """
        if isinstance(face_id, str):
            if face_id in self.faces:
                return self.faces[face_id]
            prefix = self.name + "_"
            if face_id.startswith(prefix) and face_id[len(prefix) :] in self.faces:
                return self.faces[face_id[len(prefix) :]]
        raise UnknownFace(f"part {self.name}", face_id, list(self.faces))

    def plane_faces(self) -> list[Face]:
        """The planar faces, in file order."""
        return [f for f in self.faces.values() if f.kind == "plane"]

    def contains(self, points: np.ndarray, tol: float = 0.0) -> np.ndarray:
        """Mask of the points ``(N, 3)`` (part frame) inside the solid by more than ``tol``.

        Exact for the parametric shape; for an explicit mesh, a point counts as inside when
        it is inside the mesh (generalized winding number) and farther than ``tol`` from its surface.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        if self.shape is not None:
            return box_with_round_feature_contains(
                pts, self.shape["size"], self.shape["radius"], self.shape["height"], tol
            )
        inside = winding_inside(self.mesh.triangles, pts)
        if tol > 0 and inside.any():
            idx = np.flatnonzero(inside)
            dist = surface_distance(self.mesh, pts[idx])
            inside[idx[dist <= tol]] = False
        return inside

    def points_on_face(self, face_id: str, points: np.ndarray) -> np.ndarray:
        """Mask of the points ``(N, 3)`` whose projection onto the plane of face ``face_id``
        falls inside that face (its mesh triangles), part frame.

        Raises:
            UnknownFace: no such face, or it is not planar.
        """
        f = self.face(face_id)
        if f.kind != "plane":
            raise UnknownFace(
                f"part {self.name} (planar faces)", face_id, [g.id for g in self.plane_faces()]
            )
        return _points_in_planar_triangles(
            self.mesh.triangles[f.triangles], f.normal, np.atleast_2d(points)
        )


def winding_inside(triangles: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Mask of the points ``(N, 3)`` inside the closed, outward-wound triangle soup
    ``triangles`` ``(M, 3, 3)``: the generalized winding number (the sum of the solid
    angles of the triangles seen from the point, over 4π) is 1 inside and 0 outside."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    out = np.zeros(len(pts), dtype=bool)
    for start in range(0, len(pts), 256):  # bound the (N, M, 3) temporaries
        p = pts[start : start + 256]
        a, b, c = (triangles[None, :, k, :] - p[:, None, :] for k in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=2) for v in (a, b, c))
        det = np.einsum("nmi,nmi->nm", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("nmi,nmi->nm", a, b) * lc
            + np.einsum("nmi,nmi->nm", b, c) * la
            + np.einsum("nmi,nmi->nm", c, a) * lb
        )
        w = np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)
        out[start : start + 256] = w > 0.5
    return out


def surface_distance(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Distance (m) of each point ``(N, 3)`` to the surface of ``mesh`` (python-fcl)."""
    import fcl

    model = fcl.BVHModel()
    model.beginModel(len(mesh.vertices), len(mesh.faces))
    model.addSubModel(
        np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32)
    )
    model.endModel()
    surface = fcl.CollisionObject(model, fcl.Transform())
    out = []
    for p in np.atleast_2d(points):
        probe = fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(np.asarray(p, float)))
        res = fcl.DistanceResult()
        out.append(max(0.0, fcl.distance(surface, probe, fcl.DistanceRequest(), res)))
    return np.asarray(out)


def _points_in_planar_triangles(tris: np.ndarray, normal: Vec3, pts: np.ndarray) -> np.ndarray:
    u, v = perpendicular_basis(normal)
    basis = np.column_stack([u, v])
    t2 = tris @ basis  # (K, 3, 2)
    p2 = pts @ basis  # (N, 2)
    a, b, c = t2[:, 0], t2[:, 1], t2[:, 2]
    v0, v1 = b - a, c - a
    d00 = np.einsum("ij,ij->i", v0, v0)
    d01 = np.einsum("ij,ij->i", v0, v1)
    d11 = np.einsum("ij,ij->i", v1, v1)
    den = d00 * d11 - d01 * d01
    w = p2[:, None, :] - a[None, :, :]  # (N, K, 2)
    d20 = np.einsum("nkj,kj->nk", w, v0)
    d21 = np.einsum("nkj,kj->nk", w, v1)
    beta = (d11 * d20 - d01 * d21) / den
    gamma = (d00 * d21 - d01 * d20) / den
    eps = 1e-12
    inside = (beta >= -eps) & (gamma >= -eps) & (beta + gamma <= 1 + eps)
    return inside.any(axis=1)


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


def _stamp(path: str) -> tuple[int, int] | None:
    """(mtime_ns, size) of a file, or None when it cannot be stat'ed."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_mtime_ns, st.st_size)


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
        shape = json.loads(path.read_text(encoding="utf-8")).get("shape")
    except (OSError, ValueError, AttributeError):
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


def _read_faces(r: Reader, mesh: trimesh.Trimesh, hint: str = "") -> dict[str, Face]:
    faces: dict[str, Face] = {}
    normals = mesh.face_normals
    tris = mesh.triangles
    claimed = np.full(len(mesh.faces), "", dtype=object)
    for fr in r.items("faces"):
        fid = fr.str("id")
        if fid in faces:
            fr.fail(f"face {fid!r} is named twice")
        kind = fr.str("kind")
        if kind == "plane":
            n = fr.vector("normal", unit=True)
            p = fr.vector("point")
            on_plane = np.all(np.abs((tris - p) @ n) <= MODEL_FACE_TOL, axis=1)
            sel = np.flatnonzero(on_plane & (normals @ n > 1 - DIRECTION_TOL))
            face = Face(fid, "plane", n, p, triangles=sel)
        elif kind == "cylinder":
            a = fr.vector("axis", unit=True)
            p = fr.vector("axis_point")
            radius, length = fr.number("radius", positive=True), fr.number("length", positive=True)
            rel = tris - p
            along = rel @ a
            radial = np.linalg.norm(rel - along[..., None] * a, axis=2)
            sel = np.flatnonzero(
                np.all(np.abs(radial - radius) <= MODEL_FACE_TOL, axis=1)
                & np.all((along >= -MODEL_FACE_TOL) & (along <= length + MODEL_FACE_TOL), axis=1)
            )
            face = Face(fid, "cylinder", a, p, radius, length, triangles=sel)
        else:
            fr.fail(f"{fr.where}.kind {kind!r} is not 'plane' or 'cylinder'")
        if len(face.triangles) == 0:
            fr.fail(
                f"face {fid!r} ({kind}) matches no triangle of the mesh: check its "
                f"normal/axis, point and radius{hint}"
            )
        twice = [i for i in face.triangles if claimed[i]]
        if twice:
            fr.fail(
                f"face {fid!r} overlaps face {claimed[twice[0]]!r} (mesh triangle "
                f"{twice[0]} lies on both)"
            )
        claimed[face.triangles] = fid
        faces[fid] = face
    orphans = np.flatnonzero(claimed == "")
    if len(orphans):
        c = mesh.triangles_center[orphans[0]]
        r.fail(
            f"{len(orphans)} mesh triangle(s) lie on no named face (first: triangle "
            f"{orphans[0]} centred at {np.round(c, 6).tolist()}, normal "
            f"{np.round(normals[orphans[0]], 6).tolist()})"
        )
    return faces


def _read_fiducials(
    r: Reader, faces: dict[str, Face], mesh: trimesh.Trimesh
) -> tuple[Fiducial, ...]:
    out = []
    for fr in r.items("fiducials"):
        fid = fr.str("face")
        face = faces.get(fid)
        if face is None or face.kind != "plane":
            fr.fail(f"{fr.where}.face {fid!r} is not a planar face of the part")
        verts = fr.raw("vertices")
        if not isinstance(verts, list) or len(verts) != 3:
            fr.fail(f"{fr.where}.vertices must be three points")
        v = np.array([fr.as_vector(p, f"{fr.where}.vertices[{i}]") for i, p in enumerate(verts)])
        if np.any(np.abs((v - face.point) @ face.normal) > MODEL_FACE_TOL):
            fr.fail(f"{fr.where}: a vertex is off the plane of face {fid!r}")
        if np.linalg.norm(np.cross(v[1] - v[0], v[2] - v[0])) < 1e-10:
            fr.fail(f"{fr.where}: the triangle is degenerate")
        inside = _points_in_planar_triangles(mesh.triangles[face.triangles], face.normal, v)
        if not inside.all():
            fr.fail(f"{fr.where}: a vertex lies outside face {fid!r}")
        out.append(Fiducial(fid, v))
    return tuple(out)


def _read_grasp_features(r: Reader, faces: dict[str, Face]) -> dict[str, GraspFeature]:
    out: dict[str, GraspFeature] = {}
    for gr in r.items("grasp_features"):
        gid = gr.str("id")
        if gid in out:
            gr.fail(f"grasp feature {gid!r} is named twice")
        kind = gr.str("kind")
        if kind == "parallel_faces":
            ids = gr.raw("faces")
            if (
                not isinstance(ids, list)
                or len(ids) != 2
                or not all(isinstance(i, str) for i in ids)
            ):
                gr.fail(f"{gr.where}.faces must name two faces (strings), got {ids!r}")
            f = [faces.get(i) for i in ids]
            if any(x is None or x.kind != "plane" for x in f):
                gr.fail(f"{gr.where}.faces {ids} must be planar faces of the part")
            if f[0].normal @ f[1].normal > -1 + DIRECTION_TOL:
                gr.fail(f"{gr.where}: faces {ids} are not opposite and parallel")
            if f[0].offset + f[1].offset <= 0:
                gr.fail(f"{gr.where}: faces {ids} face each other (no material between)")
            out[gid] = GraspFeature(gid, kind, tuple(ids))
        elif kind == "cylinder":
            fid = gr.str("face")
            if fid not in faces or faces[fid].kind != "cylinder":
                gr.fail(f"{gr.where}.face {fid!r} is not a cylindrical face of the part")
            out[gid] = GraspFeature(gid, kind, (fid,))
        else:
            gr.fail(f"{gr.where}.kind {kind!r} is not 'parallel_faces' or 'cylinder'")
    return out


def _read_mate_features(r: Reader, faces: dict[str, Face]) -> dict[str, MateFeature]:
    out: dict[str, MateFeature] = {}
    for mr in r.items("mate_features"):
        mid = mr.str("id")
        if mid in out:
            mr.fail(f"mate feature {mid!r} is named twice")
        kind = mr.str("kind")
        if kind not in MATE_FEATURE_KINDS:
            mr.fail(
                f"{mr.where}.kind {kind!r} is not one of "
                + ", ".join(repr(k) for k in MATE_FEATURE_KINDS)
            )
        if kind in ("rect_hole", "rect_peg"):
            out[mid] = _read_rect_feature(mr, mid, kind, faces)
            continue
        fid = mr.str("face")
        face = faces.get(fid)
        if face is None or face.kind != "cylinder":
            mr.fail(f"{mr.where}.face {fid!r} is not a cylindrical face of the part")
        axis = mr.vector("axis", unit=True)
        radius = mr.number("radius", positive=True)
        if abs(abs(axis @ face.normal) - 1) > DIRECTION_TOL:
            mr.fail(f"{mr.where}.axis is not the axis of face {fid!r}")
        if abs(radius - face.radius) > MODEL_FACE_TOL:
            mr.fail(f"{mr.where}.radius {radius} differs from face {fid!r} ({face.radius})")
        if kind == "round_hole":
            point, length = mr.vector("entry_point"), mr.number("depth", positive=True)
        else:  # round_peg
            point, length = mr.vector("base_point"), mr.number("length", positive=True)
        off_axis = (point - face.point) - ((point - face.point) @ face.normal) * face.normal
        if np.linalg.norm(off_axis) > MODEL_FACE_TOL:
            mr.fail(f"{mr.where}: the point is not on the axis of face {fid!r}")
        out[mid] = MateFeature(mid, kind, fid, point, axis, radius, length, faces=(fid,))
    return out


def _read_rect_feature(mr: Reader, mid: str, kind: str, faces: dict[str, Face]) -> MateFeature:
    """A ``rect_hole`` or ``rect_peg`` feature: ``axis``, ``x_axis`` (perpendicular to it),
    ``size: [wx, wy]`` (positive), the entry or base point and depth or length, and its wall
    faces (``faces``, or one ``face``): planar faces whose normals are ``±x_axis`` or
    ``±(axis × x_axis)`` and which lie ``wx/2`` or ``wy/2`` from the axis (a peg's walls face
    away from the axis, a hole's towards it)."""
    w = mr.where
    if mr.has("faces") == mr.has("face"):
        mr.fail(f"{w} needs its wall faces: 'faces' (a list of face ids) or one 'face'")
    ids = mr.raw("faces") if mr.has("faces") else [mr.str("face")]
    if (
        not isinstance(ids, list)
        or not 1 <= len(ids) <= 4
        or not all(isinstance(i, str) and i for i in ids)
    ):
        mr.fail(f"{w}.faces must name one to four wall faces (strings), got {ids!r}")
    axis = mr.vector("axis", unit=True)
    x_axis = mr.vector("x_axis", unit=True)
    cos = float(x_axis @ axis)
    if abs(cos) > MATE_AXES_TOL:
        mr.fail(
            f"{w}.x_axis {np.round(x_axis, 6).tolist()} is not perpendicular to "
            f"{w}.axis {np.round(axis, 6).tolist()} (cosine {cos:.3g})"
        )
    x_axis = x_axis - cos * axis
    x_axis = x_axis / np.linalg.norm(x_axis)
    size = mr.vector("size", n=2)
    if size.min() <= 0:
        mr.fail(f"{w}.size must be two positive lengths [wx, wy], got {size.tolist()}")
    if kind == "rect_hole":
        point, length = mr.vector("entry_point"), mr.number("depth", positive=True)
    else:
        point, length = mr.vector("base_point"), mr.number("length", positive=True)
    y_axis = np.cross(axis, x_axis)
    sign = 1.0 if kind == "rect_peg" else -1.0  # a hole's walls face the void, the axis
    for fid in ids:
        face = faces.get(fid)
        if face is None or face.kind != "plane":
            mr.fail(f"{w}.faces: {fid!r} is not a planar face of the part")
        n = face.normal
        if abs(n @ axis) > MATE_AXES_TOL:
            mr.fail(f"{w}: wall face {fid!r} is not parallel to the axis")
        if abs(abs(n @ x_axis) - 1.0) <= MATE_AXES_TOL:
            half, side = size[0] / 2.0, "wx"
        elif abs(abs(n @ y_axis) - 1.0) <= MATE_AXES_TOL:
            half, side = size[1] / 2.0, "wy"
        else:
            mr.fail(f"{w}: wall face {fid!r} is not perpendicular to x_axis or to axis x x_axis")
        dist = float(n @ (face.point - point))
        if abs(dist - sign * half) > MODEL_FACE_TOL:
            where = "away from" if kind == "rect_peg" else "towards"
            mr.fail(
                f"{w}.size: wall face {fid!r} lies {abs(dist) * 1000:.3f} mm from the axis"
                f"{'' if dist * sign > 0 else ' on the wrong side'}, but {side}/2 = "
                f"{half * 1000:.3f} mm (a {kind}'s walls face {where} the axis)"
            )
    size_t = (float(size[0]), float(size[1]))
    return MateFeature(
        mid,
        kind,
        ids[0],
        point,
        axis,
        float(np.hypot(*size_t) / 2.0),
        length,
        size=size_t,
        x_axis=x_axis,
        faces=tuple(ids),
    )


def _read_mates(r: Reader, name: str, features: dict[str, MateFeature]) -> dict[str, Mate]:
    out: dict[str, Mate] = {}
    for mr in r.items("mates") if r.has("mates") else []:
        mid = mr.str("id")
        if mid in out:
            mr.fail(f"mate {mid!r} is named twice")
        feat = mr.str("feature")
        if feat not in features or features[feat].kind not in HOLE_KIND_OF_PEG:
            mr.fail(f"{mr.where}.feature {feat!r} is not a round_peg or rect_peg feature of {name}")
        out[mid] = Mate(
            mid,
            name,
            feat,
            mr.str("other_part"),
            mr.str("other_feature"),
            mr.number("angle", 0.0),
            str(mr.raw("description", "")),
        )
    return out


def check_model(name_or_path: str | Path) -> None:
    """Load a part file and raise :class:`ModelFileError` if it or its mates are malformed.

    Checks, beyond :func:`load_part`, that each mate names an existing part (a part file
    beside this one, else one of the data folders') and a hole feature of the peg's shape
    (a ``round_peg`` into a ``round_hole``, a ``rect_peg`` into a ``rect_hole``).
    """
    part = load_part(name_or_path)
    for mate in part.mates.values():
        # The partner: a file beside this one first (a part file checked from its own
        # folder), else the data folders'.
        beside = Path(part.path).parent / f"{mate.other_part}.json"
        try:
            other = load_part(beside if beside.is_file() else mate.other_part)
        except UnknownPart:
            raise ModelFileError(
                part.path, f"mate {mate.id!r}: unknown other_part {mate.other_part!r}"
            ) from None
        check_mate_kinds(part, mate, other)


def check_mate_kinds(part: PartModel, mate: Mate, other: PartModel) -> None:
    """Raise :class:`ModelFileError` (naming ``part``'s file) unless ``other`` has the hole
    feature ``mate`` names, of the kind that mates with the peg's (round with round, rect
    with rect); a mismatch names both kinds."""
    peg = part.mate_features[mate.feature]
    want = HOLE_KIND_OF_PEG[peg.kind]
    f = other.mate_features.get(mate.other_feature)
    if f is None:
        raise ModelFileError(
            part.path,
            f"mate {mate.id!r}: {mate.other_part} has no {want} feature {mate.other_feature!r}",
        )
    if f.kind != want:
        raise ModelFileError(
            part.path,
            f"mate {mate.id!r}: the {peg.kind} feature {peg.id!r} of {part.name} cannot mate "
            f"with the {f.kind} feature {f.id!r} of {other.name} (a {peg.kind} mates with a "
            f"{want} only)",
        )
