"""``iras vision``: train the 2-D vision module, or show what it sees (Sec. IX, Fig. 16).

- ``iras vision train [--views N] [--seed S]``: calibrate the overhead camera (two planes)
  and average exemplars of every stable pose class over rendered views; store both under
  ``iras/data/exemplars/``.
- ``iras vision show --seed N [--out DIR]``: throw the parts in the simulated cell (seed
  N), locate each with the vision module, and write PNGs of the overhead image (centroids)
  and of each gripper-camera image (boundary, corners, bisector searches, fiducial,
  principal axes) into DIR (default: the current folder).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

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
        "--json", action="store_true", default=argparse.SUPPRESS, help="print one JSON object"
    )
    s = sub.add_parser(
        "show", help="locate the thrown parts and write the cameras' pictures as PNGs"
    )
    s.add_argument("--seed", type=int, required=True, help="seed of the throw")
    s.add_argument("--out", default=".", help="folder for the PNGs (default: current folder)")
    s.add_argument(
        "--json", action="store_true", default=argparse.SUPPRESS, help="print one JSON object"
    )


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


def _train(args) -> int:
    from iras.sensing.exemplars import CALIBRATION_FILE, EXEMPLAR_FILE
    from iras.sensing.training import train
    from iras.sim.cameras import SimulatedStudio

    if args.views < 2:
        raise InvalidValue("--views", args.views, "must be at least 2")
    _check_seed(args.seed)
    progress = warn if args.json else say
    ex, calib = train(
        SimulatedStudio(), views_per_face=args.views, seed=args.seed, progress=progress
    )
    out = {
        "ok": True,
        "exemplars": str(EXEMPLAR_FILE),
        "calibration": str(CALIBRATION_FILE),
        "calibration_rms_px": list(calib.rms_px),
        "classes": [
            {
                "pose_class": e.pose_class,
                "part": e.part,
                "features": e.mean.tolist(),
                "spread": e.spread.tolist(),
                "faces": [t.face for t in e.templates],
                "corners": len(e.templates[0].corners),
                "theta_period": e.theta_period,
            }
            for e in ex.exemplars
        ],
    }
    if args.json:
        emit_json(out)
    else:
        say(f"stored {len(ex.exemplars)} exemplars in {EXEMPLAR_FILE}")
        say(
            f"overhead calibration (RMS {calib.rms_px[0]:.3f}, {calib.rms_px[1]:.3f} px) in {CALIBRATION_FILE}"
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
    cell = KinematicCell(seed=args.seed)
    cell.attach_camera("overhead", CameraRenderer("overhead"))
    cell.attach_camera("gripper", CameraRenderer("gripper"))
    truth = cell.throw(seed=args.seed)
    vs = VisionSensor(cell)
    files, parts = [], []
    for part in sorted(truth):
        cls, x, y, theta = truth[part]
        entry = {"part": part, "truth": {"pose_class": cls, "x": x, "y": y, "theta": theta}}
        try:
            d = vs.locate(part)
            entry["detection"] = {
                "pose_class": d.pose_class,
                "x": d.x,
                "y": d.y,
                "theta": d.theta,
                "ms": d.ms,
                "error_mm": 1000 * math.hypot(d.x - x, d.y - y),
                "error_deg": abs(math.degrees(math.remainder(d.theta - theta, 2 * math.pi))),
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
            for r in look.results:
                if r.part == part:
                    obs = r.obs
            if obs is None:
                continue
            name = f"gripper_{part}.png" if i == 0 else f"gripper_{part}_{i}.png"
            files.append(_write(out_dir / name, write_png, draw_gripper(look.image.pixels, obs)))
        parts.append(entry)
    if args.json:
        emit_json({"ok": True, "seed": args.seed, "files": files, "parts": parts})
    else:
        for e in parts:
            t = e["truth"]
            if "detection" in e:
                d = e["detection"]
                say(
                    f"{e['part']}: {d['pose_class']} at ({d['x']:.4f}, {d['y']:.4f}) m, theta {d['theta']:.4f} rad "
                    f"[truth {t['pose_class']}; error {d['error_mm']:.2f} mm, {d['error_deg']:.3f} deg; {d['ms']:.1f} ms]"
                )
            else:
                say(
                    f"{e['part']}: not located ({e['failure']['reason']}: {e['failure']['detail']}) [truth {t['pose_class']}]"
                )
        for f in files:
            say(f"wrote {f}")
    return 0
