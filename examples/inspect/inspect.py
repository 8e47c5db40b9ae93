"""Executor, constraint evaluator and goal judge of the ``inspect`` action (inspect.pl).

iras loads this module because it sits beside ``inspect.pl`` with the same stem. It defines
the three tables iras reads (docs/execution.md, "Adding an action"):

* ``EXECUTORS``: how ``inspect(Part, FPos)`` is carried out, through the cell interface only;
* ``CONSTRAINTS``: how the kinematic constraint ``viewable(FPos, Height)`` that the rule posts
  is evaluated, with the height the rule posted;
* ``JUDGES``: how the simulator decides that the goal condition ``inspected(Part)`` holds.
"""

from __future__ import annotations

import math

import numpy as np

from iras.errors import IrasError
from iras.kinematics.ik import solve_batch

#: how far (m) the gripper camera's view point may lie from the part for the judge
VIEW_TOLERANCE = 0.015

#: the camera looking straight down: TCP z (approach) along world -z
R_LOOK_DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])


def _xy(T) -> tuple[float, float]:
    return float(T[0, 3]), float(T[1, 3])


def viewable(ctx, action, term, grasps, *, check_line=True):
    """``viewable(FPos, Height)``: some arm configuration puts the gripper camera ``Height``
    metres above the part's pose ``FPos``, looking down. Not about a grasp: the result is
    keyed ``""`` when it holds, empty when it does not."""
    del grasps, check_line
    _, pvar, height = term
    T = ctx.pose_of(pvar)
    if T is None:
        return {}
    x, y = _xy(T)
    for yaw in (0.0, math.pi / 2, -math.pi / 2, math.pi):
        c, s = math.cos(yaw), math.sin(yaw)
        Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        T_cam = np.eye(4)
        T_cam[:3, :3] = Rz @ R_LOOK_DOWN
        T_cam[:3, 3] = (x, y, float(height))
        sol = solve_batch(ctx.robot.tcp_to_link6(T_cam)[None], q_ref=ctx.q())
        k = np.flatnonzero(sol.valid[0])
        if len(k):
            return {"": (None, sol.q[0, k[0]])}
    return {}


def run_inspect(ctx, action):
    """Look at the part from above with the gripper camera (the cell moves the arm there)."""
    part, fpos = str(action.args[0]), str(action.args[1])
    for term in ctx.constraints_of(action):
        if not ctx.evaluate(action, term, []):
            raise IrasError(f"{action.text}: the posted constraint {term[0]} does not hold")
    T = (
        ctx.belief[part].T_world_part
        if ctx.belief[part].T_world_part is not None
        else ctx.pose_of(fpos)
    )
    image = ctx.cell.take_image("gripper", at_xy=_xy(T))
    if image is None:
        raise IrasError(f"{action.text}: the gripper camera gave no image")
    ctx.monitor.opening = float(ctx.cell.gripper_opening())
    return f"looked at {part} from above"


def judge_inspected(term, cell):
    """``inspected(Part)``: the gripper camera took an image from above the part's final
    place (within VIEW_TOLERANCE)."""
    from iras.harness.judge import GoalCheck
    from iras.planning.terms import to_text

    part = str(term[1])
    T = cell.world.T_world_part.get(part)
    if T is None:
        return GoalCheck(to_text(term), False, None, f"{part} is not in the cell")
    x, y = _xy(T)
    best = math.inf
    for e in cell.events:
        if e.kind == "image" and e.data.get("camera") == "gripper" and e.data.get("at_xy"):
            ax, ay = e.data["at_xy"]
            best = min(best, math.hypot(ax - x, ay - y))
    ok = best <= VIEW_TOLERANCE
    detail = f"viewed {best * 1000:.1f} mm from it" if math.isfinite(best) else "never viewed"
    return GoalCheck(
        to_text(term), ok, {"view_offset_mm": round(best * 1000, 3)} if ok else None, detail
    )


EXECUTORS = {"inspect": run_inspect}
CONSTRAINTS = {"viewable/2": viewable}
JUDGES = {"inspected/1": judge_inspected}
