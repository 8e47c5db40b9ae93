"""The event log of the simulated cell: everything that happened, in order."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Event:
    """One entry of the log.

    Attributes:
        t: simulated time of the event (s since the cell was made).
        kind: what happened (``"move"``, ``"move_refused"``, ``"grasp"``, ``"slip"``,
            ``"bump"``, ``"fall"``, ``"jam"``, ...; the list is in ``docs/simulator.md``).
        data: the values that describe it (plain Python values: str, float, list, dict).
    """

    t: float
    kind: str
    data: dict[str, Any] = field(default_factory=dict)
