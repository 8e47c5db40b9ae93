"""Closed-form IK: every solution checked by Pinocchio's forward kinematics, the configuration
flags checked by their geometric meaning, limits by brute force, edge cases without NaN."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.kinematics.ik import CONFIGS, ArmGeometry, solve_batch, solve_single
from iras.kinematics.iterative import solve_iterative
from iras.kinematics.model import DH_A, DH_D, dh_fk
from iras.kinematics.tolerances import IK_ROUNDTRIP_POS_TOL, IK_ROUNDTRIP_ROT_TOL

UNLIMITED = ArmGeometry(lower=(-50.0,) * 6, upper=(50.0,) * 6)


def rotation_error(R1, R2):
    """Rotation angle (rad) of R1^T R2, batched, accurate near zero."""
    E = np.swapaxes(R1, -1, -2) @ R2
    skew = np.stack(
        [E[..., 2, 1] - E[..., 1, 2], E[..., 0, 2] - E[..., 2, 0], E[..., 1, 0] - E[..., 0, 1]],
        axis=-1,
    )
    return np.arctan2(
        0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (np.trace(E, axis1=-2, axis2=-1) - 1.0)
    )


def angle_diff(a, b):
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi)


@pytest.fixture(scope="module")
def targets(robot, random_q):
    """T_base_link6 of the random configurations, by Pinocchio."""
    return robot.T_base_world @ robot.fk_batch(random_q, "link6")


@pytest.fixture(scope="module")
def solutions(targets):
    return solve_batch(targets)


def test_every_valid_solution_round_trips_through_pinocchio(robot, targets, solutions):
    q, valid = solutions.q, solutions.valid
    assert np.all(np.isfinite(q))
    assert valid.any(axis=1).all()
    T = robot.T_base_world @ robot.fk_batch(q[valid], "link6")
    T_want = np.broadcast_to(targets[:, None], (*valid.shape, 4, 4))[valid]
    pos_err = np.linalg.norm(T[:, :3, 3] - T_want[:, :3, 3], axis=1)
    rot_err = rotation_error(T[:, :3, :3], T_want[:, :3, :3])
    assert pos_err.max() <= IK_ROUNDTRIP_POS_TOL
    assert rot_err.max() <= IK_ROUNDTRIP_ROT_TOL
    assert robot.within_limits(q[valid]).all()


def test_the_generating_configuration_is_among_the_solutions(random_q, solutions):
    d = angle_diff(solutions.q, random_q[:, None, :]).max(axis=2)
    d[~solutions.valid] = np.inf
    assert (d.min(axis=1) < 1e-8).all()


def test_unlimited_arm_has_eight_distinct_solutions(targets):
    sol = solve_batch(targets, arm=UNLIMITED)
    assert sol.valid.all()
    Q = sol.q
    for i, j in itertools.combinations(range(8), 2):
        assert (angle_diff(Q[:, i], Q[:, j]).max(axis=1) > 1e-6).all(), (i, j)
    T = dh_fk(Q)
    assert np.abs(T - targets[:, None]).max() < 1e-9


def test_configuration_flags_mean_what_they_say(robot, targets):
    sol = solve_batch(targets, arm=UNLIMITED)
    Q = sol.q.reshape(-1, 6)
    # arm: X (wrist centre along the upper arm's horizontal direction, in frame 1) > 0 for right
    T1 = dh_fk(np.concatenate([Q[:, :1], np.zeros((len(Q), 5))], axis=1))  # not used for X
    del T1
    q1 = Q[:, 0]
    w = np.broadcast_to(targets[:, None, :3, 3], (*sol.valid.shape, 3)).reshape(-1, 3)
    X = np.cos(q1) * w[:, 0] + np.sin(q1) * w[:, 1]
    # elbow: height of the elbow above the shoulder-wrist line, in the arm's vertical plane
    elbow = np.stack([DH_A[1] * np.cos(Q[:, 1]), DH_A[1] * np.sin(Q[:, 1])], axis=1)
    wrist = np.stack([X, w[:, 2]], axis=1)
    line_h = wrist[:, 1] * elbow[:, 0] / wrist[:, 0]
    above = elbow[:, 1] > line_h
    flags = np.array([CONFIGS[k] for k in range(8)] * len(targets))
    keep = np.abs(X) > 1e-6
    assert np.all((X[keep] > 0) == (flags[keep, 0] == "right"))
    assert np.all(above[keep] == (flags[keep, 1] == "up"))
    s5 = np.sin(Q[:, 4])
    keep5 = np.abs(s5) > 1e-9
    assert np.all((s5[keep5] > 0) == (flags[keep5, 2] == "noflip"))


def _brute_force_in_limits(q_raw, lower, upper):
    """True where some q + 2 pi k (k = -3..3) lies within the limits, per joint."""
    ks = np.arange(-3, 4) * 2 * np.pi
    cand = q_raw[..., None] + ks
    return ((cand >= lower[:, None] - 1e-9) & (cand <= upper[:, None] + 1e-9)).any(axis=-1)


def test_limits_keep_exactly_the_solutions_with_an_equivalent_in_range(robot, targets):
    raw = solve_batch(targets, arm=UNLIMITED)
    lim = solve_batch(targets)
    expect = _brute_force_in_limits(raw.q, robot.lower, robot.upper).all(axis=2)
    np.testing.assert_array_equal(lim.valid, expect)
    # the wrapped angles are equivalent to the raw ones
    d = angle_diff(lim.q, raw.q)[lim.valid]
    assert d.max() < 1e-9
    # about 30-40 % of the solutions of random poses fall outside the 762's limits
    assert 0.3 < 1 - lim.valid.mean() < 0.6


def test_joint4_and_6_pick_the_equivalent_nearest_the_reference(robot):
    q = np.array([0.3, 1.2, -1.0, np.radians(250.0), 0.7, np.radians(-200.0)])
    T = dh_fk(q)
    # with a zero reference the principal equivalents are chosen ...
    sol0 = solve_batch(T)
    d = angle_diff(sol0.q[0], q).max(axis=1)
    k = int(np.argmin(np.where(sol0.valid[0], d, np.inf)))
    assert sol0.q[0, k, 3] == pytest.approx(np.radians(250.0) - 2 * np.pi)
    assert sol0.q[0, k, 5] == pytest.approx(np.radians(-200.0) + 2 * np.pi)
    # ... and the ones near a reference beyond +-180 deg when asked
    sol = solve_batch(T, q_ref=q)
    assert sol.q[0, k, 3] == pytest.approx(np.radians(250.0))
    assert sol.q[0, k, 5] == pytest.approx(np.radians(-200.0))
    # a per-solution reference (K, 8, 6) is honoured too
    ref = np.zeros((1, 8, 6))
    ref[0, k] = q
    solk = solve_batch(T, q_ref=ref)
    assert solk.q[0, k, 3] == pytest.approx(np.radians(250.0))


def test_single_pose_path_equals_the_batch(targets, solutions, random_q):
    for i in range(300):
        ref = random_q[(i + 1) % len(random_q)] if i % 2 else None
        batch = solve_batch(targets[i], q_ref=ref)
        single = solve_single(targets[i], q_ref=ref)
        assert [k for k, _ in single] == list(np.flatnonzero(batch.valid[0]))
        for k, q in single:
            np.testing.assert_allclose(q, batch.q[0, k], atol=1e-12)


def test_out_of_reach_poses_give_no_solution_and_no_nan():
    T = np.tile(np.eye(4), (5, 1, 1))
    T[0, :3, 3] = [1.3, 0.0, 0.0]  # beyond a2 + d4 with the offset
    T[1, :3, 3] = [0.0, 0.0, 1.26]  # straight up, just beyond the 1.264 m stretch
    T[2, :3, 3] = [0.05, 0.05, 0.3]  # inside the shoulder-offset cylinder (r < d3)
    T[3, :3, 3] = [0.0, 0.19, 0.0]  # at the shoulder: forearm cannot fold back that far
    T[4, :3, 3] = [1e3, -1e3, 5.0]
    sol = solve_batch(T, arm=UNLIMITED)
    assert not sol.valid.any() and not sol.reached.any()
    assert np.all(sol.q == 0.0)
    for Ti in T:
        assert solve_single(Ti, arm=UNLIMITED) == []


def test_full_stretch_and_shoulder_singularity_round_trip():
    # elbow straight: q3 = -pi/2 (arm fully stretched), wrist centre on the reach sphere
    for q in ([0.4, 0.7, -np.pi / 2, 0.2, 0.5, -0.3], [0.0, np.pi / 2, -np.pi / 2, 0, 0.3, 0]):
        T = dh_fk(np.array(q))
        sol = solve_batch(T, arm=UNLIMITED)
        assert sol.valid[0].all()
        assert np.abs(dh_fk(sol.q[0]) - T).max() < 1e-9
    # wrist centre on the cylinder r = d3 about axis 1 (X = 0: both arms coincide)
    q = np.array([0.3, 0.0, 0.0, 0.1, 0.4, 0.2])
    q[1] = math.atan2(DH_A[1], DH_D[3])  # makes X = a2 c2 - d4 s23 vanish with q3 = 0
    T = dh_fk(q)
    assert math.hypot(*T[:2, 3]) == pytest.approx(DH_D[2], abs=1e-12)
    sol = solve_batch(T, arm=UNLIMITED)
    assert sol.valid[0].all()
    assert np.abs(dh_fk(sol.q[0]) - T).max() < 1e-9


def test_singular_wrist_keeps_reference_q4_and_round_trips():
    q = np.array([0.2, 1.0, -0.8, 0.0, 0.0, 0.0])
    for q4, q6 in [(0.0, 0.0), (0.9, -0.4), (2.0, 1.0)]:
        q[3], q[5] = q4, q6
        T = dh_fk(q)
        ref = np.array([0, 0, 0, 0.5, 0, 0])
        sol = solve_batch(T, q_ref=ref)
        assert sol.valid[0].any()
        assert np.all(np.isfinite(sol.q))
        assert np.abs(dh_fk(sol.q[0][sol.valid[0]]) - T).max() < 1e-9
        singular = np.abs(np.sin(sol.q[0, :, 4])) < 1e-9
        assert np.allclose(sol.q[0, singular & sol.valid[0], 3], 0.5)
    # nearly singular (q5 = 1e-9 rad): still exact
    q = np.array([0.2, 1.0, -0.8, 0.7, 1e-9, -0.3])
    sol = solve_batch(dh_fk(q))
    assert np.abs(dh_fk(sol.q[0][sol.valid[0]]) - dh_fk(q)).max() < 1e-9


def test_puma_560_lengths_with_forearm_offset_a3():
    """The closed form is general in a3: check it on the PUMA 560 (a3 = 20.3 mm)."""
    d = [0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0]
    a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0]
    al = [np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0.0]

    def fk560(Q):
        out = np.broadcast_to(np.eye(4), (*Q.shape[:-1], 4, 4)).copy()
        for j in range(6):
            c, s = np.cos(Q[..., j]), np.sin(Q[..., j])
            A = np.zeros((*Q.shape[:-1], 4, 4))
            ca, sa = np.cos(al[j]), np.sin(al[j])
            A[..., 0, :] = np.stack([c, -s * ca, s * sa, a[j] * c], -1)
            A[..., 1, :] = np.stack([s, c * ca, -c * sa, a[j] * s], -1)
            A[..., 2, 1], A[..., 2, 2], A[..., 2, 3], A[..., 3, 3] = sa, ca, d[j], 1.0
            out = out @ A
        return out

    arm = ArmGeometry(
        a2=0.4318, a3=0.0203, d3=0.15005, d4=0.4318, lower=(-50.0,) * 6, upper=(50.0,) * 6
    )
    rng = np.random.default_rng(5)
    Q = rng.uniform(-np.pi, np.pi, (500, 6))
    T = fk560(Q)
    sol = solve_batch(T, arm=arm)
    assert sol.valid.all()
    assert np.abs(fk560(sol.q) - T[:, None]).max() < 1e-9


def test_non_finite_pose_is_refused():
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(InvalidValue):
        solve_batch(T)
    with pytest.raises(InvalidValue):
        solve_single(T)


def test_iterative_ik_refines_and_falls_back(robot, random_q):
    rng = np.random.default_rng(3)
    # a local method: start in the same wrist family, away from the q5 = 0 singularity and
    # from the limits (a start across the singularity may converge to the flipped wrist)
    inner = (np.abs(random_q[:, 4]) > 0.3) & np.all(
        (random_q > robot.lower + 0.3) & (random_q < robot.upper - 0.3), axis=1
    )
    for q in random_q[inner][:20]:
        T = robot.fk(q, "tcp")
        q0 = np.clip(q + rng.normal(0.0, 0.1, 6), robot.lower, robot.upper)
        qs, err, _ = solve_iterative(robot, T, q0)
        assert err < 1e-12
        np.testing.assert_allclose(robot.fk(qs, "tcp"), T, atol=1e-10)
    # refinement: a closed-form answer perturbed by 1e-5 rad is pulled back onto the pose
    T = robot.fk(random_q[0], "link6")
    qs, err, iters = solve_iterative(robot, T, random_q[0] + 1e-5, frame="link6")
    assert err < 1e-12 and iters <= 5
