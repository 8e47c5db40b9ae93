"""The PUMA 762 of the cell: model (URDF, Pinocchio), closed-form and iterative inverse
kinematics, collision checking (python-fcl), the reachability constraints of the paper's
Fig. 6 (``reachable``, ``mate_reachable``), collision-checked motions and the G* feasibility
filter. See ``docs/kinematics.md``.

Imports only ``iras.geometry``, ``iras.errors`` and ``iras.types`` from the rest of iras.
"""

from iras.kinematics.collision import CollisionScene
from iras.kinematics.ik import CONFIG_NAMES, CONFIGS, IKSolutions, solve_batch, solve_single
from iras.kinematics.iterative import solve_iterative
from iras.kinematics.model import Q_READY, Puma762, default_puma762, load_puma762
from iras.kinematics.motion import (
    JointPath,
    approach_path,
    cartesian_line,
    densify,
    interpolate_joint_path,
    joint_path,
    linear_path,
    retreat_path,
)
from iras.kinematics.reach import GraspSet, ReachResult, mate_reachable, reachable
from iras.kinematics.regrasp_filter import RegraspAreaFilter, regrasp_area_filter

__all__ = [
    "CONFIGS",
    "CONFIG_NAMES",
    "Q_READY",
    "CollisionScene",
    "GraspSet",
    "IKSolutions",
    "JointPath",
    "Puma762",
    "ReachResult",
    "RegraspAreaFilter",
    "approach_path",
    "cartesian_line",
    "default_puma762",
    "densify",
    "interpolate_joint_path",
    "joint_path",
    "linear_path",
    "load_puma762",
    "mate_reachable",
    "reachable",
    "regrasp_area_filter",
    "retreat_path",
    "solve_batch",
    "solve_iterative",
    "solve_single",
]
