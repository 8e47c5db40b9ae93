"""Success read from the goal: the simulator judges each goal condition against its own truth.

:func:`judge_goal` takes a plan's goal (:attr:`iras.planning.Plan.goal`, goal fluents as
terms of :mod:`iras.planning.terms`) and the simulated cell, and returns one
:class:`GoalCheck` per condition. Each fluent name/arity has a judge that measures the
simulator's truth (``cell.world``, ``cell.parts``, ``cell.cell``, ``cell.mate_error``), never
what the execution layer believes. Part names are the cell's instances (``peg_a``); their
models (``cell.parts[name].name``, e.g. ``peg2``) give faces, pose classes and symmetries.

Built-in judges:

``assembled/8``: ``assembled(Name, gripper_held_object(P), fixtured_object(B), mate_faces(..),
mate_transform(MateId), mate_vector(..), fixture(F), contact_face_pairs(Pairs))``
    P is mated with B in the world (``world.mated``), the mate error of MateId
    (:meth:`KinematicCell.mate_error`, minimized over P's symmetries) is within
    :data:`~iras.execution.tolerances.FINAL_POSITION_TOL` and
    :data:`~iras.execution.tolerances.FINAL_ANGLE_TOL`, and B is fixtured in F with Pairs as
    ``fixtured/5`` judges it. The error reported is the mate's (``position_mm``,
    ``angle_deg``).
``assembled/6``: ``placed_object(B, Area, Class)`` in place of the fixture arguments
    Mated as above, and B rests in Area in pose class Class as ``placed/4`` judges it.

    The planner never deletes ``assembled``: when another condition of the goal puts B
    somewhere else (``peg_in_block_stored``: ``placed(block, storage_bin, ..)`` after the
    mate in the clamp), the assembled condition judges only the mate; the other condition
    judges where B is. The goal is a conjunction, so the order of the conditions is not read.
``fixtured/5``: ``fixtured(Object, Fixture, Pairs, Pos, FPos)``
    Object is the part in Fixture (``world.fixture_part``), the fixture is clamped, and
    Object's pose is the fixtured pose FTm the geometry solves for Pairs
    (:func:`iras.geometry.grasp_sets.fixture_pose_for`; for a cell model whose fixture is not
    the shipped one, :func:`iras.geometry.fixture_pose.solve_fixture_pose` on the cell's own),
    over the part's symmetries: orientation within :data:`FIXTURED_ANGLE_TOL`, centre of mass
    within :data:`FIXTURED_POSITION_TOL` across the directions the contact faces fix (their
    normals) and within :data:`FIXTURED_SLIDE_TOL` along the direction they leave free (the
    jaws: the clamp keeps a part's place along them). The pose labels Pos, FPos are not read.
``placed/4``: ``placed(Object, Area, PoseClass, Pose)``
    Object rests free: not held, not in a fixture, not mated into another part (a part that
    carries a mated part still rests), not below the table top; its centre of mass (the point
    :meth:`KinematicCell.place` puts above ``x, y``) lies in Area's rectangle; its resting pose
    class (:func:`resting_class`) is PoseClass. The pose label Pose is not read.

Any other fluent is judged by ``judges["name/arity"]``, a callable ``(term, cell) ->
GoalCheck`` (an entry there also replaces the built-in judge of its name/arity); a fluent with
no judge is not satisfied (``"no judge for name/arity: ..."``).

Plan variables are strings like atoms (``placed(block, storage_bin, block_bottom, _)`` has
the pose ``goal_var_1``). Given the plan's ``variables`` (variable -> label set, None for any
value), a pose class or area argument that is a variable stands for its label set.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from iras.errors import IrasError
from iras.execution.tolerances import FINAL_ANGLE_TOL, FINAL_POSITION_TOL
from iras.harness.alike import atoms, interchangeable, rename, rename_all, renamings
from iras.planning.terms import LIST, Term, to_text

if TYPE_CHECKING:
    from iras.geometry.cell import FixtureInstance
    from iras.geometry.parts import PartModel
    from iras.sim.cell import KinematicCell
    from iras.sim.world import WorldState
    from iras.types import Mat4

#: A fixtured part's centre of mass is within this of FTm's across the directions its contact
#: faces fix, i.e. along the fixture faces' normals (m).
FIXTURED_POSITION_TOL = 0.001
#: ... and within this of FTm's along the direction the contact faces leave free (the jaws): the
#: clamp keeps the place along the jaws the part was set down at (m).
FIXTURED_SLIDE_TOL = 0.005
#: A fixtured part's orientation is within this of FTm's (rad).
FIXTURED_ANGLE_TOL = math.radians(1.0)
#: A part whose lowest point is further below the table top than this does not rest on the
#: table (it fell off, or sank into it) (m).
PLACED_BELOW_TABLE_TOL = 0.001

#: The fluents judged without a user judge.
BUILTIN_FLUENTS = ("assembled/8", "assembled/6", "fixtured/5", "placed/4")


@dataclass(frozen=True)
class GoalCheck:
    """The verdict on one goal condition.

    Attributes:
        condition: the condition's text as Prolog prints it (:func:`iras.planning.terms.to_text`).
        ok: True when the simulator's world state satisfies it.
        error: the measured error where there is one, e.g. ``{"position_mm", "angle_deg"}``.
        detail: why it is not satisfied, or what was measured.
    """

    condition: str
    ok: bool
    error: dict[str, float] | None = None
    detail: str = ""

    def to_json(self) -> dict[str, Any]:
        """``{"condition", "ok", "error", "detail"}``."""
        return {
            "condition": self.condition,
            "ok": self.ok,
            "error": None if self.error is None else dict(self.error),
            "detail": self.detail,
        }


#: A judge of one fluent: ``(term, cell) -> GoalCheck``.
Judge = Callable[[Term, "KinematicCell"], GoalCheck]


class _Malformed(ValueError):
    """A goal term without the shape its judge reads."""


# -- terms ------------------------------------------------------------------------------------
def fluent_key(term: Term) -> str | None:
    """``"name/arity"`` of a fluent term, or None when the term is no fluent (a number, a
    list)."""
    if isinstance(term, tuple) and term and isinstance(term[0], str) and term[0] != LIST:
        return f"{term[0]}/{len(term) - 1}"
    if isinstance(term, str) and term != LIST:
        return f"{term}/0"
    return None


def _unwrap(term: Term, functor: str, n: int = 1) -> tuple[Term, ...]:
    """The ``n`` arguments of ``functor(...)``."""
    if not (isinstance(term, tuple) and len(term) == n + 1 and term[0] == functor):
        raise _Malformed(f"expected {functor}/{n}, got {to_text(term)}")
    return term[1:]


def _atom(term: Term, what: str) -> str:
    if not isinstance(term, str) or term == LIST:
        raise _Malformed(f"{what} must be an atom, got {to_text(term)}")
    return term


def _pairs(term: Term) -> tuple[tuple[str, str], ...]:
    """Contact face pairs ``[a-b, ...]`` as ``((a, b), ...)``."""
    if not (isinstance(term, tuple) and term and term[0] == LIST):
        raise _Malformed(f"contact face pairs must be a list, got {to_text(term)}")
    out = []
    for p in term[1:]:
        a, b = _unwrap(p, "-", 2)
        out.append((_atom(a, "a part face"), _atom(b, "a fixture face")))
    return tuple(out)


def _allowed(value: Term, variables: Mapping[str, Any] | None) -> tuple[str, ...] | None:
    """The values a goal argument stands for: itself, or a plan variable's label set (None:
    any value)."""
    if variables is not None and isinstance(value, str) and value in variables:
        labels = variables[value]
        return None if labels is None else tuple(str(x) for x in labels)
    return (str(value),)


def _location(cond: Term, obj: str) -> tuple[str, ...] | None:
    """Where goal condition ``cond`` puts part ``obj``: ``("fixture", F)`` or ``("area", A,
    Class)``; None when it does not say."""
    key = fluent_key(cond)
    try:
        if key == "placed/4" and cond[1] == obj:
            return ("area", str(cond[2]), str(cond[3]))
        if key == "fixtured/5" and cond[1] == obj:
            return ("fixture", str(cond[2]))
        if key == "assembled/8" and _unwrap(cond[3], "fixtured_object") == (obj,):
            return ("fixture", str(_unwrap(cond[7], "fixture")[0]))
        if key == "assembled/6":
            base, area, cls = _unwrap(cond[3], "placed_object", 3)
            if base == obj:
                return ("area", str(area), str(cls))
    except _Malformed:
        return None
    return None


def _elsewhere(goal: Sequence[Term], term: Term, obj: str, here: tuple[str, ...]) -> Term | None:
    """Another condition of ``goal`` that puts ``obj`` somewhere other than ``here``."""
    for c in goal:
        if c is term or c == term:
            continue
        loc = _location(c, obj)
        if loc is not None and loc != here:
            return c
    return None


# -- measurements ------------------------------------------------------------------------------
def resting_class(cell: KinematicCell, part: str, world: WorldState | None = None) -> str | None:
    """The stable pose class ``part`` rests in: the simulator's ``world.resting_class`` (it
    records one for every part lying free on the table, one carrying a mated part included),
    else the class whose contact face points down in its pose
    (:func:`iras.geometry.stable_poses.classify_orientation`), None when no face does."""
    from iras.geometry.stable_poses import classify_orientation

    w = cell.world if world is None else world
    cls = w.resting_class.get(part)
    if cls is not None:
        return str(cls)
    found = classify_orientation(cell.parts[part], w.T_world_part[part][:3, :3])
    return None if found is None else found[0].name


def _symmetric_angle(part: PartModel, R_act: np.ndarray, R_exp: np.ndarray) -> float:
    """The rotation (rad) between two orientations of ``part``, over its symmetries."""
    from iras.geometry.stable_poses import part_symmetries
    from iras.geometry.transforms import rotation_angle

    syms = part_symmetries(part) or (np.eye(3),)
    return min(rotation_angle(R_exp.T @ R_act @ S.T) for S in syms)


def _fixtured_pose(part: PartModel, fx: FixtureInstance, pairs) -> Mat4:
    """FTm of ``part`` in ``fx`` for the contact ``pairs``."""
    from iras.geometry import load_cell
    from iras.geometry.fixture_pose import solve_fixture_pose
    from iras.geometry.grasp_sets import fixture_pose_for

    norm = tuple((part.face(a).id, str(b)) for a, b in pairs)
    if load_cell().fixtures.get(fx.name) is fx:  # the shipped cell's fixture: cached
        return np.asarray(fixture_pose_for(part.name, fx.name, norm).T_world_fixtured)
    return np.asarray(solve_fixture_pose(part, fx, norm).T_world_fixtured)


def _mate(
    cell: KinematicCell, w: WorldState, held: str, base: str, mate_id: str
) -> tuple[list[str], dict[str, float] | None, str]:
    """(problems, error, what was measured) of ``held`` mated with ``base`` by ``mate_id``."""
    for n in (held, base):
        if n not in cell.parts:
            return [f"no part {n} in the cell ({', '.join(cell.parts)})"], None, ""
    problems = []
    partner = w.mated.get(held)
    if partner != base:
        also = f" (it is mated with {partner})" if partner is not None else ""
        problems.append(f"{held} is not mated with {base}{also}")
    try:
        pe, ae = cell.mate_error(held, base, mate_id)
    except IrasError as e:
        problems.append(f"no mate error for {mate_id}: {e}")
        return problems, None, ""
    error = {"position_mm": round(pe * 1e3, 4), "angle_deg": round(math.degrees(ae), 4)}
    measured = f"mate error {pe * 1e3:.2f} mm, {math.degrees(ae):.2f} deg"
    if not (pe <= FINAL_POSITION_TOL and ae <= FINAL_ANGLE_TOL):
        problems.append(
            f"{measured} beyond tolerance ({FINAL_POSITION_TOL * 1e3:g} mm, "
            f"{math.degrees(FINAL_ANGLE_TOL):g} deg)"
        )
    return problems, error, f"{held} mated with {base}, {measured}"


def _fixture(
    cell: KinematicCell, w: WorldState, obj: str, fixture: str, pairs
) -> tuple[list[str], dict[str, float] | None, str]:
    """(problems, error, what was measured) of ``obj`` fixtured in ``fixture`` with ``pairs``."""
    from iras.sim.resting import com_world

    if obj not in cell.parts:
        return [f"no part {obj} in the cell ({', '.join(cell.parts)})"], None, ""
    try:
        fx = cell.cell.fixture(fixture)
    except IrasError as e:
        return [str(e)], None, ""
    inside = w.fixture_part.get(fixture)
    if inside != obj:
        why = f"{obj} is not in the {fixture}"
        if inside is not None:
            why += f" (it holds {inside})"
        if w.held == obj:
            why += f"; {obj} is held"
        elif (other := w.fixture_of(obj)) is not None:
            why += f"; {obj} is in the {other}"
        return [why], None, ""
    problems = []
    if not w.clamped.get(fixture, False):
        problems.append(f"the {fixture} is not clamped")
    part = cell.parts[obj]
    try:
        T_exp = _fixtured_pose(part, fx, pairs)
    except IrasError as e:
        problems.append(f"no fixtured pose of {obj} for {list(pairs)}: {e}")
        return problems, None, ""
    T_act = np.asarray(w.T_world_part[obj])
    d = com_world(part, T_act) - com_world(part, T_exp)
    normals = []
    for _, b in pairs:
        try:
            normals.append(fx.T_world_fixture[:3, :3] @ fx.model.face(b).normal)
        except IrasError as e:
            problems.append(str(e))
            return problems, None, ""
    free = np.cross(normals[0], normals[1]) if len(normals) == 2 else np.zeros(3)
    if np.linalg.norm(free) > 1e-9:
        free = free / np.linalg.norm(free)
        along = float(d @ free)
        across = float(np.linalg.norm(d - along * free))
    else:
        along, across = 0.0, float(np.linalg.norm(d))
    angle = _symmetric_angle(part, T_act[:3, :3], T_exp[:3, :3])
    error = {  # no "position_mm": that key is the mate's (the episode's final error)
        "across_mm": round(across * 1e3, 4),
        "along_jaws_mm": round(abs(along) * 1e3, 4),
        "angle_deg": round(math.degrees(angle), 4),
    }
    measured = (
        f"{obj} {'clamped' if not problems else 'lying'} in the {fixture}, "
        f"{across * 1e3:.2f} mm across and {abs(along) * 1e3:.2f} mm along the jaws, "
        f"{math.degrees(angle):.2f} deg from its fixtured pose"
    )
    if across > FIXTURED_POSITION_TOL or abs(along) > FIXTURED_SLIDE_TOL:
        problems.append(
            f"{obj} is {across * 1e3:.2f} mm across and {abs(along) * 1e3:.2f} mm along the "
            f"jaws from its fixtured pose for {list(pairs)} (tolerance "
            f"{FIXTURED_POSITION_TOL * 1e3:g} mm, {FIXTURED_SLIDE_TOL * 1e3:g} mm)"
        )
    if angle > FIXTURED_ANGLE_TOL:
        problems.append(
            f"{obj} is turned {math.degrees(angle):.2f} deg from its fixtured pose for "
            f"{list(pairs)} (tolerance {math.degrees(FIXTURED_ANGLE_TOL):g} deg)"
        )
    return problems, error, measured


def _placed(
    cell: KinematicCell,
    w: WorldState,
    obj: str,
    area: Term,
    cls: Term,
    variables: Mapping[str, Any] | None,
) -> tuple[list[str], dict[str, float] | None, str]:
    """(problems, error, what was measured) of ``obj`` resting in ``area`` in class ``cls``."""
    from iras.geometry.errors import UnknownName
    from iras.sim.resting import com_world, lowest_z

    if obj not in cell.parts:
        return [f"no part {obj} in the cell ({', '.join(cell.parts)})"], None, ""
    part = cell.parts[obj]
    T = np.asarray(w.T_world_part[obj])
    problems = []
    if w.held == obj:
        problems.append(f"{obj} is held by the gripper")
    if (fx := w.fixture_of(obj)) is not None:
        problems.append(f"{obj} is in the {fx}")
    if obj in w.mated:
        problems.append(f"{obj} is mated into {w.mated[obj]}")
    low = lowest_z(part, T)
    if low < -PLACED_BELOW_TABLE_TOL:
        problems.append(f"{obj} reaches {-low * 1e3:.1f} mm below the table top (off the table)")
    free = not problems  # it rests on the table (or on a part): its class means something
    c = com_world(part, T)
    error = None
    areas = _allowed(area, variables)
    if areas is not None:
        outside = []
        for name in areas:
            try:
                a = cell.cell.area(name)
            except UnknownName:
                continue
            dx = max(a.x_min - c[0], 0.0, c[0] - a.x_max)
            dy = max(a.y_min - c[1], 0.0, c[1] - a.y_max)
            outside.append((math.hypot(dx, dy), name))
        if not outside:
            problems.append(
                f"no area {' or '.join(areas)} in the cell ({', '.join(cell.cell.areas)})"
            )
        else:
            dist, name = min(outside)
            error = {"outside_mm": round(dist * 1e3, 4)}
            if dist > 0.0:
                problems.append(
                    f"the centre of mass of {obj}, ({c[0]:.4f}, {c[1]:.4f}) m, is "
                    f"{dist * 1e3:.1f} mm outside {name}"
                )
    rest = None
    if free:
        rest = resting_class(cell, obj, w)
        classes = _allowed(cls, variables)
        if rest is None:
            problems.append(f"{obj} rests on no stable face")
        elif classes is not None and rest not in classes:
            problems.append(f"{obj} rests in {rest}, not {' or '.join(classes)}")
    measured = f"{obj} rests in {rest} at ({c[0]:.4f}, {c[1]:.4f}) m"
    return problems, error, measured


def _verdict(
    term: Term, problems: list[str], error: dict[str, float] | None, measured: list[str]
) -> GoalCheck:
    detail = "; ".join(problems) if problems else "; ".join(m for m in measured if m)
    return GoalCheck(to_text(term), not problems, error, detail)


# -- the judges -----------------------------------------------------------------------------------
def judge_assembled(
    term: Term,
    cell: KinematicCell,
    goal: Sequence[Term] = (),
    variables: Mapping[str, Any] | None = None,
) -> GoalCheck:
    """``assembled/8`` and ``assembled/6`` (see the module docstring); ``goal`` is the whole
    goal, whose other conditions may put the base part elsewhere.

    Raises:
        ValueError: the term is not an assembled/8 or /6 condition of that shape.
    """
    n = len(term) - 1 if isinstance(term, tuple) else -1
    if fluent_key(term) not in ("assembled/8", "assembled/6"):
        raise _Malformed(f"expected assembled/8 or assembled/6, got {to_text(term)}")
    held = _atom(_unwrap(term[2], "gripper_held_object")[0], "the held part")
    mate_id = _atom(_unwrap(term[5], "mate_transform")[0], "the mate")
    if n == 8:
        base = _atom(_unwrap(term[3], "fixtured_object")[0], "the fixtured part")
        fixture = _atom(_unwrap(term[7], "fixture")[0], "the fixture")
        pairs = _pairs(_unwrap(term[8], "contact_face_pairs")[0])
        here: tuple[str, ...] = ("fixture", fixture)
    else:
        base, area, cls = _unwrap(term[3], "placed_object", 3)
        base = _atom(base, "the placed part")
        here = ("area", str(area), str(cls))
    w = cell.world
    problems, error, mated = _mate(cell, w, held, base, mate_id)
    other = _elsewhere(goal, term, base, here)
    if other is not None:
        where = f"{base}'s place is judged by {to_text(other)}"
        return _verdict(term, problems, error, [mated, where])
    if n == 8:
        more, _, located = _fixture(cell, w, base, fixture, pairs)
    else:
        more, _, located = _placed(cell, w, base, area, cls, variables)
    return _verdict(term, problems + more, error, [mated, located])


def judge_fixtured(term: Term, cell: KinematicCell) -> GoalCheck:
    """``fixtured/5`` (see the module docstring).

    Raises:
        ValueError: the term is not a fixtured/5 condition of that shape.
    """
    obj, fixture, pairs, _pos, _fpos = _unwrap(term, "fixtured", 5)
    obj = _atom(obj, "the fixtured part")
    fixture = _atom(fixture, "the fixture")
    problems, error, measured = _fixture(cell, cell.world, obj, fixture, _pairs(pairs))
    return _verdict(term, problems, error, [measured])


def judge_placed(
    term: Term, cell: KinematicCell, variables: Mapping[str, Any] | None = None
) -> GoalCheck:
    """``placed/4`` (see the module docstring).

    Raises:
        ValueError: the term is not a placed/4 condition of that shape.
    """
    obj, area, cls, _pose = _unwrap(term, "placed", 4)
    obj = _atom(obj, "the placed part")
    problems, error, measured = _placed(cell, cell.world, obj, area, cls, variables)
    return _verdict(term, problems, error, [measured])


def _builtin(key: str, term: Term, cell, goal, variables) -> GoalCheck:
    if key in ("assembled/8", "assembled/6"):
        return judge_assembled(term, cell, goal, variables)
    if key == "fixtured/5":
        return judge_fixtured(term, cell)
    return judge_placed(term, cell, variables)


def judge_goal(
    goal: Sequence[Term],
    cell: KinematicCell,
    judges: Mapping[str, Judge] | None = None,
    *,
    variables: Mapping[str, Any] | None = None,
) -> list[GoalCheck]:
    """Judge every condition of ``goal`` against the simulated ``cell``'s world state.

    Args:
        goal: the goal fluents (:attr:`iras.planning.Plan.goal`).
        cell: the simulated cell (:class:`iras.sim.cell.KinematicCell`: ``world``, ``parts``,
            ``cell``, ``mate_error``).
        judges: ``"name/arity" -> (term, cell) -> GoalCheck`` for fluents the built-in judges
            do not know (an entry for a built-in name/arity replaces it).
        variables: the plan's variables (:attr:`iras.planning.Plan.variables`): a pose class
            or area argument that names one stands for its label set.

    Returns:
        One :class:`GoalCheck` per condition, in goal order. A condition with no judge, a
        malformed one, or one whose user judge raised or returned no GoalCheck is not ok
        (the detail says which).
    """
    goal = tuple(goal)
    user = dict(judges or {})
    twins = interchangeable(cell.parts)
    taken: dict[str, str] = {}  # goal instance -> the cell's instance it was matched with
    out = []
    for term in goal:
        names = [n for n in atoms(term) if n in twins]
        if not names:
            out.append(_judge_one(term, cell, user, goal, variables))
            continue
        # instances of one model are alike: the goal's peg_a may be whichever of the
        # cell's alike pegs went there; they are matched one to one, condition by condition
        best = None
        for choice in renamings(names, twins, taken):
            renamed = rename(term, choice)
            check = _judge_one(renamed, cell, user, rename_all(goal, choice), variables)
            if best is None or (check.ok and not best[0].ok):
                best = (check, choice)
            if check.ok:
                break
        assert best is not None
        check, choice = best
        for a, b in choice.items():
            taken[a] = b
        if any(a != b for a, b in choice.items()):
            moved = ", ".join(f"{a} as {b}" for a, b in choice.items() if a != b)
            check = dataclasses.replace(
                check, condition=to_text(term), detail=f"{check.detail} (alike instances: {moved})"
            )
        out.append(check)
    return out


def _judge_one(term, cell, user, goal, variables) -> GoalCheck:
    text = to_text(term)
    key = fluent_key(term)
    if key is None:
        return GoalCheck(text, False, detail=f"not a goal fluent: {text}")
    if key in user:
        try:
            res = user[key](term, cell)
        except Exception as e:  # a broken judge fails its condition, not the episode
            res = GoalCheck(
                text, False, detail=f"the judge for {key} raised {type(e).__name__}: {e}"
            )
        if not isinstance(res, GoalCheck):
            res = GoalCheck(
                text,
                False,
                detail=f"the judge for {key} returned {type(res).__name__}, not a GoalCheck",
            )
        return res
    if key in BUILTIN_FLUENTS:
        try:
            return _builtin(key, term, cell, goal, variables)
        except _Malformed as e:
            return GoalCheck(text, False, detail=f"malformed {key} condition: {e}")
    return GoalCheck(text, False, detail=f"no judge for {key}: {text}")


__all__ = [
    "BUILTIN_FLUENTS",
    "FIXTURED_ANGLE_TOL",
    "FIXTURED_POSITION_TOL",
    "FIXTURED_SLIDE_TOL",
    "PLACED_BELOW_TABLE_TOL",
    "GoalCheck",
    "Judge",
    "fluent_key",
    "judge_assembled",
    "judge_fixtured",
    "judge_goal",
    "judge_placed",
    "resting_class",
]
