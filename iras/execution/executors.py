"""The registry of executors and constraint evaluators: how each action of a plan is carried
out, and how each posted constraint kind is evaluated.

Each action name maps to one **executor**, the Python mirror of the rule that defines the
action on the Prolog side (``iras/logic/prolog/actions.pl`` and users' rule files). The six actions of
Fig. 5 have built-in executors (:mod:`iras.execution.builtin`); a user who adds an action in a
rule file ``my_rules.pl`` adds its executor in a Python module of the same stem beside it,
``my_rules.py``, which defines any of

* ``EXECUTORS = {"inspect": run_inspect, ...}``: action name -> ``fn(ctx, action)``, where
  ``ctx`` is the running :class:`~iras.execution.session.Execution` and ``action`` the
  :class:`~iras.planning.plan.PlannedAction`; it returns a short note (the action is done) or
  ``None`` (not done yet: the loop asks the scheduler again, e.g. after a replan), and raises
  an :class:`~iras.errors.IrasError` when the action fails; an executor may carry an
  ``uncertainty_effect`` attribute, ``fn(ctx, action)`` that updates ``ctx.unc``'s boxes
  (:mod:`iras.execution.uncertainty`) or ``"none"`` (the action moves nothing); without one,
  the boxes of the parts the action names are forgotten after it;
* ``CONSTRAINTS = {"reachable_rack/2": fn, ...}``: constraint kind -> evaluator (see
  :mod:`iras.execution.constraints`);
* ``JUDGES = {"inspected/1": fn, ...}``: goal fluent -> judge of the simulator's truth (used by
  the episode harness, :mod:`iras.harness.judge`).

A user module may also replace a built-in executor (same name): the last one loaded wins,
and the registry records where each came from.

Before the first command of an episode :func:`check_plan` checks that every action of the
plan has an executor and every posted constraint kind an evaluator, and names the first that
has none with the rule file that defines it.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from iras.errors import IrasError
from iras.execution.constraints import BUILTIN_CONSTRAINTS, Evaluator, kind_of
from iras.planning.plan import Plan, PlannedAction

Executor = Callable[[Any, PlannedAction], "str | None"]

BUILTIN = "iras (built in)"


class MissingExecutor(IrasError):
    """A plan needs an action or a constraint kind that nothing can carry out or evaluate.

    Attributes:
        what: ``"action"`` or ``"constraint"``.
        name: the action name or the constraint kind (``name/arity``).
        rule_file: the rule file that defines the action (or posts the constraint), if known.
    """

    exit_code = 2

    def __init__(self, what: str, name: str, rule_file: str | None, known: Sequence[str]):
        where = f" (defined in {rule_file})" if rule_file else ""
        module = f"{Path(rule_file).with_suffix('.py')}" if rule_file else "a Python module"
        table = "EXECUTORS" if what == "action" else "CONSTRAINTS"
        super().__init__(
            f"the plan needs {what} {name}{where}, which has no "
            f"{'executor' if what == 'action' else 'evaluator'}: add it to {table} in "
            f"{module} (known: {', '.join(sorted(known))}); nothing was moved"
        )
        self.what = what
        self.name = name
        self.rule_file = rule_file


class ExecutorModuleError(IrasError):
    """A user's executor module cannot be loaded or is ill-formed (names the file)."""

    exit_code = 2

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


@dataclass(frozen=True)
class Registry:
    """Executors, constraint evaluators and goal judges by name, with where each came from."""

    executors: Mapping[str, Executor]
    constraints: Mapping[str, Evaluator]
    judges: Mapping[str, Callable[..., Any]] = field(default_factory=dict)
    sources: Mapping[str, str] = field(default_factory=dict)

    def executor(self, name: str) -> Executor:
        try:
            return self.executors[name]
        except KeyError:
            raise MissingExecutor("action", name, None, list(self.executors)) from None

    def evaluator(self, kind: str) -> Evaluator:
        try:
            return self.constraints[kind]
        except KeyError:
            raise MissingExecutor("constraint", kind, None, list(self.constraints)) from None


def executor_module_of(rule_file: str | Path) -> Path | None:
    """The Python module beside a rule file (same stem, ``.py``), if there is one."""
    p = Path(rule_file).with_suffix(".py")
    return p if p.is_file() else None


def _load_module(path: Path) -> Any:
    name = f"iras_user_executors_{abs(hash(str(path.resolve())))}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ExecutorModuleError(str(path), "not a Python module")
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as e:  # a user's module: any error is an error of that file
        raise ExecutorModuleError(str(path), f"cannot be loaded: {type(e).__name__}: {e}") from None
    return module


def _table(module: Any, attr: str, path: Path) -> dict[str, Any]:
    t = getattr(module, attr, None)
    if t is None:
        return {}
    if not isinstance(t, Mapping):
        raise ExecutorModuleError(str(path), f"{attr} must be a dict, not {type(t).__name__}")
    for k, v in t.items():
        if not isinstance(k, str) or not callable(v):
            raise ExecutorModuleError(
                str(path), f"{attr}: every key must be a name and every value a function ({k!r})"
            )
        if attr != "EXECUTORS" and "/" not in k:
            raise ExecutorModuleError(str(path), f"{attr}: {k!r} must be written name/arity")
    return dict(t)


def load_registry(rule_files: Iterable[str | Path] = ()) -> Registry:
    """The built-in executors and evaluators, plus those of the Python module beside each rule
    file (in order; a later one replaces an earlier one of the same name).

    Raises:
        ExecutorModuleError: a module cannot be loaded or its tables are ill-formed.
    """
    from iras.execution.builtin import BUILTIN_EXECUTORS

    executors: dict[str, Executor] = dict(BUILTIN_EXECUTORS)
    constraints: dict[str, Evaluator] = dict(BUILTIN_CONSTRAINTS)
    judges: dict[str, Callable[..., Any]] = {}
    sources = {n: BUILTIN for n in (*executors, *constraints)}
    for rf in rule_files:
        path = executor_module_of(rf)
        if path is None:
            continue
        module = _load_module(path)
        for attr, into in (
            ("EXECUTORS", executors),
            ("CONSTRAINTS", constraints),
            ("JUDGES", judges),
        ):
            for k, v in _table(module, attr, path).items():
                into[k] = v
                sources[k] = str(path)
    return Registry(
        MappingProxyType(executors),
        MappingProxyType(constraints),
        MappingProxyType(judges),
        MappingProxyType(sources),
    )


def check_plan(
    plan: Plan, registry: Registry, rule_sources: Mapping[str, str] | None = None
) -> None:
    """Every action of ``plan`` has an executor and every posted constraint an evaluator.

    Args:
        rule_sources: action name -> the rule file defining it (for the message).

    Raises:
        MissingExecutor: the first action or constraint kind with none.
    """
    src = dict(rule_sources or {})
    for a in plan.actions:
        if a.name not in registry.executors:
            raise MissingExecutor("action", a.name, src.get(a.name), list(registry.executors))
    by_id = {a.id: a for a in plan.actions}
    for action_id, term in plan.kinematic_constraints:
        kind = kind_of(term)
        if kind not in registry.constraints:
            owner = by_id.get(action_id)
            raise MissingExecutor(
                "constraint",
                kind,
                src.get(owner.name) if owner is not None else None,
                list(registry.constraints),
            )


__all__ = [
    "BUILTIN",
    "Executor",
    "ExecutorModuleError",
    "MissingExecutor",
    "Registry",
    "check_plan",
    "executor_module_of",
    "load_registry",
]
