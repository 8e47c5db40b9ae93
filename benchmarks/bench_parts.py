"""Benchmark of generated parts: a family of peg/hole pairs, each checked, planned, vision-trained
and assembled from random throws with the vision sensor.

**The family** (:data:`FAMILY`, made by :mod:`iras.geometry.partgen`): 26 pairs of a block with
one blind hole and a peg with a shaft that fits it (clearance 1 mm, a side for a rectangular
one; the hole 5 mm deeper than the shaft is long), varying

* the head: a box (``box_*``: the shipped peg's design, square, tall, flat, wide, thin and
  fat shafts) or a right regular n-gon prism, n = 3 .. 8 (``tri``, ``quad``, ``pent``,
  ``hex*``, ``hept``, ``oct*``), the n-gon's mesh built by ``partgen.ngon_peg_mesh``;
* the block: sizes and aspect ratios, a square top (a quarter-turn symmetric block), blocks
  too long (over 90 mm: the jaws' pre-grasp across it exceeds the gripper's 100 mm) or too wide
  (over 76 mm: the 80 mm clamp) for the clamp;
* the mate: a round shaft into a round hole, or (``rect_*``) a rectangular shaft into a
  rectangular pocket (square, or a quarter-turn mate);
* the files: inline meshes, parametric shapes and mesh-file parts (``*_mesh*``: both parts
  as binary STL files in millimetres beside their part files).

A block that fits the clamp gets the paper's goal (the block fixtured with ``bottom-base,
yneg-fixed_jaw``, the peg into its hole), any other the table goal (the block standing on its
bottom in the regrasp area, the peg into its hole). What the geometry alone says about some of
them (``regrasps`` below shows it per pose class): the odd-gon heads (``tri``, ``pent``,
``hept``) have no parallel sides, so no grasp of theirs serves the mate and the planner
refuses them; a hexagonal head lying on a side has its three face pairs at 30 degrees to the
vertical: on the 36 mm head (``hex``) the lower finger reaches below the table, so only its
shaft is picked up there, and the mate's grasps are picked up only from the peg standing on
its shaft tip (about 1 % of throws: ``iras cell --check`` warns, and the pair is refused at
layer ``geometry``); the 48 mm head (``hex_big_mesh``) is picked up by its tilted faces; the
flat head (``box_flat``) also rests tipped on its shoulder edge and shaft tip (pose classes on
convex-hull facets, p = 0.18 and 0.14, which vision trains with the fiducial of a tilted
face); the 130 mm block (``box_long_block``) is longer than the gripper camera sees whole at
some training offsets (those views are drawn again).

Measured (this machine, 50 throws per pair, seed 20000, 2 jobs, shared with other work: the
training times are about 2.5x a quiet machine's): ``pairs`` 26, ``pairs_ok`` 22 (every pair
not refused), ``min_success_rate`` 0.98 (``box_mesh_table``: one sensing failure), 21 pairs
at 1.0, ``train_s_per_part`` 29.9 (11.8 on a quieter run), refused: ``tri``, ``pent``,
``hept`` (plan: no grasp permits the mate), ``hex`` (geometry: 98.9 % of throws without a
regrasp chain); ``wall_s`` 4060.

**Per pair**, in a data folder of its own (``parts/``, ``scenarios/<pair>.json``): both part
files checked as ``iras cell --check FILE --json`` does (an error refuses the pair: layer
``check``), the goal planned (``iras.planning.plan_goal``; no plan refuses the pair: layer
``plan``, with the planner's reason), the vision exemplars of both parts trained
(``iras.harness.vision.vision_for``, one part at a time, timed: ``train_s``; a training error
is a failure of layer ``vision``, with no episodes), then ``iras batch --data DIR --scenario
PAIR --trials N --sensor vision --json --seed S --jobs K`` in a subprocess (a process per
pair: the batch's forkserver workers keep the environment, so the data folder, of the first
pool a process starts). The cache is a fresh temporary ``IRAS_CACHE_DIR`` unless ``--cache DIR``
(cold: honest training times; the batch reads the plan, G* and exemplars stored before it).

**Figures** (the last stdout line is one JSON object):

* ``pairs``: pairs run; ``pairs_ok``: pairs not refused whose success rate is at least 0.98;
* ``min_success_rate``: the lowest success rate over the pairs not refused (a pair whose
  vision could not be trained counts 0);
* ``train_s_per_part``: mean vision training time of a part trained in this run (s);
* ``refused``: ``[{name, layer, reason}]`` (check error; no plan and the planner's reason;
  layer ``geometry``: G* alone leaves more than 1 - 0.98 of the throws without a regrasp
  chain to a grasp that serves the goal, the warning of ``iras cell --check``);
* ``by_pair``: per pair ``name``, ``params`` (mm, degrees), ``goal`` (clamp or table),
  ``pose_classes`` (per part: class, probability, pickup grasps), ``warnings`` (of the check),
  ``regrasps`` (geometry only, G* without the arm's reach: per part and pose class the
  regrasps needed before a grasp that serves its action, null: no chain exists) and
  ``p_no_regrasp_path`` (the probability that a throw leaves a part in such a class),
  ``train_s`` (per part), ``vision_alike`` (pose classes of one part that the vision
  module's 2-D features cannot tell apart, with their distance), ``trials``,
  ``success_rate``, ``episode_ms_p50``, ``failures`` (the
  first 3: seed, layer (vision, execution, judge), reason), ``failure_kinds`` (counts);
* ``rect_pairs``: the pairs run with a rectangular shaft and pocket (the ``rect_peg`` /
  ``rect_hole`` mate kind);
* ``trials``, ``seed``, ``jobs``, ``wall_s``.

Usage: ``.venv/bin/python benchmarks/bench_parts.py [--trials 50] [--seed 20000] [--jobs 2]
[--pairs a,b] [--quick] [--cache DIR] [--keep DIR]``; ``--quick``: 5 pairs, 5 trials (a smoke
run); ``--keep DIR``: write the data folders into DIR and keep them.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from iras.geometry.partgen import PairSpec, fits_clamp, write_pair  # noqa: E402

P = PairSpec


def RS(wx_mm: float, wy_mm: float) -> tuple[float, float]:
    """A rect shaft's section from millimetres."""
    return (wx_mm / 1000, wy_mm / 1000)


#: The family (lengths in m): name, head sides (0: box), head size ((sx, sy) or (across
#: flats,)), head height, shaft radius, shaft length, block size; mesh_file for STL parts.
FAMILY: list[PairSpec] = [
    P("box_ref", 0, (0.045, 0.040), 0.030, 0.012, 0.025, (0.090, 0.045, 0.040)),
    P("box_square", 0, (0.036, 0.036), 0.030, 0.010, 0.022, (0.070, 0.050, 0.040)),
    P("box_tall", 0, (0.034, 0.032), 0.045, 0.008, 0.030, (0.080, 0.050, 0.050)),
    P("box_flat", 0, (0.050, 0.040), 0.020, 0.012, 0.020, (0.080, 0.060, 0.036)),
    P("box_thin", 0, (0.040, 0.034), 0.030, 0.005, 0.025, (0.060, 0.040, 0.040)),
    P("box_fat", 0, (0.056, 0.048), 0.044, 0.016, 0.035, (0.090, 0.070, 0.050)),
    P("box_long_block", 0, (0.045, 0.040), 0.030, 0.012, 0.025, (0.130, 0.060, 0.040)),
    P("box_wide_block", 0, (0.044, 0.038), 0.034, 0.011, 0.026, (0.080, 0.084, 0.040)),
    P("box_square_block", 0, (0.040, 0.036), 0.030, 0.010, 0.025, (0.060, 0.060, 0.050)),
    P("box_mesh", 0, (0.042, 0.038), 0.032, 0.011, 0.024, (0.084, 0.048, 0.042), True),
    P("box_mesh_table", 0, (0.048, 0.036), 0.034, 0.011, 0.026, (0.120, 0.056, 0.040), True),
    P("tri", 3, (0.040,), 0.034, 0.010, 0.025, (0.080, 0.050, 0.040)),
    P("quad", 4, (0.036,), 0.030, 0.010, 0.025, (0.080, 0.050, 0.040)),
    P("quad_mesh", 4, (0.040,), 0.034, 0.010, 0.025, (0.090, 0.055, 0.045), True),
    P("pent", 5, (0.040,), 0.034, 0.010, 0.025, (0.080, 0.050, 0.040)),
    P("hex", 6, (0.036,), 0.030, 0.008, 0.025, (0.080, 0.050, 0.040)),
    P("hex_big_mesh", 6, (0.048,), 0.045, 0.012, 0.025, (0.090, 0.060, 0.040), True),
    P("quad_table", 4, (0.044,), 0.036, 0.012, 0.026, (0.110, 0.066, 0.042)),
    P("hept", 7, (0.040,), 0.034, 0.010, 0.025, (0.080, 0.050, 0.040)),
    P("oct", 8, (0.040,), 0.032, 0.010, 0.025, (0.080, 0.050, 0.040)),
    P("oct_mesh_table", 8, (0.044,), 0.036, 0.012, 0.025, (0.120, 0.050, 0.040), True),
    P("oct_small", 8, (0.034,), 0.028, 0.007, 0.020, (0.060, 0.040, 0.036)),
    # rectangular shafts into rectangular pockets (clearance 1 mm a side)
    P("rect_ref", 0, (0.040, 0.036), 0.030, 0, 0.025, (0.090, 0.045, 0.040), rect_shaft=RS(20, 12)),
    P(
        "rect_square",
        0,
        (0.040, 0.040),
        0.032,
        0,
        0.024,
        (0.070, 0.050, 0.040),
        rect_shaft=RS(16, 16),
    ),
    P(
        "rect_table",
        0,
        (0.044, 0.038),
        0.034,
        0,
        0.026,
        (0.110, 0.056, 0.040),
        rect_shaft=RS(24, 14),
    ),
    P(
        "rect_mesh_quarter",
        0,
        (0.042, 0.036),
        0.032,
        0,
        0.024,
        (0.084, 0.048, 0.042),
        True,
        math.pi / 2,
        rect_shaft=RS(18, 12),
    ),
]
#: ``--quick``: a box pair in the clamp, one on the table, a rect pair in the clamp, an
#: octagonal mesh-file pair on the table and a refused triangle.
QUICK = ("box_ref", "box_wide_block", "rect_ref", "oct_mesh_table", "tri")


#: The success rate a pair must reach (the issue's goal).
GOAL_RATE = 0.98


def _log(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def check_part(path: Path) -> tuple[dict[str, Any] | None, str | None]:
    """``iras cell --check PATH --json`` in this process: ``(entry, None)`` or ``(None,
    error)``."""
    from iras.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["cell", "--check", str(path), "--json"])
    lines = out.getvalue().strip().splitlines()
    try:
        data = json.loads(lines[-1])
    except (IndexError, ValueError):
        return None, f"exit {code}: {err.getvalue().strip()[-300:]}"
    if code != 0 or not data.get("ok"):
        return None, f"{data.get('type', 'error')}: {data.get('error', data)}"
    return data["part"], None


def failure_layer(reason: str) -> str:
    """Which layer an episode's failure reason comes from."""
    head = reason.split(":")[0].strip()
    if head in ("sensing", "SensingFailure") or reason.startswith("sensing"):
        return "vision"
    if head in ("episode check", "goal check", "plan validator"):
        return "judge"
    return "execution"


def regrasp_figures(spec: PairSpec, clamp: bool) -> dict[str, Any]:
    """Geometry only (G* without the arm's reach): the regrasps each pose class of each part
    needs before a grasp that permits its action (the block: the clamp's OkGrasps, or the
    placement on its bottom; the peg: the mate's grasps), ``None`` where no regrasp chain
    exists, and the probability that a throw leaves some part in such a class."""
    from iras.geometry.grasp_sets import fixture_grasps, mate_grasps
    from iras.geometry.gstar import load_gstar, regrasp_analysis

    pairs = [("bottom", "base"), ("yneg", "fixed_jaw")]
    if clamp:
        ok = {g.id for g in fixture_grasps(spec.block, "clamp", pairs)}
        block_goal: Any = lambda gid: gid in ok  # noqa: E731
        mate = {g.id for g in mate_grasps(spec.peg, spec.mate, "clamp", pairs)}
    else:
        block_goal = [(f"{spec.block}_bottom", 0.0)]
        mate = {g.id for g in mate_grasps(spec.peg, spec.mate)}
    by_part, p_ok = {}, 1.0
    for part, goal in ((spec.block, block_goal), (spec.peg, lambda gid: gid in mate)):
        a = regrasp_analysis(load_gstar(part), goal, n_throws=1)
        by_part[part] = a.by_class
        p_ok *= 1.0 - a.probability.get(None, 0.0)
    return {"regrasps": by_part, "p_no_regrasp_path": round(1.0 - p_ok, 4)}


def run_pair(spec: PairSpec, root: Path, args, env: dict[str, str]) -> dict[str, Any]:
    """Everything for one pair; the entry of ``by_pair`` (with ``refused`` set when the
    check or the planner refuses it)."""
    from iras.datafolders import set_data_folders
    from iras.errors import IrasError
    from iras.geometry import load_part, pickup_grasps, stable_pose_classes
    from iras.planning import PlanningFailed, plan_goal

    folder = root / spec.name
    clamp = fits_clamp(spec.block_size)
    entry: dict[str, Any] = {
        "name": spec.name,
        "params": spec.params(),
        "goal": "clamp" if clamp else "table",
    }
    try:
        paths = write_pair(folder, spec, clamp)
    except ValueError as exc:
        entry["refused"] = {"name": spec.name, "layer": "generate", "reason": str(exc)}
        return entry
    set_data_folders([folder])
    warnings: list[str] = []
    for key in ("block", "peg"):
        part, error = check_part(paths[key])
        if error is not None:
            entry["refused"] = {"name": spec.name, "layer": "check", "reason": error}
            return entry
        warnings += [f"{part['name']}: {w}" for w in part.get("warnings", [])]
    entry["warnings"] = warnings
    classes = {}
    for name in (spec.block, spec.peg):
        p = load_part(name)
        classes[name] = [
            [c.name, round(float(c.probability), 3), len(pickup_grasps(p, c))]
            for c in stable_pose_classes(p)
        ]
    entry["pose_classes"] = classes
    goal = json.loads(paths["scenario"].read_text())["goal"]
    t0 = time.perf_counter()
    try:
        plan, _ = plan_goal(goal)
    except PlanningFailed as exc:
        entry["refused"] = {"name": spec.name, "layer": "plan", "reason": exc.reason}
        return entry
    except IrasError as exc:
        entry["refused"] = {"name": spec.name, "layer": "plan", "reason": f"{exc}"}
        return entry
    entry["plan"] = {
        "actions": [a.name for a in plan.actions],
        "s": round(time.perf_counter() - t0, 2),
    }
    entry.update(regrasp_figures(spec, clamp))
    if entry["p_no_regrasp_path"] > 1.0 - GOAL_RATE:
        # the geometry alone (G*, as `iras cell --check` warns) leaves too many throws
        # without a regrasp chain for the goal rate: the pair is refused, not run
        stuck = [w for w in warnings if "no chain of regrasps" in w]
        entry["refused"] = {
            "name": spec.name,
            "layer": "geometry",
            "reason": "; ".join(stuck)
            or f"p_no_regrasp_path = {entry['p_no_regrasp_path']} (G*, geometry only)",
        }
        return entry
    from iras.harness.vision import vision_for

    entry["train_s"], entry["vision_source"] = {}, {}
    for name in (spec.block, spec.peg):
        t0 = time.perf_counter()
        try:
            data = vision_for([name])
        except Exception as exc:  # a TrainingError, or a bug training this part
            where = ""
            if not isinstance(exc, IrasError):
                tb = traceback.extract_tb(exc.__traceback__)[-1]
                where = f" ({tb.filename.rsplit('/', 1)[-1]}:{tb.lineno} {tb.name})"
            entry.update(
                trials=0,
                success_rate=0.0,
                episode_ms_p50=None,
                failures=[
                    {
                        "seed": None,
                        "layer": "vision",
                        "reason": f"training {name}: {type(exc).__name__}: {exc}{where}",
                    }
                ],
                failure_kinds={"vision training": 1},
            )
            return entry
        entry["vision_source"][name] = data.sources.get(name)
        if data.sources.get(name) == "trained":
            entry["train_s"][name] = round(data.seconds.get(name, time.perf_counter() - t0), 2)
    entry["vision_alike"] = [
        [a, b, round(float(d2), 2)] for a, b, d2 in vision_for([spec.block, spec.peg]).alike
    ]
    cmd = [sys.executable, "-m", "iras", "batch", "--data", str(folder), "--scenario", spec.name]
    cmd += ["--trials", str(args.trials), "--sensor", "vision", "--json"]
    cmd += ["--seed", str(args.seed), "--jobs", str(args.jobs)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    entry["batch_s"] = round(time.perf_counter() - t0, 1)
    retrained = [ln for ln in proc.stderr.splitlines() if "vision: training" in ln]
    if retrained:
        entry["batch_trained_again"] = retrained
    try:
        out = json.loads(proc.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        out = {"ok": False, "error": proc.stderr.strip()[-400:]}
    if "success_rate" not in out:
        entry.update(
            trials=0,
            success_rate=0.0,
            episode_ms_p50=None,
            failures=[{"seed": None, "layer": "batch", "reason": str(out.get("error"))[:400]}],
            failure_kinds={"batch error": 1},
        )
        return entry
    failed = out.get("failed", [])
    entry.update(
        trials=out["trials"],
        success_rate=out["success_rate"],
        episode_ms_p50=out["episode_ms"]["p50"],
        failures=[
            {"seed": r["seed"], "layer": failure_layer(r["reason"]), "reason": r["reason"][:400]}
            for r in failed[:3]
        ],
        failure_kinds=out.get("failures", {}),
    )
    return entry


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=None, help="throws per pair (default 50)")
    ap.add_argument("--seed", type=int, default=20_000, help="first seed")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes of each batch")
    ap.add_argument("--pairs", default="", help="comma-separated subset of the family")
    ap.add_argument("--quick", action="store_true", help="5 pairs, 5 trials (a smoke run)")
    ap.add_argument("--cache", default=None, help="IRAS_CACHE_DIR to use (default: a fresh one)")
    ap.add_argument("--keep", default=None, help="write the data folders here and keep them")
    args = ap.parse_args()
    by_name = {s.name: s for s in FAMILY}
    names = [n for n in args.pairs.split(",") if n] or (
        list(QUICK) if args.quick else list(by_name)
    )
    unknown = [n for n in names if n not in by_name]
    if unknown:
        ap.error(f"unknown pair(s) {', '.join(unknown)}; the family: {', '.join(by_name)}")
    if args.trials is None:
        args.trials = 5 if args.quick else 50
    t_start = time.perf_counter()
    with contextlib.ExitStack() as stack:
        cache = args.cache or stack.enter_context(tempfile.TemporaryDirectory(prefix="iras-cache-"))
        root = (
            Path(args.keep)
            if args.keep
            else Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="iras-parts-")))
        )
        root.mkdir(parents=True, exist_ok=True)
        os.environ["IRAS_CACHE_DIR"] = str(Path(cache).resolve())
        os.environ.pop("IRAS_PLAN_CACHE", None)
        env = {k: v for k, v in os.environ.items() if k != "IRAS_DATA"}
        by_pair, refused = [], []
        for name in names:
            t0 = time.perf_counter()
            try:
                entry = run_pair(by_name[name], root, args, env)
            except Exception as exc:  # one pair's surprise does not end the run
                tb = traceback.extract_tb(exc.__traceback__)[-1]
                where = f"{tb.filename.rsplit('/', 1)[-1]}:{tb.lineno} {tb.name}"
                entry = {
                    "name": name,
                    "params": by_name[name].params(),
                    "trials": 0,
                    "success_rate": 0.0,
                    "episode_ms_p50": None,
                    "failures": [
                        {
                            "seed": None,
                            "layer": "unknown",
                            "reason": f"{type(exc).__name__}: {exc} ({where})",
                        }
                    ],
                    "failure_kinds": {"error": 1},
                }
            if "refused" in entry:
                refused.append(entry.pop("refused"))
                _log(f"{name}: refused ({refused[-1]['layer']}): {refused[-1]['reason'][:200]}")
            else:
                _log(
                    f"{name}: success {entry['success_rate']:.3f} of {entry['trials']}, "
                    f"p50 {entry['episode_ms_p50']} ms, train {entry['train_s']} "
                    f"({time.perf_counter() - t0:.0f} s)"
                    + (f"; first failure {entry['failures'][0]}" if entry["failures"] else "")
                )
            by_pair.append(entry)
    ran = [e for e in by_pair if "success_rate" in e]
    trained = [s for e in by_pair for s in e.get("train_s", {}).values()]
    out = {
        "pairs": len(by_pair),
        "pairs_ok": sum(1 for e in ran if e["success_rate"] >= GOAL_RATE),
        "min_success_rate": min((e["success_rate"] for e in ran), default=None),
        "train_s_per_part": round(statistics.mean(trained), 2) if trained else None,
        "parts_trained": len(trained),
        "refused": refused,
        "by_pair": by_pair,
        "rect_pairs": [e["name"] for e in by_pair if e["params"]["shaft"] == "rect"],
        "trials": args.trials,
        "seed": args.seed,
        "jobs": args.jobs,
        "wall_s": round(time.perf_counter() - t_start, 1),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
