"""The kinematic simulator of the IRAS cell: a PUMA 762 with a parallel-jaw gripper, a
pneumatic clamp, parts on a table, a wrist force/torque sensor and two cameras.

:class:`KinematicCell` implements :class:`~iras.interfaces.cell.CellInterface`. Its state
(:class:`~iras.sim.world.WorldState`) changes only through the commands a real cell accepts
(``move``, ``open_gripper``, ``close_gripper``, ``clamp``, ``unclamp``) and through the
scenario commands ``throw`` and ``place``. Every command is logged (:attr:`events`); every
refusal is a :class:`~iras.interfaces.errors.CommandRefused` that leaves the state unchanged and
carries the values that explain it. Faults (slip, bump, jam) are drawn from the cell's
seeded random stream (:class:`~iras.sim.faults.FaultRates`).

Collision checking is the kinematics layer's (:class:`iras.kinematics.collision.CollisionScene`,
python-fcl) at :data:`~iras.sim.tolerances.PATH_RESOLUTION`; the peg-in-hole contact is the
model of :mod:`iras.sim.contact`; parts come to rest by :mod:`iras.sim.resting`. See
``docs/simulator.md``.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import fcl
import numpy as np
import trimesh

from iras.errors import InvalidValue, IrasError, UnknownPart
from iras.geometry.cell import CellModel, FixtureInstance, load_cell
from iras.geometry.gripper import named_gripper_boxes
from iras.geometry.mates import mate_alternatives
from iras.geometry.parts import MateFeature, PartModel, load_part
from iras.geometry.stable_poses import (
    part_symmetries,
    placement_transform,
    stable_pose_classes,
)
from iras.geometry.stable_poses import pose_class as find_pose_class
from iras.geometry.transforms import invert, make_transform, rotation_angle, rotz
from iras.interfaces.cell import CellInterface
from iras.interfaces.errors import (
    CameraUnavailable,
    ClampRefused,
    FixtureStateError,
    GripperBlocked,
    GripperRefused,
    MatingJammed,
    NothingToClamp,
    PathRefused,
    PlacementRefused,
)
from iras.kinematics.collision import CollisionScene, interpolate_joint_path
from iras.kinematics.errors import KinematicsError, NotWithinJointLimits
from iras.kinematics.ik import solve_batch
from iras.kinematics.model import JOINT_NAMES, Q_READY, Puma762, load_puma762
from iras.kinematics.motion import joint_path
from iras.sim import footprint as fp
from iras.sim.contact import PegHoleState, contact_wrench, peg_hole_state
from iras.sim.events import Event
from iras.sim.faults import FaultRates
from iras.sim.resting import com_world, lowest_z, settle, yaw_of
from iras.sim.scene import CameraSource, SceneObject
from iras.sim.tolerances import (
    BUMP_DISTANCE,
    BUMP_MAX_SHIFT,
    BUMP_MAX_TURN,
    CLAMP_GAP,
    CLAMP_TIME,
    FIXTURE_SUPPORT_TOL,
    FT_FORCE_NOISE,
    FT_TORQUE_NOISE,
    GRIPPER_TIME,
    IMAGE_TIME,
    JAM_AXIAL_FORCE,
    JAM_CORRIDOR_CLEARANCES,
    JAW_CLOSED,
    JAW_WIDTH_NOISE,
    JOINT_SPEED,
    MATE_CORRIDOR_ANGLE,
    MATE_HOLD_DEPTH,
    MATE_SEAT_TOL,
    PATH_RESOLUTION,
    SAME_CONFIG_TOL,
    SETDOWN_TOL,
    SLIP_LIFT_HEIGHT,
    THROW_MAX_TRIES,
    THROW_MIN_GAP,
)
from iras.sim.world import WorldState
from iras.types import FloatArray, JointBatch, Mat4, Vec6

#: The TCP orientation of a gripper-camera view: approach axis (TCP z) straight down.
R_LOOK_DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])


@dataclass(frozen=True)
class _Mating:
    """A held part's peg feature against a partner's hole feature."""

    mate_id: str
    partner: str
    peg: MateFeature
    hole: MateFeature


@dataclass
class _MotionRecord:
    """One executed motion, for the episode checks: the configurations the arm went through
    and the scene it moved in."""

    Q: FloatArray
    opening: float
    held: str | None
    T_tcp_held: Mat4 | None
    parts: dict[str, Mat4]
    fixture_openings: dict[str, float]
    partner: str | None
    held_mesh: Any = None


def _mesh_bvh(mesh) -> fcl.BVHModel:
    bvh = fcl.BVHModel()
    bvh.beginModel(len(mesh.vertices), len(mesh.faces))
    bvh.addSubModel(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64))
    bvh.endModel()
    return bvh


class _MeshCache:
    """fcl collision objects and part-frame bounds of meshes, built once per mesh object
    (keyed by identity; the cache keeps each mesh alive so its id stays unique)."""

    def __init__(self) -> None:
        self._objs: dict[int, tuple[Any, fcl.BVHModel, fcl.CollisionObject]] = {}
        self._bounds: dict[int, tuple[Any, FloatArray, FloatArray]] = {}
        self.builds = 0

    def _entry(self, mesh):
        hit = self._objs.get(id(mesh))
        if hit is None or hit[0] is not mesh:
            if len(self._objs) >= 64:  # merged held meshes come and go
                self._objs.clear()
                self._bounds.clear()
            self.builds += 1
            bvh = _mesh_bvh(mesh)
            hit = (mesh, bvh, fcl.CollisionObject(bvh, fcl.Transform()))
            self._objs[id(mesh)] = hit
        return hit

    def bvh(self, mesh) -> fcl.BVHModel:
        """The mesh's BVH (part frame)."""
        return self._entry(mesh)[1]

    def obj(self, mesh, T: Mat4) -> fcl.CollisionObject:
        """The mesh's collision object, placed at ``T`` (world)."""
        o = self._entry(mesh)[2]
        o.setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
        return o

    def bounds(self, mesh) -> tuple[FloatArray, FloatArray]:
        """``(lo, hi)`` of the mesh in its own frame."""
        hit = self._bounds.get(id(mesh))
        if hit is None or hit[0] is not mesh:
            b = np.asarray(mesh.bounds, dtype=float)
            hit = (mesh, b[0].copy(), b[1].copy())
            self._bounds[id(mesh)] = hit
        return hit[1], hit[2]

    def aabb(self, mesh, T: Mat4) -> tuple[FloatArray, FloatArray]:
        """World axis-aligned box of the mesh at ``T``."""
        lo, hi = self.bounds(mesh)
        c, h = T[:3, :3] @ ((lo + hi) / 2) + T[:3, 3], np.abs(T[:3, :3]) @ ((hi - lo) / 2)
        return c - h, c + h

    def aabbs(self, mesh, T: FloatArray) -> tuple[FloatArray, FloatArray]:
        """World axis-aligned boxes (K, 3) of the mesh at poses ``T`` (K, 4, 4)."""
        lo, hi = self.bounds(mesh)
        R = T[:, :3, :3]
        c = R @ ((lo + hi) / 2) + T[:, :3, 3]
        h = np.abs(R) @ ((hi - lo) / 2)
        return c - h, c + h

    def collide(self, mesh_a, T_a: Mat4, mesh_b, T_b: Mat4) -> bool:
        """True when the two meshes at their world poses intersect."""
        a = self.obj(mesh_a, T_a)
        if mesh_b is mesh_a:  # one object cannot stand in two places
            b = fcl.CollisionObject(self.bvh(mesh_a), fcl.Transform(T_b[:3, :3], T_b[:3, 3]))
        else:
            b = self.obj(mesh_b, T_b)
        return bool(fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()))


#: Shared by every cell of the process: the part meshes are loaded once (``load_part``), so
#: their BVHs are built once, not per call, per waypoint or per episode.
_MESHES = _MeshCache()


@functools.lru_cache(maxsize=16)
def _fixture_mesh(fixture_model_name: str, opening_mm: float, boxes: tuple) -> Any:
    parts = [
        trimesh.creation.box(extents=np.asarray(size), transform=np.asarray(T)) for size, T in boxes
    ]
    return trimesh.util.concatenate(parts)


class KinematicCell(CellInterface):
    """The simulated cell (see the module docstring and ``docs/simulator.md``).

    Args:
        cell: the cell layout (:func:`iras.geometry.load_cell` when None).
        parts: names of the parts in the cell; they are thrown (from ``seed``) at the start.
        seed: seed of every random draw (throws, faults, sensor noise, renderers).
        faults: fault probabilities (none when None).
    """

    def __init__(
        self,
        cell: CellModel | None = None,
        parts: Sequence[str] = ("block", "peg"),
        seed: int = 0,
        faults: FaultRates | None = None,
    ):
        self.cell = cell if cell is not None else load_cell()
        self.faults = faults if faults is not None else FaultRates()
        if not isinstance(self.faults, FaultRates):
            raise InvalidValue("faults", faults, "must be a FaultRates")
        self.robot: Puma762 = load_puma762(json.loads(self.cell.path.read_text()))
        self.parts: dict[str, PartModel] = _load_instances(parts, self.cell)
        self._seed_seq = np.random.SeedSequence(int(seed))
        s_throw, s_fault, s_noise, s_render = self._seed_seq.spawn(4)
        self._rng_throw = np.random.default_rng(s_throw)
        self._rng_fault = np.random.default_rng(s_fault)
        self._rng_noise = np.random.default_rng(s_noise)
        self._rng_render = np.random.default_rng(s_render)
        self._max_opening = float(self.cell.gripper.max_opening)
        self._t = 0.0
        self._events: list[Event] = []
        self._records: list[_MotionRecord] = []
        self._double_grasps: list[str] = []
        self._cameras: dict[str, CameraSource] = {}
        self._slip_pending: float | None = None  # TCP z at the grasp when a lift slip waits
        self._contact: tuple[PegHoleState, bool] | None = None
        self._fixture_open = {n: float(f.model.max_opening) for n, f in self.cell.fixtures.items()}
        self._scene = CollisionScene(self.robot, self.cell, dict(self._fixture_open))
        self._probe: CollisionScene | None = None
        self._placed: dict[str, Any] = {}  # what _sync_scene last gave the scene
        self._held_mesh_cache = None
        self._fixture_fp: dict[str, FloatArray] | None = None
        self._w = WorldState(
            q=Q_READY.copy(),
            gripper_opening=self._max_opening,
            fixture_part={n: None for n in self.cell.fixtures},
            clamped={n: False for n in self.cell.fixtures},
        )
        self.throw()

    # -- state ---------------------------------------------------------------------------
    @property
    def world(self) -> WorldState:
        """The truth (a copy). Only simulator-side code reads it."""
        return self._w.copy()

    @property
    def events(self) -> list[Event]:
        """Everything that happened, in order."""
        return list(self._events)

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self._t

    def _log(self, event: str, /, **data) -> None:
        self._events.append(Event(round(self._t, 6), event, data))

    def attach_camera(self, name: str, source: CameraSource) -> None:
        """Attach a renderer (:class:`~iras.sim.scene.CameraSource`) to camera ``name``."""
        if not callable(getattr(source, "render", None)):
            raise InvalidValue(f"camera source for {name!r}", source, "has no render method")
        self._cameras[str(name)] = source

    # -- geometry helpers ----------------------------------------------------------------
    def _T_world_tcp(self, q: Vec6 | None = None) -> Mat4:
        return self.robot.fk(self._w.q if q is None else q, "tcp")

    def _footprint(self, name: str, T: Mat4) -> FloatArray:
        return fp.footprint(self.parts[name].mesh.vertices, T)

    def _fixture_footprints(self) -> dict[str, FloatArray]:
        if self._fixture_fp is not None:
            return self._fixture_fp
        out = {}
        for name, fx in self.cell.fixtures.items():
            corners = []
            for _, size, T in fx.model.boxes_at(fx.model.max_opening):
                h = np.asarray(size) / 2.0
                c = np.array([[sx, sy, 0.0] for sx in (-h[0], h[0]) for sy in (-h[1], h[1])])
                corners.append(c + T[:3, 3])
            pts = np.vstack(corners) @ fx.T_world_fixture[:3, :3].T + fx.T_world_fixture[:3, 3]
            out[name] = fp.convex_hull_2d(pts[:, :2])
        self._fixture_fp = out
        return out

    def _free_on_table(
        self, name: str, T: Mat4, others: dict[str, Mat4], gap: float, region=None
    ) -> str | None:
        """Why ``name`` cannot rest at ``T`` on the table (None when it can)."""
        P = self._footprint(name, T)
        tb = self.cell.table
        box = region if region is not None else tb
        if not fp.inside_rect(P, box.x_min, box.x_max, box.y_min, box.y_max):
            where = "the throw region" if region is not None else "the table"
            return f"its footprint leaves {where}"
        for fx, F in self._fixture_footprints().items():
            if not fp.separated(P, F, CLAMP_GAP):
                return f"it would be within {CLAMP_GAP * 1000:.0f} mm of the {fx}"
        for other, To in others.items():
            if other == name:
                continue
            if not fp.separated(P, self._footprint(other, To), gap):
                return f"it would overlap {other}"
        return None

    def _arm_hits_part(self, name: str, T: Mat4) -> tuple[str, str] | None:
        """A collision of the arm at its current configuration with part ``name`` at ``T``."""
        if self._probe is None:
            self._probe = CollisionScene(self.robot, self.cell)
        sc, w = self._probe, self._w
        for n in self.parts:
            sc.remove_part(n)
        sc.set_part(name, self.parts[name].mesh, T)
        if w.held is not None and w.held != name:
            sc.hold(w.held, self._held_mesh(), w.T_tcp_held)
        elif sc.held is not None:
            sc.release()
        hits = sc.collisions(w.q, w.gripper_opening, first_only=False)[0]
        hits = [h for h in hits if h[1] == f"part/{name}"]
        return hits[0] if hits else None

    def _resting_parts(self) -> dict[str, Mat4]:
        """Parts lying free on the table (with a resting class)."""
        return {
            n: self._w.T_world_part[n] for n, c in self._w.resting_class.items() if c is not None
        }

    def _obstacle_parts(self) -> dict[str, Mat4]:
        """Parts that are obstacles for the arm: all but the held one, the parts mated to it
        (they ride along) and lost ones."""
        held = self._w.held
        riders = self._riders(held) if held is not None else {}
        return {
            n: T
            for n, T in self._w.T_world_part.items()
            if n != held and n not in riders and not self._lost(n)
        }

    def _riders(self, carrier: str) -> dict[str, Mat4]:
        """Parts mated to ``carrier`` (directly or through another rider), with their pose
        in the carrier's frame: they move with it."""
        w = self._w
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

    def _held_mesh(self):
        """The held part's mesh, with the parts riding on it merged in (held part frame)."""
        held = self._w.held
        riders = self._riders(held)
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

    def _move_riders(self, carrier: str, riders: dict[str, Mat4]) -> None:
        """Put the riders of ``carrier`` (poses in its frame) back on it after it moved."""
        T_new = self._w.T_world_part[carrier]
        for r, T_cr in riders.items():
            self._w.T_world_part[r] = T_new @ T_cr

    def _lost(self, name: str) -> bool:
        return bool(self._w.T_world_part[name][2, 3] < self.cell.pedestal_bottom_z + 0.5)

    def _sync_scene(self) -> None:
        """Make the collision scene match the world state (only what changed is updated, so
        no part's BVH is rebuilt while its mesh stays the same)."""
        sc = self._scene
        _update_scene(sc, self.parts, self._obstacle_parts(), self._fixture_open, self._placed)
        held = self._w.held
        _update_held(sc, held, self._held_mesh() if held is not None else None, self._w.T_tcp_held)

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
        rng = np.random.default_rng(seed) if seed is not None else self._rng_throw
        region = self.cell.area("throw_region")
        placed: dict[str, Mat4] = {}
        out: dict[str, tuple[str, float, float, float]] = {}
        for name, part in self.parts.items():
            classes = stable_pose_classes(part)
            probs = np.array([c.probability for c in classes])
            cls = classes[int(rng.choice(len(classes), p=probs / probs.sum()))]
            for _ in range(THROW_MAX_TRIES):
                x = float(rng.uniform(region.x_min, region.x_max))
                y = float(rng.uniform(region.y_min, region.y_max))
                theta = float(rng.uniform(-math.pi, math.pi))
                T = placement_transform(cls, theta, (x, y))
                if self._free_on_table(name, T, placed, THROW_MIN_GAP, region) is None:
                    break
            else:
                raise InvalidValue(
                    "throw", list(self.parts), f"{name} found no free spot in throw_region"
                )
            placed[name] = T
            out[name] = (cls.name, x, y, theta)
        w = self._w
        w.q = Q_READY.copy()
        w.gripper_opening = self._max_opening
        w.held, w.T_tcp_held = None, None
        w.T_world_part = placed
        w.resting_class = {n: out[n][0] for n in out}
        w.fixture_part = {n: None for n in self.cell.fixtures}
        w.clamped = {n: False for n in self.cell.fixtures}
        w.mated = {}
        self._fixture_open = {n: float(f.model.max_opening) for n, f in self.cell.fixtures.items()}
        self._slip_pending, self._contact = None, None
        self._sync_scene()
        self._log("throw", seed=seed, parts={n: list(v) for n, v in out.items()})
        return out

    def place(self, part: str, pose_class: str, x: float, y: float, theta: float) -> None:
        """Put ``part`` on the table in ``pose_class`` with its centre of mass above (x, y) and
        yaw ``theta`` (a scenario command, for tests and demos).

        Raises:
            UnknownPart: no such part in the cell.
            InvalidValue: a non-finite value, or an unknown pose class.
            PlacementRefused: the part is held, or it would leave the table, overlap another
                part or the clamp, or collide with the arm.
        """
        if part not in self.parts:
            raise UnknownPart(part, list(self.parts))
        vals = [x, y, theta]
        if not all(isinstance(v, int | float) and math.isfinite(v) for v in vals):
            raise InvalidValue(f"placement of {part}", vals, "x, y, theta must be finite")
        try:
            cls = find_pose_class(self.parts[part], pose_class)
        except IrasError as e:
            raise InvalidValue(f"pose class of {part}", pose_class, str(e)) from None
        if self._w.held == part:
            raise PlacementRefused(part, "it is held by the gripper")
        if self._riders(part):
            raise PlacementRefused(part, f"{', '.join(self._riders(part))} is mated to it")
        T = placement_transform(cls, float(theta), (float(x), float(y)))
        others = {
            n: Tp for n, Tp in self._w.T_world_part.items() if n != part and not self._lost(n)
        }
        why = self._free_on_table(part, T, others, 0.0)
        if why is not None:
            other = next((n for n in others if why.endswith(n)), None)
            self._log("place_refused", part=part, reason=why)
            raise PlacementRefused(part, why, other)
        hit = self._arm_hits_part(part, T)
        if hit is not None:
            self._log("place_refused", part=part, reason=f"{hit[0]} would be inside it")
            raise PlacementRefused(part, f"the arm's {hit[0]} would be inside it", hit[0])
        self._detach(part)
        self._w.T_world_part[part] = T
        self._w.resting_class[part] = cls.name
        self._sync_scene()
        self._log(
            "place", part=part, pose_class=cls.name, x=float(x), y=float(y), theta=float(theta)
        )

    def _detach(self, part: str) -> None:
        """Take ``part`` out of any fixture and mate (it is being moved elsewhere)."""
        for fx, p in self._w.fixture_part.items():
            if p == part:
                self._w.fixture_part[fx] = None
        self._w.mated.pop(part, None)

    # -- CellInterface: arm ------------------------------------------------------------------
    def joint_positions(self) -> Vec6:
        """The arm's joint angles (rad)."""
        return self._w.q.copy()

    def _refuse(self, err: PathRefused) -> None:
        self._log(
            "move_refused",
            kind=err.kind,
            index=err.index,
            reason=err.reason,
            config=list(err.config),
        )
        raise err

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
        try:
            P = np.atleast_2d(np.asarray(path, dtype=float))
        except (TypeError, ValueError):
            self._refuse(PathRefused(0, "the path is not an array of numbers", (), kind="input"))
        if P.ndim != 2 or P.shape[1] != 6 or len(P) == 0 or not np.all(np.isfinite(P)):
            self._refuse(
                PathRefused(
                    0, f"the path must be (N, 6) finite angles, got shape {P.shape}", (), "input"
                )
            )
        for i, w in enumerate(P):
            try:
                self.robot.check_limits(w)
            except NotWithinJointLimits as e:
                j = JOINT_NAMES.index(e.joint)
                self._refuse(
                    PathRefused(
                        i,
                        str(e),
                        w,
                        kind="limit",
                        joint=e.joint,
                        limits=(float(self.robot.lower[j]), float(self.robot.upper[j])),
                    )
                )
        q0 = self._w.q
        if np.max(np.abs(P[0] - q0)) <= SAME_CONFIG_TOL:
            P = P[1:]
        waypoints = np.vstack([q0[None], P])
        Q = densify(waypoints, PATH_RESOLUTION)
        w = self._w
        if w.held is not None:
            fx = w.fixture_of(w.held)
            if fx is not None and w.clamped[fx] and np.max(np.abs(Q - q0)) > SAME_CONFIG_TOL:
                self._refuse(
                    PathRefused(
                        1, f"the held part {w.held} is clamped in the {fx}", Q[1], "clamped"
                    )
                )
        mating = None
        if w.held is not None:
            T_end = self.robot.fk(Q[-1], "tcp") @ w.T_tcp_held
            mating = self._mating_of(w.held, T_end)
        held_ignore = (f"part/{mating.partner}",) if mating is not None else ()
        hits = self._scene.collisions(Q, w.gripper_opening, held_ignore=held_ignore)
        for i, h in enumerate(hits):
            if h:
                link, obstacle = h[0]
                self._refuse(
                    PathRefused(
                        i,
                        f"{link} collides with {obstacle}",
                        Q[i],
                        "collision",
                        link=link,
                        obstacle=obstacle,
                    )
                )
        stop, jam = len(Q) - 1, None
        states: list[PegHoleState] | None = None
        if mating is not None:
            stop, jam, states = self._check_mating(Q, mating)
        self._execute(Q[: stop + 1], mating, states, jam)
        if jam is not None:
            st = states[stop]
            raise MatingJammed(w.held, mating.partner, max(0.0, st.depth), jam)

    def _check_mating(
        self, Q: FloatArray, m: _Mating
    ) -> tuple[int, float | None, list[PegHoleState]]:
        """Peg-hole contact along ``Q``: (index where the arm stops, axial force of a jam or
        None, states along Q). Refuses collisions of the held part with the partner outside
        the corridor and pushes past the seat."""
        w = self._w
        held = w.held
        T_tcp = self.robot.fk_batch(Q, "tcp")
        T_peg = T_tcp @ w.T_tcp_held
        T_hole = w.T_world_part[m.partner]
        states = [peg_hole_state(T, m.peg, T_hole, m.hole) for T in T_peg]
        hmesh, pmesh = self.parts[held].mesh, self.parts[m.partner].mesh
        ph = _MESHES.obj(pmesh, T_hole)
        hobj = fcl.CollisionObject(self._bvh_of(held), fcl.Transform())
        lo_p, hi_p = _MESHES.aabb(pmesh, T_hole)
        lo_h, hi_h = _MESHES.aabbs(hmesh, T_peg)
        near = np.all(lo_h <= hi_p, axis=1) & np.all(hi_h >= lo_p, axis=1)
        for i, st in enumerate(states):
            if st.in_corridor:
                if st.depth > st.full_depth + MATE_SEAT_TOL:
                    self._refuse(
                        PathRefused(
                            i,
                            f"the shoulder of {held} would be pushed "
                            f"{(st.depth - st.full_depth) * 1000:.1f} mm past its seat in "
                            f"{m.partner}",
                            Q[i],
                            "collision",
                            link=f"held/{held}",
                            obstacle=f"part/{m.partner}",
                        )
                    )
                continue
            if near[i]:
                hobj.setTransform(fcl.Transform(T_peg[i][:3, :3], T_peg[i][:3, 3]))
                if fcl.collide(hobj, ph, fcl.CollisionRequest(), fcl.CollisionResult()):
                    self._refuse(
                        PathRefused(
                            i,
                            f"held/{held} collides with part/{m.partner}",
                            Q[i],
                            "collision",
                            link=f"held/{held}",
                            obstacle=f"part/{m.partner}",
                        )
                    )
        depth0 = states[0].depth
        for i, st in enumerate(states):
            if st.in_corridor and st.inserted and not st.fits:
                stop = max(0, i - 1)
                self._log(
                    "jam",
                    part=held,
                    partner=m.partner,
                    cause="lateral error",
                    error=st.error,
                    clearance=st.clearance,
                    depth=max(0.0, states[stop].depth),
                )
                return stop, JAM_AXIAL_FORCE, states
        # a jam fault needs a mating motion: the peg pushed in along the hole's axis while in
        # its entry corridor, close to the axis (not just any descent while the hole's part
        # is in the cell, e.g. a putdown on the table)
        mating_idx = [
            i
            for i, st in enumerate(states)
            if st.in_corridor and st.error <= JAM_CORRIDOR_CLEARANCES * st.clearance
        ]
        deepest = max((states[i].depth for i in mating_idx), default=-math.inf)
        entering = self.faults.jam > 0 and deepest > max(depth0, 0.0) + 1e-3
        if entering and self._rng_fault.random() < self.faults.jam:
            target = max(depth0, 0.0) + float(self._rng_fault.uniform(0.2, 0.8)) * (
                deepest - max(depth0, 0.0)
            )
            stop = next(i for i in mating_idx if states[i].depth >= target)
            self._log(
                "jam",
                part=held,
                partner=m.partner,
                cause="fault",
                depth=states[stop].depth,
                fault="jam",
            )
            return stop, JAM_AXIAL_FORCE, states
        return len(Q) - 1, None, states

    def _bvh_of(self, name: str) -> fcl.BVHModel:
        """The BVH of part ``name``'s mesh (built once per mesh, see ``_MeshCache``)."""
        return _MESHES.bvh(self.parts[name].mesh)

    @staticmethod
    def _aabb(mesh, T: Mat4) -> tuple[FloatArray, FloatArray]:
        return _MESHES.aabb(mesh, T)

    def _execute(
        self,
        Q: FloatArray,
        mating: _Mating | None,
        states: list[PegHoleState] | None,
        jam: float | None,
    ) -> None:
        """Carry out a checked motion: the arm goes through ``Q``; the held part follows; a
        pending slip drops the part; bumps; fixture and mate bookkeeping."""
        w = self._w
        T_tcp = self.robot.fk_batch(Q, "tcp")
        self._records.append(
            _MotionRecord(
                Q=Q.copy(),
                opening=w.gripper_opening,
                held=w.held,
                T_tcp_held=None if w.T_tcp_held is None else w.T_tcp_held.copy(),
                parts={n: T.copy() for n, T in self._obstacle_parts().items()},
                fixture_openings=dict(self._fixture_open),
                partner=mating.partner if mating is not None else None,
                held_mesh=self._held_mesh() if w.held is not None else None,
            )
        )
        duration = float(np.sum(np.max(np.abs(np.diff(Q, axis=0)), axis=1))) / JOINT_SPEED
        slip_at = None
        if w.held is not None and self._slip_pending is not None:
            rise = T_tcp[:, 2, 3] - self._slip_pending
            above = np.flatnonzero(rise > SLIP_LIFT_HEIGHT)
            if len(above):
                slip_at = int(above[0])
        bumped = self._bump_candidates(Q, T_tcp)
        self._t += duration
        w.q = Q[-1].copy()
        self._log(
            "move",
            n_points=len(Q),
            q_end=[float(v) for v in w.q],
            duration=duration,
            held=w.held,
        )
        riders = self._riders(w.held) if w.held is not None else {}
        if w.held is not None:
            if slip_at is not None:
                T_drop = T_tcp[slip_at] @ w.T_tcp_held
                w.T_world_part[w.held] = T_drop
                self._move_riders(w.held, riders)
                part = w.held
                w.held, w.T_tcp_held = None, None
                w.gripper_opening = JAW_CLOSED
                self._slip_pending = None
                self._log(
                    "slip",
                    part=part,
                    while_="lifting",
                    fault="slip",
                    tcp_z=float(T_tcp[slip_at][2, 3]),
                )
                self._sync_scene()
                self._let_fall(part, T_drop)
            else:
                w.T_world_part[w.held] = T_tcp[-1] @ w.T_tcp_held
                self._move_riders(w.held, riders)
                self._leave_fixture_and_mate(w.held)
        for name in bumped:
            self._bump(name)
        self._contact = None
        if mating is not None and w.held is not None and states is not None:
            st = states[len(Q) - 1]
            if st.in_corridor and (st.inserted or jam is not None):
                self._contact = (st, jam is not None)
        self._sync_scene()

    def _leave_fixture_and_mate(self, part: str) -> None:
        """After a move of held ``part``: it left its fixture or mate if it is no longer there."""
        w = self._w
        fx = w.fixture_of(part)
        if fx is not None and self._between_jaws(fx, part, w.T_world_part[part]) is None:
            w.fixture_part[fx] = None
            self._log("left_fixture", part=part, fixture=fx)
        partner = w.mated.get(part)
        if partner is not None:
            m = _mating_for(self.parts, part, partner)
            st = peg_hole_state(w.T_world_part[part], m.peg, w.T_world_part[partner], m.hole)
            if not st.inserted:
                del w.mated[part]
                self._log("unmated", part=part, partner=partner)

    # -- bumps -------------------------------------------------------------------------------
    def _tool_aabbs(self, T_tcp: FloatArray) -> tuple[FloatArray, FloatArray]:
        """World AABBs (K, 3) of the gripper (and held part) along the TCP poses."""
        pts = []
        for _, size, T in named_gripper_boxes(self.cell.gripper, self._w.gripper_opening):
            h = np.asarray(size) / 2.0
            c = np.array(
                [
                    [sx, sy, sz]
                    for sx in (-h[0], h[0])
                    for sy in (-h[1], h[1])
                    for sz in (-h[2], h[2])
                ]
            )
            pts.append(c @ T[:3, :3].T + T[:3, 3])
        if self._w.held is not None:
            lo, hi = self._held_mesh().bounds
            c = np.array(
                [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
            )
            Th = self._w.T_tcp_held
            pts.append(c @ Th[:3, :3].T + Th[:3, 3])
        P = np.vstack(pts)  # TCP frame
        W = np.einsum("kij,nj->kni", T_tcp[:, :3, :3], P) + T_tcp[:, None, :3, 3]
        return W.min(axis=1), W.max(axis=1)

    def _bump_candidates(self, Q: FloatArray, T_tcp: FloatArray) -> list[str]:
        """Resting parts the motion passes close to (not those it starts or ends at), each
        bumped with probability faults.bump."""
        if self.faults.bump <= 0.0 or len(Q) < 3:
            return []
        lo, hi = self._tool_aabbs(T_tcp)
        out = []
        for name, T in sorted(self._resting_parts().items()):
            if name == self._w.held:
                continue
            plo, phi = self._aabb(self.parts[name].mesh, T)
            plo, phi = plo - BUMP_DISTANCE, phi + BUMP_DISTANCE
            close = np.all((lo <= phi) & (hi >= plo), axis=1)
            passes = close.any() and not close[0] and not close[-1]
            if passes and self._rng_fault.random() < self.faults.bump:
                out.append(name)
        return out

    def _bump(self, name: str) -> None:
        """Push resting part ``name`` to a random nearby pose of its class (logged)."""
        w = self._w
        T0 = w.T_world_part[name]
        cls = find_pose_class(self.parts[name], w.resting_class[name])
        others = {n: T for n, T in w.T_world_part.items() if n != name and not self._lost(n)}
        com0 = com_world(self.parts[name], T0)
        rng = self._rng_fault
        for _ in range(50):
            r = BUMP_MAX_SHIFT * math.sqrt(float(rng.random()))
            phi = float(rng.uniform(-math.pi, math.pi))
            dth = float(rng.uniform(-BUMP_MAX_TURN, BUMP_MAX_TURN))
            T = make_transform(rotz(dth)) @ T0
            T[:2, 3] += com0[:2] - com_world(self.parts[name], T)[:2]
            T[:2, 3] += r * np.array([math.cos(phi), math.sin(phi)])
            if (
                self._free_on_table(name, T, others, 0.0) is None
                and self._arm_hits_part(name, T) is None
            ):
                w.T_world_part[name] = T
                c = com_world(self.parts[name], T)
                self._log(
                    "bump",
                    part=name,
                    fault="bump",
                    pose_class=cls.name,
                    x=float(c[0]),
                    y=float(c[1]),
                    theta=yaw_of(cls, T),
                    shift=r,
                    turn=dth,
                )
                return
        self._log("bump_blocked", part=name)

    # -- gripper ------------------------------------------------------------------------------
    def gripper_opening(self) -> float:
        """The measured jaw opening (m)."""
        return self._measure(self._w.gripper_opening)

    def _measure(self, width: float) -> float:
        return float(max(0.0, width + self._rng_noise.normal(0.0, JAW_WIDTH_NOISE)))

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
        w = self._w
        target = self._max_opening if opening is None else opening
        if (
            not isinstance(target, int | float)
            or not math.isfinite(target)
            or not (0.0 <= target <= self._max_opening + 1e-12)
        ):
            self._log("gripper_refused", opening=str(target))
            raise GripperRefused(
                float(target) if isinstance(target, int | float) else math.nan, self._max_opening
            )
        target = float(min(target, self._max_opening))
        if w.held is not None and target <= w.gripper_opening + 1e-9:
            # the held part stops the jaws: nothing changes
            self._t += GRIPPER_TIME
            self._log("open", opening=w.gripper_opening, held=w.held, blocked_by=w.held)
            return self._measure(w.gripper_opening)
        releasing = w.held is not None
        ignore = (f"part/{w.held}",) if w.held else ()
        sc = self._scene
        if releasing:
            sc.release()
        changed = abs(target - w.gripper_opening) > 1e-12
        hits = sc.collisions(w.q, target, ignore=ignore, first_only=False)[0] if changed else []
        hits = [h for h in hits if h[0].startswith("gripper/")]
        if releasing:
            sc.hold(w.held, self._held_mesh(), w.T_tcp_held)
        # opening fingers push loose parts lying on the table aside; anything else blocks them
        opening_up = target > w.gripper_opening
        pushed: dict[str, Mat4] = {}
        blocked = None
        for link, obstacle in hits:
            name = obstacle[len("part/") :] if obstacle.startswith("part/") else None
            if name in pushed:
                continue
            if not (opening_up and name is not None and w.resting_class.get(name)):
                blocked = (link, obstacle)
                break
            before = w.gripper_opening
            w.gripper_opening = target
            others = {n: T for n, T in self._obstacle_parts().items() if n != name and n != w.held}
            others.update(pushed)
            T_new = self._free_spot(name, w.T_world_part[name], others)
            w.gripper_opening = before
            if T_new is None:
                blocked = (link, obstacle)
                break
            pushed[name] = T_new
        if blocked is not None:
            self._log("gripper_refused", opening=target, link=blocked[0], obstacle=blocked[1])
            raise GripperBlocked(target, blocked[0], blocked[1])
        self._t += GRIPPER_TIME
        for name, T_new in pushed.items():
            shift = float(np.linalg.norm(T_new[:3, 3] - w.T_world_part[name][:3, 3]))
            w.T_world_part[name] = T_new
            self._log("pushed", part=name, by="opening jaws", shift=shift)
        w.gripper_opening = target
        self._log("open", opening=target)
        if releasing:
            self._release()
        self._contact = None
        self._sync_scene()
        return self._measure(target)

    def _release(self) -> None:
        w = self._w
        part, T = w.held, w.T_world_part[w.held]
        riders = self._riders(part)
        w.held, w.T_tcp_held = None, None
        self._slip_pending = None
        fx = w.fixture_of(part) or next(
            (f for f in self.cell.fixtures if self._between_jaws(f, part, T) is not None), None
        )
        if fx is not None and w.fixture_part.get(fx) in (None, part):
            T_rest = self._between_jaws(fx, part, T)
            if T_rest is not None:
                w.fixture_part[fx] = part
                w.T_world_part[part] = T_rest
                w.resting_class[part] = None
                self._move_riders(part, riders)
                self._log("release", part=part, into="fixture", fixture=fx)
                return
        m = self._mating_of(part)
        if m is not None:
            st = peg_hole_state(T, m.peg, w.T_world_part[m.partner], m.hole)
            if st.in_corridor and st.depth >= MATE_HOLD_DEPTH and st.fits:
                slide = (st.full_depth - st.depth) * -st.axis_out
                T_rest = T.copy()
                T_rest[:3, 3] += slide
                w.T_world_part[part] = T_rest
                w.mated[part] = m.partner
                w.resting_class[part] = None
                self._move_riders(part, riders)
                pe, ae = self.mate_error(part, m.partner, m.mate_id)
                self._log(
                    "release",
                    part=part,
                    into="mate",
                    partner=m.partner,
                    position_error=pe,
                    angle_error=ae,
                )
                return
        self._let_fall(part, T)

    def _mating_of(self, part: str, T: Mat4 | None = None) -> _Mating | None:
        """The mate of ``part`` whose hole is nearest its peg tip with the part at ``T``
        (where it is when None), or None."""
        best, best_d = None, math.inf
        T = self._w.T_world_part[part] if T is None else T
        for other in self.parts:
            if other == part:
                continue
            for m in _matings(self.parts, part, other):
                tip = T[:3, :3] @ (m.peg.point + m.peg.length * m.peg.axis) + T[:3, 3]
                To = self._w.T_world_part[other]
                entry = To[:3, :3] @ m.hole.point + To[:3, 3]
                d = float(np.linalg.norm(tip - entry))
                if d < best_d:
                    best, best_d = m, d
        return best

    def _let_fall(self, part: str, T: Mat4) -> None:
        """``part`` (no longer held) drops from ``T`` onto the table. Parts mated to it stay
        in it when their hole still opens upwards (within MATE_CORRIDOR_ANGLE), else they
        fall out."""
        w = self._w
        w.T_world_part[part] = T
        riders = self._riders(part)
        self._detach(part)
        c = com_world(self.parts[part], T)
        tb = self.cell.table
        if not (tb.x_min <= c[0] <= tb.x_max and tb.y_min <= c[1] <= tb.y_max):
            T_floor = T.copy()
            T_floor[2, 3] += self.cell.pedestal_bottom_z - lowest_z(self.parts[part], T)
            w.T_world_part[part] = T_floor
            w.resting_class[part] = None
            self._move_riders(part, riders)
            self._log("lost", part=part, x=float(c[0]), y=float(c[1]))
            return
        height = lowest_z(self.parts[part], T)
        cls, T_rest = settle(self.parts[part], T, 0.0)
        others = {
            n: To
            for n, To in w.T_world_part.items()
            if n != part and n not in riders and not self._lost(n)
        }
        T_free = self._free_spot(part, T_rest, others)
        if T_free is None:
            T_free = T_rest
            self._log("fall_blocked", part=part)
        w.T_world_part[part] = T_free
        w.resting_class[part] = cls.name
        cf = com_world(self.parts[part], T_free)
        kind = "fall" if height > SETDOWN_TOL else "release"
        self._log(
            kind,
            part=part,
            into="table",
            pose_class=cls.name,
            x=float(cf[0]),
            y=float(cf[1]),
            theta=yaw_of(cls, T_free),
            height=height,
            slid=float(np.linalg.norm(T_free[:2, 3] - T_rest[:2, 3])),
        )
        self._move_riders(part, riders)
        for r in riders:
            base = w.mated.get(r)
            if base is None:
                continue
            m = _mating_for(self.parts, r, base)
            Tb = w.T_world_part[base]
            up = float((Tb[:3, :3] @ m.hole.axis)[2])
            if up < math.cos(MATE_CORRIDOR_ANGLE):
                del w.mated[r]
                self._log("unmated", part=r, partner=base, cause="fell out")
                self._let_fall(r, w.T_world_part[r])

    def _free_spot(self, part: str, T: Mat4, others: dict[str, Mat4]) -> Mat4 | None:
        """``T`` or the nearest shift of it (rings of 5 mm) where the part rests free."""
        for r in np.arange(0.0, 0.3, 0.005):
            n = 1 if r == 0 else max(8, int(2 * math.pi * r / 0.005))
            for k in range(n):
                a = 2 * math.pi * k / n
                Tc = T.copy()
                Tc[:2, 3] += r * np.array([math.cos(a), math.sin(a)])
                if self._free_on_table(part, Tc, others, 0.0) is None and (
                    self._arm_hits_part(part, Tc) is None
                ):
                    return Tc
        return None

    def _between_jaws(self, fixture: str, part: str, T_world_part: Mat4) -> Mat4 | None:
        """The pose ``part`` rests in on ``fixture``'s base plate when released at
        ``T_world_part`` between its jaws, or None when it is not between them."""
        fx: FixtureInstance = self.cell.fixture(fixture)
        model = fx.model
        T_fp = fx.T_fixture_world @ np.asarray(T_world_part)
        V = np.asarray(self.parts[part].mesh.vertices) @ T_fp[:3, :3].T + T_fp[:3, 3]
        plate = next(b for b in model.boxes if not b.moves and b.center[2] - b.size[2] / 2 <= 1e-9)
        top = float(plate.center[2] + plate.size[2] / 2)
        moving = next(b for b in model.boxes if b.moves)
        axis = model.clamping_axis
        opening = self._fixture_open[fixture]
        lo_x = float(moving.center[0] - moving.size[0] / 2)
        hi_x = float(moving.center[0] + moving.size[0] / 2)
        along = V @ axis
        if abs(float(V[:, 2].min()) - top) > FIXTURE_SUPPORT_TOL:
            return None
        if along.min() < -1e-4 or along.max() > opening + 1e-4:
            return None
        if V[:, 0].min() < lo_x - 0.5 * (hi_x - lo_x) or V[:, 0].max() > hi_x + 0.5 * (hi_x - lo_x):
            return None
        _, T_rest_f = settle(self.parts[part], T_fp, top)
        return fx.T_world_fixture @ T_rest_f

    def close_gripper(self) -> float:
        """Close the jaws until they stop; returns the measured width (m).

        A part between the jaw pads is grasped (centred between the fingers): the width is
        its extent between the pads. With probability faults.slip the grasp slips: half of
        the time at once (width about 0, nothing held), else while lifting (the part drops
        once the TCP has risen SLIP_LIFT_HEIGHT).
        """
        w = self._w
        self._t += GRIPPER_TIME
        if w.held is not None:
            self._log("close", width=w.gripper_opening, held=w.held)
            return self._measure(w.gripper_opening)
        T_tcp = self._T_world_tcp()
        found = []
        for name in sorted(self._obstacle_parts()):
            ext = self._extent_between_pads(name, T_tcp)
            if ext is not None:
                found.append((name, ext))
        if not found:
            w.gripper_opening = JAW_CLOSED
            self._log("close", width=JAW_CLOSED, held=None)
            self._sync_scene()
            return self._measure(JAW_CLOSED)
        # the jaws stop on the outermost points: the parts they touch are those reaching
        # the extent of everything between them
        lo = min(e[0] for _, e in found)
        hi = max(e[1] for _, e in found)
        touched = [(n, e) for n, e in found if e[0] <= lo + 1e-4 or e[1] >= hi - 1e-4]
        if len(touched) > 1:
            names = [n for n, _ in touched]
            self._double_grasps.append(
                f"the gripper closed on {len(names)} parts at once: {', '.join(names)} "
                f"(t = {self._t:.2f} s)"
            )
            self._log("double_grasp", parts=names)
        name, (ymin, ymax) = max(touched, key=lambda f: f[1][1] - f[1][0])
        ymin, ymax = lo, hi
        width = ymax - ymin
        if self.faults.slip > 0 and self._rng_fault.random() < self.faults.slip:
            if self._rng_fault.random() < 0.5:
                # the part squirts out of the closing jaws onto the nearest spot free of the
                # fingers, open or closed
                T0 = w.T_world_part[name]
                others = {n: T for n, T in self._obstacle_parts().items() if n != name}
                w.gripper_opening = self._max_opening
                T1 = self._free_spot(name, T0, others)
                w.gripper_opening = JAW_CLOSED
                if T1 is not None and self._arm_hits_part(name, T1) is not None:
                    T1 = self._free_spot(name, T1, others)
                if T1 is not None:
                    w.T_world_part[name] = T1
                self._log(
                    "slip",
                    part=name,
                    while_="closing",
                    fault="slip",
                    pushed=0.0 if T1 is None else float(np.linalg.norm(T1[:3, 3] - T0[:3, 3])),
                )
                self._sync_scene()
                return self._measure(JAW_CLOSED)
            self._slip_pending = float(T_tcp[2, 3])
        else:
            self._slip_pending = None
        # the fingers centre the part between them
        shift = -(ymin + ymax) / 2.0 * T_tcp[:3, 1]
        T_part = w.T_world_part[name].copy()
        T_part[:3, 3] += shift
        w.T_world_part[name] = T_part
        w.held = name
        w.T_tcp_held = invert(T_tcp) @ T_part
        w.gripper_opening = width
        w.resting_class[name] = None
        self._log("grasp", part=name, width=width, centring=float(np.linalg.norm(shift)))
        self._sync_scene()
        return self._measure(width)

    def _extent_between_pads(self, name: str, T_world_tcp: Mat4) -> tuple[float, float] | None:
        """The part's extent ``(y_min, y_max)`` along the closing axis inside the jaw pads'
        reach (TCP frame, m), or None when no part of it is between the pads."""
        g = self.cell.gripper
        x0, x1 = g.pad_x
        z0, z1 = g.pad_z
        half = self._w.gripper_opening / 2.0
        T = invert(T_world_tcp) @ self._w.T_world_part[name]
        mesh = self.parts[name].mesh
        lo, hi = self._aabb(mesh, T)
        if np.any(lo > [x1, half, z1]) or np.any(hi < [x0, -half, z0]):
            return None
        tris = np.asarray(mesh.triangles) @ T[:3, :3].T + T[:3, 3]
        return fp.extent_in_box(tris, np.array([x0, -half, z0]), np.array([x1, half, z1]), 1)

    # -- fixtures -------------------------------------------------------------------------------
    def clamp(self, fixture: str) -> None:
        """Close ``fixture``'s jaws on the part between them: the part is pushed onto the
        fixed jaw into the fixtured pose of geometry's fixture pose solver (contact pairs:
        the face on the base plate and the face towards the fixed jaw), keeping its place
        along the jaws; a held part moves in the grasp.

        Raises:
            NothingToClamp: no part is between the jaws.
            FixtureStateError: the fixture is already clamped.
            ClampRefused: the solver finds no fixtured pose for the part.
        """
        from iras.geometry.errors import UnknownName

        try:
            fx = self.cell.fixture(fixture)
        except UnknownName as e:
            raise InvalidValue("fixture", fixture, str(e)) from None
        w = self._w
        if w.clamped[fixture]:
            self._log("clamp_refused", fixture=fixture, reason="already clamped")
            raise FixtureStateError(fixture, "clamped", "clamp")
        part = w.fixture_part.get(fixture)
        held = w.held
        if (
            part is None
            and held is not None
            and self._between_jaws(fixture, held, w.T_world_part[held]) is not None
        ):
            part = held
        if part is None:
            self._log("clamp_refused", fixture=fixture, reason="nothing to clamp")
            raise NothingToClamp(fixture)
        T = w.T_world_part[part]
        try:
            T_fix, width = self._fixtured_pose(fx, part, T)
        except IrasError as e:
            self._log("clamp_refused", fixture=fixture, part=part, reason=str(e))
            raise ClampRefused(fixture, part, str(e)) from None
        self._t += CLAMP_TIME
        riders = self._riders(part)
        w.T_world_part[part] = T_fix
        self._move_riders(part, riders)
        w.fixture_part[fixture] = part
        w.clamped[fixture] = True
        w.resting_class[part] = None
        self._fixture_open[fixture] = width
        if w.held == part:
            w.T_tcp_held = invert(self._T_world_tcp()) @ T_fix
        moved = float(np.linalg.norm(T_fix[:3, 3] - T[:3, 3]))
        self._log(
            "clamp",
            fixture=fixture,
            part=part,
            width=width,
            moved=moved,
            turned=rotation_angle(T[:3, :3].T @ T_fix[:3, :3]),
        )
        self._sync_scene()

    def _fixtured_pose(self, fx: FixtureInstance, part: str, T: Mat4) -> tuple[Mat4, float]:
        from iras.geometry.fixture_pose import solve_fixture_pose

        pm = self.parts[part]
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

    def unclamp(self, fixture: str) -> None:
        """Open ``fixture``'s jaws (the part stays on the base plate).

        Raises:
            FixtureStateError: the fixture is not clamped.
        """
        from iras.geometry.errors import UnknownName

        try:
            fx = self.cell.fixture(fixture)
        except UnknownName as e:
            raise InvalidValue("fixture", fixture, str(e)) from None
        w = self._w
        if not w.clamped[fixture]:
            self._log("unclamp_refused", fixture=fixture, reason="not clamped")
            raise FixtureStateError(fixture, "open", "unclamp")
        self._t += CLAMP_TIME
        w.clamped[fixture] = False
        self._fixture_open[fixture] = float(fx.model.max_opening)
        self._log("unclamp", fixture=fixture, part=w.fixture_part[fixture])
        self._sync_scene()

    # -- sensors ----------------------------------------------------------------------------------
    def read_force_torque(self) -> FloatArray:
        """The wrist wrench ``(fx, fy, fz, tx, ty, tz)`` on the tool in the TCP frame (N, N·m),
        from the contact model (zero away from contact), with sensor noise."""
        wrench = np.zeros(6)
        if self._contact is not None and self._w.held is not None:
            st, jammed = self._contact
            wrench = contact_wrench(st, jammed, self._T_world_tcp())
        noise = np.concatenate(
            [
                self._rng_noise.normal(0.0, FT_FORCE_NOISE, 3),
                self._rng_noise.normal(0.0, FT_TORQUE_NOISE, 3),
            ]
        )
        return wrench + noise

    def scene_objects(self) -> list[SceneObject]:
        """What the cameras see: every part (not lost) and each fixture at its opening."""
        objs = [
            SceneObject(n, self.parts[n].mesh, self._w.T_world_part[n].copy(), self.parts[n])
            for n in self.parts
            if not self._lost(n)
        ]
        for name, fx in self.cell.fixtures.items():
            o = self._fixture_open[name]
            boxes = tuple(
                (tuple(map(float, size)), tuple(map(tuple, np.asarray(T).tolist())))
                for _, size, T in fx.model.boxes_at(o)
            )
            mesh = _fixture_mesh(fx.model.name, round(o * 1000, 6), boxes)
            objs.append(SceneObject(name, mesh, fx.T_world_fixture.copy(), None))
        return objs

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
        if camera not in self._cameras:
            self._log("image_refused", camera=camera, reason="no source attached")
            raise CameraUnavailable(camera, list(self._cameras))
        T_cam = None
        if camera == "gripper":
            if at_xy is None:
                raise InvalidValue("at_xy", at_xy, "the gripper camera needs a table point (x, y)")
            xy = np.asarray(at_xy, dtype=float).reshape(-1)
            if xy.shape != (2,) or not np.all(np.isfinite(xy)):
                raise InvalidValue(
                    "at_xy", list(np.atleast_1d(xy)), "must be two finite numbers (m)"
                )
            T_cam = self._view_from_above(xy)
        self._t += IMAGE_TIME
        self._log(
            "image", camera=camera, at_xy=None if at_xy is None else [float(v) for v in at_xy]
        )
        return self._cameras[camera].render(self.scene_objects(), T_cam, self._rng_render)

    def _view_from_above(self, xy: FloatArray) -> Mat4:
        h = float(self.cell.cameras.get("gripper_camera_height", 0.45))
        last: PathRefused | None = None
        candidates = []
        for yaw in (0.0, math.pi / 2, -math.pi / 2, math.pi):
            T = make_transform(rotz(yaw) @ R_LOOK_DOWN, np.array([xy[0], xy[1], h]))
            sol = solve_batch(self.robot.tcp_to_link6(T)[None], q_ref=self._w.q)
            for k in np.flatnonzero(sol.valid[0]):
                q = sol.q[0, k]
                candidates.append((float(np.max(np.abs(q - self._w.q))), yaw, q, T))
        if not candidates:
            err = PathRefused(
                0,
                f"no arm configuration puts the gripper camera {h:.3f} m above "
                f"({xy[0]:.3f}, {xy[1]:.3f})",
                self._w.q,
                "unreachable",
            )
            self._refuse(err)
        candidates.sort(key=lambda c: c[0])
        for _, _, q, _T in candidates:
            try:
                self.move(q[None])
                return self._T_world_tcp()
            except PathRefused as e:
                last = e
        # the straight joint move is refused (the arm low beside parts): the cell's controller
        # plans the camera move as its arm moves are planned, rising first (joint_path)
        for _, _, q, _T in candidates:
            try:
                path = joint_path(self._scene, self._w.q, q, self._w.gripper_opening)
            except (KinematicsError, IrasError):
                continue
            try:
                self.move(path.q)
                return self._T_world_tcp()
            except PathRefused as e:
                last = e
        raise last

    # -- episode checks ------------------------------------------------------------------------------
    def violations(self) -> list[str]:
        """Independent checks of the whole episode; an empty list means clean.

        Every executed motion is re-checked with a collision scene of its own at
        PATH_RESOLUTION (the resolution ``move`` checked it at) in the scene it was executed in; every
        configuration against the joint limits; a held peg in its partner's hole against the
        clearance; the gripper never closed on two parts; at the end no two resting parts
        interpenetrate and none is below the table.
        """
        out: list[str] = list(self._double_grasps)
        if not self._records:
            return out + self._final_state_problems()
        scene = CollisionScene(self.robot, self.cell)
        placed: dict[str, Any] = {}
        for k, rec in enumerate(self._records):
            Q = densify(rec.Q, PATH_RESOLUTION)
            bad = ~self.robot.within_limits(Q)
            if bad.any():
                i = int(np.argmax(bad))
                out.append(
                    f"motion {k}: configuration {i} is outside the joint limits: "
                    f"{np.round(Q[i], 4).tolist()}"
                )
            _update_scene(scene, self.parts, rec.parts, rec.fixture_openings, placed)
            _update_held(scene, rec.held, rec.held_mesh, rec.T_tcp_held)
            held_ignore = (f"part/{rec.partner}",) if rec.partner else ()
            hits = scene.collisions(Q, rec.opening, held_ignore=held_ignore)
            for i, h in enumerate(hits):
                if h:
                    out.append(
                        f"motion {k}: {h[0][0]} collides with {h[0][1]} at "
                        f"q = {np.round(Q[i], 4).tolist()}"
                    )
                    break
            if rec.partner and rec.held:
                m = _mating_for(self.parts, rec.held, rec.partner)
                T_peg = self.robot.fk_batch(Q, "tcp") @ rec.T_tcp_held
                T_hole = rec.parts[rec.partner]
                hmesh, pmesh = self.parts[rec.held].mesh, self.parts[rec.partner].mesh
                lo_p, hi_p = _MESHES.aabb(pmesh, T_hole)
                lo_h, hi_h = _MESHES.aabbs(hmesh, T_peg)
                near = np.all(lo_h <= hi_p, axis=1) & np.all(hi_h >= lo_p, axis=1)
                for i in np.flatnonzero(near).tolist():
                    T = T_peg[i]
                    st = peg_hole_state(T, m.peg, T_hole, m.hole)
                    if (
                        st.inserted
                        and st.in_corridor
                        and (
                            st.error > st.clearance + 1e-9
                            or st.depth > st.full_depth + MATE_SEAT_TOL
                        )
                    ):
                        out.append(
                            f"motion {k}: {rec.held} pressed into the wall or floor of "
                            f"{rec.partner}'s hole (error {st.error * 1000:.2f} mm, "
                            f"depth {st.depth * 1000:.2f} mm)"
                        )
                        break
                    if not st.in_corridor and _MESHES.collide(hmesh, T, pmesh, T_hole):
                        out.append(
                            f"motion {k}: {rec.held} collides with {rec.partner} "
                            f"at q = {np.round(Q[i], 4).tolist()}"
                        )
                        break
        return out + self._final_state_problems()

    def _final_state_problems(self) -> list[str]:
        w = self._w
        out = []
        free = [n for n in self.parts if n != w.held and not self._lost(n)]
        for n in free:
            z = lowest_z(self.parts[n], w.T_world_part[n])
            if z < -1e-4:
                out.append(f"{n} reaches {-z * 1000:.2f} mm below the table top")
        for i, a in enumerate(free):
            for b in free[i + 1 :]:
                if w.mated.get(a) == b or w.mated.get(b) == a:
                    continue
                if _MESHES.collide(
                    self.parts[a].mesh, w.T_world_part[a], self.parts[b].mesh, w.T_world_part[b]
                ):
                    out.append(f"{a} and {b} interpenetrate")
        return out

    # -- mates ----------------------------------------------------------------------------------------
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
        for n in (held_part, other_part):
            if n not in self.parts:
                raise UnknownPart(n, list(self.parts))
        p = self.parts[held_part]
        ids = [m.mate_id for m in _matings(self.parts, held_part, other_part)]
        if mate_id is None:
            if not ids:
                raise InvalidValue("mate", (held_part, other_part), "no mate joins these parts")
            mate_id = ids[0]
        elif mate_id not in ids:
            raise InvalidValue("mate", mate_id, f"does not join {held_part} to {other_part}")
        T_act = invert(self._w.T_world_part[other_part]) @ self._w.T_world_part[held_part]
        c = p.center_mass
        best = (math.inf, math.inf)
        for alt in mate_alternatives(mate_id):
            T_exp = alt.T_other_part
            for S in part_symmetries(p):
                S_hat = make_transform(S, c - S @ c)
                Ta = T_act @ invert(S_hat)
                pe = float(np.linalg.norm(Ta[:3, 3] - T_exp[:3, 3]))
                ae = rotation_angle(T_exp[:3, :3].T @ Ta[:3, :3])
                if pe + ae * 0.01 < best[0] + best[1] * 0.01:
                    best = (pe, ae)
        return best


def densify(Q: FloatArray, resolution: float) -> FloatArray:
    """The path through the waypoints ``Q`` (N, 6) so that no joint moves more than
    ``resolution`` (rad) between neighbours: ``Q`` itself when it already is, else each
    segment cut into equal steps (the configurations of
    :func:`iras.kinematics.collision.interpolate_joint_path`,
    computed in one batch)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    if len(Q) < 2 or np.abs(np.diff(Q, axis=0)).max() <= resolution:
        return Q
    return interpolate_joint_path(Q, resolution)


def _update_scene(
    scene: CollisionScene,
    parts: dict[str, PartModel],
    poses: dict[str, Mat4],
    openings: dict[str, float],
    placed: dict[str, Any],
) -> None:
    """Make ``scene``'s parts and fixture openings those given; ``placed`` records what was
    given last (part -> pose, fixture -> opening) and is updated."""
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


def _update_held(scene: CollisionScene, held: str | None, mesh, T_tcp_held: Mat4 | None) -> None:
    """Make ``scene`` hold ``held`` (its ``mesh`` at ``T_tcp_held``), or nothing; unchanged
    when it already does."""
    cur = scene.held
    if held is None:
        if cur is not None:
            scene.release()
        return
    if cur is not None and cur[0] == held and cur[1] is mesh and np.array_equal(cur[2], T_tcp_held):
        return
    scene.hold(held, mesh, T_tcp_held)


def _load_instances(parts, cell: CellModel) -> dict[str, PartModel]:
    """Part instances of the cell: a sequence of names (a model name, or an instance of the
    cell database, ``cell.instances``: ``peg_a`` of ``peg2``) or a mapping instance -> model."""
    from iras.geometry.parts import known_parts

    if isinstance(parts, str):
        raise InvalidValue("parts", parts, "must be a sequence of part names or a mapping")
    items = list(parts.items()) if hasattr(parts, "items") else [(n, None) for n in parts]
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


def _matings(parts: dict[str, PartModel], held: str, partner: str) -> list[_Mating]:
    """Every mate of instance ``held``'s peg with instance ``partner``'s holes."""
    p, o = parts[held], parts[partner]
    out = []
    for mate_id, m in p.mates.items():
        if m.other_part == o.name and m.other_feature in o.mate_features:
            out.append(
                _Mating(
                    mate_id, partner, p.mate_features[m.feature], o.mate_features[m.other_feature]
                )
            )
    return out


def _mating_for(parts: dict[str, PartModel], held: str, partner: str) -> _Mating:
    found = _matings(parts, held, partner)
    if not found:
        raise InvalidValue("mate", (held, partner), "no mate joins these parts")
    return found[0]


__all__ = ["KinematicCell"]
