"""Geometry of the cell (paper Sec. IV, V, VIII): part and fixture models, stable poses,
grasps, the fixture pose solver and the grasp-placement graph G*.

The floor of iras: imports no other iras package but :mod:`iras.errors` and :mod:`iras.types`.
Pure functions over numpy arrays live in the submodules; this package re-exports the public
names. See ``docs/geometry.md``.
"""

from iras.geometry.cell import Area, CellModel, FixtureInstance, load_cell
from iras.geometry.errors import (
    CoplanarFacePairs,
    FixturePoseError,
    ImpossibleFacePairs,
    ModelFileError,
    UnknownFace,
    UnknownName,
)
from iras.geometry.fixture_pose import FixturePose, fixture_rotation, solve_fixture_pose
from iras.geometry.fixtures import FixtureModel, load_fixture
from iras.geometry.grasp_sets import fixture_grasps, fixture_pose_for, mate_grasps
from iras.geometry.grasps import (
    Grasp,
    GraspQuantization,
    grasp_by_id,
    grasp_is_free,
    grasps,
    pickup_grasps,
    world_tcp,
)
from iras.geometry.gripper import GripperModel, gripper_collision_boxes, named_gripper_boxes
from iras.geometry.mates import MatedPose, mated_pose, mated_world_pose
from iras.geometry.parts import PartModel, load_part, load_parts
from iras.geometry.poses import pose_matrix, register_pose, resolve_pose
from iras.geometry.stable_poses import (
    StablePoseClass,
    canonicalize,
    classify_orientation,
    part_symmetries,
    placement_transform,
    placement_yaws,
    pose_class,
    stable_pose_classes,
)

__all__ = [
    "Area",
    "CellModel",
    "CoplanarFacePairs",
    "FixtureInstance",
    "FixtureModel",
    "FixturePose",
    "FixturePoseError",
    "Grasp",
    "GraspQuantization",
    "GripperModel",
    "ImpossibleFacePairs",
    "MatedPose",
    "ModelFileError",
    "PartModel",
    "StablePoseClass",
    "UnknownFace",
    "UnknownName",
    "canonicalize",
    "classify_orientation",
    "fixture_grasps",
    "fixture_pose_for",
    "fixture_rotation",
    "grasp_by_id",
    "grasp_is_free",
    "grasps",
    "gripper_collision_boxes",
    "load_cell",
    "load_fixture",
    "load_part",
    "load_parts",
    "mate_grasps",
    "mated_pose",
    "mated_world_pose",
    "named_gripper_boxes",
    "part_symmetries",
    "pickup_grasps",
    "placement_transform",
    "placement_yaws",
    "pose_class",
    "pose_matrix",
    "register_pose",
    "resolve_pose",
    "solve_fixture_pose",
    "stable_pose_classes",
    "world_tcp",
]
