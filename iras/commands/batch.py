"""``iras batch``: many episodes in worker processes, with a progress bar and a summary.

The task plan is computed once, in this process, and handed to every worker with the
scenario (its ``--goal`` and ``--rules`` applied); each worker loads the scenario's rule files,
builds its execution planner (and loads G*) once and runs its share of the throws.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import time
from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np

from iras.commands._output import emit_json, say
from iras.commands.run import (
    add_noise_arguments,
    add_scenario_arguments,
    noise_from_args,
    scenario_from_args,
)
from iras.errors import InvalidValue, IrasError

HELP = (
    "run many assembly episodes (seeds S .. S+N-1) in worker processes and summarize "
    "success, failure reasons, regrasps and timings"
)

_runner = None

#: the largest --trials accepted (a million episodes is days of work on one core)
MAX_TRIALS = 1_000_000
#: the largest --jobs accepted (worker processes)
MAX_JOBS = 64


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--trials", type=int, required=True, help="number of episodes")
    parser.add_argument("--seed", type=int, default=0, help="first seed")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    parser.add_argument(
        "--faults", default="", metavar="SPEC", help="fault rates, e.g. slip=0.1,bump=0.1,jam=0.1"
    )
    add_scenario_arguments(parser)
    parser.add_argument(
        "--sensor",
        choices=("truth", "vision"),
        default="truth",
        help="truth (default: the simulator's truth with the scenario's "
        "noise, fast) or vision (the 2-D vision module)",
    )
    add_noise_arguments(parser)


class WorkerStartFailed(IrasError):
    """A batch worker could not set itself up (a part it cannot load, a cache it cannot
    write, a bad noise setting): the batch ends with the worker's message, and the pool
    never starts the worker again and again."""

    exit_code = 2


#: Why this worker could not set itself up (None: it could).
_init_error: str | None = None


def _init(
    scenario,
    sensor: str,
    plan_dict: dict,
    data_folders: tuple = (),
    noise=None,
    uncertainty: bool = True,
) -> None:
    """Set up a worker: ``scenario`` is the parent's :class:`~iras.harness.scenario.Scenario`
    (overrides applied); its rule files are loaded here too (a worker's Prolog starts
    without them). ``data_folders``: the parent's user data folders (a forkserver keeps the
    environment of its start, which may be another batch's). ``noise`` (a NoiseSpec; the
    scenario's when None) and ``uncertainty`` go to the :class:`EpisodeRunner`."""
    global _init_error
    try:
        _set_up(scenario, sensor, plan_dict, data_folders, noise, uncertainty)
    except Exception as exc:  # kept for the first task: an initializer that raises is respawned
        text = " ".join(str(exc).split())
        _init_error = f"{type(exc).__name__}: {text[:500]}"


def _set_up(scenario, sensor, plan_dict, data_folders, noise, uncertainty) -> None:
    global _runner
    from iras.datafolders import ENV, set_data_folders
    from iras.harness.episode import EpisodeRunner
    from iras.planning import Plan

    if data_folders:
        set_data_folders(list(data_folders))
    else:
        os.environ.pop(ENV, None)
    if scenario.rules:
        from iras.planning.planner import load_rules

        load_rules(scenario.rules)
    _runner = EpisodeRunner(
        scenario,
        sensor=sensor,
        plan=Plan.from_dict(plan_dict),
        noise=noise,
        uncertainty=uncertainty,
    )


def _one(job: tuple[int, str]) -> dict[str, Any]:
    from iras.sim.faults import parse_faults

    if _init_error is not None:
        raise WorkerStartFailed(f"a batch worker could not start: {_init_error}")
    seed, spec = job
    res = _runner.run(seed, parse_faults(spec))
    return summary_row(res)


def summary_row(res) -> dict[str, Any]:
    """The per-episode figures a batch keeps."""
    return {
        "seed": res.seed,
        "success": res.success,
        "reason": res.reason,
        "regrasps": dict(res.regrasps),
        "ms": res.timings_ms.get("total", 0.0),
        "faults": dict(res.faults.get("injected", {})),
        "recoveries": len(res.recoveries),
        "violations": len(res.violations),
        "sensing_requests": res.sensing_requests,
    }


def failure_kind(reason: str) -> str:
    """A short key for a failure reason (the text before the first colon or value)."""
    head = reason.split(":")[0].strip()
    if head == "episode check":
        return "episode check: " + reason.split(":")[1].strip().split(" ")[0]
    return head or "unknown"


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """success_rate, failures (counted by kind), regrasp_histogram, episode_ms percentiles."""
    n = len(rows)
    ok = sum(r["success"] for r in rows)
    failures = Counter(failure_kind(r["reason"]) for r in rows if not r["success"])
    hist: Counter = Counter()
    for r in rows:
        for _, k in r["regrasps"].items():
            hist[int(k)] += 1
    ms = np.array([r["ms"] for r in rows]) if rows else np.zeros(1)
    faulted = [r for r in rows if r["faults"]]
    return {
        "trials": n,
        "success_rate": ok / n if n else 0.0,
        "failures": dict(failures),
        "regrasp_histogram": {str(k): hist[k] for k in sorted(hist)},
        "episode_ms": {
            p: round(float(np.percentile(ms, q)), 1)
            for p, q in (("p50", 50), ("p90", 90), ("p99", 99))
        },
        "faulted_episodes": len(faulted),
        "recovered_rate": (sum(r["success"] for r in faulted) / len(faulted)) if faulted else None,
        "failing_checks": sum(1 for r in rows if r["violations"]),
        "failed_seeds": [r["seed"] for r in rows if not r["success"]][:50],
    }


def _bar(done: int, total: int, t0: float) -> None:
    width = 30
    k = int(width * done / max(total, 1))
    rate = done / max(time.perf_counter() - t0, 1e-9)
    sys.stderr.write(f"\r[{'#' * k}{'.' * (width - k)}] {done}/{total} {rate:.1f} ep/s")
    sys.stderr.flush()


def check_counts(trials: int, jobs: int, seed: int = 0) -> None:
    """Raise :class:`InvalidValue` (naming the flag and the limit) for counts out of range."""
    if not 1 <= trials <= MAX_TRIALS:
        raise InvalidValue("--trials", trials, f"must be between 1 and {MAX_TRIALS}")
    if not 1 <= jobs <= MAX_JOBS:
        raise InvalidValue("--jobs", jobs, f"must be between 1 and {MAX_JOBS}")
    if seed < 0:
        raise InvalidValue("--seed", seed, "must be >= 0")


def run_batch(
    trials: int,
    seed: int = 0,
    jobs: int = 1,
    faults: str = "",
    scenario="peg_in_block_clamp",
    sensor: str = "truth",
    progress: bool = True,
    goal: str | None = None,
    rules: Sequence[str] = (),
    noise=None,
    uncertainty: bool = True,
) -> dict[str, Any]:
    """Run the episodes and return the summary (see :func:`summarize`) with ``rows``.

    ``noise`` is the cell's declared accuracy (a NoiseSpec; the scenario's when None),
    ``uncertainty`` whether execution checks the actions' uncertainty; both reach every worker.

    ``scenario`` is a :class:`~iras.harness.scenario.Scenario` or a scenario name or file;
    ``goal`` and ``rules`` override it (:meth:`~iras.harness.scenario.Scenario.with_overrides`).

    Raises:
        InvalidValue: ``trials``, ``jobs`` or ``seed`` out of range (before any work).
    """
    from iras.datafolders import user_folders
    from iras.harness.scenario import load_scenario
    from iras.logic.engine import get_engine
    from iras.planning import plan_goal
    from iras.sim.faults import parse_faults

    check_counts(trials, jobs, seed)
    parse_faults(faults)  # bad input is reported before any worker starts
    get_engine()  # SetupError (no usable SWI-Prolog) too, with its message and exit 2
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    sc = sc.with_overrides(goal=goal, rules=rules)
    if noise is None:
        noise = sc.noise
    t_plan = time.perf_counter()
    plan, info = plan_goal(sc.goal, rules=sc.rules)
    plan_ms = (time.perf_counter() - t_plan) * 1e3
    if sensor == "vision":  # trained once here (first use), read from the cache by workers
        from iras.harness.vision import vision_for

        vision_for(
            sorted(set(dict(sc.parts).values())),
            progress=lambda line: print(line, file=sys.stderr, flush=True),
        )
    plan_dict = plan.to_dict()
    jobs_list = ((s, faults) for s in range(seed, seed + trials))  # seeds made lazily
    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    if jobs <= 1:
        _init(sc, sensor, plan_dict, (), noise, uncertainty)
        for j in jobs_list:
            rows.append(_one(j))
            if progress:
                _bar(len(rows), trials, t0)
    else:
        ctx = mp.get_context("forkserver" if sys.platform != "win32" else "spawn")
        with ctx.Pool(
            jobs,
            initializer=_init,
            initargs=(sc, sensor, plan_dict, user_folders(), noise, uncertainty),
        ) as pool:
            for r in pool.imap_unordered(_one, jobs_list, chunksize=1):
                rows.append(r)
                if progress:
                    _bar(len(rows), trials, t0)
    wall = time.perf_counter() - t0
    if progress:
        sys.stderr.write("\n")
    rows.sort(key=lambda r: r["seed"])
    out = summarize(rows)
    out.update(
        jobs=jobs,
        faults=parse_faults(faults).as_spec(),
        scenario=sc.name,
        goal=sc.goal,
        rules=list(sc.rules),
        sensor=sensor,
        noise=noise.spec(),
        uncertainty=bool(uncertainty),
        wall_s=round(wall, 2),
        episodes_per_s=round(trials / wall, 3) if wall > 0 else None,
        task_plan={
            "computed_once": True,
            "cache": info.cache,
            "ms": round(plan_ms, 1),
            "actions": len(plan.actions),
        },
        rows=rows,
    )
    return out


def run(args: argparse.Namespace) -> int:
    check_counts(args.trials, args.jobs, args.seed)
    jobs = min(args.jobs, os.cpu_count() or 1, args.trials) if args.jobs > 1 else 1
    sc = scenario_from_args(args)
    noise = noise_from_args(args, sc)
    out = run_batch(
        args.trials,
        args.seed,
        jobs,
        args.faults,
        sc,
        args.sensor,
        progress=True,
        noise=noise,
        uncertainty=args.uncertainty == "on",
    )
    if args.json:
        rows = out.pop("rows")
        out["failed"] = [r for r in rows if not r["success"]][:20]
        emit_json(out)
    else:
        tp = out["task_plan"]
        say(
            f"{out['trials']} episodes of {out['scenario']} (seeds {args.seed}.."
            f"{args.seed + args.trials - 1}), {jobs} worker(s), sensor {out['sensor']}, "
            f"faults {out['faults']}, noise {out['noise'] or 'none'}, uncertainty checks "
            f"{'on' if out['uncertainty'] else 'off'}"
        )
        if args.goal is not None or out["rules"]:
            rules = ", ".join(out["rules"]) if out["rules"] else "none"
            say(f"goal {out['goal']}; rules {rules}")
        say(
            f"task plan computed once ({tp['actions']} actions, {tp['cache']} cache, "
            f"{tp['ms']:.1f} ms) and reused by every episode"
        )
        say(
            f"success rate {out['success_rate']:.4f}; failing episode checks "
            f"{out['failing_checks']}"
        )
        if out["failures"]:
            say("failures: " + ", ".join(f"{k} x{v}" for k, v in out["failures"].items()))
        say(
            "regrasp histogram (parts needing k regrasps): "
            + ", ".join(f"{k}: {v}" for k, v in out["regrasp_histogram"].items())
        )
        e = out["episode_ms"]
        say(
            f"episode ms p50 {e['p50']}, p90 {e['p90']}, p99 {e['p99']}; "
            f"{out['episodes_per_s']} episodes/s over {out['wall_s']} s"
        )
        if out["recovered_rate"] is not None:
            say(
                f"episodes with an injected fault: {out['faulted_episodes']}, recovered "
                f"{out['recovered_rate']:.4f}"
            )
    return 0 if out["success_rate"] == 1.0 else 1
