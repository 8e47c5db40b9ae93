"""Benchmark of the task planner (issue 5).

Figures (the last stdout line is one JSON object):

- ``plan_cold_ms``: the paper's goal planned in a fresh process (engine start, Prolog loading,
  geometric predicates computed, search), without the plan cache;
- ``plan_warm_ms``: the same goal planned again in the same process, without the plan cache
  (median of repeats; the geometric results are remembered by the process);
- ``nodes_expanded``: search nodes expanded for the paper's goal;
- ``plan_ms_k1`` .. ``plan_ms_k6``: the k-peg goals (warm, no plan cache, median), our partial
  order plan;
- ``upf_ms_k1`` .. ``upf_ms_k6``: the same k-peg family as ground STRIPS PDDL solved by
  unified-planning with pyperplan (median of ``solve``; a total order), measured in the same run.

Run: ``.venv/bin/python benchmarks/bench_planner.py`` (needs the ``bench`` extra for the UPF
figures: ``.venv/bin/pip install -e '.[bench]'``).
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
REPEATS = 7

COLD = """
import time, json
t = time.perf_counter()
from iras.planning import plan_goal
plan, info = plan_goal("paper", use_cache=False)
print(json.dumps({"ms": (time.perf_counter() - t) * 1000, "actions": len(plan.actions)}))
"""


def cold_ms() -> float:
    out = subprocess.run(
        [sys.executable, "-c", COLD], cwd=REPO, capture_output=True, text=True, check=True
    )
    return float(json.loads(out.stdout.strip().splitlines()[-1])["ms"])


def ours(goal: str) -> tuple[float, int]:
    from iras.planning import plan_goal

    plan_goal(goal, use_cache=False)  # warm the geometric predicates of its parts
    times = []
    for _ in range(REPEATS):
        t = time.perf_counter()
        plan, _ = plan_goal(goal, use_cache=False)
        times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times), int(plan.stats["nodes_expanded"])


# -- the k-peg family as ground PDDL -------------------------------------------------------------


def kpeg_pddl(k: int) -> tuple[str, str]:
    """Ground STRIPS domain and problem: one block fixtured in the clamp, k pegs mated into it.

    The same physics as iras/logic/prolog/actions.pl without label sets: locate, pickup, putdown (regrasp
    area, two slots), fixture, unfixture, assemble, each action grounded per part.
    """
    parts = ["block"] + [f"peg{i}" for i in range(1, k + 1)]
    slots = ["s1", "s2"]
    preds = ["gripper_open", "available_clamp", "fixtured_block"]
    preds += [f"{w}_{p}" for p in parts for w in ("loose", "located", "holding")]
    preds += [f"slot_free_{s}" for s in slots]
    preds += [f"assembled_{p}" for p in parts[1:]]
    acts = []

    def act(name, pre, add, dele):
        eff = " ".join([f"({a})" for a in add] + [f"(not ({d}))" for d in dele])
        acts.append(
            f"(:action {name} :parameters () :precondition (and "
            + " ".join(f"({p})" for p in pre)
            + f") :effect (and {eff}))"
        )

    for p in parts:
        act(f"locate_{p}", [], [f"located_{p}"], [])
        act(
            f"pickup_{p}",
            ["gripper_open", f"loose_{p}", f"located_{p}"],
            [f"holding_{p}"],
            ["gripper_open", f"loose_{p}", f"located_{p}"],
        )
        for s in slots:
            act(
                f"putdown_{p}_{s}",
                [f"holding_{p}", f"slot_free_{s}"],
                [f"loose_{p}", f"located_{p}", "gripper_open"],
                [f"holding_{p}", f"slot_free_{s}"],
            )
    act(
        "fixture_block",
        ["available_clamp", "holding_block"],
        ["fixtured_block", "gripper_open"],
        ["holding_block", "available_clamp"],
    )
    act(
        "unfixture_block",
        ["fixtured_block", "gripper_open"],
        ["holding_block", "available_clamp"],
        ["fixtured_block", "gripper_open"],
    )
    for p in parts[1:]:
        act(
            f"assemble_{p}",
            ["fixtured_block", f"holding_{p}"],
            [f"assembled_{p}", "gripper_open"],
            [f"holding_{p}"],
        )
    domain = (
        "(define (domain kpeg) (:requirements :strips) (:predicates "
        + " ".join(f"({p})" for p in preds)
        + ") "
        + " ".join(acts)
        + ")"
    )
    init = (
        ["gripper_open", "available_clamp"]
        + [f"loose_{p}" for p in parts]
        + [f"slot_free_{s}" for s in slots]
    )
    goal = [f"assembled_{p}" for p in parts[1:]]
    problem = (
        f"(define (problem kpeg{k}) (:domain kpeg) (:init "
        + " ".join(f"({f})" for f in init)
        + ") (:goal (and "
        + " ".join(f"({g})" for g in goal)
        + ")))"
    )
    return domain, problem


def upf(k: int) -> float | None:
    try:
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import OneshotPlanner, get_environment
    except ImportError:
        return None
    import tempfile

    get_environment().credits_stream = None
    domain, problem = kpeg_pddl(k)
    with tempfile.TemporaryDirectory() as d:
        dp, pp = Path(d) / "domain.pddl", Path(d) / "problem.pddl"
        dp.write_text(domain)
        pp.write_text(problem)
        prob = PDDLReader().parse_problem(str(dp), str(pp))
    times = []
    with OneshotPlanner(name="pyperplan") as planner:
        for _ in range(3):
            t = time.perf_counter()
            res = planner.solve(prob)
            times.append((time.perf_counter() - t) * 1000)
            if res.plan is None:
                raise RuntimeError(f"pyperplan found no plan for k={k}: {res.status}")
            assert len(res.plan.actions) == 3 + 3 * k, res.plan
    return statistics.median(times)


def main() -> None:
    out: dict[str, float | int | None] = {"plan_cold_ms": round(cold_ms(), 1)}
    warm, nodes = ours("paper")
    out["plan_warm_ms"] = round(warm, 2)
    out["nodes_expanded"] = nodes
    for k in range(1, 7):
        ms, _ = ours(f"kpeg_{k}")
        out[f"plan_ms_k{k}"] = round(ms, 2)
    for k in range(1, 7):
        ms = upf(k)
        out[f"upf_ms_k{k}"] = None if ms is None else round(ms, 2)
    for key, value in out.items():
        print(f"{key:>16}: {value}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
