"""The geometric constraint predicates Prolog may call (Sec. IV, V, VII; Fig. 5).

Registered in :data:`iras.logic.registry.PROVIDERS`; Prolog calls them through
``bridge:iras_call(Name, Args, Result)`` (``iras_true/2`` for the tests that succeed or
fail). Arguments arrive as plain data: atoms as ``str``, ``PartFace-FixtureFace`` pairs as
2-tuples, lists as lists; results are atoms (``str``), numbers, lists and booleans.

Labels the planner uses: pose class names (``block_bottom``), grasp ids (``block_g9``), pose
ids of the pose table (``tm_block_clamp_fe2e4764f0`` is PTm, ``ftm_block_clamp_84147005bf`` is FTm; see
:mod:`iras.geometry.poses`), mate ids (``peg_in_block_hole``). Units: metres, radians; poses
are world-frame 4×4 transforms given as lists of four rows.

The table of ``docs/predicates.md`` is generated from :data:`PREDICATES`.

To keep the geometry wall (it imports no other iras package but ``errors`` and ``types``)
the spec class is local; the registry reads only its ``func``, ``args`` and ``doc``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from iras.errors import InvalidValue
from iras.geometry.cell import load_cell
from iras.geometry.grasp_sets import fixture_grasps as _fixture_grasps
from iras.geometry.grasp_sets import fixture_pose_for
from iras.geometry.grasp_sets import mate_grasps as _mate_grasps
from iras.geometry.grasps import grasp_by_id, grasps
from iras.geometry.grasps import pickup_grasps as _pickup_grasps
from iras.geometry.mates import mated_pose
from iras.geometry.parts import load_part, load_parts
from iras.geometry.poses import pose_entry, poses_equal, register_pose, resolve_pose
from iras.geometry.stable_poses import (
    canonicalize,
    classify_orientation,
    part_symmetries,
    placement_transform,
    pose_class,
    stable_pose_classes,
)
from iras.geometry.transforms import matrix_rows


@dataclass(frozen=True)
class GeometryPredicate:
    """One predicate: the function, its Prolog signature with modes, one sentence."""

    func: Callable[..., Any]
    args: tuple[str, ...]
    doc: str


def _name(value: Any, what: str) -> str:
    if not isinstance(value, str) or not value:
        raise InvalidValue(what, value, "must be an atom")
    return value


def _pairs(pairs: Any) -> list[tuple[str, str]]:
    """Contact face pairs from Prolog: a list of ``PartFace-FixtureFace`` (2-tuples)."""
    if not isinstance(pairs, (list, tuple)):
        raise InvalidValue("contact face pairs", pairs, "must be a list of PartFace-FixtureFace")
    out = []
    for p in pairs:
        if (
            isinstance(p, (tuple, list))
            and len(p) == 2
            and all(isinstance(x, str) and x for x in p)
        ):
            out.append((p[0], p[1]))
        else:
            raise InvalidValue("contact face pair", p, "must be PartFace-FixtureFace (atoms)")
    return out


def _part_of_pose(pose: Any, classes: Sequence[str] = ()) -> tuple[Any, str | None]:
    """The matrix of ``pose`` and the part it belongs to (from the pose table, or from the
    class names ``<part>_<face>``)."""
    T, part = resolve_pose(pose)
    if part is None:
        for name, model in load_parts().items():
            if any(c in {k.name for k in stable_pose_classes(model)} for c in classes):
                part = name
                break
    return T, part


def pose_classes(part: str) -> list[str]:
    """Names of the stable pose classes of ``part``, most probable first."""
    return [c.name for c in stable_pose_classes(load_part(_name(part, "part")))]


def pose_class_probabilities(part: str) -> list[tuple[str, float]]:
    """``Class-Probability`` pairs of ``part``."""
    return [
        (c.name, float(c.probability)) for c in stable_pose_classes(load_part(_name(part, "part")))
    ]


def part_grasps(part: str) -> list[str]:
    """Ids of every grasp of ``part`` (free of the part itself), in id order."""
    return [g.id for g in grasps(load_part(_name(part, "part")))]


def pickup_grasps(part: str, cls: str) -> list[str]:
    """Ids of the grasps of ``part`` free of the table and the part in pose class ``cls``."""
    model = load_part(_name(part, "part"))
    return [g.id for g in _pickup_grasps(model, pose_class(model, _name(cls, "pose class")))]


def fixture_poses(part: str, fixture: str, pairs: Any) -> list[Any]:
    """``[PTm, FTm, Wo]`` of Fig. 5: pose ids of the placement (jaws open) and fixtured
    (jaws closed) poses and the part's width between the jaws (m)."""
    part, fixture = _name(part, "part"), _name(fixture, "fixture")
    fp = fixture_pose_for(part, fixture, _pairs(pairs))
    key = (part, fixture, fp.pairs)
    ptm = register_pose(
        fp.T_world_placed,
        part=part,
        kind="placed",
        prefix=f"tm_{part}_{fixture}",
        key=("placed", *key),
    )
    ftm = register_pose(
        fp.T_world_fixtured,
        part=part,
        kind="fixtured",
        prefix=f"ftm_{part}_{fixture}",
        key=("fixtured", *key),
    )
    return [ptm, ftm, float(fp.width)]


def fixture_grasps(part: str, fixture: str, pairs: Any) -> list[str]:
    """OkGrasps of Fig. 5: ids of the grasps free of the table and the fixture at PTm (jaws
    open) and at FTm (jaws closed)."""
    return [
        g.id for g in _fixture_grasps(_name(part, "part"), _name(fixture, "fixture"), _pairs(pairs))
    ]


def mate_grasps(part: str, mate: str, fixture: str, pairs: Any) -> list[str]:
    """Ids of the grasps of the held ``part`` free of its partner in ``mate``; with
    ``fixture`` not ``none`` the partner is fixtured there with ``pairs`` and the fixture and
    table are checked too."""
    part, mate = _name(part, "part"), _name(mate, "mate")
    m = mated_pose(mate)
    if m.mate.part != part:
        raise InvalidValue("mate", mate, f"is a mate of {m.mate.part}, not of {part}")
    if _name(fixture, "fixture") == "none":
        return [g.id for g in _mate_grasps(part, mate)]
    return [g.id for g in _mate_grasps(part, mate, fixture, _pairs(pairs))]


def mate_transform(mate: str) -> list[list[float]]:
    """MateTM: the held part's pose in the other part's frame (4 rows)."""
    return matrix_rows(mated_pose(_name(mate, "mate")).T_other_part)


def mate_vector(mate: str) -> list[float]:
    """The insertion direction (unit, the other part's frame)."""
    return [float(x) for x in mated_pose(_name(mate, "mate")).insertion]


def approach_point(fixture: str) -> list[float]:
    """The world point ``[x, y, z]`` (m) above ``fixture`` from which the gripper approaches."""
    return [float(x) for x in load_cell().fixture(_name(fixture, "fixture")).approach_point_world]


def in_pose_class(pose: Any, classes: Any) -> bool:
    """True when ``pose`` (a pose id or 4 rows) has the orientation of one of the stable
    pose ``classes`` (its part's down direction within ``POSE_CLASS_ANGLE_TOL`` of the
    class's contact normal, up to symmetry); where it stands (table, base plate) is not
    checked."""
    if not isinstance(classes, (list, tuple)) or not all(isinstance(c, str) for c in classes):
        raise InvalidValue("pose classes", classes, "must be a list of class names")
    T, part = _part_of_pose(pose, classes)
    if part is None:
        return False
    found = classify_orientation(load_part(part), T[:3, :3])
    return found is not None and found[0].name in classes


def pose_class_of(part: str, pose: Any) -> str:
    """The stable pose class of ``part`` at ``pose`` (a pose id or 4 rows); raises when it
    rests on no stable face."""
    T, _ = resolve_pose(pose)
    return canonicalize(load_part(_name(part, "part")), T)[0].name


def same_pose(pose_a: Any, pose_b: Any) -> bool:
    """True when two poses (ids or 4 rows) agree within the same-pose tolerances, allowing
    a symmetry of their part when the pose table knows it."""
    Ta, pa = resolve_pose(pose_a)
    Tb, pb = resolve_pose(pose_b)
    part = pa or pb
    if pa and pb and pa != pb:
        return False
    if part is None:
        return poses_equal(Ta, Tb)
    model = load_part(part)
    return poses_equal(Ta, Tb, part_symmetries(model), model.center_mass)


def pose_matrix(pose: str) -> list[list[float]]:
    """The 4×4 world pose of pose id ``pose`` (4 rows)."""
    return matrix_rows(pose_entry(_name(pose, "pose id")).T_world_part)


def placement_pose(part: str, cls: str, x: Any, y: Any, theta: Any) -> str:
    """Register the placement (class, x, y, θ) of ``part`` (m, rad) and return its pose id:
    ``T_world_part = Trans(x, y, 0) · Rz(θ) · T_table_part`` (centre of mass above (x, y))."""
    vals = []
    for label, v in (("x", x), ("y", y), ("theta", theta)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InvalidValue(f"placement {label}", v, "must be a finite number")
        vals.append(float(v))
    model = load_part(_name(part, "part"))
    c = pose_class(model, _name(cls, "pose class"))
    T = placement_transform(c, vals[2], vals[:2])
    return register_pose(
        T,
        part=model.name,
        kind="placed",
        prefix=f"pos_{model.name}",
        key=("placement", model.name, c.name, *(round(v, 12) for v in vals)),
    )


def grasp_info(part: str, grasp: str) -> dict[str, Any]:
    """Grasp ``grasp`` of ``part`` as a dict: ``t_part_tcp`` (4 rows), ``width`` (m),
    ``approach`` (unit, part frame), ``feature``."""
    g = grasp_by_id(load_part(_name(part, "part")), _name(grasp, "grasp id"))
    return {
        "t_part_tcp": matrix_rows(g.T_part_tcp),
        "width": float(g.width),
        "approach": [float(v) for v in g.approach],
        "feature": g.feature,
    }


def cell_database(key: str) -> list[list[Any]]:
    """Rows of the cell database (``iras/data/cell.json``) that the task planner's cell
    knowledge is generated from: ``areas`` ``[Area, Purpose, Capacity]``, ``instances``
    ``[Instance, Model]``, ``approach_distances`` ``[Kind, Metres]``."""
    cell = load_cell()
    k = _name(key, "cell database key")
    if k == "areas":
        return [[a.name, a.purpose, a.capacity] for a in cell.areas.values()]
    if k == "instances":
        return [[i, m] for i, m in cell.instances.items()]
    if k == "approach_distances":
        return [[kind, float(d)] for kind, d in cell.approach_distances.items()]
    raise InvalidValue("cell database key", k, "use areas, instances or approach_distances")


def _spec(func, args, doc):
    return GeometryPredicate(func, tuple(args), doc)


PREDICATES = {
    "cell_database": _spec(
        cell_database,
        ("+Key:atom", "-Rows:list"),
        "Rows of the cell database (cell.json) for Key: areas, instances, approach_distances.",
    ),
    "pose_classes": _spec(
        pose_classes,
        ("+Part:atom", "-Classes:list"),
        "Classes are the stable pose class names of Part, most probable first.",
    ),
    "pose_class_probabilities": _spec(
        pose_class_probabilities,
        ("+Part:atom", "-Pairs:list"),
        "Pairs are Class-Probability for each stable pose class of Part (they sum to 1).",
    ),
    "part_grasps": _spec(
        part_grasps,
        ("+Part:atom", "-Grasps:list"),
        "Grasps are the ids of every grasp of Part (free of the part).",
    ),
    "pickup_grasps": _spec(
        pickup_grasps,
        ("+Part:atom", "+Class:atom", "-Grasps:list"),
        "Grasps are the grasp ids of Part free of the table and the part "
        "in stable pose class Class (pickup, putdown).",
    ),
    "fixture_poses": _spec(
        fixture_poses,
        ("+Part:atom", "+Fixture:atom", "+Pairs:list", "-PTmFTmWo:list"),
        "[PTm, FTm, Wo]: pose ids of Part set down in Fixture (jaws open) and fixtured (jaws "
        "closed) for the contact face pairs PartFace-FixtureFace (Sec. V), and its width "
        "between the jaws (m).",
    ),
    "fixture_grasps": _spec(
        fixture_grasps,
        ("+Part:atom", "+Fixture:atom", "+Pairs:list", "-OkGrasps:list"),
        "OkGrasps (Fig. 5): grasp ids of Part free of table and fixture at PTm and FTm.",
    ),
    "mate_grasps": _spec(
        mate_grasps,
        ("+Part:atom", "+Mate:atom", "+Fixture:atom", "+Pairs:list", "-Grasps:list"),
        "Grasps are the grasp ids of the held Part free of its partner in Mate; Fixture "
        "`none`: partner alone, otherwise fixtured there with Pairs (fixture, table checked).",
    ),
    "mate_transform": _spec(
        mate_transform,
        ("+Mate:atom", "-MateTm:list"),
        "MateTm: the held part's pose in the other part's frame (4 rows).",
    ),
    "mate_vector": _spec(
        mate_vector,
        ("+Mate:atom", "-Vector:list"),
        "Vector: the unit insertion direction of Mate, other part's frame.",
    ),
    "approach_point": _spec(
        approach_point,
        ("+Fixture:atom", "-Point:list"),
        "Point: world [x, y, z] (m) above Fixture from which the gripper approaches it.",
    ),
    "in_pose_class": _spec(
        in_pose_class,
        ("+Pose", "+Classes:list", "-True:bool"),
        "True when Pose (pose id or 4 rows) has the orientation of one of the stable pose Classes.",
    ),
    "pose_class_of": _spec(
        pose_class_of,
        ("+Part:atom", "+Pose", "-Class:atom"),
        "Class is the stable pose class Part rests in at Pose.",
    ),
    "same_pose": _spec(
        same_pose,
        ("+PoseA", "+PoseB", "-True:bool"),
        "True when the two poses (ids or 4 rows) are the same within the "
        "same-pose tolerances, up to a symmetry of the part.",
    ),
    "pose_matrix": _spec(
        pose_matrix,
        ("+Pose:atom", "-Matrix:list"),
        "Matrix: the world 4x4 pose (4 rows, m) of pose id Pose.",
    ),
    "placement_pose": _spec(
        placement_pose,
        ("+Part:atom", "+Class:atom", "+X:number", "+Y:number", "+Theta:number", "-Pose:atom"),
        "Pose: id of the placement of Part in Class with centre of mass above (X, Y) (m), "
        "turned Theta (rad) about world Z.",
    ),
    "grasp_info": _spec(
        grasp_info,
        ("+Part:atom", "+Grasp:atom", "-Info:dict"),
        "Info: t_part_tcp (4 rows), width (m), approach, feature of a grasp.",
    ),
}

__all__ = ["PREDICATES", "GeometryPredicate"]
