"""Errors of the kinematics layer; each carries the values that explain it."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from iras.errors import IrasError


class KinematicsError(IrasError):
    """Root of the kinematics errors."""

    exit_code = 1


class NotWithinJointLimits(KinematicsError):
    """A joint value is outside its limits.

    Args:
        joint: joint name (``"joint3"``).
        value: the offending value (rad).
        lower: lower limit (rad).
        upper: upper limit (rad).
    """

    def __init__(self, joint: str, value: float, lower: float, upper: float):
        self.joint, self.value, self.lower, self.upper = joint, float(value), lower, upper
        super().__init__(
            f"{joint} = {value:.6f} rad ({np.degrees(value):.2f} deg) is outside its limits "
            f"[{lower:.6f}, {upper:.6f}] rad "
            f"([{np.degrees(lower):.1f}, {np.degrees(upper):.1f}] deg)"
        )


class IterativeIKFailed(KinematicsError):
    """Pinocchio's iterative IK did not converge.

    Args:
        error: the final 6-D error norm.
        iterations: iterations used.
    """

    def __init__(self, error: float, iterations: int):
        self.error, self.iterations = float(error), int(iterations)
        super().__init__(
            f"iterative IK did not converge: error {error:.3e} after {iterations} iterations"
        )


class CollisionError(KinematicsError):
    """A configuration (or a configuration on a path) collides.

    Args:
        link: the arm, gripper or held-part object that collides.
        obstacle: what it collides with.
        config: the joint configuration (rad).
    """

    def __init__(self, link: str, obstacle: str, config: Sequence[float]):
        self.link, self.obstacle = link, obstacle
        self.config = tuple(float(v) for v in config)
        q = ", ".join(f"{v:.4f}" for v in self.config)
        super().__init__(f"{link} collides with {obstacle} at q = [{q}] rad")


class DiscontinuousPath(KinematicsError):
    """A Cartesian straight line cannot be followed in one configuration family.

    Args:
        fraction: where along the line (0..1) the family was lost.
        reason: what happened (a jump, a limit, out of reach).
    """

    def __init__(self, fraction: float, reason: str):
        self.fraction, self.reason = float(fraction), reason
        super().__init__(f"straight-line move fails at {fraction:.1%} of its length: {reason}")


class NoFreePath(KinematicsError):
    """No candidate joint path between two configurations is free of collisions.

    Args:
        attempts: ``(candidate name, why it failed)`` for each candidate tried.
    """

    def __init__(self, attempts: list[tuple[str, str]]):
        self.attempts = list(attempts)
        why = "; ".join(f"{name}: {reason}" for name, reason in self.attempts)
        super().__init__(f"no collision-free joint path: {why}")
