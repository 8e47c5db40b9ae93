"""A sensor that reads the simulator's truth, with configurable noise (Sec. IX's contract).

:class:`TruthSensor` implements :class:`iras.interfaces.sensor.Sensor` for the kinematic simulator:
``locate(part)`` reads the part's true pose from the cell's world state, canonicalizes it into
a stable pose class and a placement ``(x, y, theta)`` as
:func:`iras.geometry.placement_transform` takes it, and adds Gaussian noise to ``x``, ``y``
(``noise_xy_m``, m, per axis) and ``theta`` (``noise_theta_rad``), each draw clipped at
:data:`~iras.sim.tolerances.TRUTH_NOISE_CLIP` standard deviations, and reports the bounds
``±TRUTH_NOISE_CLIP`` sigma about what it reports (``PartDetection.bounds``: they hold the
truth, which it read, by construction). It is the only sensor that
may read ``cell.world``: it stands in for vision when vision is not wanted (fast batches, and
runs whose figures must not depend on vision's accuracy).

It fails as a real sensor would rather than guess: a part held in the gripper, fixtured in
the clamp or not resting on a stable face raises :class:`~iras.errors.SensingFailure`.

Placement convention: ``x, y`` are the table point under the part's centre of mass and
``theta`` the yaw of the class's canonical placement, so that
``placement_transform(pose_class(part, cls), theta, (x, y))`` is the sensed pose.
"""

from __future__ import annotations

import math
import time

import numpy as np

from iras.errors import InvalidValue, SensingFailure, UnknownPart
from iras.geometry import load_part
from iras.geometry.stable_poses import canonicalize, classify_orientation
from iras.geometry.transforms import rotz
from iras.interfaces.sensor import PartDetection
from iras.sim.tolerances import TRUTH_NOISE_CLIP


def placement_of(
    part_name, T_world_part: np.ndarray, model=None
) -> tuple[str, float, float, float]:
    """``(pose_class, x, y, theta)`` of a part resting at ``T_world_part`` (see the module
    docstring for the convention); ``model`` is the part's model (a PartModel) when
    ``part_name`` is an instance name (``peg_a`` of ``peg2``).

    Raises:
        SensingFailure: the pose rests on no stable face (reason ``"no_match"``).
    """
    part = model if model is not None else load_part(part_name)
    T = np.asarray(T_world_part, dtype=float)
    if classify_orientation(part, T[:3, :3]) is None:
        raise SensingFailure(part_name, "no_match", "the part does not rest on a stable face")
    cls, yaw, Tc = canonicalize(part, T)
    offset = rotz(yaw) @ cls.T_table_part[:3, 3]
    x = float(Tc[0, 3] - offset[0])
    y = float(Tc[1, 3] - offset[1])
    theta = math.atan2(math.sin(yaw), math.cos(yaw))
    return cls.name, x, y, theta


class TruthSensor:
    """Locate parts from the simulator's world state, with Gaussian noise clipped at
    :data:`~iras.sim.tolerances.TRUTH_NOISE_CLIP` sigma, and its bounds (see the module
    docstring).

    Args:
        cell: the simulated cell (:class:`iras.sim.cell.KinematicCell`); its ``world`` is read.
        noise_xy_m: standard deviation of the position noise per axis (m, >= 0).
        noise_theta_rad: standard deviation of the yaw noise (rad, >= 0).
        seed: seed of the noise generator.
    """

    source = "truth"

    def __init__(self, cell, noise_xy_m: float = 0.0, noise_theta_rad: float = 0.0, seed: int = 0):
        for what, v in (("noise_xy_m", noise_xy_m), ("noise_theta_rad", noise_theta_rad)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InvalidValue(what, v, "must be a finite number >= 0")
        self.cell = cell
        self.noise_xy_m = float(noise_xy_m)
        self.noise_theta_rad = float(noise_theta_rad)
        self.rng = np.random.default_rng(seed)
        self.requests = 0

    def locate(self, part: str, hint_xy: tuple[float, float] | None = None) -> PartDetection:
        """Where ``part`` rests now (see the class docstring).

        Raises:
            UnknownPart: the cell has no such part.
            SensingFailure: the part is held, fixtured, or not at rest on a stable face.
        """
        t0 = time.perf_counter()
        self.requests += 1
        world = self.cell.world
        poses = world.T_world_part
        if part not in poses:
            raise UnknownPart(part, list(poses))
        if world.held == part:
            raise SensingFailure(part, "not_found", "the part is in the gripper")
        if part in _clamped(world):
            raise SensingFailure(part, "not_found", "the part is clamped in a fixture")
        cls, x, y, theta = placement_of(part, poses[part], self.cell.parts.get(part))
        k = TRUTH_NOISE_CLIP
        if self.noise_xy_m:
            x += float(
                np.clip(
                    self.rng.normal(0.0, self.noise_xy_m), -k * self.noise_xy_m, k * self.noise_xy_m
                )
            )
            y += float(
                np.clip(
                    self.rng.normal(0.0, self.noise_xy_m), -k * self.noise_xy_m, k * self.noise_xy_m
                )
            )
        if self.noise_theta_rad:
            s_th = self.noise_theta_rad
            theta += float(np.clip(self.rng.normal(0.0, s_th), -k * s_th, k * s_th))
            theta = math.atan2(math.sin(theta), math.cos(theta))
        hx, hth = k * self.noise_xy_m, k * self.noise_theta_rad
        bounds = ((x - hx, y - hx, theta - hth), (x + hx, y + hx, theta + hth))
        ms = (time.perf_counter() - t0) * 1e3
        return PartDetection(
            part,
            cls,
            x,
            y,
            theta,
            source=self.source,
            ms=ms,
            info={"noise_xy_m": self.noise_xy_m, "noise_theta_rad": self.noise_theta_rad},
            bounds=bounds,
        )


def _clamped(world) -> set[str]:
    clamped = getattr(world, "clamped", {})
    fixture_part = getattr(world, "fixture_part", {})
    return {p for f, p in fixture_part.items() if p and clamped.get(f)}


__all__ = ["TruthSensor", "placement_of"]
