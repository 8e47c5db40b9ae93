"""Quantized parallel-jaw grasps of a part and the checks that keep the gripper free.

A grasp is a TCP pose in the part frame, ``T_part_tcp``, in the gripper convention of
``cell.json`` (z = approach, y = jaw closing axis), and the jaw width. Grasps are enumerated
from the part's grasp features (Sec. VIII quantizes the grasp space):

- ``parallel_faces`` (faces f1, f2 with opposite normals): closing axis y = normal of f1,
  grasp points on a grid on the mid-plane (centred in the faces' overlap, one step along
  each of its two axes), approach directions in the mid-plane every approach step;
- ``cylinder``: closing axis perpendicular to the cylinder axis every roll step (over half a
  turn), grasp points on the axis every position step (at most a third of the cylinder's
  length, so a short one still gets three), approach directions perpendicular to the closing
  axis every approach step.

The steps are chosen per grasp feature by :func:`feature_steps`, each from the first of:
the :class:`GraspQuantization` passed in (a field that is not ``None``), the part file's
``grasp_steps`` (:func:`part_grasp_steps`), the fit to the feature's size:

- position step along an axis of a face pair's overlap of extent L:
  ``GRASP_POSITION_STEP`` (15 mm) when L ≥ (MIN_GRASP_POSITIONS − 1) × 15 mm = 30 mm, else
  ``L / (MIN_GRASP_POSITIONS − 1)`` (L / 2: the two edges and the centre), so every face
  pair gets at least three grasp points each way (the plain 15 mm grid gives a face under
  30 mm only its centre);
- approach step: ``GRASP_APPROACH_STEP`` (45°), or ``GRASP_FINE_APPROACH_STEP`` (15°) for a
  face pair with an extent under 30 mm;
- for a cylinder, ``GRASP_POSITION_STEP`` and ``GRASP_APPROACH_STEP``; roll step
  ``GRASP_CYLINDER_ROLL_STEP`` (45°) for every feature.

Every face pair of the shipped parts is at least 30 mm each way, so their grasps (ids and
poses) are those of the plain 15 mm / 45° quantization.

A candidate becomes a grasp (with a stable id ``<part>_g<k>``, k counting from 1 in
enumeration order) when both jaw pads touch their faces (at least :data:`MIN_CONTACT_AREA`,
or :data:`MIN_CONTACT_LENGTH` on a cylinder), the pre-grasp opening fits the gripper, and the
gripper, grown by :data:`COLLISION_MARGIN` and swept back along its approach by
:data:`APPROACH_SWEEP`, is free of the part itself. Which grasps are usable in a situation
(on the table in a pose class, in the clamp, mated) is decided by :func:`grasp_is_free`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from iras.errors import IrasError
from iras.geometry.collision import (
    Box,
    PartCollider,
    box_corners,
    boxes_collide,
    grow_and_sweep,
    transform_boxes,
)
from iras.geometry.errors import UnknownName
from iras.geometry.gripper import GripperModel, named_gripper_boxes
from iras.geometry.parts import Face, GraspFeature, PartModel
from iras.geometry.stable_poses import StablePoseClass
from iras.geometry.tolerances import (
    APPROACH_SWEEP,
    COLLISION_MARGIN,
    FINGER_PREGRASP_CLEARANCE,
    GRASP_APPROACH_STEP,
    GRASP_CYLINDER_ROLL_STEP,
    GRASP_FINE_APPROACH_STEP,
    GRASP_POSITION_STEP,
    MIN_CONTACT_AREA,
    MIN_CONTACT_LENGTH,
    MIN_GRASP_ANGLE_STEP,
    MIN_GRASP_POSITION_STEP,
    MIN_GRASP_POSITIONS,
    PAD_SAMPLES,
    POINT_TOL,
)
from iras.geometry.transforms import (
    check_finite,
    check_finite_transform,
    make_transform,
    perpendicular_basis,
    unit,
)
from iras.types import Mat4


@dataclass(frozen=True)
class GraspQuantization:
    """The steps that quantize the grasp space (m, rad); part of the G* cache key.

    A field left ``None`` (the default) is chosen per grasp feature: from the part file's
    ``grasp_steps``, else fitted to the feature's size (module docstring,
    :func:`feature_steps`). ``GraspQuantization()`` is therefore "the part's own steps"; a
    number forces that step on every feature of every part.
    """

    position_step: float | None = None
    approach_step: float | None = None
    roll_step: float | None = None

    def key(self) -> tuple:
        """The steps, and for a fitted (``None``) step the constants of the fit (the part
        file, whose ``grasp_steps`` the fit reads, is keyed by its content)."""
        fit = (
            "fit",
            round(GRASP_POSITION_STEP, 12),
            MIN_GRASP_POSITIONS,
            round(GRASP_APPROACH_STEP, 12),
            round(GRASP_FINE_APPROACH_STEP, 12),
            round(GRASP_CYLINDER_ROLL_STEP, 12),
        )
        return tuple(
            fit if x is None else round(float(x), 12)
            for x in (self.position_step, self.approach_step, self.roll_step)
        )


#: The keys of a part file's ``grasp_steps`` object and the step each sets.
GRASP_STEP_KEYS = {"position_m": "position", "approach_deg": "approach", "roll_deg": "roll"}


@dataclass(frozen=True)
class FeatureSteps:
    """The steps one grasp feature is enumerated with (m, rad).

    Attributes:
        position: grid steps along the two axes of a face pair's overlap (the
            ``perpendicular_basis`` of its first face's normal), or ``(step, step)`` for a
            cylinder (along its axis; capped at a third of its length when enumerated).
        approach: step of the approach directions about the closing axis.
        roll: step of a cylinder grasp's closing axis about the cylinder axis.
        source: where each of position, approach and roll came from: ``"given"`` (the
            :class:`GraspQuantization`), ``"part file"`` or ``"fitted"``.
    """

    position: tuple[float, float]
    approach: float
    roll: float
    source: tuple[str, str, str]


@functools.lru_cache(maxsize=64)
def part_grasp_steps(part: PartModel) -> dict[str, float]:
    """The steps the part file sets in its optional ``grasp_steps`` object (m, rad):
    ``{"position": m, "approach": rad, "roll": rad}``, only the keys the file gives.

    The file keys are ``position_m`` (grid step of the grasp points, m, at least
    :data:`MIN_GRASP_POSITION_STEP`), ``approach_deg`` and ``roll_deg`` (degrees, from
    :data:`MIN_GRASP_ANGLE_STEP` up to a turn, half a turn for the roll; that turn is split
    into the nearest whole number of steps).

    Raises:
        ModelFileError: ``grasp_steps`` is not an object, has another key, or a step that is
            not a positive number or is finer than the minimum (naming the file and key).
    """
    from iras.geometry._io import Reader, read_json

    if not part.path.is_file():  # a model not read from a file (or the file since removed)
        return {}
    r = Reader(part.path, read_json(part.path))
    if not r.has("grasp_steps"):
        return {}
    s = r.sub("grasp_steps")
    unknown = sorted(set(s.data) - set(GRASP_STEP_KEYS))
    if unknown:
        s.fail(f"grasp_steps has unknown key(s) {unknown}; known: {sorted(GRASP_STEP_KEYS)}")
    out: dict[str, float] = {}
    for key, name in GRASP_STEP_KEYS.items():
        if not s.has(key):
            continue
        value = s.number(key, positive=True)
        if key == "position_m":
            if value < MIN_GRASP_POSITION_STEP:
                s.fail(
                    f"grasp_steps.{key} is {value!r}; must be at least {MIN_GRASP_POSITION_STEP} m"
                )
            out[name] = value
        else:
            lo = math.degrees(MIN_GRASP_ANGLE_STEP)
            if value < lo - 1e-9 or value > (180.0 if key == "roll_deg" else 360.0):
                s.fail(
                    f"grasp_steps.{key} is {value!r}; must be between {lo:g} and "
                    f"{180 if key == 'roll_deg' else 360} degrees"
                )
            out[name] = math.radians(value)
    return out


def _fitted_position(extent: float) -> float:
    """The fitted grid step along an extent (module docstring)."""
    n = MIN_GRASP_POSITIONS - 1
    if extent <= POINT_TOL or extent >= n * GRASP_POSITION_STEP - POINT_TOL:
        return GRASP_POSITION_STEP
    return float(extent) / n


def _face_extents(part: PartModel, feat: GraspFeature) -> tuple[float, float]:
    """Extents of a face pair's overlap along the two axes of its grid (m)."""
    f1, f2 = part.face(feat.faces[0]), part.face(feat.faces[1])
    u, v = perpendicular_basis(f1.normal)
    lo_u, hi_u = _overlap(part, (f1, f2), u)
    lo_v, hi_v = _overlap(part, (f1, f2), v)
    return max(0.0, float(hi_u - lo_u)), max(0.0, float(hi_v - lo_v))


def feature_steps(
    part: PartModel, feature: str | GraspFeature, quantization: GraspQuantization | None = None
) -> FeatureSteps:
    """The steps grasp feature ``feature`` of ``part`` is enumerated with: each from the
    first of ``quantization`` (a field not ``None``), the part file's ``grasp_steps``, the fit
    to the feature's size (the module docstring states the rule).

    Raises:
        UnknownName: no such grasp feature.
        ModelFileError: a malformed ``grasp_steps`` (:func:`part_grasp_steps`).
    """
    if isinstance(feature, str):
        if feature not in part.grasp_features:
            raise UnknownName(f"grasp feature of {part.name}", feature, list(part.grasp_features))
        feature = part.grasp_features[feature]
    q = quantization or GraspQuantization()
    file_steps = part_grasp_steps(part)
    if feature.kind == "parallel_faces":
        extents = _face_extents(part, feature)
        fit_pos = (_fitted_position(extents[0]), _fitted_position(extents[1]))
        small = min(extents) < (MIN_GRASP_POSITIONS - 1) * GRASP_POSITION_STEP - POINT_TOL
        fit_approach = GRASP_FINE_APPROACH_STEP if small else GRASP_APPROACH_STEP
    else:
        fit_pos = (GRASP_POSITION_STEP, GRASP_POSITION_STEP)
        fit_approach = GRASP_APPROACH_STEP

    def pick(given, name, fitted):
        if given is not None:
            return given, "given"
        if name in file_steps:
            return file_steps[name], "part file"
        return fitted, "fitted"

    pos, pos_src = pick(q.position_step, "position", None)
    position = fit_pos if pos is None else (float(pos), float(pos))
    approach, app_src = pick(q.approach_step, "approach", fit_approach)
    roll, roll_src = pick(q.roll_step, "roll", GRASP_CYLINDER_ROLL_STEP)
    return FeatureSteps(position, float(approach), float(roll), (pos_src, app_src, roll_src))


@dataclass(frozen=True, eq=False)
class Grasp:
    """One parallel-jaw grasp.

    Attributes:
        id: stable id, ``<part>_g<k>``.
        part: part name.
        feature: the grasp feature it closes on.
        T_part_tcp: TCP pose in the part frame (z approach, y closing axis).
        width: distance between the jaw pads when closed on the part (m).
        pregrasp_opening: jaw opening on approach: width + 2 × FINGER_PREGRASP_CLEARANCE (m).
        boxes_part: the gripper's boxes at the pre-grasp opening, grown and swept (part frame).
    """

    id: str
    part: str
    feature: str
    T_part_tcp: Mat4
    width: float
    pregrasp_opening: float
    boxes_part: tuple[Box, ...] = field(repr=False)

    @property
    def approach(self) -> np.ndarray:
        """Approach direction (part frame)."""
        return self.T_part_tcp[:3, 2]

    @property
    def closing_axis(self) -> np.ndarray:
        """Jaw closing axis (part frame)."""
        return self.T_part_tcp[:3, 1]

    @property
    def T_part_tcp_flipped(self) -> Mat4:
        """The same grasp with the gripper turned half a turn about its approach axis (the
        parallel-jaw gripper is symmetric under it; the arm's wrist may prefer either)."""
        return self.T_part_tcp @ np.diag([-1.0, -1.0, 1.0, 1.0])


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    """Points every ``step`` centred in [lo, hi]."""
    centre, half = (lo + hi) / 2.0, (hi - lo) / 2.0
    k = math.floor(half / step + 1e-9)
    return centre + step * np.arange(-k, k + 1)


def _angles(step: float, span: float = 2 * math.pi) -> np.ndarray:
    n = max(1, round(span / step))
    return span * np.arange(n) / n


def _pad_points(gripper: GripperModel, side: float, half_width: float) -> np.ndarray:
    """Sample points (TCP frame) of the pad of the finger at ``side`` (+1/-1)."""
    nx, nz = PAD_SAMPLES
    x0, x1 = gripper.pad_x
    z0, z1 = gripper.pad_z
    xs = x0 + (x1 - x0) * (np.arange(nx) + 0.5) / nx
    zs = z0 + (z1 - z0) * (np.arange(nz) + 0.5) / nz
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    return np.column_stack([X.ravel(), np.full(X.size, side * half_width), Z.ravel()])


def _pad_area(gripper: GripperModel) -> float:
    return (gripper.pad_x[1] - gripper.pad_x[0]) * (gripper.pad_z[1] - gripper.pad_z[0])


def _face_candidates(
    part: PartModel, feat: GraspFeature, gripper: GripperModel, q: FeatureSteps
) -> Iterator[tuple[Mat4, float]]:
    f1, f2 = part.face(feat.faces[0]), part.face(feat.faces[1])
    n = f1.normal
    width = f1.offset + f2.offset
    mid = (f1.offset - f2.offset) / 2.0
    u, v = perpendicular_basis(n)
    lo_u, hi_u = _overlap(part, (f1, f2), u)
    lo_v, hi_v = _overlap(part, (f1, f2), v)
    pad_pos = _pad_points(gripper, 1.0, width / 2.0)
    pad_neg = _pad_points(gripper, -1.0, width / 2.0)
    need = MIN_CONTACT_AREA / _pad_area(gripper) * len(pad_pos)
    for su in _grid(lo_u, hi_u, q.position[0]):
        for sv in _grid(lo_v, hi_v, q.position[1]):
            p = mid * n + su * u + sv * v
            if not (
                part.points_on_face(f1.id, p[None])[0] and part.points_on_face(f2.id, p[None])[0]
            ):
                continue
            for phi in _angles(q.approach):
                a = math.cos(phi) * u + math.sin(phi) * v
                R = np.column_stack([np.cross(n, a), n, a])
                T = make_transform(R, p)
                on1 = part.points_on_face(f1.id, pad_pos @ R.T + p).sum()
                on2 = part.points_on_face(f2.id, pad_neg @ R.T + p).sum()
                if on1 >= need and on2 >= need:
                    yield T, width


def _overlap(part: PartModel, faces: tuple[Face, Face], axis: np.ndarray) -> tuple[float, float]:
    spans = []
    for f in faces:
        s = part.mesh.triangles[f.triangles].reshape(-1, 3) @ axis
        spans.append((s.min(), s.max()))
    return max(a for a, _ in spans), min(b for _, b in spans)


def _cylinder_candidates(
    part: PartModel, feat: GraspFeature, gripper: GripperModel, q: FeatureSteps
) -> Iterator[tuple[Mat4, float]]:
    f = part.face(feat.faces[0])
    ax = f.normal
    e1, e2 = perpendicular_basis(ax)
    width = 2.0 * f.radius
    x0, x1 = gripper.pad_x
    z0, z1 = gripper.pad_z
    ts = np.linspace(0.0, f.length, 201)
    dt = ts[1] - ts[0]
    for alpha in _angles(q.roll, math.pi):
        y = math.cos(alpha) * e1 + math.sin(alpha) * e2
        w = np.cross(y, ax)
        # at least three positions along a short cylinder, so one lies near each end
        for t in _grid(0.0, f.length, min(q.position[0], f.length / 3.0)):
            p = f.point + t * ax
            for phi in _angles(q.approach):
                a = unit(math.cos(phi) * ax + math.sin(phi) * w)
                R = np.column_stack([np.cross(y, a), y, a])
                # contact line of each pad: axis points at distance r along ±y, TCP frame
                line = (ts - t)[:, None] * (R.T @ ax)[None, :]
                inside = (
                    (line[:, 0] >= x0)
                    & (line[:, 0] <= x1)
                    & (line[:, 2] >= z0)
                    & (line[:, 2] <= z1)
                )
                if inside.sum() * dt >= MIN_CONTACT_LENGTH:
                    yield make_transform(R, p), width


def _candidates(
    part: PartModel, gripper: GripperModel, q: GraspQuantization
) -> Iterator[tuple[str, Mat4, float]]:
    for feat in part.grasp_features.values():
        gen = _face_candidates if feat.kind == "parallel_faces" else _cylinder_candidates
        for T, width in gen(part, feat, gripper, feature_steps(part, feat, q)):
            yield feat.id, T, width


def gripper_boxes_for(
    gripper: GripperModel,
    opening: float,
    margin: float = COLLISION_MARGIN,
    sweep: float = APPROACH_SWEEP,
) -> list[Box]:
    """The gripper's boxes at ``opening`` (TCP frame), grown by ``margin`` and swept back
    along the approach axis by ``sweep`` (m)."""
    boxes = [(s, T) for _, s, T in named_gripper_boxes(gripper, opening)]
    return grow_and_sweep(boxes, margin, sweep)


def enumerate_grasps(
    part: PartModel, gripper: GripperModel, quantization: GraspQuantization | None = None
) -> list[Grasp]:
    """All grasps of ``part`` for ``gripper`` (see the module docstring), in id order;
    ``quantization`` None or ``GraspQuantization()``: the part's own steps
    (:func:`feature_steps`)."""
    q = quantization or GraspQuantization()
    collider = PartCollider(part)
    out: list[Grasp] = []
    for feature, T, width in _candidates(part, gripper, q):
        opening = width + 2.0 * FINGER_PREGRASP_CLEARANCE
        if opening > gripper.max_opening + 1e-12:
            continue
        boxes = transform_boxes(T, gripper_boxes_for(gripper, opening))
        if collider.collides(boxes):
            continue
        out.append(
            Grasp(
                id=f"{part.name}_g{len(out) + 1}",
                part=part.name,
                feature=feature,
                T_part_tcp=T,
                width=width,
                pregrasp_opening=opening,
                boxes_part=tuple(boxes),
            )
        )
    return out


@functools.lru_cache(maxsize=16)
def _cached_grasps(part: PartModel, q: GraspQuantization) -> tuple[Grasp, ...]:
    """The grasps of ``part``: from this process's memory, else from the disk cache (keyed
    by the part file's content, the gripper, the quantization and the geometry sources, as
    G* is: :func:`iras.geometry.gstar.key.grasps_key`), else enumerated and stored."""
    from iras.cache import load_arrays, store_arrays
    from iras.geometry.cell import load_cell
    from iras.geometry.gstar.key import grasps_key

    try:
        key = grasps_key(part, q)
    except (OSError, IrasError):  # a part with no file of its own: enumerated, not stored
        key = None
    if key is not None:
        stored = load_arrays("grasps", key)
        if stored is not None:
            try:
                return _grasps_from_arrays(part.name, stored)
            except (KeyError, ValueError, IndexError):
                pass  # a layout of another version: enumerated again and stored over
    out = tuple(enumerate_grasps(part, load_cell().gripper, q))
    if key is not None:
        store_arrays("grasps", key, _grasps_to_arrays(out))
    return out


def _grasps_to_arrays(gs: Sequence[Grasp]) -> dict[str, np.ndarray]:
    """The grasps as plain arrays (ids and features as strings; the boxes flattened with a
    count per grasp)."""
    boxes = [b for g in gs for b in g.boxes_part]
    return {
        "ids": np.array([g.id for g in gs], dtype=str),
        "features": np.array([g.feature for g in gs], dtype=str),
        "T_part_tcp": np.array([g.T_part_tcp for g in gs], dtype=float).reshape(-1, 4, 4),
        "width": np.array([g.width for g in gs], dtype=float),
        "pregrasp_opening": np.array([g.pregrasp_opening for g in gs], dtype=float),
        "box_count": np.array([len(g.boxes_part) for g in gs], dtype=np.int64),
        "box_size": np.array([b[0] for b in boxes], dtype=float).reshape(-1, 3),
        "box_T": np.array([b[1] for b in boxes], dtype=float).reshape(-1, 4, 4),
    }


def _grasps_from_arrays(part_name: str, a: dict[str, np.ndarray]) -> tuple[Grasp, ...]:
    """The grasps of :func:`_grasps_to_arrays`' arrays."""
    out, k = [], 0
    for i, n in enumerate(a["box_count"].tolist()):
        boxes = tuple((a["box_size"][j].copy(), a["box_T"][j].copy()) for j in range(k, k + n))
        k += n
        out.append(
            Grasp(
                id=str(a["ids"][i]),
                part=part_name,
                feature=str(a["features"][i]),
                T_part_tcp=a["T_part_tcp"][i].copy(),
                width=float(a["width"][i]),
                pregrasp_opening=float(a["pregrasp_opening"][i]),
                boxes_part=boxes,
            )
        )
    if k != len(a["box_size"]):
        raise ValueError("box counts do not add up")
    return tuple(out)


def grasps(part: PartModel, quantization: GraspQuantization | None = None) -> list[Grasp]:
    """The grasps of ``part`` with the cell's gripper (cached per part and quantization;
    None: the part's own steps, :func:`feature_steps`)."""
    return list(_cached_grasps(part, quantization or GraspQuantization()))


def grasp_by_id(part: PartModel, grasp_id: str) -> Grasp:
    """The grasp ``grasp_id`` of ``part``; raises :class:`UnknownName` otherwise."""
    for g in _cached_grasps(part, GraspQuantization()):
        if g.id == grasp_id:
            return g
    raise UnknownName(
        f"grasp of {part.name}", grasp_id, [g.id for g in _cached_grasps(part, GraspQuantization())]
    )


def grasp_corners(gs: Iterable[Grasp]) -> np.ndarray:
    """Box corners of every grasp's gripper (grown and swept, :attr:`Grasp.boxes_part`),
    shape ``(G, B·8, 3)``, part frame (m)."""
    return np.array([np.vstack([box_corners(s, T) for s, T in g.boxes_part]) for g in gs])


def table_free_mask(gs: list[Grasp], T_world_part: Mat4, table_z: float = 0.0) -> np.ndarray:
    """Mask of the grasps whose gripper stays above the table plane with the part at
    ``T_world_part`` (vectorized over grasps)."""
    T_world_part = check_finite_transform(T_world_part, "pose T_world_part of the grasped part")
    if not gs:
        return np.zeros(0, dtype=bool)
    corners = grasp_corners(gs)
    z = corners @ T_world_part[2, :3] + T_world_part[2, 3]
    return z.min(axis=1) >= table_z


def grasp_is_free(
    grasp: Grasp,
    T_world_part: Mat4,
    *,
    table: bool = True,
    boxes: list[Box] = (),
    parts: Iterable[tuple[PartCollider, Mat4]] = (),
) -> bool:
    """True when the gripper at ``grasp`` (part at ``T_world_part``) is free of the table
    (if ``table``), of the world-frame ``boxes`` and of other ``parts`` ``(collider,
    T_world_other)``. The gripper is grown and swept as for enumeration.

    Raises:
        InvalidValue: ``T_world_part`` has NaN/inf or is not 4x4.
    """
    T_world_part = check_finite_transform(T_world_part, f"pose T_world_part for grasp {grasp.id}")
    world_boxes = transform_boxes(T_world_part, list(grasp.boxes_part))
    if table and any(box_corners(s, T)[:, 2].min() < 0.0 for s, T in world_boxes):
        return False
    if boxes and boxes_collide(world_boxes, list(boxes)):
        return False
    return all(not collider.collides_at(T_other, world_boxes) for collider, T_other in parts)


@functools.lru_cache(maxsize=64)
def _pickup_ids(part: PartModel, cls_name: str) -> tuple[str, ...]:
    from iras.geometry.stable_poses import pose_class

    cls = pose_class(part, cls_name)
    gs = grasps(part)
    mask = table_free_mask(gs, cls.T_table_part)
    return tuple(g.id for g, ok in zip(gs, mask, strict=True) if ok)


def pickup_grasps(part: PartModel, cls: StablePoseClass | str) -> list[Grasp]:
    """Grasps whose gripper is free of the table and the part with the part resting in pose
    class ``cls`` (any yaw and position: the table is a plane)."""
    name = cls if isinstance(cls, str) else cls.name
    ids = set(_pickup_ids(part, name))
    return [g for g in grasps(part) if g.id in ids]


def world_tcp(grasp: Grasp, T_world_part: Mat4, retreat: float = 0.0) -> Mat4:
    """``T_world_tcp`` of ``grasp`` with the part at ``T_world_part``, backed off ``retreat``
    metres along the approach axis (``retreat = APPROACH_SWEEP`` gives the pre-grasp pose
    whose straight approach the collision checks covered).

    Raises:
        InvalidValue: ``T_world_part`` has NaN/inf or is not 4x4; ``retreat`` not finite.
    """
    T = (
        check_finite_transform(T_world_part, f"pose T_world_part for grasp {grasp.id}")
        @ grasp.T_part_tcp
    )
    if retreat:
        T[:3, 3] -= check_finite(retreat, f"retreat from grasp {grasp.id}") * T[:3, 2]
    return T
