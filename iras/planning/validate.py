"""An independent plan validator: shares no code with the planner (``iras/logic/prolog/planner.pl``).

It reads only the plan (a :class:`~iras.planning.plan.Plan` or its JSON dict): the actions with
their instantiated preconditions, add and delete lists, the ``prior_to`` order, the label sets,
the non-codesignation pairs, the goal and the initial facts. A plan is valid when

1. its structure holds: unique action ids, ``prior_to`` naming planned actions and acyclic;
2. its constraint network is consistent: no empty label set, every geometric constraint of an
   action (``member``, ``same_pose``, ``in_pose_class``) admits the variable's labels, no
   non-codesignation pair forced equal;
3. each action of the cell's six kinds has the effects the cell's physics demands (a table
   written here, independently of ``iras/logic/prolog/actions.pl``: a pickup closes the gripper on the
   part and takes it off the table, a fixture frees the gripper and occupies the fixture, ...);
4. every linearization of the partial order, executed under STRIPS semantics from the initial
   facts (nothing about a part is known: its pose must be sensed by ``locate``), has every
   precondition true when its action runs, keeps the gripper holding at most one part, and ends
   with every goal fluent true.

Item 4 explores the linearizations as a search over (actions done, state) with memoization, so
equivalent interleavings are checked once; the problem it reports carries one failing order.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from iras.planning.errors import InvalidPlan
from iras.planning.plan import Plan
from iras.planning.terms import LIST, Term, to_text

#: At most this many distinct (done, state) pairs are explored before giving up.
MAX_STATES = 500_000


@dataclass(frozen=True)
class Problem:
    """One reason a plan is invalid.

    Attributes:
        kind: ``structure``, ``order``, ``labels``, ``effects``, ``precondition``,
            ``gripper`` or ``goal``.
        message: what is wrong, readable.
        action: the action id concerned, if any.
        order: a linearization (action ids) that exhibits it, if any.
    """

    kind: str
    message: str
    action: str | None = None
    order: tuple[str, ...] = ()

    def __str__(self) -> str:
        where = f" [{self.action}]" if self.action else ""
        seq = f" (order: {' '.join(self.order)})" if self.order else ""
        return f"{self.kind}{where}: {self.message}{seq}"


def _as_plan(plan: Plan | Mapping[str, Any]) -> Plan:
    if isinstance(plan, Plan):
        return plan
    return Plan.from_dict(plan)


# -- 1. structure -------------------------------------------------------------------------------


def _structure(plan: Plan) -> list[Problem]:
    out: list[Problem] = []
    ids = [a.id for a in plan.actions]
    seen: set[str] = set()
    for i in ids:
        if i in seen:
            out.append(Problem("structure", f"action id {i} is used twice", i))
        seen.add(i)
    for a, b in plan.prior_to:
        for x in (a, b):
            if x not in seen:
                out.append(Problem("order", f"prior_to names {x}, which is not a planned action"))
        if a == b:
            out.append(Problem("order", f"{a} is ordered before itself", a))
    if not out:
        cycle = _cycle(ids, plan.prior_to)
        if cycle:
            out.append(Problem("order", "prior_to has a cycle: " + " -> ".join(cycle)))
    return out


def _cycle(ids: list[str], pairs) -> list[str]:
    succ: dict[str, list[str]] = {i: [] for i in ids}
    for a, b in pairs:
        succ[a].append(b)
    colour = dict.fromkeys(ids, 0)
    stack_path: list[str] = []

    def visit(n: str) -> list[str]:
        colour[n] = 1
        stack_path.append(n)
        for m in succ[n]:
            if colour[m] == 1:
                return [*stack_path[stack_path.index(m) :], m]
            if colour[m] == 0:
                c = visit(m)
                if c:
                    return c
        stack_path.pop()
        colour[n] = 2
        return []

    for i in ids:
        if colour[i] == 0:
            c = visit(i)
            if c:
                return c
    return []


# -- 2. label sets ------------------------------------------------------------------------------


def _items(t: Term) -> list[Term] | None:
    if isinstance(t, tuple) and t and t[0] == LIST:
        return list(t[1:])
    return None


def _labels(plan: Plan, x: Term) -> set[Term] | None:
    """The labels x may take: its label set, {x} for a constant, None for an unconstrained var."""
    if isinstance(x, str) and x in plan.variables:
        v = plan.variables[x]
        return None if v is None else set(v)
    return {x}


def _label_problems(plan: Plan) -> list[Problem]:
    out: list[Problem] = []
    for name, labels in plan.variables.items():
        if labels is not None and len(labels) == 0:
            out.append(Problem("labels", f"variable {name} has an empty label set"))
    for a in plan.actions:
        for c in a.geometric:
            if not (isinstance(c, tuple) and len(c) == 3):
                out.append(Problem("labels", f"unreadable geometric constraint {to_text(c)}", a.id))
                continue
            f, var, arg = c
            if f == "member" or f == "in_pose_class":
                allowed = _items(arg)
            elif f == "same_pose":
                allowed = [arg]
            else:
                out.append(Problem("labels", f"unknown geometric constraint {to_text(c)}", a.id))
                continue
            if allowed is None:
                out.append(Problem("labels", f"{to_text(c)}: the set is not a list", a.id))
                continue
            have = _labels(plan, var)
            if have is None:
                out.append(
                    Problem("labels", f"{to_text(c)}: {to_text(var)} is unconstrained", a.id)
                )
            elif not have <= set(allowed):
                extra = sorted(map(to_text, have - set(allowed)))
                out.append(
                    Problem(
                        "labels",
                        f"{to_text(c)} excludes labels of {to_text(var)}: " + ", ".join(extra[:5]),
                        a.id,
                    )
                )
    for x, y in plan.neq:
        lx, ly = _labels(plan, x), _labels(plan, y)
        if lx is not None and ly is not None and len(lx) == 1 and lx == ly:
            out.append(
                Problem(
                    "labels",
                    f"{to_text(x)} and {to_text(y)} must differ but both "
                    f"can only be {to_text(next(iter(lx)))}",
                )
            )
    return out


# -- 3. effects of the six actions ----------------------------------------------------------------

# Patterns: "?" matches anything, "$k" the k-th argument of the action. Each entry lists the
# fluents that must be in pre, add and delete for the action to mean what the cell does.
_EFFECTS: dict[str, dict[str, list[tuple]]] = {
    "locate": {"add": [("located", "$0", "$1")]},
    "pickup": {
        "pre": [("gripper", "open"), ("loose", "$0"), ("located", "$0", "$2")],
        "add": [("holding", "$0", "$1", "$2"), ("gripper", "closed")],
        "del": [("gripper", "open"), ("loose", "$0"), ("located", "$0", "$2")],
    },
    "putdown": {
        "pre": [("holding", "$0", "?", "?"), ("slot_free", "$1", "$2")],
        "add": [("loose", "$0"), ("located", "$0", "$3"), ("gripper", "open")],
        "del": [("holding", "$0", "?", "?"), ("gripper", "closed"), ("slot_free", "$1", "$2")],
    },
    "fixture": {
        "pre": [("available", "$1", "yes"), ("holding", "$0", "?", "?")],
        "add": [
            ("fixtured", "$0", "$1", "$2", "$3", "$4"),
            ("gripper", "open"),
            ("available", "$1", "no"),
        ],
        "del": [("holding", "$0", "?", "?"), ("gripper", "closed"), ("available", "$1", "yes")],
    },
    "unfixture": {
        "pre": [("fixtured", "$0", "$1", "?", "?", "$3"), ("gripper", "open")],
        "add": [("holding", "$0", "$2", "$3"), ("gripper", "closed"), ("available", "$1", "yes")],
        "del": [
            ("fixtured", "$0", "$1", "?", "?", "$3"),
            ("gripper", "open"),
            ("available", "$1", "no"),
        ],
    },
    "assemble": {
        "pre": [("holding", "$0", "?", "?")],
        "add": [("gripper", "open")],
        "del": [("holding", "$0", "?", "?"), ("gripper", "closed")],
    },
}


def _match(pattern: Any, term: Term, args: tuple) -> bool:
    if pattern == "?":
        return True
    if isinstance(pattern, str) and pattern.startswith("$"):
        return term == args[int(pattern[1:])]
    if isinstance(pattern, tuple):
        return (
            isinstance(term, tuple)
            and len(term) == len(pattern)
            and all(_match(p, t, args) for p, t in zip(pattern, term, strict=True))
        )
    return pattern == term


def _effect_problems(plan: Plan) -> list[Problem]:
    out: list[Problem] = []
    for a in plan.actions:
        spec = _EFFECTS.get(a.name)
        if spec is None:
            continue  # a user's action: only its STRIPS lists are checked (item 4)
        need_args = max(
            (
                int(p[1:])
                for lst in spec.values()
                for pat in lst
                for p in pat
                if isinstance(p, str) and p.startswith("$")
            ),
            default=-1,
        )
        if len(a.args) <= need_args:
            out.append(Problem("effects", f"{a.text} has too few arguments", a.id))
            continue
        lists = {"pre": a.pre, "add": a.add, "del": a.delete}
        for which, patterns in spec.items():
            for pat in patterns:
                if not any(_match(pat, t, a.args) for t in lists[which]):
                    shown = to_text(
                        tuple(
                            a.args[int(p[1:])]
                            if isinstance(p, str) and p.startswith("$")
                            else ("_" if p == "?" else p)
                            for p in pat
                        )
                    )
                    out.append(
                        Problem("effects", f"{a.name} must have {shown} in its {which} list", a.id)
                    )
    return out


# -- 4. every linearization -------------------------------------------------------------------


def _gripper_problem(state: frozenset) -> str | None:
    held = [f for f in state if isinstance(f, tuple) and f[0] == "holding"]
    if len(held) > 1:
        return "the gripper would hold " + " and ".join(to_text(h[1]) for h in held)
    if ("gripper", "open") in state and ("gripper", "closed") in state:
        return "the gripper would be open and closed at once"
    if held and ("gripper", "open") in state:
        return f"the gripper would be open while holding {to_text(held[0][1])}"
    return None


def _executions(plan: Plan, max_states: int) -> list[Problem]:
    acts = {a.id: a for a in plan.actions}
    preds: dict[str, set[str]] = {i: set() for i in acts}
    for a, b in plan.prior_to:
        preds[b].add(a)
    init = frozenset(plan.initial)
    goal = list(plan.goal)
    seen: set[tuple[frozenset, frozenset]] = set()
    problems: list[Problem] = []
    order: list[str] = []

    def rec(done: frozenset, state: frozenset) -> bool:
        """False when a problem was found (stop)."""
        if (done, state) in seen:
            return True
        if len(seen) >= max_states:
            problems.append(
                Problem(
                    "structure", f"more than {max_states} states: too many interleavings to check"
                )
            )
            return False
        seen.add((done, state))
        if len(done) == len(acts):
            missing = [g for g in goal if g not in state]
            if missing:
                problems.append(
                    Problem(
                        "goal",
                        "goal not achieved: " + ", ".join(map(to_text, missing)),
                        order=tuple(order),
                    )
                )
                return False
            return True
        for i in sorted(acts):
            if i in done or not preds[i] <= done:
                continue
            a = acts[i]
            missing = [p for p in a.pre if p not in state]
            if missing:
                problems.append(
                    Problem(
                        "precondition",
                        f"{a.text} runs without " + ", ".join(map(to_text, missing)),
                        i,
                        (*tuple(order), i),
                    )
                )
                return False
            nxt = (state - frozenset(a.delete)) | frozenset(a.add)
            bad = _gripper_problem(nxt)
            if bad:
                problems.append(Problem("gripper", f"after {a.text}: {bad}", i, (*tuple(order), i)))
                return False
            order.append(i)
            ok = rec(done | {i}, nxt)
            order.pop()
            if not ok:
                return False
        return True

    rec(frozenset(), init)
    return problems


def validate(plan: Plan | Mapping[str, Any], max_states: int = MAX_STATES) -> list[Problem]:
    """Every problem of ``plan`` (empty when it is valid); see the module docstring.

    Args:
        plan: a :class:`Plan` or its JSON dict (``Plan.to_dict()`` / ``iras plan --json``),
            possibly edited by a later layer (regrasp putdown/pickup pairs spliced in: give
            them their ``pre``/``add``/``del`` lists and their ``prior_to`` pairs).
        max_states: bound on the (done, state) pairs explored.
    """
    p = _as_plan(plan)
    problems = _structure(p)
    if problems:
        return problems
    problems += _label_problems(p)
    problems += _effect_problems(p)
    problems += _executions(p, max_states)
    return problems


def validate_or_raise(plan: Plan | Mapping[str, Any], max_states: int = MAX_STATES) -> None:
    """Raise :class:`~iras.planning.errors.InvalidPlan` listing every problem, if any."""
    problems = validate(plan, max_states)
    if problems:
        raise InvalidPlan([str(x) for x in problems])
