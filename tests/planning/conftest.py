"""Shared plans for the planner tests (each planned once per session, without the cache)."""

from __future__ import annotations

import pytest

PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]


@pytest.fixture(scope="session")
def paper():
    """The plan of the paper's goal (Sec. VII) and its info."""
    from iras.planning import plan_goal

    return plan_goal("paper", use_cache=False)


@pytest.fixture(scope="session")
def plan_of():
    """plan_of(goal) -> Plan, planned once per goal in this session."""
    from iras.planning import plan_goal

    memo: dict[str, object] = {}

    def get(goal: str):
        if goal not in memo:
            memo[goal] = plan_goal(goal, use_cache=False)[0]
        return memo[goal]

    return get


def ids_by(plan, name: str, part: str | None = None) -> list[str]:
    """Ids of the actions named ``name`` whose first argument is ``part``."""
    return [a.id for a in plan.actions if a.name == name and (part is None or a.args[0] == part)]


def one(plan, name: str, part: str | None = None):
    """The single action named ``name`` (on ``part``)."""
    found = [a for a in plan.actions if a.name == name and (part is None or a.args[0] == part)]
    assert len(found) == 1, f"expected one {name}({part}), got {[a.text for a in found]}"
    return found[0]
