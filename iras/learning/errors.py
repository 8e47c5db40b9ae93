"""The learner's error: a demonstration that does not determine a goal."""

from __future__ import annotations

from iras.errors import IrasError


class LearnError(IrasError):
    """The demonstration does not determine a goal (exit 2): names the moment and what is
    missing, e.g. ``at t = 12.34 s: peg was released in mid-air ...``.

    Args:
        t: the moment (s from the demonstration's start).
        problem: what is missing or wrong.
    """

    exit_code = 2

    def __init__(self, t: float, problem: str):
        self.t, self.problem = float(t), problem
        super().__init__(
            f"the demonstration does not determine a goal: at t = {t:.2f} s: {problem}"
        )
