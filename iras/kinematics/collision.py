"""Collision checking of the PUMA 762, its gripper and a held part against the cell, with
python-fcl. The only module of iras that calls fcl for the arm.

The scene holds:

* the **arm's objects**: the boxes and cylinders of the shipped URDF's ``<collision>``
  elements, each on its link, placed by Pinocchio's forward kinematics;
* the **gripper's boxes** (:func:`iras.geometry.gripper.named_gripper_boxes`) on the TCP,
  with the fingers at the commanded opening;
* an optional **held part** (its mesh, fixed in the TCP frame while held);
* the **obstacles**: the table (box below z = 0), the robot pedestal (cylinder), the boxes of
  each fixture at its current opening, and the parts on the table (meshes).

Names: arm objects ``"<link>/<shape>"`` (``"link3/forearm"``), gripper ``"gripper/palm"``,
``"gripper/finger_pos"``, held part ``"held/<part>"``; obstacles ``"table"``, ``"pedestal"``,
``"<fixture>/<box>"`` (``"clamp/moving_jaw"``), ``"part/<name>"``.

Pairs checked: every arm, gripper and held object against every obstacle (except
``link1/trunk`` against the pedestal it stands on), and the self-collision pairs of
:data:`SELF_PAIRS` (links that are not neighbours in the chain). Each check first compares
axis-aligned bounding boxes of all objects of a whole batch of configurations in numpy (exact
boxes of the rotated primitives), then runs fcl's narrow phase on the overlapping pairs only.

Obstacle boxes and the pedestal are shrunk by
:data:`~iras.kinematics.tolerances.CONTACT_SHRINK` on every side, so resting exactly on a
surface is contact, not collision.

Meshes collide at their surface only (fcl's BVH models): an arm object entirely inside a part
is not reported. Arm and gripper objects are much larger than the gaps they could slip into,
so this does not arise for the cell's parts.

Paths: :meth:`CollisionScene.check_joint_path` checks a joint-space segment at configurations
no further apart than :data:`~iras.kinematics.tolerances.PATH_JOINT_RESOLUTION` in any joint
(:func:`iras.kinematics.motion.interpolate_joint_path`); the motions themselves (interpolation,
straight Cartesian lines, transfers) are :mod:`iras.kinematics.motion`'s.

Why this module is over 600 lines: it is one class, :class:`CollisionScene`, whose batched
query (shape poses, exact bounding boxes, the AABB prefilter and fcl's narrow phase) works on
private arrays that the scene-editing methods rebuild; splitting the class across modules
would expose those arrays without making either half simpler.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Collection
from dataclasses import dataclass

import fcl
import numpy as np
import pinocchio as pin

from iras.errors import InvalidValue
from iras.geometry.cell import CellModel, load_cell
from iras.geometry.collision import mesh_bvh
from iras.geometry.gripper import named_gripper_boxes
from iras.geometry.transforms import rpy_to_matrix
from iras.kinematics.errors import CollisionError
from iras.kinematics.fk_batch import BatchFK
from iras.kinematics.model import Puma762, urdf_text
from iras.kinematics.motion import interpolate_joint_path
from iras.kinematics.tolerances import CONTACT_SHRINK, PATH_JOINT_RESOLUTION
from iras.types import FloatArray, JointBatch, Mat4, Vec6

#: Distance of the pedestal's top below the shoulder (m): the rotating trunk (``link1/trunk``,
#: 0.30 m tall in the URDF) stands on it.
PEDESTAL_TOP_BELOW_SHOULDER = 0.30
#: Smallest batch whose shape frames come from the vectorized numpy FK (below it Pinocchio
#: per configuration is faster; measured crossover about 9 on the PUMA 762 model).
BATCH_FK_MIN_K = 9

#: Arm-object prefixes checked against each other (the chain's non-neighbours).
SELF_PAIRS: tuple[tuple[str, str], ...] = (
    ("link1", "link3"),
    ("link1", "link4"),
    ("link1", "link5"),
    ("link1", "link6"),
    ("link1", "gripper"),
    ("link1", "held"),
    ("link2", "link4"),
    ("link2", "link5"),
    ("link2", "link6"),
    ("link2", "gripper"),
    ("link2", "held"),
    ("link3", "link6"),
    ("link3", "gripper"),
    ("link3", "held"),
    ("link4", "held"),
)


@dataclass(frozen=True)
class _Shape:
    name: str
    frame: str  # Pinocchio frame the shape is fixed to
    geom: object  # fcl geometry
    T_frame_shape: Mat4
    half: FloatArray  # local half extents of the shape's bounding box (3,)
    cylinder: tuple[float, float] | None  # (radius, half length) for exact AABBs


@dataclass
class _Obstacle:
    name: str
    obj: fcl.CollisionObject
    lo: FloatArray
    hi: FloatArray
    mesh: object = None
    #: the obstacle is exactly its axis-aligned bounding box (a box aligned with the world
    #: axes): overlap can then often be decided without fcl (see ``_query``)
    aabb_exact: bool = False


def _urdf_shapes() -> list[_Shape]:
    shapes = []
    root = ET.fromstring(urdf_text())
    for link in root.iter("link"):
        for col in link.findall("collision"):
            origin = col.find("origin")
            xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()]
            rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
            T = np.eye(4)
            T[:3, :3] = rpy_to_matrix(rpy)
            T[:3, 3] = xyz
            g = col.find("geometry")
            box, cyl = g.find("box"), g.find("cylinder")
            if box is not None:
                size = np.array([float(v) for v in box.get("size").split()])
                geom, half, cy = fcl.Box(*size), size / 2.0, None
            elif cyl is not None:
                r, length = float(cyl.get("radius")), float(cyl.get("length"))
                geom, half, cy = (
                    fcl.Cylinder(r, length),
                    np.array([r, r, length / 2]),
                    (r, length / 2),
                )
            else:  # pragma: no cover - the shipped URDF has only boxes and cylinders
                raise InvalidValue("URDF collision geometry", ET.tostring(g), "box or cylinder")
            shapes.append(
                _Shape(f"{link.get('name')}/{col.get('name')}", link.get("name"), geom, T, half, cy)
            )
    return shapes


class CollisionScene:
    """The arm, its gripper, a held part and the cell's obstacles, for collision queries.

    Not thread-safe (it moves fcl objects and uses the robot's Pinocchio data).

    Args:
        robot: the arm (:func:`~iras.kinematics.model.load_puma762`).
        cell: the cell layout; the packaged one when omitted.
        fixture_openings: opening (m) of each fixture's jaws; each fixture's maximum opening
            when omitted.
    """

    def __init__(
        self,
        robot: Puma762,
        cell: CellModel | None = None,
        fixture_openings: dict[str, float] | None = None,
    ):
        self.robot = robot
        self.cell = cell if cell is not None else load_cell()
        self._arm_shapes = _urdf_shapes()
        g = self.cell.gripper
        self.max_opening = float(g.max_opening)
        boxes0 = named_gripper_boxes(g, 0.0)
        boxes1 = named_gripper_boxes(g, self.max_opening)
        self._grip_shapes: list[_Shape] = []
        self._grip_open_dir: list[FloatArray] = []
        for (name, size, T0), (_, _, T1) in zip(boxes0, boxes1, strict=True):
            self._grip_shapes.append(
                _Shape(f"gripper/{name}", "tcp", fcl.Box(*size), T0, np.asarray(size) / 2.0, None)
            )
            self._grip_open_dir.append((T1[:3, 3] - T0[:3, 3]) / self.max_opening)
        self._held: _Shape | None = None
        self._held_spec: tuple[str, object, Mat4] | None = None
        self._rebuild_objects()
        self._obstacles: dict[str, _Obstacle] = {}
        self._add_static_obstacles(fixture_openings or {})
        self._request = fcl.CollisionRequest()

    # -- scene editing ------------------------------------------------------------------------
    def _rebuild_objects(self) -> None:
        shapes = [*self._arm_shapes, *self._grip_shapes]
        if self._held is not None:
            shapes.append(self._held)
        self._shapes = shapes
        self._objs = [fcl.CollisionObject(s.geom, fcl.Transform()) for s in shapes]
        frames = sorted({s.frame for s in shapes}, key=lambda f: self.robot.frame_ids[f])
        self._frames = frames
        self._frame_index = np.array([frames.index(s.frame) for s in shapes])
        self._fids = [self.robot.frame_ids[f] for f in frames]
        self._T_frame_shape = np.stack([s.T_frame_shape for s in shapes])
        n_arm = len(self._arm_shapes)
        self._grip_slice = slice(n_arm, n_arm + len(self._grip_shapes))
        self._open_dir = np.zeros((len(shapes), 3))
        self._open_dir[self._grip_slice] = np.stack(self._grip_open_dir)
        self._half = np.stack([s.half for s in shapes])
        self._is_cyl = np.array([s.cylinder is not None for s in shapes])
        self._cyl = np.array([s.cylinder if s.cylinder else (0.0, 0.0) for s in shapes])
        prefix = [s.name.split("/")[0] for s in shapes]
        self._prefix = prefix
        pairs = []
        for a, b in SELF_PAIRS:
            for i, pa in enumerate(prefix):
                if pa != a:
                    continue
                for j, pb in enumerate(prefix):
                    if pb == b:
                        pairs.append((i, j))
        self._self_pairs = np.array(pairs, dtype=int).reshape(-1, 2)
        self._is_tool = np.array([s.frame in ("link6", "tcp") for s in shapes])
        # boxes and cylinders get exact (tight) world bounding boxes; the held mesh does not
        self._tight = np.array([not s.name.startswith("held/") for s in shapes])
        self._cyl_idx = np.flatnonzero(self._is_cyl)
        self._box_idx = np.flatnonzero(~self._is_cyl)
        self._cyl_r = self._cyl[self._cyl_idx, 0]
        self._cyl_h = self._cyl[self._cyl_idx, 1]
        self._bounds_cache: dict[bytes, tuple] = {}
        self._obs_cache = None

    def _add_box(self, name: str, size, T_world: Mat4) -> None:
        size = np.asarray(size, dtype=float) - 2.0 * CONTACT_SHRINK
        obj = fcl.CollisionObject(fcl.Box(*size), fcl.Transform(T_world[:3, :3], T_world[:3, 3]))
        A = np.abs(T_world[:3, :3])
        ext = A @ (size / 2.0)
        exact = bool(np.all((A < 1e-12) | (A > 1.0 - 1e-12)))  # axes permuted, not turned
        self._obstacles[name] = _Obstacle(
            name, obj, T_world[:3, 3] - ext, T_world[:3, 3] + ext, aabb_exact=exact
        )
        self._obs_cache = None

    def _add_static_obstacles(self, fixture_openings: dict[str, float]) -> None:
        size, T = self.cell.table.box
        self._add_box("table", size, np.asarray(T))
        base = self.robot.T_world_base
        top = base[2, 3] - PEDESTAL_TOP_BELOW_SHOULDER
        bottom = self.cell.pedestal_bottom_z
        r = self.cell.pedestal_radius
        T = np.eye(4)
        T[:3, 3] = [base[0, 3], base[1, 3], (top + bottom) / 2]
        r -= CONTACT_SHRINK
        obj = fcl.CollisionObject(fcl.Cylinder(r, top - bottom), fcl.Transform(T[:3, :3], T[:3, 3]))
        self._obstacles["pedestal"] = _Obstacle(
            "pedestal",
            obj,
            T[:3, 3] - [r, r, (top - bottom) / 2],
            T[:3, 3] + [r, r, (top - bottom) / 2],
        )
        for name, fx in self.cell.fixtures.items():
            self.set_fixture_opening(name, fixture_openings.get(name, fx.model.max_opening))

    def set_fixture_opening(self, fixture: str, opening: float) -> None:
        """Place the boxes of ``fixture`` with its jaws at ``opening`` (m)."""
        fx = self.cell.fixture(fixture)
        if not (0.0 <= opening <= fx.model.max_opening + 1e-12):
            raise InvalidValue(
                f"opening of {fixture}", opening, f"must be in [0, {fx.model.max_opening}] m"
            )
        for box_id, size, T_fixture_box in fx.model.boxes_at(opening):
            self._add_box(f"{fixture}/{box_id}", size, fx.T_world_fixture @ T_fixture_box)

    def set_part(self, name: str, mesh, T_world_part: Mat4) -> None:
        """Add (or move) the part ``name`` with its trimesh ``mesh`` (part frame) to the world."""
        T = np.asarray(T_world_part, dtype=float)
        key = f"part/{name}"
        old = self._obstacles.get(key)
        if old is not None and getattr(old, "mesh", None) is mesh:
            old.obj.setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
            obj = old.obj
        else:
            obj = fcl.CollisionObject(mesh_bvh(mesh), fcl.Transform(T[:3, :3], T[:3, 3]))
        pts = np.asarray(mesh.vertices) @ T[:3, :3].T + T[:3, 3]
        self._obstacles[key] = _Obstacle(key, obj, pts.min(axis=0), pts.max(axis=0), mesh)
        self._obs_cache = None

    def remove_part(self, name: str) -> None:
        """Remove the part ``name`` from the world (no error if absent)."""
        self._obstacles.pop(f"part/{name}", None)
        self._obs_cache = None

    def hold(self, name: str, mesh, T_tcp_part: Mat4) -> None:
        """Attach part ``name`` to the gripper, at ``T_tcp_part``; it moves with the TCP."""
        lo, hi = np.asarray(mesh.bounds[0]), np.asarray(mesh.bounds[1])
        T_box = np.eye(4)
        T_box[:3, 3] = (lo + hi) / 2.0
        # the mesh is placed via T_tcp_part; its bounding box (for the AABB prefilter) is
        # expressed about its centre in the part frame.
        self._held = _Shape(
            f"held/{name}",
            "tcp",
            mesh_bvh(mesh),
            np.asarray(T_tcp_part, dtype=float),
            (hi - lo) / 2.0,
            None,
        )
        self._held_box_center = (lo + hi) / 2.0
        self._held_spec = (name, mesh, np.array(T_tcp_part, dtype=float))
        self._rebuild_objects()

    def release(self) -> None:
        """Detach the held part (it is no longer checked)."""
        self._held = None
        self._held_spec = None
        self._rebuild_objects()

    @property
    def held(self) -> tuple[str, object, Mat4] | None:
        """``(name, mesh, T_tcp_part)`` of the held part, or None."""
        return self._held_spec

    @property
    def obstacle_names(self) -> list[str]:
        return sorted(self._obstacles)

    @property
    def object_names(self) -> list[str]:
        return [s.name for s in self._shapes]

    # -- placement ----------------------------------------------------------------------------
    def _frames_batch(self, Q: FloatArray) -> FloatArray:
        """World poses (K, F, 4, 4) of the frames that carry shapes: vectorized numpy FK
        (:class:`~iras.kinematics.fk_batch.BatchFK`, from the Pinocchio model) for batches of
        at least ``BATCH_FK_MIN_K`` configurations, Pinocchio per configuration below."""
        if len(Q) >= BATCH_FK_MIN_K:
            fk = self._batch_fk()
            if fk is not None:
                return fk.frames(Q, self.robot.T_world_base)
        return self._frames_pinocchio(Q)

    def _batch_fk(self) -> BatchFK | None:
        """The batched evaluator of the current shape frames (None: unsupported joints)."""
        key = tuple(self._fids)
        cache = self.__dict__.setdefault("_batch_fk_cache", {})
        if key not in cache:
            try:
                cache[key] = BatchFK(self.robot.model, self._fids)
            except InvalidValue:
                cache[key] = None
        return cache[key]

    def _frames_pinocchio(self, Q: FloatArray) -> FloatArray:
        """World poses (K, F, 4, 4) of the frames that carry shapes, by Pinocchio."""
        model, data = self.robot.model, self.robot.data
        out = np.empty((len(Q), len(self._fids), 4, 4))
        plan = self._frame_plan()
        if plan is None:
            for k, q in enumerate(Q):
                pin.framesForwardKinematics(model, data, q)
                oMf = data.oMf
                for i, fid in enumerate(self._fids):
                    out[k, i] = oMf[fid].homogeneous
        else:
            # link frames are joint frames (oMi) and the TCP is fixed on link6: joint
            # placements only, no frame update; the TCP by one batched product afterwards
            joints, i_tcp, i_link6 = plan
            fk = pin.forwardKinematics
            for k, q in enumerate(Q):
                fk(model, data, q)
                oMi = data.oMi
                for i, j in joints:
                    out[k, i] = oMi[j].homogeneous
            if i_tcp is not None:
                out[:, i_tcp] = out[:, i_link6] @ self.robot.T_link6_tcp
        return self.robot.T_world_base @ out

    def _frame_plan(self):
        """``(joints [(i, joint id)], i_tcp, i_link6)`` when every shape frame is a link frame
        ``link1``..``link6`` or ``tcp`` (the shipped URDF), else None."""
        if getattr(self, "_plan_frames", None) is self._frames:
            return self._plan
        links = {f"link{j}": j for j in range(1, 7)}
        plan = None
        if all(f in links or f == "tcp" for f in self._frames) and self.robot.model.njoints == 7:
            joints = [(i, links[f]) for i, f in enumerate(self._frames) if f in links]
            i_tcp = self._frames.index("tcp") if "tcp" in self._frames else None
            i_link6 = self._frames.index("link6") if "link6" in self._frames else None
            if i_tcp is None or i_link6 is not None:
                plan = (joints, i_tcp, i_link6)
        self._plan_frames, self._plan = self._frames, plan
        return plan

    def _shape_poses(
        self,
        openings: FloatArray,
        T_tcp_held: FloatArray | None,
        Q: FloatArray | None = None,
        T_world_tcp: FloatArray | None = None,
    ) -> FloatArray:
        """World poses (K, S, 4, 4) of all shapes from configurations ``Q`` (Pinocchio FK), or of
        the tool shapes only from TCP poses (the arm shapes' rows are then left undefined)."""
        K = len(openings)
        if Q is not None:
            frames = self._frames_batch(Q)  # (K, F, 4, 4)
        else:
            frames = np.zeros((K, len(self._frames), 4, 4))
            for i, f in enumerate(self._frames):
                if f == "tcp":
                    frames[:, i] = T_world_tcp
                elif f == "link6":
                    frames[:, i] = T_world_tcp @ self.robot.T_tcp_link6
        T_fs = np.repeat(self._T_frame_shape[None], K, axis=0)
        T_fs[:, :, :3, 3] += openings[:, None, None] * self._open_dir
        if T_tcp_held is not None:
            if self._held is None:
                raise InvalidValue("T_tcp_held", "given", "no part is held (call hold first)")
            T_fs[:, -1] = T_tcp_held
        return frames[:, self._frame_index] @ T_fs  # (K, S, 4, 4)

    def _openings(self, opening: float | FloatArray, K: int) -> FloatArray:
        if isinstance(opening, (int, float, np.floating)):
            v = float(opening)
            if not (-1e-12 <= v <= self.max_opening + 1e-12):
                raise InvalidValue("gripper opening", v, f"must be in [0, {self.max_opening}] m")
            return np.full(K, v)
        openings = np.broadcast_to(np.asarray(opening, dtype=float), (K,))
        if openings.min() < -1e-12 or openings.max() > self.max_opening + 1e-12:
            raise InvalidValue(
                "gripper opening", openings.tolist(), f"must be in [0, {self.max_opening}] m"
            )
        return openings

    # -- queries ------------------------------------------------------------------------------
    def collisions(
        self,
        Q: JointBatch,
        opening: float | FloatArray = 0.0,
        ignore: Collection[str] = (),
        held_ignore: Collection[str] = (),
        first_only: bool = True,
        T_tcp_held: FloatArray | None = None,
        tool: bool = True,
        held_ignore_rows: FloatArray | None = None,
    ) -> list[list[tuple[str, str]]]:
        """Collision pairs of each configuration of a batch.

        Args:
            Q: configurations (K, 6) or (6,), rad.
            opening: gripper opening (m), one for all or one per configuration.
            ignore: obstacle names not checked at all (e.g. the part about to be grasped).
            held_ignore: obstacles the held part may touch (the table or fixture it is set
                down on, the mating partner).
            first_only: stop at the first colliding pair of each configuration.
            T_tcp_held: pose of the held part in the TCP frame per configuration (K, 4, 4),
                overriding the one given to :meth:`hold` (one grasp per configuration).
            tool: also check the tool (link6, gripper, held part) against the obstacles;
                ``False`` when :meth:`tool_collisions` has already done so for these TCP
                poses (the tool's pose does not depend on the configuration family).
            held_ignore_rows: (K,) bool: apply ``held_ignore`` only to these configurations
                (e.g. the set-down pose of a batch that also holds approach poses); all
                when None.

        Returns:
            For each configuration the list of ``(object, obstacle)`` pairs in collision
            (empty when free); self-collisions appear as ``(object, object)``.
        """
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        K = len(Q)
        openings = self._openings(opening, K)
        if T_tcp_held is not None:
            T_tcp_held = np.broadcast_to(np.asarray(T_tcp_held, dtype=float), (K, 4, 4))
        T = self._shape_poses(openings, T_tcp_held, Q=Q)
        mask = None if tool else ~self._is_tool
        return self._query(T, mask, True, ignore, held_ignore, first_only, held_ignore_rows)

    def tool_collisions(
        self,
        T_world_tcp: FloatArray,
        opening: float | FloatArray = 0.0,
        ignore: Collection[str] = (),
        held_ignore: Collection[str] = (),
        first_only: bool = True,
        T_tcp_held: FloatArray | None = None,
        held_ignore_rows: FloatArray | None = None,
    ) -> list[list[tuple[str, str]]]:
        """Collisions of the tool alone (link6's flange stub, the gripper, the held part) at
        TCP poses (K, 4, 4), against the obstacles; no forward kinematics needed. Arguments
        as for :meth:`collisions`."""
        T_world_tcp = np.asarray(T_world_tcp, dtype=float).reshape(-1, 4, 4)
        K = len(T_world_tcp)
        openings = self._openings(opening, K)
        if T_tcp_held is not None:
            T_tcp_held = np.broadcast_to(np.asarray(T_tcp_held, dtype=float), (K, 4, 4))
        T = self._shape_poses(openings, T_tcp_held, T_world_tcp=T_world_tcp)
        return self._query(
            T, self._is_tool, False, ignore, held_ignore, first_only, held_ignore_rows
        )

    def _bounds(self, T: FloatArray, mask: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        """Exact world AABBs ``(lo, hi)`` (K, S, 3) of the shapes at poses ``T`` (K, S, 4, 4)
        (conservative for the held mesh); with ``mask`` only those shapes are bounded, the
        others get an empty box (+inf, -inf) that overlaps nothing."""
        if mask is None:
            sel, ci, bi = None, self._cyl_idx, self._box_idx
            cyl_h, cyl_r, half = self._cyl_h, self._cyl_r, self._half[self._box_idx]
        else:
            key = mask.tobytes()
            meta = self._bounds_cache.get(key)
            if meta is None:
                sel = np.flatnonzero(mask)
                c = self._is_cyl[sel]
                meta = (
                    sel,
                    np.flatnonzero(c),
                    np.flatnonzero(~c),
                    self._cyl[sel][c, 1],
                    self._cyl[sel][c, 0],
                    self._half[sel][~c],
                )
                self._bounds_cache[key] = meta
            sel, ci, bi, cyl_h, cyl_r, half = meta
        Ts = T if sel is None else T[:, sel]
        R = Ts[..., :3, :3]
        centres = Ts[..., :3, 3]
        if self._held is not None and (sel is None or sel[-1] == len(self._shapes) - 1):
            centres = centres.copy()
            centres[:, -1] += R[:, -1] @ self._held_box_center
        ext = np.empty_like(centres)
        a = R[:, ci][..., 2]
        ext[:, ci] = cyl_h[:, None] * np.abs(a) + cyl_r[:, None] * np.sqrt(
            np.clip(1.0 - a * a, 0.0, 1.0)
        )
        ext[:, bi] = np.einsum("ksij,sj->ksi", np.abs(R[:, bi]), half)
        if sel is None:
            return centres - ext, centres + ext
        K, S = len(T), len(self._shapes)
        lo = np.full((K, S, 3), np.inf)
        hi = np.full((K, S, 3), -np.inf)
        lo[:, sel] = centres - ext
        hi[:, sel] = centres + ext
        return lo, hi

    def _query(
        self,
        T: FloatArray,
        world_mask: FloatArray | None,
        with_self: bool,
        ignore: Collection[str],
        held_ignore: Collection[str],
        first_only: bool,
        held_ignore_rows: FloatArray | None = None,
    ) -> list[list[tuple[str, str]]]:
        K = len(T)
        lo, hi = self._bounds(T, None if with_self or world_mask is None else world_mask)

        names, olo, ohi, oobjs, allowed, exact = self._obstacle_arrays()
        held_obs: list[int] = []
        if ignore or held_ignore:
            allowed = allowed.copy()
            for o, n in enumerate(names):
                if n in ignore:
                    allowed[:, o] = False
                elif n in held_ignore and self._held is not None:
                    held_obs.append(o)
        if held_obs and held_ignore_rows is None:
            allowed[-1, held_obs] = False
            held_obs = []
        if world_mask is not None:
            allowed = allowed & world_mask[:, None]
        # per axis (numpy reduces a short last axis slowly): (K, S, 1) against (O,)
        ov = [(lo[:, :, None, d] <= ohi[:, d]) & (hi[:, :, None, d] >= olo[:, d]) for d in range(3)]
        cand_world = ov[0] & ov[1] & ov[2] & allowed  # (K, S, O): bounding boxes overlap
        if held_obs:  # the held part may touch these only in the rows flagged
            rows = np.flatnonzero(np.asarray(held_ignore_rows, dtype=bool))
            cand_world[rows[:, None], -1, np.asarray(held_obs)[None, :]] = False
        # Exact without fcl: against an obstacle that is its own axis-aligned box, an object
        # whose bounding box lies within the obstacle's extent along two axes collides
        # exactly when the boxes overlap along the third (its extreme points along that
        # axis lie inside the obstacle's footprint). Most arm/table pairs are decided here.
        sure = np.zeros_like(cand_world)
        if exact.any() and cand_world.any():
            ins = [
                (lo[:, :, None, d] >= olo[:, d]) & (hi[:, :, None, d] <= ohi[:, d])
                for d in range(3)
            ]
            inside = (ins[0] & (ins[1] | ins[2])) | (ins[1] & ins[2])  # two axes of three
            sure = cand_world & inside & exact & self._tight[:, None]
        sp = self._self_pairs if with_self else self._self_pairs[:0]
        la, ha, lb, hb = lo[:, sp[:, 0]], hi[:, sp[:, 0]], lo[:, sp[:, 1]], hi[:, sp[:, 1]]
        cand_self = (
            (la[..., 0] <= hb[..., 0])
            & (ha[..., 0] >= lb[..., 0])
            & (la[..., 1] <= hb[..., 1])
            & (ha[..., 1] >= lb[..., 1])
            & (la[..., 2] <= hb[..., 2])
            & (ha[..., 2] >= lb[..., 2])
        )  # (K, P)
        results: list[list[tuple[str, str]]] = [[] for _ in range(K)]
        req = self._request
        objs = self._objs
        shapes = self._shapes
        collide, Result, Transform = fcl.collide, fcl.CollisionResult, fcl.Transform
        kw, sw, ow = np.nonzero(cand_world)
        sure_w = sure[kw, sw, ow].tolist()
        ks_, ps_ = np.nonzero(cand_self)
        # per configuration: world pairs (shape, obstacle) in shape-major order, then self
        # pairs, as index ranges into the flat arrays above
        w_start_a = np.searchsorted(kw, np.arange(K + 1))
        s_start_a = np.searchsorted(ks_, np.arange(K + 1))
        todo = np.flatnonzero(
            (w_start_a[1:] > w_start_a[:-1]) | (s_start_a[1:] > s_start_a[:-1])
        ).tolist()
        w_start, s_start = w_start_a.tolist(), s_start_a.tolist()
        sw_l, ow_l, ps_l = sw.tolist(), ow.tolist(), ps_.tolist()
        for k in todo:
            placed: set[int] = set()
            Tk = T[k]
            hits = results[k]
            for i in range(w_start[k], w_start[k + 1]):
                s_i, o_i = sw_l[i], ow_l[i]
                if sure_w[i]:
                    hit = True
                else:
                    if s_i not in placed:
                        objs[s_i].setTransform(Transform(Tk[s_i, :3, :3], Tk[s_i, :3, 3]))
                        placed.add(s_i)
                    hit = collide(objs[s_i], oobjs[o_i], req, Result())
                if hit:
                    hits.append((shapes[s_i].name, names[o_i]))
                    if first_only:
                        break
            if hits and first_only:
                continue
            for i in range(s_start[k], s_start[k + 1]):
                a, b = int(sp[ps_l[i], 0]), int(sp[ps_l[i], 1])
                for idx in (a, b):
                    if idx not in placed:
                        objs[idx].setTransform(Transform(Tk[idx, :3, :3], Tk[idx, :3, 3]))
                        placed.add(idx)
                if collide(objs[a], objs[b], req, Result()):
                    hits.append((shapes[a].name, shapes[b].name))
                    if first_only:
                        break
        return results

    def _obstacle_arrays(self):
        if self._obs_cache is None:
            names = sorted(self._obstacles)
            obs = [self._obstacles[n] for n in names]
            allowed = np.ones((len(self._shapes), len(obs)), dtype=bool)
            for s, shape in enumerate(self._shapes):
                if shape.name == "link1/trunk" and "pedestal" in names:
                    allowed[s, names.index("pedestal")] = False
            self._obs_cache = (
                names,
                np.array([o.lo for o in obs], dtype=float).reshape(-1, 3),
                np.array([o.hi for o in obs], dtype=float).reshape(-1, 3),
                [o.obj for o in obs],
                allowed,
                np.array([o.aabb_exact for o in obs], dtype=bool),
            )
        return self._obs_cache

    def in_collision(
        self,
        q: Vec6,
        opening: float = 0.0,
        ignore: Collection[str] = (),
        held_ignore: Collection[str] = (),
    ) -> bool:
        """True when configuration ``q`` collides (see :meth:`collisions`)."""
        return bool(self.collisions(q, opening, ignore, held_ignore)[0])

    def check(
        self,
        q: Vec6,
        opening: float = 0.0,
        ignore: Collection[str] = (),
        held_ignore: Collection[str] = (),
    ) -> None:
        """Raise :class:`CollisionError` naming the first colliding pair at ``q``."""
        hits = self.collisions(q, opening, ignore, held_ignore)[0]
        if hits:
            raise CollisionError(hits[0][0], hits[0][1], q)

    # -- paths --------------------------------------------------------------------------------
    def check_joint_path(
        self,
        waypoints: JointBatch,
        opening: float = 0.0,
        ignore: Collection[str] = (),
        held_ignore: Collection[str] = (),
        resolution: float = PATH_JOINT_RESOLUTION,
    ) -> FloatArray:
        """Check a piecewise-linear joint-space path: limits at every waypoint and collisions
        at configurations no more than ``resolution`` apart in any joint.

        Returns:
            The configurations that were checked (N, 6), waypoints included.

        Raises:
            NotWithinJointLimits: a waypoint is outside the limits (the segments between
                waypoints inside the limits stay inside: the limits are a box).
            CollisionError: the first configuration along the path that collides.
        """
        W = interpolate_joint_path(waypoints, resolution)
        for w in np.atleast_2d(np.asarray(waypoints, dtype=float)):
            self.robot.check_limits(w)
        hits = self.collisions(W, opening, ignore, held_ignore)
        for q, h in zip(W, hits, strict=True):
            if h:
                raise CollisionError(h[0][0], h[0][1], q)
        return W
