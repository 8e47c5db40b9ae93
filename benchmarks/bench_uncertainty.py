"""Benchmark of the uncertainty reasoning in episodes (issue 12): success against sensing noise,
the reasoning on and off, on the same throws.

**Levels** (:data:`LEVELS`, mm): the cameras' calibration error stepped from today's (0) to
6 mm: at level L the SPEC is ``overhead_xy_mm=L,camera_xy_mm=L,camera_theta_deg=L/4`` (the
overhead camera's world offset and the gripper camera's hand-eye offset up to L mm per axis,
its turn about the optical axis up to L/4 degrees: a quarter of a degree per millimetre, about
the turn that moves a point 40 mm off the optical axis as far as the offset does). The paper's
peg has 1 mm of radial clearance: 4 mm is four times it. The located poses are off by up to
that (the vision module's pose comes from the gripper camera); what the clamp and the jaws
squeeze out the reasoning knows and the rest it reduces (docs/uncertainty.md).

**Per level**, ``--trials`` throws of ``--scenario`` (default the paper's,
``peg_in_block_clamp``) with the vision sensor through ``iras batch``'s engine
(:func:`iras.commands.batch.run_batch`, ``--jobs`` workers), once with ``uncertainty`` on and
once off, the same seeds.

**Bounds** (``bounds_sound_rate``, ``bounds_gap_median_pct``, ``check_us_p50``): the sampled
checks of ``benchmarks/bench_uncertainty_core.py`` (run as it is, 10 000 checks: no sampled
point outside [inf, sup]; the gap to the extremes found at real points; the time of a check).

**Figures** (the last stdout line is one JSON object): ``noise_levels`` (the SPEC string of
each level), ``success_on``, ``success_off`` (one rate per level), ``episode_ms_p50_on``,
``episode_ms_p50_off``, ``strategies_on`` (per level, how often each reduction strategy was
chosen), ``failures_on``, ``failures_off`` (per level, the first 3 reasons), ``trials``,
``scenario``, ``bounds_sound_rate``, ``bounds_gap_median_pct``, ``check_us_p50``, ``png``
(the picture of both curves, ``--png``, default ``benchmarks/out/uncertainty.png``),
``wall_s``.

Usage: ``.venv/bin/python benchmarks/bench_uncertainty.py [--trials 200] [--seed 30000]
[--jobs 2] [--levels 0,1,2,3,4,5,6] [--scenario NAME] [--png FILE]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: The calibration error levels (mm).
LEVELS = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)


def spec_of(level_mm: float) -> str:
    """The ``--noise`` SPEC of a level (see the module docstring)."""
    if level_mm == 0:
        return ""
    return (
        f"overhead_xy_mm={level_mm:g},camera_xy_mm={level_mm:g},camera_theta_deg={level_mm / 4:g}"
    )


def bound_figures() -> dict[str, float]:
    """``bounds_sound_rate``, ``bounds_gap_median_pct`` and ``check_us_p50``: the last line
    of ``benchmarks/bench_uncertainty_core.py`` (10 000 sampled checks of the four condition
    kinds), run as it is."""
    proc = subprocess.run(
        [sys.executable, str(HERE / "bench_uncertainty_core.py")],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def plot(path: Path, levels, on, off, trials: int, scenario: str) -> None:
    """Both success curves against the level (matplotlib, the bench extra)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(levels, on, "o-", label="uncertainty reasoning on")
    ax.plot(levels, off, "s--", label="off")
    ax.axhline(0.99, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("camera calibration error bound (mm per axis; turn L/4 deg)")
    ax.set_ylabel(f"assembled ({trials} throws per point)")
    ax.set_title(f"{scenario}: success against sensing error")
    ax.set_ylim(min(0.0, *on, *off) - 0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200, help="throws per level and setting")
    ap.add_argument("--seed", type=int, default=30_000, help="first seed")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument(
        "--levels", default=",".join(f"{v:g}" for v in LEVELS), help="mm, comma-separated"
    )
    ap.add_argument("--scenario", default="peg_in_block_clamp")
    ap.add_argument("--png", default=str(HERE / "out" / "uncertainty.png"))
    args = ap.parse_args()
    from iras.commands.batch import run_batch
    from iras.interfaces.noise import parse_noise

    t0 = time.perf_counter()
    levels = [float(v) for v in args.levels.split(",") if v]
    out: dict = {k: [] for k in ("noise_levels", "success_on", "success_off")}
    out.update(episode_ms_p50_on=[], episode_ms_p50_off=[], strategies_on=[])
    out.update(failures_on=[], failures_off=[])
    for level in levels:
        spec = spec_of(level)
        out["noise_levels"].append(spec)
        for setting in ("on", "off"):
            s = run_batch(
                args.trials,
                seed=args.seed,
                jobs=args.jobs,
                scenario=args.scenario,
                sensor="vision",
                progress=False,
                noise=parse_noise(spec) if spec else None,
                uncertainty=setting == "on",
            )
            out[f"success_{setting}"].append(s["success_rate"])
            out[f"episode_ms_p50_{setting}"].append(s["episode_ms"]["p50"])
            bad = [r for r in s["rows"] if not r["success"]]
            out[f"failures_{setting}"].append(
                [{"seed": r["seed"], "reason": r["reason"][:200]} for r in bad[:3]]
            )
            if setting == "on":
                used = Counter(
                    c["strategy"].split(" ")[0]
                    for r in s["rows"]
                    for c in r.get("uncertainty_checks", [])
                    if c.get("strategy")
                )
                out["strategies_on"].append(dict(used))
            print(
                f"level {level:g} mm, reasoning {setting}: {s['success_rate']:.3f}",
                file=sys.stderr,
                flush=True,
            )
    out.update(trials=args.trials, scenario=args.scenario, seed=args.seed)
    out.update(bound_figures())
    png = Path(args.png)
    plot(png, levels, out["success_on"], out["success_off"], args.trials, args.scenario)
    out["png"] = str(png)
    out["wall_s"] = round(time.perf_counter() - t0, 1)
    out["success_on_min"] = min(out["success_on"])
    out["episode_ms_p50_on_median"] = statistics.median(out["episode_ms_p50_on"])
    print(json.dumps(out))


if __name__ == "__main__":
    main()
