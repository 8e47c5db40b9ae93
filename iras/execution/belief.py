"""What the execution layer believes about the parts: sensed, put down, held or fixtured.

The belief is built only from what the cell's sensors report (detections, jaw widths) and from
what the execution layer itself commanded (a putdown leaves the part where it was put). It
mirrors into a :class:`~iras.kinematics.collision.CollisionScene` for collision-checked
motions. A part an earlier motion passed close to is marked ``stale``: it is located again
before it is used (Sec. I: prior actions may disturb the poses of other objects).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from iras.errors import IrasError
from iras.geometry import load_part, placement_transform
from iras.geometry.poses import register_pose
from iras.geometry.stable_poses import pose_class, yaw_symmetry_order
from iras.interfaces.sensor import PartDetection
from iras.kinematics.collision import CollisionScene
from iras.types import Mat4


@dataclass
class PartBelief:
    """One part as the execution layer knows it.

    Attributes:
        name: the part.
        state: ``"unknown"`` (never sensed), ``"table"``, ``"held"``, ``"fixtured"``, ``"mated"``.
        T_world_part: believed pose (world), None when unknown.
        pose_class: stable pose class when on the table.
        pose_id: the pose's id in the pose table (a label of the plan's pose variables).
        grasp: the grasp id while held.
        T_tcp_part: the part in the TCP frame while held.
        stale: a motion passed close to it since it was last sensed or placed.
        alternatives: other readings of the last detection that vision could not tell
            from the one taken (``{"pose_class", "x", "y", "theta"}``; see
            :func:`reading_for_width`), empty when the detection was unambiguous.
    """

    name: str
    state: str = "unknown"
    T_world_part: Mat4 | None = None
    pose_class: str | None = None
    pose_id: str | None = None
    grasp: str | None = None
    T_tcp_part: Mat4 | None = None
    stale: bool = False
    alternatives: tuple = ()


class Belief:
    """The execution layer's picture of the parts, kept in sync with a collision scene."""

    def __init__(self, parts, scene: CollisionScene):
        """``parts``: instance name -> model name (or a sequence of model names)."""
        items = dict(parts) if hasattr(parts, "items") else {p: p for p in parts}
        self.parts = {p: PartBelief(p) for p in items}
        self.models = {p: load_part(m) for p, m in items.items()}
        self.scene = scene
        #: mated part -> (the part it was inserted into, T_base_part): it moves with its base
        self.riders: dict[str, tuple[str, Mat4]] = {}

    def __getitem__(self, part: str) -> PartBelief:
        return self.parts[part]

    def on_table(self) -> list[PartBelief]:
        return [b for b in self.parts.values() if b.state == "table"]

    # -- updates ------------------------------------------------------------------------
    def sensed(self, det: PartDetection) -> PartBelief:
        """The part is where the sensor says.

        A sensor that knows theta only modulo ``det.info["theta_period"]`` (the vision
        module, for classes that look alike after a half turn) gets its theta made canonical
        (:func:`canonical_theta`) when a turn by the period is a symmetry of the part in
        that class (the yaws are then the same placement): the one nearest the part's
        believed yaw when it was last believed in this class, else the representative in
        [-period/2, period/2]. So one part sensed twice keeps one pose (one pose id) however
        the tie fell. When the period is not a symmetry (the two placements differ, only
        their looks from above agree) the sensor's theta is kept as it reports it.
        """
        cls = pose_class(self.models[det.part], det.pose_class)
        theta = det.theta
        period = float((det.info or {}).get("theta_period", 2 * math.pi))
        if 0 < period < 2 * math.pi - 1e-9 and _period_is_symmetry(
            self.models[det.part], cls, period
        ):
            b = self.parts[det.part]
            prev = None
            if b.T_world_part is not None and b.pose_class == det.pose_class:
                M = b.T_world_part[:3, :3] @ cls.T_table_part[:3, :3].T
                prev = math.atan2(M[1, 0], M[0, 0])
            theta = canonical_theta(theta, period, prev)
        T = placement_transform(cls, theta, (det.x, det.y))
        b = self.rest(det.part, T, det.pose_class)
        b.alternatives = tuple(dict(a) for a in (det.info or {}).get("alternatives", ()))
        return b

    def rest(self, part: str, T_world_part: Mat4, cls: str | None) -> PartBelief:
        """The part lies on the table at ``T_world_part`` (sensed or just put down)."""
        b = self.parts[part]
        b.state, b.T_world_part, b.pose_class = "table", np.array(T_world_part), cls
        b.pose_id = register_pose(T_world_part, part=part)
        b.grasp, b.T_tcp_part, b.stale = None, None, False
        b.alternatives = ()
        if self.scene.held is not None and self.scene.held[0] == part:
            self.scene.release()
        self.scene.set_part(part, self.models[part].mesh, b.T_world_part)
        self._place_riders(part)
        return b

    def held(self, part: str, grasp_id: str, T_part_tcp: Mat4) -> None:
        """The part is in the gripper with ``grasp_id``."""
        b = self.parts[part]
        b.state, b.grasp = "held", grasp_id
        b.T_tcp_part = np.linalg.inv(np.asarray(T_part_tcp, dtype=float))
        b.T_world_part, b.pose_class, b.pose_id, b.stale = None, None, None, False
        self.scene.remove_part(part)
        mesh = self.models[part].mesh
        riders = self.riders_of(part)
        if riders:
            # what is mated with the part comes along: held as one body with it
            import trimesh

            meshes = [mesh]
            for r, T_base_r in riders.items():
                m = self.models[r].mesh.copy()
                m.apply_transform(T_base_r)
                meshes.append(m)
                self.scene.remove_part(r)
                rb = self.parts[r]
                rb.T_world_part, rb.pose_id = None, None
            mesh = trimesh.util.concatenate(meshes)
        self.scene.hold(part, mesh, b.T_tcp_part)

    def lost(self, part: str) -> None:
        """Nothing is known about where the part is (a failed pickup, a drop)."""
        b = self.parts[part]
        if self.scene.held is not None and self.scene.held[0] == part:
            self.scene.release()
        self.scene.remove_part(part)
        b.state, b.T_world_part, b.pose_class, b.pose_id = "unknown", None, None, None
        b.grasp, b.T_tcp_part, b.stale = None, None, False
        b.alternatives = ()

    def swap(self, a: str, b: str) -> None:
        """Exchange what is believed of two alike instances (one model) lying on the table:
        which physical object is called ``a`` and which ``b`` is execution's choice."""
        pa, pb = self.parts[a], self.parts[b]
        if self.models[a].name != self.models[b].name:
            raise ValueError(f"{a} and {b} are not instances of one model")
        for f in ("state", "T_world_part", "pose_class", "pose_id", "grasp", "T_tcp_part", "stale"):
            va, vb = getattr(pa, f), getattr(pb, f)
            setattr(pa, f, vb)
            setattr(pb, f, va)
        for name, pbel in ((a, pa), (b, pb)):
            if pbel.T_world_part is None:
                self.scene.remove_part(name)
            else:
                self.scene.set_part(name, self.models[name].mesh, pbel.T_world_part)

    def riders_of(self, base: str) -> dict[str, Mat4]:
        """The parts mated with ``base`` (directly or through another), with their pose in
        ``base``'s frame."""
        out: dict[str, Mat4] = {}
        for r, (b, T) in self.riders.items():
            if b == base:
                out[r] = T
                for rr, T2 in self.riders_of(r).items():
                    out[rr] = T @ T2
        return out

    def _place_riders(self, base: str) -> None:
        T_base = self.parts[base].T_world_part
        for r, T_base_r in self.riders_of(base).items():
            rb = self.parts[r]
            rb.T_world_part = T_base @ T_base_r
            rb.pose_id = register_pose(rb.T_world_part, part=r, kind="mated")
            self.scene.set_part(r, self.models[r].mesh, rb.T_world_part)

    def mated(self, part: str, base: str, T_world_part: Mat4) -> None:
        """``part`` was inserted into ``base`` and released there: it moves with ``base``."""
        self.fixed(part, T_world_part, "mated")
        T_base = self.parts[base].T_world_part
        self.riders[part] = (base, np.linalg.inv(T_base) @ np.asarray(T_world_part, dtype=float))

    def fixed(self, part: str, T_world_part: Mat4, state: str = "fixtured") -> None:
        """The part stays at ``T_world_part`` in a fixture (or mated)."""
        b = self.parts[part]
        if self.scene.held is not None and self.scene.held[0] == part:
            self.scene.release()
        b.state, b.T_world_part = state, np.array(T_world_part)
        b.pose_id = register_pose(T_world_part, part=part, kind=state)
        b.grasp, b.T_tcp_part, b.stale = None, None, False
        self.scene.set_part(part, self.models[part].mesh, b.T_world_part)
        self._place_riders(part)

    # -- disturbance --------------------------------------------------------------------
    def aabb(self, part: str) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box of the believed part (world, m)."""
        b = self.parts[part]
        v = np.asarray(self.models[part].mesh.vertices) @ b.T_world_part[:3, :3].T
        v = v + b.T_world_part[:3, 3]
        return v.min(axis=0), v.max(axis=0)


def _period_is_symmetry(model, cls, period: float) -> bool:
    """True when turning the part by ``period`` (rad) about the vertical in class ``cls`` is
    one of its symmetries (``period`` a multiple of 2π / the class's yaw symmetry order)."""
    order = yaw_symmetry_order(model, cls)
    k = 2 * math.pi / period
    return abs(k - round(k)) < 1e-6 and order % round(k) == 0


def canonical_theta(theta: float, period: float, near: float | None = None) -> float:
    """The representative of ``theta`` modulo ``period`` (rad): the one nearest ``near``
    (rad, angular distance) when given, else the one in [-period/2, period/2]; in (-pi, pi].

    Raises:
        InvalidValue: ``theta`` or ``period`` is not finite, or ``period`` <= 0.
    """
    from iras.errors import InvalidValue

    if not (math.isfinite(theta) and math.isfinite(period) and period > 0):
        raise InvalidValue(
            "theta modulo theta_period", (theta, period), "must be finite, with a period > 0"
        )
    base = math.remainder(theta, period)
    if near is None:
        return base
    k = max(1, round(2 * math.pi / period))
    cands = [base + i * period for i in range(k)]

    def dist(a: float) -> float:
        return abs(math.remainder(a - near, 2 * math.pi))

    best = min(cands, key=dist)
    return math.atan2(math.sin(best), math.cos(best))


def reading_widths(model, alternatives, grasp, T_world_part: Mat4) -> list[tuple[dict, float]]:
    """The width the jaws would measure closing with ``grasp`` on the part believed at
    ``T_world_part`` if it lay as each of the ``alternatives`` has it (readings of a
    detection, see :class:`PartBelief`): under a reading the TCP the jaws close at lies
    elsewhere in the part's frame; the grasp of ``model`` whose closing axis is that TCP's
    (within 10°) and whose centre is nearest gives the width. Readings no grasp explains are
    left out."""
    from iras.geometry import grasps as part_grasps
    from iras.geometry.stable_poses import pose_class as model_pose_class

    T_world_tcp = np.asarray(T_world_part) @ grasp.T_part_tcp
    out = []
    for alt in alternatives:
        try:
            cls = model_pose_class(model, alt["pose_class"])
        except IrasError:  # a reading of a class the model does not have
            continue
        T_alt = placement_transform(cls, float(alt["theta"]), (float(alt["x"]), float(alt["y"])))
        T_part_tcp = np.linalg.inv(T_alt) @ T_world_tcp
        c, p = T_part_tcp[:3, 1], T_part_tcp[:3, 3]
        near = [
            g
            for g in part_grasps(model)
            if abs(float(g.T_part_tcp[:3, 1] @ c)) > math.cos(math.radians(10.0))
        ]
        if near:
            g = min(near, key=lambda g: float(np.linalg.norm(g.T_part_tcp[:3, 3] - p)))
            out.append((alt, float(g.width)))
    return out


def reading_for_width(
    model, alternatives, grasp, T_world_part: Mat4, width: float, tol: float
) -> dict | None:
    """Which of the ``alternatives`` the jaws met: closed with ``grasp`` on the part believed
    at ``T_world_part``, they measured ``width`` (m); the reading whose width
    (:func:`reading_widths`) is nearest it, and nearer than the grasp's own width and within
    ``tol``, else None."""
    best, best_err = None, min(tol, abs(width - grasp.width))
    for alt, w in reading_widths(model, alternatives, grasp, T_world_part):
        if abs(w - width) < best_err:
            best, best_err = alt, abs(w - width)
    return best
