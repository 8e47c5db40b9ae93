"""``iras plan [GOAL] [--json]``: the partial-order assembly plan of a goal (Fig. 14 a, b)."""

from __future__ import annotations

import argparse
from typing import Any

from iras.commands._output import emit_json, say, warn
from iras.errors import InvalidValue

HELP = "plan an assembly goal (a goal name, 'paper', or a goal term) into a partial-order plan"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """GOAL, ``--rules FILE.pl`` (repeatable), ``--no-cache``, ``--list``, bounds."""
    parser.add_argument(
        "goal",
        nargs="?",
        default="paper",
        help="goal name (see --list; 'paper' is Sec. VII's peg-in-block goal) "
        "or the text of a goal term or list of goal terms, or a file holding one",
    )
    parser.add_argument(
        "--goal",
        dest="goal_option",
        default=None,
        metavar="NAME|TERM|FILE",
        help="the goal, as GOAL (a file holding a goal term, e.g. from `iras learn --out`)",
    )
    parser.add_argument(
        "--rules",
        action="append",
        default=[],
        metavar="FILE.pl",
        help="load a user rule file with more actions (repeatable)",
    )
    parser.add_argument(
        "--no-cache",
        action="store_true",
        help="plan afresh and do not store the plan in the plan cache",
    )
    parser.add_argument("--list", action="store_true", help="list the named goals and exit")
    parser.add_argument(
        "--validate",
        action="store_true",
        help="also run the independent plan validator on the plan",
    )
    parser.add_argument(
        "--max-actions",
        type=int,
        metavar="N",
        help="bound on the plan's steps (default: from the goal)",
    )
    parser.add_argument(
        "--max-nodes",
        type=int,
        metavar="N",
        help="bound on the nodes the search expands (default 200000)",
    )


def _summary(plan, info) -> dict[str, Any]:
    from iras.planning.terms import to_json, to_text

    d = plan.to_dict()
    return {
        "ok": True,
        "goal": info.goal,
        "actions": [
            {"id": a.id, "name": a.name, "args": [to_json(x) for x in a.args]} for a in plan.actions
        ],
        "prior_to": [list(p) for p in plan.prior_to],
        "variables": d["variables"],
        "neq": d["neq"],
        "kinematic_constraints": [
            {"action": a, "constraint": to_json(c), "text": to_text(c)}
            for a, c in plan.kinematic_constraints
        ],
        "planning_ms": round(info.planning_ms, 3),
        "search_ms": round(info.search_ms, 3),
        "cache": info.cache,
        "nodes_expanded": plan.stats.get("nodes_expanded"),
        "rules": list(info.rules),
        "plan": d,
    }


def run(args: argparse.Namespace) -> int:
    """Plan the goal; print it (or one JSON object); 1 if there is no plan, 2 on bad input."""
    from iras.planning import plan_goal, validate
    from iras.planning.planner import goal_names

    if args.list:
        names = goal_names()
        if args.json:
            emit_json({"ok": True, "goals": names, "aliases": {"paper": "peg_in_block_clamp"}})
        else:
            say("\n".join(names))
        return 0
    for flag, value in (("--max-actions", args.max_actions), ("--max-nodes", args.max_nodes)):
        if value is not None and value < 1:
            raise InvalidValue(flag, value, "must be >= 1")
    options = {
        k: v
        for k, v in (("max_actions", args.max_actions), ("max_nodes", args.max_nodes))
        if v is not None
    }
    from iras.learning.goal_term import goal_argument

    goal = goal_argument(args.goal_option if args.goal_option is not None else args.goal)
    plan, info = plan_goal(goal, rules=args.rules, use_cache=not args.no_cache, options=options)
    problems = [str(p) for p in validate(plan)] if args.validate else None
    if args.json:
        out = _summary(plan, info)
        if problems is not None:
            out["valid"] = not problems
            out["problems"] = problems
        emit_json(out)
    else:
        say(f"goal: {info.goal}")
        say(plan.text())
        say(
            f"planning: {info.planning_ms:.1f} ms (cache {info.cache}), "
            f"{plan.stats.get('nodes_expanded')} nodes expanded"
        )
        if problems is not None:
            say("validator: " + ("valid" if not problems else "INVALID"))
            for p in problems:
                warn(f"  {p}")
    return 1 if problems else 0
