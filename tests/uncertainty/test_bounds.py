"""Sound bounds over boxes (bounds.py): the arc enclosure, soundness against sampling on random
chains, tightness, and the class of expressions the bounds accept."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from iras.geometry.transforms import make_transform, rotx, rotz
from iras.uncertainty import (
    Box,
    InvalidExpression,
    MissingVariables,
    RotationTooLarge,
    arc_vertices,
    bound,
    chain,
    component,
    evaluate,
    object_box,
)
from iras.uncertainty.expressions import (
    Expression,
    direction,
    fixture_inverse_factor,
    gripper_factor,
    gripper_inverse_factor,
    held_factor,
    object_factor,
    object_inverse_factor,
    point,
    rotate,
    translate,
)

from .cases import random_box, random_rotation, witness_extremes


def _inside(poly: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Points (N, 2) inside the convex hull of the polygon's vertices (by half-planes of
    the hull's edges, with a little slack)."""
    from scipy.spatial import ConvexHull

    if len(poly) < 3:
        return np.zeros(len(pts), bool)
    h = ConvexHull(poly)
    return np.all(pts @ h.equations[:, :2].T + h.equations[:, 2] <= 1e-12, axis=1)


@pytest.mark.parametrize(
    ("lo", "hi"), [(-0.05, 0.05), (0.0, 0.3), (-1.2, 0.4), (2.0, 5.5), (-3.0, 3.1)]
)
def test_arc_polygon_holds_the_arc(lo, hi):
    V = arc_vertices(lo, hi)
    t = np.linspace(lo, hi, 2001)
    assert _inside(V, np.column_stack([np.cos(t), np.sin(t)])).all()
    assert len(V) == math.ceil((hi - lo) / (math.pi / 8)) + 2


def test_arc_polygon_of_a_point_and_of_a_turn():
    assert_allclose(arc_vertices(0.3, 0.3), [[math.cos(0.3), math.sin(0.3)]])
    with pytest.raises(RotationTooLarge) as e:
        arc_vertices(0.0, 2 * math.pi)
    assert e.value.value == pytest.approx(2 * math.pi)


def _random_chain(rng: np.random.Generator):
    """A chain mixing every factor, random constants and vectors, with weights on each."""
    T = [make_transform(random_rotation(rng), rng.uniform(-0.5, 0.5, 3)) for _ in range(3)]
    factors = [
        fixture_inverse_factor(),
        T[0],
        gripper_factor(),
        held_factor(),
        T[1],
        object_inverse_factor(T[2]),
    ]
    if rng.random() < 0.5:
        factors = [object_factor(T[2]), T[1], gripper_inverse_factor()]
    vecs = [point(rng.uniform(-0.1, 0.1, 3)), direction(rng.normal(size=3)), point([0, 0, 0])]
    c = chain(*factors, vectors=vecs)
    exprs = [
        Expression(c, rng.normal(size=(3, 3)), rng.normal(), "mix"),
        component(c, 0, rng.normal(size=3), label="point"),
        component(c, 1, [0.0, 0.0, 1.0], label="direction z"),
    ]
    return c, exprs


def test_bounds_are_sound_on_random_chains(rng):
    """No sample of the box (10 000 per chain, and the box's vertices) outside [inf, sup]."""
    gaps = []
    for _ in range(12):
        c, exprs = _random_chain(rng)
        box = random_box(rng, c.variables, scale=rng.choice([0.3, 1.0, 10.0]))
        inf, sup = bound(exprs, box)
        pts = np.vstack([box.sample(rng, 10_000), box.vertices()[:4096]])
        v = evaluate(exprs, box.names, pts)
        assert (v >= inf).all() and (v <= sup).all()
        w = witness_extremes(lambda p, n, ex=exprs: evaluate(ex, n, p), box)
        assert (w[0] >= inf).all() and (w[1] <= sup).all()
        wide = sup - inf > 1e-9  # a constant expression has only the rounding slack
        gaps.append((((sup - w[1]) + (w[0] - inf)) / (sup - inf))[wide])
    # the bounds are within a few per cent of the extremes found at real points
    gaps = np.concatenate(gaps)
    assert np.median(gaps) < 0.01
    assert np.percentile(gaps, 90) < 0.05 and np.max(gaps) < 0.15


def test_translations_alone_are_bounded_exactly():
    c = chain(
        make_transform(rotz(0.4)),
        translate(("a", "b", "c")),
        make_transform(rotx(0.2)),
        translate(("d",), [[1.0], [2.0], [0.0]]),
        vectors=[point([0.1, 0.0, 0.0])],
    )
    e = component(c, 0, [1.0, -1.0, 0.5])
    box = Box.from_intervals({"a": (0, 1), "b": 0.5, "c": (-2, 0), "d": (0.1, 0.2)})
    inf, sup = bound([e], box)
    v = evaluate([e], box.names, box.vertices())
    assert_allclose([inf[0], sup[0]], [v.min(), v.max()], atol=2e-11)


def test_one_angle_is_nearly_exact():
    """x of a unit vector turned by θ ∈ [-a, a]: exact range [cos a, 1]; the bounds are
    [cos a, 1 / cos a] (the arc's end points, and its tangent vertex at radius 1 / cos a)."""
    c = chain(rotate("t", "z"), vectors=[direction([1.0, 0.0, 0.0])])
    e = component(c, 0, [1.0, 0.0, 0.0])
    a = 0.05
    inf, sup = bound([e], Box.from_intervals({"t": a}))
    assert inf[0] == pytest.approx(math.cos(a), abs=2e-11)
    assert sup[0] == pytest.approx(1.0 / math.cos(a), abs=2e-11)
    assert sup[0] - 1.0 < a * a


def test_an_angle_twice_in_a_chain_is_refused():
    with pytest.raises(InvalidExpression) as e:
        chain(rotate("t", "z"), rotate("t", "x"), vectors=[point([1, 0, 0])])
    assert "'t'" in e.value.why
    with pytest.raises(InvalidExpression):
        chain(translate(("dtheta",)), vectors=[point([1, 0, 0])])


def test_a_box_must_hold_every_variable():
    c = chain(object_factor(np.eye(4)), vectors=[point([0.0, 0.0, 0.0])])
    e = component(c, 0, [1.0, 0.0, 0.0])
    with pytest.raises(MissingVariables) as err:
        bound([e], Box.from_intervals({"dx": 0.001}))
    assert "dtheta" in err.value.missing
    # extra variables are ignored, the order of the box does not matter
    box = object_box(dx=0.001, dtheta=0.1)
    rev = Box(box.names[::-1], box.lo[::-1], box.hi[::-1])
    assert_allclose(bound([e], box), bound([e], rev | Box.from_intervals({"zz": 1.0})))


def test_a_full_turn_is_refused():
    c = chain(object_factor(np.eye(4)), vectors=[point([0.1, 0.0, 0.0])])
    with pytest.raises(RotationTooLarge):
        bound([component(c, 0, [1.0, 0.0, 0.0])], object_box(dtheta=4.0))
