"""The execution planner's working copy of the task plan: both constraint networks of Fig. 14.

The task plan (:class:`iras.planning.plan.Plan`) is immutable and shared by every episode. An
episode copies it into an :class:`ExecNetwork`, which holds

* the **prior_to network** (Fig. 14 a): the actions still to run and their order pairs;
* the **constraint network** (Fig. 14 b, c): the plan variables with their label sets, the
  values bound so far (a grasp id, a pose id), and the **arc constraints** the execution
  planner derives from ``reachable`` / ``mate_reachable`` (``arcs[(grasp_var, pos_var)]`` is a
  set of ``(grasp_id, pose_label)`` pairs, as Fig. 14 c prints them).

A regrasp sequence is spliced in with :meth:`ExecNetwork.splice_regrasp`: the chain of
pickup/putdown actions replaces the link between the part's located pose and the grasp the
later action needs (Fig. 14 c's ``grasp_4, pos_4, grasp_3, pos_3``). New actions take their
preconditions, add and delete lists from the action templates themselves (the Prolog
``plan_export:action_schemas/1``), so :meth:`ExecNetwork.to_plan` is a plan the independent
validator can check.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from iras.errors import IrasError
from iras.execution.scheduler import select_next
from iras.planning.plan import Plan, PlannedAction
from iras.planning.terms import LIST, Term, from_json

#: Variable placeholder of a schema (``("$VAR", n)``).
_VAR = "$VAR"


class SpliceError(IrasError):
    """A regrasp chain cannot be spliced into the plan (names what and why)."""

    exit_code = 1


@dataclass(frozen=True)
class Schema:
    """The STRIPS reading of one action template (plan_export:action_schemas/1)."""

    name: str
    params: tuple[Term, ...]
    pre: tuple[Term, ...]
    add: tuple[Term, ...]
    delete: tuple[Term, ...]

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Schema:
        return cls(
            name=str(d["name"]),
            params=tuple(from_json(p) for p in d["params"]),
            pre=tuple(from_json(p) for p in d["pre"]),
            add=tuple(from_json(p) for p in d["add"]),
            delete=tuple(from_json(p) for p in d["del"]),
        )


_SCHEMAS: dict[str, tuple[Schema, ...]] | None = None


def action_schemas() -> dict[str, tuple[Schema, ...]]:
    """The action schemas by name, read once per process from the Prolog templates."""
    global _SCHEMAS
    if _SCHEMAS is None:
        from iras.logic.engine import get_engine

        engine = get_engine()
        engine.consult(_prolog_file("plan_export.pl"))
        raw = engine.query_once("plan_export:action_schemas(S)")["S"]
        out: dict[str, list[Schema]] = {}
        for d in raw:
            s = Schema.from_dict(d)
            out.setdefault(s.name, []).append(s)
        _SCHEMAS = {k: tuple(v) for k, v in out.items()}
    return _SCHEMAS


def _prolog_file(name: str) -> str:
    from iras.logic.engine import PROLOG_DIR

    return str(PROLOG_DIR / name)


# -- terms ----------------------------------------------------------------------------------
def _is_var(t: Term) -> bool:
    return isinstance(t, tuple) and len(t) == 2 and t[0] == _VAR


def unify(pattern: Term, ground: Term, subst: dict[Term, Term]) -> bool:
    """Match a schema term against a ground term, extending ``subst`` (one-way unification)."""
    if _is_var(pattern):
        if pattern in subst:
            return subst[pattern] == ground
        subst[pattern] = ground
        return True
    if isinstance(pattern, tuple):
        if not isinstance(ground, tuple) or len(pattern) != len(ground):
            return False
        if pattern[0] != ground[0]:
            return False
        return all(unify(p, g, subst) for p, g in zip(pattern[1:], ground[1:], strict=True))
    return pattern == ground


def substitute(term: Term, subst: Mapping[Term, Term]) -> Term:
    """``term`` with every schema variable bound in ``subst`` replaced."""
    if _is_var(term):
        return subst.get(term, term)
    if isinstance(term, tuple):
        return (term[0], *(substitute(t, subst) for t in term[1:]))
    return term


def rename(term: Term, mapping: Mapping[str, Term]) -> Term:
    """``term`` with the atoms in ``mapping`` replaced (plan variable renaming)."""
    if isinstance(term, tuple):
        return (term[0], *(rename(t, mapping) for t in term[1:]))
    if isinstance(term, str):
        return mapping.get(term, term)
    return term


def instantiate(name: str, args: Sequence[Term], anchors: Iterable[Term] = ()) -> PlannedAction:
    """A ground :class:`PlannedAction` (id left empty) of the template ``name(args...)``.

    ``anchors`` are ground fluents that must match a precondition or an add-list fluent of the
    same functor; they bind the template variables that are not arguments of the name (the
    grasp and source pose of a putdown's ``holding``, the class of its ``placed``).

    Raises:
        SpliceError: no template of that name fits, or a variable stays unbound.
    """
    for schema in action_schemas().get(name, ()):
        if len(schema.params) != len(args):
            continue
        subst: dict[Term, Term] = {}
        if not all(unify(p, a, subst) for p, a in zip(schema.params, args, strict=True)):
            continue
        ok = True
        for anchor in anchors:
            cands = [
                f
                for f in (*schema.pre, *schema.add)
                if isinstance(f, tuple)
                and isinstance(anchor, tuple)
                and f[0] == anchor[0]
                and len(f) == len(anchor)
            ]
            if not any(unify(f, anchor, dict(subst)) for f in cands):
                ok = False
                break
            for f in cands:
                trial = dict(subst)
                if unify(f, anchor, trial):
                    subst = trial
                    break
        if not ok:
            continue
        pre = tuple(substitute(t, subst) for t in schema.pre)
        add = tuple(substitute(t, subst) for t in schema.add)
        dele = tuple(substitute(t, subst) for t in schema.delete)
        if any(_has_var(t) for t in (*pre, *add, *dele)):
            raise SpliceError(
                f"template {name}/{len(args)} leaves a variable unbound "
                f"with anchors {list(anchors)}"
            )
        return PlannedAction(id="", name=name, args=tuple(args), pre=pre, add=add, delete=dele)
    raise SpliceError(f"no action template {name}/{len(args)} fits {list(args)}")


def _has_var(t: Term) -> bool:
    if _is_var(t):
        return True
    return isinstance(t, tuple) and any(_has_var(x) for x in t[1:])


# -- the network ----------------------------------------------------------------------------
@dataclass(frozen=True)
class RegraspStep:
    """One regrasp of a chain: pick the part up with ``grasp`` from where it lies and put it
    down at the placement ``pose`` (a pose id) of class ``pose_class`` in ``slot`` of
    ``area``."""

    grasp: str
    pose: str
    pose_class: str
    area: str
    slot: str


class ExecNetwork:
    """A mutable copy of a :class:`Plan` that the execution planner narrows and extends.

    Attributes:
        actions: every action (executed or not) by id, in plan order.
        prior_to: set of ``(before, after)`` id pairs.
        variables: plan variable -> label set (tuple) or None.
        bindings: plan variable -> the value chosen (grasp id, pose id, slot).
        arcs: ``(var_a, var_b)`` -> set of ``(label_a, label_b)`` permitted pairs.
        executed: ids in execution order.
        spliced: ids the execution planner added.
    """

    def __init__(self, plan: Plan):
        self.plan = plan
        self.actions: dict[str, PlannedAction] = {a.id: a for a in plan.actions}
        self.order: list[str] = [a.id for a in plan.actions]
        self.prior_to: set[tuple[str, str]] = set(plan.prior_to)
        self.variables: dict[str, tuple[Term, ...] | None] = dict(plan.variables)
        self.bindings: dict[str, Term] = {}
        self.arcs: dict[tuple[str, str], set[tuple[Term, Term]]] = {}
        self.executed: list[str] = []
        self.spliced: list[str] = []
        #: pose variable of a spliced putdown -> (area, slot) the part lies in there
        self.slot_of: dict[str, tuple[str, str]] = {}
        #: action id -> the kinematic constraints the task planner posted for it
        self.kinematic: dict[str, list[Term]] = {}
        for action_id, term in plan.kinematic_constraints:
            self.kinematic.setdefault(str(action_id), []).append(term)
        self._next_id = 1 + max((_index(i) for i in self.order), default=0)

    # -- queries --------------------------------------------------------------------------
    def remaining(self) -> list[str]:
        """Ids not yet executed, in plan order."""
        done = set(self.executed)
        return [i for i in self.order if i not in done]

    def next_action(self) -> PlannedAction:
        """The action to run next by the paper's rule (sensing loses ties)."""
        left = self.remaining()
        defer = {i for i in left if self.actions[i].name == "locate"}
        return self.actions[select_next(left, self.prior_to, defer)]

    def mark_done(self, action_id: str) -> None:
        """Delete an executed action from the prior_to network."""
        if action_id in self.executed:
            raise IrasError(f"action {action_id} was already executed")
        self.executed.append(action_id)

    def undo_pickup(self, part: str) -> str | None:
        """The last executed pickup of ``part`` is undone (the part was put back where that
        pickup took it from, :meth:`Monitor.put_back`): it counts as not executed, so the
        chain it began is planned again. Returns its id (None: no executed pickup)."""
        for i in reversed(self.executed):
            a = self.actions.get(i)
            if a is not None and a.name == "pickup" and a.args[0] == part:
                self.executed.remove(i)
                return i
        return None

    def consumer_of_holding(self, pickup: PlannedAction) -> PlannedAction | None:
        """The action that needs what ``pickup`` establishes (``holding(Part, Grasp, Pos)``):
        the remaining action whose preconditions contain that fluent."""
        return self.consumer_of_holding_fluent(("holding", *pickup.args), pickup.id)

    def consumer_of_holding_fluent(self, held: Term, producer: str) -> PlannedAction | None:
        """The remaining action other than ``producer`` whose preconditions contain ``held``."""
        for i in self.remaining():
            a = self.actions[i]
            if a.id != producer and held in a.pre:
                return a
        return None

    def constraints_of(self, action_id: str) -> list[Term]:
        """The kinematic constraints posted for ``action_id`` (none for spliced actions: the
        execution planner chose their grasps and poses itself)."""
        return list(self.kinematic.get(action_id, ()))

    def new_var(self, prefix: str) -> str:
        """A fresh plan variable name ``<prefix>_<n>``, numbered after the existing ones."""
        pat = re.compile(rf"^{re.escape(prefix)}_(\d+)$")
        used = [int(m.group(1)) for v in self.variables if (m := pat.match(v))]
        name = f"{prefix}_{max(used, default=0) + 1}"
        self.variables[name] = None
        return name

    def bind(self, var: str, value: Term, label: Term | None = None) -> None:
        """Instantiate plan variable ``var`` to ``value``; its label set must permit
        ``label`` (the value itself for a grasp, the pose class for a pose)."""
        labels = self.variables.get(var)
        lab = value if label is None else label
        if labels is not None and lab not in labels:
            raise IrasError(f"{lab!r} is not in the label set of {var}")
        self.bindings[var] = value

    def constrain_arc(self, var_a: str, var_b: str, pairs: Iterable[tuple[Term, Term]]) -> None:
        """Post (intersect) the arc constraint between two variables."""
        pairs = set(pairs)
        key = (var_a, var_b)
        self.arcs[key] = pairs if key not in self.arcs else self.arcs[key] & pairs

    # -- splice ---------------------------------------------------------------------------
    def _fresh_id(self) -> str:
        i = f"a{self._next_id}"
        self._next_id += 1
        return i

    def _add(self, action: PlannedAction) -> PlannedAction:
        a = replace(action, id=self._fresh_id())
        self.actions[a.id] = a
        self.spliced.append(a.id)
        return a

    def splice_regrasp(self, pickup_id: str, chain: Sequence[RegraspStep]) -> list[str]:
        """Insert a regrasp chain before the pickup ``pickup_id`` (Sec. VIII, item 3).

        For every step a pickup from the part's current pose variable and a putdown into a
        slot of the regrasp area are added; the original pickup then takes the part from the
        last putdown's pose. The new actions inherit the original pickup's prior_to
        predecessors, run in chain order and precede it, so no step of the task plan is
        clobbered. Returns the new action ids, in order.

        Raises:
            SpliceError: ``pickup_id`` is not a pending pickup, or a template does not fit.
        """
        if pickup_id not in self.actions or pickup_id in self.executed:
            raise SpliceError(f"{pickup_id} is not a pending action")
        orig = self.actions[pickup_id]
        if orig.name != "pickup" or len(orig.args) != 3:
            raise SpliceError(f"{pickup_id} is {orig.text}, not a pickup")
        part, _final_grasp, from_pos = orig.args
        preds = {a for a, b in self.prior_to if b == pickup_id}
        new_ids: list[str] = []
        prev = None
        for step in chain:
            g = self.new_var("grasp")
            p = self.new_var("pos")
            # the grasp is chosen (a one-label set); a pose variable's labels are pose
            # classes, as the task planner's are; the slot is a constant of the cell
            self.variables[g] = (step.grasp,)
            self.variables[p] = (step.pose_class,)
            self.bindings.update({g: step.grasp, p: step.pose})
            pick = self._add(self._pickup(part, g, from_pos))
            put = self._add(
                instantiate(
                    "putdown",
                    (part, step.area, step.slot, p),
                    anchors=[
                        ("holding", part, g, from_pos),
                        ("placed", part, step.area, step.pose_class, p),
                    ],
                )
            )
            for a in (pick, put):
                new_ids.append(a.id)
            if prev is None:
                for x in preds:
                    self.prior_to.add((x, pick.id))
            else:
                self.prior_to.add((prev, pick.id))
            self.prior_to.add((pick.id, put.id))
            self.slot_of[p] = (step.area, step.slot)
            prev = put.id
            from_pos = p
        if prev is not None:
            self.prior_to.add((prev, pickup_id))
            self.actions[pickup_id] = self._retarget(orig, from_pos)
        pos = self.order.index(pickup_id)
        self.order[pos:pos] = new_ids
        return new_ids

    def _pickup(self, part: Term, grasp: Term, from_pos: Term) -> PlannedAction:
        """A pickup of the template; taking a part out of a slot of an area frees the slot
        (``slot_free`` added: putdown consumes it, pickup frees it again, as the cell's
        knowledge base says of its areas)."""
        a = instantiate("pickup", (part, grasp, from_pos))
        # the pickup template's check (actions.pl: uncertainty_check(pickup, [Object, Grasp,
        # Pos])), which the schemas of the validator do not carry
        a = replace(
            a, uncertainty_check=("uncertainty_check", "pickup", ("[]", part, grasp, from_pos))
        )
        if from_pos in self.slot_of:
            area, slot = self.slot_of[from_pos]
            a = replace(a, add=(*a.add, ("slot_free", area, slot)))
        return a

    def splice_set_down(
        self, consumer_id: str, part: str, area: str, slot: str, pose_class: str, pose_id: str
    ) -> list[str]:
        """Put the held ``part`` down and pick it up again before ``consumer_id`` (a regrasp of
        a held part: the grasp it is held with does not serve the consumer any more).

        A putdown into ``slot`` at ``pose_id`` (class ``pose_class``) and a pickup with a new
        grasp variable (the old one's label set, left unbound: the execution planner decides
        it) are added; the consumer then needs what the new pickup holds, and its posted
        constraints follow the new grasp variable. Returns the two new ids.

        Raises:
            SpliceError: the consumer does not need ``part`` held.
        """
        consumer = self.actions[consumer_id]
        old = next(
            (
                t
                for t in consumer.pre
                if isinstance(t, tuple) and t[0] == "holding" and t[1] == part
            ),
            None,
        )
        if old is None:
            raise SpliceError(f"{consumer.text} does not need {part} held")
        _, _, g_old, from_pos = old
        p = self.new_var("pos")
        g = self.new_var("grasp")
        self.variables[p] = (pose_class,)
        self.variables[g] = self.variables.get(g_old)
        self.bindings[p] = pose_id
        put = self._add(
            instantiate(
                "putdown",
                (part, area, slot, p),
                anchors=[old, ("placed", part, area, pose_class, p)],
            )
        )
        self.slot_of[p] = (area, slot)
        pick = self._add(self._pickup(part, g, p))
        new = ("holding", part, g, p)
        swap = {g_old: g, from_pos: p}
        self.actions[consumer_id] = replace(
            consumer,
            pre=tuple(new if t == old else t for t in consumer.pre),
            delete=tuple(new if t == old else t for t in consumer.delete),
            uncertainty_check=rename(consumer.uncertainty_check, swap),
        )
        if consumer_id in self.kinematic:
            self.kinematic[consumer_id] = [rename(c, swap) for c in self.kinematic[consumer_id]]
        for i, a in self.actions.items():  # after whatever established the old grasp
            if old in a.add and i not in (put.id, pick.id):
                self.prior_to.add((i, put.id))
        self.prior_to.add((put.id, pick.id))
        self.prior_to.add((pick.id, consumer_id))
        pos = self.order.index(consumer_id)
        self.order[pos:pos] = [put.id, pick.id]
        return [put.id, pick.id]

    def move_putdown(self, action_id: str, slot: str, pose_id: str) -> None:
        """Put the pending putdown ``action_id`` into another slot of its area, at
        ``pose_id`` (same pose class): its name, preconditions and delete list follow."""
        a = self.actions[action_id]
        part, area, old, pvar = a.args
        self.actions[action_id] = replace(
            a,
            args=(part, area, slot, pvar),
            pre=tuple(
                ("slot_free", area, slot) if t == ("slot_free", area, old) else t for t in a.pre
            ),
            delete=tuple(
                ("slot_free", area, slot) if t == ("slot_free", area, old) else t for t in a.delete
            ),
        )
        self.bindings[str(pvar)] = pose_id
        if pvar in self.slot_of:
            self.slot_of[pvar] = (area, slot)
            for i in self.remaining():  # the pickup from it frees the new slot
                b = self.actions[i]
                if b.name == "pickup" and b.args[2] == pvar:
                    self.actions[i] = replace(
                        b,
                        add=tuple(
                            ("slot_free", area, slot) if t == ("slot_free", area, old) else t
                            for t in b.add
                        ),
                    )

    def unsplice_pending(self, part: str) -> list[str]:
        """Remove the spliced actions of ``part`` not yet executed (a failed pickup makes
        the chain obsolete); the original pickup takes the part from where the first removed
        pickup would have, or, when the chain's pickup was done and the part was put back
        where it came from (:meth:`Monitor.put_back`), from where that pickup took it.
        Returns the removed ids."""
        done = set(self.executed)
        gone = [i for i in self.spliced if i not in done and self.actions[i].args[0] == part]
        if not gone:
            return []
        picks = [self.actions[i] for i in gone if self.actions[i].name == "pickup"]
        if not picks:
            picks = [
                self.actions[i]
                for i in reversed(self.executed)
                if i in self.spliced
                and self.actions[i].name == "pickup"
                and self.actions[i].args[0] == part
            ]
        from_pos = picks[0].args[2] if picks else None
        succ = {b for a, b in self.prior_to if a in gone and b not in gone}
        preds = {a for a, b in self.prior_to if b in gone and a not in gone}
        self.prior_to = {(a, b) for a, b in self.prior_to if a not in gone and b not in gone}
        for target in succ:
            for x in preds:
                self.prior_to.add((x, target))
            t = self.actions[target]
            if t.name == "pickup" and t.args[0] == part and from_pos is not None:
                self.actions[target] = self._retarget(t, from_pos)
        for i in gone:
            del self.actions[i]
            self.order.remove(i)
            self.spliced.remove(i)
        return gone

    def _retarget(self, pickup: PlannedAction, new_pos: str) -> PlannedAction:
        """The pickup taking the part from ``new_pos``; its consumer's holding fluent follows."""
        old_pos = pickup.args[2]
        new = self._pickup(pickup.args[0], pickup.args[1], new_pos)
        new = replace(
            new,
            id=pickup.id,
            uncertainty_check=rename(pickup.uncertainty_check, {old_pos: new_pos}),
            geometric=tuple(rename(c, {old_pos: new_pos}) for c in pickup.geometric),
        )
        if pickup.id in self.kinematic:
            self.kinematic[pickup.id] = [
                rename(c, {old_pos: new_pos}) for c in self.kinematic[pickup.id]
            ]
        old_held = ("holding", *pickup.args)
        new_held = ("holding", *new.args)
        for i in self.remaining():
            a = self.actions[i]
            if old_held in a.pre or old_held in a.delete:
                self.actions[i] = replace(
                    a,
                    pre=tuple(new_held if t == old_held else t for t in a.pre),
                    delete=tuple(new_held if t == old_held else t for t in a.delete),
                )
        return new

    # -- export ---------------------------------------------------------------------------
    def to_plan(self) -> Plan:
        """The augmented plan (every action, executed or not) for the validator."""
        acts = tuple(self.actions[i] for i in self.order)
        return Plan(
            goal=self.plan.goal,
            actions=acts,
            prior_to=tuple(sorted(self.prior_to, key=lambda p: (_index(p[0]), _index(p[1])))),
            variables=dict(self.variables),
            neq=self.plan.neq,
            kinematic_constraints=self.plan.kinematic_constraints,
            initial=self.plan.initial,
            stats=dict(self.plan.stats),
            links=self.plan.links,
            declobbered=self.plan.declobbered,
        )

    def arc_lines(self) -> list[str]:
        """Fig. 14 c's listing: ``arc(grasp_4 / pos_2, {block_g18 / pose_3, ...})``."""
        out = []
        for (a, b), pairs in self.arcs.items():
            shown = ", ".join(f"{x} / {y}" for x, y in sorted(pairs, key=str)[:6])
            more = f", ... ({len(pairs)})" if len(pairs) > 6 else ""
            out.append(f"arc({a} / {b}, {{{shown}{more}}})")
        return out


def _index(action_id: str) -> int:
    m = re.match(r"^a(\d+)$", str(action_id))
    return int(m.group(1)) if m else 0


__all__ = [
    "LIST",
    "ExecNetwork",
    "RegraspStep",
    "Schema",
    "SpliceError",
    "action_schemas",
    "instantiate",
    "rename",
    "substitute",
    "unify",
]
