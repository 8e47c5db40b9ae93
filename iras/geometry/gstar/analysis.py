"""How many regrasps random throws of a part need before a goal grasp
(:mod:`iras.geometry.gstar`, the paper's Sec. VIII statistics)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from iras.geometry.gstar.graph import GStar, _count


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
