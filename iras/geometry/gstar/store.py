"""G* kept between runs (:mod:`iras.geometry.gstar`): this process's memory, then the one
cache (:mod:`iras.cache`, ``<cache root>/gstar/<key>.npz``: numeric and string arrays, no
pickles, :data:`~iras.geometry.gstar.key.GSTAR_FORMAT`), else built and stored."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from iras import cache
from iras.geometry.gstar.build import PlacementFilter, build_gstar
from iras.geometry.gstar.graph import GStar
from iras.geometry.gstar.key import GSTAR_FORMAT, _filter_identity, gstar_key
from iras.geometry.gstar.placement import RegraspPath
from iras.geometry.tolerances import PLACEMENT_YAW_STEP

#: The fields of :class:`GStar` a file holds (with ``format``: GSTAR_FORMAT).
_FIELDS = (
    "part",
    "key",
    "filter_id",
    "yaw_step",
    "n_yaw",
    "classes",
    "class_probability",
    "class_normal",
    "class_T_table_part",
    "symmetries",
    "center_mass",
    "grasp_ids",
    "grasp_T_part_tcp",
    "class_free",
    "feasible",
    "dist",
    "wdist",
    "pred",
    "regrasp_xy",
)

_memory: dict[str, GStar] = {}


def cache_dir() -> Path:
    """Where G* files are kept: the one cache's ``gstar`` folder (:mod:`iras.cache`)."""
    return cache.kind_dir("gstar")


def cache_path(key: str) -> Path:
    """The file G* with ``key`` is stored in."""
    return cache_dir() / f"{key}.npz"


#: Fields stored as strings (tuples of str, or a str) and as scalars.
_STR_TUPLES = ("classes", "grasp_ids")
_STR_FIELDS = ("part", "key", "filter_id")
_SCALARS = {"yaw_step": float, "n_yaw": int}


def _save(g: GStar, path: Path | None = None) -> None:
    """Store ``g`` under its key as numeric and string arrays (npz, no pickles)."""
    arrays: dict[str, np.ndarray] = {"format": np.asarray(GSTAR_FORMAT)}
    for f in _FIELDS:
        v = getattr(g, f)
        if f in _STR_TUPLES:
            arrays[f] = np.asarray(list(v), dtype=np.str_).reshape(len(v))
        elif f in _STR_FIELDS:
            arrays[f] = np.asarray(str(v), dtype=np.str_)
        else:
            arrays[f] = np.asarray(v)
    cache.store_arrays("gstar", g.key, arrays, None if path is None else path.parent)


def _load(path: Path, key: str) -> GStar | None:
    """The cached G* of ``key`` (in ``path``'s folder) if it is readable, else None (a
    corrupt entry is reported and removed by :mod:`iras.cache`)."""
    arrays = cache.load_arrays("gstar", key, path.parent)
    if arrays is None:
        return None
    try:
        if int(arrays["format"]) != GSTAR_FORMAT:
            return None
        values: dict[str, Any] = {}
        for f in _FIELDS:
            a = arrays[f]
            if f in _STR_TUPLES:
                values[f] = tuple(str(x) for x in a.tolist())
            elif f in _STR_FIELDS:
                values[f] = str(a)
            elif f in _SCALARS:
                values[f] = _SCALARS[f](a)
            else:
                values[f] = a
        if values["key"] != key:
            return None
        return GStar(**values)
    except (KeyError, TypeError, ValueError):
        return None


def load_gstar(
    part,
    *,
    yaw_step: float = PLACEMENT_YAW_STEP,
    quantization=None,
    feasibility_filter: PlacementFilter | Callable | None = None,
    filter_id: str | None = None,
    regrasp_xy=None,
    use_disk: bool = True,
) -> GStar:
    """G* for ``part``: from this process's memory, else from the disk cache, else built
    (and stored). Arguments as :func:`build_gstar`; ``use_disk=False`` skips the disk.

    A cache file that is unreadable or holds another key is rebuilt over.
    """
    fid = _filter_identity(feasibility_filter, filter_id)
    key = gstar_key(
        part, yaw_step=yaw_step, quantization=quantization, filter_id=fid, regrasp_xy=regrasp_xy
    )
    g = _memory.get(key)
    if g is not None:
        return g
    path = cache_path(key)
    if use_disk:
        g = _load(path, key)
    if g is None:
        g = build_gstar(
            part,
            yaw_step=yaw_step,
            quantization=quantization,
            feasibility_filter=feasibility_filter,
            filter_id=fid,
            regrasp_xy=regrasp_xy,
        )
        if use_disk:
            _save(g, path)
    _memory[key] = g
    return g


def clear_memory_cache() -> None:
    """Forget the G* graphs held in memory (the disk cache stays)."""
    _memory.clear()


def regrasp_path(
    part,
    start,
    goal,
    *,
    feasibility_filter: PlacementFilter | Callable | None = None,
    filter_id: str | None = None,
    **options,
) -> RegraspPath:
    """The shortest regrasp sequence for ``part`` (name or model) from P0 ``start`` to a
    pickup that permits Pf ``goal``, on the cached G* built with ``feasibility_filter``;
    ``options`` (``start_grasps``, ``exclude_grasps``, ``exclude_placements``) are those of
    :meth:`GStar.regrasp_path`."""
    g = load_gstar(part, feasibility_filter=feasibility_filter, filter_id=filter_id)
    return g.regrasp_path(start, goal, **options)
