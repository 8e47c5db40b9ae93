"""Benchmark of general execution (issue 10): every shipped scenario, random throws, vision.

For every scenario ``iras run --list`` names, ``--trials`` random throws (seeds from
``--seed``, default 200 throws from seed 10,000: not the seeds the tests use) with the vision
sensor, through ``iras batch``'s engine (the task plan computed once, ``--jobs`` workers).

Figures (the last stdout line is one JSON object with exactly these names):

* ``goals``: ``{scenario: {"trials", "success_rate", "episode_ms_p50"}}`` (success judged by the
  simulator's goal checks and episode checks, not by execution);
* ``min_success_rate``: the lowest success rate over the scenarios (goal >= 0.99);
* ``kpeg_ms_p50``: ``{"1": ms, ..., "4": ms}``, the median episode of ``kpeg_k`` for k = 1..4,
  and ``kpeg_4_over_1`` their ratio (goal: k = 4 under 4x the k = 1 time);
* ``failures``: per scenario, the reasons of the failed episodes (first 5) with their seeds.

Usage: ``.venv/bin/python benchmarks/bench_goals.py [--trials N] [--seed S] [--jobs K]
[--sensor vision|truth] [--scenarios a,b,...]``.
"""

from __future__ import annotations

import argparse
import json
import sys

from iras.commands.batch import run_batch
from iras.harness.scenario import scenario_names


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200, help="throws per scenario")
    ap.add_argument("--seed", type=int, default=10_000, help="first seed")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument("--sensor", choices=("vision", "truth"), default="vision")
    ap.add_argument("--scenarios", default="", help="comma-separated subset (default: all)")
    args = ap.parse_args()
    names = [s for s in args.scenarios.split(",") if s] or scenario_names()
    goals: dict[str, dict] = {}
    failures: dict[str, list] = {}
    for name in names:
        s = run_batch(
            args.trials,
            seed=args.seed,
            jobs=args.jobs,
            scenario=name,
            sensor=args.sensor,
            progress=False,
        )
        goals[name] = {
            "trials": s["trials"],
            "success_rate": s["success_rate"],
            "episode_ms_p50": s["episode_ms"]["p50"],
        }
        bad = [r for r in s["rows"] if not r["success"]]
        failures[name] = [{"seed": r["seed"], "reason": r["reason"][:200]} for r in bad[:5]]
        print(f"{name}: {goals[name]}", file=sys.stderr, flush=True)
    kpeg = {
        str(k): goals[f"kpeg_{k}"]["episode_ms_p50"] for k in range(1, 5) if f"kpeg_{k}" in goals
    }
    out = {
        "goals": goals,
        "min_success_rate": min(g["success_rate"] for g in goals.values()),
        "kpeg_ms_p50": kpeg,
        "kpeg_4_over_1": round(kpeg["4"] / kpeg["1"], 3) if "1" in kpeg and "4" in kpeg else None,
        "sensor": args.sensor,
        "failures": failures,
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
