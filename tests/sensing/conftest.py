"""Fixtures of the sensing tests: renderers, stored exemplars and calibration, scenes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.geometry import load_part, placement_transform, stable_pose_classes
from iras.interfaces.camera import SceneObject
from iras.sim.cameras import CameraRenderer, SimulatedStudio


@pytest.fixture(scope="session")
def gripper_renderer() -> CameraRenderer:
    return CameraRenderer("gripper")


@pytest.fixture(scope="session")
def overhead_renderer() -> CameraRenderer:
    return CameraRenderer("overhead")


@pytest.fixture(scope="session")
def studio(overhead_renderer, gripper_renderer) -> SimulatedStudio:
    """The simulated cameras, as the training session is handed them."""
    return SimulatedStudio(overhead_renderer, gripper_renderer)


@pytest.fixture(scope="session")
def exemplars():
    from iras.sensing import ExemplarSet

    return ExemplarSet.load()


@pytest.fixture(scope="session")
def calibration():
    from iras.sensing import TwoPlaneCalibration
    from iras.sensing.exemplars import CALIBRATION_FILE

    return TwoPlaneCalibration.load(CALIBRATION_FILE)


def part_object(part: str, cls_name: str, yaw: float, xy) -> SceneObject:
    """A part resting in class ``cls_name`` at yaw, centre of mass above xy."""
    p = load_part(part)
    cls = next(c for c in stable_pose_classes(p) if c.name == cls_name)
    return SceneObject(part, p.mesh, placement_transform(cls, yaw, xy), p)


def all_classes() -> list[tuple[str, str]]:
    return [(n, c.name) for n in ("block", "peg") for c in stable_pose_classes(load_part(n))]


def angle_error(a: float, b: float) -> float:
    """|a - b| modulo 2π (rad)."""
    return abs(math.remainder(a - b, 2 * math.pi))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
