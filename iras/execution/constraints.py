"""Posted kinematic constraints, evaluated as the task planner posted them (Sec. VIII item 2).

The task planner only posts kinematic constraints (``reachable(Grasp, Pos, Approach)``,
``mate_reachable(Grasp, FixPos, MateTm, Approach)``, and whatever a user's rule file posts); the
execution planner evaluates them, with the numbers in the posted terms, once the poses they
name are known. Each constraint kind ``name/arity`` maps to one evaluator in a registry (the
Python mirror of the predicate registry the planner calls through): the two built-in ones here,
and those a user's Python module beside a rule file adds (``CONSTRAINTS`` in that module, see
:mod:`iras.execution.executors`).

An evaluator is called as ``evaluator(ctx, action, term, grasps)`` with

* ``ctx``: the running :class:`~iras.execution.session.Execution` (robot, belief and its
  collision scene, the arm's configuration, :meth:`pose_of` a plan variable);
* ``action``: the planned action that posted ``term``;
* ``term``: the posted constraint with the plan's variable names (a :mod:`iras.planning.terms`
  term);
* ``grasps``: geometry's grasps of the constraint's grasp variable still permitted,

and the keyword ``check_line`` (check the straight approach line too; the execution planner
asks without it for a first screening of many grasps, then with it for the grasps it is about
to use; an evaluator may ignore it), and returns the permitted grasps that satisfy it, ``{grasp_id: (q_approach, q_target)}`` (the
arm configurations at the approach and at the target; ``None`` for a constraint that is not
about the arm).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from iras.errors import IrasError
from iras.geometry.mates import mated_pose
from iras.kinematics.reach import ReachResult, mate_reachable, reachable
from iras.planning.plan import PlannedAction
from iras.planning.terms import LIST, Term

#: what an evaluator returns: grasp id -> (q_approach, q_target) of the grasps that satisfy it
Satisfying = dict[str, tuple[Any, Any]]
Evaluator = Callable[[Any, PlannedAction, Term, Sequence[Any]], Satisfying]


class ConstraintError(IrasError):
    """A posted constraint cannot be evaluated (a pose it names is not known, bad args)."""

    exit_code = 1

    def __init__(self, constraint: str, reason: str):
        super().__init__(f"cannot evaluate {constraint}: {reason}")
        self.constraint = constraint
        self.reason = reason


def kind_of(term: Term) -> str:
    """``name/arity`` of a constraint term."""
    if isinstance(term, tuple) and term and term[0] != LIST:
        return f"{term[0]}/{len(term) - 1}"
    return f"{term}/0"


def grasp_var_of(term: Term) -> str | None:
    """The grasp variable a kinematic constraint is about (its first argument)."""
    if isinstance(term, tuple) and len(term) > 1 and isinstance(term[1], str):
        return term[1]
    return None


def _satisfying(res: ReachResult) -> Satisfying:
    return {res.ids[i]: (res.q_approach[i], res.q_target[i]) for i in np.flatnonzero(res.feasible)}


def _approach(value: Term, text: str) -> float | np.ndarray:
    """A posted approach: a distance (m) or a world point ``[x, y, z]`` (m)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, tuple) and value and value[0] == LIST and len(value) == 4:
        return np.array([float(v) for v in value[1:]])
    raise ConstraintError(text, f"the approach {value!r} is neither a distance nor a point")


def eval_reachable(
    ctx, action: PlannedAction, term: Term, grasps: Sequence[Any], *, check_line: bool = True
) -> Satisfying:
    """``reachable(Grasp, Pos, Approach)``: the arm reaches the part at ``Pos`` with the grasp,
    from the approach (a distance back along the grasp's approach axis, or the TCP's world
    point, e.g. a fixture's approach point), the straight line between them included.

    Where the action grasps the part at ``Pos`` (its add list holds ``holding(_, Grasp,
    Pos)``: pickup, unfixture) the part is in the scene there and the opened gripper must clear
    it; where the action brings the held part to ``Pos`` (putdown, fixture) the part's present
    place is ignored and the part is set down there.
    """
    from iras.planning.terms import to_text

    text = to_text(term)
    _, gvar, pvar, app = term
    part = str(action.args[0])
    T = ctx.pose_of(pvar)
    if T is None:
        raise ConstraintError(text, f"the pose {pvar} is not known yet")
    approach = _approach(app, text)
    grasps_here = ("holding", part, gvar, pvar) in action.add
    ignore: tuple[str, ...] = () if grasps_here else (f"part/{part}",)
    res = reachable(
        ctx.robot,
        ctx.belief.scene,
        grasps,
        T,
        approach=approach,
        q_ref=ctx.q(),
        ignore=ignore,
        check_line=check_line,
    )
    return _satisfying(res)


def eval_mate_reachable(
    ctx, action: PlannedAction, term: Term, grasps: Sequence[Any], *, check_line: bool = True
) -> Satisfying:
    """``mate_reachable(Grasp, FixPos, MateTm, Approach)``: the arm holds the part with the
    grasp at its mated pose on the part at ``FixPos`` and at the approach pose ``Approach``
    (m) back against the mate's insertion direction, the line between them included.

    A rect mate has several equivalent mated poses (:func:`iras.geometry.mates.
    mate_alternatives`): each grasp is tried at those in which it is free of the partner
    (:func:`iras.geometry.grasp_sets.mate_poses_for_grasp`), in that order, and satisfies the
    constraint at the first that the arm reaches (``run_assemble`` takes the same one). A
    round mate has its declared mated pose only."""
    from iras.geometry.grasp_sets import mate_grasp_alternatives
    from iras.geometry.mates import mate_alternatives
    from iras.planning.terms import to_text

    text = to_text(term)
    _, _gvar, fvar, mate_id, app = term
    held, fixed = str(action.args[0]), str(action.args[1])
    T_fixed = ctx.pose_of(fvar)
    if T_fixed is None:
        raise ConstraintError(text, f"the pose {fvar} of {fixed} is not known yet")
    mate = mated_pose(str(mate_id))
    a = _approach(app, text)
    displacement = -mate.insertion * a if np.ndim(a) == 0 else np.asarray(a)

    def reach(gs, T_other_part) -> Satisfying:
        res = mate_reachable(
            ctx.robot,
            ctx.belief.scene,
            gs,
            T_fixed,
            T_other_part,
            approach=displacement,
            fixed_name=fixed,
            held=(held, ctx.belief.models[held].mesh),
            q_ref=ctx.q(),
            check_line=check_line,
        )
        return _satisfying(res)

    if len(mate.symmetry_angles) <= 1:
        return reach(grasps, mate.T_other_part)
    # a rect mate: per grasp its configurations in order (those it is free in, else the
    # declared one); each round tries every grasp not yet satisfied at its next one
    alts = mate_alternatives(str(mate_id))
    free = mate_grasp_alternatives(ctx.belief.models[held].name, str(mate_id))
    queue = {g.id: list(free.get(g.id, (0,))) for g in grasps}
    out: Satisfying = {}
    while queue:
        by_alt: dict[int, list[Any]] = {}
        for g in grasps:
            if g.id in queue:
                by_alt.setdefault(queue[g.id].pop(0), []).append(g)
        for k, gs in sorted(by_alt.items()):
            out.update(reach(gs, alts[k].T_other_part))
        queue = {gid: ks for gid, ks in queue.items() if ks and gid not in out}
    return {g.id: out[g.id] for g in grasps if g.id in out}


#: the built-in evaluators, by constraint kind
BUILTIN_CONSTRAINTS: Mapping[str, Evaluator] = {
    "reachable/3": eval_reachable,
    "mate_reachable/4": eval_mate_reachable,
}


__all__ = [
    "BUILTIN_CONSTRAINTS",
    "ConstraintError",
    "Evaluator",
    "Satisfying",
    "eval_mate_reachable",
    "eval_reachable",
    "grasp_var_of",
    "kind_of",
]
