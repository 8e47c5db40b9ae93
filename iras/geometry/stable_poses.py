"""Stable poses of a part on the table, merged into pose classes named by the contact face.

:func:`stable_pose_classes` runs trimesh's quasi-static analysis
(``trimesh.poses.compute_stable_poses``: one pose per convex-hull facet on which the centre
of mass projects inside, with the probability of landing on it from a random orientation),
names each pose by the part face in contact with the table, merges poses that a symmetry of
the part (:mod:`iras.geometry.symmetry`) makes equivalent, and gives each class a canonical
transform ``T_table_part`` that puts the contact face on z = 0 with the centre of mass above
the origin. A pose class name is ``<part>_<face>`` (``block_bottom``).

A placement instance (Sec. VIII) is a class and a rotation about the world Z axis:
``T_world_part = Trans(x, y, 0) · Rz(yaw) · T_table_part``; for regrasping the yaw is
quantized at :data:`~iras.geometry.tolerances.PLACEMENT_YAW_STEP`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from iras.geometry.errors import UnknownName
from iras.geometry.parts import PartModel
from iras.geometry.symmetry import symmetry_rotations
from iras.geometry.tolerances import (
    DIRECTION_TOL,
    PLACEMENT_YAW_STEP,
    POSE_CLASS_ANGLE_TOL,
    SYMMETRY_TIE_TOL,
)
from iras.geometry.transforms import (
    check_finite,
    check_rotation,
    check_transform,
    make_transform,
    rotz,
    unit,
)
from iras.types import Mat3, Mat4, Vec3

DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class StablePoseClass:
    """One stable pose class of a part.

    Attributes:
        name: ``<part>_<face>``, e.g. ``"block_bottom"``.
        part: the part name.
        face: the representative contact face (the canonical transform puts it on the table).
        faces: every face a symmetry makes equivalent to ``face`` (sorted), including it.
        probability: probability of coming to rest in this class from a random orientation
            (sums to 1 over the classes of a part).
        normal: outward normal of ``face`` in the part frame (it points down in this class).
        T_table_part: canonical pose on the table: contact face on z = 0, centre of mass at
            x = y = 0, yaw fixed by the part axis most perpendicular to ``normal`` pointing
            along world +x.
        height: top of the part above the table in this class (m).
    """

    name: str
    part: str
    face: str
    faces: tuple[str, ...]
    probability: float
    normal: Vec3
    T_table_part: Mat4 = field(repr=False)
    height: float = 0.0


def _canonical_rotation(n: Vec3) -> Mat3:
    """Rotation R (part → table) with ``R n = -z`` and a deterministic yaw."""
    n = unit(n)
    axes = np.eye(3)
    ref = axes[int(np.argmin(np.abs(axes @ n)))]
    ref = unit(ref - (ref @ n) * n)  # in the contact plane
    z_part_in_table = -n  # world +z seen from the part: R^T e_z = -n
    x_in_part = ref  # R^T e_x = ref
    y_in_part = np.cross(z_part_in_table, x_in_part)
    Rt = np.column_stack([x_in_part, y_in_part, z_part_in_table])  # R^T: table axes in part
    return Rt.T


def _table_transform(part: PartModel, n: Vec3) -> Mat4:
    R = _canonical_rotation(n)
    v = np.asarray(part.mesh.vertices) @ R.T
    com = R @ part.center_mass
    return make_transform(R, np.array([-com[0], -com[1], -v[:, 2].min()]))


def _contact_face(part: PartModel, n: Vec3) -> str | None:
    support = float((np.asarray(part.mesh.vertices) @ n).max())
    for f in part.plane_faces():
        if f.normal @ n > math.cos(POSE_CLASS_ANGLE_TOL) and abs(f.offset - support) < 1e-5:
            return f.id
    return None


@functools.lru_cache(maxsize=32)
def _symmetries(part: PartModel) -> tuple[Mat3, ...]:
    return tuple(symmetry_rotations(part.mesh, part.center_mass))


def part_symmetries(part: PartModel) -> tuple[Mat3, ...]:
    """Proper rotations (part frame, about the centre of mass) mapping the part onto itself."""
    return _symmetries(part)


@functools.lru_cache(maxsize=32)
def _classes(part: PartModel) -> tuple[StablePoseClass, ...]:
    transforms, probs = trimesh.poses.compute_stable_poses(part.mesh, center_mass=part.center_mass)
    syms = _symmetries(part)
    groups: list[dict] = []
    for T, p in zip(transforms, probs, strict=True):
        n = unit(T[:3, :3].T @ DOWN)  # contact normal in the part frame
        for g in groups:
            if any(np.dot(S @ n, g["normal"]) > 1 - 1e-9 for S in syms):
                g["p"] += float(p)
                g["normals"].append(n)
                break
        else:
            groups.append({"normal": n, "normals": [n], "p": float(p)})
    classes = []
    unnamed = 0
    for g in groups:
        named = []
        for n in g["normals"]:
            fid = _contact_face(part, n)
            named.append((fid, n))
        ids = sorted({fid for fid, _ in named if fid is not None})
        if ids:
            rep = ids[0]
            n_rep = part.faces[rep].normal
        else:
            unnamed += 1
            rep = f"hull{unnamed}"
            n_rep = g["normal"]
        T = _table_transform(part, n_rep)
        height = float((np.asarray(part.mesh.vertices) @ T[:3, :3].T)[:, 2].max() + T[2, 3])
        classes.append(
            StablePoseClass(
                name=f"{part.name}_{rep}",
                part=part.name,
                face=rep,
                faces=tuple(ids) or (rep,),
                probability=g["p"],
                normal=n_rep,
                T_table_part=T,
                height=height,
            )
        )
    classes.sort(key=lambda c: (-c.probability, c.name))
    return tuple(classes)


def stable_pose_classes(part: PartModel) -> list[StablePoseClass]:
    """The stable pose classes of ``part``, most probable first (cached per part)."""
    return list(_classes(part))


def pose_class(part: PartModel, name: str) -> StablePoseClass:
    """The class ``name`` (``"block_bottom"``) of ``part``; raises :class:`UnknownName`."""
    for c in _classes(part):
        if c.name == name:
            return c
    raise UnknownName(f"pose class of {part.name}", name, [c.name for c in _classes(part)])


def classify_orientation(
    part: PartModel, R_world_part: Mat3
) -> tuple[StablePoseClass, Mat3] | None:
    """The stable pose class an orientation rests in, and the symmetry that canonicalizes it.

    Args:
        part: the part.
        R_world_part: the part's orientation in the world (z up).

    Returns:
        ``(cls, S)`` where ``S`` is the part symmetry with ``S d = cls.normal`` for the
        down direction ``d`` seen in the part frame, or None when the part does not rest on
        a stable face (within :data:`POSE_CLASS_ANGLE_TOL`).
    """
    d = check_rotation(R_world_part, f"orientation R_world_part of {part.name}", tol=1e-4).T @ DOWN
    found = [
        (float(np.dot(S @ d, c.normal)), i, c, S)
        for i, c in enumerate(_classes(part))
        for S in _symmetries(part)
    ]
    found = [f for f in found if f[0] > math.cos(POSE_CLASS_ANGLE_TOL)]
    if not found:
        return None
    # Symmetries that turn the part about the class's normal map d onto it equally well: the
    # tie (decided by rounding otherwise, e.g. cos 1.0000000000000002 for an 8-gon's 45°
    # turn) goes to the symmetry nearest the identity, so that a pose canonicalizes to the
    # same yaw however its matrix was computed.
    top = max(f[0] for f in found)
    tied = [f for f in found if f[0] >= top - SYMMETRY_TIE_TOL]
    _, _, c, S = min(tied, key=lambda f: (f[1], -float(np.trace(f[3]))))
    return c, S


def canonicalize(part: PartModel, T_world_part: Mat4) -> tuple[StablePoseClass, float, Mat4]:
    """Express a resting pose as (class, yaw, canonical pose).

    A symmetric part may rest on a face equivalent to its class's representative face; the
    same solid then has the frame ``T_world_part · Ŝ⁻¹`` (``Ŝ`` the symmetry about the centre
    of mass), which rests on the representative face. Grasps and placements are computed for
    that canonical frame.

    Returns:
        ``(cls, yaw, T_canonical)`` with ``T_canonical[:3, :3] = Rz(yaw) · R_table_part``.

    Raises:
        InvalidValue: ``T_world_part`` is not a rigid transform (NaN, shape, not orthonormal).
        UnknownName: the pose rests on no stable face.
    """
    T = check_transform(T_world_part, f"pose T_world_part of {part.name}", tol=1e-4)
    found = classify_orientation(part, T[:3, :3])
    if found is None:
        raise UnknownName(
            f"stable pose of {part.name} for the orientation",
            np.round(T[:3, :3], 4).tolist(),
            [c.name for c in _classes(part)],
        )
    cls, S = found
    c = part.center_mass
    S_hat = make_transform(S, c - S @ c)
    Tc = T @ np.linalg.inv(S_hat)
    M = Tc[:3, :3] @ cls.T_table_part[:3, :3].T
    yaw = math.atan2(M[1, 0], M[0, 0])
    return cls, yaw, Tc


def placement_transform(cls: StablePoseClass, yaw: float, xy=(0.0, 0.0)) -> Mat4:
    """``T_world_part`` of class ``cls`` turned by ``yaw`` (rad) about world Z, centre of mass
    above the table point ``xy`` (m).

    Raises:
        InvalidValue: ``yaw``, ``x`` or ``y`` is not a finite number.
    """
    yaw = check_finite(yaw, f"placement yaw of {cls.name}")
    try:
        x, y = xy
    except (TypeError, ValueError):
        from iras.errors import InvalidValue

        raise InvalidValue(f"placement xy of {cls.name}", xy, "must be two numbers") from None
    T = make_transform(rotz(yaw)) @ cls.T_table_part
    T[0, 3] += check_finite(x, f"placement x of {cls.name}")
    T[1, 3] += check_finite(y, f"placement y of {cls.name}")
    return T


def yaw_symmetry_order(part: PartModel, cls: StablePoseClass) -> int:
    """How many part symmetries turn the part about the vertical in class ``cls`` (1 if
    none): yaws that differ by 2π / order are the same placement."""
    return max(
        1,
        sum(1 for S in _symmetries(part) if np.dot(S @ cls.normal, cls.normal) > 1 - DIRECTION_TOL),
    )


def placement_yaws(
    part: PartModel, cls: StablePoseClass, step: float = PLACEMENT_YAW_STEP
) -> np.ndarray:
    """The quantized placement orientations of class ``cls`` (rad): ``0, step, 2·step, …``
    below ``2π / yaw_symmetry_order`` (the yaws a symmetry about the vertical does not
    repeat).

    Raises:
        InvalidValue: ``step`` is not a positive finite number (rad).
    """
    step = check_finite(step, f"placement yaw step of {cls.name}", positive=True)
    period = 2 * math.pi / yaw_symmetry_order(part, cls)
    return step * np.arange(max(1, round(period / step - 1e-9)))
