"""The part model's dataclasses (:mod:`iras.geometry.parts`): named faces, fiducial marks,
grasp features, mate features, mates and :class:`PartModel`, all in the part frame (m)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from iras.geometry.errors import UnknownFace
from iras.geometry.meshgen import box_with_round_feature_contains
from iras.geometry.parts.queries import (
    _points_in_planar_triangles,
    surface_distance,
    winding_inside,
)
from iras.types import Vec3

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
