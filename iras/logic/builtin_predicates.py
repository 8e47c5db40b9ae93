"""Predicates of the bridge itself: used by its plunit suite and by ``iras doctor`` to prove
that Prolog can call Python and get results and errors back.
"""

from __future__ import annotations

import math

from iras.errors import InvalidValue
from iras.logic.registry import PredicateSpec


def hypot(x: float, y: float) -> float:
    """Return sqrt(x² + y²); raises :class:`InvalidValue` for a NaN input."""
    for label, v in (("x", x), ("y", y)):
        if not isinstance(v, (int, float)) or math.isnan(v):
            raise InvalidValue(f"argument {label} of hypot", v, "must be a number, not NaN")
    return math.hypot(x, y)


def versions() -> dict[str, str]:
    """Return the versions of the Python packages the bridge depends on."""
    from importlib.metadata import version

    return {"janus_swi": version("janus-swi"), "iras": version("iras")}


PREDICATES = {
    "hypot": PredicateSpec(
        hypot,
        ("+X:number", "+Y:number", "-H:float"),
        "H is the Euclidean norm of (X, Y); bridge self-test.",
    ),
    "versions": PredicateSpec(
        versions, ("-Versions:dict",), "Versions of janus-swi and iras as seen from Python."
    ),
}
