"""Sound bounds (inf and sup) of expressions over a box (the SUP-INF step of Sec. VIII).

The paper bounds its symbolic expressions with Bledsoe and Shostak's SUP-INF method. Here the
expressions are the chains of :mod:`iras.uncertainty.expressions`, and the bounds come from an
enclosure that is exact for a relaxation of the angles:

1. **Relax each angle.** For an angle variable θ ∈ [lo, hi] the point ``(cos θ, sin θ)`` lies
   on an arc of the unit circle. The arc is enclosed by the convex polygon
   ``A, M_1, ..., M_k, B``: ``A`` and ``B`` its end points, ``M_i`` the meeting points of the
   tangents at the ends of k equal sub-arcs (``M_i = (cos m_i, sin m_i) / cos(h)``, m_i the
   sub-arc's middle angle, h its half-span; k is chosen so that a sub-arc spans at most
   :data:`~iras.uncertainty.tolerances.ARC_SUBARC_MAX`, 22.5°). Every point of a sub-arc lies
   in the triangle of its end points and its ``M_i``, so the arc lies in the polygon's hull.
   ``c = cos θ`` and ``s = sin θ`` then become independent variables ranging over that polygon.
2. **Multilinear in the relaxed variables.** In a chain each angle occurs once (enforced by
   :class:`~iras.uncertainty.expressions.Chain`), and its rotation is
   ``A0 + c·Ac + s·As``; so for fixed values of the other variables an expression is affine
   in the pair ``(c, s)``, and it is affine in each translation variable.
3. **Translations in closed form.** For fixed angle values, ``E = E(mid) + Σ_i a_i (t_i -
   mid_i)``; its sup over the translation box is ``E(mid) + Σ_i |a_i| r_i`` (r_i the
   half-widths), its inf ``E(mid) - Σ_i |a_i| r_i`` — exact.
4. **Vertices of the angle polygons.** ``E(mid) + Σ |a_i| r_i`` is, in each pair (c, s) with
   the others fixed, an affine function plus absolute values of affine functions: convex. A
   convex function on a polygon takes its maximum at a vertex; fixing one pair at a time shows
   the maximum over the product of polygons is at a product of vertices. The inf likewise
   (``E(mid) - Σ |a_i| r_i`` is concave). So it suffices to evaluate every combination of
   the angles' polygon vertices (an angle of zero width has one vertex).
5. **Evaluation order.** The rotations applied before any translation variable (*inner*
   angles: the held part's rotations, the object's turn about its origin) act on constant
   vectors only; the coefficients a_i do not depend on them. They are expanded once per
   expression set (:func:`_prepare`: each vector splits into the parts multiplied by 1, cos
   and sin), the other (*outer*) rotations are applied to all their vertices at once as one
   matrix product per rotation; at the end the inner vertices are contracted in, each
   expression's largest and smallest value over them is taken, the closed form of step 3 added
   (it depends on the outer vertices only), and the extremes taken over the outer vertices.
   This is the same maximum as step 4's (the maximum over inner vertices of affine functions
   of an outer pair is convex in it).

Hence ``sup`` is the exact maximum over the relaxed set, which holds the true set: **sound**.
It is not the exact maximum over the box (the relaxation adds at most about
``|a| (1 / cos h - 1) ≈ |a| h² / 2`` per angle, with |a| the coefficient of (c, s): 1.5e-4
relative for a ±1° angle, 1.9 % at most), and nothing is lost on the translations. Each bound
is then moved outward by :data:`~iras.uncertainty.tolerances.ROUNDING_SLACK` (1e-11), which
covers the floating-point rounding of the chains for coordinates up to 100 m.

Cost: ``∏ (k_j + 2)`` vertex combinations over the angles of nonzero width (3 per angle for
spans up to 22.5°), the outer ones carried through the chain as a few matrix products; see
``benchmarks/bench_uncertainty_core.py``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from iras.types import FloatArray
from iras.uncertainty.errors import MissingVariables, RotationTooLarge
from iras.uncertainty.expressions import Const, Expression, Rotate, Translate
from iras.uncertainty.tolerances import (
    ARC_SUBARC_MAX,
    ARC_VERTEX_SCALE,
    MAX_ANGLE_SPAN,
    ROUNDING_SLACK,
)
from iras.uncertainty.variables import Box


def arc_vertices(lo: float, hi: float, what: str = "angle") -> FloatArray:
    """Vertices ``(n, 2)`` of ``(cos, sin)`` of a convex polygon holding the arc
    ``{(cos θ, sin θ) : lo <= θ <= hi}`` (module docstring, step 1); one vertex when
    ``lo == hi``.

    Raises:
        RotationTooLarge: a span of a full turn or more.
    """
    w = hi - lo
    if w == 0.0:
        return np.array([[math.cos(lo), math.sin(lo)]])
    if not w < MAX_ANGLE_SPAN:
        raise RotationTooLarge(f"interval of {what}", w, MAX_ANGLE_SPAN)
    k = max(1, math.ceil(w / ARC_SUBARC_MAX))
    h = w / (2.0 * k)
    r = ARC_VERTEX_SCALE / math.cos(h)
    rows = [(math.cos(lo), math.sin(lo))]
    for i in range(k):
        m = lo + h * (2 * i + 1)
        rows.append((r * math.cos(m), r * math.sin(m)))
    rows.append((math.cos(hi), math.sin(hi)))
    return np.array(rows)


def _arc_rows(lo: float, hi: float, what: str) -> np.ndarray:
    """``[1, cos, sin]`` rows of :func:`arc_vertices` (what a rotation's parts multiply)."""
    if lo == hi:
        return np.array([[1.0, math.cos(lo), math.sin(lo)]])
    w = hi - lo
    if not w < MAX_ANGLE_SPAN:
        raise RotationTooLarge(f"interval of {what}", w, MAX_ANGLE_SPAN)
    k = max(1, math.ceil(w / ARC_SUBARC_MAX))
    h = w / (2.0 * k)
    r = ARC_VERTEX_SCALE / math.cos(h)
    rows = [(1.0, math.cos(lo), math.sin(lo))]
    for i in range(k):
        m = lo + h * (2 * i + 1)
        rows.append((1.0, r * math.cos(m), r * math.sin(m)))
    rows.append((1.0, math.cos(hi), math.sin(hi)))
    return np.array(rows)


@dataclass(frozen=True, eq=False)
class _Group:
    """The expressions on one chain, prepared for bounding (see :func:`_prepare`)."""

    index: np.ndarray | slice  # positions of its expressions in the set
    X0: FloatArray  # (3, 1, K S + n_t): the vectors' slots after the inner rotations, J = 0
    ops: tuple  # the rest, application order: ("a", R, C): X <- R X + C | ("r", j, Qa):
    # X <- R_j X with R_j[a, b] = Σ_q rows_j[q] Qa[a, q, b] (rows_j = [1, cos, sin] of angle j)
    # with X (3, V, K S + n_t), V the outer vertices so far; column k S + s is vector k's
    # slot s, the last n_t columns the Jacobian
    inner: tuple[str, ...]  # the inner angles, in application order
    lengths: tuple[str, ...]  # the translation variables (the Jacobian columns)
    K: int  # vectors
    S: int  # slots: 3 ** len(inner)
    WT: FloatArray  # (3 K, n_e): the weights, row i K + k for row i of vector k
    WpT: FloatArray  # (3, n_e): the weights of the points (what the translations move)
    offsets: FloatArray  # (n_e,)


@dataclass(frozen=True, eq=False)
class ExpressionSet:
    """Expressions prepared once for repeated bounding over boxes (:func:`bound`).

    Attributes:
        expressions: the expressions, in order.
        outer: the angle variables enumerated through the chains (one broadcast axis each).
        variables: every variable used, sorted.
    """

    expressions: tuple[Expression, ...]
    outer: tuple[str, ...]
    variables: tuple[str, ...]
    groups: tuple[_Group, ...]
    _positions: dict = field(default_factory=dict, repr=False)

    @classmethod
    def of(cls, expressions: Sequence[Expression]) -> ExpressionSet:
        """Prepare ``expressions`` (grouped by chain, so each chain runs once)."""
        exprs = tuple(expressions)
        by_chain: dict[int, list[int]] = {}
        for i, e in enumerate(exprs):
            by_chain.setdefault(id(e.chain), []).append(i)
        outer: list[str] = []
        names: set[str] = set()
        groups = []
        for idx in by_chain.values():
            c = exprs[idx[0]].chain
            names.update(c.variables)
            index = slice(0, len(exprs)) if len(by_chain) == 1 else np.array(idx)
            groups.append(_prepare(c, [exprs[i] for i in idx], index, outer))
        return cls(exprs, tuple(outer), tuple(sorted(names)), tuple(groups))

    def positions(
        self, box: Box, what: str
    ) -> tuple[list[int], list[tuple[list[int], np.ndarray]]]:
        """Where the outer angles and each group's inner angles and lengths are in ``box``
        (cached by the box's names)."""
        got = self._positions.get(box.names)
        if got is None:
            pos = {n: i for i, n in enumerate(box.names)}
            missing = [n for n in self.variables if n not in pos]
            if missing:
                raise MissingVariables(what, missing, box.names)
            got = (
                [pos[a] for a in self.outer],
                [
                    ([pos[a] for a in g.inner], np.array([pos[t] for t in g.lengths], dtype=int))
                    for g in self.groups
                ],
            )
            self._positions[box.names] = got
        return got


def _prepare(c, exprs: list[Expression], index: np.ndarray | slice, outer: list[str]) -> _Group:
    """Prepare one chain.

    The rotations applied before any translation variable (the *inner* angles, application
    order) act on constant vectors only, so they are expanded here: each splits every column
    into three *slots*, ``A0 v``, ``Ac v``, ``As v`` (the parts multiplied by 1, cos and sin),
    and constants added meanwhile go to the slot of all ones. From the first translation on,
    the chain runs on ``X = [slots | Jacobian]``: the derivatives of the carried points by each
    translation variable; translation steps are box-independent additions to the Jacobian
    columns and fuse with the constants around them, so what is left alternates affine
    constants and the *outer* rotations, applied per vertex at bounding time.
    """
    K = c.vectors.shape[0]
    w = c.vectors[:, 3]
    Xs = c.vectors[:, :3].T.copy()[:, :, None]  # (3, K, S): vector k's slot s
    inner: list[str] = []
    steps = list(reversed(c.steps))
    i = 0
    while i < len(steps) and not isinstance(steps[i], Translate):
        s = steps[i]
        if isinstance(s, Const):
            Xs = np.einsum("ij,jks->iks", s.T[:3, :3], Xs)
            Xs[:, :, 0] += np.outer(s.T[:3, 3], w)
        elif isinstance(s, Rotate):
            Xs = np.concatenate([np.einsum("ij,jks->iks", Q, Xs) for Q in s.parts()], axis=2)
            inner.append(s.name)
        i += 1
    S = 3 ** len(inner)
    lengths = c.lengths
    nt = len(lengths)
    w_ext = np.zeros(K * S + nt)
    w_ext[: K * S : S] = w
    X0 = np.concatenate([Xs.reshape(3, K * S), np.zeros((3, nt))], axis=1)
    ops: list[tuple] = []
    R, C = np.eye(3), np.zeros((3, K * S + nt))
    pending = False

    def flush() -> None:
        nonlocal X0
        if pending:
            if ops:
                ops.append(("a", R, C))
            else:
                X0 = R @ X0 + C

    for s in steps[i:]:
        if isinstance(s, Const):
            R, C = s.T[:3, :3] @ R, s.T[:3, :3] @ C + np.outer(s.T[:3, 3], w_ext)
            pending = True
        elif isinstance(s, Translate):
            for col, n in enumerate(s.names):
                C[:, K * S + lengths.index(n)] += s.B[:, col]
            pending = True
        elif isinstance(s, Rotate):
            flush()
            R, C, pending = np.eye(3), np.zeros((3, K * S + nt)), False
            if s.name not in outer:
                outer.append(s.name)
            Qa = np.ascontiguousarray(np.stack(s.parts()).transpose(1, 0, 2))  # (a, q, b)
            ops.append(("r", outer.index(s.name), Qa))
    flush()
    X0 = X0[:, None, :]  # (3, V = 1, K S + n_t)
    ops = [("a", op[1], op[2][:, None, :]) if op[0] == "a" else op for op in ops]
    W = np.stack([e.weights for e in exprs])  # (n_e, K, 3)
    return _Group(
        index=index,
        X0=X0,
        ops=tuple(ops),
        inner=tuple(inner),
        lengths=lengths,
        K=K,
        S=S,
        WT=np.ascontiguousarray(np.transpose(W, (0, 2, 1)).reshape(len(exprs), 3 * K).T),
        WpT=np.ascontiguousarray(np.einsum("eki,k->ei", W, w).T),
        offsets=np.array([e.offset for e in exprs]),
    )


def _prepared(expressions: ExpressionSet | Sequence[Expression]) -> ExpressionSet:
    return expressions if isinstance(expressions, ExpressionSet) else ExpressionSet.of(expressions)


def bound(
    expressions: ExpressionSet | Sequence[Expression], box: Box, what: str = "expressions"
) -> tuple[FloatArray, FloatArray]:
    """Sound ``(inf, sup)`` of each expression over ``box`` (module docstring), each
    ``(len(expressions),)``. The box may hold more variables than the expressions use.

    Raises:
        MissingVariables: a variable the expressions use that the box lacks.
        RotationTooLarge: an angle interval of a full turn or more.
    """
    es = _prepared(expressions)
    apos, gpos = es.positions(box, what)
    lo, hi = box.lo.tolist(), box.hi.tolist()
    rows = [_arc_rows(lo[p], hi[p], es.outer[j]) for j, p in enumerate(apos)]
    single = len(es.groups) == 1
    n = len(es.expressions)
    inf, sup = (None, None) if single else (np.empty(n), np.empty(n))
    midrad = box.midrad
    eps = ROUNDING_SLACK
    for g, (ipos, li) in zip(es.groups, gpos, strict=True):
        X: np.ndarray = g.X0  # (3, V, C)
        for op in g.ops:
            V, C = X.shape[1], X.shape[2]
            if op[0] == "a":
                X = (op[1] @ X.reshape(3, V * C)).reshape(3, V, C)
                X += op[2]
            else:
                V1 = rows[op[1]]
                # rows a nj + j: row a of the rotation at vertex j, so that the product is
                # laid out (3, nj V, C) already
                R = (V1 @ op[2]).reshape(3 * V1.shape[0], 3)
                X = (R @ X.reshape(3, V * C)).reshape(3, V1.shape[0] * V, C)
        V, S, K = X.shape[1], g.S, g.K
        if K == 1:
            Xs = X[:, :, :S].reshape(3 * V, S).T  # (S, 3 V)
        else:  # (S, (i K + k) V + v)
            Xs = X[:, :, : K * S].reshape(3, V, K, S).transpose(3, 0, 2, 1).reshape(S, 3 * K * V)
        if S > 1:  # the inner angles at their vertices (contracted before the weights: cheaper)
            Xs = _inner_basis(g.inner, ipos, lo, hi).T @ Xs  # (N, 3 K V)
        N = Xs.shape[0]
        # each expression at each inner and outer vertex with the translations at 0, and its
        # largest and smallest over the inner vertices (reductions over the leading axis)
        B = Xs.reshape(N, 3 * K, V).transpose(0, 2, 1) @ g.WT  # (N, V, n_e)
        if N > 1:
            hi_e, lo_e = np.maximum.reduce(B, axis=0), np.minimum.reduce(B, axis=0)
        else:
            hi_e = lo_e = B[0]
        if li.size:
            Gt = X[:, :, K * S :].transpose(1, 2, 0) @ g.WpT  # (V, n_t, n_e): ∂E/∂t
            mr = midrad[:, li]
            Et = mr[0] @ Gt + g.offsets  # the translations at their midpoints
            St = mr[1] @ np.abs(Gt) + eps  # the most they add, and the rounding slack
            g_inf = np.minimum.reduce(lo_e + Et - St, axis=0)
            g_sup = np.maximum.reduce(hi_e + Et + St, axis=0)
        else:
            g_inf = np.minimum.reduce(lo_e, axis=0) + (g.offsets - eps)
            g_sup = np.maximum.reduce(hi_e, axis=0) + (g.offsets + eps)
        if single:
            return g_inf, g_sup
        inf[g.index], sup[g.index] = g_inf, g_sup  # type: ignore[index]
    return inf, sup  # type: ignore[return-value]


def _inner_basis(inner: tuple[str, ...], ipos: list[int], lo: list[float], hi: list[float]):
    """``Φ (S, N)``: each slot's product of ``1 / cos / sin`` factors at each combination of
    the inner angles' polygon vertices (the angle applied last is the slot's leading digit)."""
    if len(inner) == 1:
        return _arc_rows(lo[ipos[0]], hi[ipos[0]], inner[0]).T
    Phi = np.ones((1, 1))
    for name, p in zip(inner, ipos, strict=True):
        Vt = _arc_rows(lo[p], hi[p], name).T  # (3, n_j)
        Phi = (Vt[:, None, :, None] * Phi[None, :, None, :]).reshape(
            3 * Phi.shape[0], Vt.shape[1] * Phi.shape[1]
        )
    return Phi
