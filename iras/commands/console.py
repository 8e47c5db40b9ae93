"""``iras console``: SWI-Prolog's toplevel with the planner, the actions, the cell database and
the Python predicates loaded in one process (type ``?- plan(Goal, Plan).``)."""

from __future__ import annotations

import argparse
import sys

from iras.commands._output import emit_json, warn

HELP = "open the SWI-Prolog toplevel with the task planner and the Python predicates loaded"

BANNER = """iras console: the task planner in SWI-Prolog (planner, actions, cell, goals loaded;
the Python geometric predicates are callable through iras_call/3). Try:
  ?- goal(peg_in_block_clamp, _G), plan(_G, P).
  ?- goal(peg_in_block_clamp, _G), plan_node(_G, _N, []), print_node(_N).
  ?- goal_name(N).
Leave with  ?- halt.  or end of input (Ctrl-D).
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--rules FILE.pl`` (repeatable)."""
    parser.add_argument(
        "--rules",
        action="append",
        default=[],
        metavar="FILE.pl",
        help="load a user rule file with more actions first (repeatable)",
    )


def prepare(rules: list[str]) -> None:
    """Load the planner into ``user`` (so the toplevel sees plan/2 etc.) and the rule files."""
    from iras.logic.engine import PROLOG_DIR
    from iras.planning.planner import engine, load_rules

    eng = engine()
    for mod in ("planner", "actions", "cell", "goals", "plan_export"):
        eng.query_once("use_module(user:F)", F=str(PROLOG_DIR / f"{mod}.pl"))
    # answers do not show variables named _X: queries can keep big terms quiet
    eng.query_once("set_prolog_flag(toplevel_print_anon, false)")
    load_rules(rules)


def run(args: argparse.Namespace) -> int:
    """Run the toplevel on this process's stdin/stdout until ``halt``; 0 afterwards."""
    prepare(args.rules)
    if args.json:
        emit_json(
            {
                "ok": True,
                "loaded": ["planner", "actions", "cell", "goals", "plan_export"],
                "rules": args.rules,
            }
        )
        return 0
    from iras.logic.engine import get_engine

    warn(BANNER)
    sys.stdout.flush()
    get_engine().query_once("prolog")
    return 0
