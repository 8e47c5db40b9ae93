"""The grasp-placement graph G* of one part as arrays, and its queries
(:mod:`iras.geometry.gstar`: vertices, edges, P0 and Pf).

:class:`GStar` holds what :func:`~iras.geometry.gstar.build.build_gstar` computed (classes,
grasps, the ``(V, G)`` feasibility mask, all-pairs shortest paths) and answers from it: the
vertex of a placement, the placement of a resting pose, the grasps of a vertex or an edge,
the networkx graph (made on first use) and the shortest regrasp sequence from P0 to Pf.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.errors import NoRegraspPath, UnknownName
from iras.geometry.gstar.placement import Placement, RegraspPath, RegraspStep
from iras.geometry.gstar.shortest import FAR, all_pairs, edge_weight, walk
from iras.geometry.tolerances import POSE_CLASS_ANGLE_TOL
from iras.geometry.transforms import check_finite
from iras.types import Mat4


@dataclass(eq=False)
class GStar:
    """The grasp-placement graph of one part (see :mod:`iras.geometry.gstar`), as arrays.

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
        wdist: ``(V, V)`` tie-broken path weight (:data:`~iras.geometry.gstar.shortest.TIE_BREAK`), inf when unreachable.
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
        self._dist_or_far = np.where(self.dist < 0, FAR, self.dist).astype(np.int32)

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

    def vertex_poses(self, xy: Sequence[float] | np.ndarray | None = None) -> np.ndarray:
        """``(V, 4, 4)`` the pose of every vertex above ``xy`` (the regrasp point if None)."""
        at = self.regrasp_xy if xy is None else xy
        return np.stack([self.T_world_part(v, at) for v in range(self.n_vertices)])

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
        return walk(self.pred, u, v)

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
            p = self.placements[self._vertex_of(int(start))]
            m = self.feasible[self._vertex_of(int(start))]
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
            arcs have the most alternative grasps (:data:`~iras.geometry.gstar.shortest.TIE_BREAK`), then vertex order;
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
            _, W, pred = all_pairs(F)
        if not s.any():
            raise NoRegraspPath(self.part, f"no grasp picks it up in {p0.label}")
        direct = s & g
        if direct.any():
            ids = self.ids(direct)
            return RegraspPath(self.part, p0, (), ids[0], ids, (), _goal_of(per, direct), T0)
        ws = edge_weight((F & s).sum(axis=1))
        wt = edge_weight((F & g).sum(axis=1))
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
        verts = walk(pred, a, b)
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
    d = int(np.where(S[:, None] & T[None, :], gs._dist_or_far, FAR).min())
    return None if d >= FAR else d + 1
