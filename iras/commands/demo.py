"""``iras demo make --scenario NAME --seed N --out FILE``: a synthetic demonstration.

A simulated human hand performs the scenario's goal (``iras.learning.synthetic``) and the
glove + wrist tracker readings are written as an ``iras-demo/1`` file (``docs/learning.md``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from iras.cli import DATA_ARGS, DATA_OPTIONS
from iras.commands._output import emit_json, say
from iras.errors import InvalidValue

HELP = "make a synthetic demonstration (data glove + wrist tracker) of a scenario's goal"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``make`` sub-command."""
    sub = parser.add_subparsers(dest="demo_command", metavar="{make}")
    m = sub.add_parser("make", help="a human hand demonstrates the scenario's goal")
    m.add_argument(
        "--scenario",
        default="peg_in_block_clamp",
        help="scenario name (iras run --list) or scenario file",
    )
    m.add_argument("--seed", type=int, default=0, help="seed of the throw, the hand and the noise")
    m.add_argument("--out", required=True, metavar="FILE", help="the demonstration file to write")
    m.add_argument(
        "--no-noise",
        action="store_true",
        help="no tracker, glove or location noise (the path still varies with the seed)",
    )
    m.add_argument(
        "--json", action="store_true", default=argparse.SUPPRESS, help="print one JSON object"
    )
    m.add_argument(*DATA_ARGS, **{**DATA_OPTIONS, "default": argparse.SUPPRESS})


def run(args: argparse.Namespace) -> int:
    if getattr(args, "demo_command", None) != "make":
        raise InvalidValue(
            "demo sub-command", getattr(args, "demo_command", None), "use `iras demo make`"
        )
    if args.seed < 0:
        raise InvalidValue("--seed", args.seed, "must be >= 0")
    out = Path(args.out)
    if out.is_dir():
        raise InvalidValue("--out", args.out, "is a folder, not a file")
    if not out.parent.exists():
        raise InvalidValue("--out", args.out, f"no such folder: {out.parent}")
    from iras.learning.demo_format import write
    from iras.learning.synthetic import NoiseLevels, make_demonstration

    noise = NoiseLevels.none() if args.no_noise else NoiseLevels()
    demo, info = make_demonstration(args.scenario, args.seed, noise)
    try:
        write(demo, out)
    except OSError as exc:
        raise InvalidValue(
            "--out", args.out, f"cannot be written ({exc.strerror or exc})"
        ) from None
    if getattr(args, "json", False):
        emit_json(
            {
                "ok": True,
                "out": str(out),
                **{k: v for k, v in info.items() if k not in ("noise", "truth")},
            }
        )
    else:
        say(
            f"demonstration of {info['scenario']} (seed {args.seed}) written to {out}: "
            f"{info['duration_s']:.1f} s, {info['samples']} samples ({info['dropped']} dropped, "
            f"{info['tracker_lost']} without the tracker), {info['regrasps']} regrasps, "
            f"{info['put_downs']} put-downs, {info['hesitations']} hesitations"
        )
    return 0
