"""Benchmark of the geometry layer (issue 3): fixture pose solver, stable poses, G*.

Run: ``.venv/bin/python benchmarks/bench_geometry.py``. The last stdout line is one JSON
object with

- ``fixture_pose_us``: median CPU time of one full
  :func:`iras.geometry.fixture_pose.solve_fixture_pose` (rotation of Sec. V with Brent's
  method, translation, width, penetration and table checks; the solver memoizes nothing)
  for the block in the clamp with the pairs of ``iras/logic/prolog/goals.pl``, each call from another
  random initial orientation R_0 (goal ≤ 100). An earlier line gives the rotation alone
  and the cached lookup the planner uses (:func:`fixture_pose_for`, an ``lru_cache``);
- ``stable_poses_ms``: :func:`stable_pose_classes` from a loaded part with its caches cleared
  (trimesh's stable poses, symmetries, naming), the slower part;
- ``gstar_build_ms``: G* built cold (no G* cache; stable poses and grasps recomputed), the
  slower part (goal ≤ 2000);
- ``gstar_load_ms``: G* loaded from the disk cache in a fresh process (key + unpickle,
  module imports excluded), median of 3 processes, the slower part (goal ≤ 50);
- ``gstar_path_us``: median :meth:`GStar.regrasp_path` between random vertices (start a
  vertex, goal another vertex's placement), block (goal ≤ 100).

Earlier lines give the per-part figures and the regrasp histogram of random throws (class by
probability, yaw uniform) before the block can be picked with a grasp that permits the
fixture and the peg with one that permits the mate (also drawn to
``out/regrasp_histogram.png`` when matplotlib is installed). The G* cache goes to a temporary
``IRAS_CACHE_DIR`` so builds are cold. The µs figures are CPU time (``time.process_time``;
the machine may be shared), ``--wall`` switches them to wall-clock time.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PARTS = ("block", "peg")
FIXTURE_PAIRS = (("bottom", "base"), ("yneg", "fixed_jaw"))


def _clear_geometry_caches() -> None:
    """Clear the in-process caches of stable poses and grasps (every lru_cache of those
    modules), so the next call recomputes them."""
    import importlib

    for mod in ("iras.geometry.stable_poses", "iras.geometry.grasps"):
        m = importlib.import_module(mod)
        for obj in vars(m).values():
            if callable(getattr(obj, "cache_clear", None)):
                obj.cache_clear()


#: Clock of the µs figures: CPU time by default (``--wall``: ``time.perf_counter``).
CLOCK = time.process_time


def _median_per_call(calls, batch: int = 20) -> float:
    """Median over batches of ``batch`` calls of the time per call (µs)."""
    per = []
    for k in range(0, len(calls) - batch + 1, batch):
        chunk = calls[k : k + batch]
        t = CLOCK()
        for f in chunk:
            f()
        per.append((CLOCK() - t) / batch)
    return statistics.median(per) * 1e6


def bench_fixture_pose(n: int = 2000) -> dict[str, float]:
    """Full solve, rotation alone and the planner's cached lookup (µs per call)."""
    from scipy.spatial.transform import Rotation

    from iras.geometry import fixture_pose_for, load_cell, load_part
    from iras.geometry.fixture_pose import fixture_rotation, solve_fixture_pose

    part = load_part("block")
    fixture = load_cell().fixture("clamp")
    R0s = Rotation.random(n, random_state=1).as_matrix()
    xi = [part.face(a).normal for a, _ in FIXTURE_PAIRS]
    eta = [fixture.model.face(b).normal for _, b in FIXTURE_PAIRS]
    for R0 in R0s[:50]:  # warm up imports and the per-model arrays (collider, bounds)
        solve_fixture_pose(part, fixture, FIXTURE_PAIRS, R0)
    full = [functools.partial(solve_fixture_pose, part, fixture, FIXTURE_PAIRS, R0) for R0 in R0s]
    rot = [functools.partial(fixture_rotation, [R0 @ v for v in xi], eta) for R0 in R0s]
    cached = [functools.partial(fixture_pose_for, "block", "clamp", FIXTURE_PAIRS)] * n
    return {
        "full": _median_per_call(full),
        "rotation": _median_per_call(rot),
        "cached": _median_per_call(cached),
    }


def bench_stable_poses() -> dict[str, float]:
    from iras.geometry import load_part, stable_pose_classes

    out = {}
    for name in PARTS:
        part = load_part(name)
        times = []
        for _ in range(3):
            _clear_geometry_caches()
            t = time.perf_counter()
            stable_pose_classes(part)
            times.append(time.perf_counter() - t)
        out[name] = min(times) * 1e3
    return out


def bench_build() -> dict[str, float]:
    from iras.geometry import gstar, load_part

    out = {}
    for name in PARTS:
        part = load_part(name)
        _clear_geometry_caches()
        gstar.clear_memory_cache()
        t = time.perf_counter()
        gstar.load_gstar(part)  # nothing on disk yet: builds and stores
        out[name] = (time.perf_counter() - t) * 1e3
    return out


_LOAD_SNIPPET = """
import json, sys, time
from iras.geometry import gstar
t = time.perf_counter()
g = gstar.load_gstar(sys.argv[1])
dt = time.perf_counter() - t
print(json.dumps({"ms": dt * 1e3, "vertices": g.n_vertices}))
"""


def bench_load() -> dict[str, float]:
    out = {}
    for name in PARTS:
        runs = []
        for _ in range(3):
            res = subprocess.run(
                [sys.executable, "-c", _LOAD_SNIPPET, name],
                check=True,
                capture_output=True,
                text=True,
                cwd=ROOT,
                env=os.environ,
            )
            runs.append(json.loads(res.stdout.strip().splitlines()[-1])["ms"])
        out[name] = statistics.median(runs)
    return out


def bench_path(n: int = 3000) -> float:
    from iras.geometry import gstar

    g = gstar.load_gstar("block")
    rng = np.random.default_rng(5)
    pairs = rng.integers(g.n_vertices, size=(n, 2))
    times = []
    for u, v in pairs:
        goal = g.placement(int(v))
        t = CLOCK()
        g.regrasp_path(int(u), goal)
        times.append(CLOCK() - t)
    return statistics.median(times) * 1e6


def regrasp_histograms(n: int = 20000) -> dict[str, dict]:
    from iras.geometry import gstar
    from iras.geometry.grasp_sets import fixture_grasps, mate_grasps

    goals = {
        "block": {g.id for g in fixture_grasps("block", "clamp", FIXTURE_PAIRS)},
        "peg": {g.id for g in mate_grasps("peg", "peg_in_block_hole", "clamp", FIXTURE_PAIRS)},
    }
    out = {}
    for name, goal in goals.items():
        a = gstar.regrasp_analysis(gstar.load_gstar(name), goal, n_throws=n, seed=0)
        out[name] = a
    return out


def save_histogram_figure(analyses: dict, path: Path) -> bool:
    """Bar chart of the regrasp histograms (one group per part) as a PNG; False when
    matplotlib is not installed."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    counts = sorted({k for a in analyses.values() for k in a.histogram if k is not None})
    fig, ax = plt.subplots(figsize=(5.0, 3.2), dpi=120)
    width = 0.8 / max(1, len(analyses))
    for i, (name, a) in enumerate(analyses.items()):
        frac = [a.histogram.get(k, 0) / a.n_throws * 100 for k in counts]
        xs = [k + (i - (len(analyses) - 1) / 2) * width for k in counts]
        ax.bar(xs, frac, width, label=f"{name} ({a.n_throws} throws)")
    ax.set_xticks(counts)
    ax.set_xlabel("regrasps before the pickup the next action needs")
    ax.set_ylabel("throws (%)")
    ax.set_title("G*: block into the clamp, peg into the hole")
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return True


def _bar(frac: float, width: int = 40) -> str:
    return "#" * round(frac * width)


def main() -> None:
    global CLOCK
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wall", action="store_true", help="wall-clock times instead of CPU time")
    if ap.parse_args().wall:
        CLOCK = time.perf_counter
    with tempfile.TemporaryDirectory(prefix="iras-bench-gstar-") as tmp:
        os.environ["IRAS_CACHE_DIR"] = tmp
        ref = _median_per_call([functools.partial(sum, range(1000))] * 2000)
        print(f"machine reference: sum(range(1000)) takes {ref:.1f} us (the same clock)")
        fp = bench_fixture_pose()
        fixture_us = fp["full"]
        print(
            f"fixture pose ({'wall' if CLOCK is time.perf_counter else 'CPU'} time): "
            f"{fixture_us:.1f} us per full solve (nothing memoized), {fp['rotation']:.1f} us "
            f"for the rotation R = R2 R1 alone, {fp['cached']:.2f} us for the cached lookup "
            "fixture_pose_for"
        )
        stable = bench_stable_poses()
        print("stable poses ms:", json.dumps({k: round(v, 2) for k, v in stable.items()}))
        build = bench_build()
        print("G* cold build ms:", json.dumps({k: round(v, 1) for k, v in build.items()}))
        load = bench_load()
        print("G* load ms (fresh process):", json.dumps({k: round(v, 2) for k, v in load.items()}))
        path_us = bench_path()
        print(f"G* regrasp path: {path_us:.1f} us median (block, random vertex pairs)")
        analyses = regrasp_histograms()
        for name, a in analyses.items():
            what = "fixture (clamp)" if name == "block" else "mate (peg in block hole)"
            print(
                f"regrasps before a {name} pickup that permits the {what}, "
                f"{a.n_throws} random throws:"
            )
            for k, c in a.histogram.items():
                label = "impossible" if k is None else f"{k} regrasp{'s' * (k != 1)}"
                frac = c / a.n_throws
                print(f"  {label:>12}: {c:6d} ({frac * 100:5.1f} %) {_bar(frac)}")
            print("  by class:", json.dumps(a.by_class))
        png = ROOT / "out" / "regrasp_histogram.png"
        if save_histogram_figure(analyses, png):
            print(f"figure: {png.relative_to(ROOT)}")
        figures = {
            "fixture_pose_us": round(fixture_us, 2),
            "stable_poses_ms": round(max(stable.values()), 2),
            "gstar_build_ms": round(max(build.values()), 1),
            "gstar_load_ms": round(max(load.values()), 3),
            "gstar_path_us": round(path_us, 2),
        }
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
