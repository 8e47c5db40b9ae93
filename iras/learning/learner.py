"""The learner: a demonstration (glove + wrist tracker + the located scene) -> a goal term.

The learner is one module over 600 lines (CONTRIBUTING): its steps share one state (the parts'
poses, what is mated into what, the facts found), which the release classification, the frame
choice and the fluents read and write; splitting it along those steps is a follow-up.

It reads nothing but the demonstration and the cell database (part models with their faces and
mate features, the cell's fixtures with their faces and areas; :mod:`iras.geometry`): never a
scenario, never the simulator. Steps (``docs/learning.md``):

1. segment into holds (:mod:`iras.learning.segment`);
2. for each hold, the wrist averaged over the grasp window puts the fingertips' pinch point
   (the header's ``pinch_point_wrist``) in the world; the part nearest it (inside a part
   counts as negative distance) is the one grasped; an assembly is grasped by its base (parts
   mated into it go along); ``T_wrist_part`` follows from the part's pose as last known;
3. the wrist averaged over the release window gives the part's pose at the release; it is
   **mated** when it lies near another part and matches a mate of the two models (the least
   error over the mate's equivalent configurations; a round peg's turn about its axis is free),
   **fixtured** when two of its faces lie on two faces of a fixture (the contact face pairs,
   checked by the Sec. V solver ``fixture_pose_for``), **on the table** when it rests there in
   a stable pose (``canonicalize``, and the area whose rectangle holds its centre of mass),
   otherwise released in mid-air (an error); the pose is then snapped (FTm slid along the jaws,
   the canonical resting pose) and tracked on;
4. the mate vector is the direction of the held part's last 25 mm into its mate, snapped to the
   mate's insertion; the mate faces are the peg's and hole's feature faces and the planar faces
   that touch at the mate;
5. a symmetric base part has no frame the cameras could tell apart: of its equivalent frames the
   learner reports the one whose contact face pairs, then mate ids, sort first;
6. every mate gives an ``assembled`` fluent (``assembled/8`` when its base was in a fixture at
   that moment, ``assembled/6`` with ``placed_object`` when it rested on an area), named
   ``<held>_in_<base>``, ordered by base and mate id (not by the order demonstrated); a base moved after its mates gives ``placed/4`` (or ``fixtured/5``)
   for where it ends.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from iras.geometry import canonicalize, fixture_pose_for, load_cell, load_part, placement_transform
from iras.geometry.errors import FixturePoseError, UnknownName
from iras.geometry.fixture_pose.contact import clipped_triangle_areas, fixture_face_rectangle
from iras.geometry.mates import mate_alternatives as _mate_alternatives
from iras.geometry.parts.queries import winding_inside
from iras.geometry.stable_poses import part_symmetries, pose_class
from iras.geometry.tolerances import MIN_FIXTURE_CONTACT_AREA
from iras.geometry.transforms import invert, make_transform
from iras.learning.demo_format import Demonstration
from iras.learning.errors import LearnError
from iras.learning.segment import Segmentation, segment
from iras.planning.terms import LIST

#: The pinch point must lie within this of the grasped part's surface (m).
GRASP_REACH = 0.03
#: A release pose matches a mate within these (m, rad): the estimate's error is far below.
MATE_SNAP_POS = 0.003
MATE_SNAP_ANGLE = math.radians(5.0)
#: A released part this close to another part (m) is against it: it must match a mate.
NEAR_PART = 0.003
#: The final approach that gives the mate vector: the last this much of the path (m) ...
APPROACH_LENGTH = 0.025
#: ... spanning at least this (m), within this angle of the mate's insertion.
APPROACH_MIN_SPAN = 0.008
APPROACH_ANGLE = math.radians(25.0)
#: A part face lies on a fixture face within this distance and angle.
CONTACT_DIST = 0.003
CONTACT_ANGLE = math.radians(8.0)
#: A released part rests on the table when its lowest point is within this of it (m).
TABLE_DIST = 0.004
#: ... or above a fixture's base plate within this (m), then it is in the fixture.
FIXTURE_DIST = 0.004


@dataclass
class PartState:
    """Where a part is (learner's estimate): ``table`` (area, class), ``fixture`` (fixture,
    pairs), ``mated`` (base, mate)."""

    kind: str
    area: str | None = None
    pose_class: str | None = None
    fixture: str | None = None
    pairs: tuple[tuple[str, str], ...] = ()
    base: str | None = None
    mate: str | None = None


@dataclass
class MateFact:
    """One learned mate and what it rests on."""

    held: str
    base: str
    t: float
    T_base_held: np.ndarray  # the estimate (unsnapped), base frame
    approach_base: np.ndarray  # unit direction of the final approach, base frame
    mate: str = ""
    error_mm: float = 0.0
    error_deg: float = 0.0
    vector: tuple[float, ...] = ()
    vector_deg: float = 0.0
    base_state: PartState | None = None
    confidence: dict[str, float] = field(default_factory=dict)
    #: world frame at the release (m): the peg feature's base point and axis as estimated
    #: (unsnapped), the hole's entry point and axis on the base part as tracked
    world: dict[str, list[float]] = field(default_factory=dict)


@dataclass
class LearnedGoal:
    """The result of :func:`learn`.

    Attributes:
        fluents: the goal fluents (terms of :mod:`iras.planning.terms`, ``None`` = ``_``).
        text: the goal as one Prolog list term (:func:`iras.learning.goal_term.goal_text`).
        elements: per fluent, the confidence of each element (``mate_transform``, ...).
        mates: per mate, its estimate (error of the unsnapped estimate from the snapped mate).
        segments: the phases found.
        learn_ms: wall time.
    """

    fluents: list[Any]
    text: str
    elements: list[dict[str, Any]]
    mates: list[dict[str, Any]]
    segments: list[dict[str, Any]]
    learn_ms: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            "goal": self.text,
            "elements": self.elements,
            "mates": self.mates,
            "segments": self.segments,
            "learn_ms": round(self.learn_ms, 3),
        }


_ALTERNATIVES: dict[tuple, tuple] = {}


def mate_alternatives(mate_id: str) -> tuple:
    """:func:`iras.geometry.mates.mate_alternatives`, remembered per mate and data folders."""
    from iras.datafolders import data_folders

    key = (mate_id, tuple(str(f) for f in data_folders()))
    if key not in _ALTERNATIVES:
        _ALTERNATIVES[key] = tuple(_mate_alternatives(mate_id))
    return _ALTERNATIVES[key]


_SURFACES: dict[int, Any] = {}


def surface_distance(mesh, points: np.ndarray) -> np.ndarray:
    """Distance (m) of each point to the surface of ``mesh`` (python-fcl, one BVH per mesh:
    :func:`iras.geometry.parts.queries.surface_distance` builds it per call)."""
    import fcl

    from iras.geometry.collision import mesh_bvh

    key = id(mesh)
    hit = _SURFACES.get(key)
    if hit is None or hit[0] is not mesh:
        hit = _SURFACES[key] = (mesh, fcl.CollisionObject(mesh_bvh(mesh), fcl.Transform()))
    surface = hit[1]
    out = []
    for p in np.atleast_2d(points):
        probe = fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(np.asarray(p, float)))
        d = fcl.distance(surface, probe, fcl.DistanceRequest(), fcl.DistanceResult())
        out.append(max(0.0, d))
    return np.asarray(out)


# -- poses -----------------------------------------------------------------------------------
def mean_pose(rows: np.ndarray) -> np.ndarray:
    """The mean of tracker rows ``x y z qw qx qy qz`` (quaternions sign-aligned)."""
    p = rows[:, :3].mean(axis=0)
    q = rows[:, 3:].copy()
    q[q @ q[0] < 0] *= -1
    qm = q.mean(axis=0)
    qm /= np.linalg.norm(qm)
    R = Rotation.from_quat([qm[1], qm[2], qm[3], qm[0]]).as_matrix()
    return make_transform(R, p)


def _angle(R: np.ndarray) -> float:
    return float(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2))))


def _symmetry_transforms(model) -> list[np.ndarray]:
    c = model.center_mass
    return [make_transform(S, c - S @ c) for S in part_symmetries(model)]


def mate_error(T_est: np.ndarray, m, held_model) -> tuple[float, float]:
    """Position (m) and angle (rad) of an estimated ``T_other_part`` from the mated pose
    ``m``: a round mate compares the peg's base point and axis (its turn about the axis is
    free), a rect one the whole pose, over the held part's symmetries."""
    T_m = np.asarray(m.T_other_part)
    if m.kind == "round":
        bp, ax = m.peg.point, m.peg.axis
        pos = float(
            np.linalg.norm((T_est[:3, :3] @ bp + T_est[:3, 3]) - (T_m[:3, :3] @ bp + T_m[:3, 3]))
        )
        cosang = float((T_est[:3, :3] @ ax) @ (T_m[:3, :3] @ ax))
        return pos, math.acos(max(-1.0, min(1.0, cosang)))
    best = (math.inf, math.inf)
    for S in _symmetry_transforms(held_model):
        T = T_est @ S
        pos = float(np.linalg.norm(T[:3, 3] - T_m[:3, 3]))
        ang = _angle(T[:3, :3].T @ T_m[:3, :3])
        if pos + 0.05 * ang < best[0] + 0.05 * best[1]:
            best = (pos, ang)
    return best


def mate_faces(mate_id: str) -> tuple[tuple[str, str], ...]:
    """The faces that meet at a mate: the peg feature's face(s) with the hole feature's,
    then every planar face of the held part lying on a planar face of the other (opposite
    normals, the same plane, overlapping), in the held part's face order."""
    m = mate_alternatives(mate_id)[0]
    held = load_part(m.mate.part)
    other = load_part(m.mate.other_part)
    pairs: list[tuple[str, str]] = []
    if m.kind == "round":
        pairs.append((m.peg.face, m.hole.face))
    else:
        T = np.asarray(m.T_other_part)
        for pf in m.peg.faces:
            n = T[:3, :3] @ held.faces[pf].normal
            for hf in m.hole.faces:
                if float(n @ other.faces[hf].normal) < -0.999:
                    pairs.append((pf, hf))
    T = np.asarray(m.T_other_part)
    tris_other = np.asarray(other.mesh.triangles)
    feature_faces = {m.peg.face, *m.peg.faces}
    for f in held.faces.values():
        if f.kind != "plane" or f.id in feature_faces or not len(f.triangles):
            continue
        n = T[:3, :3] @ f.normal
        pts = np.asarray(held.mesh.triangles)[f.triangles].reshape(-1, 3)
        pts = np.vstack([pts, np.asarray(held.mesh.triangles)[f.triangles].mean(axis=1)])
        pts = pts @ T[:3, :3].T + T[:3, 3]
        for g in other.faces.values():
            if g.kind != "plane" or float(n @ g.normal) > -0.999:
                continue
            on_plane = np.abs((pts - g.point) @ g.normal) < 1e-5
            if not on_plane.any():
                continue
            d = surface_distance(other.mesh, pts[on_plane])
            tri_g = tris_other[g.triangles]
            if (d < 1e-5).sum() >= 3 and len(tri_g):
                pairs.append((f.id, g.id))
    return tuple(pairs)


def _vector_term(v: np.ndarray) -> tuple:
    out = []
    for x in v:
        r = round(float(x))
        out.append(int(r) if abs(float(x) - r) < 1e-9 else round(float(x), 6))
    return (LIST, *out)


def _pairs_term(pairs) -> tuple:
    return (LIST, *(("-", a, b) for a, b in pairs))


# -- the learner -----------------------------------------------------------------------------
class _Learner:
    def __init__(self, demo: Demonstration):
        self.demo = demo
        self.cell = load_cell()
        self.models = {p.instance: load_part(p.model) for p in demo.parts}
        self.T: dict[str, np.ndarray] = {}
        for p in demo.parts:
            self.T[p.instance] = placement_transform(
                pose_class(self.models[p.instance], p.pose_class), p.theta, (p.x, p.y)
            )
        self.state = {p.instance: PartState("table", pose_class=p.pose_class) for p in demo.parts}
        self.parent: dict[str, str | None] = {p: None for p in self.T}
        self.openings = {f.name: f.opening for f in demo.fixtures}
        self.handled: dict[str, float] = {}
        self.mates: list[MateFact] = []
        self.moved_after_mate: set[str] = set()
        self.ident_conf: dict[str, float] = {}

    # the group of a part: itself and everything mated into it, recursively
    def group(self, part: str) -> list[str]:
        out = [part]
        for c, p in self.parent.items():
            if p == part:
                out += self.group(c)
        return out

    def root(self, part: str) -> str:
        while self.parent[part] is not None:
            part = self.parent[part]  # type: ignore[assignment]
        return part

    def set_pose(self, part: str, T_new: np.ndarray) -> None:
        T_old = self.T[part]
        delta = T_new @ invert(T_old)
        for c in self.group(part)[1:]:
            self.T[c] = delta @ self.T[c]
        self.T[part] = T_new

    def identify(self, p_world: np.ndarray, t: float) -> tuple[str, float]:
        ds = []
        for name, T in self.T.items():
            m = self.models[name]
            local = (invert(T) @ np.append(p_world, 1.0))[:3]
            d = float(surface_distance(m.mesh, local[None, :])[0])
            if winding_inside(np.asarray(m.mesh.triangles), local[None, :])[0]:
                d = -d
            ds.append((d, name))
        ds.sort()
        d1, name = ds[0]
        if d1 > GRASP_REACH:
            raise LearnError(
                t,
                f"the hand closed on nothing: the nearest part, {name}, is {d1 * 1e3:.0f} mm "
                f"from the fingertips (a grasp needs {GRASP_REACH * 1e3:.0f} mm)",
            )
        d2 = ds[1][0] if len(ds) > 1 else d1 + 0.02
        return name, float(np.clip((d2 - d1) / 0.02, 0.0, 1.0))

    def run(self, seg: Segmentation) -> None:
        demo = self.demo
        pinch = np.asarray(demo.pinch_point_wrist)
        for h in seg.holds:
            t_close, t_open = float(demo.t[h.i_close]), float(demo.t[h.i_open])
            W_g = mean_pose(demo.wrist[h.grasp])
            p = W_g[:3, :3] @ pinch + W_g[:3, 3]
            part, conf = self.identify(p, t_close)
            held = self.root(part)
            self.ident_conf[held] = min(conf, self.ident_conf.get(held, 1.0))
            if self.state[held].kind == "mated":  # pragma: no cover - root() is never mated
                raise LearnError(t_close, f"{held} is mated and cannot be taken out")
            T_wrist_part = invert(W_g) @ self.T[held]
            W_r = mean_pose(demo.wrist[h.release])
            T_rel = W_r @ T_wrist_part
            rows = demo.wrist[h.transport]
            rows = rows[np.all(np.isfinite(rows), axis=1)]
            R_w = Rotation.from_quat(rows[:, [4, 5, 6, 3]]).as_matrix()
            path = (R_w @ T_wrist_part[:3, :3], R_w @ T_wrist_part[:3, 3] + rows[:, :3])
            if any(f.base == held for f in self.mates):
                self.moved_after_mate.add(held)
            self.handled[held] = t_open
            self.release(held, T_rel, path, t_open)

    # -- release -------------------------------------------------------------------------------
    def release(
        self, held: str, T: np.ndarray, path: tuple[np.ndarray, np.ndarray], t: float
    ) -> None:
        model = self.models[held]
        group = set(self.group(held))
        verts = model.mesh.vertices @ T[:3, :3].T + T[:3, 3]
        # against another part?
        near = []
        for other, T_o in self.T.items():
            if other in group:
                continue
            mo = self.models[other]
            local = verts @ invert(T_o)[:3, :3].T + invert(T_o)[:3, 3]
            lo, hi = mo.mesh.bounds
            box = np.all((local > lo - NEAR_PART) & (local < hi + NEAR_PART), axis=1)
            if box.any():
                cand = local[box]
                inside = winding_inside(np.asarray(mo.mesh.triangles), cand)
                d = 0.0 if inside.any() else float(np.min(surface_distance(mo.mesh, cand)))
                if d < NEAR_PART:
                    near.append(other)
        if near:
            self.mate(held, T, path, near, t)
            return
        z_min = float(verts[:, 2].min())
        for fx_name, fx in self.cell.fixtures.items():
            Tf = invert(fx.T_world_fixture)
            local = verts @ Tf[:3, :3].T + Tf[:3, 3]
            base = fx.model.faces.get("base")
            if base is None:  # a fixture without a base plate holds nothing set down
                continue
            plate_z = float(base.point[2])
            _k, ij, _plane, lo, hi = fixture_face_rectangle(
                fx, "base", self.openings.get(fx_name, fx.model.max_opening)
            )
            over = np.all(
                (local[:, list(ij)] >= lo - 0.005) & (local[:, list(ij)] <= hi + 0.005), axis=1
            )
            if over.mean() > 0.5 and abs(float(local[:, 2].min()) - plate_z) < FIXTURE_DIST:
                self.fixture(held, T, fx_name, t)
                return
        if abs(z_min) < TABLE_DIST:
            self.table(held, T, t)
            return
        raise LearnError(
            t,
            f"{held} was released in mid-air: its lowest point is {z_min * 1e3:.0f} mm above the "
            "table and it touches no fixture and no other part",
        )

    def table(self, held: str, T: np.ndarray, t: float) -> None:
        model = self.models[held]
        try:
            cls, yaw, _ = canonicalize(model, T)
        except UnknownName:
            tilt = math.degrees(math.acos(float(np.clip(-T[:3, :3].T[:, 2] @ [0, 0, -1], -1, 1))))
            raise LearnError(
                t, f"{held} was put on the table in no stable pose (tilted; {tilt:.1f} deg)"
            ) from None
        com = T[:3, :3] @ model.center_mass + T[:3, 3]
        T_snap = placement_transform(cls, yaw, (float(com[0]), float(com[1])))
        # keep the part's own frame (canonicalize may have turned it by a symmetry)
        S = invert(T_snap) @ T
        Rs = S[:3, :3]
        Rq = Rotation.from_matrix(Rs).as_matrix()
        best = min(_symmetry_transforms(model), key=lambda X: _angle(X[:3, :3].T @ Rq))
        self.set_pose(held, T_snap @ best)
        area = next((a.name for a in self.cell.areas.values() if a.contains(com)), None)
        self.state[held] = PartState("table", area=area, pose_class=cls.name)

    def fixture(self, held: str, T: np.ndarray, fx_name: str, t: float) -> None:
        model = self.models[held]
        fx = self.cell.fixture(fx_name)
        Tf = invert(fx.T_world_fixture) @ T
        found: list[tuple[str, str, float, float, float]] = []
        for ff in fx.model.faces.values():
            k, ij, plane, lo, hi = fixture_face_rectangle(
                fx, ff.id, self.openings.get(fx_name, fx.model.max_opening)
            )
            for pf in model.faces.values():
                if pf.kind != "plane" or not len(pf.triangles):
                    continue
                n = Tf[:3, :3] @ pf.normal
                ang = math.acos(float(np.clip(-(n @ ff.normal), -1, 1)))
                if ang > CONTACT_ANGLE:
                    continue
                tris = np.asarray(model.mesh.triangles)[pf.triangles] @ Tf[:3, :3].T + Tf[:3, 3]
                dist = float(np.mean(tris[:, :, k]) - plane)
                if abs(dist) > CONTACT_DIST:
                    continue
                area = float(clipped_triangle_areas(tris[:, :, list(ij)], lo, hi).sum())
                if area < MIN_FIXTURE_CONTACT_AREA:
                    continue
                found.append((pf.id, ff.id, abs(dist), ang, area))
        order = list(fx.model.faces)
        found.sort(key=lambda f: (order.index(f[1]), f[2]))
        pairs: list[tuple[str, str]] = []
        res: list[float] = []
        for pf_id, ff_id, d, ang, _ in found:
            if all(ff_id != b and pf_id != a for a, b in pairs):
                pairs.append((pf_id, ff_id))
                res.append(max(d / CONTACT_DIST, ang / CONTACT_ANGLE))
        if len(pairs) < 2:
            touched = ", ".join(f"{a}-{b}" for a, b in pairs) or "no face"
            raise LearnError(
                t,
                f"{held} rests in the {fx_name} touching {touched}: the contact face pairs are "
                "undetermined (the fixture needs two faces of the part against two of its faces)",
            )
        pairs = pairs[:2]
        try:
            fp = fixture_pose_for(model.name, fx_name, pairs)
        except FixturePoseError as exc:
            raise LearnError(t, f"{held} in the {fx_name} on {pairs}: {exc}") from None
        F = np.asarray(fp.T_world_fixtured)
        ang = _angle(F[:3, :3].T @ T[:3, :3])
        if ang > CONTACT_ANGLE:
            raise LearnError(
                t,
                f"{held} in the {fx_name}: {math.degrees(ang):.1f} deg off its fixtured pose for {pairs}",
            )
        Rw = fx.T_world_fixture[:3, :3]
        n1, n2 = (Rw @ fx.model.face(b).normal for _, b in pairs)
        free = np.cross(n1, n2)
        free /= np.linalg.norm(free)
        com_est = T[:3, :3] @ model.center_mass + T[:3, 3]
        com_f = F[:3, :3] @ model.center_mass + F[:3, 3]
        T_snap = F.copy()
        T_snap[:3, 3] += free * float((com_est - com_f) @ free)
        self.set_pose(held, T_snap)
        self.state[held] = PartState("fixture", fixture=fx_name, pairs=tuple(pairs))
        self.fixture_conf = getattr(self, "fixture_conf", {})
        self.fixture_conf[held] = float(np.clip(1.0 - max(res[:2]), 0.0, 1.0))

    def mate(
        self,
        held: str,
        T: np.ndarray,
        path: tuple[np.ndarray, np.ndarray],
        near: list[str],
        t: float,
    ):
        model = self.models[held]
        best: tuple | None = None
        second = math.inf
        occupied = {(f.base, f.mate) for f in self.mates}
        for other in near:
            mo = self.models[other]
            T_rel = invert(self.T[other]) @ T
            for mate in model.mates.values():
                if mate.other_part != mo.name or (other, mate.id) in occupied:
                    continue
                for alt in mate_alternatives(mate.id):
                    pos, ang = mate_error(T_rel, alt, model)
                    score = pos / MATE_SNAP_POS + ang / MATE_SNAP_ANGLE
                    if best is None or score < best[0]:
                        if best is not None:
                            second = min(second, best[0])
                        best = (score, pos, ang, other, mate.id, alt, T_rel)
                    else:
                        second = min(second, score)
        others = " and ".join(near)
        if best is None:
            raise LearnError(
                t,
                f"{held} was released against {others}, but {model.name} has no mate with "
                f"{', '.join(sorted({self.models[o].name for o in near}))}",
            )
        score, pos, ang, other, mate_id, alt, T_rel = best
        if pos > MATE_SNAP_POS or ang > MATE_SNAP_ANGLE:
            raise LearnError(
                t,
                f"{held} was released against {others} in a pose that matches no mate: the "
                f"nearest, {mate_id}, is {pos * 1e3:.1f} mm and {math.degrees(ang):.1f} deg off "
                f"(a mate needs {MATE_SNAP_POS * 1e3:.0f} mm and {math.degrees(MATE_SNAP_ANGLE):.0f} deg)",
            )
        ref = alt.peg.point
        T_o_inv = invert(self.T[other])
        R_p, p_p = path  # the held part along the transport (world)
        pts_world = R_p @ ref + p_p
        pts = pts_world @ T_o_inv[:3, :3].T + T_o_inv[:3, 3]
        final = T_rel[:3, :3] @ ref + T_rel[:3, 3]
        if len(pts):
            dist = np.linalg.norm(pts - final, axis=1)
            k = len(pts) - 1
            while k > 0 and dist[k - 1] <= APPROACH_LENGTH:
                k -= 1
            seg_pts = pts[k:]
        else:
            seg_pts = pts
        span = float(np.linalg.norm(seg_pts[0] - final)) if len(seg_pts) else 0.0
        if span < APPROACH_MIN_SPAN:
            raise LearnError(
                t,
                f"{held} reached {other} without a final approach ({span * 1e3:.1f} mm tracked, "
                f"{APPROACH_MIN_SPAN * 1e3:.0f} mm needed): the mate vector is undetermined",
            )
        X = seg_pts - seg_pts.mean(axis=0)
        u = np.linalg.svd(X, full_matrices=False)[2][0]
        if u @ (final - seg_pts[0]) < 0:
            u = -u
        vang = math.acos(float(np.clip(u @ alt.insertion, -1, 1)))
        if vang > APPROACH_ANGLE:
            raise LearnError(
                t,
                f"{held} went into {other} along a path {math.degrees(vang):.0f} deg off the "
                f"insertion of {mate_id} (at most {math.degrees(APPROACH_ANGLE):.0f}): the mate vector is undetermined",
            )
        T_ow = self.T[other]
        world = {
            "peg_point": (T[:3, :3] @ alt.peg.point + T[:3, 3]).tolist(),
            "peg_axis": (T[:3, :3] @ alt.peg.axis).tolist(),
            "hole_point": (T_ow[:3, :3] @ alt.hole.point + T_ow[:3, 3]).tolist(),
            "hole_axis": (T_ow[:3, :3] @ alt.hole.axis).tolist(),
        }
        self.parent[held] = other
        self.state[held] = PartState("mated", base=other, mate=mate_id)
        self.T[held] = T  # tracked on as estimated (it never moves but with its base)
        self.mates.append(
            MateFact(
                held=held,
                base=other,
                t=t,
                T_base_held=T_rel,
                approach_base=u,
                mate=mate_id,
                error_mm=pos * 1e3,
                error_deg=math.degrees(ang),
                vector=tuple(float(x) for x in alt.insertion),
                vector_deg=math.degrees(vang),
                base_state=replace(self.state[other]),
                world=world,
                confidence={
                    "mate_transform": float(
                        np.clip(1 - score / 2, 0, 1) * np.clip((second - score) / 2, 0, 1)
                    )
                    if math.isfinite(second)
                    else float(np.clip(1 - score / 2, 0, 1)),
                    "mate_vector": float(np.clip(1 - vang / APPROACH_ANGLE, 0, 1)),
                },
            )
        )


def _face_map(model, S: np.ndarray) -> dict[str, str]:
    """Face id -> the face a symmetry transform ``S`` (about the centre of mass) puts it on."""
    out = {}
    for f in model.faces.values():
        n = S[:3, :3] @ f.normal
        p = S[:3, :3] @ f.point + S[:3, 3]
        for g in model.faces.values():
            if (
                g.kind == f.kind
                and float(n @ g.normal) > 1 - 1e-6
                and abs(float((p - g.point) @ g.normal)) < 1e-6
            ):
                out[f.id] = g.id
                break
    return out


def _choose_frames(ln: _Learner) -> None:
    """Step 5: for each base part, the equivalent frame whose facts sort first."""
    bases = sorted({f.base for f in ln.mates})
    for b in bases:
        model = ln.models[b]
        facts = [f for f in ln.mates if f.base == b]
        options = []
        for S in _symmetry_transforms(model):
            fmap = _face_map(model, S)
            ok = True
            new = []
            for f in facts:
                T_rel = S @ f.T_base_held
                hm = ln.models[f.held]
                cand = []
                for mate in hm.mates.values():
                    if mate.other_part != model.name:
                        continue
                    for alt in mate_alternatives(mate.id):
                        pos, ang = mate_error(T_rel, alt, hm)
                        cand.append(
                            (pos / MATE_SNAP_POS + ang / MATE_SNAP_ANGLE, pos, ang, mate.id, alt)
                        )
                cand.sort(key=lambda c: c[0])
                if not cand or cand[0][1] > MATE_SNAP_POS or cand[0][2] > MATE_SNAP_ANGLE:
                    ok = False
                    break
                new.append((f, cand[0], S[:3, :3] @ f.approach_base))
            if not ok:
                continue

            def remap(st: PartState | None, fmap=fmap) -> PartState | None:
                if st is None or st.kind != "fixture":
                    return st
                return replace(st, pairs=tuple((fmap.get(a, a), c) for a, c in st.pairs))

            key = (
                tuple(tuple(remap(f.base_state).pairs) for f, _, _ in new),  # type: ignore[union-attr]
                tuple(c[3] for _, c, _ in new),
            )
            options.append((key, new, remap, S))
        if not options:
            continue
        options.sort(key=lambda o: o[0])
        _, new, remap, S = options[0]
        for f, c, u in new:
            _, pos, ang, mate_id, alt = c
            f.mate, f.error_mm, f.error_deg = mate_id, pos * 1e3, math.degrees(ang)
            f.vector = tuple(float(x) for x in alt.insertion)
            f.vector_deg = math.degrees(math.acos(float(np.clip(u @ alt.insertion, -1, 1))))
            f.base_state = remap(f.base_state)
        ln.state[b] = remap(ln.state[b])  # type: ignore[assignment]


def _fluents(ln: _Learner, t_end: float) -> tuple[list[Any], list[dict[str, Any]]]:
    if not ln.mates:
        last = max(ln.handled.items(), key=lambda kv: kv[1]) if ln.handled else None
        where = f"; the last release put {last[0]} on the table" if last else ""
        raise LearnError(
            last[1] if last else t_end, f"no two parts were brought into contact{where}"
        )
    bases = {f.base for f in ln.mates}
    helds = {f.held for f in ln.mates}
    for part, t in sorted(ln.handled.items(), key=lambda kv: kv[1]):
        if part not in bases and part not in helds:
            raise LearnError(
                t,
                f"{part} was handled (last released here) but never brought into contact with another part",
            )
    fluents: list[Any] = []
    elements: list[dict[str, Any]] = []
    faces_memo: dict[str, tuple] = {}
    # by base and mate id, not by the order demonstrated: one assembly, one goal text
    for f in sorted(ln.mates, key=lambda f: (f.base, f.mate, f.held)):
        st = f.base_state
        if f.mate not in faces_memo:
            faces_memo[f.mate] = mate_faces(f.mate)
        name = f"{f.held}_in_{f.base}"
        common = (
            ("gripper_held_object", f.held),
            None,
            ("mate_faces", _pairs_term(faces_memo[f.mate])),
            ("mate_transform", f.mate),
            ("mate_vector", _vector_term(np.asarray(f.vector))),
        )
        conf = {
            "gripper_held_object": round(ln.ident_conf.get(f.held, 1.0), 3),
            "mate_transform": round(f.confidence["mate_transform"], 3),
            "mate_faces": round(f.confidence["mate_transform"], 3),
            "mate_vector": round(f.confidence["mate_vector"], 3),
        }
        if st is not None and st.kind == "fixture":
            term: tuple[Any, ...] = (
                "assembled",
                name,
                common[0],
                ("fixtured_object", f.base),
                *common[2:],
                ("fixture", st.fixture),
                ("contact_face_pairs", _pairs_term(st.pairs)),
            )
            c = round(getattr(ln, "fixture_conf", {}).get(f.base, 1.0), 3)
            conf.update(
                fixtured_object=round(ln.ident_conf.get(f.base, 1.0), 3),
                fixture=c,
                contact_face_pairs=c,
            )
        elif st is not None and st.kind == "table" and st.area:
            term = (
                "assembled",
                name,
                common[0],
                ("placed_object", f.base, st.area, st.pose_class),
                *common[2:],
            )
            conf.update(placed_object=round(ln.ident_conf.get(f.base, 1.0), 3))
        else:
            raise LearnError(
                f.t,
                f"{f.base}, the base of {f.held}'s mate, rests outside every area and fixture of the cell",
            )
        fluents.append(term)
        elements.append({"fluent": "assembled", "held": f.held, "base": f.base, "confidence": conf})
    for b in sorted(bases):
        st = ln.state[b]
        at_mate = [f.base_state for f in ln.mates if f.base == b][-1]
        if b not in ln.moved_after_mate or st == at_mate:
            continue
        if st.kind == "table" and st.area:
            fluents.append(("placed", b, st.area, st.pose_class, None))
            elements.append({"fluent": "placed", "part": b, "confidence": {"placed": 1.0}})
        elif st.kind == "fixture":
            fluents.append(("fixtured", b, st.fixture, _pairs_term(st.pairs), None, None))
            elements.append({"fluent": "fixtured", "part": b, "confidence": {"fixtured": 1.0}})
        else:
            raise LearnError(
                ln.handled.get(b, t_end), f"{b} ends outside every area and fixture of the cell"
            )
    return fluents, elements


def learn(demo: Demonstration) -> LearnedGoal:
    """The goal a demonstration shows (see the module docstring).

    Raises:
        LearnError: the demonstration does not determine a goal (naming the moment and what
            is missing).
    """
    from iras.learning.goal_term import goal_text

    t0 = time.perf_counter()
    seg = segment(demo)
    ln = _Learner(demo)
    ln.run(seg)
    _choose_frames(ln)
    fluents, elements = _fluents(ln, float(demo.t[-1]))
    mates = [
        {
            "held": f.held,
            "base": f.base,
            "t": round(f.t, 3),
            "mate": f.mate,
            "error_mm": round(f.error_mm, 4),
            "error_deg": round(f.error_deg, 4),
            "approach_off_deg": round(f.vector_deg, 3),
            "world": {k: [round(x, 7) for x in v] for k, v in f.world.items()},
        }
        for f in ln.mates
    ]
    return LearnedGoal(
        fluents=fluents,
        text=goal_text(fluents),
        elements=elements,
        mates=mates,
        segments=[s.to_json() for s in seg.segments],
        learn_ms=(time.perf_counter() - t0) * 1e3,
    )


__all__ = ["LearnedGoal", "MateFact", "learn", "mate_error", "mate_faces", "mean_pose"]
