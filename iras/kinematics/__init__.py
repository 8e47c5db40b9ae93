"""The PUMA 762 of the cell: model (URDF, Pinocchio), closed-form and iterative inverse
kinematics, collision checking (python-fcl) and the reachability constraints of the paper's
Fig. 6 (``reachable``, ``mate_reachable``).

Imports only ``iras.geometry``, ``iras.errors`` and ``iras.types`` from the rest of iras.
"""

from iras.kinematics.ik import CONFIG_NAMES, CONFIGS, IKSolutions, solve_batch, solve_single
from iras.kinematics.iterative import solve_iterative
from iras.kinematics.model import Puma762, default_puma762, load_puma762

__all__ = [
    "CONFIGS",
    "CONFIG_NAMES",
    "IKSolutions",
    "Puma762",
    "default_puma762",
    "load_puma762",
    "solve_batch",
    "solve_iterative",
    "solve_single",
]
