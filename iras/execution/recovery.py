"""Recovery from mating errors: a small fine-motion search guided by the force reading.

The paper recovers from mating errors with the fine-motion method of its ref. [15]
(Sec. VIII item 5, Sec. IX). iras does this: when the cell reports a jam (the arm stopped
with the peg pressed against the hole), the peg is backed off along the hole axis past the
depth it reached, and the insertion is tried again from a lateral offset in the plane of the
hole: first the offset the lateral force points to (the wall pushes the peg back towards the
hole axis: offset = force / stiffness estimate), then points of an Archimedean spiral about
the hole axis (pitch :data:`~iras.execution.tolerances.SPIRAL_PITCH`, up to
:data:`~iras.execution.tolerances.SPIRAL_MAX_RADIUS`). Each retry is a straight move along the
mate vector, checked as any motion is; a retry the cell refuses (the peg would hit the block
outside the hole's corridor) moves on to the next point. The search reports when it runs out.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from iras.errors import IrasError
from iras.execution.tolerances import (
    FORCE_GUIDE_GAIN,
    SPIRAL_BACKOFF,
    SPIRAL_MAX_RADIUS,
    SPIRAL_PITCH,
    SPIRAL_STEP,
)
from iras.interfaces.errors import CommandRefused, MatingJammed
from iras.kinematics.errors import KinematicsError
from iras.kinematics.motion import linear_path


def spiral_offsets(
    pitch: float = SPIRAL_PITCH, step: float = SPIRAL_STEP, max_radius: float = SPIRAL_MAX_RADIUS
) -> Iterator[tuple[float, float]]:
    """Points ``(u, v)`` (m) of an Archimedean spiral r = pitch·φ/2π, about ``step`` apart
    along the curve, from the centre out to ``max_radius``."""
    phi = 0.0
    while True:
        r = pitch * phi / (2 * math.pi)
        if r > max_radius:
            return
        yield (r * math.cos(phi), r * math.sin(phi))
        b = pitch / (2 * math.pi)
        phi += step / math.hypot(r, b)


def spiral_tries(max_radius: float, pitch: float = SPIRAL_PITCH, step: float = SPIRAL_STEP) -> int:
    """The number of points of :func:`spiral_offsets` out to ``max_radius`` (m)."""
    return sum(1 for _ in spiral_offsets(pitch, step, max_radius))


@dataclass
class MateSearch:
    """What the fine-motion search did: the offsets tried (m, world), the jams met, and the
    offset that worked (None when it ran out)."""

    tried: list[list[float]] = field(default_factory=list)
    jams: int = 0
    refused: int = 0
    found: list[float] | None = None


def _basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = axis / np.linalg.norm(axis)
    e = np.eye(3)[int(np.argmin(np.abs(a)))]
    u = np.cross(a, e)
    u /= np.linalg.norm(u)
    return u, np.cross(a, u)


def insert_with_search(
    monitor,
    part: str,
    partner: str,
    T_tcp_mated: np.ndarray,
    axis_out: np.ndarray,
    first_jam: MatingJammed,
    depth_at_goal: float,
    max_tries: int = 40,
    max_radius: float = SPIRAL_MAX_RADIUS,
) -> MateSearch:
    """After ``first_jam``, search lateral offsets until the peg goes in (see the module
    docstring). The arm ends at the mated pose (shifted by the offset found).

    Args:
        T_tcp_mated: the TCP pose the insertion ends at.
        depth_at_goal: how deep the peg's tip is in the hole there (m); every retry starts
            with the tip SPIRAL_BACKOFF above the hole's entry.
        max_tries: retries at most.
        max_radius: the spiral's extent (m): the uncertainty reasoning sets it from the
            bound of the peg's lateral error (:func:`spiral_tries` gives the tries it takes).

    Raises:
        IrasError: the search ran out (the caller reports it as a failed mate).
    """
    search = MateSearch(jams=1)
    axis_out = np.asarray(axis_out, dtype=float)
    axis_out = axis_out / np.linalg.norm(axis_out)
    u, v = _basis(axis_out)
    held_ignore = (f"part/{partner}",)
    jam = first_jam
    offset = np.zeros(3)
    guided = True
    spiral = spiral_offsets(max_radius=max_radius)
    next(spiral)  # the centre was the first try
    for _ in range(max_tries):
        wr = monitor.read_wrench_world()
        lateral = wr[:3] - (wr[:3] @ axis_out) * axis_out
        back = max(0.0, float(jam.depth)) + SPIRAL_BACKOFF
        try:
            monitor.retreat(back, direction=axis_out, held_ignore=held_ignore, acting_on=part)
        except (KinematicsError, CommandRefused) as e:
            raise IrasError(f"cannot back off from the jam: {e}") from None
        if guided and np.linalg.norm(lateral) > 0.5:
            offset = offset + FORCE_GUIDE_GAIN * lateral * 1.2
            guided = False
        else:
            try:
                a, b = next(spiral)
            except StopIteration:
                raise IrasError(
                    f"the spiral search ran out after {len(search.tried)} tries "
                    f"({search.jams} jams)"
                ) from None
            offset = a * u + b * v
        search.tried.append([float(x) for x in offset])
        T_goal = np.array(T_tcp_mated, dtype=float)
        T_goal[:3, 3] += offset
        T_above = T_goal.copy()
        T_above[:3, 3] += axis_out * (depth_at_goal + SPIRAL_BACKOFF)
        try:
            Q1 = monitor._timed_check(
                linear_path, monitor.scene, monitor.q(), T_above, monitor.opening, (), held_ignore
            )
            monitor._move(Q1, part)
            Q2 = monitor._timed_check(
                linear_path, monitor.scene, monitor.q(), T_goal, monitor.opening, (), held_ignore
            )
            monitor._move(Q2, part)
        except MatingJammed as e:
            jam = e
            search.jams += 1
            continue
        except (KinematicsError, CommandRefused):
            search.refused += 1
            jam = MatingJammed(part, partner, 0.0, 0.0)
            continue
        search.found = [float(x) for x in offset]
        return search
    raise IrasError(
        f"the fine-motion search gave up after {len(search.tried)} tries "
        f"({search.jams} jams, {search.refused} refused)"
    )
