"""The task planner's geometric predicates computed from the part models (interim provider).

``prolog/actions.pl`` asks the geometry for label sets through ``geo/2``, which calls the
geometry layer's registered predicate of the same name first (``pose_classes``,
``pickup_grasps``, ``fixture_poses``, ``fixture_grasps``, ``mate_grasps``, ``approach_point``)
and falls back to the ``model_``-prefixed predicate of this module when that name is not
registered (or does not take these arguments). Both compute from the same models
(``iras/data/parts``, ``iras/data/cell.json``) through :mod:`iras.geometry`: nothing here is a
hard-coded label set.

Units: metres. Poses come back as ids of the geometry's pose table
(:func:`iras.geometry.poses.register_pose`), so that Prolog can use them as labels.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from iras.errors import InvalidValue
from iras.logic.registry import PredicateSpec


def _pairs(pairs: Sequence[Any]) -> list[tuple[str, str]]:
    """Contact face pairs from Prolog (``a-b`` arrives as a 2-tuple)."""
    out = []
    for p in pairs:
        if isinstance(p, (tuple, list)) and len(p) == 2:
            out.append((str(p[0]), str(p[1])))
        else:
            raise InvalidValue("contact face pair", p, "must be PartFace-FixtureFace")
    return out


def model_pose_classes(part: str) -> list[str]:
    """Names of the stable pose classes of ``part``, most probable first."""
    from iras.geometry import load_part, stable_pose_classes

    return [c.name for c in stable_pose_classes(load_part(part))]


def model_pickup_grasps(part: str, pose_class: str) -> list[str]:
    """Ids of the grasps of ``part`` free of the table and the part in ``pose_class``."""
    from iras.geometry import load_part, pickup_grasps

    return [g.id for g in pickup_grasps(load_part(part), pose_class)]


def model_fixture_poses(part: str, fixture: str, pairs: Sequence[Any]) -> list[Any]:
    """``[PTm, FTm, Wo]`` of Fig. 5: placement and fixtured pose ids and the width (m)."""
    from iras.geometry.grasp_sets import fixture_pose_for
    from iras.geometry.poses import register_pose

    fp = fixture_pose_for(part, fixture, _pairs(pairs))
    key = (part, fixture, fp.pairs)
    ptm = register_pose(fp.T_world_placed, part=part, kind="placed",
                        prefix=f"tm_{part}_{fixture}", key=("placed", *key))
    ftm = register_pose(fp.T_world_fixtured, part=part, kind="fixtured",
                        prefix=f"ftm_{part}_{fixture}", key=("fixtured", *key))
    return [ptm, ftm, float(fp.width)]


def model_fixture_grasps(part: str, fixture: str, pairs: Sequence[Any]) -> list[str]:
    """OkGrasps of Fig. 5: grasp ids free of table and fixture at PTm (open) and FTm (closed)."""
    from iras.geometry.grasp_sets import fixture_grasps

    return [g.id for g in fixture_grasps(part, fixture, _pairs(pairs))]


def model_mate_grasps(part: str, mate: str, fixture: str, pairs: Sequence[Any]) -> list[str]:
    """Grasp ids of the held ``part`` free of its partner in ``mate``; with ``fixture`` not
    ``"none"``, the partner is fixtured there with ``pairs`` and the fixture is checked too."""
    from iras.geometry.grasp_sets import mate_grasps

    if fixture == "none":
        return [g.id for g in mate_grasps(part, mate)]
    return [g.id for g in mate_grasps(part, mate, fixture, _pairs(pairs))]


def model_approach_point(fixture: str) -> list[float]:
    """The world point (m) above ``fixture`` from which the gripper approaches it."""
    from iras.geometry.cell import load_cell

    return [float(x) for x in load_cell().fixture(fixture).approach_point_world]


PREDICATES = {
    "model_pose_classes": PredicateSpec(
        model_pose_classes, ("+Part:atom", "-Classes:list"),
        "Planner fallback: stable pose class names of Part, most probable first."),
    "model_pickup_grasps": PredicateSpec(
        model_pickup_grasps, ("+Part:atom", "+Class:atom", "-Grasps:list"),
        "Planner fallback: grasp ids of Part usable for pickup in stable pose class Class."),
    "model_fixture_poses": PredicateSpec(
        model_fixture_poses, ("+Part:atom", "+Fixture:atom", "+Pairs:list", "-PTmFTmWo:list"),
        "Planner fallback: [PTm, FTm, Wo] (pose ids, width m) of Part in Fixture for the "
        "contact face pairs."),
    "model_fixture_grasps": PredicateSpec(
        model_fixture_grasps, ("+Part:atom", "+Fixture:atom", "+Pairs:list", "-OkGrasps:list"),
        "Planner fallback: OkGrasps, grasp ids free of table and fixture at PTm and FTm."),
    "model_mate_grasps": PredicateSpec(
        model_mate_grasps,
        ("+Part:atom", "+Mate:atom", "+Fixture:atom", "+Pairs:list", "-Grasps:list"),
        "Planner fallback: grasp ids of the held Part free of its partner in Mate (Fixture "
        "`none`: partner on the table)."),
    "model_approach_point": PredicateSpec(
        model_approach_point, ("+Fixture:atom", "-Point:list"),
        "Planner fallback: world approach point [x, y, z] (m) above Fixture."),
}
