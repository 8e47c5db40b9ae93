"""The value types of a G* query: a placement-orientation pair, one regrasp, a regrasp path
(:mod:`iras.geometry.gstar`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from iras.types import Mat4


@dataclass(frozen=True)
class Placement:
    """A placement-orientation pair: the part resting in pose class ``cls``, turned by
    ``yaw`` (rad, in [0, 2π)) about world Z.

    Attributes:
        cls: pose class name (``"block_bottom"``).
        yaw: rotation about world Z of the class's canonical pose (rad).
        k: yaw index of a G* vertex (``yaw = k · yaw_step``), or None for a placement that
            is not a vertex (a located P0).
    """

    cls: str
    yaw: float
    k: int | None = None

    @property
    def label(self) -> str:
        """A symbol for the placement: ``block_bottom_r030`` (yaw in whole degrees) for a
        vertex, ``block_bottom_t12.5`` (one decimal) otherwise."""
        deg = math.degrees(self.yaw)
        if self.k is not None:
            return f"{self.cls}_r{round(deg):03d}"
        return f"{self.cls}_t{deg:.1f}"


class RegraspStep(NamedTuple):
    """One regrasp: pick the part up with ``grasp`` (from the previous placement, P0 for the
    first step) and put it down in ``placement`` in the regrasp area (any free x, y).

    Attributes:
        grasp: the grasp id chosen for this pick-and-place.
        placement: where the part is put down.
        alternatives: every grasp feasible for this pick-and-place (the edge label), ``grasp``
            first; the execution planner may pick another after its own checks.
    """

    grasp: str
    placement: Placement
    alternatives: tuple[str, ...]


@dataclass(frozen=True)
class RegraspPath:
    """The shortest regrasp sequence from P0 to a grasp that permits the next action.

    Attributes:
        part: part name.
        start: P0 as a placement.
        steps: the regrasps, in order (empty when the part can be picked up at once).
        final_grasp: the grasp for the last pickup (from the last step's placement, or from
            P0 when there are no steps); it is in the goal set.
        final_alternatives: every goal grasp feasible for that pickup, ``final_grasp`` first.
        vertices: the G* vertex ids of the steps' placements.
        goal: the goal placement when Pf was given as placements (else None).
        T_world_part0: when P0 was given as a pose, the canonical frame of the part there
            (:meth:`GStar.placement_of`): the first grasp applies to this frame, which differs
            from the given pose by a part symmetry when the part rests on a face equivalent
            to its class's representative face. None otherwise.
    """

    part: str
    start: Placement
    steps: tuple[RegraspStep, ...]
    final_grasp: str
    final_alternatives: tuple[str, ...]
    vertices: tuple[int, ...] = ()
    goal: Placement | None = None
    T_world_part0: Mat4 | None = field(default=None, compare=False, repr=False)

    @property
    def n_regrasps(self) -> int:
        """Number of regrasps (putdown-pickup pairs) before the final pickup."""
        return len(self.steps)

    def pairs(self) -> list[tuple[str, Placement]]:
        """The steps as ``(grasp_id, placement)`` pairs."""
        return [(s.grasp, s.placement) for s in self.steps]

    def pickups(self) -> list[tuple[str, Placement]]:
        """Every pickup in order as ``(grasp_id, placement picked from)``, the final one
        included: ``[(g1, P0), (g2, P1), …, (final_grasp, Pn)]``."""
        places = [self.start, *(s.placement for s in self.steps)]
        grasps_ = [*(s.grasp for s in self.steps), self.final_grasp]
        return list(zip(grasps_, places, strict=True))
