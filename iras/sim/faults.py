"""Fault hooks of the simulated cell and their probabilities.

Three faults (``docs/simulator.md``): a grasp that **slips** (the jaws close on nothing, or
the part drops while being lifted), a resting part **bumped** to a new nearby pose by a
motion passing close to it, and a **jam** while a peg is mated. Each is drawn from the cell's
seeded random stream, so an episode with the same seed and commands repeats exactly.

This module holds the rates (:class:`FaultRates`, :func:`parse_faults`; light, for the command
line); the faults are drawn where they happen: the bump in :mod:`iras.sim.bumps`, the slip
where the jaws close (:func:`iras.sim.gripper.close_gripper`) and where the arm lifts
(:func:`iras.sim.arm.move`), the jam along a mating motion
(:func:`iras.sim.mating.check_mating`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from iras.errors import InvalidValue


@dataclass(frozen=True)
class FaultRates:
    """Probabilities in [0, 1] of each fault, per opportunity.

    Attributes:
        slip: per successful grasp (``close_gripper`` on a part).
        bump: per resting part that a motion passes close to.
        jam: per mating motion (a held peg entering a hole).
    """

    slip: float = 0.0
    bump: float = 0.0
    jam: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise InvalidValue(f"fault rate {f.name}", v, "must be a number in [0, 1]")
            if not math.isfinite(v) or not 0.0 <= v <= 1.0:
                raise InvalidValue(f"fault rate {f.name}", v, "must be a number in [0, 1]")
            object.__setattr__(self, f.name, float(v))

    def as_spec(self) -> str:
        """The rates as ``"slip=0.1,bump=0,jam=0"`` (what :func:`parse_faults` reads)."""
        return ",".join(f"{f.name}={getattr(self, f.name):g}" for f in fields(self))


#: The fault names :func:`parse_faults` accepts.
FAULT_NAMES: tuple[str, ...] = tuple(f.name for f in fields(FaultRates))


def parse_faults(spec: str) -> FaultRates:
    """Parse ``"slip=0.1,bump=0.1,jam=0.1"`` (any subset, any order; ``""`` or ``"none"``:
    no faults) into :class:`FaultRates`.

    Raises:
        InvalidValue: an unknown fault name, a name given twice, a missing ``=``, or a value
            that is not a number in [0, 1] (NaN included).
    """
    if not isinstance(spec, str):
        raise InvalidValue("fault spec", spec, "must be a string like 'slip=0.1,jam=0.05'")
    text = spec.strip()
    if text in ("", "none"):
        return FaultRates()
    rates: dict[str, float] = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep:
            raise InvalidValue("fault spec", spec, f"{item.strip()!r} is not name=value")
        if name not in FAULT_NAMES:
            raise InvalidValue("fault name", name, f"known faults: {', '.join(FAULT_NAMES)}")
        if name in rates:
            raise InvalidValue("fault spec", spec, f"{name} is given twice")
        try:
            v = float(value.strip())
        except ValueError:
            raise InvalidValue(f"fault rate {name}", value.strip(), "not a number") from None
        if not math.isfinite(v) or not 0.0 <= v <= 1.0:
            raise InvalidValue(f"fault rate {name}", value.strip(), "must be in [0, 1]")
        rates[name] = v
    return FaultRates(**rates)
