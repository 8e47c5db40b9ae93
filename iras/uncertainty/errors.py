"""Errors raised by the uncertainty layer, each a subclass of :class:`iras.errors.IrasError`
carrying the values that explain it."""

from __future__ import annotations

from typing import Any

from iras.errors import IrasError


class UncertaintyError(IrasError):
    """Root of the errors of :mod:`iras.uncertainty`."""


class InvalidInterval(UncertaintyError):
    """An interval of a box that is not a finite ``lo <= hi`` pair.

    Args:
        name: the variable.
        lo: its lower bound as given.
        hi: its upper bound as given.
        why: the rule it breaks (``"lo > hi"``, ``"not finite"``, ...).
    """

    def __init__(self, name: str, lo: Any, hi: Any, why: str):
        self.name, self.lo, self.hi, self.why = name, lo, hi, why
        super().__init__(f"invalid interval of {name!r}: [{lo!r}, {hi!r}] ({why})")


class DuplicateVariable(UncertaintyError):
    """A variable named twice in a box, or with two different intervals in a merge.

    Args:
        name: the variable.
        first: its first interval ``(lo, hi)``.
        second: the other interval ``(lo, hi)``.
    """

    def __init__(self, name: str, first: Any, second: Any):
        self.name, self.first, self.second = name, first, second
        super().__init__(f"variable {name!r} given twice: {first!r} and {second!r}")


class UnknownVariables(UncertaintyError):
    """Variable names that a kind of uncertainty does not have.

    Args:
        kind: the kind (``"object"``, ``"gripper"``, ``"fixture"``, ``"held"``).
        unknown: the names given that it lacks.
        allowed: its variables.
    """

    def __init__(self, kind: str, unknown: Any, allowed: Any):
        self.kind, self.unknown, self.allowed = kind, sorted(unknown), tuple(allowed)
        super().__init__(
            f"{kind} uncertainty has no variable(s) {', '.join(map(repr, self.unknown))}; "
            f"its variables: {', '.join(self.allowed)}"
        )


class MissingVariables(UncertaintyError):
    """A box lacks variables that an expression or a condition needs.

    Args:
        what: what needs them (``"pickup condition"``).
        missing: the names not in the box.
        have: the names the box has.
    """

    def __init__(self, what: str, missing: Any, have: Any):
        self.what, self.missing, self.have = what, sorted(missing), sorted(have)
        super().__init__(
            f"{what} needs variable(s) {', '.join(self.missing)} that the box lacks; "
            f"the box has: {', '.join(self.have) or 'none'}"
        )


class InvalidExpression(UncertaintyError):
    """An expression outside the class the bounds are sound for (an angle variable that
    appears twice in one chain, a name used both as an angle and a translation, ...).

    Args:
        what: the expression or chain.
        why: what is wrong, with the names.
    """

    def __init__(self, what: str, why: str):
        self.what, self.why = what, why
        super().__init__(f"invalid expression {what}: {why}")


class RotationTooLarge(UncertaintyError):
    """A rotation bound that the propagation formulas cannot enclose (a relative rotation
    that may reach half a turn, an angle interval of a full turn or more).

    Args:
        what: which rotation (``"relative rotation at pickup"``).
        value: the offending bound (rad, or the trace bound).
        limit: the limit it breaks.
    """

    def __init__(self, what: str, value: float, limit: float):
        self.what, self.value, self.limit = what, value, limit
        super().__init__(f"{what}: bound {value!r} beyond the limit {limit!r}")


class UnsupportedGeometry(UncertaintyError):
    """A configuration the bounded-variable model of Sec. VI cannot represent (a fixture
    whose z axis is not vertical, a mated part whose hole axis is not vertical, ...).

    Args:
        what: which configuration.
        why: what is wrong, with the values.
    """

    def __init__(self, what: str, why: str):
        self.what, self.why = what, why
        super().__init__(f"unsupported {what}: {why}")
