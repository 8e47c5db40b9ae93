"""The one registry of Python predicates that Prolog may call.

Prolog reaches Python only through ``iras_call/3`` (``iras/logic/prolog/bridge.pl``), which calls
:func:`dispatch` with a registered name and a list of arguments. Each layer that offers
predicates (geometry, kinematics, ...) keeps a module-level mapping ``PREDICATES`` of
``name -> PredicateSpec`` in a module listed in :data:`PROVIDERS`; this module collects them
lazily, on the first call, so importing iras has no side effects.

Values crossing the bridge are plain data: atoms arrive as ``str``, lists as ``list``,
numbers as ``int``/``float``; results should be ``str`` (returned to Prolog as atoms),
numbers, lists, tuples (``a-b`` pairs) or ``dict`` (Prolog dicts). ``docs/predicates.md``
lists every registered predicate; :func:`table_markdown` writes that table.
"""

from __future__ import annotations

import importlib
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from iras.errors import IrasError

#: Modules that define a ``PREDICATES`` mapping. Add a layer's module here to expose it.
PROVIDERS: tuple[str, ...] = (
    "iras.logic.builtin_predicates",
    "iras.geometry.predicates",
    "iras.kinematics.predicates",
)


@dataclass(frozen=True)
class PredicateSpec:
    """One Python predicate that Prolog may call.

    Attributes:
        func: the Python function; called with the Prolog arguments positionally.
        args: the Prolog-side signature with pldoc modes, e.g. ``("+Part:atom",
            "-Grasps:list")``: the ``+``/``?`` arguments are passed to ``func`` in order, the
            one ``-`` argument (last) is unified with its result.
        doc: one sentence saying what the predicate means.
    """

    func: Callable[..., Any]
    args: tuple[str, ...]
    doc: str


class UnknownPredicate(IrasError):
    """Prolog asked for a Python predicate that is not registered."""

    def __init__(self, name: str, known: list[str]):
        self.name, self.known = name, sorted(known)
        super().__init__(
            f"no Python predicate {name!r} is registered; known: {', '.join(self.known)}"
        )


_registry: dict[str, PredicateSpec] | None = None
_pending = threading.local()


def registry() -> dict[str, PredicateSpec]:
    """Return all registered predicates, importing the provider modules on first use."""
    global _registry
    if _registry is None:
        collected: dict[str, PredicateSpec] = {}
        for module_name in PROVIDERS:
            module = importlib.import_module(module_name)
            for name, spec in module.PREDICATES.items():
                if name in collected:
                    raise IrasError(f"Python predicate {name!r} registered twice ({module_name})")
                collected[name] = spec
        _registry = collected
    return _registry


def dispatch(name: str, args: list[Any]) -> Any:
    """Call the registered predicate ``name`` with ``args``; the entry point for Prolog.

    Raises:
        UnknownPredicate: ``name`` is not registered.
        IrasError: whatever the predicate raises (janus hands it to Prolog as an error term).
    """
    spec = registry().get(name)
    if spec is None:
        _pending.error = UnknownPredicate(name, list(registry()))
        raise _pending.error
    inputs = [a for a in spec.args if not a.startswith("-")]
    if len(args) != len(inputs):
        _pending.error = IrasError(
            f"Python predicate {name!r} takes {len(inputs)} input argument(s) "
            f"({', '.join(spec.args)}), got {len(args)}: {args!r}"
        )
        raise _pending.error
    try:
        return spec.func(*args)
    except IrasError as exc:
        # janus hands Prolog only the class name and message; keep the object so that
        # the engine can re-raise it, with its attributes, when it reaches Python again.
        _pending.error = exc
        raise


def take_pending_error() -> IrasError | None:
    """Return (and forget) the last IrasError a predicate raised in this thread."""
    exc = getattr(_pending, "error", None)
    _pending.error = None
    return exc


def table_markdown() -> str:
    """Return the registry as a Markdown table (name, arguments, meaning)."""
    rows = ["| name | arguments | meaning |", "| --- | --- | --- |"]
    for name, spec in sorted(registry().items()):
        rows.append(f"| `{name}` | `{', '.join(spec.args)}` | {spec.doc} |")
    return "\n".join(rows) + "\n"
