"""Benchmark of whole assembly episodes (issue 6).

Figures (the last stdout line is one JSON object with exactly these names):

* ``success_rate``: share of the throws (seeds 0 .. trials-1, default 1,000) that assembled,
  judged by the simulator's own checks;
* ``failing_checks``: episodes whose simulator checks (``violations()``) found a problem;
* ``regrasp_histogram``: how many parts needed 0, 1, 2, ... regrasps;
* ``episode_ms_p50``: median wall time of one episode (warm, one process, sense + plan +
  execute + the simulator's checks), over the first ``--timing-trials`` seeds;
* ``recovered_rate``: with faults at 10 % of each kind (slip, bump, jam), the share of the
  episodes in which a fault was injected that still assembled;
* ``batch_episodes_per_s``: throughput of ``iras batch --jobs 2``.

Usage: ``.venv/bin/python benchmarks/bench_episode.py [--trials N] [--fault-trials N]
[--timing-trials N] [--batch-trials N]``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from iras.commands.batch import run_batch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000, help="throws for success_rate")
    ap.add_argument(
        "--fault-trials", type=int, default=None, help="throws with faults (default: --trials)"
    )
    ap.add_argument("--timing-trials", type=int, default=30, help="episodes timed warm")
    ap.add_argument("--batch-trials", type=int, default=40, help="episodes of the --jobs 2 run")
    ap.add_argument("--jobs", type=int, default=2, help="workers for the success runs")
    args = ap.parse_args()
    fault_trials = args.fault_trials if args.fault_trials is not None else args.trials

    # warm timing in one process
    from iras.harness.episode import EpisodeRunner

    runner = EpisodeRunner("peg_in_block_clamp", sensor="truth")
    runner.run(10_000)  # warm-up: caches of reach sets, G*, the engine
    ms, split = [], []
    for s in range(args.timing_trials):
        res = runner.run(s)
        ms.append(res.timings_ms["total"])
        split.append(res.timings_ms["total"] - res.timings_ms.get("simulator_checks", 0.0))
    p50 = float(np.percentile(ms, 50))
    print(
        f"warm episode ms p50 {p50:.1f} (of which without the simulator's checks "
        f"{float(np.percentile(split, 50)):.1f})"
    )

    clean = run_batch(args.trials, 0, args.jobs, "", progress=False)
    print(
        f"clean: success {clean['success_rate']:.4f}, failures {clean['failures']}, "
        f"failed seeds {clean['failed_seeds'][:20]}"
    )
    faulty = run_batch(fault_trials, 0, args.jobs, "slip=0.1,bump=0.1,jam=0.1", progress=False)
    print(
        f"faults 10 %: success {faulty['success_rate']:.4f}, faulted episodes "
        f"{faulty['faulted_episodes']}, recovered {faulty['recovered_rate']}, failures "
        f"{faulty['failures']}"
    )
    t0 = time.perf_counter()
    b = run_batch(args.batch_trials, 0, 2, "", progress=False)
    eps = args.batch_trials / (time.perf_counter() - t0)
    print(
        f"batch --jobs 2: {b['episodes_per_s']} episodes/s in the pool "
        f"({eps:.3f} including start-up)"
    )
    out = {
        "success_rate": round(clean["success_rate"], 4),
        "failing_checks": int(clean["failing_checks"]),
        "regrasp_histogram": clean["regrasp_histogram"],
        "episode_ms_p50": round(p50, 1),
        "recovered_rate": (
            round(faulty["recovered_rate"], 4) if faulty["recovered_rate"] is not None else None
        ),
        "batch_episodes_per_s": round(eps, 3),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
