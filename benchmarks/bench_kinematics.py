"""Benchmark of the kinematics layer: closed-form IK (batched and single-pose) side by side with
robotics-toolbox-python's ``Puma560.ikine_a`` (given the PUMA 762's lengths) and Pinocchio's
iterative IK on the same random reachable poses; FK round-trip error; ``reachable`` over a
grasp set with collisions; one collision check.

Run: ``.venv/bin/python benchmarks/bench_kinematics.py`` (``--quick`` for fewer repeats).
The last line of stdout is one JSON object with the figures of issue 4:
``ik_batch_us_per_pose`` (all 8 branches, batch of 10,000), ``ik_single_us`` (all branches
of one pose), ``rtb_ikine_a_us`` (one configuration per call, as rtb solves),
``pin_iterative_ik_us``, ``ik_speedup_vs_rtb`` (rtb / iras single), ``fk_roundtrip_max_err_m``
(every valid batch solution through Pinocchio's FK), ``reachable_grasp_set_ms`` (one pose,
100 grasps, collisions included), ``collision_check_us`` (one configuration against the cell),
plus a few context keys. Times are the best of several repeats of this process's CPU time
(the machine is shared; ``--wall`` for wall-clock time).
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from iras.geometry import grasps, load_part, placement_transform, stable_pose_classes
from iras.kinematics.collision import CollisionScene
from iras.kinematics.ik import solve_batch, solve_single
from iras.kinematics.iterative import solve_iterative
from iras.kinematics.model import DH_A, DH_D, Q_READY, dh_fk, load_puma762
from iras.kinematics.reach import GraspSet, reachable

SEED = 20261213
N_BATCH = 10_000


#: The clock of the figures: this process's CPU time. The machine is shared by several
#: agents (2 cores); CPU time does not count the time other processes hold the core, wall
#: time does (``--wall`` switches to ``time.perf_counter``).
CLOCK = time.process_time


def best_of(fn, repeats: int) -> float:
    """Best time (s) of ``repeats`` calls of ``fn`` on :data:`CLOCK`."""
    best = float("inf")
    for _ in range(repeats):
        t = CLOCK()
        fn()
        best = min(best, CLOCK() - t)
    return best


def rotation_error(R1, R2):
    E = np.swapaxes(R1, -1, -2) @ R2
    skew = np.stack(
        [E[..., 2, 1] - E[..., 1, 2], E[..., 0, 2] - E[..., 2, 0], E[..., 1, 0] - E[..., 0, 1]],
        axis=-1,
    )
    return np.arctan2(
        0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (np.trace(E, axis1=-2, axis2=-1) - 1.0)
    )


def rtb_puma762():
    """robotics-toolbox's Puma560 with the 762's lengths (d6 = 0: ikine_a's ik3 takes T's
    position as the wrist centre, the reference's pitfall; poses are of link6)."""
    import roboticstoolbox as rtb

    robot = rtb.models.DH.Puma560()
    links = robot.links
    links[0].d = 0.0  # base frame at the shoulder, as in iras
    links[1].a = float(DH_A[1])
    links[2].a = float(DH_A[2])
    links[2].d = float(DH_D[2])
    links[3].d = float(DH_D[3])
    links[5].d = 0.0
    return robot


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and poses")
    ap.add_argument("--wall", action="store_true", help="wall-clock times instead of CPU time")
    args = ap.parse_args()
    reps = 3 if args.quick else 7
    global CLOCK
    if args.wall:
        CLOCK = time.perf_counter

    robot = load_puma762()
    rng = np.random.default_rng(SEED)
    Q = rng.uniform(robot.lower, robot.upper, size=(N_BATCH, 6))
    T = dh_fk(Q)  # T_base_link6: reachable by construction
    out: dict[str, object] = {}

    # batched closed form, all 8 branches
    t = best_of(lambda: solve_batch(T), reps)
    out["ik_batch_us_per_pose"] = t / N_BATCH * 1e6
    sol = solve_batch(T)

    # FK round trip of every valid solution, by Pinocchio
    valid = sol.valid
    T_fk = robot.T_base_world @ robot.fk_batch(sol.q[valid], "link6")
    T_want = np.broadcast_to(T[:, None], (*valid.shape, 4, 4))[valid]
    out["fk_roundtrip_max_err_m"] = float(
        np.linalg.norm(T_fk[:, :3, 3] - T_want[:, :3, 3], axis=1).max()
    )
    out["fk_roundtrip_max_rot_err_rad"] = float(
        rotation_error(T_fk[:, :3, :3], T_want[:, :3, :3]).max()
    )
    out["ik_valid_solutions_per_pose"] = float(valid.sum(axis=1).mean())

    # single-pose scalar path (all branches of one pose per call)
    n_single = 500 if args.quick else 2000
    Ts = [T[i] for i in range(n_single)]

    def singles():
        for Ti in Ts:
            solve_single(Ti)

    out["ik_single_us"] = best_of(singles, reps) / n_single * 1e6

    # robotics-toolbox ikine_a (one configuration per call)
    n_rtb = 100 if args.quick else 300
    try:
        rtb_robot = rtb_puma762()
        from spatialmath import SE3

        poses = [SE3(T[i], check=False) for i in range(n_rtb)]
        cfgs = ["run", "rdn", "lun", "ldn"]
        ok = 0
        for i, P in enumerate(poses[:50]):
            r = rtb_robot.ikine_a(P, config=cfgs[i % 4])
            ok += bool(r.success)

        def rtb_calls():
            for i, P in enumerate(poses):
                rtb_robot.ikine_a(P, config=cfgs[i % 4])

        out["rtb_ikine_a_us"] = best_of(rtb_calls, max(2, reps // 2)) / n_rtb * 1e6
        out["rtb_success_rate"] = ok / 50
        out["ik_speedup_vs_rtb"] = out["rtb_ikine_a_us"] / out["ik_single_us"]
        import roboticstoolbox

        out["rtb_version"] = roboticstoolbox.__version__
    except Exception as exc:  # rtb missing or broken: report why, keep the other figures
        out["rtb_ikine_a_us"] = None
        out["ik_speedup_vs_rtb"] = None
        out["rtb_unavailable"] = f"{type(exc).__name__}: {exc}"

    # Pinocchio iterative IK from a start 0.1 rad (per joint, random sign) off the answer
    n_pin = 50 if args.quick else 200
    starts = Q[:n_pin] + rng.choice([-0.1, 0.1], size=(n_pin, 6))
    targets = robot.T_world_base @ T[:n_pin]
    iters = []

    def pin_calls():
        iters.clear()
        for q0, Tw in zip(starts, targets, strict=True):
            _, _, it = solve_iterative(
                robot,
                Tw,
                np.clip(q0, robot.lower, robot.upper),
                frame="link6",
                raise_on_failure=False,
            )
            iters.append(it)

    out["pin_iterative_ik_us"] = best_of(pin_calls, max(2, reps // 2)) / n_pin * 1e6
    out["pin_iterative_mean_iterations"] = float(np.mean(iters))

    # reachable over 100 grasps of a block on the table, a peg beside it, collisions included
    scene = CollisionScene(robot)
    block, peg = load_part("block"), load_part("peg")
    gs = grasps(block)
    chosen = GraspSet.of([gs[i] for i in np.linspace(0, len(gs) - 1, 100).astype(int)])
    T_block = placement_transform(stable_pose_classes(block)[1], 0.4, (0.75, -0.05))
    scene.set_part("block", block.mesh, T_block)
    scene.set_part(
        "peg", peg.mesh, placement_transform(stable_pose_classes(peg)[0], 0.0, (0.70, 0.15))
    )
    res = reachable(robot, scene, chosen, T_block, q_ref=Q_READY)
    t = best_of(lambda: reachable(robot, scene, chosen, T_block, q_ref=Q_READY), 3 * reps)
    out["reachable_grasp_set_ms"] = t * 1e3
    out["reachable_grasps"] = len(chosen)
    out["reachable_feasible"] = int(res.feasible.sum())

    # one configuration against the cell: over the table, gripper down near the block
    q = res.q_target[np.flatnonzero(res.feasible)[0]] if res.feasible.any() else Q_READY
    n_col = 200

    def col_calls():
        for _ in range(n_col):
            scene.collisions(q)

    out["collision_check_us"] = best_of(col_calls, reps) / n_col * 1e6
    out["clock"] = "perf_counter (wall)" if args.wall else "process_time (CPU)"
    out["python"] = platform.python_version()
    out["numpy"] = np.__version__
    print(json.dumps(out))


if __name__ == "__main__":
    main()
