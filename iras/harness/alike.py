"""Instances of one part model look alike, so a goal's instance names stand for any of them:
the goal's ``peg_a`` may be whichever of the cell's alike pegs went there. The goal judge
(:func:`iras.harness.judge.judge_goal`) matches them one to one, condition by condition,
with the assignments of :func:`renamings` (the identity first).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping, Sequence
from typing import TYPE_CHECKING

from iras.planning.terms import Term

if TYPE_CHECKING:
    from iras.geometry.parts import PartModel


def atoms(term: Term) -> list[str]:
    """Every atom among the arguments of ``term``, depth first (the functors left out)."""
    out: list[str] = []
    if isinstance(term, tuple):
        for t in term[1:]:
            out += atoms(t)
    elif isinstance(term, str):
        out.append(term)
    return out


def interchangeable(parts: Mapping[str, PartModel]) -> dict[str, list[str]]:
    """Instance -> the cell's instances of the same model (itself first), for the models
    the cell's ``parts`` (instance -> model) hold more than one instance of."""
    by_model: dict[str, list[str]] = {}
    for name, model in parts.items():
        by_model.setdefault(model.name, []).append(name)
    out = {}
    for names in by_model.values():
        if len(names) > 1:
            for n in names:
                out[n] = [n] + [m for m in names if m != n]
    return out


def renamings(
    names: Sequence[str], twins: Mapping[str, list[str]], taken: Mapping[str, str]
) -> Iterator[dict[str, str]]:
    """Assignments of the goal instances ``names`` to alike cell instances (``twins``, from
    :func:`interchangeable`; the identity first), one to one with what earlier conditions
    took (``taken``: goal instance -> cell instance)."""
    names = list(dict.fromkeys(names))
    used = set(taken.values())
    options = []
    for n in names:
        if n in taken:
            options.append([taken[n]])
        else:
            options.append([m for m in twins[n] if m not in used] or [n])
    for combo in itertools.product(*options):
        if len(set(combo)) == len(combo):
            yield dict(zip(names, combo, strict=True))


def rename(term: Term, mapping: Mapping[str, str]) -> Term:
    """``term`` with its atom arguments renamed by ``mapping``."""
    if isinstance(term, tuple):
        return (term[0], *(rename(t, mapping) for t in term[1:]))
    if isinstance(term, str):
        return mapping.get(term, term)
    return term


def rename_all(goal: Sequence[Term], mapping: Mapping[str, str]) -> tuple[Term, ...]:
    """Every condition of ``goal`` renamed by ``mapping``."""
    return tuple(rename(t, mapping) for t in goal)


__all__ = ["atoms", "interchangeable", "rename", "rename_all", "renamings"]
