"""Issue 11, item 5: fixtures that touch. Each contact face pair must overlap its fixture face
by ``MIN_FIXTURE_CONTACT_AREA`` at the fixtured pose, or the pair is refused with the reason
(the pair, the area found, the minimum), up to the planner's no-plan reason.

The case of the issue: the peg standing on its shaft tip (25 mm) on the clamp's base plate
(z = 10 mm) has its head from z = 35 mm up, where the 25 mm jaws end, so a head side face on a
jaw meets it only along an edge: zero area.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from iras.geometry import fixture_pose_for, load_cell, load_fixture, load_part
from iras.geometry.cell import FixtureInstance
from iras.geometry.errors import FixturePoseError
from iras.geometry.fixture_pose import (
    InsufficientContact,
    check_contact_areas,
    clipped_triangle_areas,
    contact_areas,
    fixture_face_rectangle,
    solve_fixture_pose,
)
from iras.geometry.fixtures import FIXTURE_DIR
from iras.geometry.tolerances import CONTACT_SHRINK, MIN_FIXTURE_CONTACT_AREA

GOAL_PAIRS = (("bottom", "base"), ("yneg", "fixed_jaw"))
MM2 = 1e-6  # m² per mm²


# -- the clip ------------------------------------------------------------------------------


def _reference_area(tri, lo, hi) -> float:
    """Plain Sutherland–Hodgman of one triangle against the rectangle, then the shoelace."""
    poly = [tuple(p) for p in tri]
    for axis, bound, sign in ((0, lo[0], 1), (0, hi[0], -1), (1, lo[1], 1), (1, hi[1], -1)):
        out = []
        for k, p in enumerate(poly):
            q = poly[(k + 1) % len(poly)]
            dp, dq = sign * (p[axis] - bound), sign * (q[axis] - bound)
            if dp >= 0:
                out.append(p)
            if (dp >= 0) != (dq >= 0):
                s = dp / (dp - dq)
                out.append((p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])))
        poly = out
        if not poly:
            return 0.0
    x, y = np.array(poly).T
    return 0.5 * abs(float(x @ np.roll(y, -1) - np.roll(x, -1) @ y))


def test_clipped_areas_of_known_triangles():
    lo, hi = (0.0, 0.0), (2.0, 1.0)
    tris = np.array(
        [
            [[0.5, 0.2], [1.5, 0.2], [0.5, 0.8]],  # inside: 0.3
            [[3.0, 0.0], [4.0, 0.0], [3.0, 1.0]],  # outside: 0
            [[-1.0, 0.0], [1.0, 0.0], [-1.0, 2.0]],  # half of it over x >= 0 ... and y <= 1
            [[-10.0, -10.0], [10.0, -10.0], [0.0, 20.0]],  # covers the rectangle: 2
            [[0.0, 1.0], [2.0, 1.0], [1.0, 2.0]],  # on the top edge only: 0
            [[1.0, 0.5], [1.0, 0.5], [1.0, 0.5]],  # degenerate: 0
        ]
    )
    got = clipped_triangle_areas(tris, lo, hi)
    # the third: the part of the triangle x >= -1, y >= 0, x + y <= 1 in [0, 2] x [0, 1]: 0.5
    assert got == pytest.approx([0.3, 0.0, 0.5, 2.0, 0.0, 0.0], abs=1e-12)
    assert clipped_triangle_areas(np.zeros((0, 3, 2)), lo, hi).shape == (0,)
    # either winding
    assert clipped_triangle_areas(tris[:, ::-1], lo, hi) == pytest.approx(got, abs=1e-12)


def test_clipped_areas_agree_with_a_plain_sutherland_hodgman():
    rng = np.random.default_rng(1101)
    tris = rng.uniform(-1.0, 2.0, size=(500, 3, 2))
    lo, hi = (0.0, -0.25), (1.0, 0.5)
    got = clipped_triangle_areas(tris, lo, hi)
    ref = [_reference_area(t, lo, hi) for t in tris]
    assert np.allclose(got, ref, atol=1e-12)
    assert (got > 0).sum() > 100 and (got == 0).sum() > 10  # both kinds occur


# -- the fixture faces and the shipped goals -------------------------------------------------


def test_fixture_face_rectangles_of_the_clamp(clamp):
    k, ij, plane, lo, hi = fixture_face_rectangle(clamp, "base", 0.0)
    assert (k, ij, plane) == (2, (0, 1), pytest.approx(0.01))
    assert np.allclose(lo, [-0.08, -0.03]) and np.allclose(hi, [0.08, 0.11])
    k, ij, plane, lo, hi = fixture_face_rectangle(clamp, "fixed_jaw", 0.05)
    assert (k, ij, plane) == (1, (0, 2), pytest.approx(0.0))
    assert np.allclose(lo, [-0.07, 0.01]) and np.allclose(hi, [0.07, 0.035])
    k, ij, plane, lo, hi = fixture_face_rectangle(clamp, "moving_jaw", 0.05)
    assert (k, plane) == (1, pytest.approx(0.05))  # the moving jaw at the opening


@pytest.mark.parametrize(
    ("model", "areas_mm2"),
    [("block", (90 * 45, 90 * 25)), ("block2", (90 * 45, 90 * 25)), ("block6", (90 * 70, 90 * 25))],
)
def test_the_shipped_goal_pairs_touch_over_whole_faces(model, areas_mm2):
    """The goals' pairs (bottom on the base, yneg on the 25 mm high fixed jaw) are accepted,
    with the areas the faces give."""
    fp = fixture_pose_for(model, "clamp", GOAL_PAIRS)
    assert fp.contact_areas == pytest.approx(np.array(areas_mm2) * MM2, rel=1e-9)
    assert min(fp.contact_areas) > 50 * MIN_FIXTURE_CONTACT_AREA


def test_the_minimum_is_named_once_and_above_a_shrink_sliver():
    assert pytest.approx(20 * MM2) == MIN_FIXTURE_CONTACT_AREA
    jaw_length = 0.14  # the clamp's jaws
    assert CONTACT_SHRINK * jaw_length < MIN_FIXTURE_CONTACT_AREA


# -- refused and accepted pairs --------------------------------------------------------------


@pytest.mark.parametrize("side", ["yneg", "xneg", "ypos"])
@pytest.mark.parametrize("jaw", ["fixed_jaw", "moving_jaw"])
def test_the_peg_on_its_shaft_tip_is_refused(clamp, side, jaw):
    pairs = (("shaft_tip", "base"), (side, jaw))
    # the bare solver finds the pose: the head begins where the jaws end
    bare = solve_fixture_pose(load_part("peg"), clamp, pairs)
    assert bare.contact_areas is None
    assert bare.T_fixture_part[2, 3] == pytest.approx(0.010 + 0.025 + 0.030)  # head on top
    areas = contact_areas(load_part("peg"), clamp, bare)
    assert areas[0] == pytest.approx(np.pi * 0.012**2, rel=0.01)  # the tip disc on the base
    assert areas[1] == pytest.approx(0.0, abs=1e-12)  # an edge on the jaw
    with pytest.raises(InsufficientContact) as info:
        fixture_pose_for("peg", "clamp", pairs)
    err = info.value
    assert isinstance(err, FixturePoseError)
    assert err.areas == {(side, jaw): pytest.approx(0.0, abs=1e-12)}
    assert err.minimum == MIN_FIXTURE_CONTACT_AREA
    text = str(err)
    assert f"contact pair {side}-{jaw}: the part face overlaps the fixture face by 0.0 mm^2" in text
    assert "less than the 20.0 mm^2" in text and "MIN_FIXTURE_CONTACT_AREA" in text
    with pytest.raises(InsufficientContact):  # with the check asked of the bare solver
        solve_fixture_pose(load_part("peg"), clamp, pairs, check_contact=True)


def test_the_peg_on_its_bottom_or_side_is_accepted(clamp):
    # on its bottom (shaft up): the 30 mm head from z = 10 mm, 25 mm of it on the jaw
    fp = fixture_pose_for("peg", "clamp", [("bottom", "base"), ("yneg", "fixed_jaw")])
    assert fp.contact_areas == pytest.approx((45 * 40 * MM2, 45 * 25 * MM2), rel=1e-9)
    # lying on a side with the shaft tip on the jaw: the tip disc, partly below the jaw's top
    fp = fixture_pose_for("peg", "clamp", [("yneg", "base"), ("shaft_tip", "fixed_jaw")])
    assert MIN_FIXTURE_CONTACT_AREA < fp.contact_areas[1] < np.pi * 0.012**2
    # a minimum above what a pair has refuses it
    with pytest.raises(InsufficientContact, match="contact pair shaft_tip-fixed_jaw: "):
        check_contact_areas(load_part("peg"), clamp, fp, minimum=fp.contact_areas[1] + MM2)


def _clamp_with_jaw_top(tmp_path, top: float) -> FixtureInstance:
    """The shipped clamp with its fixed jaw reaching up to ``top`` (m) instead of 35 mm."""
    data = json.loads((FIXTURE_DIR / "clamp.json").read_text())
    jaw = next(b for b in data["boxes"] if b["id"] == "fixed_jaw")
    jaw["size"][2] = top - 0.01
    jaw["center"][2] = (top + 0.01) / 2
    face = next(f for f in data["faces"] if f["id"] == "fixed_jaw")
    face["point"][2] = jaw["center"][2]
    path = tmp_path / f"clamp_{round(top * 1e5)}.json"
    path.write_text(json.dumps(data))
    shipped = load_cell().fixture("clamp")
    return FixtureInstance("clamp", load_fixture(path), shipped.T_world_fixture)


@pytest.mark.parametrize(
    ("above", "accepted"),
    [(0.0002, False), (0.0004, False), (0.0005, True), (0.002, True)],
)
def test_a_sliver_below_the_minimum_is_refused(tmp_path, above, accepted):
    """A jaw reaching ``above`` m over the peg head's lower edge touches the 45 mm wide yneg
    face over 45 mm × ``above``: 9 and 18 mm² are refused, 22.5 and 90 mm² accepted."""
    fixture = _clamp_with_jaw_top(tmp_path, 0.035 + above)
    peg = load_part("peg")
    pairs = (("shaft_tip", "base"), ("yneg", "fixed_jaw"))
    fp = solve_fixture_pose(peg, fixture, pairs)
    area = contact_areas(peg, fixture, fp)[1]
    assert area == pytest.approx(0.045 * above, rel=1e-6)
    if accepted:
        fp = solve_fixture_pose(peg, fixture, pairs, check_contact=True)
        assert fp.contact_areas[1] == pytest.approx(area)
    else:
        with pytest.raises(InsufficientContact, match=f"{area / MM2:.1f} mm\\^2"):
            solve_fixture_pose(peg, fixture, pairs, check_contact=True)


# -- the planner's reason --------------------------------------------------------------------


def test_the_refusal_is_the_planners_no_plan_reason():
    from iras.planning import PlanningFailed, plan_goal

    with pytest.raises(PlanningFailed) as info:
        plan_goal("[fixtured(peg, clamp, [shaft_tip-base, yneg-fixed_jaw], _, _)]", use_cache=False)
    reason = info.value.reason
    assert "InsufficientContact" in reason
    assert (
        "contact pair yneg-fixed_jaw: the part face overlaps the fixture face by 0.0 mm^2" in reason
    )
    assert "less than the 20.0 mm^2" in reason
