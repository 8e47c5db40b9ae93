"""What the fixture pose solver needs of a part and of a fixture instance, computed once per
object (:mod:`iras.geometry.fixture_pose`; nothing here depends on a solve's inputs): the
part's faces and convex-hull vertices (where a linear function's extremes over the part are),
the fixture's faces, unit normals, rows of ``T_world_fixture`` and shrunk boxes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from iras.geometry.cell import FixtureInstance
from iras.geometry.fixture_pose.rows import _mv, _tr, _unit
from iras.geometry.parts import PartModel
from iras.geometry.tolerances import CONTACT_SHRINK


@dataclass(frozen=True)
class _PartConstants:
    """What the solver needs of a part, computed once per part object (nothing here depends
    on a solve's inputs)."""

    faces: dict
    #: the convex hull's vertices as a (3, K) array: a linear function's extremes over the
    #: part are attained there, so the extents use these instead of every mesh vertex
    hull_cols: np.ndarray


@dataclass(frozen=True)
class _FixtureConstants:
    """What the solver needs of a fixture instance, computed once per instance."""

    faces: dict
    unit_normals: dict  # face id -> its normal as a unit float triple
    Rw_rows: tuple  # rotation of T_world_fixture, rows
    RwT: tuple  # its transpose
    tw: tuple  # translation of T_world_fixture
    upright_identity: bool  # T_world_fixture has the identity rotation
    off: tuple  # the clamping axis in the world
    up: tuple  # world z row of T_world_fixture (4 floats)
    axis: tuple  # clamping axis (fixture frame)
    max_opening: float
    static_boxes: tuple  # (lo, hi) shrunk by CONTACT_SHRINK, boxes that do not move
    moving_boxes: tuple  # the same at opening 0 for the moving boxes


_CONSTANTS: dict[int, tuple[object, object]] = {}  # id(model object) -> (object, constants)


def _constants(obj, build):
    hit = _CONSTANTS.get(id(obj))
    if hit is not None and hit[0] is obj:
        return hit[1]
    if len(_CONSTANTS) > 256:
        _CONSTANTS.clear()
    value = build(obj)
    _CONSTANTS[id(obj)] = (obj, value)  # the object is kept, so its id is not reused
    return value


def _build_part_constants(part: PartModel) -> _PartConstants:
    V = part.vertices_T
    try:
        from scipy.spatial import ConvexHull

        idx = np.sort(ConvexHull(V.T).vertices)
        hull = np.ascontiguousarray(V[:, idx])
    except (ValueError, RuntimeError):  # a flat mesh (QhullError): every vertex is exact too
        hull = V
    hull.setflags(write=False)
    return _PartConstants(faces=dict(part.faces), hull_cols=hull)


def _build_fixture_constants(fixture: FixtureInstance) -> _FixtureConstants:
    model = fixture.model
    Tw = fixture.rows_world_fixture
    Rw = (Tw[0][:3], Tw[1][:3], Tw[2][:3])
    static, moving = [], []
    for lo, hi, moves in _static_bounds(model):
        (moving if moves else static).append((lo, hi))
    return _FixtureConstants(
        faces=dict(model.faces),
        unit_normals={k: _unit(f.normal_xyz) for k, f in model.faces.items()},
        Rw_rows=Rw,
        RwT=_tr(Rw),
        tw=(Tw[0][3], Tw[1][3], Tw[2][3]),
        upright_identity=Rw == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
        off=_mv(Rw, model.clamping_axis_xyz),
        up=Tw[2],
        axis=model.clamping_axis_xyz,
        max_opening=model.max_opening,
        static_boxes=tuple(static),
        moving_boxes=tuple(moving),
    )


def _static_bounds(model):
    """(lo, hi, moves) of each box shrunk by CONTACT_SHRINK at opening 0, as
    :meth:`FixtureModel.box_bounds` computes them."""
    return [
        (tuple((b.center - h).tolist()), tuple((b.center + h).tolist()), b.moves)
        for b in model.boxes
        for h in [np.maximum(b.size / 2.0 - CONTACT_SHRINK, 5e-7)]
    ]


def _part_constants(part: PartModel) -> _PartConstants:
    return _constants(part, _build_part_constants)


def _fixture_constants(fixture: FixtureInstance) -> _FixtureConstants:
    return _constants(fixture, _build_fixture_constants)
