"""``iras learn FILE [--json] [--out GOAL.pl]``: the goal a demonstration shows.

Reads an ``iras-demo/1`` file (``docs/learning.md``), segments it, infers the mates, the fixture
and its contact face pairs, and prints the goal term (with a confidence per element). A
demonstration that does not determine a goal is an error naming the moment and what is missing
(exit 2), and nothing is written.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from iras.commands._output import emit_json, say
from iras.errors import InvalidValue

HELP = "learn the assembly goal from a demonstration (data glove + wrist tracker)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="an iras-demo/1 demonstration file")
    parser.add_argument(
        "--out",
        metavar="GOAL.pl",
        default=None,
        help="also write the goal term to this file (for `iras run --goal GOAL.pl`)",
    )


def goal_file_text(learned, source: str) -> str:
    """The goal file: comments (source, confidences) and the goal term ended by a full stop."""
    lines = [f"% goal learned by `iras learn` from {source}"]
    for e in learned.elements:
        conf = ", ".join(f"{k} {v:.2f}" for k, v in e["confidence"].items())
        who = e.get("held", e.get("part"))
        lines.append(f"% {e['fluent']} ({who}): confidence {conf}")
    for m in learned.mates:
        lines.append(
            f"% mate {m['mate']} at t = {m['t']:.2f} s: the estimate is {m['error_mm']:.3f} mm, "
            f"{m['error_deg']:.3f} deg from it"
        )
    return "\n".join(lines) + "\n" + learned.text + ".\n"


def run(args: argparse.Namespace) -> int:
    from iras.learning.demo_format import validate
    from iras.learning.learner import learn

    out = Path(args.out) if args.out else None
    if out is not None:
        if out.is_dir():
            raise InvalidValue("--out", args.out, "is a folder, not a file")
        if not out.parent.exists():
            raise InvalidValue("--out", args.out, f"no such folder: {out.parent}")
    demo = validate(args.file)
    learned = learn(demo)  # a LearnError leaves nothing written
    if out is not None:
        tmp = out.with_name(out.name + ".tmp")
        try:
            tmp.write_text(goal_file_text(learned, args.file), encoding="utf-8")
            os.replace(tmp, out)
        except OSError as exc:
            tmp.unlink(missing_ok=True)
            raise InvalidValue(
                "--out", args.out, f"cannot be written ({exc.strerror or exc})"
            ) from None
    if args.json:
        emit_json({"ok": True, "file": args.file, "out": args.out, **learned.to_json()})
    else:
        say(learned.text)
        for e in learned.elements:
            conf = ", ".join(f"{k} {v:.2f}" for k, v in e["confidence"].items())
            say(f"% {e['fluent']} ({e.get('held', e.get('part'))}): confidence {conf}")
        for m in learned.mates:
            say(
                f"% mate {m['mate']} ({m['held']} into {m['base']}, t = {m['t']:.2f} s): "
                f"estimate {m['error_mm']:.3f} mm, {m['error_deg']:.3f} deg from it"
            )
        say(f"% {len(learned.segments)} segments, learned in {learned.learn_ms:.0f} ms")
        if out is not None:
            say(f"% written to {out}")
    return 0
