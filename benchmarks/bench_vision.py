"""Benchmark of the 2-D vision module (issue 7).

Non-overlapping throws come from the simulated cell (:meth:`KinematicCell.throw`, every
part in a stable pose class drawn by its probability, uniform x, y, yaw in the throw
region); the cell's own cameras (``attach_camera``) render, and :class:`VisionSensor`
locates each part through ``take_image`` only. Its answer is compared with the throw's truth
(class, centre-of-mass x, y, yaw). Overlapping throws are built here (the cell refuses
them): the block anywhere in the throw region, the peg placed where their
footprints meet (the peg resting on the block, or the two touching), rendered by :class:`iras.sim.cameras_rig.CameraRig`; a trial counts as
detected when ``locate`` raises a SensingFailure with reason ``"overlap"``.

Figures (last stdout line, one JSON object):
  pose_class_accuracy   correct class over all non-overlapping locates (a failure counts wrong)
  position_error_mm_p99 99th percentile of the x, y error of the correct-class locates (mm)
  angle_error_deg_p99   99th percentile of the yaw error, modulo 2π (deg)
  overhead_ms, gripper_ms  median per part of the processing time of the overhead image
                        and of the gripper images of one locate (ms; rendering excluded)
  overlap_detected_rate share of overlapping trials reported as "overlap"

Usage: .venv/bin/python benchmarks/bench_vision.py [--throws 500] [--overlaps 100] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import Counter

import numpy as np

from iras.errors import SensingFailure
from iras.geometry import load_part, placement_transform, stable_pose_classes
from iras.sensing import VisionSensor
from iras.sim.cameras import CameraRenderer
from iras.sim.cameras_rig import CameraRig
from iras.sim.cell import KinematicCell
from iras.sim.footprint import footprint, separated
from iras.sim.scene import SceneObject


def non_overlapping(n: int, seed: int, log) -> dict:
    cell = KinematicCell(seed=seed)
    cell.attach_camera("overhead", CameraRenderer("overhead"))
    cell.attach_camera("gripper", CameraRenderer("gripper"))
    vs = VisionSensor(cell)
    ok = total = 0
    pos, ang, oh, gr = [], [], [], []
    fails: Counter = Counter()
    confusions: Counter = Counter()
    for k in range(n):
        truth = cell.throw(seed=seed * 100_000 + k)
        for part, (cls, x, y, theta) in truth.items():
            total += 1
            try:
                d = vs.locate(part)
            except SensingFailure as e:
                fails[e.reason] += 1
                log(f"throw {k} {part} ({cls}): {e}")
                continue
            oh.append(d.info["overhead_ms"])
            gr.append(d.info["gripper_ms"])
            if d.pose_class != cls:
                confusions[(cls, d.pose_class)] += 1
                log(f"throw {k} {part}: {cls} taken for {d.pose_class}")
                continue
            ok += 1
            pos.append(1000 * math.hypot(d.x - x, d.y - y))
            ang.append(abs(math.degrees(math.remainder(d.theta - theta, 2 * math.pi))))
            if ang[-1] > 1.0 or pos[-1] > 1.0:
                log(
                    f"throw {k} {part} ({cls}): error {pos[-1]:.2f} mm, {ang[-1]:.2f} deg; face {d.info['face']}, rms {1000 * d.info['corner_rms_m']:.2f} mm"
                )
        if (k + 1) % 50 == 0:
            log(f"{k + 1}/{n} throws: {ok}/{total} correct")
    return {
        "pose_class_accuracy": ok / total if total else 0.0,
        "position_error_mm_p99": float(np.percentile(pos, 99)) if pos else None,
        "angle_error_deg_p99": float(np.percentile(ang, 99)) if ang else None,
        "overhead_ms": float(np.median(oh)) if oh else None,
        "gripper_ms": float(np.median(gr)) if gr else None,
        "_failures": dict(fails),
        "_confusions": {f"{a}->{b}": v for (a, b), v in confusions.items()},
        "_position_error_mm_max": max(pos) if pos else None,
        "_angle_error_deg_max": max(ang) if ang else None,
    }


def _random_class(rng, part):
    classes = stable_pose_classes(part)
    p = np.array([c.probability for c in classes])
    return classes[int(rng.choice(len(classes), p=p / p.sum()))]


def _inside_convex(P: np.ndarray, q: np.ndarray) -> bool:
    e = np.roll(P, -1, axis=0) - P
    w = q - P
    return bool(np.all(e[:, 0] * w[:, 1] - e[:, 1] * w[:, 0] >= 0))


def overlapping_scene(rng: np.random.Generator, parts: dict, kind: str) -> list[SceneObject]:
    """Block and peg whose footprints meet, as they could lie after a throw: either the peg
    resting on the block's top face (its centre of mass above that face, possibly hanging
    over the edge), or the two touching side by side (footprints less than 0.5 mm apart,
    not interpenetrating)."""
    block, peg = parts["block"], parts["peg"]
    cb, cp = _random_class(rng, block), _random_class(rng, peg)
    xb = np.array([rng.uniform(0.6, 0.9), rng.uniform(-0.25, 0.25)])
    Tb = placement_transform(cb, float(rng.uniform(-math.pi, math.pi)), xb)
    P = footprint(block.mesh.vertices, Tb)
    yaw_p = float(rng.uniform(-math.pi, math.pi))
    if kind == "stacked":
        top = block.mesh.vertices @ Tb[:3, :3].T + Tb[:3, 3]
        z_top = float(top[:, 2].max())
        lo, hi = P.min(axis=0), P.max(axis=0)
        while True:
            q = rng.uniform(lo, hi)
            if _inside_convex(P, q):
                break
        Tp = placement_transform(cp, yaw_p, q)
        Tp[2, 3] += z_top
    else:
        a = rng.uniform(0, 2 * math.pi)
        u = np.array([math.cos(a), math.sin(a)])
        near, far = 0.0, 0.2  # centre distances: interpenetrating .. apart
        for _ in range(40):
            mid = 0.5 * (near + far)
            Q = footprint(peg.mesh.vertices, placement_transform(cp, yaw_p, xb + mid * u))
            if separated(P, Q, 0.0):
                far = mid
            else:
                near = mid
        Tp = placement_transform(cp, yaw_p, xb + (far + 1e-4) * u)
        Q = footprint(peg.mesh.vertices, Tp)
        assert separated(P, Q, 0.0) and not separated(P, Q, 0.0005)
    return [SceneObject("block", block.mesh, Tb, block), SceneObject("peg", peg.mesh, Tp, peg)]


def overlapping(n: int, seed: int, log) -> dict:
    """``n`` stacked trials (the figure) and ``n // 2`` touching ones (a check that no wrong
    pose comes back: touching parts the gripper camera separates may be located)."""
    from iras.sim.truth_sensor import placement_of

    rng = np.random.default_rng(seed + 7)
    parts = {p: load_part(p) for p in ("block", "peg")}
    detected = trials = 0
    outcomes: Counter = Counter()
    for kind, count in (("stacked", n), ("touching", n // 2)):
        for k in range(count):
            objs = overlapping_scene(rng, parts, kind)
            vs = VisionSensor(CameraRig(objs, seed=seed * 1000 + k))
            for obj in objs:
                part = obj.name
                trials += kind == "stacked"
                try:
                    d = vs.locate(part)
                except SensingFailure as e:
                    outcomes[f"{kind}:{e.reason}"] += 1
                    detected += kind == "stacked" and e.reason == "overlap"
                    continue
                cls, x, y, theta = (
                    placement_of(part, obj.T_world_object)
                    if kind == "touching"
                    else (None, 0, 0, 0)
                )
                right = (
                    d.pose_class == cls
                    and math.hypot(d.x - x, d.y - y) < 0.001
                    and abs(math.remainder(d.theta - theta, 2 * math.pi)) < math.radians(0.5)
                )
                outcomes[f"{kind}:located_{'right' if right else 'wrong'}"] += 1
                if not right:
                    log(
                        f"{kind} {k} {part}: located as {d.pose_class} at ({d.x:.4f}, {d.y:.4f}, {d.theta:.3f}); truth {cls} ({x:.4f}, {y:.4f}, {theta:.3f})"
                    )
    return {
        "overlap_detected_rate": detected / trials if trials else 0.0,
        "_overlap_outcomes": dict(outcomes),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--throws", type=int, default=500)
    ap.add_argument("--overlaps", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    t0 = time.time()
    a = non_overlapping(args.throws, args.seed, log)
    b = overlapping(args.overlaps, args.seed, log)
    details = {k: v for k, v in {**a, **b}.items() if k.startswith("_")}
    log(f"details: {json.dumps(details)}  ({time.time() - t0:.0f} s)")
    figures = {k: v for k, v in {**a, **b}.items() if not k.startswith("_")}
    order = [
        "pose_class_accuracy",
        "position_error_mm_p99",
        "angle_error_deg_p99",
        "overhead_ms",
        "gripper_ms",
        "overlap_detected_rate",
    ]
    print(json.dumps({k: figures[k] for k in order}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
