"""The grasp-placement graph G* of a part and the shortest regrasp sequence (paper Sec. VIII).

Vertices. A vertex is a placement-orientation pair ``(pose class, k)``: the part rests in
its stable pose class turned by ``yaw = k · yaw_step`` (rad) about world Z, ``k = 0 …
n_yaw - 1``, with ``yaw_step`` :data:`~iras.geometry.tolerances.PLACEMENT_YAW_STEP` (30°,
12 orientations per class) unless given. Its pose is
``T_world_part = Trans(x, y, 0) · Rz(yaw) · T_table_part`` (:func:`placement_transform`),
for any free ``(x, y)`` of the regrasp area: on a plane table, which grasps are free does not
depend on ``(x, y)``, so x and y are left to the execution planner. Vertex ids are
``v = class_index · n_yaw + k`` (classes most probable first).

Feasibility. Grasp ``g`` is feasible at vertex ``v`` when its gripper (grown and swept along
the approach, :mod:`iras.geometry.grasps`) stays above the table with the part in that
placement (vectorized over all grasps and classes with numpy; the same test as
:func:`iras.geometry.grasps.pickup_grasps`) and, when a feasibility filter is given, the
filter accepts it. Grasps are already free of the part itself.

Edges. ``u — v`` is an edge when some grasp is feasible at both: pick the part up from ``u``
with ``g``, put it down in ``v`` (and the reverse). The edge is labelled with every such
grasp (networkx attribute ``grasps``, a tuple of grasp ids). Vertices of one class at
different yaws are joined too (a regrasp that only turns the part, useful when reach
depends on the yaw).

Feasibility filter (supplied by the kinematics layer: arm reach at the regrasp area). Any
callable ``filter(part, grasps, T_world_part) -> mask`` with

- ``part``: the :class:`~iras.geometry.parts.PartModel`;
- ``grasps``: the part's grasps, a list of :class:`~iras.geometry.grasps.Grasp` in id
  order (``g.id``, ``g.T_part_tcp`` (4, 4) part frame, ``g.width``, ``g.pregrasp_opening``);
- ``T_world_part``: ``(V, 4, 4)``, the part's pose at every vertex, centre of mass above
  ``regrasp_xy`` (the regrasp area's centre unless given);
- ``mask``: boolean ``(V, G)``: True where the robot can both put the part down in that
  placement and pick it up from it with that grasp.

The filter's identity string (its ``id`` attribute, or the ``filter_id`` argument) is part of
the cache key: change it whenever what the filter accepts changes.

Cache. :func:`load_gstar` builds G* once and stores it as numeric and string arrays (npz, no
pickles) in the one cache (:mod:`iras.cache`: ``<cache root>/gstar/<key>.npz``, the root
``$IRAS_CACHE_DIR``, ``$XDG_CACHE_HOME/iras`` or ``~/.cache/iras``); a corrupt entry is
reported in one line and rebuilt. The key is a SHA-256 over the part's content (its file and
mesh file), the gripper dimensions, the grasp and yaw quantization, the
regrasp point, the filter id, the versions of trimesh and numpy and the source of the
geometry modules that decide grasps and poses (this one included), so a change to any of them
builds a new graph. A second process loads it in a few milliseconds (no networkx import:
the networkx graph is made on first use of :attr:`GStar.graph`).

P0 and Pf (run time). The paper's G adds two vertices to G*: P0, the located pose, and Pf,
the pose a later action needs. :meth:`GStar.regrasp_path` attaches them: P0 is a placement
``(class, yaw)`` (or a sensed ``T_world_part``) whose feasible grasps are the class's table
free grasps, or those the caller passes (e.g. the ones reachable where the part lies); Pf is
the set of grasps that permit the next action (fixture ``OkGrasps`` or the grasps of a mate,
:mod:`iras.geometry.grasp_sets`), a predicate on grasp ids, or a placement (its feasible
grasps). Queries use all-pairs shortest paths over G* precomputed at build time
(``scipy.sparse.csgraph``), so a query costs a few numpy operations.

A regrasp is a pickup with grasp ``g`` from placement ``P`` and a putdown in placement
``P'`` in the regrasp area. The answer is the shortest sequence of such steps after which the
part can be picked up with a grasp of Pf.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Collection, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np

from iras import cache
from iras.errors import InvalidValue
from iras.geometry.errors import NoRegraspPath, UnknownName
from iras.geometry.tolerances import PLACEMENT_YAW_STEP, POSE_CLASS_ANGLE_TOL
from iras.geometry.transforms import check_finite
from iras.types import Mat4

#: Bump when the cached data layout or the meaning of a field changes.
GSTAR_FORMAT = 2

#: Geometry modules whose source decides the grasps, pose classes and feasibility; their text
#: is part of the cache key.
_KEY_SOURCES = (
    "gstar.py",
    "grasps.py",
    "stable_poses.py",
    "collision.py",
    "gripper.py",
    "parts.py",
    "meshgen.py",
    "symmetry.py",
    "tolerances.py",
    "transforms.py",
)

#: Among paths with the fewest regrasps, prefer arcs with more alternative grasps: an arc
#: with n grasps costs 1 + TIE_BREAK / n (paths have far fewer than 1 / TIE_BREAK arcs).
TIE_BREAK = 1e-4

_FAR = np.int32(1 << 20)


class PlacementFilter(Protocol):
    """The feasibility filter a caller (the kinematics layer) may supply; see the module
    docstring. ``id`` names what the filter accepts (part of the cache key)."""

    id: str

    def __call__(
        self, part: Any, grasps: Sequence[Any], T_world_part: np.ndarray
    ) -> np.ndarray: ...


@dataclass(frozen=True)
class Placement:
    """A placement-orientation pair: the part resting in pose class ``cls``, turned by
    ``yaw`` (rad, in [0, 2π)) about world Z.

    Attributes:
        cls: pose class name (``"block_bottom"``).
        yaw: rotation about world Z of the class's canonical pose (rad).
        k: yaw index of a G* vertex (``yaw = k · yaw_step``), or None for a placement that
            is not a vertex (a located P0).
    """

    cls: str
    yaw: float
    k: int | None = None

    @property
    def label(self) -> str:
        """A symbol for the placement: ``block_bottom_r030`` (yaw in whole degrees) for a
        vertex, ``block_bottom_t12.5`` (one decimal) otherwise."""
        deg = math.degrees(self.yaw)
        if self.k is not None:
            return f"{self.cls}_r{round(deg):03d}"
        return f"{self.cls}_t{deg:.1f}"


class RegraspStep(NamedTuple):
    """One regrasp: pick the part up with ``grasp`` (from the previous placement, P0 for the
    first step) and put it down in ``placement`` in the regrasp area (any free x, y).

    Attributes:
        grasp: the grasp id chosen for this pick-and-place.
        placement: where the part is put down.
        alternatives: every grasp feasible for this pick-and-place (the edge label), ``grasp``
            first; the execution planner may pick another after its own checks.
    """

    grasp: str
    placement: Placement
    alternatives: tuple[str, ...]


@dataclass(frozen=True)
class RegraspPath:
    """The shortest regrasp sequence from P0 to a grasp that permits the next action.

    Attributes:
        part: part name.
        start: P0 as a placement.
        steps: the regrasps, in order (empty when the part can be picked up at once).
        final_grasp: the grasp for the last pickup (from the last step's placement, or from
            P0 when there are no steps); it is in the goal set.
        final_alternatives: every goal grasp feasible for that pickup, ``final_grasp`` first.
        vertices: the G* vertex ids of the steps' placements.
        goal: the goal placement when Pf was given as placements (else None).
        T_world_part0: when P0 was given as a pose, the canonical frame of the part there
            (:meth:`GStar.placement_of`): the first grasp applies to this frame, which differs
            from the given pose by a part symmetry when the part rests on a face equivalent
            to its class's representative face. None otherwise.
    """

    part: str
    start: Placement
    steps: tuple[RegraspStep, ...]
    final_grasp: str
    final_alternatives: tuple[str, ...]
    vertices: tuple[int, ...] = ()
    goal: Placement | None = None
    T_world_part0: Mat4 | None = field(default=None, compare=False, repr=False)

    @property
    def n_regrasps(self) -> int:
        """Number of regrasps (putdown-pickup pairs) before the final pickup."""
        return len(self.steps)

    def pairs(self) -> list[tuple[str, Placement]]:
        """The steps as ``(grasp_id, placement)`` pairs."""
        return [(s.grasp, s.placement) for s in self.steps]

    def pickups(self) -> list[tuple[str, Placement]]:
        """Every pickup in order as ``(grasp_id, placement picked from)``, the final one
        included: ``[(g1, P0), (g2, P1), …, (final_grasp, Pn)]``."""
        places = [self.start, *(s.placement for s in self.steps)]
        grasps_ = [*(s.grasp for s in self.steps), self.final_grasp]
        return list(zip(grasps_, places, strict=True))


@dataclass(eq=False)
class GStar:
    """The grasp-placement graph of one part (see the module docstring), as arrays.

    Attributes:
        part: part name.
        key: the cache key it was built under.
        filter_id: the feasibility filter's identity (``"none"`` without a filter).
        yaw_step: yaw quantization (rad); ``n_yaw = round(2π / yaw_step)``.
        n_yaw: orientations per class.
        classes: pose class names, most probable first.
        class_probability: ``(C,)`` probability of each class.
        class_normal: ``(C, 3)`` contact normal of each class (part frame).
        class_T_table_part: ``(C, 4, 4)`` canonical pose of each class on the table.
        symmetries: ``(S, 3, 3)`` proper symmetries of the part about its centre of mass.
        center_mass: ``(3,)`` centre of mass (part frame, m).
        grasp_ids: grasp ids in index order.
        grasp_T_part_tcp: ``(G, 4, 4)`` each grasp's TCP pose in the part frame.
        class_free: ``(C, G)`` grasp free of the table in the class (any yaw).
        feasible: ``(V, G)`` grasp feasible at vertex ``v`` (table and filter).
        dist: ``(V, V)`` number of edges on a shortest path, -1 when unreachable.
        wdist: ``(V, V)`` tie-broken path weight (:data:`TIE_BREAK`), inf when unreachable.
        pred: ``(V, V)`` predecessor of ``j`` on a shortest path from ``i`` (-9999: none).
        regrasp_xy: ``(2,)`` where vertex poses were evaluated for the filter (m).
    """

    part: str
    key: str
    filter_id: str
    yaw_step: float
    n_yaw: int
    classes: tuple[str, ...]
    class_probability: np.ndarray
    class_normal: np.ndarray
    class_T_table_part: np.ndarray  # noqa: N815 (frames in names)
    symmetries: np.ndarray
    center_mass: np.ndarray
    grasp_ids: tuple[str, ...]
    grasp_T_part_tcp: np.ndarray  # noqa: N815 (frames in names)
    class_free: np.ndarray
    feasible: np.ndarray
    dist: np.ndarray
    wdist: np.ndarray
    pred: np.ndarray
    regrasp_xy: np.ndarray
    _graph: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self._class_index = {c: i for i, c in enumerate(self.classes)}
        self._grasp_index = {g: i for i, g in enumerate(self.grasp_ids)}
        self._gid = np.array(self.grasp_ids, dtype=object)
        self.placements: tuple[Placement, ...] = tuple(
            Placement(c, k * self.yaw_step, k) for c in self.classes for k in range(self.n_yaw)
        )
        self._dist_or_far = np.where(self.dist < 0, _FAR, self.dist).astype(np.int32)

    # -- vertices ---------------------------------------------------------------------
    @property
    def n_vertices(self) -> int:
        return len(self.classes) * self.n_yaw

    def vertex(self, cls: str, k: int) -> int:
        """The vertex id of class ``cls`` at yaw index ``k`` (taken modulo ``n_yaw``).

        Raises:
            UnknownName: no such class. InvalidValue: ``k`` is not an integer.
        """
        if isinstance(k, bool) or not isinstance(k, int | np.integer):
            raise InvalidValue(f"yaw index of a G* vertex of {self.part}", k, "must be an integer")
        return self.class_index(cls) * self.n_yaw + int(k) % self.n_yaw

    def class_index(self, cls: str) -> int:
        """Index of pose class ``cls``; raises :class:`UnknownName`."""
        try:
            return self._class_index[cls]
        except (KeyError, TypeError):
            raise UnknownName(f"pose class of {self.part}", cls, list(self.classes)) from None

    def nearest_vertex(self, cls: str, yaw: float) -> int:
        """The vertex of class ``cls`` whose yaw is nearest ``yaw`` (rad).

        Raises:
            UnknownName: no such class. InvalidValue: ``yaw`` is not a finite number.
        """
        yaw = check_finite(yaw, f"yaw of a placement of {self.part} in {cls}")
        return self.vertex(cls, round(yaw / self.yaw_step))

    def placement(self, v: int) -> Placement:
        """The placement of vertex ``v``; raises :class:`UnknownName` for no such vertex."""
        return self.placements[self._vertex_of(v)]

    def T_world_part(self, placement: Placement | int, xy: Sequence[float] = (0.0, 0.0)) -> Mat4:
        """The part's pose in ``placement`` (or vertex id) with its centre of mass above the
        table point ``xy`` (m)."""
        p = self.placements[placement] if isinstance(placement, int | np.integer) else placement
        T0 = self.class_T_table_part[self.class_index(p.cls)]
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        Rz = np.array(
            [[c, -s, 0.0, xy[0]], [s, c, 0.0, xy[1]], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
        )
        return Rz @ T0

    def vertex_poses(self, xy: Sequence[float] | None = None) -> np.ndarray:
        """``(V, 4, 4)`` the pose of every vertex above ``xy`` (the regrasp point if None)."""
        xy = self.regrasp_xy if xy is None else xy
        return np.stack([self.T_world_part(v, xy) for v in range(self.n_vertices)])

    def placement_of(self, T_world_part: Mat4) -> tuple[Placement, Mat4]:
        """The placement (class, yaw; not a vertex) of a resting pose, and the canonical
        frame of the part for it (``T_world_part · Ŝ⁻¹`` for the symmetry Ŝ that makes it
        rest on the class's representative face). Grasps apply to the canonical frame.

        Raises:
            UnknownName: the pose rests on no stable face.
            InvalidValue: not a 4×4 rigid transform.
        """
        from iras.geometry.transforms import check_transform

        T = check_transform(T_world_part, f"located pose of {self.part}")
        d = T[:3, :3].T @ np.array([0.0, 0.0, -1.0])
        cos = np.einsum("sij,j,ci->sc", self.symmetries, d, self.class_normal)  # (S, C)
        s, c = np.unravel_index(int(np.argmax(cos)), cos.shape)
        if cos[s, c] < math.cos(POSE_CLASS_ANGLE_TOL):
            raise UnknownName(
                f"stable pose of {self.part} for the orientation",
                np.round(T[:3, :3], 4).tolist(),
                list(self.classes),
            )
        S = self.symmetries[s]
        cm = self.center_mass
        S_hat = np.eye(4)
        S_hat[:3, :3] = S
        S_hat[:3, 3] = cm - S @ cm
        Tc = T @ np.linalg.inv(S_hat)
        M = Tc[:3, :3] @ self.class_T_table_part[c][:3, :3].T
        yaw = math.atan2(M[1, 0], M[0, 0]) % (2 * math.pi)
        return Placement(self.classes[c], yaw), Tc

    # -- grasps -----------------------------------------------------------------------
    def grasp_index(self, grasp_id: str) -> int:
        """Index of ``grasp_id``; raises :class:`UnknownName`."""
        try:
            return self._grasp_index[grasp_id]
        except (KeyError, TypeError):
            raise UnknownName(f"grasp of {self.part}", grasp_id, list(self.grasp_ids)) from None

    def grasp_mask(self, grasps: Collection[str] | Callable[[str], bool]) -> np.ndarray:
        """``(G,)`` mask of a set of grasp ids, or of the ids a predicate accepts.

        Raises:
            UnknownName: an id that is not a grasp of the part.
        """
        m = np.zeros(len(self.grasp_ids), dtype=bool)
        if not callable(grasps) and not isinstance(grasps, Iterable):
            raise InvalidValue(
                f"grasps of {self.part}", grasps, "must be grasp ids or a predicate on them"
            )
        if callable(grasps):
            m[:] = [bool(grasps(g)) for g in self.grasp_ids]
            return m
        if isinstance(grasps, str):
            grasps = (grasps,)
        idx = [self.grasp_index(g) for g in grasps]
        m[idx] = True
        return m

    def ids(self, mask: np.ndarray) -> tuple[str, ...]:
        """The grasp ids of a ``(G,)`` mask, in id order."""
        return tuple(self._gid[mask])

    def feasible_grasps(self, v: int) -> tuple[str, ...]:
        """The grasps feasible at vertex ``v``."""
        return self.ids(self.feasible[v])

    def edge_grasps(self, u: int, v: int) -> tuple[str, ...]:
        """The label of edge ``u — v``: grasps feasible at both (empty: no edge)."""
        return self.ids(self.feasible[u] & self.feasible[v])

    # -- graph ------------------------------------------------------------------------
    @property
    def graph(self):
        """G* as a :class:`networkx.Graph` (made on first use): nodes are vertex ids with
        attributes ``placement``, ``cls``, ``yaw``, ``label``; edges carry ``grasps`` (a
        tuple of grasp ids, never empty)."""
        if self._graph is None:
            import networkx as nx

            G = nx.Graph(part=self.part, key=self.key, filter_id=self.filter_id)
            for v, p in enumerate(self.placements):
                G.add_node(v, placement=p, cls=p.cls, yaw=p.yaw, label=p.label)
            F = self.feasible.astype(np.uint8)
            shared = (F @ F.T) > 0
            np.fill_diagonal(shared, False)
            for u, v in zip(*np.nonzero(np.triu(shared)), strict=True):
                G.add_edge(int(u), int(v), grasps=self.edge_grasps(u, v))
            self._graph = G
        return self._graph

    def with_endpoints(self, start_grasps: Collection[str], goal_grasps: Collection[str]):
        """The paper's G: a copy of :attr:`graph` with vertices ``"P0"`` and ``"Pf"``, P0
        joined to every vertex sharing one of ``start_grasps``, Pf to every vertex sharing
        one of ``goal_grasps`` (and P0 to Pf when the two sets meet)."""
        G = self.graph.copy()
        s, g = self.grasp_mask(start_grasps), self.grasp_mask(goal_grasps)
        G.add_node("P0")
        G.add_node("Pf")
        for v in range(self.n_vertices):
            if (self.feasible[v] & s).any():
                G.add_edge("P0", v, grasps=self.ids(self.feasible[v] & s))
            if (self.feasible[v] & g).any():
                G.add_edge(v, "Pf", grasps=self.ids(self.feasible[v] & g))
        if (s & g).any():
            G.add_edge("P0", "Pf", grasps=self.ids(s & g))
        return G

    # -- queries ----------------------------------------------------------------------
    def path_between(self, u: int, v: int) -> list[int]:
        """A shortest vertex path ``[u, …, v]`` in G*.

        Raises:
            NoRegraspPath: ``v`` cannot be reached from ``u``.
        """
        if self.dist[u, v] < 0:
            raise NoRegraspPath(
                self.part,
                f"no chain of common grasps joins "
                f"{self.placements[u].label} to "
                f"{self.placements[v].label}",
            )
        return _walk(self.pred, u, v)

    def _vertex_of(self, x: Placement | int) -> int:
        if isinstance(x, Placement):
            return self.vertex(x.cls, x.k) if x.k is not None else self.nearest_vertex(x.cls, x.yaw)
        v = int(x)
        if not 0 <= v < self.n_vertices:
            raise UnknownName(f"G* vertex of {self.part}", x, [f"0..{self.n_vertices - 1}"])
        return v

    def start_mask(
        self,
        start: Placement | tuple | int | np.ndarray,
        start_grasps: Collection[str] | None = None,
    ) -> tuple[Placement, np.ndarray]:
        """P0 as a placement and the ``(G,)`` mask of the grasps usable to pick it up.

        Args:
            start: a :class:`Placement`, a ``(class, yaw)`` pair, a located part (anything
                with ``pose_class`` and ``theta``, e.g. :class:`iras.interfaces.sensor.PartDetection`),
                a vertex id or a resting ``T_world_part`` (4, 4).
            start_grasps: the grasps usable at P0 (e.g. those reachable where it lies);
                intersected with the class's table-free grasps. All of those if None. For a
                pose, they must be computed for the canonical frame
                (``placement_of(T)[1]``; equal to ``T`` when ``T`` came from
                ``placement_transform`` of a detection).
        """
        p, m, _ = self._start(start, start_grasps)
        return p, m

    def _start(self, start, start_grasps) -> tuple[Placement, np.ndarray, Mat4 | None]:
        Tc = None
        if isinstance(start, int | np.integer):
            p = self.placements[self._vertex_of(start)]
            m = self.feasible[self._vertex_of(start)]
        else:
            if isinstance(start, Placement):
                p = start
            elif isinstance(start, tuple) and len(start) == 2 and isinstance(start[0], str):
                yaw = check_finite(start[1], f"yaw of P0 of {self.part}")
                p = Placement(start[0], yaw % (2 * math.pi))
            elif hasattr(start, "pose_class") and hasattr(start, "theta"):
                # a located part (iras.interfaces.sensor.PartDetection), duck-typed: geometry is
                # the floor and imports no other layer
                yaw = check_finite(start.theta, f"theta of the located {self.part}")
                p = Placement(str(start.pose_class), yaw % (2 * math.pi))
            else:
                p, Tc = self.placement_of(start)
            m = self.class_free[self.class_index(p.cls)]
        if start_grasps is not None:
            m = m & self.grasp_mask(start_grasps)
        return p, m, Tc

    def goal_mask(self, goal) -> tuple[np.ndarray, list[tuple[Placement, np.ndarray]]]:
        """Pf as a ``(G,)`` mask of the grasps that permit the next action, and, when Pf
        was given as placements, each placement with its mask."""
        if isinstance(goal, Placement) or (
            isinstance(goal, tuple)
            and len(goal) == 2
            and isinstance(goal[0], str)
            and isinstance(goal[1], int | float)
            and goal[0] in self._class_index
        ):
            goal = [goal]
        if (
            isinstance(goal, list | tuple)
            and goal
            and all(
                isinstance(x, Placement) or (isinstance(x, tuple) and len(x) == 2) for x in goal
            )
        ):
            per = []
            for x in goal:
                p = x if isinstance(x, Placement) else Placement(x[0], float(x[1]))
                per.append((p, self.feasible[self._vertex_of(p)]))
            return np.logical_or.reduce([m for _, m in per]), per
        return self.grasp_mask(goal), []

    def regrasp_path(
        self,
        start,
        goal,
        *,
        start_grasps: Collection[str] | None = None,
        exclude_grasps: Collection[str] = (),
        exclude_placements: Collection[Placement | int] = (),
    ) -> RegraspPath:
        """The shortest regrasp sequence from P0 = ``start`` to a pickup that permits Pf.

        Args:
            start: P0: a :class:`Placement` / ``(class, yaw)`` / vertex id / resting
                ``T_world_part`` (see :meth:`start_mask`).
            goal: Pf: a set of grasp ids (the grasps that permit the next action), a
                predicate ``grasp_id -> bool``, or a :class:`Placement` / list of placements
                (the part must end there: the grasps feasible at that vertex).
            start_grasps: restrict the grasps usable at P0 (e.g. reachable ones).
            exclude_grasps: grasps not to use anywhere (e.g. one that just failed).
            exclude_placements: vertices (placements or ids) not to put the part down in.
                With either exclusion the shortest paths are recomputed for this query
                (about a millisecond) instead of read from the precomputed tables.

        Returns:
            The :class:`RegraspPath` with the fewest regrasps; among those, the one whose
            arcs have the most alternative grasps (:data:`TIE_BREAK`), then vertex order;
            each step's chosen grasp is the first of its alternatives in id order.

        Raises:
            NoRegraspPath: no grasp can pick P0 up, no goal grasp is feasible anywhere, or
                no chain of common grasps joins them.
            UnknownName: an unknown pose class or grasp id.
        """
        p0, s, T0 = self._start(start, start_grasps)
        g, per = self.goal_mask(goal)
        F, W, pred = self.feasible, self.wdist, self.pred
        if len(exclude_grasps) or len(exclude_placements):
            off = self.grasp_mask(exclude_grasps) if len(exclude_grasps) else None
            F = F.copy()
            if off is not None:
                F[:, off] = False
                s, g = s & ~off, g & ~off
                per = [(p, m & ~off) for p, m in per]
            for x in exclude_placements:
                F[self._vertex_of(x)] = False
            _, W, pred = _all_pairs(F)
        if not s.any():
            raise NoRegraspPath(self.part, f"no grasp picks it up in {p0.label}")
        direct = s & g
        if direct.any():
            ids = self.ids(direct)
            return RegraspPath(self.part, p0, (), ids[0], ids, (), _goal_of(per, direct), T0)
        ws = _edge_weight((F & s).sum(axis=1))
        wt = _edge_weight((F & g).sum(axis=1))
        if np.isinf(wt).all():
            raise NoRegraspPath(
                self.part, "no grasp that permits the next action is feasible in any placement"
            )
        D = ws[:, None] + W + wt[None, :]
        flat = int(np.argmin(D))
        if np.isinf(D.flat[flat]):
            raise NoRegraspPath(
                self.part,
                f"no chain of common grasps joins {p0.label} to "
                "a placement with a grasp that permits the next "
                "action",
            )
        a, b = divmod(flat, self.n_vertices)
        verts = _walk(pred, a, b)
        steps = []
        prev = s
        for v in verts:
            ids = self.ids(prev & F[v])
            steps.append(RegraspStep(ids[0], self.placements[v], ids))
            prev = F[v]
        final = F[b] & g
        fids = self.ids(final)
        return RegraspPath(
            self.part, p0, tuple(steps), fids[0], fids, tuple(verts), _goal_of(per, final), T0
        )

    def regrasp_count(
        self, start, goal, *, start_grasps: Collection[str] | None = None
    ) -> int | None:
        """Number of regrasps :meth:`regrasp_path` would need (None when there is no path);
        cheaper than the path itself."""
        _, s = self.start_mask(start, start_grasps)
        g, _ = self.goal_mask(goal)
        return _count(self, s, g)


def _walk(pred: np.ndarray, u: int, v: int) -> list[int]:
    """The vertex path ``[u, …, v]`` from a predecessor matrix (``v`` reachable from ``u``)."""
    path = [v]
    row = pred[u]
    while path[-1] != u:
        path.append(int(row[path[-1]]))
    path.reverse()
    return path


def _goal_of(per: list[tuple[Placement, np.ndarray]], final: np.ndarray) -> Placement | None:
    for p, m in per:
        if (m & final).any():
            return p
    return None


def _count(gs: GStar, s: np.ndarray, g: np.ndarray) -> int | None:
    if not s.any():
        return None
    if (s & g).any():
        return 0
    S = (gs.feasible & s).any(axis=1)
    T = (gs.feasible & g).any(axis=1)
    d = int(np.where(S[:, None] & T[None, :], gs._dist_or_far, _FAR).min())
    return None if d >= _FAR else d + 1


# -- building ---------------------------------------------------------------------------
def _table_free(T_table_part: np.ndarray, corners_part: np.ndarray) -> np.ndarray:
    """``(C, G)``: every corner of every gripper box of grasp ``g`` at or above the table
    with the part in class ``c`` (yaw and x, y do not change heights)."""
    z = np.einsum("gkj,cj->cgk", corners_part, T_table_part[:, 2, :3])
    z += T_table_part[:, 2, 3][:, None, None]
    return z.min(axis=2) >= 0.0


def _grasp_corners(grasps: Sequence[Any]) -> np.ndarray:
    from iras.geometry.collision import box_corners

    return np.array([np.vstack([box_corners(s, T) for s, T in g.boxes_part]) for g in grasps])


def _edge_weight(n_common: np.ndarray) -> np.ndarray:
    """Weight of an edge (or of an endpoint's arc) with ``n_common`` grasps: one regrasp,
    plus a tie-break below 1/1000 that prefers arcs with more alternative grasps."""
    with np.errstate(divide="ignore"):
        return np.where(n_common > 0, 1.0 + TIE_BREAK / np.maximum(n_common, 1), np.inf)


def _all_pairs(feasible: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hop counts ``(V, V)`` (-1 unreachable), tie-broken weighted distances and the
    predecessor matrix of the weighted shortest paths."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import shortest_path

    F = feasible.astype(np.float64)
    n_common = F @ F.T
    np.fill_diagonal(n_common, 0.0)
    W = np.where(n_common > 0, _edge_weight(n_common), 0.0)
    wd, pred = shortest_path(csr_matrix(W), method="D", directed=False, return_predecessors=True)
    # every path has fewer than 1/TIE_BREAK edges, so the hop count is the integer part
    dist = np.where(np.isinf(wd), -1, np.floor(wd + 1e-9)).astype(np.int16)
    return dist, wd, pred.astype(np.int32)


def _check_step(yaw_step: float) -> int:
    if not (isinstance(yaw_step, int | float) and math.isfinite(yaw_step) and yaw_step > 0):
        raise InvalidValue("G* yaw step", yaw_step, "must be a positive angle (rad)")
    n = round(2 * math.pi / yaw_step)
    if n < 1 or abs(n * yaw_step - 2 * math.pi) > 1e-9:
        raise InvalidValue("G* yaw step", yaw_step, "must divide a full turn (2π / n)")
    return n


def _filter_identity(feasibility_filter, filter_id: str | None) -> str:
    if feasibility_filter is None:
        if filter_id not in (None, "none"):
            raise InvalidValue("G* filter id", filter_id, "given without a filter")
        return "none"
    fid = filter_id if filter_id is not None else getattr(feasibility_filter, "id", None)
    if not isinstance(fid, str) or not fid or fid == "none":
        raise InvalidValue(
            "G* feasibility filter",
            feasibility_filter,
            "needs an identity string (an `id` attribute or filter_id=...)",
        )
    return fid


def _regrasp_xy(regrasp_xy) -> np.ndarray:
    if regrasp_xy is None:
        from iras.geometry.cell import load_cell

        return np.asarray(load_cell().area("regrasp_area").center[:2], dtype=float)
    xy = np.asarray(regrasp_xy, dtype=float)
    if xy.shape != (2,) or not np.all(np.isfinite(xy)):
        raise InvalidValue("G* regrasp point", regrasp_xy, "must be a finite (x, y) in metres")
    return xy


def _part_path(part) -> Path:
    from iras.geometry.parts import PartModel, part_path

    if isinstance(part, PartModel):
        return Path(part.path)
    p = Path(part)
    if p.suffix == ".json":
        return p.resolve()
    path = part_path(str(part))
    if not path.is_file():
        from iras.errors import UnknownPart
        from iras.geometry.parts import known_parts

        raise UnknownPart(str(part), known_parts())
    return path


def _source_digest() -> bytes:
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for name in _KEY_SOURCES:
        h.update(name.encode())
        h.update((here / name).read_bytes())
    return h.digest()


_SOURCE_DIGEST: bytes | None = None


def gstar_key(
    part,
    *,
    yaw_step: float = PLACEMENT_YAW_STEP,
    quantization=None,
    filter_id: str = "none",
    regrasp_xy=None,
) -> str:
    """The cache key of G* for ``part`` (a :class:`PartModel`, a part name or a part file),
    the quantization, the filter identity and the regrasp point (hex SHA-256).

    Reads the part file and the geometry sources; does not load the part.
    """
    global _SOURCE_DIGEST
    import trimesh

    from iras.geometry.cell import load_cell
    from iras.geometry.grasps import GraspQuantization

    if _SOURCE_DIGEST is None:
        _SOURCE_DIGEST = _source_digest()
    q = quantization or GraspQuantization()
    gr = load_cell().gripper
    gripper = (
        gr.max_opening,
        np.asarray(gr.T_flange_tcp).round(12).tolist(),
        gr.ft_radius,
        gr.ft_z,
        np.asarray(gr.palm_size).tolist(),
        gr.palm_z_min,
        np.asarray(gr.finger_size).tolist(),
        gr.finger_z_min,
    )
    h = hashlib.sha256()
    h.update(f"gstar/{GSTAR_FORMAT}".encode())
    from iras.geometry.parts import part_content

    h.update(part_content(_part_path(part)))  # the part file and its mesh file, if any
    h.update(
        repr(
            (
                gripper,
                q.key(),
                round(float(yaw_step), 12),
                str(filter_id),
                _regrasp_xy(regrasp_xy).round(9).tolist(),
                trimesh.__version__,
                np.__version__,
            )
        ).encode()
    )
    h.update(_SOURCE_DIGEST)
    return h.hexdigest()


def build_gstar(
    part,
    *,
    yaw_step: float = PLACEMENT_YAW_STEP,
    quantization=None,
    feasibility_filter: PlacementFilter | Callable | None = None,
    filter_id: str | None = None,
    regrasp_xy=None,
) -> GStar:
    """Build G* for ``part`` (no cache; see :func:`load_gstar`).

    Args:
        part: a :class:`PartModel` or a part name.
        yaw_step: yaw quantization (rad); must divide a full turn.
        quantization: the grasp quantization (:class:`GraspQuantization`; default steps).
        feasibility_filter: ``filter(part, grasps, T_world_part (V, 4, 4)) -> (V, G) bool``
            (module docstring), or None.
        filter_id: the filter's identity string (default: its ``id`` attribute).
        regrasp_xy: where vertex poses are put for the filter (m); the regrasp area centre
            if None.

    Raises:
        InvalidValue: a bad yaw step, a filter without an identity, or a filter that
            returns a mask of the wrong shape.
    """
    from iras.geometry.grasps import GraspQuantization, grasps
    from iras.geometry.parts import PartModel, load_part
    from iras.geometry.stable_poses import part_symmetries, stable_pose_classes

    n_yaw = _check_step(yaw_step)
    fid = _filter_identity(feasibility_filter, filter_id)
    xy = _regrasp_xy(regrasp_xy)
    q = quantization or GraspQuantization()
    model = part if isinstance(part, PartModel) else load_part(part)
    key = gstar_key(model, yaw_step=yaw_step, quantization=q, filter_id=fid, regrasp_xy=xy)
    classes = stable_pose_classes(model)
    gs = grasps(model, q)
    T_table = np.stack([c.T_table_part for c in classes])
    corners = _grasp_corners(gs) if gs else np.zeros((0, 8, 3))
    class_free = _table_free(T_table, corners) if gs else np.zeros((len(classes), 0), dtype=bool)
    feasible = np.repeat(class_free, n_yaw, axis=0)
    gstar = GStar(
        part=model.name,
        key=key,
        filter_id=fid,
        yaw_step=float(yaw_step),
        n_yaw=n_yaw,
        classes=tuple(c.name for c in classes),
        class_probability=np.array([c.probability for c in classes]),
        class_normal=np.stack([np.asarray(c.normal, dtype=float) for c in classes]),
        class_T_table_part=T_table,
        symmetries=np.stack(part_symmetries(model)),
        center_mass=np.asarray(model.center_mass, dtype=float),
        grasp_ids=tuple(g.id for g in gs),
        grasp_T_part_tcp=(np.stack([g.T_part_tcp for g in gs]) if gs else np.zeros((0, 4, 4))),
        class_free=class_free,
        feasible=feasible,
        dist=np.zeros((len(feasible),) * 2, dtype=np.int16),
        wdist=np.zeros((len(feasible),) * 2),
        pred=np.zeros((len(feasible),) * 2, dtype=np.int32),
        regrasp_xy=xy,
    )
    if feasibility_filter is not None:
        mask = np.asarray(feasibility_filter(model, list(gs), gstar.vertex_poses(xy)))
        if mask.shape != feasible.shape:
            raise InvalidValue(
                f"G* feasibility filter {fid!r} result",
                mask.shape,
                f"must be a boolean mask of shape {feasible.shape}",
            )
        gstar.feasible = feasible & mask.astype(bool)
    gstar.dist, gstar.wdist, gstar.pred = _all_pairs(gstar.feasible)
    gstar.__post_init__()
    return gstar


# -- cache --------------------------------------------------------------------------------
_FIELDS = (
    "part",
    "key",
    "filter_id",
    "yaw_step",
    "n_yaw",
    "classes",
    "class_probability",
    "class_normal",
    "class_T_table_part",
    "symmetries",
    "center_mass",
    "grasp_ids",
    "grasp_T_part_tcp",
    "class_free",
    "feasible",
    "dist",
    "wdist",
    "pred",
    "regrasp_xy",
)

_memory: dict[str, GStar] = {}


def cache_dir() -> Path:
    """Where G* files are kept: the one cache's ``gstar`` folder (:mod:`iras.cache`)."""
    return cache.kind_dir("gstar")


def cache_path(key: str) -> Path:
    """The file G* with ``key`` is stored in."""
    return cache_dir() / f"{key}.npz"


#: Fields stored as strings (tuples of str, or a str) and as scalars.
_STR_TUPLES = ("classes", "grasp_ids")
_STR_FIELDS = ("part", "key", "filter_id")
_SCALARS = {"yaw_step": float, "n_yaw": int}


def _save(g: GStar, path: Path | None = None) -> None:
    """Store ``g`` under its key as numeric and string arrays (npz, no pickles)."""
    arrays: dict[str, np.ndarray] = {"format": np.asarray(GSTAR_FORMAT)}
    for f in _FIELDS:
        v = getattr(g, f)
        if f in _STR_TUPLES:
            arrays[f] = np.asarray(list(v), dtype=np.str_).reshape(len(v))
        elif f in _STR_FIELDS:
            arrays[f] = np.asarray(str(v), dtype=np.str_)
        else:
            arrays[f] = np.asarray(v)
    cache.store_arrays("gstar", g.key, arrays, None if path is None else path.parent)


def _load(path: Path, key: str) -> GStar | None:
    """The cached G* of ``key`` (in ``path``'s folder) if it is readable, else None (a
    corrupt entry is reported and removed by :mod:`iras.cache`)."""
    arrays = cache.load_arrays("gstar", key, path.parent)
    if arrays is None:
        return None
    try:
        if int(arrays["format"]) != GSTAR_FORMAT:
            return None
        values: dict[str, Any] = {}
        for f in _FIELDS:
            a = arrays[f]
            if f in _STR_TUPLES:
                values[f] = tuple(str(x) for x in a.tolist())
            elif f in _STR_FIELDS:
                values[f] = str(a)
            elif f in _SCALARS:
                values[f] = _SCALARS[f](a)
            else:
                values[f] = a
        if values["key"] != key:
            return None
        return GStar(**values)
    except (KeyError, TypeError, ValueError):
        return None


def load_gstar(
    part,
    *,
    yaw_step: float = PLACEMENT_YAW_STEP,
    quantization=None,
    feasibility_filter: PlacementFilter | Callable | None = None,
    filter_id: str | None = None,
    regrasp_xy=None,
    use_disk: bool = True,
) -> GStar:
    """G* for ``part``: from this process's memory, else from the disk cache, else built
    (and stored). Arguments as :func:`build_gstar`; ``use_disk=False`` skips the disk.

    A cache file that is unreadable or holds another key is rebuilt over.
    """
    fid = _filter_identity(feasibility_filter, filter_id)
    key = gstar_key(
        part, yaw_step=yaw_step, quantization=quantization, filter_id=fid, regrasp_xy=regrasp_xy
    )
    g = _memory.get(key)
    if g is not None:
        return g
    path = cache_path(key)
    if use_disk:
        g = _load(path, key)
    if g is None:
        g = build_gstar(
            part,
            yaw_step=yaw_step,
            quantization=quantization,
            feasibility_filter=feasibility_filter,
            filter_id=fid,
            regrasp_xy=regrasp_xy,
        )
        if use_disk:
            _save(g, path)
    _memory[key] = g
    return g


def clear_memory_cache() -> None:
    """Forget the G* graphs held in memory (the disk cache stays)."""
    _memory.clear()


def regrasp_path(
    part,
    start,
    goal,
    *,
    feasibility_filter: PlacementFilter | Callable | None = None,
    filter_id: str | None = None,
    **options,
) -> RegraspPath:
    """The shortest regrasp sequence for ``part`` (name or model) from P0 ``start`` to a
    pickup that permits Pf ``goal``, on the cached G* built with ``feasibility_filter``;
    ``options`` (``start_grasps``, ``exclude_grasps``, ``exclude_placements``) are those of
    :meth:`GStar.regrasp_path`."""
    g = load_gstar(part, feasibility_filter=feasibility_filter, filter_id=filter_id)
    return g.regrasp_path(start, goal, **options)


# -- analysis ---------------------------------------------------------------------------
@dataclass(frozen=True)
class RegraspAnalysis:
    """How many regrasps random throws of a part need before a goal grasp.

    Attributes:
        part: part name.
        by_class: regrasps needed from each pose class (None: impossible), class order.
        probability: exact probability of each count over throws (class probability; the
            yaw does not matter when P0's grasps are its class's table-free grasps).
        histogram: counts over ``n_throws`` sampled throws (class by probability, yaw
            uniform), keyed 0, 1, 2, … and ``None`` for impossible.
        n_throws: number of sampled throws.
    """

    part: str
    by_class: dict[str, int | None]
    probability: dict[int | None, float]
    histogram: dict[int | None, int]
    n_throws: int


def regrasp_analysis(
    gstar: GStar,
    goal,
    n_throws: int = 10_000,
    seed: int = 0,
    start_filter: Callable[[str, float], Iterable[str]] | None = None,
) -> RegraspAnalysis:
    """Regrasps needed over random throws of the part (class drawn by its probability, yaw
    uniform in [0, 2π)) before it can be picked up with a grasp of ``goal``.

    Args:
        gstar: the part's G*.
        goal: Pf as :meth:`GStar.regrasp_path` takes it (e.g. the fixture OkGrasps).
        n_throws: sampled throws for the histogram.
        seed: random seed.
        start_filter: ``(class, yaw) -> grasp ids`` usable at P0 (all table-free ones if
            None).
    """
    g, _ = gstar.goal_mask(goal)
    by_class = {c: _count(gstar, gstar.class_free[i], g) for i, c in enumerate(gstar.classes)}
    prob: dict[int | None, float] = {}
    for c, p in zip(gstar.classes, gstar.class_probability, strict=True):
        prob[by_class[c]] = prob.get(by_class[c], 0.0) + float(p)
    rng = np.random.default_rng(seed)
    pr = gstar.class_probability / gstar.class_probability.sum()
    cls = rng.choice(len(gstar.classes), size=n_throws, p=pr)
    yaw = rng.uniform(0.0, 2 * math.pi, size=n_throws)
    hist: dict[int | None, int] = {}
    for c, t in zip(cls, yaw, strict=True):
        if start_filter is None:
            n = by_class[gstar.classes[c]]
        else:
            s = gstar.class_free[c] & gstar.grasp_mask(set(start_filter(gstar.classes[c], t)))
            n = _count(gstar, s, g)
        hist[n] = hist.get(n, 0) + 1
    return RegraspAnalysis(
        gstar.part,
        by_class,
        dict(sorted(prob.items(), key=_k)),
        dict(sorted(hist.items(), key=_k)),
        n_throws,
    )


def _k(item) -> float:
    return math.inf if item[0] is None else item[0]


__all__ = [
    "GSTAR_FORMAT",
    "GStar",
    "Placement",
    "PlacementFilter",
    "RegraspAnalysis",
    "RegraspPath",
    "RegraspStep",
    "build_gstar",
    "cache_dir",
    "cache_path",
    "clear_memory_cache",
    "gstar_key",
    "load_gstar",
    "regrasp_analysis",
    "regrasp_path",
]
