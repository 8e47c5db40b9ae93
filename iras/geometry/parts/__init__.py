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

The package, one concept a module:

- :mod:`~iras.geometry.parts.model`: the dataclasses (:class:`PartModel`, :class:`Face`,
  :class:`Fiducial`, :class:`GraspFeature`, :class:`MateFeature`, :class:`Mate`);
- :mod:`~iras.geometry.parts.queries`: pure numpy queries on a part's triangles (the
  winding-number inside test, the distance to the surface, points on a planar face);
- :mod:`~iras.geometry.parts.shapes`: the ``shape`` entry: parametric solids, explicit
  meshes and mesh files (STL, OBJ, PLY), checked watertight;
- :mod:`~iras.geometry.parts.features`: the readers of faces, fiducials, grasp and mate
  features and mates;
- :mod:`~iras.geometry.parts.loader`: finding and loading part files (:func:`load_part`,
  cached per file), their content for cache keys (:func:`part_content`);
- :mod:`~iras.geometry.parts.check`: :func:`check_model`, a part file and its mates'
  partners.
"""

from iras.geometry.parts.check import check_mate_kinds, check_model
from iras.geometry.parts.loader import (
    FORMAT,
    PART_DIR,
    known_parts,
    load_part,
    load_parts,
    part_content,
    part_path,
    part_source_files,
)
from iras.geometry.parts.model import (
    HOLE_KIND_OF_PEG,
    MATE_FEATURE_KINDS,
    Face,
    Fiducial,
    GraspFeature,
    Mate,
    MateFeature,
    PartModel,
)
from iras.geometry.parts.queries import surface_distance, winding_inside
from iras.geometry.parts.shapes import MAX_SECTIONS, MESH_FILE_TYPES

__all__ = [
    "FORMAT",
    "HOLE_KIND_OF_PEG",
    "MATE_FEATURE_KINDS",
    "MAX_SECTIONS",
    "MESH_FILE_TYPES",
    "PART_DIR",
    "Face",
    "Fiducial",
    "GraspFeature",
    "Mate",
    "MateFeature",
    "PartModel",
    "check_mate_kinds",
    "check_model",
    "known_parts",
    "load_part",
    "load_parts",
    "part_content",
    "part_path",
    "part_source_files",
    "surface_distance",
    "winding_inside",
]
