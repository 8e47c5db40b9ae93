"""The fixtures of the simulated cell: whether a part rests between a fixture's jaws on its
base plate, and the ``clamp`` / ``unclamp`` commands.

Clamping puts the part into the fixtured pose of geometry's fixture pose solver
(:func:`iras.geometry.fixture_pose.solve_fixture_pose`) for the contact pairs (the part face
nearest facing down, ``base``) and (the side face nearest facing the fixed jaw,
``fixed_jaw``), keeping its place along the jaws. See ``docs/simulator.md``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from iras.errors import InvalidValue, IrasError
from iras.geometry.cell import FixtureInstance
from iras.geometry.errors import UnknownName
from iras.geometry.transforms import invert, rotation_angle
from iras.interfaces.errors import ClampRefused, FixtureStateError, NothingToClamp
from iras.sim.resting import com_world, settle
from iras.sim.tolerances import CLAMP_TIME, FIXTURE_SUPPORT_TOL
from iras.types import Mat4

if TYPE_CHECKING:
    from iras.sim.state import SimState


def between_jaws(s: SimState, fixture: str, part: str, T_world_part: Mat4) -> Mat4 | None:
    """The pose ``part`` rests in on ``fixture``'s base plate when released at
    ``T_world_part`` between its jaws, or None when it is not between them."""
    fx: FixtureInstance = s.cell.fixture(fixture)
    model = fx.model
    T_fp = fx.T_fixture_world @ np.asarray(T_world_part)
    V = np.asarray(s.parts[part].mesh.vertices) @ T_fp[:3, :3].T + T_fp[:3, 3]
    plate = next(b for b in model.boxes if not b.moves and b.center[2] - b.size[2] / 2 <= 1e-9)
    top = float(plate.center[2] + plate.size[2] / 2)
    moving = next(b for b in model.boxes if b.moves)
    axis = model.clamping_axis
    opening = s.fixture_open[fixture]
    lo_x = float(moving.center[0] - moving.size[0] / 2)
    hi_x = float(moving.center[0] + moving.size[0] / 2)
    along = V @ axis
    if abs(float(V[:, 2].min()) - top) > FIXTURE_SUPPORT_TOL:
        return None
    if along.min() < -1e-4 or along.max() > opening + 1e-4:
        return None
    if V[:, 0].min() < lo_x - 0.5 * (hi_x - lo_x) or V[:, 0].max() > hi_x + 0.5 * (hi_x - lo_x):
        return None
    _, T_rest_f = settle(s.parts[part], T_fp, top)
    return fx.T_world_fixture @ T_rest_f


def fixtured_pose(s: SimState, fx: FixtureInstance, part: str, T: Mat4) -> tuple[Mat4, float]:
    """The pose ``part`` (at ``T``) is clamped into in ``fx`` and the jaws' width (m).

    Raises:
        IrasError: the solver finds no fixtured pose (or the part has no side face).
    """
    from iras.geometry.fixture_pose import solve_fixture_pose

    pm = s.parts[part]
    model = fx.model
    R_fp = fx.T_fixture_world[:3, :3] @ T[:3, :3]
    planes = pm.plane_faces()
    down = min(planes, key=lambda f: float((R_fp @ f.normal) @ [0, 0, 1]))
    fixed = next(
        f
        for f in model.faces.values()
        if not f.moves and float(f.normal @ model.clamping_axis) > 1 - 1e-9
    )
    base = next(f for f in model.faces.values() if float(f.normal[2]) > 1 - 1e-9)
    side = [f for f in planes if abs(float(f.normal @ down.normal)) < 1e-6]
    if not side:
        raise InvalidValue(f"faces of {part}", down.id, "no face perpendicular to it")
    towards = max(side, key=lambda f: float((R_fp @ f.normal) @ (-fixed.normal)))
    sol = solve_fixture_pose(pm, fx, [(down.id, base.id), (towards.id, fixed.id)], T[:3, :3])
    T_fix = sol.T_world_fixtured.copy()
    # the jaws do not move the part along them: keep its place along the free direction
    free = fx.T_world_fixture[:3, :3] @ np.cross(base.normal, fixed.normal)
    d = float((com_world(pm, T) - com_world(pm, T_fix)) @ free)
    T_fix[:3, 3] += d * free
    return T_fix, float(sol.width)


def _fixture(s: SimState, fixture: str) -> FixtureInstance:
    try:
        return s.cell.fixture(fixture)
    except UnknownName as e:
        raise InvalidValue("fixture", fixture, str(e)) from None


def clamp(s: SimState, fixture: str) -> None:
    """Close ``fixture``'s jaws on the part between them (see
    :meth:`iras.sim.cell.KinematicCell.clamp`)."""
    fx = _fixture(s, fixture)
    w = s.w
    if w.clamped[fixture]:
        s.log("clamp_refused", fixture=fixture, reason="already clamped")
        raise FixtureStateError(fixture, "clamped", "clamp")
    part = w.fixture_part.get(fixture)
    held = w.held
    if (
        part is None
        and held is not None
        and between_jaws(s, fixture, held, w.T_world_part[held]) is not None
    ):
        part = held
    if part is None:
        s.log("clamp_refused", fixture=fixture, reason="nothing to clamp")
        raise NothingToClamp(fixture)
    T = w.T_world_part[part]
    try:
        T_fix, width = fixtured_pose(s, fx, part, T)
    except IrasError as e:
        s.log("clamp_refused", fixture=fixture, part=part, reason=str(e))
        raise ClampRefused(fixture, part, str(e)) from None
    s.t += CLAMP_TIME
    riders = s.riders(part)
    w.T_world_part[part] = T_fix
    s.move_riders(part, riders)
    w.fixture_part[fixture] = part
    w.clamped[fixture] = True
    w.resting_class[part] = None
    s.fixture_open[fixture] = width
    if w.held == part:
        w.T_tcp_held = invert(s.T_world_tcp()) @ T_fix
    moved = float(np.linalg.norm(T_fix[:3, 3] - T[:3, 3]))
    s.log(
        "clamp",
        fixture=fixture,
        part=part,
        width=width,
        moved=moved,
        turned=rotation_angle(T[:3, :3].T @ T_fix[:3, :3]),
    )
    s.sync_scene()


def unclamp(s: SimState, fixture: str) -> None:
    """Open ``fixture``'s jaws (see :meth:`iras.sim.cell.KinematicCell.unclamp`)."""
    fx = _fixture(s, fixture)
    w = s.w
    if not w.clamped[fixture]:
        s.log("unclamp_refused", fixture=fixture, reason="not clamped")
        raise FixtureStateError(fixture, "open", "unclamp")
    s.t += CLAMP_TIME
    w.clamped[fixture] = False
    s.fixture_open[fixture] = float(fx.model.max_opening)
    s.log("unclamp", fixture=fixture, part=w.fixture_part[fixture])
    s.sync_scene()


__all__ = ["between_jaws", "clamp", "fixtured_pose", "unclamp"]
