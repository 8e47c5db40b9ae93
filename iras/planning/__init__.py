"""The assembly task planner's Python side (Sec. IV, VII).

The search itself is Prolog (``iras/logic/prolog/planner.pl``, actions in ``iras/logic/prolog/actions.pl``); here:

- :func:`plan_goal` ``(goal="paper", rules=None, use_cache=True, options=None) -> (Plan,
  PlanInfo)``, the entry point;
- :class:`Plan` / :class:`PlannedAction`, the partial-order plan (stable fields, see
  ``docs/task-planner.md``);
- :func:`validate` ``(plan) -> list[Problem]`` and :func:`validate_or_raise`, the independent
  plan validator.
"""

from __future__ import annotations

from iras.planning.errors import BadGoal, InvalidPlan, PlanningFailed
from iras.planning.plan import Plan, PlannedAction
from iras.planning.planner import PlanInfo, plan_goal
from iras.planning.validate import Problem, validate, validate_or_raise

__all__ = [
    "BadGoal",
    "InvalidPlan",
    "Plan",
    "PlanInfo",
    "PlannedAction",
    "PlanningFailed",
    "Problem",
    "plan_goal",
    "validate",
    "validate_or_raise",
]
