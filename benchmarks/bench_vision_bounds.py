"""Coverage of the vision sensor's bounds (docs/noise.md): throw the default cell (block and
peg), locate each part with ``VisionSensor(noise=...)`` through the cell's cameras (camera
errors drawn by the cell inside ``--noise``) and count the detections whose
``PartDetection.bounds`` hold the truth (theta modulo the class's ``theta_period``).

Last stdout line: one JSON object (``located``, ``covered``, ``coverage``, ``worst_ratio``: the
largest error over its half-width, ``failures``, ``wrong_class``, median half-widths).

Usage: .venv/bin/python benchmarks/bench_vision_bounds.py [--cells 1000] [--seed 100000]
       [--noise camera_xy_mm=2,camera_theta_deg=0.5,pixel_sigma=6,blur_px=1.5]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import Counter

import numpy as np

from iras.errors import SensingFailure
from iras.interfaces.noise import parse_noise
from iras.sensing import VisionSensor
from iras.sim.cameras import CameraRenderer, settings_for_noise
from iras.sim.cell import KinematicCell


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cells", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=100000)
    ap.add_argument("--noise", default="")
    args = ap.parse_args(argv)
    spec = parse_noise(args.noise)
    st = settings_for_noise(spec)
    located = covered = wrong = 0
    worst = 0.0
    fails: Counter = Counter()
    hx, ht = [], []
    for k in range(args.cells):
        cell = KinematicCell(seed=args.seed + k, noise=spec)
        cell.attach_camera("overhead", CameraRenderer("overhead", st))
        cell.attach_camera("gripper", CameraRenderer("gripper", st))
        vs = VisionSensor(cell, noise=spec)
        thrown = next(e for e in cell.events if e.kind == "throw").data["parts"]
        for part, (cls, x, y, th) in thrown.items():
            try:
                d = vs.locate(part)
            except SensingFailure as e:
                fails[e.reason] += 1
                continue
            if d.pose_class != cls:
                wrong += 1
                continue
            (_, _, _), (x_hi, _, t_hi) = d.bounds
            h, t = x_hi - d.x, t_hi - d.theta
            ex, ey = abs(x - d.x), abs(y - d.y)
            et = abs(math.remainder(th - d.theta, d.info["theta_period"]))
            located += 1
            covered += ex <= h and ey <= h and et <= t
            worst = max(worst, ex / h, ey / h, et / t)
            hx.append(h)
            ht.append(t)
        if (k + 1) % 50 == 0:
            print(f"{k + 1}/{args.cells} cells: {covered}/{located} covered", file=sys.stderr)
    out = {
        "noise": spec.spec(),
        "located": located,
        "covered": covered,
        "coverage": covered / located if located else None,
        "worst_ratio": worst,
        "failures": dict(fails),
        "wrong_class": wrong,
        "median_half_xy_mm": float(np.median(hx)) * 1e3 if hx else None,
        "median_half_theta_deg": math.degrees(float(np.median(ht))) if ht else None,
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
