"""What the simulator hands to a camera renderer: the objects in the cell and where they are.

The simulated cell (:mod:`iras.sim.cell`) and the renderers (:mod:`iras.sim.cameras`) meet
through the camera port :mod:`iras.interfaces.camera`, whose :class:`SceneObject` and
:class:`CameraSource` this module re-exports for the simulator's modules. A renderer is any
object with ``render(objects, T_world_camera, rng)``; the cell attaches one per camera name and
calls it from ``take_image``. The sensing pipelines (:mod:`iras.sensing`) see what ``render``
returns (pixels and the camera model), never the objects passed to it.
"""

from __future__ import annotations

from iras.interfaces.camera import CameraSource, SceneObject

__all__ = ["CameraSource", "SceneObject"]
