"""The success conditions (conditions.py): sound bounds against Monte-Carlo sampling on random
boxes and poses, agreement with direct geometric checks, the paper's parts, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.geometry import load_cell, load_part
from iras.geometry.grasp_sets import fixture_ok_grasps, fixture_pose_for
from iras.geometry.grasps import pickup_grasps
from iras.geometry.stable_poses import placement_transform, pose_class
from iras.geometry.transforms import make_transform
from iras.uncertainty import (
    MateSetup,
    MissingVariables,
    check,
    fixture_box,
    fixture_condition,
    fixture_condition_for,
    gripper_box,
    held_box,
    mate_condition,
    object_box,
    pickup_condition,
    pickup_condition_for,
    rect_mate_condition,
    round_mate_condition,
)

from .cases import (
    fixture_case,
    pickup_case,
    rect_mate_case,
    round_mate_case,
    witness_extremes,
)

#: Random cases per condition kind and samples per case: 30 x 400 = 12 000 samples (plus the
#: boxes' vertices) per kind.
CASES, SAMPLES = 30, 400


def _makers(round_mate, rect_mates):
    return {
        "pickup": lambda rng: pickup_case(rng),
        "fixture": lambda rng: fixture_case(rng),
        "round": lambda rng: round_mate_case(rng, round_mate, rng.uniform(0.01, 0.3)),
        "rect": lambda rng: rect_mate_case(
            rng, rect_mates[int(rng.integers(2))], rng.uniform(0.01, 0.3)
        ),
    }


@pytest.mark.parametrize("kind", ["pickup", "fixture", "round", "rect"])
def test_conditions_bounds_sound_tight_and_agreeing(kind, round_mate, rect_mates, rng):
    """Per kind, over random boxes and poses (12 000 samples and the vertices):

    - no sample of an expression outside the check's [inf, sup];
    - the expressions equal their direct computation from 4x4 matrices;
    - a sample that satisfies the condition really succeeds (contact points between the jaws,
      peg within the clearance), and a box whose check holds has only successful samples;
    - the bounds are within 1 % (median 0.01 %) of extremes found at real points of the box.
    """
    make = _makers(round_mate, rect_mates)[kind]
    n_samples = n_holds = n_fail = 0
    gaps = []
    for _ in range(CASES):
        case = make(rng)
        cond, box = case.condition, case.box
        res = check(cond, box)
        pts = np.vstack([box.sample(rng, SAMPLES), box.vertices()[:1024]])
        v = cond.values(pts, box.names)
        n_samples += len(pts)
        assert (v >= res.inf).all() and (v <= res.sup).all()
        np.testing.assert_allclose(v, case.direct(pts), atol=1e-12)
        ok = cond.holds_at(pts, box.names)
        truth = case.truth(pts)
        assert truth[ok].all(), "a sample satisfies the condition but does not succeed"
        n_fail += int((~ok).sum())
        if res.holds:
            n_holds += 1
            assert ok.all() and truth.all()
        w = witness_extremes(cond, box)
        assert (w[0] >= res.inf).all() and (w[1] <= res.sup).all()
        wide = res.sup - res.inf > 1e-9
        gaps.append((((res.sup - w[1]) + (w[0] - res.inf)) / (res.sup - res.inf))[wide])
    gaps = np.concatenate(gaps)
    assert n_samples >= 10_000
    assert 0 < n_holds < CASES or kind in ("pickup",), (n_holds, CASES)
    assert n_fail > 0  # the boxes are wide enough that some samples fail
    assert np.median(gaps) < 1e-4 and np.max(gaps) < 0.01, (np.median(gaps), np.max(gaps))


def test_a_failed_check_is_rarely_a_false_alarm(round_mate, rect_mates, rng):
    """When a check fails, a real point of the box (at the extremes found by
    :func:`witness_extremes`) almost always violates the condition too."""
    makers = _makers(round_mate, rect_mates)
    failed = alarms = 0
    for kind in makers:
        for _ in range(15):
            case = makers[kind](rng)
            res = check(case.condition, case.box)
            if res.holds:
                continue
            failed += 1
            w = witness_extremes(case.condition, case.box)
            real = np.all((w[0] > case.condition.lo) & (w[1] < case.condition.hi))
            alarms += int(real)
    assert failed > 10
    assert alarms <= 0.05 * failed


def test_pickup_of_the_paper_block():
    """Eq. 11 with the block's top grasp: ε = (ω_g - ω_o) / 2 = 5 mm; sensing within ±2 mm and
    ±1° and the gripper within 0.5 mm and 0.5° keeps the grasp point within ε; ±4 mm, 2° does
    not."""
    block = load_part("block")
    cls = pose_class(block, "block_bottom")
    T_wo = placement_transform(cls, 0.4, (0.5, 0.2))
    grasp = next(g for g in pickup_grasps(block, cls) if g.T_part_tcp[2, 2] < -0.99)
    cond = pickup_condition_for(T_wo, grasp)
    assert cond.hi[0] == pytest.approx((grasp.pregrasp_opening - grasp.width) / 2)
    grip = gripper_box(dxg=0.0005, dyg=0.0005, dzg=0.0005, dthetag=math.radians(0.5))
    good = object_box(dx=0.002, dy=0.002, dtheta=math.radians(1.0)) | grip
    bad = object_box(dx=0.004, dy=0.004, dtheta=math.radians(2.0)) | grip
    assert check(cond, good).holds
    r = check(cond, bad)
    assert not r.holds and r.margin[0] < 0
    assert r.as_dict()["equation"] == "11"


def test_fixture_of_the_paper_block_in_the_clamp():
    """Eq. 12-13 for the block set into the clamp (placement 4 mm off the fixed jaw, width
    45 mm, opening 80 mm): the fixture point may be 4 mm short of the fixed jaw side and 31 mm
    on the open side."""
    block = load_part("block")
    clamp = load_cell().fixture("clamp")
    pose = fixture_pose_for("block", "clamp", (("bottom", "base"), ("yneg", "fixed_jaw")))
    grasp = fixture_ok_grasps(block, pose)[0]
    cond = fixture_condition_for(pose, clamp, grasp)
    zero = fixture_box() | gripper_box() | held_box()
    r = check(cond, zero)
    assert r.holds
    assert r.inf[0] == pytest.approx(pose.width / 2 + 0.004, abs=1e-9)
    assert r.margin[0] == pytest.approx(0.004, abs=1e-9)
    # a slip of the part in the gripper along y of 3 mm is fine, of 5 mm it is not when the
    # TCP's y points along the clamping axis
    k_tcp = grasp.T_part_tcp[:3, :3].T @ pose.T_fixture_part[:3, :3].T @ [0, 1, 0]
    axis = int(np.argmax(np.abs(k_tcp)))
    name = ("hx", "hy", "hz")[axis]
    assert check(cond, zero.replace({name: 0.003})).holds
    assert not check(cond, zero.replace({name: 0.005})).holds


def test_round_mate_of_the_paper_parts(round_mate):
    """Eq. 14-15 with the peg in the block's hole (clearance 1 mm): small errors pass, a held
    slip of 1 mm does not."""
    T_ref_base = make_transform(None, [0.0, 0.0225, 0.01])
    setup = MateSetup(
        round_mate, T_ref_base, make_transform(np.diag([1.0, -1.0, -1.0]), [0, 0, 0.05])
    )
    cond = mate_condition(setup)
    assert cond.equation == "14" and len(cond.expressions) == 32
    small = (
        object_box(dx=0.0002, dy=0.0002)
        | fixture_box(dxf=0.0001, dyf=0.0001, dthetaf=0.001)
        | gripper_box(dxg=0.0001, dyg=0.0001, dthetag=0.002)
        | held_box(hx=0.0001, hy=0.0001, hry=0.002)
    )
    assert check(cond, small).holds
    assert not check(cond, small.replace({"hx": 0.001})).holds
    with pytest.raises(MissingVariables):
        check(cond, object_box())


def test_bad_condition_input(round_mate, rect_mates):
    T = np.eye(4)
    with pytest.raises(InvalidValue) as e:
        pickup_condition(T, T, 0.05, 0.05)
    assert e.value.value == 0.05
    with pytest.raises(InvalidValue):
        pickup_condition(T, np.zeros((4, 4)), 0.05, 0.06)
    with pytest.raises(InvalidValue):
        fixture_condition(T, T, [0, 0, 0], [0, 1, 0], 0.0, 0.04, 0.05)
    with pytest.raises(InvalidValue):
        fixture_condition(T, T, [0, 0, 0], [0, 0, 0], 0.0, 0.08, 0.05)
    with pytest.raises(InvalidValue):
        round_mate_condition(MateSetup(rect_mates[0], T, T))
    with pytest.raises(InvalidValue):
        rect_mate_condition(MateSetup(round_mate, T, T))
    with pytest.raises(InvalidValue) as e:
        rect_mate_condition(MateSetup(rect_mates[0], T, T), twist_allowance=1.0)
    assert e.value.value == 1.0
    with pytest.raises(InvalidValue):
        round_mate_condition(MateSetup(round_mate, T, T), directions=3)
    with pytest.raises(InvalidValue):
        MateSetup(round_mate, np.full((4, 4), np.nan), T)
