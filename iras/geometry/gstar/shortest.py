"""Shortest regrasp paths over the grasp-sharing graph, on plain numpy arrays
(:mod:`iras.geometry.gstar`).

Vertices ``u`` and ``v`` share an edge when some grasp is feasible at both (a ``(V, G)``
boolean mask); each edge counts one regrasp plus a tie-break (:data:`TIE_BREAK`) that prefers
edges with more alternative grasps. :func:`all_pairs` precomputes hop counts, weights and
predecessors (``scipy.sparse.csgraph``); :func:`walk` reads a path back.
"""

from __future__ import annotations

import numpy as np

#: Among paths with the fewest regrasps, prefer arcs with more alternative grasps: an arc
#: with n grasps costs 1 + TIE_BREAK / n (paths have far fewer than 1 / TIE_BREAK arcs).
TIE_BREAK = 1e-4

#: A hop count larger than any path's (for masked minima).
FAR = np.int32(1 << 20)


def edge_weight(n_common: np.ndarray) -> np.ndarray:
    """Weight of an edge (or of an endpoint's arc) with ``n_common`` grasps: one regrasp,
    plus a tie-break below 1/1000 that prefers arcs with more alternative grasps."""
    with np.errstate(divide="ignore"):
        return np.where(n_common > 0, 1.0 + TIE_BREAK / np.maximum(n_common, 1), np.inf)


def all_pairs(feasible: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hop counts ``(V, V)`` (-1 unreachable), tie-broken weighted distances and the
    predecessor matrix of the weighted shortest paths."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import shortest_path

    F = feasible.astype(np.float64)
    n_common = F @ F.T
    np.fill_diagonal(n_common, 0.0)
    W = np.where(n_common > 0, edge_weight(n_common), 0.0)
    wd, pred = shortest_path(csr_matrix(W), method="D", directed=False, return_predecessors=True)
    # every path has fewer than 1/TIE_BREAK edges, so the hop count is the integer part
    dist = np.where(np.isinf(wd), -1, np.floor(wd + 1e-9)).astype(np.int16)
    return dist, wd, pred.astype(np.int32)


def walk(pred: np.ndarray, u: int, v: int) -> list[int]:
    """The vertex path ``[u, …, v]`` from a predecessor matrix (``v`` reachable from ``u``)."""
    path = [v]
    row = pred[u]
    while path[-1] != u:
        path.append(int(row[path[-1]]))
    path.reverse()
    return path
