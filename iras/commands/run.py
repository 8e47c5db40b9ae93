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
    add_scenario_arguments(parser)
    parser.add_argument("--list", action="store_true", help="list the scenarios and exit")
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
    add_noise_arguments(parser)


def add_noise_arguments(parser: argparse.ArgumentParser) -> None:
    """``--noise SPEC`` and ``--uncertainty on|off`` (shared by ``iras run`` and ``iras batch``)."""
    from iras.interfaces.noise import KEYS

    parser.add_argument(
        "--noise",
        default=None,
        metavar="SPEC",
        help="the cell's declared accuracy, key=value pairs separated by commas, overriding "
        "the scenario's noise keys it names: camera_xy_mm, camera_theta_deg (gripper camera "
        "hand-eye error), overhead_xy_mm, pixel_sigma (grey levels), blur_px (pixels), "
        "clamp_xy_mm, clamp_theta_deg (clamp placement), grasp_shift_mm, grasp_turn_deg; "
        f"e.g. camera_xy_mm=2,clamp_xy_mm=1 (keys: {', '.join(KEYS)}; docs/noise.md)",
    )
    parser.add_argument(
        "--uncertainty",
        choices=("on", "off"),
        default="on",
        help="check each action's success conditions over the uncertainty bounds before "
        "the action (default on)",
    )


def noise_from_args(args: argparse.Namespace, scenario):
    """The :class:`~iras.interfaces.noise.NoiseSpec` of a run: the scenario's ``noise`` with
    the keys ``--noise`` names replaced by its values.

    Raises:
        InvalidValue: ``--noise`` is not a SPEC (unknown key, not key=value, negative, NaN).
    """
    return merge_noise(scenario.noise, getattr(args, "noise", None))


def merge_noise(base, spec: str | None):
    """``base`` (a NoiseSpec) with the keys SPEC names set to SPEC's values (a key given as 0
    sets it to 0; ``pixel_sigma=...``, ``blur_px=...`` replace the cameras' setting)."""
    import dataclasses

    from iras.interfaces.noise import KEYS, parse_noise

    if spec is None or not spec.strip():
        return base
    parsed = parse_noise(spec, where="--noise")
    named = [p.split("=", 1)[0].strip() for p in spec.split(",") if p.strip()]
    return dataclasses.replace(base, **{KEYS[k][0]: getattr(parsed, KEYS[k][0]) for k in named})


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """``--scenario``, ``--goal`` and ``--rules`` (shared by ``iras run`` and ``iras batch``)."""
    parser.add_argument(
        "--scenario",
        default="peg_in_block_clamp",
        help="scenario name (iras/data/scenarios, see --list) or scenario file",
    )
    parser.add_argument(
        "--goal",
        default=None,
        metavar="NAME|TERM|FILE",
        help="plan this goal (a goal name, goal term text, or a file holding a goal term, "
        "e.g. from `iras learn --out`) instead of the scenario's, with the scenario's parts",
    )
    parser.add_argument(
        "--rules",
        action="append",
        default=None,
        metavar="FILE.pl",
        help="load a user rule file after the scenario's own (repeatable)",
    )


def scenario_from_args(args: argparse.Namespace):
    """The :class:`~iras.harness.scenario.Scenario` of ``--scenario`` with ``--goal`` and
    ``--rules`` applied."""
    from iras.harness.scenario import load_scenario
    from iras.learning.goal_term import goal_argument

    goal = goal_argument(args.goal)  # a goal file (`iras learn --out`) gives its goal term
    return load_scenario(args.scenario).with_overrides(goal=goal, rules=args.rules or ())


def list_scenarios_command(args: argparse.Namespace) -> int:
    """``--list``: the shipped scenarios."""
    from iras.harness.scenario import list_scenarios

    rows = list_scenarios()
    if args.json:
        emit_json({"ok": True, "scenarios": rows})
    else:
        width = max((len(r["name"]) for r in rows), default=0)
        for r in rows:
            parts = ", ".join(r["parts"])
            say(f"{r['name']:<{width}}  goal {r['goal']}; parts {parts}")
    return 0


def _field(obj, key: str, default=None):
    """``obj.key`` or ``obj[key]`` (goal checks may be objects or dicts)."""
    if isinstance(obj, dict):
        return obj.get(key, default)
    return getattr(obj, key, default)


def _measured(err) -> str:
    """A goal check's measured error as text (``position 0.019 mm, angle 0.104 deg``)."""
    if not isinstance(err, dict):
        return str(err)
    units = {"position_mm": ("position", "mm"), "angle_deg": ("angle", "deg")}
    out = []
    for k, v in err.items():
        label, unit = units.get(k, (k, ""))
        num = f"{v:.3f}" if isinstance(v, float) else str(v)
        out.append(f"{label} {num}{' ' + unit if unit else ''}")
    return ", ".join(out)


def goal_check_lines(res) -> list[str]:
    """One line per goal check of the result (none when the result has no ``goal_checks``):
    ``ok``/``FAIL``, the condition, the measured error and the detail."""
    out = []
    for c in getattr(res, "goal_checks", None) or []:
        ok, err, detail = _field(c, "ok"), _field(c, "error"), _field(c, "detail")
        line = f"  {'ok  ' if ok else 'FAIL'} {_field(c, 'condition', '?')}"
        extra = [t for t in (_measured(err) if err else "", detail or "") if t]
        if extra:
            line += f" ({'; '.join(extra)})"
        out.append(line)
    return out


def default_sensor() -> str:
    """The sensor used when none is asked for: vision (it runs whole episodes)."""
    return "vision"


def episode_json(res) -> dict:
    d = res.to_json()
    d["executed"] = [{"name": e["name"], "args": e["args"], "ms": e["ms"]} for e in res.executed]
    return d


def run(args: argparse.Namespace) -> int:
    if args.list:
        return list_scenarios_command(args)
    from iras.harness.episode import EpisodeRunner
    from iras.sim.faults import parse_faults

    if args.seed < 0:
        raise InvalidValue("--seed", args.seed, "must be >= 0")
    faults = parse_faults(args.faults)
    sensor = args.sensor or default_sensor()
    sc = scenario_from_args(args)
    noise = noise_from_args(args, sc)
    uncertainty = args.uncertainty == "on"
    runner = EpisodeRunner(sc, sensor=sensor, noise=noise, uncertainty=uncertainty)
    res = runner.run(args.seed, faults)
    if args.json:
        out = {"ok": res.success, **episode_json(res)}
        out["noise"] = noise.spec()
        out["noise_drawn"] = runner.last_cell.noise_drawn if runner.last_cell else None
        out["uncertainty"] = uncertainty
        out.setdefault("goal", sc.goal)
        out.setdefault("rules", list(sc.rules))
        if "goal_checks" not in out and getattr(res, "goal_checks", None):
            out["goal_checks"] = [
                {k: _field(c, k) for k in ("condition", "ok", "error", "detail")}
                for c in res.goal_checks
            ]
        out["task_plan_cache"] = runner.plan_info.cache
        emit_json(out)
    else:
        say(
            f"scenario {res.scenario}, seed {res.seed}, sensor {res.sensor}"
            f"{' (default)' if args.sensor is None else ''}, faults {faults.as_spec()}; "
            f"task plan: {len(runner.plan.actions)} actions ({runner.plan_info.cache} cache)"
        )
        if not noise.is_default or not uncertainty:
            say(
                f"noise {noise.spec() or 'none'}; uncertainty checks "
                f"{'on' if uncertainty else 'off'}"
            )
        if args.goal is not None or sc.rules:
            rules = ", ".join(sc.rules) if sc.rules else "none"
            say(f"goal {sc.goal}; rules {rules}")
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
        checks = goal_check_lines(res)
        if checks:
            say("goal checks:")
            for line in checks:
                say(line)
        say("ASSEMBLED" if res.success else f"FAILED: {res.reason}")
    if not res.success and not args.json:
        warn(f"iras: episode failed: {res.reason}")
    return 0 if res.success else 1
