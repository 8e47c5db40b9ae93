"""Goal terms as text, in the syntax of the shipped goals (``iras/logic/prolog/goals.pl``).

- :func:`goal_text` writes learned goal fluents (terms of :mod:`iras.planning.terms`: atoms
  ``str``, numbers, lists ``("[]", ...)``, compounds ``(functor, *args)``, pairs
  ``("-", a, b)``; ``None`` is an anonymous variable ``_``) as one Prolog list term;
- :func:`goal_terms` reads a goal name or goal term text into such terms (through the
  planner's own reader, ``plan_export:text_goal/2``, so exactly as the planner sees it);
- :func:`normalized_goal` is the form two goals are compared in: each fluent with its
  variables numbered, the assembly name (the first argument of ``assembled``) replaced by
  ``'$assembly'`` (a learned assembly is named ``<held>_in_<base>``, the shipped goals name
  theirs freely), the fluents sorted (a goal is a conjunction);
- :func:`read_goal_file` reads a goal file (``iras learn --out``; ``--goal FILE``).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, overload

from iras.errors import IrasError
from iras.planning.terms import LIST, Term

_PLAIN_ATOM = re.compile(r"[a-z][A-Za-z0-9_]*")


class GoalFileError(IrasError):
    """A goal file that cannot be read or holds no goal term (exit 2)."""

    def __init__(self, path: str | Path, problem: str):
        self.path, self.problem = str(path), problem
        super().__init__(f"goal file {self.path}: {problem}")


def _atom(a: str) -> str:
    if _PLAIN_ATOM.fullmatch(a):
        return a
    return "'" + a.replace("\\", "\\\\").replace("'", "\\'") + "'"


def _num(x: float | int) -> str:
    if isinstance(x, int) or (isinstance(x, float) and x.is_integer() and abs(x) < 1e15):
        return str(int(x))
    return repr(float(x))


def term_text(term: Term) -> str:
    """The Prolog text of a term (``-`` pairs written infix, lists with ``, ``)."""
    if term is None:
        return "_"
    if isinstance(term, bool):
        return "true" if term else "false"
    if isinstance(term, (int, float)):
        return _num(term)
    if isinstance(term, str):
        return _atom(term)
    if isinstance(term, tuple):
        if term and term[0] == LIST:
            return "[" + ", ".join(term_text(t) for t in term[1:]) + "]"
        if term[0] == "-" and len(term) == 3:
            return f"{term_text(term[1])}-{term_text(term[2])}"
        return f"{_atom(term[0])}(" + ", ".join(term_text(t) for t in term[1:]) + ")"
    raise TypeError(f"not a term: {term!r}")


def goal_text(fluents: list[Term]) -> str:
    """The goal as one list term: on one line for one fluent, else one fluent a line (the
    layout of ``goals.pl``)."""
    if len(fluents) == 1:
        return f"[{term_text(fluents[0])}]"
    return "[ " + ",\n  ".join(term_text(f) for f in fluents) + "\n]"


def _engine():
    from iras.planning.planner import engine

    return engine()


def _text(goal: str) -> str:
    from iras.planning.planner import resolve_goal

    return resolve_goal(goal)


def goal_terms(goal: str) -> list[Term]:
    """The fluents of a goal name or goal term text, as the planner reads them (variables
    become ``None``).

    Raises:
        BadGoal: neither a goal name nor a term.
    """
    from iras.errors import PrologError
    from iras.planning.errors import BadGoal
    from iras.planning.terms import from_json

    text = _text(goal)
    try:
        r = _engine().query_once(
            "plan_export:text_goal(T, _G0), (is_list(_G0) -> _G = _G0 ; _G = [_G0]), "
            "maplist(plan_export:term_json, _G, J)",
            T=text,
        )
    except PrologError as exc:
        raise BadGoal(text, f"not a goal name nor a goal term ({exc})") from None
    if not r.get("truth", True) or "J" not in r:
        raise BadGoal(text, "not a goal name nor a goal term")

    def fix(t: Any) -> Any:
        if t == "null":
            return None
        if isinstance(t, tuple):
            return tuple(fix(x) for x in t)
        return t

    return [fix(from_json(j)) for j in r["J"]]


def normalized_goal(goal: str) -> tuple[str, ...]:
    """The comparison form of a goal (see the module docstring): sorted fluent texts with
    numbered variables and the assembly name replaced."""
    from iras.errors import PrologError
    from iras.planning.errors import BadGoal

    text = _text(goal)
    q = (
        "plan_export:text_goal(T, _G0), (is_list(_G0) -> _G = _G0 ; _G = [_G0]), "
        "findall(_S, (member(_X, _G), copy_term(_X, _Y), "
        "(functor(_Y, assembled, _) -> setarg(1, _Y, '$assembly') ; true), "
        'numbervars(_Y, 0, _), format(string(_S), "~q", [_Y])), _Ss), msort(_Ss, L)'
    )
    try:
        r = _engine().query_once(q, T=text)
    except PrologError as exc:
        raise BadGoal(text, f"not a goal name nor a goal term ({exc})") from None
    return tuple(str(s) for s in r["L"])


def same_goal(a: str, b: str) -> bool:
    """True when the two goals are equal in :func:`normalized_goal` form."""
    return normalized_goal(a) == normalized_goal(b)


def read_goal_file(path: str | Path) -> str:
    """The goal term text of a goal file: lines starting with ``%`` are comments, a final
    full stop is optional.

    Raises:
        GoalFileError: the file cannot be read or holds nothing but comments.
    """
    p = Path(path)
    if p.is_dir():
        raise GoalFileError(p, "is a directory, not a goal file")
    try:
        raw = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise GoalFileError(p, "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GoalFileError(p, f"cannot be read ({exc})") from None
    body = "\n".join(ln for ln in raw.splitlines() if not ln.lstrip().startswith("%")).strip()
    if body.endswith("."):
        body = body[:-1].rstrip()
    if not body:
        raise GoalFileError(p, "holds no goal term (only comments or blank lines)")
    return body


def looks_like_goal_file(value: str) -> bool:
    """True when a ``--goal`` value names a file rather than a goal name or term: it is an
    existing file, or has no parenthesis or bracket and ends in ``.pl``/``.goal`` or holds a
    path separator."""
    if "(" in value or "[" in value:
        return False
    if Path(value).is_file():
        return True
    return value.endswith((".pl", ".goal")) or "/" in value


@overload
def goal_argument(value: str) -> str: ...
@overload
def goal_argument(value: None) -> None: ...
def goal_argument(value: str | None) -> str | None:
    """A ``--goal`` value as goal text: a file's goal term (:func:`read_goal_file`) when the
    value names a file (:func:`looks_like_goal_file`), else the value itself."""
    if value is None or not looks_like_goal_file(value):
        return value
    return read_goal_file(value)


__all__ = [
    "GoalFileError",
    "goal_argument",
    "goal_terms",
    "goal_text",
    "looks_like_goal_file",
    "normalized_goal",
    "read_goal_file",
    "same_goal",
    "term_text",
]
