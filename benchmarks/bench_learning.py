"""Benchmark of learning goals from demonstrations (issue 13).

**Demonstrations**: ``--demos`` synthetic demonstrations (:func:`iras.learning.synthetic.
make_demonstration`, the documented noise levels of ``NoiseLevels()``), round-robin over every
shipped scenario (``iras run --list``), seeds from ``--seed`` (default 100000; the tests use
seeds below 10000). Each is written as an ``iras-demo/1`` file, read back (``validate``) and
learned (``learn``), as ``iras learn`` does.

**Figures** (the last stdout line is one JSON object):

- ``goal_exact_rate``: learned goal equal to the scenario's goal (``normalized_goal``: variables
  numbered, the assembly names replaced, fluents sorted), over all demonstrations;
- ``mate_error_mm_p99``, ``mate_error_deg_p99``: the error of the unsnapped estimate of each
  mate against the demonstration's truth: the peg's base point relative to the hole's entry
  point (world, at the release: ``|(p_est - h_est) - (p_true - h_true)|``) and the peg axis's
  tilt (the estimated peg axis turned by the rotation that takes the estimated hole axis onto
  the true one, against the true peg axis);
- ``mate_offset_mm_p99``, ``mate_offset_deg_p99``: the unsnapped estimate against the mate it
  snapped to (what ``iras learn`` reports: includes how far off the hole's axis the
  demonstrator left the peg, and the block's gap to the fixed jaw);
- ``learn_ms_p50`` (and ``learn_ms_p99``): validate + learn per demonstration;
- ``learned_goal_assembled_rate``: for the first ``--episodes`` demonstrations (default all),
  the learned goal planned (``plan_goal``, cached) and executed by the episode runner on a new
  throw (seed + 500000) with the scenario's parts, judged by the simulator; a failed episode is
  run again with the scenario's own goal on the same throw
  (``failed_episodes_also_failing_with_scenario_goal``: execution's failures, not the goal's);
- per scenario counts, the first failures, ``wall_s``.

Usage: ``.venv/bin/python benchmarks/bench_learning.py [--demos 500] [--episodes N]
[--seed 100000] [--sensor truth|vision] [--scenarios a,b]``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The least rotation taking unit ``a`` onto unit ``b``."""
    v = np.cross(a, b)
    c = float(a @ b)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def truth_error(est: dict, true: dict) -> tuple[float, float]:
    """(m, rad) of the estimate's peg point and axis relative to its hole, against the truth."""
    pe, he = np.asarray(est["peg_point"]), np.asarray(est["hole_point"])
    pt, ht = np.asarray(true["peg_point"]), np.asarray(true["hole_point"])
    pos = float(np.linalg.norm((pe - he) - (pt - ht)))
    R = _rotation_between(np.asarray(est["hole_axis"]), np.asarray(true["hole_axis"]))
    a = R @ np.asarray(est["peg_axis"])
    ang = math.acos(float(np.clip(a @ np.asarray(true["peg_axis"]), -1.0, 1.0)))
    return pos, ang


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--demos", type=int, default=500)
    ap.add_argument("--episodes", type=int, default=None, help="episodes (default: --demos)")
    ap.add_argument("--seed", type=int, default=100000)
    ap.add_argument("--sensor", choices=("truth", "vision"), default="truth")
    ap.add_argument("--scenarios", default=None, help="comma-separated (default: all shipped)")
    args = ap.parse_args(argv)

    from iras.harness.episode import EpisodeRunner
    from iras.harness.scenario import list_scenarios, load_scenario
    from iras.learning.demo_format import validate, write
    from iras.learning.errors import LearnError
    from iras.learning.goal_term import normalized_goal
    from iras.learning.learner import learn
    from iras.learning.synthetic import make_demonstration

    t_wall = time.perf_counter()
    names = args.scenarios.split(",") if args.scenarios else [r["name"] for r in list_scenarios()]
    scen = {n: load_scenario(n) for n in names}
    want = {n: normalized_goal(s.goal) for n, s in scen.items()}
    episodes = args.demos if args.episodes is None else args.episodes
    exact = 0
    errs_mm, errs_deg, offs_mm, offs_deg, learn_ms = [], [], [], [], []
    per: dict[str, dict[str, int]] = {
        n: {"demos": 0, "exact": 0, "assembled": 0, "episodes": 0} for n in names
    }
    failures: list[str] = []
    runners: dict[tuple[str, str], EpisodeRunner] = {}
    assembled = ran = failed_also = 0
    base_runners: dict[str, EpisodeRunner] = {}
    tmp = Path(tempfile.mkdtemp(prefix="bench_learning_"))
    for k in range(args.demos):
        name = names[k % len(names)]
        seed = args.seed + k
        demo, info = make_demonstration(scen[name], seed)
        path = tmp / "demo.jsonl"
        write(demo, path)
        per[name]["demos"] += 1
        t0 = time.perf_counter()
        try:
            learned = learn(validate(path))
        except LearnError as exc:
            learn_ms.append((time.perf_counter() - t0) * 1e3)
            failures.append(f"{name} seed {seed}: {exc}")
            continue
        learn_ms.append((time.perf_counter() - t0) * 1e3)
        ok = normalized_goal(learned.text) == want[name]
        exact += ok
        per[name]["exact"] += ok
        if not ok and len(failures) < 20:
            failures.append(f"{name} seed {seed}: learned {learned.text!r}")
        truth = {t["held"]: t for t in info["truth"]}
        for m in learned.mates:
            offs_mm.append(m["error_mm"])
            offs_deg.append(m["error_deg"])
            if m["held"] in truth:
                pos, ang = truth_error(m["world"], truth[m["held"]])
                errs_mm.append(pos * 1e3)
                errs_deg.append(math.degrees(ang))
        if k < episodes:
            key = (name, learned.text)
            runner = runners.get(key)
            if runner is None:
                runner = runners[key] = EpisodeRunner(
                    scen[name].with_overrides(goal=learned.text), sensor=args.sensor
                )
            res = runner.run(seed + 500000)
            ran += 1
            per[name]["episodes"] += 1
            assembled += bool(res.success)
            per[name]["assembled"] += bool(res.success)
            if not res.success:
                # the same throw with the scenario's own goal: a failure of execution, not of
                # the learned goal, when that fails too
                base = base_runners.get(name)
                if base is None:
                    base = base_runners[name] = EpisodeRunner(scen[name], sensor=args.sensor)
                also = not base.run(seed + 500000).success
                failed_also += also
                if len(failures) < 20:
                    failures.append(
                        f"{name} seed {seed} episode {seed + 500000}: {res.reason}"
                        f" (the scenario's own goal on this throw: {'fails too' if also else 'assembles'})"
                    )
        if (k + 1) % 25 == 0:
            print(
                f"{k + 1} demonstrations: {exact} exact, {assembled} of {ran} assembled",
                file=sys.stderr,
            )

    def pct(x, q):
        return round(float(np.percentile(x, q)), 4) if len(x) else None

    out = {
        "demos": args.demos,
        "scenarios": names,
        "seed": args.seed,
        "goal_exact_rate": round(exact / max(1, args.demos), 4),
        "mate_error_mm_p99": pct(errs_mm, 99),
        "mate_error_deg_p99": pct(errs_deg, 99),
        "mate_error_mm_max": round(max(errs_mm), 4) if errs_mm else None,
        "mate_offset_mm_p99": pct(offs_mm, 99),
        "mate_offset_deg_p99": pct(offs_deg, 99),
        "mates": len(errs_mm),
        "learn_ms_p50": pct(learn_ms, 50),
        "learn_ms_p99": pct(learn_ms, 99),
        "episodes": ran,
        "sensor": args.sensor,
        "learned_goal_assembled_rate": round(assembled / ran, 4) if ran else None,
        "failed_episodes_also_failing_with_scenario_goal": failed_also,
        "per_scenario": per,
        "failures": failures[:10],
        "wall_s": round(time.perf_counter() - t_wall, 1),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
