"""Fixtures of the sensing tests: renderers, stored exemplars and calibration, scenes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.geometry import load_part, placement_transform, stable_pose_classes
from iras.interfaces.camera import SceneObject
from iras.sim.cameras import CameraRenderer
from iras.sim.studio import SimulatedStudio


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


#: The part models that share a cell (a scenario): the classification of one of them is
#: against these (``peg`` and ``peg2`` look alike and never share one).
CELL_MODELS = (("block", "peg"), ("block2", "peg2"), ("block6", "peg6"))


def cell_models(part: str) -> tuple[str, ...]:
    """The models of the cell ``part`` is tested in."""
    return next(c for c in CELL_MODELS if part in c)


def all_classes(parts=("block", "peg")) -> list[tuple[str, str]]:
    return [(n, c.name) for n in parts for c in stable_pose_classes(load_part(n))]


def every_class() -> list[tuple[str, str]]:
    """(model, class) of every shipped part model."""
    from iras.geometry.parts import known_parts

    return all_classes(tuple(known_parts()))


def angle_error(a: float, b: float) -> float:
    """|a - b| modulo 2π (rad)."""
    return abs(math.remainder(a - b, 2 * math.pi))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
