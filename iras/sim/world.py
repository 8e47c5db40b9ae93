"""The simulated cell's world state: the truth the simulator keeps.

Only simulator-side code reads it: the cell itself (:mod:`iras.sim.cell`), the episode checks
(:meth:`~iras.sim.cell.KinematicCell.violations`) and the truth sensor. The execution layer
never does; it sees the cell through :class:`~iras.interfaces.cell.CellInterface`.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

from iras.types import Mat4, Vec6


@dataclass
class WorldState:
    """Everything that is true in the simulated cell (world frame on the table top, z up;
    metres, radians).

    Attributes:
        q: the arm's joint angles (6,), rad.
        gripper_opening: distance between the jaw pads (m).
        held: the part between the closed jaws, or None.
        T_tcp_held: pose of the held part in the TCP frame, or None.
        T_world_part: pose of every part (held ones included), by part name.
        resting_class: stable pose class (``"block_bottom"``) of each part lying free on the
            table; None when it is held, in a fixture, mated or off the table.
        fixture_part: the part in each fixture (between its jaws, resting on it), or None.
        clamped: whether each fixture's jaws are closed.
        mated: held part -> the part it was inserted into (kept after release).
    """

    q: Vec6
    gripper_opening: float
    held: str | None = None
    T_tcp_held: Mat4 | None = None
    T_world_part: dict[str, Mat4] = field(default_factory=dict)
    resting_class: dict[str, str | None] = field(default_factory=dict)
    fixture_part: dict[str, str | None] = field(default_factory=dict)
    clamped: dict[str, bool] = field(default_factory=dict)
    mated: dict[str, str] = field(default_factory=dict)

    def copy(self) -> WorldState:
        """A deep copy (the arrays are copied too)."""
        return copy.deepcopy(self)

    def fixture_of(self, part: str) -> str | None:
        """The fixture holding ``part``, or None."""
        for fx, p in self.fixture_part.items():
            if p == part:
                return fx
        return None

    def same_as(self, other: WorldState, tol: float = 0.0) -> bool:
        """True when both states are equal (arrays to ``tol``)."""
        if (
            self.held != other.held
            or self.resting_class != other.resting_class
            or self.fixture_part != other.fixture_part
            or self.clamped != other.clamped
            or self.mated != other.mated
            or set(self.T_world_part) != set(other.T_world_part)
        ):
            return False
        if not np.allclose(self.q, other.q, atol=tol, rtol=0):
            return False
        if abs(self.gripper_opening - other.gripper_opening) > tol:
            return False
        if (self.T_tcp_held is None) != (other.T_tcp_held is None):
            return False
        if self.T_tcp_held is not None and not np.allclose(
            self.T_tcp_held, other.T_tcp_held, atol=tol, rtol=0
        ):
            return False
        return all(
            np.allclose(T, other.T_world_part[n], atol=tol, rtol=0)
            for n, T in self.T_world_part.items()
        )
