"""Iterative inverse kinematics with Pinocchio: damped least squares on the SE(3) error.

Used to refine a closed-form solution (e.g. when the shipped URDF is edited away from the DH
table the closed form assumes) and as the fallback for arms without a closed form. Works on
any :class:`~iras.kinematics.model.Puma762`-like object with a Pinocchio ``model``/``data`` and
a frame name.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from iras.kinematics.errors import IterativeIKFailed
from iras.kinematics.tolerances import (
    ITERATIVE_IK_DAMPING,
    ITERATIVE_IK_MAX_ITER,
    ITERATIVE_IK_TOL,
)
from iras.types import Mat4, Vec6


def solve_iterative(
    robot: Any,
    T_world_target: Mat4,
    q0: Vec6,
    frame: str = "tcp",
    tol: float = ITERATIVE_IK_TOL,
    max_iter: int = ITERATIVE_IK_MAX_ITER,
    damping: float = ITERATIVE_IK_DAMPING,
    raise_on_failure: bool = True,
) -> tuple[Vec6, float, int]:
    """Move ``q0`` until ``frame`` reaches ``T_world_target``.

    Newton steps ``dq = -J^T (J J^T + damping I)^-1 e`` with ``e = log6(T_current^-1 T_target)``
    expressed in the frame (right-invariant error), clamped to the joint limits.

    Args:
        robot: the arm (``model``, ``data``, ``frame_ids``, ``T_base_world``, ``lower``, ``upper``).
        T_world_target: target pose of ``frame`` in the world (4, 4).
        q0: start configuration (rad).
        frame: the controlled frame (``"tcp"``, ``"flange"``, ``"link6"``).
        tol: stop when the norm of the 6-D error (m, rad) falls below this.
        max_iter: iteration budget.
        damping: Levenberg-Marquardt damping.
        raise_on_failure: raise :class:`IterativeIKFailed` when not converged; otherwise
            return the last iterate.

    Returns:
        ``(q, error_norm, iterations)``.
    """
    model, data = robot.model, robot.data
    fid = robot.frame_ids[frame]
    T_base_target = robot.T_base_world @ np.asarray(T_world_target, dtype=float)
    oMdes = pin.SE3(T_base_target[:3, :3], T_base_target[:3, 3])
    q = np.array(q0, dtype=float)
    err = np.inf
    eye6 = np.eye(6)
    for it in range(1, max_iter + 1):
        pin.framesForwardKinematics(model, data, q)
        dM = data.oMf[fid].actInv(oMdes)
        e = pin.log6(dM).vector
        err = float(np.linalg.norm(e))
        if err < tol:
            return q, err, it
        J = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)
        J = -pin.Jlog6(dM.inverse()) @ J
        dq = -J.T @ np.linalg.solve(J @ J.T + damping * eye6, e)
        q = np.clip(pin.integrate(model, q, dq), robot.lower, robot.upper)
    if raise_on_failure:
        raise IterativeIKFailed(err, max_iter)
    return q, err, max_iter
