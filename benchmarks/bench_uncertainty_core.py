"""Benchmark of the uncertainty core (issue 12): the check of a success condition over a box.

Run: ``.venv/bin/python benchmarks/bench_uncertainty_core.py``. The last stdout line is one JSON
object with

- ``check_us_p50``: median CPU time (µs) of one :func:`iras.uncertainty.check` (one condition,
  all its expressions bounded over a box) over random checks: the four conditions (pickup
  eq. 11, fixture eq. 13, round mate eq. 14, rect mate) in equal numbers, each with a random
  pose and a random box over all its variables (each interval of width zero with probability
  0.2, the worst case for the vertex count); goal ≤ 200. Each check's time is the fastest of
  3 rounds of 5 calls (the machine may be shared); the conditions are built beforehand;
- ``bounds_sound_rate``: the fraction of ≥ 10 000 sampled checks (random conditions and boxes
  as above) in which no sampled point of the box (100 uniform samples and up to 64 vertices)
  has an expression outside the check's [inf, sup]; must be 1.0;
- ``bounds_gap_median_pct``: the median over the expressions of 400 checks of how much wider
  [inf, sup] is than the range found at real points of the box (every angle on a 3-point grid
  across its interval, the translations at the corner that extremizes each expression, which
  is exact for fixed angles), in per cent of the bound's width.

Earlier lines give the figures per condition, the check time on boxes that come out of the
propagation rules (locate, pickup, fixture: the jaws and the clamp leave some intervals
exactly zero), and the gap's 90th percentile and maximum. ``--wall`` times wall-clock instead
of CPU time; ``--quick`` runs a tenth of the checks.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import statistics
import time
from collections.abc import Callable

import numpy as np

from iras.geometry.mates import MatedPose, mated_pose, rect_angular_clearance, rect_clearances
from iras.geometry.parts.model import Mate, MateFeature
from iras.geometry.transforms import invert, make_transform, rotx, roty, rotz
from iras.uncertainty import (
    FIXTURE_VARIABLES,
    GRIPPER_VARIABLES,
    HELD_VARIABLES,
    OBJECT_VARIABLES,
    Box,
    Condition,
    MateSetup,
    after_locate,
    after_pickup,
    check,
    fixture_condition,
    gripper_box,
    pickup_condition,
    rect_mate_condition,
    round_mate_condition,
)

CLOCK = time.process_time
KINDS = ("pickup", "fixture", "round", "rect")
MAX_TRANSLATION, MAX_ANGLE = 0.003, math.radians(3.0)


def _interval(rng: np.random.Generator, scale: float) -> tuple[float, float]:
    r = rng.random()
    if r < 0.1:
        return 0.0, 0.0
    if r < 0.2:
        v = scale * rng.uniform(-1, 1)
        return v, v
    if r < 0.6:
        h = scale * rng.random()
        return -h, h
    a, b = sorted(scale * rng.uniform(-1.0, 1.0, 2))
    return min(a, 0.0), max(b, 0.0)


def _is_angle(n: str) -> bool:
    return n.startswith("dtheta") or n in ("hrx", "hry", "hrz")


def random_box(rng: np.random.Generator, names, scale: float = 1.0) -> Box:
    return Box.from_intervals(
        {n: _interval(rng, scale * (MAX_ANGLE if _is_angle(n) else MAX_TRANSLATION)) for n in names}
    )


def _grasp(rng: np.random.Generator) -> tuple[np.ndarray, float, float]:
    R = rotx(math.pi) @ rotx(rng.choice([0.0, math.pi / 4])) @ rotz(rng.choice([0.0, math.pi / 2]))
    p = np.array([*rng.uniform(-0.02, 0.02, 2), rng.uniform(0.01, 0.05)])
    w = rng.uniform(0.03, 0.09)
    return make_transform(R, p), w, w + 2 * rng.uniform(0.003, 0.008)


def _rect_mate(peg_size, hole_size, angle: float) -> MatedPose:
    hole = MateFeature(
        "hole", "rect_hole", "w", np.array([0.0, 0.0, 0.03]), np.array([0.0, 0.0, 1.0]),
        math.hypot(*hole_size) / 2, 0.025, tuple(hole_size), np.array([1.0, 0.0, 0.0]),
    )  # fmt: skip
    peg = MateFeature(
        "shaft", "rect_peg", "s", np.zeros(3), np.array([0.0, 0.0, -1.0]),
        math.hypot(*peg_size) / 2, 0.02, tuple(peg_size), np.array([1.0, 0.0, 0.0]),
    )  # fmt: skip
    cx, cy = rect_clearances(peg_size, hole_size, angle)
    return MatedPose(
        mate=Mate("rect_bench", "rpeg", "shaft", "rblock", "hole", angle),
        peg=peg,
        hole=hole,
        T_other_part=make_transform(rotz(angle), hole.point),
        insertion=np.array([0.0, 0.0, -1.0]),
        clearance=min(cx, cy),
        kind="rect",
        angle=angle,
        symmetry_angles=(angle,),
        clearances=(cx, cy),
        angular_clearance=rect_angular_clearance(peg_size, hole_size, angle),
    )


def make_condition(kind: str, rng: np.random.Generator, mates) -> tuple[Condition, tuple]:
    """A random condition of ``kind`` and the kinds of boxes its variables come from."""
    if kind == "pickup":
        T_wo = make_transform(rotz(rng.uniform(-3, 3)), [*rng.uniform(0.2, 0.8, 2), 0.02])
        T_pt, w, og = _grasp(rng)
        return pickup_condition(T_wo, T_pt, w, og), (OBJECT_VARIABLES, GRIPPER_VARIABLES)
    if kind == "fixture":
        w = rng.uniform(0.02, 0.06)
        R = rotz(rng.choice([0.0, math.pi / 2]))
        T_ff = make_transform(R, [rng.uniform(-0.01, 0.01), w / 2, 0.01])
        T_fp = make_transform(R, T_ff[:3, 3] + [0.0, 0.004, 0.0])
        P_o = (invert(T_ff) @ np.array([T_ff[0, 3], w / 2, 0.02, 1.0]))[:3]
        cond = fixture_condition(T_fp, _grasp(rng)[0], P_o, [0, 1, 0], 0.0, 0.08, w)
        return cond, (FIXTURE_VARIABLES, GRIPPER_VARIABLES, HELD_VARIABLES)
    mate = mates["round"] if kind == "round" else mates["rect"][int(rng.integers(2))]
    in_fixture = bool(rng.random() < 0.7)
    T_ref_base = make_transform(rotz(rng.uniform(-3, 3)), [0.0, rng.uniform(0, 0.03), 0.01])
    R = rotx(math.pi) @ rotz(rng.uniform(-3, 3)) @ roty(rng.uniform(-0.3, 0.3))
    setup = MateSetup(mate, T_ref_base, make_transform(R, [0, 0, 0.02]), in_fixture)
    cond = round_mate_condition(setup) if kind == "round" else rect_mate_condition(setup)
    kinds = (OBJECT_VARIABLES, GRIPPER_VARIABLES, HELD_VARIABLES)
    return cond, kinds + ((FIXTURE_VARIABLES,) if in_fixture else ())


def make_box(rng: np.random.Generator, kinds, kind: str) -> Box:
    scale = 1.0 if kind in ("pickup", "fixture") else rng.uniform(0.01, 0.3)
    box = random_box(rng, kinds[0], scale)
    for k in kinds[1:]:
        box = box | random_box(rng, k, scale)
    return box


def time_check(cond: Condition, box: Box) -> float:
    """Fastest of 3 rounds of 5 calls, µs per call (the garbage collector off, as ``timeit``
    does)."""
    best = math.inf
    gc.disable()
    try:
        for _ in range(3):
            t = CLOCK()
            for _ in range(5):
                check(cond, box)
            best = min(best, (CLOCK() - t) / 5)
    finally:
        gc.enable()
    return best * 1e6


def sound(cond: Condition, box: Box, rng: np.random.Generator) -> bool:
    res = check(cond, box)
    pts = np.vstack([box.sample(rng, 100), box.vertices()[:64]])
    v = cond.values(pts, box.names)
    return bool(np.all(v >= res.inf) and np.all(v <= res.sup))


def witness(cond: Condition, box: Box) -> np.ndarray:
    """Extremes ``(2, n_e)`` of the expressions at real points of the box (module docstring)."""
    names = box.names
    ang = [i for i, n in enumerate(names) if _is_angle(n) and box.hi[i] > box.lo[i]]
    tr = [i for i, n in enumerate(names) if not _is_angle(n) and box.hi[i] > box.lo[i]]
    grids = np.meshgrid(*[np.linspace(box.lo[i], box.hi[i], 3) for i in ang], indexing="ij")
    base = np.tile(box.mid, (grids[0].size if ang else 1, 1))
    for i, g in zip(ang, grids, strict=True):
        base[:, i] = g.reshape(-1)
    f0 = cond.values(base, names)
    coef = []
    for i in tr:
        p = base.copy()
        p[:, i] += box.radius[i]
        coef.append((cond.values(p, names) - f0) / box.radius[i])
    out = np.empty((2, f0.shape[1]))
    for side, sgn in ((0, -1.0), (1, 1.0)):
        for e in range(f0.shape[1]):
            p = base.copy()
            for i, c in zip(tr, coef, strict=True):
                p[:, i] = box.mid[i] + sgn * np.sign(c[:, e]) * box.radius[i]
            out[side, e] = sgn * np.max(sgn * cond.values(p, names)[:, e])
    return out


def gap_pct(cond: Condition, box: Box) -> np.ndarray:
    res = check(cond, box)
    w = witness(cond, box)
    width = res.sup - res.inf
    wide = width > 1e-9
    return (100.0 * ((res.sup - w[1]) + (w[0] - res.inf)) / np.where(wide, width, 1.0))[wide]


def propagated_cases(rng: np.random.Generator, n: int) -> list[tuple[Condition, Box]]:
    """Pickup and fixture checks on boxes the propagation rules produce: a part located within
    a random sensor bound, picked up from above (its held box), then set into the clamp."""
    out = []
    for _ in range(n):
        T_wo = make_transform(rotz(rng.uniform(-3, 3)), [*rng.uniform(0.2, 0.8, 2), 0.02])
        T_pt, w, og = _grasp(rng)
        s, a = rng.uniform(0.0005, 0.004), rng.uniform(0.002, 0.05)
        obj = after_locate([0, 0, 0], [-s, -s, -a], [s, s, a])
        grip = gripper_box(dxg=2e-4, dyg=2e-4, dzg=2e-4, dthetag=0.003)
        out.append((pickup_condition(T_wo, T_pt, w, og), obj | grip))
        held = after_pickup(T_wo, obj, T_pt, grip)
        cond, _kinds = make_condition("fixture", rng, None)
        fix = random_box(rng, FIXTURE_VARIABLES, 0.2)
        out.append((cond, held | grip | fix))
    return out


def main() -> None:
    global CLOCK
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wall", action="store_true", help="wall-clock instead of CPU time")
    ap.add_argument("--quick", action="store_true", help="a tenth of the checks")
    args = ap.parse_args()
    if args.wall:
        CLOCK = time.perf_counter
    div = 10 if args.quick else 1
    rng = np.random.default_rng(2024)
    mates = {
        "round": mated_pose("peg_in_block_hole"),
        "rect": [
            _rect_mate((0.028, 0.018), (0.031, 0.021), 0.0),
            _rect_mate((0.018, 0.018), (0.020, 0.020), math.pi / 2),
        ],
    }
    # timing
    per_kind: dict[str, list[float]] = {k: [] for k in KINDS}
    for _ in range(max(10, 100 // div)):
        for k in KINDS:
            cond, kinds = make_condition(k, rng, mates)
            per_kind[k].append(time_check(cond, make_box(rng, kinds, k)))
    all_t = [t for v in per_kind.values() for t in v]
    print(
        "check µs p50 by condition:",
        json.dumps({k: round(statistics.median(v), 1) for k, v in per_kind.items()}),
    )
    print(
        "check µs p90 by condition:",
        json.dumps({k: round(float(np.percentile(v, 90)), 1) for k, v in per_kind.items()}),
    )
    prop = [time_check(c, b) for c, b in propagated_cases(rng, max(10, 100 // div))]
    print(f"check µs p50 on propagated boxes (pickup, fixture): {statistics.median(prop):.1f}")
    # soundness over sampled checks
    n_checks, n_sound = 0, 0
    t0 = time.perf_counter()
    builders: list[tuple[str, Callable[[], tuple[Condition, tuple]]]] = [
        (k, lambda k=k: make_condition(k, rng, mates)) for k in KINDS
    ]
    while n_checks < 10_000 // div:
        for k, build in builders:
            cond, kinds = build()
            for _ in range(5):
                n_sound += sound(cond, make_box(rng, kinds, k), rng)
                n_checks += 1
    print(f"sampled checks: {n_checks}, sound: {n_sound} ({time.perf_counter() - t0:.1f} s)")
    # tightness
    gaps = []
    for _ in range(max(4, 100 // div)):
        for k in KINDS:
            cond, kinds = make_condition(k, rng, mates)
            gaps.append(gap_pct(cond, make_box(rng, kinds, k)))
    g = np.concatenate(gaps)
    print(
        f"bound gap %: median {np.median(g):.5f}, p90 {np.percentile(g, 90):.5f}, "
        f"max {np.max(g):.4f} over {g.size} expressions"
    )
    print(
        json.dumps(
            {
                "check_us_p50": round(statistics.median(all_t), 1),
                "bounds_sound_rate": n_sound / n_checks,
                "bounds_gap_median_pct": round(float(np.median(g)), 6),
            }
        )
    )


if __name__ == "__main__":
    main()
