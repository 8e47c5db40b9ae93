"""Prolog terms as plain Python values.

The Prolog side (``iras/logic/prolog/plan_export.pl``) hands over terms as JSON-like data: atoms and
numbers as themselves, lists as lists, a compound ``f(a, b)`` as ``{"f": "f", "args": [a, b]}``.
Here they become hashable values: atoms ``str``, numbers ``int``/``float``, lists
``("[]", *items)`` and compounds ``(functor, *args)``, so facts can live in sets.
"""

from __future__ import annotations

from typing import Any

#: A term: an atom (``str``), a number, or a tuple (functor first; ``"[]"`` for a list).
Term = Any

LIST = "[]"


def from_json(value: Any) -> Term:
    """Return the hashable term of a JSON-form term."""
    if isinstance(value, dict):
        if "f" in value:
            return (str(value["f"]), *(from_json(a) for a in value["args"]))
        if "var" in value:
            return ("$VAR", int(value["var"]))
        raise ValueError(f"not a term: {value!r}")
    if isinstance(value, list):
        return (LIST, *(from_json(v) for v in value))
    return value


def to_json(term: Term) -> Any:
    """Inverse of :func:`from_json`."""
    if isinstance(term, tuple):
        if term and term[0] == LIST:
            return [to_json(t) for t in term[1:]]
        return {"f": term[0], "args": [to_json(t) for t in term[1:]]}
    return term


def to_text(term: Term) -> str:
    """Prolog-like text of a term (for messages and the readable plan)."""
    if isinstance(term, tuple):
        if term and term[0] == LIST:
            return "[" + ", ".join(to_text(t) for t in term[1:]) + "]"
        if term[0] == "-" and len(term) == 3:
            return f"{to_text(term[1])}-{to_text(term[2])}"
        return f"{term[0]}(" + ", ".join(to_text(t) for t in term[1:]) + ")"
    return str(term)
