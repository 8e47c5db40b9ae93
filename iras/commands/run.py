"""``iras run``: throw the parts of a scenario and run one assembly episode end to end."""

from __future__ import annotations

import argparse

from iras.commands._output import emit_json, say, warn
from iras.errors import InvalidValue

HELP = (
    "throw the parts of a scenario and assemble them (sense, plan, regrasp, fixture, "
    "mate, recover); prints the trace of the episode"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="seed of the throw and the faults")
    parser.add_argument(
        "--scenario",
        default="peg_in_block_clamp",
        help="scenario name (iras/data/scenarios) or file",
    )
    parser.add_argument(
        "--faults", default="", metavar="SPEC", help="fault rates, e.g. slip=0.1,bump=0.1,jam=0.1"
    )
    parser.add_argument(
        "--sensor",
        choices=("truth", "vision"),
        default=None,
        help="vision: the 2-D vision module (cameras only; the default, it "
        "runs episodes end to end); truth: the simulator's truth with the "
        "scenario's noise",
    )


def default_sensor() -> str:
    """The sensor used when none is asked for: vision (it runs whole episodes)."""
    return "vision"


def episode_json(res) -> dict:
    d = res.to_json()
    d["executed"] = [{"name": e["name"], "args": e["args"], "ms": e["ms"]} for e in res.executed]
    return d


def run(args: argparse.Namespace) -> int:
    from iras.execution.episode import EpisodeRunner
    from iras.sim.faults import parse_faults

    if args.seed < 0:
        raise InvalidValue("--seed", args.seed, "must be >= 0")
    faults = parse_faults(args.faults)
    sensor = args.sensor or default_sensor()
    runner = EpisodeRunner(args.scenario, sensor=sensor)
    res = runner.run(args.seed, faults)
    if args.json:
        out = {"ok": res.success, **episode_json(res)}
        out["task_plan_cache"] = runner.plan_info.cache
        emit_json(out)
    else:
        say(
            f"scenario {res.scenario}, seed {res.seed}, sensor {res.sensor}"
            f"{' (default)' if args.sensor is None else ''}, faults {faults.as_spec()}; "
            f"task plan: {len(runner.plan.actions)} actions ({runner.plan_info.cache} cache)"
        )
        say(
            "thrown: "
            + ", ".join(
                f"{p} {v[0]} at ({v[1]:.3f}, {v[2]:.3f}) m, {v[3] * 57.29578:.1f} deg"
                for p, v in res.thrown.items()
            )
        )
        for line in res.trace:
            say(line)
        if res.arcs:
            say("arc constraints (Fig. 14 c):")
            for a in res.arcs:
                say("  " + a)
        t = res.timings_ms
        say(
            f"regrasps {res.regrasps}; sensing requests {res.sensing_requests}; "
            f"recoveries {len(res.recoveries)}; faults injected {res.faults.get('injected')}"
        )
        say(
            f"timings: task planning {t.get('task_planning', 0):.1f} ms, execution planning "
            f"{t.get('execution_planning', 0):.1f} ms, sensing {t.get('sensing', 0):.1f} ms, "
            f"motion checks {t.get('motion_checks', 0):.1f} ms, total {t.get('total', 0):.1f} ms"
            f" (simulated {res.sim_time_s:.1f} s)"
        )
        fe = res.final_error
        if fe.get("position_mm") is not None:
            say(
                f"final error: {fe['position_mm']:.3f} mm, {fe['angle_deg']:.3f} deg; "
                f"episode checks: {'clean' if not res.violations else res.violations}"
            )
        say("ASSEMBLED" if res.success else f"FAILED: {res.reason}")
    if not res.success and not args.json:
        warn(f"iras: episode failed: {res.reason}")
    return 0 if res.success else 1
