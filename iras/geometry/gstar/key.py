"""The cache key of G* (:mod:`iras.geometry.gstar`): a SHA-256 over everything a graph
depends on, the part's content, the gripper, the quantization, the regrasp point, the
feasibility filter's identity, the trimesh and numpy versions, :data:`GSTAR_FORMAT` and the
source of the geometry modules that decide grasps, pose classes and feasibility
(:data:`_KEY_SOURCES`)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.tolerances import PLACEMENT_YAW_STEP

#: Bump when the cached data layout or the meaning of a field changes.
GSTAR_FORMAT = 2

#: Geometry modules whose source decides the grasps, pose classes and feasibility, relative to
#: ``iras/geometry``; their names and text are part of the cache key.
_KEY_SOURCES = (
    "gstar/__init__.py",
    "gstar/analysis.py",
    "gstar/build.py",
    "gstar/graph.py",
    "gstar/key.py",
    "gstar/placement.py",
    "gstar/shortest.py",
    "gstar/store.py",
    "grasps.py",
    "stable_poses.py",
    "collision.py",
    "gripper.py",
    "parts/__init__.py",
    "parts/check.py",
    "parts/features.py",
    "parts/loader.py",
    "parts/model.py",
    "parts/queries.py",
    "parts/shapes.py",
    "meshgen.py",
    "symmetry.py",
    "tolerances.py",
    "transforms.py",
)


def _filter_identity(feasibility_filter, filter_id: str | None) -> str:
    if feasibility_filter is None:
        if filter_id not in (None, "none"):
            raise InvalidValue("G* filter id", filter_id, "given without a filter")
        return "none"
    fid = filter_id if filter_id is not None else getattr(feasibility_filter, "id", None)
    if not isinstance(fid, str) or not fid or fid == "none":
        raise InvalidValue(
            "G* feasibility filter",
            feasibility_filter,
            "needs an identity string (an `id` attribute or filter_id=...)",
        )
    return fid


def _regrasp_xy(regrasp_xy) -> np.ndarray:
    if regrasp_xy is None:
        from iras.geometry.cell import load_cell

        return np.asarray(load_cell().area("regrasp_area").center[:2], dtype=float)
    xy = np.asarray(regrasp_xy, dtype=float)
    if xy.shape != (2,) or not np.all(np.isfinite(xy)):
        raise InvalidValue("G* regrasp point", regrasp_xy, "must be a finite (x, y) in metres")
    return xy


def _part_path(part) -> Path:
    from iras.geometry.parts import PartModel, part_path

    if isinstance(part, PartModel):
        return Path(part.path)
    p = Path(part)
    if p.suffix == ".json":
        return p.resolve()
    path = part_path(str(part))
    if not path.is_file():
        from iras.errors import UnknownPart
        from iras.geometry.parts import known_parts

        raise UnknownPart(str(part), known_parts())
    return path


def _source_digest() -> bytes:
    here = Path(__file__).resolve().parents[1]  # iras/geometry
    h = hashlib.sha256()
    for name in _KEY_SOURCES:
        h.update(name.encode())
        h.update((here / name).read_bytes())
    return h.digest()


_SOURCE_DIGEST: bytes | None = None


def grasps_key(part, quantization=None) -> str:
    """The cache key of ``part``'s enumerated grasps (hex SHA-256): what G*'s key holds
    that the grasps depend on (the part file and its mesh file, the gripper, the
    quantization, the geometry sources, the libraries' versions), under another name."""
    return gstar_key(part, quantization=quantization, filter_id="grasp enumeration only")


def gstar_key(
    part,
    *,
    yaw_step: float = PLACEMENT_YAW_STEP,
    quantization=None,
    filter_id: str = "none",
    regrasp_xy=None,
) -> str:
    """The cache key of G* for ``part`` (a :class:`PartModel`, a part name or a part file),
    the quantization, the filter identity and the regrasp point (hex SHA-256).

    Reads the part file and the geometry sources; does not load the part.
    """
    global _SOURCE_DIGEST
    import trimesh

    from iras.geometry.cell import load_cell
    from iras.geometry.grasps import GraspQuantization

    if _SOURCE_DIGEST is None:
        _SOURCE_DIGEST = _source_digest()
    q = quantization or GraspQuantization()
    gr = load_cell().gripper
    gripper = (
        gr.max_opening,
        np.asarray(gr.T_flange_tcp).round(12).tolist(),
        gr.ft_radius,
        gr.ft_z,
        np.asarray(gr.palm_size).tolist(),
        gr.palm_z_min,
        np.asarray(gr.finger_size).tolist(),
        gr.finger_z_min,
    )
    h = hashlib.sha256()
    h.update(f"gstar/{GSTAR_FORMAT}".encode())
    from iras.geometry.parts import part_content

    h.update(part_content(_part_path(part)))  # the part file and its mesh file, if any
    h.update(
        repr(
            (
                gripper,
                q.key(),
                round(float(yaw_step), 12),
                str(filter_id),
                _regrasp_xy(regrasp_xy).round(9).tolist(),
                trimesh.__version__,
                np.__version__,
            )
        ).encode()
    )
    h.update(_SOURCE_DIGEST)
    return h.hexdigest()
