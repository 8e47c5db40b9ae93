"""The partial-order plan of the assembly task planner (Sec. VII, Fig. 14 a, b).

A :class:`Plan` is immutable: it is derived from the planner's final node and is the same for
every throw of the parts, so nobody may edit it in place. It holds the actions (each with the
instantiated preconditions, add and delete lists of its template), the ``prior_to`` partial order
(transitively reduced), the plan variables with their label sets, the non-codesignation
constraints, and the kinematic constraints the planner posted for the execution planner.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from iras.planning.terms import Term, from_json, to_json, to_text


@dataclass(frozen=True)
class PlannedAction:
    """One step of the plan.

    Attributes:
        id: action id (``"a1"``).
        name: action name (``"pickup"``).
        args: the arguments of the action name term.
        pre: precondition fluents (flattened from the SPAR ``goal/5`` terms).
        add: add list.
        delete: delete list.
        uncertainty_check: the ``uncertainty_check(Kind, Args)`` term (or ``"none"``).
        geometric: the geometric constraints of its preconditions.
    """

    id: str
    name: str
    args: tuple[Term, ...]
    pre: tuple[Term, ...] = ()
    add: tuple[Term, ...] = ()
    delete: tuple[Term, ...] = ()
    uncertainty_check: Term = "none"
    geometric: tuple[Term, ...] = ()

    @property
    def text(self) -> str:
        """``name(arg, ...)`` as Prolog would print it."""
        return to_text((self.name, *self.args)) if self.args else self.name

    def to_dict(self) -> dict[str, Any]:
        """JSON form: ``{id, name, args, pre, add, del, uncertainty_check, geometric}``."""
        return {
            "id": self.id,
            "name": self.name,
            "args": [to_json(a) for a in self.args],
            "text": self.text,
            "pre": [to_json(t) for t in self.pre],
            "add": [to_json(t) for t in self.add],
            "del": [to_json(t) for t in self.delete],
            "uncertainty_check": to_json(self.uncertainty_check),
            "geometric": [to_json(t) for t in self.geometric],
        }


@dataclass(frozen=True)
class Plan:
    """A partial-order plan with its constraint networks.

    Attributes:
        goal: the goal fluents, with the plan's variable names.
        actions: the planned actions.
        prior_to: ``(before, after)`` action id pairs, transitively reduced.
        variables: plan variable name -> label set (tuple of labels) or ``None`` (any value).
        neq: pairs that must not codesignate (separation).
        kinematic_constraints: ``(action_id, constraint)`` pairs, posted and not evaluated.
        initial: the facts known before anything is done (the start step's add list).
        stats: planner statistics (``nodes_expanded``, ``planning_cpu_ms``, ...).
        links: ``(establisher, condition, consumer)`` causal links (the rationale).
        declobbered: ``(clobberer, kind)`` for each threat the planner resolved.
        poses: pose id (a label of a pose variable, e.g. ``tm_block_clamp_fe2e4764f0``) -> its 4x4
            world transform (rows, metres), so a plan read from the cache keeps them.
    """

    goal: tuple[Term, ...]
    actions: tuple[PlannedAction, ...]
    prior_to: tuple[tuple[str, str], ...]
    variables: Mapping[str, tuple[Term, ...] | None]
    neq: tuple[tuple[Term, Term], ...] = ()
    kinematic_constraints: tuple[tuple[str, Term], ...] = ()
    initial: tuple[Term, ...] = ()
    stats: Mapping[str, Any] = field(default_factory=dict)
    links: tuple[tuple[str, Term, str], ...] = ()
    declobbered: tuple[tuple[str, str], ...] = ()
    poses: Mapping[str, tuple[tuple[float, ...], ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "poses",
            MappingProxyType(
                {
                    str(k): tuple(tuple(float(x) for x in row) for row in v)
                    for k, v in dict(self.poses).items()
                }
            ),
        )
        object.__setattr__(self, "variables", MappingProxyType(dict(self.variables)))
        object.__setattr__(self, "stats", MappingProxyType(dict(self.stats)))

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Plan:
        """Build a plan from the Prolog export (``plan_export:plan_dict/3``) or :meth:`to_dict`."""
        actions = tuple(
            PlannedAction(
                id=str(a["id"]),
                name=str(a["name"]),
                args=tuple(from_json(x) for x in a["args"]),
                pre=tuple(from_json(x) for x in a.get("pre", ())),
                add=tuple(from_json(x) for x in a.get("add", ())),
                delete=tuple(from_json(x) for x in a.get("del", ())),
                uncertainty_check=from_json(a.get("uncertainty_check", "none")),
                geometric=tuple(from_json(x) for x in a.get("geometric", ())),
            )
            for a in d["actions"]
        )
        variables = {
            str(k): (None if v is None else tuple(from_json(x) for x in v))
            for k, v in d["variables"].items()
        }
        kin = tuple(
            (str(k["action"]), from_json(k["constraint"]))
            for k in d.get("kinematic_constraints", ())
        )
        links = tuple(
            (str(link["establisher"]), from_json(link["condition"]), str(link["consumer"]))
            for link in d.get("links", ())
        )
        return cls(
            goal=tuple(from_json(g) for g in d.get("goal", ())),
            actions=actions,
            prior_to=tuple((str(a), str(b)) for a, b in d["prior_to"]),
            variables=variables,
            neq=tuple((from_json(a), from_json(b)) for a, b in d.get("neq", ())),
            kinematic_constraints=kin,
            initial=tuple(from_json(f) for f in d.get("initial", ())),
            stats=dict(d.get("stats", {})),
            links=links,
            declobbered=tuple(
                (str(x["clobberer"]), str(x["kind"])) for x in d.get("declobbered", ())
            ),
            poses=dict(d.get("poses", {})),
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON form; :meth:`from_dict` reads it back."""
        return {
            "goal": [to_json(g) for g in self.goal],
            "actions": [a.to_dict() for a in self.actions],
            "prior_to": [list(p) for p in self.prior_to],
            "variables": {
                k: (None if v is None else [to_json(x) for x in v])
                for k, v in self.variables.items()
            },
            "neq": [[to_json(a), to_json(b)] for a, b in self.neq],
            "kinematic_constraints": [
                {"action": a, "constraint": to_json(c), "text": to_text(c)}
                for a, c in self.kinematic_constraints
            ],
            "initial": [to_json(f) for f in self.initial],
            "stats": dict(self.stats),
            "links": [
                {"establisher": e, "condition": to_json(c), "consumer": s} for e, c, s in self.links
            ],
            "declobbered": [{"clobberer": k, "kind": kind} for k, kind in self.declobbered],
            "poses": {k: [list(row) for row in v] for k, v in self.poses.items()},
        }

    # -- queries ------------------------------------------------------------------------
    def action(self, action_id: str) -> PlannedAction:
        """The action with id ``action_id``.

        Raises:
            KeyError: no such action.
        """
        for a in self.actions:
            if a.id == action_id:
                return a
        raise KeyError(action_id)

    def by_name(self, name: str) -> list[PlannedAction]:
        """The actions named ``name``, in plan order."""
        return [a for a in self.actions if a.name == name]

    def closure(self) -> frozenset[tuple[str, str]]:
        """The transitive closure of ``prior_to``."""
        succ: dict[str, set[str]] = {a.id: set() for a in self.actions}
        for a, b in self.prior_to:
            succ.setdefault(a, set()).add(b)
        out: set[tuple[str, str]] = set()
        for start in succ:
            stack, seen = list(succ[start]), set()
            while stack:
                n = stack.pop()
                if n in seen:
                    continue
                seen.add(n)
                out.add((start, n))
                stack.extend(succ.get(n, ()))
        return frozenset(out)

    def before(self, a: str, b: str) -> bool:
        """True when action ``a`` is necessarily before action ``b``."""
        return (a, b) in self.closure()

    def linearizations(self) -> Iterator[tuple[str, ...]]:
        """Every total order of the actions that respects ``prior_to`` (may be many)."""
        ids = [a.id for a in self.actions]
        preds: dict[str, set[str]] = {i: set() for i in ids}
        for a, b in self.prior_to:
            preds[b].add(a)

        def rec(done: tuple[str, ...], left: frozenset[str]) -> Iterator[tuple[str, ...]]:
            if not left:
                yield done
                return
            for n in sorted(left):
                if preds[n] <= set(done):
                    yield from rec((*done, n), left - {n})

        yield from rec((), frozenset(ids))

    def text(self) -> str:
        """The plan as readable text (Fig. 14 a and b)."""
        lines = ["actions:"]
        lines += [f"  {a.id}: {a.text}" for a in self.actions]
        lines.append("prior_to:")
        lines += [
            f"  {a} -> {b}   ({self.action(a).name} before {self.action(b).name})"
            for a, b in self.prior_to
        ]
        lines.append("variables (label sets):")
        for name, labels in self.variables.items():
            shown = "any" if labels is None else "{" + ", ".join(to_text(x) for x in labels) + "}"
            lines.append(f"  {name}: {shown}")
        if self.neq:
            lines.append("non-codesignation:")
            lines += [f"  {to_text(a)} != {to_text(b)}" for a, b in self.neq]
        lines.append("kinematic constraints (posted, evaluated at execution):")
        lines += [f"  {a}: {to_text(c)}" for a, c in self.kinematic_constraints]
        return "\n".join(lines)
