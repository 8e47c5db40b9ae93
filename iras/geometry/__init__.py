"""Geometry of the cell (paper Sec. IV, V, VIII): part and fixture models, stable poses,
grasps, the fixture pose solver and the grasp-placement graph G*.

The floor of iras: imports no other iras package but :mod:`iras.errors` and :mod:`iras.types`.
Pure functions over numpy arrays live in the submodules; this package re-exports the public
names. See ``docs/geometry.md``.
"""

from iras.geometry.cell import Area, CellModel, FixtureInstance, load_cell
from iras.geometry.fixtures import FixtureModel, load_fixture
from iras.geometry.grasps import (
    Grasp,
    GraspQuantization,
    grasp_by_id,
    grasp_is_free,
    grasps,
    pickup_grasps,
)
from iras.geometry.gripper import GripperModel, gripper_collision_boxes, named_gripper_boxes
from iras.geometry.parts import PartModel, load_part, load_parts
from iras.geometry.stable_poses import (
    StablePoseClass,
    canonicalize,
    classify_orientation,
    placement_transform,
    pose_class,
    stable_pose_classes,
)

__all__ = [
    "Area",
    "CellModel",
    "FixtureInstance",
    "FixtureModel",
    "Grasp",
    "GraspQuantization",
    "GripperModel",
    "PartModel",
    "StablePoseClass",
    "canonicalize",
    "classify_orientation",
    "grasp_by_id",
    "grasp_is_free",
    "grasps",
    "gripper_collision_boxes",
    "load_cell",
    "load_fixture",
    "load_part",
    "load_parts",
    "named_gripper_boxes",
    "pickup_grasps",
    "placement_transform",
    "pose_class",
    "stable_pose_classes",
]
