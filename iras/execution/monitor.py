"""The execution monitor (Sec. IX): actions become cell commands, and sensors confirm them.

Each action is carried out through :class:`~iras.interfaces.cell.CellInterface` only, with
motions planned and collision-checked against the execution layer's own belief of the cell
(:class:`~iras.execution.belief.Belief`, a :class:`~iras.kinematics.collision.CollisionScene`)
by the kinematics layer's :mod:`iras.kinematics.motion`:

* **pickup**: open to the pre-grasp opening, transfer (joint path) to the approach pose,
  straight approach, close, **check the jaw width** against the grasp's, lift straight up
  and check the width again (a part that slipped while lifting leaves the jaws closed);
* **putdown**: transfer to the approach pose of the placement, straight approach, open,
  retreat;
* **fixture**: transfer to the fixture's approach point, straight down to the placement pose,
  clamp, open, retreat;
* **assemble**: transfer to the mate's approach pose, move along the mate vector to the mated
  pose, **check the force/torque reading**, open, retreat. A jam (the cell stops the arm and
  says so) starts the fine-motion search of :mod:`iras.execution.recovery`.

Every motion is also screened for parts it passed close to (they may have been disturbed:
the belief marks them stale, and the episode locates them again before they are used).
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field

import numpy as np

from iras.errors import IrasError
from iras.execution.belief import Belief
from iras.execution.tolerances import (
    DISTURB_DISTANCE,
    FINE_PATH_RESOLUTION,
    JAW_WIDTH_RESOLUTION,
    JAW_WIDTH_TOL,
    LIFT_HEIGHT,
    MATE_MAX_AXIAL_FORCE,
    RETREAT_DISTANCE,
    SAFE_TRANSFER_Z,
)
from iras.geometry.collision import box_corners
from iras.geometry.gripper import named_gripper_boxes
from iras.interfaces.cell import CellInterface
from iras.interfaces.errors import MatingJammed, PathRefused
from iras.kinematics.errors import KinematicsError
from iras.kinematics.model import Puma762
from iras.kinematics.motion import (
    approach_path,
    interpolate_joint_path,
    joint_path,
    linear_path,
    retreat_path,
)


class ActionFailed(IrasError):
    """An action did not achieve what it should (the monitor saw it); carries the reason."""

    exit_code = 1

    def __init__(self, action: str, reason: str, **values):
        self.action, self.reason, self.values = action, reason, values
        super().__init__(f"{action} failed: {reason}")


class Replan(IrasError):
    """The action must be planned again (the cell refused its first motion because of a part
    the belief did not hold where it is; that part has been located since)."""

    exit_code = 1


class PickupFailed(ActionFailed):
    """The jaw width after closing (or after lifting) is not the grasp's width."""


@dataclass
class MonitorStats:
    """Time spent (ms) and counts, for the episode's report."""

    motion_checks_ms: float = 0.0
    commands_ms: float = 0.0
    motions: int = 0
    checks: list[str] = field(default_factory=list)


class Monitor:
    """Carries out actions on a cell and checks them with its sensors.

    Args:
        cell: the cell (commands only).
        robot: the arm model (for forward kinematics of planned paths).
        belief: the execution layer's picture of the parts (its scene is used for checks).
    """

    def __init__(self, cell: CellInterface, robot: Puma762, belief: Belief, gripper):
        self.cell = cell
        self.robot = robot
        self.belief = belief
        self.scene = belief.scene
        self.gripper = gripper
        self.stats = MonitorStats()
        self.opening = float(cell.gripper_opening())
        #: called with (part, why, near) when the cell refuses a motion because of that part
        #: (``near``: a table point close to the collision, or None)
        self.on_obstacle = None
        #: transfers go through the lifted vias (set after a refusal by a part whose pose
        #: cannot be sensed again, e.g. one clamped in a fixture)
        self.lift_transfers = False
        #: the last pickup: (part, the pose it was picked from, its class, the arm's
        #: configuration after the lift), for :meth:`put_back`
        self.last_lift: tuple | None = None
        #: the last path commanded (the cell may have stopped the arm part way along it)
        self.last_path: np.ndarray | None = None

    def cautious(self) -> bool:
        """True while some part has not been located: transfers then rise above the table
        first and come down on a vertical line, away from where an unseen part may lie."""
        return any(b.state == "unknown" for b in self.belief.parts.values())

    # -- motion primitives ------------------------------------------------------------------
    def q(self) -> np.ndarray:
        return np.asarray(self.cell.joint_positions(), dtype=float)

    def _timed_check(self, fn, *args, **kw):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kw)
        finally:
            self.stats.motion_checks_ms += (time.perf_counter() - t0) * 1e3

    def move_checked(self, Q: np.ndarray, acting_on: str | None = None) -> None:
        """Command the checked path ``Q`` (densified to FINE_PATH_RESOLUTION) and screen the
        parts it passed close to."""
        self._move(Q, acting_on)

    def _move(self, Q: np.ndarray, acting_on: str | None = None) -> None:
        if len(Q) > 1:
            # every configuration that was checked is commanded, so the cell checks the same
            # ones (and, while a part is unseen, the cell's check is the only one that knows it)
            Q = interpolate_joint_path(Q, FINE_PATH_RESOLUTION)
        t0 = time.perf_counter()
        self.last_path = np.asarray(Q, dtype=float)
        self.cell.move(Q)
        self.stats.commands_ms += (time.perf_counter() - t0) * 1e3
        self.stats.motions += 1
        self._screen(Q, acting_on)

    def line(self, T_goal, ignore=(), held_ignore=()) -> np.ndarray:
        """A straight TCP line from where the arm is to ``T_goal``, collision-checked at
        FINE_PATH_RESOLUTION (the kinematics layer's :func:`~iras.kinematics.motion.linear_path`).
        """
        return self._timed_check(
            linear_path,
            self.scene,
            self.q(),
            T_goal,
            self.opening,
            ignore,
            held_ignore,
            resolution=FINE_PATH_RESOLUTION,
        )

    def transfer(
        self, q_goal, ignore=(), held_ignore=(), acting_on: str | None = None, lifted: bool = False
    ) -> None:
        """A collision-checked joint path from where the arm is to ``q_goal``
        (:func:`~iras.kinematics.motion.joint_path` at FINE_PATH_RESOLUTION). With ``lifted``,
        after a refusal by a part that cannot be sensed again, and while some part has not been
        located, the lifted transfer is tried first, through the arm upright when its move
        across would take the TCP below SAFE_TRANSFER_Z.

        When the cell refuses the path because of a part the execution layer has not located
        yet (or not since it moved), that part is located (``on_obstacle``) and
        :class:`Replan` is raised: a transfer is always the first motion of an action, so
        the action can be planned again from the start.
        """
        path = self._timed_check(
            joint_path,
            self.scene,
            self.q(),
            q_goal,
            self.opening,
            ignore,
            held_ignore,
            resolution=FINE_PATH_RESOLUTION,
            lift_first=lifted or self.lift_transfers or self.cautious(),
            safe_z=SAFE_TRANSFER_Z,
        )
        self._move_or_replan(path.q, acting_on, "transfer")

    def _move_or_replan(self, Q, acting_on, what: str) -> None:
        """Move; when the cell refuses because of a part, have it located and raise
        :class:`Replan` (only for the first motions of an action: transfer and approach,
        before anything irreversible is done)."""
        try:
            self._move(Q, acting_on)
        except MatingJammed as e:
            # the cell stopped the arm for a jam away from any mate (a held peg lowered
            # elsewhere): the action is planned again from where the arm stopped
            if self.on_obstacle is None:
                raise
            self.on_obstacle(None, str(e))
            raise Replan(f"the {what} stopped: {e}") from None
        except PathRefused as e:
            obstacle = str(getattr(e, "obstacle", "") or "")
            part = obstacle.split("/", 1)[1] if obstacle.startswith("part/") else None
            if part is None or part not in self.belief.parts or self.on_obstacle is None:
                raise
            self.on_obstacle(part, str(e), self.where(e))
            raise Replan(f"the cell refused the {what} because of {part}") from None

    def where(self, e: PathRefused) -> tuple[float, float] | None:
        """Table point (m) near the collision the cell reported: the colliding link's frame at
        the refused configuration (the TCP for the gripper and the held part)."""
        if not e.config or len(e.config) != 6:
            return None
        frame = str(e.link or "").split("/", 1)[0]
        if frame not in self.robot.frame_ids:
            frame = "tcp"
        T = self.robot.fk(np.asarray(e.config, dtype=float), frame)
        return (float(T[0, 3]), float(T[1, 3]))

    def approach(
        self, q_approach, q_target, ignore=(), held_ignore=(), acting_on: str | None = None
    ) -> None:
        """The straight TCP line from where the arm is (at ``q_approach``) onto ``q_target``
        (:func:`~iras.kinematics.motion.approach_path`, checked at FINE_PATH_RESOLUTION)."""
        Q = self._timed_check(
            approach_path,
            self.scene,
            self.q(),
            q_target,
            self.opening,
            ignore,
            held_ignore,
            resolution=FINE_PATH_RESOLUTION,
        )
        self._move_or_replan(Q, acting_on, "approach")

    def retreat(
        self,
        distance: float,
        direction=None,
        ignore=(),
        held_ignore=(),
        acting_on: str | None = None,
    ) -> None:
        """Move the TCP ``distance`` m in a straight line, back along the approach axis or in
        world ``direction`` (:func:`~iras.kinematics.motion.retreat_path`, checked at
        FINE_PATH_RESOLUTION)."""
        Q = self._timed_check(
            retreat_path,
            self.scene,
            self.q(),
            distance,
            direction,
            self.opening,
            ignore,
            held_ignore,
            resolution=FINE_PATH_RESOLUTION,
        )
        self._move(Q, acting_on)

    def leave(self, distance: float, acting_on: str | None = None) -> None:
        """Retreat ``distance`` back along the approach axis after letting go; when the cell
        refuses because of a part execution did not know (it is located through
        ``on_obstacle``), or the line is not free or not continuous in joint space (a wrist
        flip on the way), straight up instead, then along the approach axis again once the
        part is known, then half as far each way."""
        try:
            self.retreat(distance, acting_on=acting_on)
            return
        except PathRefused as e:
            obstacle = str(e.obstacle or "")
            other = obstacle.split("/", 1)[1] if obstacle.startswith("part/") else None
            if other is None or other not in self.belief.parts or self.on_obstacle is None:
                raise
            self.on_obstacle(other, str(e), self.where(e))
        except KinematicsError:
            pass  # no continuous collision-free line: the alternatives below
        last: Exception | None = None
        up = np.array([0.0, 0.0, 1.0])
        for d, direction in (
            (distance, up),
            (distance, None),
            (distance / 2, up),
            (distance / 2, None),
        ):
            try:
                self.retreat(d, direction=direction, acting_on=acting_on)
                return
            except (IrasError, KinematicsError) as e:
                last = e
        assert last is not None
        raise last

    def open_to(self, opening: float | None) -> float:
        t0 = time.perf_counter()
        w = self.cell.open_gripper(opening)
        self.stats.commands_ms += (time.perf_counter() - t0) * 1e3
        self.opening = float(self.gripper.max_opening if opening is None else opening)
        return w

    def close(self) -> float:
        t0 = time.perf_counter()
        w = float(self.cell.close_gripper())
        self.stats.commands_ms += (time.perf_counter() - t0) * 1e3
        self.opening = max(w, 0.0)
        return w

    # -- disturbance screening --------------------------------------------------------------
    def _screen(self, Q: np.ndarray, acting_on: str | None) -> None:
        """Mark resting parts this motion passed close to as stale."""
        table = [b for b in self.belief.on_table() if b.name != acting_on and not b.stale]
        if not table or len(Q) < 2:
            return
        t0 = time.perf_counter()
        step = max(1, len(Q) // 40)
        T = self.robot.fk_batch(Q[::step], "tcp")
        pts = self._tool_points()
        P = np.einsum("kij,nj->kni", T[:, :3, :3], pts) + T[:, None, :3, 3]
        lo, hi = P.min(axis=1), P.max(axis=1)
        for b in table:
            plo, phi = self.belief.aabb(b.name)
            plo, phi = plo - DISTURB_DISTANCE, phi + DISTURB_DISTANCE
            if np.any(np.all((lo <= phi) & (hi >= plo), axis=1)):
                b.stale = True
        self.stats.motion_checks_ms += (time.perf_counter() - t0) * 1e3

    def _tool_points(self) -> np.ndarray:
        pts = [
            box_corners(np.asarray(s), np.asarray(Tb))
            for _, s, Tb in named_gripper_boxes(self.gripper, self.opening)
        ]
        held = self.scene.held
        if held is not None:
            _, mesh, T_tcp_part = held
            lo, hi = np.asarray(mesh.bounds[0]), np.asarray(mesh.bounds[1])
            c = np.array(
                [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
            )
            pts.append(c @ T_tcp_part[:3, :3].T + T_tcp_part[:3, 3])
        return np.vstack(pts)

    # -- actions ----------------------------------------------------------------------------
    def pickup(
        self,
        part: str,
        grasp,
        q_approach,
        q_grasp,
        action: str,
        rival_widths=(),
        opening: float | None = None,
    ) -> float:
        """Pick ``part`` up with ``grasp`` (geometry's Grasp); returns the measured width.

        ``rival_widths``: the widths the jaws would measure if the part lay as another
        reading of its detection has it (a probing grasp): a width nearer one of them than
        the grasp's by :data:`JAW_WIDTH_RESOLUTION` fails the pickup too. ``opening``: the
        jaws' opening on the approach (m; the grasp's pre-grasp opening when None).

        Raises:
            PickupFailed: the jaws closed on nothing or on something of another width (or
                of a rival reading's width), or the part slipped out while lifting. The
                gripper is opened again and the arm retreats; the part's pose is then unknown.
        """
        wide = grasp.pregrasp_opening if opening is None else opening
        self.open_to(min(wide, self.gripper.max_opening))
        self.transfer(q_approach, acting_on=part)
        self.approach(q_approach, q_grasp, acting_on=part)
        width = self.close()
        off = abs(width - grasp.width)
        if off > JAW_WIDTH_TOL or any(
            abs(width - w) + JAW_WIDTH_RESOLUTION < off for w in rival_widths
        ):
            self._after_failed_pickup(part, action, width, grasp.width, "closing")
        before = self.belief[part]
        picked_from = (np.array(before.T_world_part), before.pose_class)
        self.belief.held(part, grasp.id, grasp.T_part_tcp)
        try:
            self.retreat(
                LIFT_HEIGHT,
                direction=np.array([0.0, 0.0, 1.0]),
                held_ignore=("table",),
                acting_on=part,
            )
        except PathRefused as e:
            # the lift is refused because of a part execution did not know was there (the
            # fingers closed beside it): let go, back out, have it located; the pickup is
            # then planned anew
            self.open_to(min(grasp.pregrasp_opening, self.gripper.max_opening))
            self.belief.lost(part)
            with contextlib.suppress(IrasError):
                self.retreat(RETREAT_DISTANCE)
            obstacle = str(e.obstacle or "")
            other = obstacle.split("/", 1)[1] if obstacle.startswith("part/") else None
            if other is None or other not in self.belief.parts or self.on_obstacle is None:
                raise
            self.on_obstacle(other, str(e), self.where(e))
            raise PickupFailed(action, f"the lift was refused: {e}") from None
        width = float(self.cell.gripper_opening())
        if abs(width - grasp.width) > JAW_WIDTH_TOL:
            self._after_failed_pickup(part, action, width, grasp.width, "lifting")
        self.last_lift = (part, picked_from[0], picked_from[1], self.q().copy(), grasp)
        return width

    def put_back(self, part: str) -> bool:
        """Set the held ``part`` down where it was picked up: back along the path the arm took
        since the pickup's lift (a transfer the cell stopped part way), straight down the way
        it rose, let go, back out. The part then lies where it lay (believed so, with its
        class). Returns whether it was put back (False: the arm went elsewhere since).

        Used to free the gripper camera (a held part fills its view) when a part must be
        located before the arm can go on."""
        if self.last_lift is None or self.last_lift[0] != part:
            return False
        _, T_world_part, cls, q_lifted, grasp = self.last_lift
        if self.belief[part].state != "held":
            return False
        q = self.q()
        if np.abs(q - q_lifted).max() > 1e-6:
            Q = self.last_path
            if Q is None or len(Q) < 2 or np.abs(Q[0] - q_lifted).max() > 1e-6:
                return False
            k = int(np.argmin(np.abs(Q - q).max(axis=1)))
            if np.abs(Q[k] - q).max() > 2 * FINE_PATH_RESOLUTION:
                return False
            try:
                self._move(np.vstack([q, Q[k::-1]]), acting_on=part)
            except (IrasError, KinematicsError):
                return False
        try:
            self.retreat(
                LIFT_HEIGHT,
                direction=np.array([0.0, 0.0, -1.0]),
                held_ignore=("table",),
                acting_on=part,
            )
        except (IrasError, KinematicsError):
            return False
        self.open_to(min(grasp.pregrasp_opening, self.gripper.max_opening))
        self.belief.rest(part, T_world_part, cls)
        self.last_lift = None
        self.leave(RETREAT_DISTANCE)
        return True

    def _after_failed_pickup(self, part, action, width, expected, when) -> None:
        self.belief.lost(part)
        self.open_to(None)
        # if the arm cannot rise here it stays: the next transfer starts from where it is
        with contextlib.suppress(IrasError):
            self.retreat(LIFT_HEIGHT, direction=np.array([0.0, 0.0, 1.0]))
        raise PickupFailed(
            action,
            f"jaw width {width * 1000:.1f} mm after {when}, expected {expected * 1000:.1f} mm",
            width=width,
            expected=expected,
        )

    def putdown(
        self, part: str, grasp, T_world_part, pose_class: str, q_approach, q_target
    ) -> None:
        """Put the held ``part`` down at ``T_world_part`` (a stable placement) and retreat."""
        self.transfer(q_approach, acting_on=part)
        self.approach(q_approach, q_target, acting_on=part)
        self.open_to(min(grasp.pregrasp_opening, self.gripper.max_opening))
        self.belief.rest(part, T_world_part, pose_class)
        self.leave(RETREAT_DISTANCE, acting_on=part)

    def fixture(
        self,
        part: str,
        grasp,
        fixture: str,
        T_placed,
        T_fixtured,
        width: float,
        q_approach,
        q_target,
    ) -> None:
        """Set the held part into ``fixture`` at its placement pose, clamp, let go, retreat."""
        self.transfer(q_approach, acting_on=part)
        self.approach(q_approach, q_target, acting_on=part)
        t0 = time.perf_counter()
        self.cell.clamp(fixture)
        self.stats.commands_ms += (time.perf_counter() - t0) * 1e3
        self.scene.set_fixture_opening(fixture, width)
        self.open_to(min(grasp.pregrasp_opening, self.gripper.max_opening))
        self.belief.fixed(part, T_fixtured, "fixtured")
        self.leave(RETREAT_DISTANCE, acting_on=part)

    def unfixture(self, part: str, grasp, fixture: str, q_approach, q_grasp, action: str) -> None:
        """Grasp ``part`` in ``fixture`` (what is mated with it comes along), unclamp, and rise
        back to the approach point (the reverse of :meth:`fixture`).

        Raises:
            PickupFailed: the jaws closed on nothing or on something of another width.
        """
        self.open_to(min(grasp.pregrasp_opening, self.gripper.max_opening))
        self.transfer(q_approach, acting_on=part)
        self.approach(q_approach, q_grasp, acting_on=part)
        width = self.close()
        if abs(width - grasp.width) > JAW_WIDTH_TOL:
            self.open_to(None)
            with contextlib.suppress(IrasError):
                self.retreat(RETREAT_DISTANCE)
            raise PickupFailed(
                action,
                f"jaw width {width * 1000:.1f} mm in {fixture}, expected "
                f"{grasp.width * 1000:.1f} mm",
                width=width,
                expected=grasp.width,
            )
        t0 = time.perf_counter()
        self.cell.unclamp(fixture)
        self.stats.commands_ms += (time.perf_counter() - t0) * 1e3
        fx = self.scene.cell.fixture(fixture)
        self.scene.set_fixture_opening(fixture, fx.model.max_opening)
        self.belief.held(part, grasp.id, grasp.T_part_tcp)
        # the part leaves the base plate it rests on: it may touch the fixture at the start
        touching = tuple(f"{fixture}/{b[0]}" for b in fx.model.boxes_at(fx.model.max_opening))
        Q = self._timed_check(
            approach_path, self.scene, q_grasp, q_approach, self.opening, (), touching
        )
        self._move(Q, part)
        width = float(self.cell.gripper_opening())
        if abs(width - grasp.width) > JAW_WIDTH_TOL:
            self._after_failed_pickup(part, action, width, grasp.width, "rising from the fixture")

    def read_wrench_world(self) -> np.ndarray:
        """The F/T reading with force and torque turned into the world frame."""
        w = np.asarray(self.cell.read_force_torque(), dtype=float)
        R = self.robot.fk(self.q(), "tcp")[:3, :3]
        return np.concatenate([R @ w[:3], R @ w[3:]])

    def check_seated(self, axis_out: np.ndarray) -> tuple[bool, np.ndarray]:
        """The mate is confirmed by the F/T reading: no jam force along the hole axis."""
        wr = self.read_wrench_world()
        axial = float(wr[:3] @ axis_out)
        return abs(axial) < MATE_MAX_AXIAL_FORCE, wr
