"""Symbolic expressions in the uncertainty variables: chains of uncertain transforms.

Every expression of the success conditions (Sec. VI, eq. 11-15) and of the propagation rules
is a weighted sum of coordinates of vectors carried through one product of transforms:

    E = Σ_k w_k · (S_1 S_2 ... S_n v_k)[:3] + offset

with ``v_k`` homogeneous vectors (points, w = 1, or directions, w = 0) and each ``S_i`` one of

- :class:`Const`: a constant ``(4, 4)`` transform (an ideal pose);
- :class:`Translate`: a translation ``B @ (t_1, ..., t_m)`` by length variables;
- :class:`Rotate`: a rotation about a fixed unit axis by ``±θ``, θ an angle variable.

A :class:`Chain` is the product and its vectors; an :class:`Expression` the weights on a
chain's vectors. The chain builders (:func:`object_factor`, :func:`gripper_factor`, ...)
spell out the uncertainty transforms of :mod:`iras.uncertainty.variables` as such steps.

The class is closed under what the bounds need (:mod:`iras.uncertainty.bounds`): a rotation
by θ is ``A0 + cos θ · Ac + sin θ · As`` with constant matrices, so with ``c = cos θ`` and
``s = sin θ`` taken as variables of their own, E is affine in each translation variable and
affine in each pair ``(c, s)`` jointly, *provided each angle variable occurs at most once in
a chain* (then no product of a chain holds two factors of the same angle). :class:`Chain`
refuses a chain that breaks this (:class:`InvalidExpression`).

:func:`evaluate` computes the expressions at points of a box (vectorized over N points); it is
the plain meaning of an expression, used by the tests against the bounds.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iras.geometry.transforms import check_finite_transform, check_vector, unit
from iras.types import FloatArray, Mat4
from iras.uncertainty.errors import InvalidExpression, MissingVariables
from iras.uncertainty.variables import ANGLE_VARIABLES


@dataclass(frozen=True, eq=False)
class Const:
    """A constant transform ``T`` (4x4)."""

    T: Mat4 = field(repr=False)


@dataclass(frozen=True, eq=False)
class Translate:
    """A translation by ``B @ (values of names)``; ``B`` is ``(3, len(names))`` (m per unit)."""

    names: tuple[str, ...]
    B: FloatArray = field(repr=False)


@dataclass(frozen=True, eq=False)
class Rotate:
    """A rotation by ``sign * value(name)`` (rad) about the unit ``axis``."""

    name: str
    axis: FloatArray = field(repr=False)
    sign: float = 1.0

    def parts(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(A0, Ac, As)`` with ``R(sign θ) = A0 + cos θ Ac + sin θ As`` (Rodrigues)."""
        n = self.axis
        K = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
        A0 = np.outer(n, n)
        return A0, np.eye(3) - A0, self.sign * K


Step = Const | Translate | Rotate

_AXES = {"x": 0, "y": 1, "z": 2}


def rotate(name: str, axis: str | Any, sign: float = 1.0) -> Rotate:
    """A :class:`Rotate` step about ``"x"``, ``"y"``, ``"z"`` or a 3-vector."""
    if isinstance(axis, str):
        a = np.zeros(3)
        a[_AXES[axis]] = 1.0
    else:
        a = unit(check_vector(axis, f"rotation axis of {name}", nonzero=True))
    return Rotate(name, a, float(sign))


def translate(names: Sequence[str], B: Any = None, sign: float = 1.0) -> Translate:
    """A :class:`Translate` step; ``B`` defaults to the first ``len(names)`` columns of the
    identity (``names`` along x, y, z)."""
    names = tuple(names)
    M = np.eye(3)[:, : len(names)] if B is None else np.asarray(B, dtype=float)
    if M.shape != (3, len(names)):
        raise InvalidExpression(f"translation by {names}", f"B has shape {M.shape}")
    return Translate(names, sign * M)


@dataclass(frozen=True, eq=False)
class Chain:
    """A product of steps (formula order: ``steps[0]`` is leftmost) and the homogeneous
    vectors ``(K, 4)`` it carries.

    Raises:
        InvalidExpression: an angle variable twice in the chain, a name used both as an
            angle and as a translation, a translation by an angle variable, bad vectors.
    """

    steps: tuple[Step, ...]
    vectors: FloatArray = field(repr=False)
    label: str = ""
    angles: tuple[str, ...] = field(init=False, default=())
    lengths: tuple[str, ...] = field(init=False, default=())

    def __post_init__(self) -> None:
        steps = _fuse(tuple(self.steps))
        angles: list[str] = []
        lengths: set[str] = set()
        for s in steps:
            if isinstance(s, Rotate):
                if s.name in angles:
                    raise InvalidExpression(
                        self.label or "chain",
                        f"angle variable {s.name!r} occurs twice: the bounds are sound only "
                        "for chains in which each angle occurs at most once",
                    )
                angles.append(s.name)
            elif isinstance(s, Translate):
                lengths.update(s.names)
        both = sorted(lengths & (set(angles) | ANGLE_VARIABLES))
        if both:
            raise InvalidExpression(self.label or "chain", f"{both} used as translations")
        V = np.atleast_2d(np.asarray(self.vectors, dtype=float))
        if V.ndim != 2 or V.shape[1] != 4 or not np.isfinite(V).all():
            raise InvalidExpression(self.label or "chain", f"vectors of shape {V.shape}")
        if not np.all((V[:, 3] == 0.0) | (V[:, 3] == 1.0)):
            raise InvalidExpression(self.label or "chain", "vectors need w = 0 or w = 1")
        V.setflags(write=False)
        object.__setattr__(self, "steps", steps)
        object.__setattr__(self, "vectors", V)
        object.__setattr__(self, "angles", tuple(angles))
        object.__setattr__(self, "lengths", tuple(sorted(lengths)))

    @property
    def variables(self) -> tuple[str, ...]:
        """The chain's variables: its angles (in chain order), then its lengths (sorted)."""
        return self.angles + self.lengths


def _fuse(steps: tuple[Step, ...]) -> tuple[Step, ...]:
    """Adjacent constants multiplied into one; identity constants dropped."""
    out: list[Step] = []
    for s in steps:
        if isinstance(s, Const):
            T = check_finite_transform(s.T, "constant step")
            if out and isinstance(out[-1], Const):
                out[-1] = Const(out[-1].T @ T)
            else:
                out.append(Const(np.array(T, dtype=float)))
        else:
            out.append(s)
    return tuple(s for s in out if not (isinstance(s, Const) and np.array_equal(s.T, np.eye(4))))


def chain(*factors: Step | Mat4 | Iterable[Step], vectors: Any, label: str = "") -> Chain:
    """A :class:`Chain` from factors in formula order: steps, lists of steps (the builders
    below) or constant ``(4, 4)`` arrays; ``vectors`` homogeneous ``(K, 4)``."""
    steps: list[Step] = []
    for f in factors:
        if isinstance(f, (Const, Translate, Rotate)):
            steps.append(f)
        elif isinstance(f, np.ndarray) and f.shape == (4, 4):
            steps.append(Const(f))
        else:
            steps.extend(f)  # type: ignore[arg-type]
    return Chain(tuple(steps), np.asarray(vectors, dtype=float), label)


def point(p: Any) -> FloatArray:
    """The homogeneous point ``(x, y, z, 1)``."""
    return np.append(np.asarray(p, dtype=float), 1.0)


def direction(d: Any) -> FloatArray:
    """The homogeneous direction ``(x, y, z, 0)``."""
    return np.append(np.asarray(d, dtype=float), 0.0)


# --- the uncertainty transforms as steps (formula order) -------------------------------------


def object_factor(T_ref_object: Mat4) -> list[Step]:
    """``T_Δo T_o R_Δo R_o`` (eq. 6) for the ideal pose ``T_ref_object``."""
    T0 = np.asarray(T_ref_object, dtype=float)
    return [
        translate(("dx", "dy", "dz")),
        Const(_trans(T0[:3, 3])),
        rotate("dtheta", "z"),
        Const(_rot(T0[:3, :3])),
    ]


def object_inverse_factor(T_ref_object: Mat4) -> list[Step]:
    """``(T_Δo T_o R_Δo R_o)^-1 = R_o^t R_Δo^-1 T_o^-1 T_Δo^-1``."""
    T0 = np.asarray(T_ref_object, dtype=float)
    return [
        Const(_rot(T0[:3, :3].T)),
        rotate("dtheta", "z", -1.0),
        Const(_trans(-T0[:3, 3])),
        translate(("dx", "dy", "dz"), sign=-1.0),
    ]


def gripper_factor() -> list[Step]:
    """``T_Δg`` (eq. 9): translation, then the rotation about the TCP's z."""
    return [translate(("dxg", "dyg", "dzg")), rotate("dthetag", "z")]


def gripper_inverse_factor() -> list[Step]:
    """``T_Δg^-1``."""
    return [rotate("dthetag", "z", -1.0), translate(("dxg", "dyg", "dzg"), sign=-1.0)]


def fixture_factor() -> list[Step]:
    """``T_Δf`` (eq. 10)."""
    return [translate(("dxf", "dyf")), rotate("dthetaf", "z")]


def fixture_inverse_factor() -> list[Step]:
    """``T_Δf^-1``."""
    return [rotate("dthetaf", "z", -1.0), translate(("dxf", "dyf"), sign=-1.0)]


def held_factor() -> list[Step]:
    """``T_Δ = Trans(hx, hy, hz) Rx(hrx) Ry(hry) Rz(hrz)`` (TCP frame)."""
    return [
        translate(("hx", "hy", "hz")),
        rotate("hrx", "x"),
        rotate("hry", "y"),
        rotate("hrz", "z"),
    ]


def _trans(p: Any) -> Mat4:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _rot(R: Any) -> Mat4:
    T = np.eye(4)
    T[:3, :3] = R
    return T


# --- expressions -----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Expression:
    """``E = Σ_k weights[k] · (chain applied to chain.vectors[k])[:3] + offset``.

    Attributes:
        chain: the chain.
        weights: ``(K, 3)``, one row per vector of the chain.
        offset: a constant added.
        label: what it measures, for messages and reports.
    """

    chain: Chain
    weights: FloatArray = field(repr=False)
    offset: float = 0.0
    label: str = ""

    def __post_init__(self) -> None:
        W = np.asarray(self.weights, dtype=float)
        K = self.chain.vectors.shape[0]
        if W.shape != (K, 3) or not np.isfinite(W).all():
            raise InvalidExpression(self.label or "expression", f"weights of shape {W.shape}")
        W.setflags(write=False)
        object.__setattr__(self, "weights", W)
        object.__setattr__(self, "offset", float(self.offset))


def component(c: Chain, k: int, w: Any, offset: float = 0.0, label: str = "") -> Expression:
    """The expression ``w · (chain vector k) + offset``."""
    W = np.zeros((c.vectors.shape[0], 3))
    W[k] = np.asarray(w, dtype=float)
    return Expression(c, W, offset, label)


def variables_of(expressions: Iterable[Expression]) -> tuple[str, ...]:
    """The variables the expressions use, sorted."""
    names: set[str] = set()
    for e in expressions:
        names.update(e.chain.variables)
    return tuple(sorted(names))


def chain_vectors(c: Chain, names: Sequence[str], values: Any) -> FloatArray:
    """The chain's vectors carried through the chain at points ``(N, len(names))``:
    ``(N, K, 3)``. Angles enter through their exact cosine and sine."""
    v = np.atleast_2d(np.asarray(values, dtype=float))
    col = {n: i for i, n in enumerate(names)}
    missing = [n for n in c.variables if n not in col]
    if missing:
        raise MissingVariables(c.label or "chain", missing, names)
    N = v.shape[0]
    X = np.broadcast_to(c.vectors[:, :3].T, (N, 3, c.vectors.shape[0])).copy()
    w = c.vectors[:, 3]
    for s in reversed(c.steps):
        if isinstance(s, Const):
            X = s.T[:3, :3] @ X + np.outer(s.T[:3, 3], w)
        elif isinstance(s, Translate):
            t = v[:, [col[n] for n in s.names]] @ s.B.T  # (N, 3)
            X = X + t[:, :, None] * w
        else:
            A0, Ac, As = s.parts()
            th = v[:, col[s.name]]
            R = A0 + np.cos(th)[:, None, None] * Ac + np.sin(th)[:, None, None] * As
            X = R @ X
    return np.swapaxes(X, 1, 2)


def evaluate(expressions: Sequence[Expression], names: Sequence[str], values: Any) -> FloatArray:
    """The expressions at points ``(N, len(names))`` of a box (columns in ``names`` order):
    ``(N, len(expressions))``."""
    v = np.atleast_2d(np.asarray(values, dtype=float))
    out = np.empty((v.shape[0], len(expressions)))
    cache: dict[int, FloatArray] = {}
    for j, e in enumerate(expressions):
        key = id(e.chain)
        if key not in cache:
            cache[key] = chain_vectors(e.chain, names, v)
        out[:, j] = np.einsum("nki,ki->n", cache[key], e.weights) + e.offset
    return out
