"""``iras vision``: train the 2-D vision module, or show what it sees (Sec. IX, Fig. 16).

- ``iras vision train [--views N] [--seed S] [--parts a,b,...] [--force] [--data DIR]``:
  calibrate the overhead camera (two planes) and average exemplars of every stable pose
  class of every part model of the data folders (or of the models named) over rendered
  views, unless shipped or cached exemplars fit the part file as it is now
  (:mod:`iras.harness.vision`); new results go to the user cache, never into the package.
  Runs train what they need on first use anyway. Warns about pose classes the 2-D features
  cannot tell apart, and classes whose theta is known modulo a half turn only.
- ``iras vision show --seed N [--scenario NAME] [--out DIR]``: throw the parts (of the
  scenario, else block and peg) in the simulated cell (seed N), locate each with the vision
  module, and write PNGs of the overhead image (centroids)
  and of each gripper-camera image (boundary, corners, bisector searches, fiducial,
  principal axes) into DIR (default: the current folder).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from iras.cli import DATA_ARGS, DATA_OPTIONS
from iras.commands._output import emit_json, say, warn
from iras.errors import InvalidValue, SensingFailure

HELP = "train the 2-D vision module (exemplars, overhead calibration) or show its pictures"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``train`` and ``show`` sub-commands."""
    sub = parser.add_subparsers(dest="vision_command", metavar="{train,show}")
    t = sub.add_parser("train", help="calibrate the overhead camera and train the pose exemplars")
    t.add_argument(
        "--views", type=int, default=16, help="gripper views per face of each class (default 16)"
    )
    t.add_argument("--seed", type=int, default=0, help="seed of the training views (default 0)")
    t.add_argument(
        "--parts",
        default=None,
        help="comma-separated part models to train (default: every part model of the data "
        "folders); a model whose shipped or cached exemplars fit its part file is kept",
    )
    t.add_argument(
        "--force",
        action="store_true",
        help="train the models (and calibrate) even when shipped or cached data fits",
    )
    t.add_argument(
        "--json", action="store_true", default=argparse.SUPPRESS, help="print one JSON object"
    )
    t.add_argument(*DATA_ARGS, **{**DATA_OPTIONS, "default": argparse.SUPPRESS})
    s = sub.add_parser(
        "show", help="locate the thrown parts and write the cameras' pictures as PNGs"
    )
    s.add_argument("--seed", type=int, required=True, help="seed of the throw")
    s.add_argument(
        "--scenario",
        default=None,
        help="throw this scenario's part instances (default: block and peg)",
    )
    s.add_argument("--out", default=".", help="folder for the PNGs (default: current folder)")
    s.add_argument(
        "--json", action="store_true", default=argparse.SUPPRESS, help="print one JSON object"
    )
    s.add_argument(*DATA_ARGS, **{**DATA_OPTIONS, "default": argparse.SUPPRESS})


def run(args: argparse.Namespace) -> int:
    """Dispatch to ``train`` or ``show``."""
    if args.vision_command == "train":
        return _train(args)
    if args.vision_command == "show":
        return _show(args)
    raise InvalidValue(
        "vision sub-command",
        args.vision_command,
        "use `iras vision train` or `iras vision show --seed N`",
    )


def _check_seed(seed: int) -> None:
    if seed < 0:
        raise InvalidValue("--seed", seed, "must be >= 0")


def _out_dir(text: str) -> Path:
    """The folder for the PNGs, created if need be; InvalidValue when it cannot be written."""
    out_dir = Path(text)
    if out_dir.exists() and not out_dir.is_dir():
        raise InvalidValue("--out", text, "is a file, not a folder")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidValue(
            "--out", text, f"cannot create the folder: {exc.strerror or exc}"
        ) from None
    if not os.access(out_dir, os.W_OK | os.X_OK):
        raise InvalidValue("--out", text, "the folder is not writable")
    return out_dir


def _write(path: Path, write, image) -> str:
    try:
        return str(write(path, image))
    except OSError as exc:
        raise InvalidValue(
            "--out", str(path.parent), f"cannot write {path.name}: {exc.strerror or exc}"
        ) from None


def _parts_arg(text: str | None) -> list[str] | None:
    """The ``--parts`` list (None: every model); InvalidValue for unknown names."""
    from iras.geometry.parts import known_parts

    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    known = known_parts()
    bad = [n for n in names if n not in known]
    if not names or bad:
        raise InvalidValue("--parts", text, f"name part models among: {', '.join(known)}")
    return list(dict.fromkeys(names))


def _train(args) -> int:
    from iras import cache
    from iras.harness.vision import vision_for

    if args.views < 2:
        raise InvalidValue("--views", args.views, "must be at least 2")
    _check_seed(args.seed)
    parts = _parts_arg(args.parts)
    from iras.geometry.parts import known_parts

    models = parts if parts is not None else known_parts()
    progress = warn if args.json else say
    vd = vision_for(
        models,
        progress=progress,
        retrain=args.force,
        settings={"views_per_face": args.views, "seed": args.seed},
    )
    ex, calib = vd.exemplars, vd.calibration
    trained = [m for m in models if vd.sources.get(m) == "trained"]
    # Classes that the 2-D features cannot tell apart: within a model (a real ambiguity
    # of its pose), and across models (only a problem in a cell holding both).
    model_of = {e.pose_class: e.part for e in ex.exemplars}
    alike = [
        {"classes": [a, b], "models": [model_of[a], model_of[b]], "d2": round(d2, 2)}
        for a, b, d2 in vd.alike
    ]
    within = [w for w in alike if w["models"][0] == w["models"][1]]
    across = [w for w in alike if w["models"][0] != w["models"][1]]
    half_turn = [e.pose_class for e in ex.exemplars if e.theta_period < 2 * math.pi - 1e-9]
    for w in within:
        warn(
            f"warning: {w['classes'][0]} and {w['classes'][1]} look alike to the 2-D features "
            f"(d2 = {w['d2']}): vision tells these pose classes of {w['models'][0]} apart by "
            "their outlines where it can and reports the rest as alternative readings, which "
            "execution resolves by the jaw width of a probing grasp"
        )
    for pair in sorted({tuple(w["models"]) for w in across}):
        cls = [w["classes"] for w in across if tuple(w["models"]) == pair]
        warn(
            f"warning: {len(cls)} pose class(es) of {pair[0]} look like classes of {pair[1]} "
            f"({', '.join('~'.join(c) for c in cls)}): a cell holding both cannot tell them apart"
        )
    if half_turn:
        warn(
            "warning: theta is known modulo a half turn only for "
            + ", ".join(
                f"{c} (centre of mass {1000 * ex.by_class(c).xy_ambiguity:.1f} mm off when it "
                "rests on the other face)"
                for c in half_turn
            )
            + ": two faces look alike after a half turn"
        )
    out = {
        "ok": True,
        "cache": str(cache.cache_root()),
        "calibration_rms_px": list(calib.rms_px),
        "models": list(models),
        "trained": trained,
        "sources": {m: vd.sources.get(m) for m in models},
        "calibration_source": vd.sources.get("<calibration>"),
        "seconds_per_part": {p: vd.seconds.get(p) for p in trained},
        "alike_within_model": within,
        "alike_across_models": across,
        "theta_modulo_half_turn": half_turn,
        "xy_ambiguity_m": {c: ex.by_class(c).xy_ambiguity for c in half_turn},
        "classes": [
            {
                "pose_class": e.pose_class,
                "part": e.part,
                "features": e.mean.tolist(),
                "spread": e.spread.tolist(),
                "faces": [t.face for t in e.templates],
                "corners": len(e.templates[0].corners),
                "holes": len(e.templates[0].holes_xy),
                "theta_period": e.theta_period,
            }
            for e in ex.exemplars
        ],
    }
    if args.json:
        emit_json(out)
    else:
        kept = [m for m in models if m not in trained]
        say(
            f"{len(ex.exemplars)} exemplars of {len(models)} part models: trained "
            + (", ".join(f"{p} {vd.seconds.get(p, 0):.1f} s" for p in trained) or "none")
            + (f"; up to date: {', '.join(f'{m} ({vd.sources[m]})' for m in kept)}" if kept else "")
            + f" (cache {cache.cache_root()}; --force retrains)"
        )
        say(
            f"overhead calibration (RMS {calib.rms_px[0]:.3f}, {calib.rms_px[1]:.3f} px; "
            f"{vd.sources.get('<calibration>')})"
        )
    return 0


def _show(args) -> int:
    from iras.sensing import VisionSensor
    from iras.sensing.draw import draw_gripper, draw_overhead
    from iras.sensing.png import write_png
    from iras.sim.cameras import CameraRenderer
    from iras.sim.cell import KinematicCell

    _check_seed(args.seed)
    out_dir = _out_dir(args.out)
    if getattr(args, "scenario", None):
        from iras.harness.scenario import load_scenario

        cell = KinematicCell(parts=dict(load_scenario(args.scenario).parts), seed=args.seed)
    else:
        cell = KinematicCell(seed=args.seed)
    cell.attach_camera("overhead", CameraRenderer("overhead"))
    cell.attach_camera("gripper", CameraRenderer("gripper"))
    truth = cell.throw(seed=args.seed)
    models = {n: m.name for n, m in cell.parts.items()}
    from iras.harness.vision import vision_for

    vd = vision_for(set(models.values()), progress=warn)
    vs = VisionSensor(cell, exemplars=vd.exemplars, calibration=vd.calibration, models=models)
    files, parts = [], []
    for part in sorted(truth):
        cls, x, y, theta = truth[part]
        entry = {
            "part": part,
            "model": models[part],
            "truth": {"pose_class": cls, "x": x, "y": y, "theta": theta},
        }
        # Other instances of the same model already located: not them again.
        avoid = [
            (e["detection"]["x"], e["detection"]["y"])
            for e in parts
            if e["model"] == models[part] and "detection" in e
        ]
        try:
            d = vs.locate(part, avoid_xy=avoid)
            # Instances of one model look alike: the truth is the nearest thrown instance of
            # the model not taken yet.
            used = {e.get("truth_instance") for e in parts}
            twin = min(
                (o for o in truth if models[o] == models[part] and o not in used),
                key=lambda o: math.hypot(d.x - truth[o][1], d.y - truth[o][2]),
                default=part,
            )
            cls, x, y, theta = truth[twin]
            entry["truth_instance"] = twin
            entry["truth"] = {"pose_class": cls, "x": x, "y": y, "theta": theta}
            entry["detection"] = {
                "pose_class": d.pose_class,
                "x": d.x,
                "y": d.y,
                "theta": d.theta,
                "ms": d.ms,
                "error_mm": 1000 * math.hypot(d.x - x, d.y - y),
                "error_deg": abs(
                    math.degrees(
                        math.remainder(d.theta - theta, d.info.get("theta_period", 2 * math.pi))
                    )
                ),
            }
        except SensingFailure as e:
            entry["failure"] = {"reason": e.reason, "detail": e.detail}
        tr = vs.last_trace
        if part == sorted(truth)[0]:
            files.append(
                _write(
                    out_dir / "overhead.png",
                    write_png,
                    draw_overhead(tr.overhead_image.pixels, tr.blobs),
                )
            )
        for i, look in enumerate(tr.looks):
            if look.image is None:
                continue
            obs = look.results[0].obs if look.results else None
            pose = None
            for r in look.results:
                if r.part == models[part]:
                    obs, pose = r.obs, r.pose
            if obs is None:
                continue
            name = f"gripper_{part}.png" if i == 0 else f"gripper_{part}_{i}.png"
            files.append(
                _write(out_dir / name, write_png, draw_gripper(look.image.pixels, obs, pose))
            )
        parts.append(entry)
    if args.json:
        emit_json({"ok": True, "seed": args.seed, "files": files, "parts": parts})
    else:
        for entry in parts:
            t = entry["truth"]
            if "detection" in entry:
                d = entry["detection"]
                say(
                    f"{entry['part']}: {d['pose_class']} at ({d['x']:.4f}, {d['y']:.4f}) m, theta {d['theta']:.4f} rad "
                    f"[truth {t['pose_class']}; error {d['error_mm']:.2f} mm, {d['error_deg']:.3f} deg; {d['ms']:.1f} ms]"
                )
            else:
                say(
                    f"{entry['part']}: not located ({entry['failure']['reason']}: {entry['failure']['detail']}) [truth {t['pose_class']}]"
                )
        for f in files:
            say(f"wrote {f}")
    return 0
