"""The grasps usable in the fixture and in a mate: ``OkGrasps`` of Fig. 5 and the grasps of
a held part that stay free of the part it is mated with.

Both start from the part's grasps (:func:`iras.geometry.grasps.grasps`), which are already
free of the part itself, and keep those whose gripper (grown and swept along the approach)
is also free of the table and the fixture or the other part.

A rect mate has several physically equivalent mated configurations
(:func:`iras.geometry.mates.mate_alternatives`): a grasp free in any of them serves the mate
(:func:`mate_grasps`), and :func:`mate_pose_for_grasp` / :func:`mate_poses_for_grasp` give
the configuration(s) in which a grasp is free, so that execution puts the part where that
grasp fits. A round mate has one configuration, its declared one.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from iras.geometry.cell import FixtureInstance, load_cell
from iras.geometry.collision import part_collider
from iras.geometry.fixture_pose import FixturePose, solve_fixture_pose
from iras.geometry.grasps import Grasp, grasp_is_free, grasps
from iras.geometry.mates import MatedPose, mate_alternatives, mated_pose
from iras.geometry.parts import PartModel, load_part


def fixture_boxes_world(fixture: FixtureInstance, opening: float):
    """The fixture's boxes in the world frame with the jaws at ``opening`` (m)."""
    return [(s, fixture.T_world_fixture @ T) for _, s, T in fixture.model.boxes_at(opening)]


def fixture_ok_grasps(part: PartModel, pose: FixturePose) -> list[Grasp]:
    """Grasps free of the table and the fixture when the part is set down (jaws open, pose
    PTm), when the jaws have closed and the gripper lets go where it set the part down (the
    clamp moves the part to FTm, not the gripper: gripper at the PTm grasp, jaws closed), and
    when it is fixtured (jaws closed on it, pose FTm): the robot places the part and lets go
    after clamping, and picks it up again from the fixtured pose."""
    fixture = load_cell().fixture(pose.fixture)
    open_boxes = fixture_boxes_world(fixture, pose.open_opening)
    closed_boxes = fixture_boxes_world(fixture, pose.width)
    return [
        g
        for g in grasps(part)
        if grasp_is_free(g, pose.T_world_placed, boxes=open_boxes)
        and grasp_is_free(g, pose.T_world_placed, boxes=closed_boxes)
        and grasp_is_free(g, pose.T_world_fixtured, boxes=closed_boxes)
    ]


# The caches below are keyed by the loaded part models (``PartModel`` is hashed by identity,
# and load_part gives a new model when the part file changes), not by part names alone: an
# edited part file, or another data folder's part of the same name, is never answered from
# a stale entry.


@functools.lru_cache(maxsize=64)
def _fixture_pose(
    part: PartModel, fixture_name: str, pairs: tuple[tuple[str, str], ...]
) -> FixturePose:
    return solve_fixture_pose(part, load_cell().fixture(fixture_name), pairs, check_contact=True)


def fixture_pose_for(
    part_name: str, fixture_name: str, pairs: Sequence[tuple[str, str]]
) -> FixturePose:
    """The (cached) fixture pose of a part for contact pairs given by face ids (part faces may
    be given bare, ``"bottom"``, or prefixed, ``"block_bottom"``); each pair's faces must
    overlap by :data:`~iras.geometry.tolerances.MIN_FIXTURE_CONTACT_AREA`
    (``check_contact`` of :func:`~iras.geometry.fixture_pose.solve_fixture_pose`).

    Raises:
        FixturePoseError: no pose for the pairs (its subclass ``InsufficientContact`` when
            a pair's faces overlap too little, naming the pair and the area).
    """
    part = load_part(part_name)
    norm = tuple((part.face(a).id, str(b)) for a, b in pairs)
    return _fixture_pose(part, fixture_name, norm)


@functools.lru_cache(maxsize=64)
def _fixture_grasp_ids(
    part: PartModel, fixture_name: str, pairs: tuple[tuple[str, str], ...]
) -> tuple[str, ...]:
    pose = _fixture_pose(part, fixture_name, pairs)
    return tuple(g.id for g in fixture_ok_grasps(part, pose))


def fixture_grasps(
    part_name: str, fixture_name: str, pairs: Sequence[tuple[str, str]]
) -> list[Grasp]:
    """OkGrasps of Fig. 5 for ``part`` in ``fixture`` with the contact ``pairs`` (cached)."""
    pose = fixture_pose_for(part_name, fixture_name, pairs)
    ids = set(_fixture_grasp_ids(load_part(part_name), fixture_name, pose.pairs))
    return [g for g in grasps(load_part(part_name)) if g.id in ids]


def mate_ok_grasps(
    part: PartModel, mate: MatedPose, fixture_pose: FixturePose | None = None
) -> list[Grasp]:
    """Grasps of the held ``part`` free of the other part in the mated configuration.

    With ``fixture_pose`` (the other part fixtured), the gripper must also stay free of the
    fixture (jaws closed on the other part) and the table.
    """
    other = load_part(mate.mate.other_part)
    collider = part_collider(other)
    if fixture_pose is None:
        T_world_other = np.eye(4)  # the other part's frame serves as the world
        T_world_part = mate.T_other_part
        boxes: list = []
        table = False
    else:
        T_world_other = fixture_pose.T_world_fixtured
        T_world_part = T_world_other @ mate.T_other_part
        fixture = load_cell().fixture(fixture_pose.fixture)
        boxes = fixture_boxes_world(fixture, fixture_pose.width)
        table = True
    return [
        g
        for g in grasps(part)
        if grasp_is_free(
            g, T_world_part, table=table, boxes=boxes, parts=[(collider, T_world_other)]
        )
    ]


def _mate_grasp_ids(
    part_name: str,
    mate_id: str,
    fixture_name: str | None,
    pairs: tuple[tuple[str, str], ...] | None,
    alternative: int = 0,
) -> tuple[str, ...]:
    """Ids of the grasps free in the ``alternative``-th configuration of
    :func:`mate_alternatives` (0: the declared one, :func:`mated_pose`); cached per the
    models of the held part and its partner."""
    part = load_part(part_name)
    mate = part.mates.get(mate_id)
    other = load_part(mate.other_part) if mate is not None else None
    return _mate_grasp_ids_of(part, other, mate_id, fixture_name, pairs, alternative)


@functools.lru_cache(maxsize=64)
def _mate_grasp_ids_of(
    part: PartModel,
    _other: PartModel | None,
    mate_id: str,
    fixture_name: str | None,
    pairs: tuple[tuple[str, str], ...] | None,
    alternative: int,
) -> tuple[str, ...]:
    mate = mated_pose(mate_id) if alternative == 0 else mate_alternatives(mate_id)[alternative]
    fp = None
    if fixture_name is not None:
        fp = fixture_pose_for(mate.mate.other_part, fixture_name, pairs or ())
    return tuple(g.id for g in mate_ok_grasps(part, mate, fp))


def _key_pairs(
    mate: MatedPose, fixture_name: str | None, pairs: Sequence[tuple[str, str]] | None
) -> tuple[tuple[str, str], ...] | None:
    if fixture_name is None:
        return None
    return fixture_pose_for(mate.mate.other_part, fixture_name, pairs or ()).pairs


def mate_grasp_alternatives(
    part_name: str,
    mate_id: str,
    fixture_name: str | None = None,
    pairs: Sequence[tuple[str, str]] | None = None,
) -> dict[str, tuple[int, ...]]:
    """For each grasp of ``part`` free of its mate partner in some configuration of mate
    ``mate_id`` (:func:`mate_alternatives`; cached): the indices of the configurations in
    which it is free, in that order (0 is the declared one), in the part's grasp order.
    With a fixture and contact pairs, the partner is fixtured and the fixture is checked
    too."""
    mate = mated_pose(mate_id)
    key_pairs = _key_pairs(mate, fixture_name, pairs)
    free: dict[str, list[int]] = {}
    for k in range(len(mate.symmetry_angles)):
        for gid in _mate_grasp_ids(part_name, mate_id, fixture_name, key_pairs, k):
            free.setdefault(gid, []).append(k)
    return {g.id: tuple(free[g.id]) for g in grasps(load_part(part_name)) if g.id in free}


def mate_grasps(
    part_name: str,
    mate_id: str,
    fixture_name: str | None = None,
    pairs: Sequence[tuple[str, str]] | None = None,
    alternatives: bool = True,
) -> list[Grasp]:
    """Grasps of ``part`` free of its mate partner for mate ``mate_id`` (cached); with a
    fixture and contact pairs, the partner is fixtured and the fixture is checked too.

    With ``alternatives`` (the default) a grasp free in any of the mate's physically
    equivalent configurations counts (a rect mate's :func:`mate_alternatives`; a round mate
    has only its declared one); without, only the declared configuration is checked."""
    if alternatives:
        ids = set(mate_grasp_alternatives(part_name, mate_id, fixture_name, pairs))
    else:
        key_pairs = _key_pairs(mated_pose(mate_id), fixture_name, pairs)
        ids = set(_mate_grasp_ids(part_name, mate_id, fixture_name, key_pairs))
    return [g for g in grasps(load_part(part_name)) if g.id in ids]


def mate_poses_for_grasp(
    mate_id: str,
    grasp_id: str,
    fixture_name: str | None = None,
    pairs: Sequence[tuple[str, str]] | None = None,
) -> list[MatedPose]:
    """The configurations of mate ``mate_id`` (:func:`mate_alternatives`, in that order) in
    which grasp ``grasp_id`` of the held part is free of the partner (and of the fixture,
    with ``fixture_name`` and ``pairs``); the declared one alone when it is free in none
    (a round mate: always the declared one)."""
    alts = mate_alternatives(mate_id)
    if len(alts) == 1:
        return alts
    found = mate_grasp_alternatives(alts[0].mate.part, mate_id, fixture_name, pairs)
    return [alts[k] for k in found.get(grasp_id, (0,))]


def mate_pose_for_grasp(
    mate_id: str,
    grasp_id: str,
    fixture_name: str | None = None,
    pairs: Sequence[tuple[str, str]] | None = None,
) -> MatedPose:
    """The first configuration of mate ``mate_id`` in which grasp ``grasp_id`` is free
    (:func:`mate_poses_for_grasp`): the ``MatedPose`` (and its ``T_other_part``) that
    execution uses with that grasp."""
    return mate_poses_for_grasp(mate_id, grasp_id, fixture_name, pairs)[0]
