"""Refusals and failures of the simulated cell; each says why and carries the values."""

from __future__ import annotations

from collections.abc import Sequence

from iras.errors import IrasError


class CellError(IrasError):
    """Root of the errors a cell (simulated or real) raises for a command."""

    exit_code = 1


class CommandRefused(CellError):
    """The cell refuses a command that the real cell could not carry out; nothing moved."""


class PathRefused(CommandRefused):
    """A motion path is refused (collision, joint limit, bad input).

    Args:
        index: index of the offending configuration: of the commanded waypoint for a limit
            or input error, of the densified path (see ``docs/simulator.md``) for a collision.
        reason: what is wrong (the message of the underlying kinematics error).
        config: the offending configuration (rad).
        kind: ``"limit"``, ``"collision"``, ``"input"``, ``"clamped"`` or ``"unreachable"``.
        link, obstacle: the colliding pair (collisions).
        joint, limits: the joint and its ``(lower, upper)`` limits (rad) (limit violations).
    """

    def __init__(
        self,
        index: int,
        reason: str,
        config: Sequence[float],
        kind: str = "collision",
        link: str | None = None,
        obstacle: str | None = None,
        joint: str | None = None,
        limits: tuple[float, float] | None = None,
    ):
        self.index, self.reason = int(index), reason
        self.config = tuple(float(v) for v in config)
        self.kind = kind
        self.link, self.obstacle = link, obstacle
        self.joint, self.limits = joint, limits
        super().__init__(f"move refused at path point {index}: {reason}")


class NothingToClamp(CommandRefused):
    """``clamp`` was commanded with no part between the fixture's jaws."""

    def __init__(self, fixture: str):
        self.fixture = fixture
        super().__init__(f"clamp {fixture!r} refused: there is no part between its jaws")


class FixtureStateError(CommandRefused):
    """A fixture command that does not fit its state (unclamping an open fixture, ...)."""

    def __init__(self, fixture: str, state: str, command: str):
        self.fixture, self.state, self.command = fixture, state, command
        super().__init__(f"{command} {fixture!r} refused: the fixture is {state}")


class GripperRefused(CommandRefused):
    """A gripper command outside the gripper's range."""

    def __init__(self, opening: float, max_opening: float):
        self.opening, self.max_opening = float(opening), float(max_opening)
        super().__init__(
            f"gripper opening {opening:.4f} m refused: the range is [0, {max_opening:.4f}] m"
        )


class MatingJammed(CellError):
    """The held part jammed while being mated; the arm stopped where the force rose.

    Args:
        part: the held part.
        partner: the part it was being mated with.
        depth: insertion depth reached (m).
        force: the axial force at the stop (N).
    """

    def __init__(self, part: str, partner: str, depth: float, force: float):
        self.part, self.partner = part, partner
        self.depth, self.force = float(depth), float(force)
        super().__init__(
            f"mating {part} into {partner} jammed at depth {depth * 1000:.1f} mm "
            f"(axial force {force:.1f} N); the arm stopped"
        )


class CameraUnavailable(CellError):
    """No renderer is attached for the camera asked for."""

    def __init__(self, camera: str, known: Sequence[str]):
        self.camera, self.known = camera, sorted(known)
        super().__init__(
            f"no image source for camera {camera!r}; attached: {', '.join(self.known) or 'none'}"
        )


class PlacementRefused(CommandRefused):
    """``place`` (a scenario command) would put a part where it cannot rest.

    Args:
        part: the part to place.
        reason: why (overlaps another part, off the table, the part is held, ...).
        other: the object it would overlap, when that is the reason.
    """

    def __init__(self, part: str, reason: str, other: str | None = None):
        self.part, self.reason, self.other = part, reason, other
        super().__init__(f"place {part!r} refused: {reason}")


class ClampRefused(CommandRefused):
    """``clamp`` found a part between the jaws but cannot fixture it (geometry says why)."""

    def __init__(self, fixture: str, part: str, reason: str):
        self.fixture, self.part, self.reason = fixture, part, reason
        super().__init__(f"clamp {fixture!r} on {part!r} refused: {reason}")


class GripperBlocked(CommandRefused):
    """Opening the jaws would drive a finger into an obstacle.

    Args:
        opening: the commanded opening (m).
        link: the gripper object that would collide (``"gripper/finger_pos"``).
        obstacle: what it would hit.
    """

    def __init__(self, opening: float, link: str, obstacle: str):
        self.opening, self.link, self.obstacle = float(opening), link, obstacle
        super().__init__(
            f"gripper opening {opening:.4f} m refused: {link} would collide with {obstacle}"
        )
