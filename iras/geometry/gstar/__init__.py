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
geometry modules that decide grasps and poses (this package included), so a change to any of them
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

The package, one concept a module:

- :mod:`~iras.geometry.gstar.placement`: the value types of a query (:class:`Placement`,
  :class:`RegraspStep`, :class:`RegraspPath`);
- :mod:`~iras.geometry.gstar.shortest`: pure numpy shortest paths over the grasp-sharing
  graph (edge weights with :data:`TIE_BREAK`, all pairs, a path from predecessors);
- :mod:`~iras.geometry.gstar.graph`: :class:`GStar`, the graph as arrays, and its queries;
- :mod:`~iras.geometry.gstar.build`: :func:`build_gstar`, the feasibility filter protocol
  (:class:`PlacementFilter`) and the table test;
- :mod:`~iras.geometry.gstar.key`: the cache key (:func:`gstar_key`, :data:`GSTAR_FORMAT`,
  the geometry sources it digests);
- :mod:`~iras.geometry.gstar.store`: :func:`load_gstar` through :mod:`iras.cache` (npz) and
  :func:`regrasp_path` on the cached graph;
- :mod:`~iras.geometry.gstar.analysis`: :func:`regrasp_analysis` over random throws.
"""

from iras.geometry.gstar.analysis import RegraspAnalysis, regrasp_analysis
from iras.geometry.gstar.build import PlacementFilter, build_gstar
from iras.geometry.gstar.graph import GStar
from iras.geometry.gstar.key import GSTAR_FORMAT, gstar_key
from iras.geometry.gstar.placement import Placement, RegraspPath, RegraspStep
from iras.geometry.gstar.shortest import TIE_BREAK
from iras.geometry.gstar.store import (
    cache_dir,
    cache_path,
    clear_memory_cache,
    load_gstar,
    regrasp_path,
)

__all__ = [
    "GSTAR_FORMAT",
    "TIE_BREAK",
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
