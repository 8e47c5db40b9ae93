"""The simulator's state: the truth (:class:`~iras.sim.world.WorldState`) and what the cell
keeps beside it — the simulated clock, the event log, the seeded random streams, the fixtures'
jaw openings, the motion records of the episode checks and the collision scene kept in step
with the world — with the queries every command module uses.

:class:`SimState` is shared by the command modules (:mod:`~iras.sim.arm`,
:mod:`~iras.sim.gripper`, :mod:`~iras.sim.fixtures`, :mod:`~iras.sim.throw`,
:mod:`~iras.sim.imaging`, :mod:`~iras.sim.checks`, ...); :class:`~iras.sim.cell.KinematicCell`
is the facade over them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, NoReturn, cast

import numpy as np
import trimesh

from iras.errors import InvalidValue, UnknownPart
from iras.geometry.cell import CellModel
from iras.geometry.parts import PartModel, load_part
from iras.geometry.transforms import invert
from iras.interfaces.errors import PathRefused
from iras.interfaces.noise import NoiseSpec
from iras.kinematics.collision import CollisionScene
from iras.kinematics.model import Q_READY, Puma762
from iras.sim.events import Event
from iras.sim.faults import FaultRates
from iras.sim.noise import calibration_rng, draw_episode_errors
from iras.sim.world import WorldState
from iras.types import FloatArray, Mat4, Vec6

if TYPE_CHECKING:
    from iras.sim.checks import MotionRecord
    from iras.sim.contact import PegHoleState
    from iras.sim.scene import CameraSource


class SimState:
    """Everything the simulated cell keeps, and the queries on it shared by the commands.

    Args:
        cell: the cell layout.
        robot: the arm of that cell (:func:`iras.kinematics.model.load_puma762`).
        parts: the part instances, instance name -> model (:func:`load_instances`).
        seed: seed of every random draw (throws, faults, sensor noise, renderers, the
            declared errors).
        faults: fault probabilities.
        noise: the bounds of the cell's errors (:class:`~iras.interfaces.noise.NoiseSpec`;
            the default when None). ``cell`` is the layout as it really stands (the caller
            moves the fixtures: :func:`iras.sim.noise.true_cell` of ``drawn``).
        drawn: the episode's errors (:func:`iras.sim.noise.draw_episode_errors`), drawn here
            when None.

    Attributes:
        w: the truth (the cell's ``world`` is a copy of it).
        t: the simulated clock (s).
        events: the event log, in order.
        records: every executed motion, for the episode checks.
        double_grasps: the gripper closing on two parts at once (violations, as text).
        cameras: camera name -> renderer.
        slip_pending: TCP z at the grasp while a slip waits for the lift (None: no slip).
        contact: the peg-hole state after the last mating motion and whether it jammed.
        fixture_open: each fixture's jaw opening (m).
        scene: the collision scene of the arm's moves (kept in step by :meth:`sync_scene`).
        noise: the declared bounds; drawn: the episode's errors inside them (the truth the
            tests read; grasps append theirs to ``drawn["grasps"]``).
        rng_grasp: the generator of the grasps' errors (a stream of its own, like the
            episode's errors': the other streams draw what they drew without them).
    """

    def __init__(
        self,
        cell: CellModel,
        robot: Puma762,
        parts: dict[str, PartModel],
        seed: int,
        faults: FaultRates,
        noise: NoiseSpec | None = None,
        drawn: dict[str, Any] | None = None,
    ):
        self.cell = cell
        self.robot = robot
        self.parts = parts
        self.faults = faults
        seed_seq = np.random.SeedSequence(int(seed))
        # spawn(6)'s first four children are spawn(4)'s: the old streams are unchanged
        # (child 4 is the declared errors' stream: iras.sim.noise.calibration_rng)
        s_throw, s_fault, s_noise, s_render, _, s_grasp = seed_seq.spawn(6)
        self.rng_throw = np.random.default_rng(s_throw)
        self.rng_fault = np.random.default_rng(s_fault)
        self.rng_noise = np.random.default_rng(s_noise)
        self.rng_render = np.random.default_rng(s_render)
        self.rng_grasp = np.random.default_rng(s_grasp)
        self.noise = noise if noise is not None else NoiseSpec()
        self.drawn: dict[str, Any] = (
            drawn
            if drawn is not None
            else draw_episode_errors(self.noise, calibration_rng(seed), list(cell.fixtures))
        )
        self.drawn.setdefault("grasps", [])
        self.max_opening = float(cell.gripper.max_opening)
        self.t = 0.0
        self.events: list[Event] = []
        self.records: list[MotionRecord] = []
        self.double_grasps: list[str] = []
        self.cameras: dict[str, CameraSource] = {}
        self.slip_pending: float | None = None
        self.contact: tuple[PegHoleState, bool] | None = None
        self.fixture_open = {n: float(f.model.max_opening) for n, f in cell.fixtures.items()}
        self.scene = CollisionScene(robot, cell, dict(self.fixture_open))
        self.fixture_fp: dict[str, FloatArray] | None = None  # see iras.sim.table
        self._probe: CollisionScene | None = None
        self._placed: dict[Any, Any] = {}  # what sync_scene last gave the scene
        self._held_mesh_cache: tuple[Any, Any] | None = None
        self.w = WorldState(
            q=Q_READY.copy(),
            gripper_opening=self.max_opening,
            fixture_part={n: None for n in cell.fixtures},
            clamped={n: False for n in cell.fixtures},
        )

    def log(self, event: str, /, **data) -> None:
        """Append an event at the current simulated time."""
        self.events.append(Event(round(self.t, 6), event, data))

    def refuse_move(self, err: PathRefused) -> NoReturn:
        """Log the refused motion (``move_refused``) and raise ``err``."""
        self.log(
            "move_refused",
            kind=err.kind,
            index=err.index,
            reason=err.reason,
            config=list(err.config),
        )
        raise err

    def T_world_tcp(self, q: Vec6 | None = None) -> Mat4:
        """The TCP pose at ``q`` (the arm's configuration when None)."""
        return self.robot.fk(self.w.q if q is None else q, "tcp")

    def probe_scene(self) -> CollisionScene:
        """A collision scene of its own for one-off checks (built on first use)."""
        if self._probe is None:
            self._probe = CollisionScene(self.robot, self.cell)
        return self._probe

    # -- parts ----------------------------------------------------------------------------
    def lost(self, name: str) -> bool:
        """True when part ``name`` fell off the table (it lies on the floor)."""
        return bool(self.w.T_world_part[name][2, 3] < self.cell.pedestal_bottom_z + 0.5)

    def resting_parts(self) -> dict[str, Mat4]:
        """Parts lying free on the table (with a resting class)."""
        return {n: self.w.T_world_part[n] for n, c in self.w.resting_class.items() if c is not None}

    def obstacle_parts(self) -> dict[str, Mat4]:
        """Parts that are obstacles for the arm: all but the held one, the parts mated to it
        (they ride along) and lost ones."""
        held = self.w.held
        riders = self.riders(held) if held is not None else {}
        return {
            n: T
            for n, T in self.w.T_world_part.items()
            if n != held and n not in riders and not self.lost(n)
        }

    def riders(self, carrier: str) -> dict[str, Mat4]:
        """Parts mated to ``carrier`` (directly or through another rider), with their pose
        in the carrier's frame: they move with it."""
        w = self.w
        T_inv = invert(w.T_world_part[carrier])
        out: dict[str, Mat4] = {}
        frontier = [carrier]
        while frontier:
            c = frontier.pop()
            for r, base in w.mated.items():
                if base == c and r not in out and r != carrier:
                    out[r] = T_inv @ w.T_world_part[r]
                    frontier.append(r)
        return out

    def move_riders(self, carrier: str, riders: dict[str, Mat4]) -> None:
        """Put the riders of ``carrier`` (poses in its frame) back on it after it moved."""
        T_new = self.w.T_world_part[carrier]
        for r, T_cr in riders.items():
            self.w.T_world_part[r] = T_new @ T_cr

    def held_mesh(self) -> Any:
        """The held part's mesh, with the parts riding on it merged in (held part frame)."""
        held = self.w.held
        if held is None:
            raise InvalidValue("held part", None, "nothing is held")
        riders = self.riders(held)
        if not riders:
            return self.parts[held].mesh
        key = (held, tuple(sorted((r, np.round(T, 9).tobytes()) for r, T in riders.items())))
        if self._held_mesh_cache is None or self._held_mesh_cache[0] != key:
            meshes = [self.parts[held].mesh]
            for r, T in riders.items():
                m = self.parts[r].mesh.copy()
                m.apply_transform(T)
                meshes.append(m)
            self._held_mesh_cache = (key, trimesh.util.concatenate(meshes))
        return self._held_mesh_cache[1]

    def detach(self, part: str) -> None:
        """Take ``part`` out of any fixture and mate (it is being moved elsewhere)."""
        for fx, p in self.w.fixture_part.items():
            if p == part:
                self.w.fixture_part[fx] = None
        self.w.mated.pop(part, None)

    def sync_scene(self) -> None:
        """Make the collision scene match the world state (only what changed is updated, so
        no part's BVH is rebuilt while its mesh stays the same)."""
        sc = self.scene
        update_scene(sc, self.parts, self.obstacle_parts(), self.fixture_open, self._placed)
        held = self.w.held
        update_held(sc, held, self.held_mesh() if held is not None else None, self.w.T_tcp_held)


def update_scene(
    scene: CollisionScene,
    parts: Mapping[str, PartModel],
    poses: Mapping[str, Mat4],
    openings: Mapping[str, float],
    placed: dict[Any, Any],
) -> None:
    """Make ``scene``'s parts and fixture openings those given; ``placed`` records what was
    given last (part -> pose, ``("fixture", name)`` -> opening) and is updated."""
    for n in list(placed):
        if n in parts and n not in poses:
            scene.remove_part(n)
            del placed[n]
    for n, T in poses.items():
        old = placed.get(n)
        if old is None or not np.array_equal(old, T):
            scene.set_part(n, parts[n].mesh, T)
            placed[n] = np.array(T, dtype=float)
    for fx, o in openings.items():
        key = ("fixture", fx)
        if placed.get(key) != o:
            scene.set_fixture_opening(fx, o)
            placed[key] = o


def update_held(scene: CollisionScene, held: str | None, mesh, T_tcp_held: Mat4 | None) -> None:
    """Make ``scene`` hold ``held`` (its ``mesh`` at ``T_tcp_held``), or nothing; unchanged
    when it already does."""
    cur = scene.held
    if held is None:
        if cur is not None:
            scene.release()
        return
    assert T_tcp_held is not None  # a held part has its pose in the grasp
    if cur is not None and cur[0] == held and cur[1] is mesh and np.array_equal(cur[2], T_tcp_held):
        return
    scene.hold(held, mesh, T_tcp_held)


def load_instances(
    parts: Sequence[str] | Mapping[str, str], cell: CellModel
) -> dict[str, PartModel]:
    """Part instances of the cell: a sequence of names (a model name, or an instance of the
    cell database, ``cell.instances``: ``peg_a`` of ``peg2``) or a mapping instance -> model."""
    from iras.geometry.parts import known_parts

    if isinstance(parts, str):
        raise InvalidValue("parts", parts, "must be a sequence of part names or a mapping")
    items: list[tuple[Any, Any]] = (
        list(cast(Mapping, parts).items())
        if hasattr(parts, "items")
        else [(n, None) for n in parts]
    )
    names = [str(n) for n, _ in items]
    if len(set(names)) != len(names):
        raise InvalidValue("parts", names, "a part is named twice")
    known = known_parts()
    out: dict[str, PartModel] = {}
    for name, model in items:
        name = str(name)
        if model is None:
            model = cell.model_of(name)
        if model not in known:
            raise UnknownPart(str(model), known)
        out[name] = load_part(model)
    return out


__all__ = ["SimState", "load_instances", "update_held", "update_scene"]
