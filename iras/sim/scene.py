"""What the simulator hands to a camera renderer: the objects in the cell and where they are.

The simulated cell (:mod:`iras.sim.cell`) and the renderers (:mod:`iras.sim.cameras`) meet
only here. A renderer is any object with ``render(objects, T_world_camera, rng)``; the cell
attaches one per camera name and calls it from ``take_image``. The sensing pipelines
(:mod:`iras.sensing`) see what ``render`` returns (pixels and the camera model), never the
objects passed to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from iras.types import Mat4


@dataclass(frozen=True)
class SceneObject:
    """One rigid object in the cell, as a renderer sees it.

    Attributes:
        name: the object's name (a part name, ``"clamp"``, ...).
        mesh: its ``trimesh.Trimesh`` in its own frame (m).
        T_world_object: its pose (4x4, world frame, m).
        part: the part model (:class:`iras.geometry.parts.PartModel`) when the object is a
            part, carrying its faces and fiducial marks; None for fixtures and the like.
    """

    name: str
    mesh: Any
    T_world_object: Mat4
    part: Any = None


class CameraSource(Protocol):
    """A renderer the cell can attach to a camera name."""

    def render(
        self,
        objects: Sequence[SceneObject],
        T_world_camera: Mat4 | None,
        rng: np.random.Generator,
    ) -> Any:
        """Render the objects as seen from ``T_world_camera`` (None: the camera's own fixed
        pose, e.g. the overhead camera) and return the image with its camera model."""
        ...
