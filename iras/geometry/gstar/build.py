"""Building G* (:mod:`iras.geometry.gstar`): pose classes and grasps of the part, the table
test of every grasp in every class (numpy, vectorized), the optional feasibility filter of
the kinematics layer (:class:`PlacementFilter`) and the all-pairs shortest paths."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.gstar.graph import GStar
from iras.geometry.gstar.key import _filter_identity, _regrasp_xy, gstar_key
from iras.geometry.gstar.shortest import all_pairs
from iras.geometry.tolerances import PLACEMENT_YAW_STEP


class PlacementFilter(Protocol):
    """The feasibility filter a caller (the kinematics layer) may supply; see
    :mod:`iras.geometry.gstar`. ``id`` names what the filter accepts (part of the cache key)."""

    id: str

    def __call__(
        self, part: Any, grasps: Sequence[Any], T_world_part: np.ndarray
    ) -> np.ndarray: ...


def build_gstar(
    part,
    *,
    yaw_step: float = PLACEMENT_YAW_STEP,
    quantization=None,
    feasibility_filter: PlacementFilter | Callable | None = None,
    filter_id: str | None = None,
    regrasp_xy=None,
) -> GStar:
    """Build G* for ``part`` (no cache; see :func:`load_gstar`).

    Args:
        part: a :class:`PartModel` or a part name.
        yaw_step: yaw quantization (rad); must divide a full turn.
        quantization: the grasp quantization (:class:`GraspQuantization`; default steps).
        feasibility_filter: ``filter(part, grasps, T_world_part (V, 4, 4)) -> (V, G) bool``
            (:mod:`iras.geometry.gstar`), or None.
        filter_id: the filter's identity string (default: its ``id`` attribute).
        regrasp_xy: where vertex poses are put for the filter (m); the regrasp area centre
            if None.

    Raises:
        InvalidValue: a bad yaw step, a filter without an identity, or a filter that
            returns a mask of the wrong shape.
    """
    from iras.geometry.grasps import GraspQuantization, grasp_corners, grasps
    from iras.geometry.parts import PartModel, load_part
    from iras.geometry.stable_poses import part_symmetries, stable_pose_classes

    n_yaw = _check_step(yaw_step)
    fid = _filter_identity(feasibility_filter, filter_id)
    xy = _regrasp_xy(regrasp_xy)
    q = quantization or GraspQuantization()
    model = part if isinstance(part, PartModel) else load_part(part)
    key = gstar_key(model, yaw_step=yaw_step, quantization=q, filter_id=fid, regrasp_xy=xy)
    classes = stable_pose_classes(model)
    gs = grasps(model, q)
    T_table = np.stack([c.T_table_part for c in classes])
    corners = grasp_corners(gs) if gs else np.zeros((0, 8, 3))
    class_free = _table_free(T_table, corners) if gs else np.zeros((len(classes), 0), dtype=bool)
    feasible = np.repeat(class_free, n_yaw, axis=0)
    gstar = GStar(
        part=model.name,
        key=key,
        filter_id=fid,
        yaw_step=float(yaw_step),
        n_yaw=n_yaw,
        classes=tuple(c.name for c in classes),
        class_probability=np.array([c.probability for c in classes]),
        class_normal=np.stack([np.asarray(c.normal, dtype=float) for c in classes]),
        class_T_table_part=T_table,
        symmetries=np.stack(part_symmetries(model)),
        center_mass=np.asarray(model.center_mass, dtype=float),
        grasp_ids=tuple(g.id for g in gs),
        grasp_T_part_tcp=(np.stack([g.T_part_tcp for g in gs]) if gs else np.zeros((0, 4, 4))),
        class_free=class_free,
        feasible=feasible,
        dist=np.zeros((len(feasible),) * 2, dtype=np.int16),
        wdist=np.zeros((len(feasible),) * 2),
        pred=np.zeros((len(feasible),) * 2, dtype=np.int32),
        regrasp_xy=xy,
    )
    if feasibility_filter is not None:
        mask = np.asarray(feasibility_filter(model, list(gs), gstar.vertex_poses(xy)))
        if mask.shape != feasible.shape:
            raise InvalidValue(
                f"G* feasibility filter {fid!r} result",
                mask.shape,
                f"must be a boolean mask of shape {feasible.shape}",
            )
        gstar.feasible = feasible & mask.astype(bool)
    gstar.dist, gstar.wdist, gstar.pred = all_pairs(gstar.feasible)
    gstar.__post_init__()
    return gstar


def _check_step(yaw_step: float) -> int:
    if not (isinstance(yaw_step, int | float) and math.isfinite(yaw_step) and yaw_step > 0):
        raise InvalidValue("G* yaw step", yaw_step, "must be a positive angle (rad)")
    n = round(2 * math.pi / yaw_step)
    if n < 1 or abs(n * yaw_step - 2 * math.pi) > 1e-9:
        raise InvalidValue("G* yaw step", yaw_step, "must divide a full turn (2π / n)")
    return n


def _table_free(T_table_part: np.ndarray, corners_part: np.ndarray) -> np.ndarray:
    """``(C, G)``: every corner of every gripper box of grasp ``g`` at or above the table
    with the part in class ``c`` (yaw and x, y do not change heights)."""
    z = np.einsum("gkj,cj->cgk", corners_part, T_table_part[:, 2, :3])
    z += T_table_part[:, 2, 3][:, None, None]
    return z.min(axis=2) >= 0.0
