"""The kinematic simulator of the IRAS cell: a PUMA 762 with a parallel-jaw gripper, a
pneumatic clamp, parts on a table, a wrist force/torque sensor and two cameras.

:class:`KinematicCell` implements :class:`~iras.interfaces.cell.CellInterface`. Its state
(:class:`~iras.sim.world.WorldState`) changes only through the commands a real cell accepts
(``move``, ``open_gripper``, ``close_gripper``, ``clamp``, ``unclamp``) and through the
scenario commands ``throw`` and ``place``. Every command is logged (:attr:`events`); every
refusal is a :class:`~iras.interfaces.errors.CommandRefused` that leaves the state unchanged and
carries the values that explain it. Faults (slip, bump, jam) are drawn from the cell's
seeded random stream (:class:`~iras.sim.faults.FaultRates`).

The class is a facade over one module per concern, all working on one
:class:`~iras.sim.state.SimState`: :mod:`~iras.sim.arm` (``move``: path checks and
execution), :mod:`~iras.sim.gripper` (open, close, grasp, release), :mod:`~iras.sim.fixtures`
(clamp, unclamp), :mod:`~iras.sim.throw` (throw, place), :mod:`~iras.sim.mating` (a held peg
against its partner's hole, the wrist sensor), :mod:`~iras.sim.bumps` (the bump fault),
:mod:`~iras.sim.table` (free spots, falls), :mod:`~iras.sim.imaging` (cameras) and
:mod:`~iras.sim.checks` (episode checks, ``mate_error``). Collision checking is the kinematics
layer's (:class:`iras.kinematics.collision.CollisionScene`, python-fcl) at
:data:`~iras.sim.tolerances.PATH_RESOLUTION`; the peg-in-hole contact is the model of
:mod:`iras.sim.contact`; parts come to rest by :mod:`iras.sim.resting`. See
``docs/simulator.md``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from iras.errors import InvalidValue
from iras.geometry.cell import CellModel, load_cell
from iras.geometry.parts import PartModel
from iras.interfaces.cell import CellInterface
from iras.interfaces.noise import NoiseSpec
from iras.kinematics.model import Puma762, load_puma762
from iras.kinematics.motion import densify
from iras.sim import arm, checks, fixtures, gripper, imaging, mating, throw
from iras.sim.events import Event
from iras.sim.faults import FaultRates
from iras.sim.noise import calibration_rng, draw_episode_errors, true_cell
from iras.sim.scene import CameraSource, SceneObject
from iras.sim.state import SimState, load_instances
from iras.sim.world import WorldState
from iras.types import FloatArray, JointBatch, Vec6


class KinematicCell(CellInterface):
    """The simulated cell (see the module docstring and ``docs/simulator.md``).

    Args:
        cell: the cell layout (:func:`iras.geometry.load_cell` when None).
        parts: names of the parts in the cell (or a mapping instance -> model); they are
            thrown (from ``seed``) at the start.
        seed: seed of every random draw (throws, faults, sensor noise, renderers, the
            declared errors).
        faults: fault probabilities (none when None).
        noise: the bounds of the cell's errors (:class:`~iras.interfaces.noise.NoiseSpec`;
            none when None): the cell draws its camera, clamp and grasp errors inside them
            (:mod:`iras.sim.noise`, ``docs/noise.md``).

    Attributes:
        cell: the cell layout as it really stands (the fixtures at their true poses: what the
            simulator's physics and the goal judge use).
        cell_nominal: the cell database as given (what the execution layer knows).
        robot: the arm (built from ``cell``).
        parts: the part instances, name -> model.
        faults: the fault probabilities.
        noise: the declared bounds.
    """

    def __init__(
        self,
        cell: CellModel | None = None,
        parts: Sequence[str] | Mapping[str, str] = ("block", "peg"),
        seed: int = 0,
        faults: FaultRates | None = None,
        noise: NoiseSpec | None = None,
    ):
        self.cell_nominal = cell if cell is not None else load_cell()
        self.noise = noise if noise is not None else NoiseSpec()
        if not isinstance(self.noise, NoiseSpec):
            raise InvalidValue("noise", noise, "must be a NoiseSpec")
        self.faults = faults if faults is not None else FaultRates()
        if not isinstance(self.faults, FaultRates):
            raise InvalidValue("faults", faults, "must be a FaultRates")
        self.robot: Puma762 = load_puma762(self.cell_nominal)
        self.parts: dict[str, PartModel] = load_instances(parts, self.cell_nominal)
        # the declared errors: drawn from a stream of their own (the defaults draw nothing)
        drawn = draw_episode_errors(
            self.noise, calibration_rng(seed), list(self.cell_nominal.fixtures)
        )
        self.cell = true_cell(self.cell_nominal, drawn["fixtures"])
        self._sim = SimState(
            self.cell, self.robot, self.parts, seed, self.faults, self.noise, drawn
        )
        if not self.noise.is_default:
            self._sim.log("noise", spec=self.noise.spec(), **{k: drawn[k] for k in drawn})
        self.throw()

    # -- state ---------------------------------------------------------------------------
    @property
    def world(self) -> WorldState:
        """The truth (a copy). Only simulator-side code reads it."""
        return self._sim.w.copy()

    @property
    def noise_drawn(self) -> dict[str, Any]:
        """The errors the cell drew inside :attr:`noise` (the truth; for tests and reports):
        ``camera`` (``x_m``, ``y_m`` along the image axes, ``theta_rad`` about the optical
        axis), ``overhead`` (``x_m``, ``y_m``, world), ``fixtures`` (name -> ``x_m``, ``y_m``,
        ``theta_rad``, world), ``grasps`` (one ``{"part", "shift_m", "turn_rad"}`` per grasp
        taken, after clipping)."""
        import copy

        return copy.deepcopy(self._sim.drawn)

    @property
    def events(self) -> list[Event]:
        """Everything that happened, in order."""
        return list(self._sim.events)

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self._sim.t

    def attach_camera(self, name: str, source: CameraSource) -> None:
        """Attach a renderer (:class:`~iras.sim.scene.CameraSource`) to camera ``name``."""
        imaging.attach_camera(self._sim, name, source)

    # -- scenario commands -----------------------------------------------------------------
    def throw(self, seed: int | None = None) -> dict[str, tuple[str, float, float, float]]:
        """Throw every part onto the table: each lands in a stable pose class drawn by the
        classes' probabilities, at x, y (centre of mass) and yaw drawn uniformly such that
        its footprint lies inside ``throw_region``, at least THROW_MIN_GAP from the other
        parts and CLAMP_GAP from the clamp. The arm goes back to its ready configuration with
        the jaws open, the fixtures are emptied and opened.

        Args:
            seed: seed of this throw (the cell's own throw stream when None).

        Returns:
            part -> ``(pose_class, x, y, theta)`` (m, rad).

        Raises:
            InvalidValue: the parts do not fit into the throw region.
        """
        return throw.throw(self._sim, seed)

    def place(self, part: str, pose_class: str, x: float, y: float, theta: float) -> None:
        """Put ``part`` on the table in ``pose_class`` with its centre of mass above (x, y) and
        yaw ``theta`` (a scenario command, for tests and demos).

        Raises:
            UnknownPart: no such part in the cell.
            InvalidValue: a non-finite value, or an unknown pose class.
            PlacementRefused: the part is held, or it would leave the table, overlap another
                part or the clamp, or collide with the arm.
        """
        throw.place(self._sim, part, pose_class, x, y, theta)

    # -- CellInterface: arm ------------------------------------------------------------------
    def joint_positions(self) -> Vec6:
        """The arm's joint angles (rad)."""
        return self._sim.w.q.copy()

    def move(self, path: JointBatch) -> None:
        """Move the arm from its configuration through the waypoints ``path`` (N, 6), rad,
        linearly interpolated in joint space (see :class:`CellInterface`).

        Checks, before anything moves: every waypoint within the joint limits; no collision
        of arm, gripper or held part at configurations no more than PATH_RESOLUTION apart; a
        held part is not clamped; a held peg entering its hole does so in the contact model's
        corridor and not past its seat.

        Raises:
            PathRefused: with ``kind`` "input", "limit", "collision" or "clamped", the index
                and configuration, and the joint and limits or the colliding pair.
            MatingJammed: the held peg jammed entering the hole (lateral error beyond the
                clearance, or an injected jam); the arm stopped at the contact.
        """
        arm.move(self._sim, path)

    # -- CellInterface: gripper ----------------------------------------------------------------
    def gripper_opening(self) -> float:
        """The measured jaw opening (m)."""
        return gripper.measure(self._sim, self._sim.w.gripper_opening)

    def open_gripper(self, opening: float | None = None) -> float:
        """Open the jaws to ``opening`` (m; fully when None) and return the measured opening.

        A held part is let go when the jaws open wider than it: it stays in a fixture when it
        is between the jaws resting on the base plate, stays mated when its peg is in the
        hole at least MATE_HOLD_DEPTH within the clearance (it slides down to its seat), and
        otherwise drops onto the table into the stable pose nearest its orientation.

        Raises:
            GripperRefused: ``opening`` outside [0, max_opening].
            GripperBlocked: a finger would hit an obstacle.
        """
        return gripper.open_gripper(self._sim, opening)

    def close_gripper(self) -> float:
        """Close the jaws until they stop; returns the measured width (m).

        A part between the jaw pads is grasped (centred between the fingers): the width is
        its extent between the pads. With probability faults.slip the grasp slips: half of
        the time at once (width about 0, nothing held), else while lifting (the part drops
        once the TCP has risen SLIP_LIFT_HEIGHT).
        """
        return gripper.close_gripper(self._sim)

    # -- CellInterface: fixtures ---------------------------------------------------------------
    def clamp(self, fixture: str) -> None:
        """Close ``fixture``'s jaws on the part between them: the part is pushed onto the
        fixed jaw into the fixtured pose of geometry's fixture pose solver (contact pairs:
        the face on the base plate and the face towards the fixed jaw), keeping its place
        along the jaws; a held part moves in the grasp.

        Raises:
            InvalidValue: no such fixture.
            NothingToClamp: no part is between the jaws.
            FixtureStateError: the fixture is already clamped.
            ClampRefused: the solver finds no fixtured pose for the part.
        """
        fixtures.clamp(self._sim, fixture)

    def unclamp(self, fixture: str) -> None:
        """Open ``fixture``'s jaws (the part stays on the base plate).

        Raises:
            InvalidValue: no such fixture.
            FixtureStateError: the fixture is not clamped.
        """
        fixtures.unclamp(self._sim, fixture)

    # -- CellInterface: sensors ------------------------------------------------------------------
    def read_force_torque(self) -> FloatArray:
        """The wrist wrench ``(fx, fy, fz, tx, ty, tz)`` on the tool in the TCP frame (N, N·m),
        from the contact model (zero away from contact), with sensor noise."""
        return mating.read_force_torque(self._sim)

    def scene_objects(self) -> list[SceneObject]:
        """What the cameras see: every part (not lost) and each fixture at its opening."""
        return imaging.scene_objects(self._sim)

    def take_image(self, camera: str, at_xy: Sequence[float] | None = None) -> Any:
        """An image from ``camera``, rendered by the source attached to it.

        For ``"gripper"`` the arm first moves (closed-form IK, a collision-checked joint
        move from the current configuration) so that the TCP is at the camera height straight
        above ``at_xy`` (m), approach axis down; the renderer gets that TCP pose as
        ``T_world_camera``. For other cameras ``T_world_camera`` is None.

        Raises:
            CameraUnavailable: no source is attached for ``camera``.
            InvalidValue: ``at_xy`` missing or not finite for the gripper camera.
            PathRefused: no collision-free move to the viewing pose (kind "unreachable" when
                no IK solution exists).
        """
        return imaging.take_image(self._sim, camera, at_xy)

    # -- episode checks ------------------------------------------------------------------------------
    def violations(self) -> list[str]:
        """Independent checks of the whole episode; an empty list means clean.

        Every executed motion is re-checked with a collision scene of its own at
        PATH_RESOLUTION (the resolution ``move`` checked it at) in the scene it was executed
        in; every configuration against the joint limits; a held peg in its partner's hole
        against the clearance; the gripper never closed on two parts; at the end no two
        resting parts interpenetrate and none is below the table.
        """
        return checks.violations(self._sim)

    def mate_error(
        self, held_part: str, other_part: str, mate_id: str | None = None
    ) -> tuple[float, float]:
        """Position error (m) and angle error (rad) of ``held_part`` against the mate
        transform MateTM (:func:`iras.geometry.mates.mated_pose`) relative to ``other_part``,
        minimized over the held part's symmetries and, for a rect mate, over its equivalent
        mated configurations (:func:`iras.geometry.mates.mate_alternatives`).

        Raises:
            UnknownPart: a part not in the cell.
            InvalidValue: no mate joins the two parts (or ``mate_id`` does not).
        """
        return checks.mate_error(self._sim, held_part, other_part, mate_id)


__all__ = ["KinematicCell", "densify"]
