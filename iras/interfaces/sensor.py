"""What a sensor reports about a part, and the interface every sensor offers.

This is the contract between sensing and execution (Sec. VIII, IX): the execution planner asks
a :class:`Sensor` to ``locate`` a part when it needs it, and gets back a :class:`PartDetection`
(the part, its stable pose class and its planar pose on the table) or a
:class:`~iras.errors.SensingFailure` that says why not. Two sensors implement it: the 2-D
vision module (``iras.sensing``), which sees only images and camera models, and the truth
sensor of the simulator (``iras.sim.truth_sensor``), which reads the simulated world with
configurable noise. Neither module imports the other; both import this one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable


@dataclass(frozen=True)
class PartDetection:
    """One located part, as the paper's vision module reports it.

    Attributes:
        part: the part's name in the model database (``"block"``).
        pose_class: its stable pose class (named by the face on the table).
        x, y: the position of the part's centre of mass projected on the table, world frame
            (m), as :func:`iras.geometry.placement_transform` takes it.
        theta: the rotation about the world Z axis of the placement (rad, in (-pi, pi]),
            as :func:`iras.geometry.placement_transform` takes it.
        source: which sensor produced it (``"vision"``, ``"truth"``).
        ms: the time the sensing took (ms).
        info: anything else the sensor wants to report (features, residuals).
        bounds: ``((x_lo, y_lo, theta_lo), (x_hi, y_hi, theta_hi))``: the sensor's sound
            bounds of the true pose (m, rad; ``theta_lo <= theta <= theta_hi``, not wrapped),
            from its own residuals and its declared calibration
            (:class:`iras.interfaces.noise.NoiseSpec`), never from the truth; None when the
            sensor gives none (the uncertainty checks then say so and are skipped).
    """

    part: str
    pose_class: str
    x: float
    y: float
    theta: float
    source: str = ""
    ms: float = 0.0
    info: dict = field(default_factory=dict, compare=False)
    bounds: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None


@runtime_checkable
class Sensor(Protocol):
    """Something that can locate a part on the table of a cell.

    ``locate`` raises :class:`~iras.errors.SensingFailure` when it cannot say where ``part``
    is (overlap, out of view, no exemplar matches); it never returns a guess.
    ``hint_xy`` is an optional world (x, y) where the caller expects the part (m).
    """

    def locate(self, part: str, hint_xy: tuple[float, float] | None = None) -> PartDetection:
        """Locate ``part`` now and return its pose class and planar pose."""
        ...
