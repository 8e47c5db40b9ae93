"""Synthetic demonstrations: a human hand performs a scenario's goal in the simulated cell.

Over 600 lines (CONTRIBUTING): the demonstrator's hand, grasps, paths and noise are one
simulation sharing its random stream; splitting it is a follow-up.

:func:`make_demonstration` ``(scenario, seed)`` throws the scenario's parts with the
simulator's throw (:meth:`iras.sim.cell.KinematicCell.throw`: the initial scene), reads the
scenario's goal to know what to demonstrate (which part goes into the fixture with which
contact face pairs, which onto which area, which mate joins which parts), takes the target
poses from :mod:`iras.geometry` (``fixture_pose_for`` FTm, ``placement_transform``,
``mated_pose`` MateTM) and moves a human hand: its own pinch grasps (two opposite faces of a
part, from above, never the faces the part is to touch), minimum-jerk paths through a via point
on a random side, varying speeds, hesitations, sometimes a part put down and picked up again
(and a regrasp whenever the hand's grasp could not reach the target from above), the base part
into the fixture (against the fixed jaw, anywhere along the jaws) or onto its area, each peg
into its hole along the mate's insertion. The tracker and glove readings then get the noise of
:class:`NoiseLevels`; the scene gets the cameras' location noise. Everything is drawn from one
``numpy`` generator seeded by ``seed``.

This is the one module of :mod:`iras.learning` that may import the simulator and the harness
(a contract in ``pyproject.toml``): the learner never sees them.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from iras.errors import InvalidValue
from iras.geometry import (
    canonicalize,
    fixture_pose_for,
    load_cell,
    load_part,
    placement_transform,
    stable_pose_classes,
)
from iras.geometry.mates import mate_alternatives
from iras.geometry.parts.queries import winding_inside
from iras.geometry.stable_poses import pose_class
from iras.geometry.transforms import invert, make_transform, rot_axis
from iras.learning.demo_format import (
    DEFAULT_CHANNELS,
    DEFAULT_PINCH_POINT,
    Demonstration,
    SceneFixture,
    ScenePart,
)
from iras.planning.terms import LIST

RATE_HZ = 120.0
#: Where the demonstrator's hand waits before and after (world, m): beside the table's front.
HOME = np.array([1.05, 0.0, 0.30])


@dataclass(frozen=True)
class NoiseLevels:
    """The noise of a synthetic demonstration (documented in ``docs/learning.md``).

    Attributes:
        tracker_pos_m: white noise of the tracker's position, per axis (σ, m).
        tracker_rot_rad: white noise of its orientation, per axis (σ, rad).
        tremor_pos_m: physiological tremor of the wrist, amplitude per axis (m).
        tremor_rot_rad: its angular amplitude per axis (rad).
        tremor_hz: the tremor's frequency range (Hz).
        drop_rate: probability that a sample line is missing (dropped).
        burst_rate_hz: tracker dropouts per second (``wrist`` null for a burst).
        burst_samples: a dropout's length in samples (uniform, inclusive).
        flex_deg: white noise of each flexion channel (σ, degrees).
        scene_xy_m, scene_theta_rad: the cameras' location error of the scene (σ per axis, m;
            σ of the yaw, rad): the vision module's measured accuracy (docs/sensing.md).
        seat_lateral_m: the demonstrator leaves a peg off the hole's axis by this (σ per
            axis, m; at most half the clearance).
        jaw_gap_m: a part in the fixture stays up to this off the fixed jaw (uniform, m).
        jaw_slide_m: ... and anywhere within ± this along the jaws (uniform, m).
    """

    tracker_pos_m: float = 0.0003
    tracker_rot_rad: float = math.radians(0.15)
    tremor_pos_m: float = 0.0002
    tremor_rot_rad: float = math.radians(0.05)
    tremor_hz: tuple[float, float] = (8.0, 12.0)
    drop_rate: float = 0.02
    burst_rate_hz: float = 0.1
    burst_samples: tuple[int, int] = (3, 15)
    flex_deg: float = 1.0
    scene_xy_m: float = 0.00005
    scene_theta_rad: float = math.radians(0.05)
    seat_lateral_m: float = 0.0001
    jaw_gap_m: float = 0.0002
    jaw_slide_m: float = 0.003

    @classmethod
    def none(cls) -> NoiseLevels:
        """No noise at all (the hand's path still varies with the seed)."""
        return cls(0.0, 0.0, 0.0, 0.0, (8.0, 12.0), 0.0, 0.0, (3, 15), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@dataclass
class Task:
    """One thing the demonstrator does: ``fixture`` (part into fixture with pairs),
    ``place`` (part onto area in class), ``mate`` (part into base with mate id)."""

    kind: str
    part: str
    fixture: str = ""
    pairs: tuple[tuple[str, str], ...] = ()
    area: str = ""
    pose_class: str | None = None
    mate: str = ""
    base: str = ""


def _args(term, functor: str, n: int = 1):
    if not (isinstance(term, tuple) and term[0] == functor and len(term) == n + 1):
        raise InvalidValue("goal fluent", term, f"expected {functor}/{n}")
    return term[1:]


def _pairs(lst) -> tuple[tuple[str, str], ...]:
    if not (isinstance(lst, tuple) and lst[0] == LIST):
        raise InvalidValue("contact face pairs", lst, "expected a list of Part-Fixture pairs")
    return tuple((str(p[1]), str(p[2])) for p in lst[1:])


def tasks_from_goal(terms: list[Any], rng: np.random.Generator) -> list[Task]:
    """What to demonstrate for the goal fluents: each base part's setup (fixture or area)
    first, the mates in a random order, then the final placements (``placed/4``).

    Raises:
        InvalidValue: a fluent that cannot be demonstrated by hand.
    """
    setups: dict[str, Task] = {}
    mates: list[Task] = []
    finals: list[Task] = []
    for t in terms:
        key = (t[0], len(t) - 1) if isinstance(t, tuple) else (t, 0)
        if key == ("assembled", 8) and t[3][0] == "fixtured_object":
            (held,) = _args(t[2], "gripper_held_object")
            (base,) = _args(t[3], "fixtured_object")
            (mate,) = _args(t[5], "mate_transform")
            (fx,) = _args(t[7], "fixture")
            (pairs,) = _args(t[8], "contact_face_pairs")
            setups.setdefault(base, Task("fixture", base, fixture=fx, pairs=_pairs(pairs)))
            mates.append(Task("mate", held, mate=mate, base=base))
        elif key == ("assembled", 6):
            (held,) = _args(t[2], "gripper_held_object")
            base, area, cls = _args(t[3], "placed_object", 3)
            (mate,) = _args(t[5], "mate_transform")
            setups.setdefault(base, Task("place", base, area=area, pose_class=cls))
            mates.append(Task("mate", held, mate=mate, base=base))
        elif key == ("fixtured", 5):
            part, fx, pairs = t[1], t[2], t[3]
            setups.setdefault(part, Task("fixture", part, fixture=fx, pairs=_pairs(pairs)))
        elif key == ("placed", 4):
            part, area, cls = t[1], t[2], t[3]
            finals.append(Task("place", part, area=area, pose_class=cls))
        else:
            raise InvalidValue(
                "goal fluent",
                t,
                "a synthetic demonstration knows assembled/8, assembled/6, fixtured/5 and placed/4",
            )
    order = [int(i) for i in rng.permutation(len(mates))]
    return list(setups.values()) + [mates[i] for i in order] + finals


# -- the hand's path --------------------------------------------------------------------------
def _minjerk(n: int) -> np.ndarray:
    s = np.arange(1, n + 1) / n
    return 10 * s**3 - 15 * s**4 + 6 * s**5


class _Hand:
    """The true wrist path and glove readings, sample by sample at ``RATE_HZ``."""

    def __init__(self, T0: np.ndarray, flex0: np.ndarray):
        self.dt = 1.0 / RATE_HZ
        self.pos: list[np.ndarray] = [T0[:3, 3].copy()]
        self.rot: list[np.ndarray] = [T0[:3, :3].copy()]
        self.flex: list[np.ndarray] = [flex0.copy()]

    @property
    def T(self) -> np.ndarray:
        return make_transform(self.rot[-1], self.pos[-1])

    @property
    def now(self) -> float:
        return (len(self.pos) - 1) * self.dt

    def move(self, T: np.ndarray, duration: float, flex: np.ndarray | None = None) -> None:
        n = max(2, round(duration / self.dt))
        s = _minjerk(n)
        p0, p1 = self.pos[-1], T[:3, 3]
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix([self.rot[-1], T[:3, :3]]))
        Rs = slerp(s).as_matrix()
        f0 = self.flex[-1]
        f1 = f0 if flex is None else flex
        for k in range(n):
            self.pos.append(p0 + (p1 - p0) * s[k])
            self.rot.append(Rs[k])
            self.flex.append(f0 + (f1 - f0) * s[k])

    def hold(self, duration: float, flex: np.ndarray | None = None, change: float = 0.25) -> None:
        """Stay still for ``duration``; the fingers go to ``flex`` over the first ``change`` s."""
        n = max(1, round(duration / self.dt))
        m = max(1, min(n, round(change / self.dt)))
        f0 = self.flex[-1]
        f1 = f0 if flex is None else flex
        s = _minjerk(m)
        for k in range(n):
            self.pos.append(self.pos[-1].copy())
            self.rot.append(self.rot[-1].copy())
            self.flex.append(f0 + (f1 - f0) * s[k] if k < m else f1.copy())


@dataclass
class _Grasp:
    T_wrist_part: np.ndarray
    width: float
    feature: str


@dataclass
class _Human:
    """The demonstrator: hand constants, the flexion levels of this demonstration."""

    pinch: np.ndarray
    open_flex: np.ndarray
    pre_flex: np.ndarray
    closed_base: np.ndarray
    stats: dict[str, int] = field(default_factory=dict)

    def closed(self, width: float) -> np.ndarray:
        return np.clip(self.closed_base - 400.0 * width, 30.0, 85.0)


def _pinch_point(model, T_world_part, a, c, rng) -> np.ndarray | None:
    """A point inside the part between the two faces, 8 mm in from where fingers entering
    along ``a`` first meet material (world frame); None when the line misses the part."""
    T_part_world = invert(T_world_part)
    com = T_world_part[:3, :3] @ model.center_mass + T_world_part[:3, 3]
    b = np.cross(c, a)
    ext = float(np.ptp(model.mesh.vertices @ (T_part_world[:3, :3] @ a)))
    for lateral in (0.0, *rng.uniform(-0.012, 0.012, 4)):
        start = com + b * lateral
        s = np.linspace(-ext, ext, 121)
        pts = start[None, :] + s[:, None] * a[None, :]
        local = pts @ T_part_world[:3, :3].T + T_part_world[:3, 3]
        inside = winding_inside(np.asarray(model.mesh.triangles), local)
        if not inside.any():
            continue
        first = int(np.argmax(inside))
        step = s[1] - s[0]
        k = first + min(round(0.008 / step), int(np.sum(inside[first:])) // 2)
        return pts[min(k, len(s) - 1)]
    return None


def human_grasp(model, T_now, T_target, avoid, human: _Human, rng, strict=True):
    """A pinch grasp of the part at ``T_now`` from above (approach at least 17° below the
    horizontal) whose hand also comes from above at ``T_target``; features touching
    ``avoid`` faces are not used when ``strict``. Returns ``(_Grasp, T_world_wrist)`` or None."""
    cands = []
    R_now = T_now[:3, :3]
    R_tgt = T_target[:3, :3]
    for gf in model.grasp_features.values():
        if gf.kind != "parallel_faces" or (strict and set(gf.faces) & set(avoid)):
            continue
        n = model.faces[gf.faces[0]].normal
        c = R_now @ n
        if abs(c[2]) > 0.8:
            continue
        a0 = np.array([0.0, 0.0, -1.0]) - c * (-c[2])
        a0 /= np.linalg.norm(a0)
        for _ in range(12):
            phi = rng.uniform(-math.radians(55), math.radians(55))
            a = math.cos(phi) * a0 + math.sin(phi) * np.cross(c, a0)
            a_tgt = R_tgt @ (R_now.T @ a)
            if a[2] > -0.3 or a_tgt[2] > -0.3:
                continue
            cands.append((gf, c, a))
    rng.shuffle(cands)
    for gf, c, a in cands:
        p = _pinch_point(model, T_now, a, c, rng)
        if p is None:
            continue
        y = c if rng.random() < 0.5 else -c
        R_w = np.column_stack([a, y, np.cross(a, y)])
        W = make_transform(R_w, p - R_w @ human.pinch)
        f = model.faces[gf.faces[0]]
        g = model.faces[gf.faces[1]]
        width = abs(float(f.normal @ f.point + g.normal @ g.point))
        return _Grasp(invert(W) @ T_now, width, gf.id), W
    return None


def _noisy_rotation(rng, sigma: float, n: int) -> np.ndarray:
    return Rotation.from_rotvec(rng.normal(0.0, sigma, (n, 3))).as_matrix()


class _World:
    """The true poses of the parts and who is mated into whom, as the demonstration goes."""

    def __init__(self, models: dict[str, Any], poses: dict[str, np.ndarray]):
        self.models = models
        self.T = dict(poses)
        self.children: dict[str, list[tuple[str, np.ndarray]]] = {p: [] for p in poses}

    def move_group(self, part: str, T_new: np.ndarray) -> None:
        T_old = self.T[part]
        for child, T_pc in self.children[part]:
            self.T[child] = T_new @ T_pc
        del T_old
        self.T[part] = T_new


def _free_spot(world: _World, part: str, area, cls, rng, others_xy) -> np.ndarray:
    model = world.models[part]
    T0 = cls.T_table_part
    local = model.mesh.vertices @ T0[:3, :3].T + T0[:3, 3]
    r = float(np.max(np.hypot(local[:, 0], local[:, 1]))) + 0.004
    for _ in range(400):
        x = rng.uniform(area.x_min + r, area.x_max - r)
        y = rng.uniform(area.y_min + r, area.y_max - r)
        if all(math.hypot(x - ox, y - oy) > r + orr for ox, oy, orr in others_xy):
            return np.array([x, y])
    raise InvalidValue(f"area {area.name}", part, "no free spot for the part")


def _footprints(world: _World, exclude: set[str]) -> list[tuple[float, float, float]]:
    out = []
    for p, T in world.T.items():
        if p in exclude:
            continue
        m = world.models[p]
        v = m.mesh.vertices @ T[:3, :3].T + T[:3, 3]
        c = v.mean(axis=0)
        out.append(
            (float(c[0]), float(c[1]), float(np.max(np.hypot(v[:, 0] - c[0], v[:, 1] - c[1]))))
        )
    return out


class _Demonstrator:
    def __init__(self, world: _World, human: _Human, rng, hand: _Hand, noise: NoiseLevels):
        self.w, self.h, self.rng, self.hand, self.noise = world, human, rng, hand, noise
        self.cell = load_cell()
        self.truth: list[dict[str, Any]] = []

    def speed(self, lo=0.18, hi=0.45) -> float:
        return float(self.rng.uniform(lo, hi))

    def dur(self, a: np.ndarray, b: np.ndarray, lo=0.18, hi=0.45, floor=0.35) -> float:
        return max(floor, float(np.linalg.norm(a[:3, 3] - b[:3, 3])) / self.speed(lo, hi))

    def maybe_hesitate(self, p=0.3) -> None:
        if self.rng.random() < p:
            self.h.stats["hesitations"] = self.h.stats.get("hesitations", 0) + 1
            self.hand.hold(float(self.rng.uniform(0.2, 0.9)))

    def via(self, T_goal: np.ndarray, up: float) -> np.ndarray:
        az = self.rng.uniform(-math.pi, math.pi)
        off = np.array([math.cos(az), math.sin(az), 0.0]) * self.rng.uniform(0.03, 0.08)
        T = T_goal.copy()
        T[:3, 3] += off + np.array([0, 0, up])
        return T

    def reach_and_grasp(self, W: np.ndarray, grasp: _Grasp) -> None:
        a = W[:3, 0]
        pre = W.copy()
        pre[:3, 3] -= a * self.rng.uniform(0.04, 0.07)
        pre[2, 3] += 0.02
        v = self.via(pre, self.rng.uniform(0.03, 0.08))
        hd = self.hand
        hd.move(
            v, self.dur(hd.T, v), self.h.open_flex + self.rng.uniform(0, 3, self.h.open_flex.shape)
        )
        self.maybe_hesitate(0.15)
        hd.move(pre, self.dur(v, pre, 0.1, 0.25), self.h.pre_flex)
        hd.move(W, self.dur(pre, W, 0.05, 0.12, 0.4))
        hd.hold(float(self.rng.uniform(0.3, 0.35)), self.h.closed(grasp.width), change=0.25)
        hd.hold(float(self.rng.uniform(0.35, 0.6)))

    def carry_and_release(
        self, grasp: _Grasp, T_target: np.ndarray, final_dir: np.ndarray, final_len: float
    ) -> None:
        hd = self.hand
        W_final = T_target @ invert(grasp.T_wrist_part)
        lift = hd.T.copy()
        lift[2, 3] += self.rng.uniform(0.06, 0.12)
        hd.move(lift, self.dur(hd.T, lift, 0.12, 0.3))
        self.maybe_hesitate(0.2)
        pre = W_final.copy()
        pre[:3, 3] -= final_dir * final_len
        v = self.via(pre, self.rng.uniform(0.03, 0.08))
        hd.move(v, self.dur(lift, v))
        self.maybe_hesitate(0.25)
        hd.move(pre, self.dur(v, pre, 0.08, 0.2))
        hd.hold(float(self.rng.uniform(0.05, 0.3)))
        hd.move(W_final, self.dur(pre, W_final, 0.02, 0.05, 0.6))
        hd.hold(float(self.rng.uniform(0.4, 0.7)))
        hd.hold(float(self.rng.uniform(0.35, 0.5)), self.h.open_flex, change=0.25)
        back = W_final.copy()
        back[:3, 3] -= W_final[:3, 0] * 0.03
        back[2, 3] += self.rng.uniform(0.06, 0.1)
        hd.move(back, self.dur(W_final, back, 0.1, 0.25))

    def put_down(self, part: str, T_goal_target: np.ndarray, avoid, regrasp: bool) -> None:
        """Pick ``part`` with any grasp and put it down on the table in a pose from which a
        grasp (not touching ``avoid`` when ``regrasp``) reaches ``T_goal_target`` from above."""
        model = self.w.models[part]
        region = self.cell.area("throw_region")
        for _ in range(60):
            cls = stable_pose_classes(model)[
                int(self.rng.integers(len(stable_pose_classes(model))))
            ]
            yaw = float(self.rng.uniform(-math.pi, math.pi))
            xy = _free_spot(self.w, part, region, cls, self.rng, _footprints(self.w, {part}))
            T_put = placement_transform(cls, yaw, xy)
            first = human_grasp(model, self.w.T[part], T_put, (), self.h, self.rng, strict=False)
            if first is None:
                continue
            then = human_grasp(model, T_put, T_goal_target, avoid, self.h, self.rng)
            if then is None:
                continue
            g, W = first
            self.reach_and_grasp(W, g)
            self.carry_and_release(g, T_put, np.array([0, 0, -1.0]), self.rng.uniform(0.02, 0.04))
            self.w.move_group(part, T_put)
            self.h.stats["regrasps" if regrasp else "put_downs"] = (
                self.h.stats.get("regrasps" if regrasp else "put_downs", 0) + 1
            )
            return
        raise InvalidValue("synthetic demonstration", part, "found no pose to put the part down in")

    def transfer(self, part: str, T_target: np.ndarray, avoid, final_dir, final_len) -> None:
        model = self.w.models[part]
        if self.rng.random() < 0.12:
            self.put_down(part, T_target, avoid, regrasp=False)
        got = human_grasp(model, self.w.T[part], T_target, avoid, self.h, self.rng)
        if got is None:
            self.put_down(part, T_target, avoid, regrasp=True)
            got = human_grasp(model, self.w.T[part], T_target, avoid, self.h, self.rng)
            if got is None:
                raise InvalidValue("synthetic demonstration", part, "no grasp after a regrasp")
        g, W = got
        self.reach_and_grasp(W, g)
        self.carry_and_release(g, T_target, final_dir, final_len)
        self.w.move_group(part, T_target)

    # -- the tasks ----------------------------------------------------------------------------
    def do(self, task: Task, inst_models: dict[str, str]) -> None:
        model = self.w.models[task.part]
        if task.kind == "fixture":
            fp = fixture_pose_for(model.name, task.fixture, task.pairs)
            fx = self.cell.fixture(task.fixture)
            n = [fx.T_world_fixture[:3, :3] @ fx.model.face(f).normal for _, f in task.pairs]
            free = np.cross(n[0], n[1])
            free /= np.linalg.norm(free)
            T = np.array(fp.T_world_fixtured, dtype=float)
            T[:3, 3] += free * self.rng.uniform(-self.noise.jaw_slide_m, self.noise.jaw_slide_m)
            T[:3, 3] += n[1] * self.rng.uniform(0.0, self.noise.jaw_gap_m)
            avoid = {p for p, _ in task.pairs}
            self.transfer(task.part, T, avoid, np.array([0, 0, -1.0]), self.rng.uniform(0.02, 0.04))
        elif task.kind == "place":
            area = self.cell.area(task.area)
            classes = stable_pose_classes(model)
            cls = (
                pose_class(model, task.pose_class)
                if isinstance(task.pose_class, str)
                else classes[0]
            )
            xy = _free_spot(
                self.w,
                task.part,
                area,
                cls,
                self.rng,
                _footprints(self.w, {task.part} | {c for c, _ in self.w.children[task.part]}),
            )
            T = placement_transform(cls, float(self.rng.uniform(-math.pi, math.pi)), xy)
            avoid = set(cls.faces)
            self.transfer(task.part, T, avoid, np.array([0, 0, -1.0]), self.rng.uniform(0.02, 0.04))
        elif task.kind == "mate":
            alts = mate_alternatives(task.mate)
            m = alts[int(self.rng.integers(len(alts)))]
            T_bp = np.array(m.T_other_part, dtype=float)
            # a round peg may go in at any turn about its axis
            if m.kind == "round":
                R = rot_axis(m.peg.axis, float(self.rng.uniform(-math.pi, math.pi)))
                bp = m.peg.point
                T_turn = make_transform(R, bp - R @ bp)
                T_bp = T_bp @ T_turn
            lim = 0.5 * m.clearance
            off = np.clip(self.rng.normal(0.0, self.noise.seat_lateral_m, 3), -lim, lim)
            off -= m.insertion * float(off @ m.insertion)
            T_bp[:3, 3] += off
            T_base = self.w.T[task.base]
            T = T_base @ T_bp
            ins_world = T_base[:3, :3] @ m.insertion
            avoid = {m.peg.face, *m.peg.faces}
            self.transfer(task.part, T, avoid, ins_world, self.rng.uniform(0.03, 0.045))
            self.w.children[task.base].append((task.part, invert(T_base) @ T))
            self.truth.append(
                {
                    "held": task.part,
                    "base": task.base,
                    "mate": task.mate,
                    "peg_point": (T[:3, :3] @ m.peg.point + T[:3, 3]).tolist(),
                    "peg_axis": (T[:3, :3] @ m.peg.axis).tolist(),
                    "hole_point": (T_base[:3, :3] @ m.hole.point + T_base[:3, 3]).tolist(),
                    "hole_axis": (T_base[:3, :3] @ m.hole.axis).tolist(),
                }
            )
        else:  # pragma: no cover - tasks_from_goal makes only these
            raise InvalidValue("task", task.kind, "unknown")


_CELLS: dict[tuple, Any] = {}


def thrown_scene(parts: dict[str, str], seed: int) -> dict[str, tuple[str, float, float, float]]:
    """The simulator's throw of the part instances (instance -> class, x, y, theta)."""
    from iras.sim.cell import KinematicCell

    key = tuple(sorted(parts.items()))
    cell = _CELLS.get(key)
    if cell is None:
        cell = _CELLS[key] = KinematicCell(parts=dict(parts), seed=seed)
    return cell.throw(seed)


def make_demonstration(
    scenario, seed: int, noise: NoiseLevels | None = None
) -> tuple[Demonstration, dict[str, Any]]:
    """A synthetic demonstration of ``scenario`` (a name, file or
    :class:`~iras.harness.scenario.Scenario`) with ``seed``; returns ``(demo, info)`` where
    ``info`` counts what the hand did (regrasps, put-downs, hesitations, samples dropped) and
    holds the truth of each mate as demonstrated (``truth``: world points and axes of the peg
    and the hole at the release; never written into the file).

    Raises:
        InvalidValue: a bad seed, or a goal fluent a hand cannot demonstrate.
        BadGoal: the scenario's goal is not a goal.
    """
    from iras.harness.scenario import load_scenario
    from iras.learning.goal_term import goal_terms

    if not isinstance(seed, int) or seed < 0:
        raise InvalidValue("seed", seed, "must be an integer >= 0")
    noise = noise or NoiseLevels()
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    rng = np.random.default_rng([seed, 0x1D3A])
    parts = dict(sc.parts)
    models = {p: load_part(m) for p, m in parts.items()}
    thrown = thrown_scene(parts, seed)
    poses = {
        p: placement_transform(pose_class(models[p], c), th, (x, y))
        for p, (c, x, y, th) in thrown.items()
    }
    tasks = tasks_from_goal(goal_terms(sc.goal), rng)
    human = _Human(
        pinch=np.asarray(DEFAULT_PINCH_POINT) + rng.uniform(-0.005, 0.005, 3),
        open_flex=rng.uniform(5.0, 15.0, len(DEFAULT_CHANNELS)),
        pre_flex=np.zeros(len(DEFAULT_CHANNELS)),
        closed_base=80.0 + rng.uniform(-5.0, 5.0, len(DEFAULT_CHANNELS)),
    )
    human.pre_flex = human.open_flex + rng.uniform(8.0, 14.0, len(DEFAULT_CHANNELS))
    home = make_transform(
        rot_axis(np.array([0.0, 1.0, 0.0]), math.pi / 3), HOME + rng.uniform(-0.05, 0.05, 3)
    )
    hand = _Hand(home, human.open_flex)
    hand.hold(float(rng.uniform(0.5, 1.0)))
    world = _World(models, poses)
    dem = _Demonstrator(world, human, rng, hand, noise)
    for task in tasks:
        dem.do(task, parts)
    hand.move(home, dem.dur(hand.T, home))
    hand.hold(float(rng.uniform(0.4, 0.8)))
    demo, dropped = _readings(hand, noise, rng)
    scene = []
    for p, T in poses.items():
        cls, yaw, _ = canonicalize(models[p], T)
        com = T[:3, :3] @ models[p].center_mass + T[:3, 3]
        scene.append(
            ScenePart(
                p,
                parts[p],
                cls.name,
                float(com[0] + rng.normal(0, noise.scene_xy_m)),
                float(com[1] + rng.normal(0, noise.scene_xy_m)),
                float(yaw + rng.normal(0, noise.scene_theta_rad)),
            )
        )
    cell = load_cell()
    info = {
        "kind": "synthetic",
        "scenario": sc.name,
        "seed": seed,
        "noise": asdict(noise),
        "tasks": len(tasks),
        **{k: human.stats.get(k, 0) for k in ("regrasps", "put_downs", "hesitations")},
        **dropped,
        "duration_s": round(float(demo[0][-1]), 3),
    }
    t, wrist, flex = demo
    return (
        Demonstration(
            path=None,
            rate_hz=RATE_HZ,
            channels=DEFAULT_CHANNELS,
            pinch_point_wrist=DEFAULT_PINCH_POINT,
            side="right",
            parts=tuple(scene),
            fixtures=tuple(SceneFixture(n, f.model.max_opening) for n, f in cell.fixtures.items()),
            t=t,
            wrist=wrist,
            flex=flex,
            source=info,
        ),
        {**info, "truth": dem.truth},
    )


def _readings(hand: _Hand, noise: NoiseLevels, rng):
    """The tracker's and glove's readings of the true path: tremor, white noise, drops."""
    n = len(hand.pos)
    t = np.arange(n) * hand.dt
    pos = np.asarray(hand.pos)
    rot = np.asarray(hand.rot)
    f = rng.uniform(*noise.tremor_hz, 6)
    ph = rng.uniform(0, 2 * math.pi, 6)
    env = 0.7 + 0.3 * np.sin(2 * math.pi * 0.3 * t + rng.uniform(0, 6.3))
    trem = np.sin(2 * math.pi * f[None, :] * t[:, None] + ph[None, :]) * env[:, None]
    pos = pos + trem[:, :3] * noise.tremor_pos_m + rng.normal(0.0, noise.tracker_pos_m, (n, 3))
    drot = Rotation.from_rotvec(trem[:, 3:] * noise.tremor_rot_rad).as_matrix()
    rot = np.einsum("nij,njk->nik", rot, drot)
    rot = np.einsum("nij,njk->nik", rot, _noisy_rotation(rng, noise.tracker_rot_rad, n))
    q = Rotation.from_matrix(rot).as_quat()  # x y z w
    wrist = np.column_stack([pos, q[:, 3], q[:, :3]])
    flex = np.asarray(hand.flex) + rng.normal(0.0, noise.flex_deg, (n, len(hand.flex[0])))
    keep = rng.random(n) >= noise.drop_rate
    keep[0] = keep[-1] = True
    bursts = int(rng.poisson(noise.burst_rate_hz * t[-1]))
    lost = 0
    for _ in range(bursts):
        s = int(rng.integers(1, n - 1))
        k = int(rng.integers(noise.burst_samples[0], noise.burst_samples[1] + 1))
        wrist[s : s + k] = np.nan
        lost += min(k, n - s)
    return (t[keep], wrist[keep], flex[keep]), {
        "samples": int(keep.sum()),
        "dropped": int((~keep).sum()),
        "tracker_lost": lost,
    }


__all__ = [
    "RATE_HZ",
    "NoiseLevels",
    "Task",
    "make_demonstration",
    "tasks_from_goal",
    "thrown_scene",
]
