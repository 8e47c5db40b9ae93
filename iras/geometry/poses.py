"""The pose table: symbolic ids for world-frame poses, so Prolog can use poses as labels.

The fixture solver registers its placement and fixtured poses here (``tm_block_clamp_<d>``,
``ftm_block_clamp_<d>``: Fig. 14's ``dbtm(tm_1)``, ``dbtm(ftm_1)``); the execution layer may
register located poses (:func:`register_pose`). ``pose_matrix`` returns the 4×4 of an id.

Ids are content-addressed (:func:`pose_id`): ``<prefix>_<d>`` with ``d`` ten hex digits of a
SHA-256 over the prefix, the part, the kind and the pose rounded to
:data:`~iras.geometry.tolerances.POSE_ID_DECIMALS`. The same pose has the same id in every
process, so a plan read from the cache names its poses as the process that planned it did:
:func:`adopt_pose` enters them into this process's table, checking each id against its
content.
"""

from __future__ import annotations

import hashlib
import threading
from dataclasses import dataclass, field

import numpy as np

from iras.errors import IrasError
from iras.geometry.errors import UnknownName
from iras.geometry.tolerances import POSE_ID_DECIMALS, SAME_POSE_POS_TOL, SAME_POSE_ROT_TOL
from iras.geometry.transforms import check_transform, make_transform, rotation_angle
from iras.types import Mat4


@dataclass(frozen=True)
class PoseEntry:
    """One registered pose.

    Attributes:
        id: its symbol.
        T_world_part: the pose (world frame).
        part: the part it is a pose of (``None`` if not said).
        kind: ``"placed"`` (PTm), ``"fixtured"`` (FTm) or ``"pose"``.
    """

    id: str
    T_world_part: Mat4 = field(repr=False)
    part: str | None = None
    kind: str = "pose"


_lock = threading.Lock()
_entries: dict[str, PoseEntry] = {}
_by_key: dict[tuple, str] = {}


def pose_id(prefix: str, T_world_part, part: str | None = None, kind: str = "pose") -> str:
    """The id of a pose: ``<prefix>_<10 hex digits>`` of its content (see the module
    docstring). Pure: the same arguments give the same id in every process."""
    R = np.round(np.asarray(T_world_part, dtype=float), POSE_ID_DECIMALS) + 0.0  # no -0.0
    h = hashlib.sha256()
    h.update(f"{prefix}|{part}|{kind}|".encode())
    h.update(np.ascontiguousarray(R).tobytes())
    return f"{prefix}_{h.hexdigest()[:10]}"


def register_pose(
    T_world_part,
    part: str | None = None,
    kind: str = "pose",
    prefix: str = "pose",
    key: tuple | None = None,
) -> str:
    """Register a world pose and return its id; the same ``key`` returns the same id.

    Args:
        T_world_part: 4×4 rigid transform (array or list of rows).
        part: the part it is a pose of, if known.
        kind: what pose it is (``"placed"``, ``"fixtured"``, ``"pose"``).
        prefix: id prefix; ids are ``<prefix>_<digest>`` (:func:`pose_id`).
        key: a hashable description of where the pose came from (memoizes the id).

    Raises:
        InvalidValue: not a rigid 4×4 transform.
    """
    T = check_transform(T_world_part, "pose to register")
    with _lock:
        if key is not None and key in _by_key:
            return _by_key[key]
        pid = pose_id(prefix, T, part, kind)
        if pid not in _entries:
            T = T.copy()
            T.setflags(write=False)
            _entries[pid] = PoseEntry(pid, T, part, kind)
        if key is not None:
            _by_key[key] = pid
        return pid


def adopt_pose(pid: str, T_world_part, part: str | None = None, kind: str = "pose") -> bool:
    """Enter a pose named elsewhere (a plan read from the cache) under its id ``pid``; False
    (and nothing entered) when ``pid`` is not the id of that content (:func:`pose_id`)."""
    prefix = pid.rsplit("_", 1)[0] if "_" in pid else ""
    try:
        T = check_transform(T_world_part, f"pose {pid}")
    except IrasError:
        return False
    if not prefix or pose_id(prefix, T, part, kind) != pid:
        return False
    with _lock:
        if pid not in _entries:
            T = T.copy()
            T.setflags(write=False)
            _entries[pid] = PoseEntry(pid, T, part, kind)
    return True


def pose_entry(pose_id: str) -> PoseEntry:
    """The entry of ``pose_id``; raises :class:`UnknownName`."""
    try:
        return _entries[pose_id]
    except (KeyError, TypeError):
        raise UnknownName("pose", pose_id, list(_entries)) from None


def pose_matrix(pose_id: str) -> Mat4:
    """The 4×4 world pose of ``pose_id``."""
    return pose_entry(pose_id).T_world_part


def resolve_pose(pose) -> tuple[Mat4, str | None]:
    """A pose given as an id or as a 4×4 (rows); returns ``(T, part or None)``."""
    if isinstance(pose, str):
        e = pose_entry(pose)
        return e.T_world_part, e.part
    return check_transform(pose, "pose"), None


def poses_equal(T_a: Mat4, T_b: Mat4, symmetries=(), center=None) -> bool:
    """True when two poses agree to :data:`SAME_POSE_POS_TOL` / :data:`SAME_POSE_ROT_TOL`,
    allowing a part symmetry ``S`` about ``center`` (``T_b ≈ T_a · Ŝ``) when given."""
    candidates = [np.eye(3), *symmetries]
    c = np.zeros(3) if center is None else np.asarray(center, dtype=float)
    for S in candidates:
        Tb = T_a @ make_transform(S, c - S @ c)
        if (
            np.linalg.norm(Tb[:3, 3] - T_b[:3, 3]) <= SAME_POSE_POS_TOL
            and rotation_angle(Tb[:3, :3].T @ T_b[:3, :3]) <= SAME_POSE_ROT_TOL
        ):
            return True
    return False


def clear() -> None:
    """Forget every registered pose (tests only)."""
    with _lock:
        _entries.clear()
        _by_key.clear()


__all__ = [
    "PoseEntry",
    "adopt_pose",
    "clear",
    "pose_entry",
    "pose_id",
    "pose_matrix",
    "poses_equal",
    "register_pose",
    "resolve_pose",
]
