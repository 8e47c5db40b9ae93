"""The commands a robotic assembly cell accepts, as an abstract class.

The execution layer talks to a cell only through :class:`CellInterface`: the kinematic
simulator (:class:`iras.sim.cell.KinematicCell`) implements it, and so could a driver for a
real PUMA 762 cell (VAL II over a serial line, a pneumatic gripper with a width sensor, a
wrist force/torque sensor, two cameras). Nothing here reveals world state a real cell could
not measure: there is no "where is the part" query.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

from iras.types import FloatArray, JointBatch, Vec6


class CellInterface(ABC):
    """A robot cell: arm, parallel-jaw gripper, fixtures, force/torque sensor, cameras.

    Units: radians, metres, newtons, newton-metres. Every command either completes or raises
    a :class:`~iras.interfaces.errors.CellError` (a :class:`~iras.interfaces.errors.CommandRefused` leaves
    the cell unchanged).
    """

    @abstractmethod
    def joint_positions(self) -> Vec6:
        """The arm's measured joint angles (rad)."""

    @abstractmethod
    def move(self, path: JointBatch) -> None:
        """Move the arm through the joint-space waypoints ``path`` (N, 6), rad, linearly
        interpolated; the first waypoint may be the current configuration.

        Raises:
            PathRefused: a waypoint is outside the joint limits or the path collides.
            MatingJammed: the held part jammed during a mating motion (the arm stopped).
        """

    @abstractmethod
    def open_gripper(self, opening: float | None = None) -> float:
        """Open the jaws to ``opening`` (m; fully when None); returns the measured opening."""

    @abstractmethod
    def close_gripper(self) -> float:
        """Close the jaws until they stop; returns the measured jaw width (m): about the
        part's width when a part was grasped, about 0 when nothing was between the jaws."""

    @abstractmethod
    def gripper_opening(self) -> float:
        """The measured jaw opening (m)."""

    @abstractmethod
    def clamp(self, fixture: str) -> None:
        """Close the fixture's jaws on the part in it.

        Raises:
            NothingToClamp: no part is between the jaws.
        """

    @abstractmethod
    def unclamp(self, fixture: str) -> None:
        """Open the fixture's jaws."""

    @abstractmethod
    def read_force_torque(self) -> FloatArray:
        """The wrist force/torque reading ``(fx, fy, fz, tx, ty, tz)`` in the TCP frame."""

    @abstractmethod
    def take_image(self, camera: str, at_xy: Sequence[float] | None = None) -> Any:
        """An image from ``camera`` (``"overhead"``, ``"gripper"``).

        For the gripper camera, ``at_xy`` (m, world) is required: the arm first moves the
        camera straight above that table point, looking down, at the cell's gripper-camera
        height.

        Raises:
            CameraUnavailable: no image source is attached for that camera.
            PathRefused: the gripper camera cannot be brought above ``at_xy``.
        """
