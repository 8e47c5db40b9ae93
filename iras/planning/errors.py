"""Errors of the task planner."""

from __future__ import annotations

from iras.errors import IrasError


class PlanningFailed(IrasError):
    """The planner ended without a plan.

    Args:
        goal: the goal, as text.
        reason: why (the planner's ``no_plan`` reason, as text).
    """

    exit_code = 1

    def __init__(self, goal: str, reason: str):
        self.goal, self.reason = goal, reason
        super().__init__(f"no plan for {goal}: {reason}")


class PlanningTimeout(IrasError):
    """The planner did not finish within its time limit (a rule body that loops, say).

    Args:
        goal: the goal, as text.
        seconds: the limit (s).
        rules: the user rule files loaded (the usual suspects).
    """

    exit_code = 2

    def __init__(self, goal: str, seconds: float, rules: tuple[str, ...]):
        self.goal, self.seconds, self.rules = goal, seconds, rules
        where = f"; rule files: {', '.join(rules)} (a rule body may loop)" if rules else ""
        super().__init__(f"planning {goal} did not finish within {seconds:g} s{where}")


class BadGoal(IrasError):
    """A goal that is neither a known goal name nor a well-formed goal term."""

    def __init__(self, text: str, why: str):
        self.text, self.why = text, why
        super().__init__(f"bad goal {text!r}: {why}")


class InvalidPlan(IrasError):
    """A plan that the validator rejects, with every reason found.

    Args:
        reasons: one line per problem.
    """

    exit_code = 1

    def __init__(self, reasons: list[str]):
        self.reasons = list(reasons)
        super().__init__("invalid plan: " + "; ".join(self.reasons))
