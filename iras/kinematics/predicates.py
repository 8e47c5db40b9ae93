"""The kinematic constraints Prolog may call (paper Fig. 6): ``reachable`` and
``mate_reachable`` over grasp sets, through the bridge (``iras/logic/prolog/kinematics.pl``).

Registered in :data:`iras.logic.registry.PROVIDERS`. Arguments are plain data:

* a **pose** is a pose id of geometry's pose table (``pos_peg_1``, ``ftm_block_clamp_84147005bf``) or a
  world 4x4 given as four rows (m);
* an **approach** for ``reachable`` is a distance (m) back along the grasp's approach axis, a
  world point ``[x, y, z]`` for the TCP (the fixture's approach point of Fig. 5), or a fixture
  name (its approach point); for ``mate_reachable`` a distance (m) back against the mate's
  insertion direction or a displacement ``[dx, dy, dz]`` in the fixed part's frame;
* **obstacles** is a list of ``[Part, Pose]`` (other parts in the cell) and ``[Fixture,
  Opening]`` (a fixture's jaw opening, m; fixtures are at their maximum opening otherwise);
* **candidates** is a list of grasp ids (the plan's label set) or ``all``.

The scene is the packaged cell (table, pedestal, fixtures) plus the obstacles and, for
``reachable``, the part itself at its pose (the opened gripper must clear it). The arm's
reference configuration is ``Q_READY``. One scene is kept per process and reset on every call
(the bridge calls Python from one thread).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.cell import load_cell
from iras.geometry.grasps import grasp_by_id, grasps
from iras.geometry.mates import mated_pose
from iras.geometry.parts import load_part
from iras.geometry.poses import resolve_pose
from iras.kinematics.collision import CollisionScene
from iras.kinematics.model import Q_READY, default_puma762
from iras.kinematics.reach import ReachResult, mate_reachable, reachable


@dataclass(frozen=True)
class KinematicsPredicate:
    """One predicate: the function, its Prolog signature with modes, one sentence."""

    func: Any
    args: tuple[str, ...]
    doc: str


_lock = threading.Lock()


@cache
def _scene() -> CollisionScene:
    return CollisionScene(default_puma762(), load_cell())


def _name(value: Any, what: str) -> str:
    if not isinstance(value, str) or not value:
        raise InvalidValue(what, value, "must be an atom")
    return value


def _pose(value: Any, what: str) -> tuple[np.ndarray, str | None]:
    """A pose id or four rows (geometry's pose table); raises UnknownName / InvalidValue."""
    del what  # geometry's messages name the pose
    return resolve_pose(value)


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value)


def _vector(value: Any, what: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        v = np.zeros(0)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InvalidValue(what, value, "a finite distance (m) or a 3-vector [x, y, z] (m)")
    return v


def _reset(scene: CollisionScene, obstacles: Any) -> None:
    """Remove every part, open every fixture, then apply the obstacle list."""
    for name in scene.obstacle_names:
        if name.startswith("part/"):
            scene.remove_part(name[len("part/") :])
    if scene.held is not None:
        scene.release()
    cell = scene.cell
    for fx_name, fx in cell.fixtures.items():
        scene.set_fixture_opening(fx_name, fx.model.max_opening)
    if not isinstance(obstacles, (list, tuple)):
        raise InvalidValue("obstacles", obstacles, "a list of [Part, Pose] or [Fixture, Opening]")
    for item in obstacles:
        if not isinstance(item, (list, tuple)) or len(item) != 2:
            raise InvalidValue("obstacle", item, "[Part, Pose] or [Fixture, Opening]")
        name = _name(item[0], "obstacle name")
        if name in cell.fixtures:
            opening = _number(item[1])
            if opening is None:
                raise InvalidValue(f"opening of {name}", item[1], "a number (m)")
            scene.set_fixture_opening(name, opening)
        else:
            T, _ = _pose(item[1], f"pose of obstacle {name}")
            scene.set_part(name, load_part(name).mesh, T)


def _part_of(part: Any, pose_part: str | None, candidates: Any) -> str:
    """The part: given, else the pose's part, else the prefix of a candidate grasp id."""
    if isinstance(part, str) and part not in ("", "auto"):
        return part
    if pose_part:
        return pose_part
    if isinstance(candidates, (list, tuple)) and candidates:
        g = _name(candidates[0], "grasp id")
        head = g.rsplit("_g", 1)[0]
        if head != g:
            return head
    raise InvalidValue("part", part, "name the part (the pose has no part registered)")


def _candidates(model, candidates: Any) -> list:
    if candidates == "all":
        return grasps(model)
    if not isinstance(candidates, (list, tuple)):
        raise InvalidValue("candidate grasps", candidates, "a list of grasp ids or `all`")
    return [grasp_by_id(model, _name(g, "grasp id")) for g in candidates]


def _run_reachable(
    part: Any, candidates: Any, pose: Any, approach: Any, obstacles: Any
) -> ReachResult:
    T, pose_part = _pose(pose, "pose")
    name = _part_of(part, pose_part, candidates)
    model = load_part(name)
    gs = _candidates(model, candidates)
    d = _number(approach)
    if d is not None:
        app: float | np.ndarray = d
    elif isinstance(approach, str):
        app = load_cell().fixture(approach).approach_point_world
    else:
        app = _vector(approach, "approach")
    with _lock:
        scene = _scene()
        _reset(scene, obstacles)
        scene.set_part(name, model.mesh, T)
        return reachable(scene.robot, scene, gs, T, app, q_ref=Q_READY)


def _run_mate(
    mate: Any, candidates: Any, fix_pos: Any, approach: Any, obstacles: Any
) -> ReachResult:
    m = mated_pose(_name(mate, "mate id"))
    held = load_part(m.mate.part)
    T_fixed, _ = _pose(fix_pos, "fixed part pose")
    d = _number(approach)
    if d is not None:
        if not (math.isfinite(d) and d >= 0):
            raise InvalidValue("mate approach distance", d, "must be a finite distance >= 0 m")
        disp = -d * np.asarray(m.insertion, dtype=float)
    else:
        disp = _vector(approach, "mate approach")
    gs = _candidates(held, candidates)
    with _lock:
        scene = _scene()
        _reset(scene, obstacles)
        other = m.mate.other_part
        scene.set_part(other, load_part(other).mesh, T_fixed)
        return mate_reachable(
            scene.robot,
            scene,
            gs,
            T_fixed,
            m.T_other_part,
            disp,
            fixed_name=other,
            held=(held.name, held.mesh),
            q_ref=Q_READY,
        )


def reachable_grasps(
    part: Any, candidates: Any, pose: Any, approach: Any, obstacles: Any
) -> list[str]:
    """Ids of the candidate grasps of ``part`` that satisfy ``reachable`` at ``pose``."""
    return _run_reachable(part, candidates, pose, approach, obstacles).feasible_ids()


def reachable_configs(
    part: Any, candidates: Any, pose: Any, approach: Any, obstacles: Any
) -> list[dict[str, Any]]:
    """The feasible candidates as dicts: grasp, config, q_approach, q_target (rad)."""
    return _run_reachable(part, candidates, pose, approach, obstacles).rows()


def mate_reachable_grasps(
    mate: Any, candidates: Any, fix_pos: Any, approach: Any, obstacles: Any
) -> list[str]:
    """Ids of the candidate grasps of the mate's held part satisfying ``mate_reachable``."""
    return _run_mate(mate, candidates, fix_pos, approach, obstacles).feasible_ids()


def mate_reachable_configs(
    mate: Any, candidates: Any, fix_pos: Any, approach: Any, obstacles: Any
) -> list[dict[str, Any]]:
    """The feasible candidates of ``mate_reachable`` as dicts (see :func:`reachable_configs`)."""
    return _run_mate(mate, candidates, fix_pos, approach, obstacles).rows()


def _spec(func, args, doc):
    return KinematicsPredicate(func, tuple(args), doc)


_REACH_ARGS = ("+Part:atom", "+Candidates", "+Pose", "+Approach", "+Obstacles:list")
_MATE_ARGS = ("+Mate:atom", "+Candidates", "+FixPos", "+Approach", "+Obstacles:list")

PREDICATES = {
    "reachable_grasps": _spec(
        reachable_grasps,
        (*_REACH_ARGS, "-Grasps:list"),
        "Grasps: the Candidates (ids or `all`) of Part (`auto`: the pose's part) the arm "
        "reaches at Pose and at Approach (distance m, world point or fixture) in one "
        "configuration family, within limits, collision-free among Obstacles (Fig. 6 a, b).",
    ),
    "reachable_configs": _spec(
        reachable_configs,
        (*_REACH_ARGS, "-Configs:list"),
        "Configs: for each grasp of reachable_grasps a dict of grasp, config (family name), "
        "q_approach and q_target (rad).",
    ),
    "mate_reachable_grasps": _spec(
        mate_reachable_grasps,
        (*_MATE_ARGS, "-Grasps:list"),
        "Grasps: the Candidates of Mate's held part with which the arm reaches the mated pose "
        "at FixPos and its Approach (distance m against the insertion, or [dx,dy,dz] in the "
        "fixed part's frame), held part included, collision-free (Fig. 6 c).",
    ),
    "mate_reachable_configs": _spec(
        mate_reachable_configs,
        (*_MATE_ARGS, "-Configs:list"),
        "Configs: for each grasp of mate_reachable_grasps a dict of grasp, config, "
        "q_approach and q_target (rad).",
    ),
}

__all__ = [
    "PREDICATES",
    "KinematicsPredicate",
    "mate_reachable_configs",
    "mate_reachable_grasps",
    "reachable_configs",
    "reachable_grasps",
]
