"""The Sec. V fixture pose solver: elementary roots, R = R2·R1, the clamp example of Fig. 8,
and the errors for coplanar or impossible face pairs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from iras.errors import InvalidValue, IrasError
from iras.geometry import load_cell, load_part
from iras.geometry.errors import CoplanarFacePairs, FixturePoseError, ImpossibleFacePairs
from iras.geometry.fixture_pose import (
    NoRoot,
    align_first_pair,
    fixture_rotation,
    solve_fixture_pose,
    solve_trig_brent,
    solve_trig_closed_form,
)
from iras.geometry.tolerances import FIXTURE_PLACEMENT_OFFSET
from iras.geometry.transforms import is_rotation, transform_points

RNG_SEED = 20261213
GOAL_PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]


def _unit(v):
    return v / np.linalg.norm(v)


def _random_pairs(rng, n):
    """n random (ξ1, ξ2, η1, η2, R_true) with -η_i = R_true ξ_i and ξ1, ξ2 far from parallel."""
    out = []
    while len(out) < n:
        x1, x2 = _unit(rng.normal(size=3)), _unit(rng.normal(size=3))
        if np.linalg.norm(np.cross(x1, x2)) < 0.05:
            continue
        R = Rotation.random(random_state=rng).as_matrix()
        out.append((x1, x2, -R @ x1, -R @ x2, R))
    return out


# -- a·cosθ + b·sinθ + c = 0 ------------------------------------------------------------


def test_trig_roots_brent_agree_with_closed_form_and_are_roots():
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(500):
        a, b = rng.normal(size=2)
        c = rng.uniform(-1, 1) * math.hypot(a, b)
        brent = solve_trig_brent(a, b, c)
        closed = solve_trig_closed_form(a, b, c)
        assert len(brent) == 2
        assert np.allclose(brent, closed, atol=1e-10)
        for t in brent:
            assert 0.0 <= t < 2 * math.pi
            assert abs(a * math.cos(t) + b * math.sin(t) + c) < 1e-12


def test_trig_double_root_and_no_root():
    # cos θ - 1 = 0 has the double root 0
    assert solve_trig_brent(1.0, 0.0, -1.0) == pytest.approx([0.0], abs=1e-12)
    assert solve_trig_brent(0.0, 2.0, -2.0) == pytest.approx([math.pi / 2], abs=1e-12)
    with pytest.raises(NoRoot):
        solve_trig_brent(1.0, 1.0, 2.0)
    with pytest.raises(NoRoot):
        solve_trig_closed_form(0.0, 0.0, 1.0)


# -- R1 and R = R2·R1 ---------------------------------------------------------------------


def test_first_pair_alignment_over_random_normals():
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(1000):
        xi, eta = _unit(rng.normal(size=3)), _unit(rng.normal(size=3))
        R1 = align_first_pair(xi, eta)
        assert is_rotation(R1, 1e-12)
        assert np.allclose(R1 @ xi, -eta, atol=1e-9)


def test_first_pair_alignment_special_directions():
    axes = [np.array(v, dtype=float) for v in np.vstack([np.eye(3), -np.eye(3)])]
    for xi in axes:
        for eta in axes:
            R1 = align_first_pair(xi, eta)
            assert is_rotation(R1, 1e-12)
            assert np.allclose(R1 @ xi, -eta, atol=1e-9), (xi, eta)


@pytest.mark.parametrize("method", ["brent", "closed"])
def test_fixture_rotation_random_pairs(method):
    rng = np.random.default_rng(RNG_SEED + 2)
    for x1, x2, e1, e2, R_true in _random_pairs(rng, 1000):
        R = fixture_rotation([x1, x2], [e1, e2], method)
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        assert np.abs(R @ x1 + e1).max() < 1e-9
        assert np.abs(R @ x2 + e2).max() < 1e-9
        # two non-parallel pairs fix the rotation: it is the one that made the data
        assert np.allclose(R, R_true, atol=1e-9)


def test_fixture_rotation_agrees_with_align_vectors():
    rng = np.random.default_rng(RNG_SEED + 3)
    for x1, x2, e1, e2, _ in _random_pairs(rng, 300):
        R = fixture_rotation([x1, x2], [e1, e2])
        ref, _ = Rotation.align_vectors(np.array([-e1, -e2]), np.array([x1, x2]))
        assert np.allclose(R, ref.as_matrix(), atol=1e-9)


def test_brent_and_closed_form_give_the_same_rotation():
    rng = np.random.default_rng(RNG_SEED + 4)
    for x1, x2, e1, e2, _ in _random_pairs(rng, 200):
        assert np.allclose(
            fixture_rotation([x1, x2], [e1, e2], "brent"),
            fixture_rotation([x1, x2], [e1, e2], "closed"),
            atol=1e-10,
        )


def test_fixture_rotation_axis_aligned_normals():
    # every pair of perpendicular axis directions, as a box meets a clamp
    axes = [np.array(v, dtype=float) for v in np.vstack([np.eye(3), -np.eye(3)])]
    for x1 in axes:
        for x2 in axes:
            if abs(x1 @ x2) > 0.5:
                continue
            for e1 in axes:
                for e2 in axes:
                    if abs(e1 @ e2) > 0.5:
                        continue
                    R = fixture_rotation([x1, x2], [e1, e2])
                    assert np.allclose(R @ x1, -e1, atol=1e-9)
                    assert np.allclose(R @ x2, -e2, atol=1e-9)
                    assert is_rotation(R, 1e-12)


def test_coplanar_pairs_raise():
    x = np.array([0.0, 0.0, 1.0])
    with pytest.raises(CoplanarFacePairs, match="parallel normals"):
        fixture_rotation([x, -x], [np.array([0, 0, 1.0]), np.array([0, 1.0, 0])])
    with pytest.raises(CoplanarFacePairs, match="fixture faces"):
        fixture_rotation([x, np.array([1.0, 0, 0])], [np.array([0, 1.0, 0]), np.array([0, 1.0, 0])])


def test_impossible_pairs_raise():
    # object faces at 90 degrees, fixture faces at 45 degrees
    with pytest.raises(ImpossibleFacePairs, match=r"90\.000 deg") as info:
        fixture_rotation(
            [np.array([1.0, 0, 0]), np.array([0, 1.0, 0])],
            [np.array([1.0, 0, 0]), _unit(np.array([1.0, 1.0, 0]))],
        )
    assert isinstance(info.value, IrasError)


# -- the clamp (Fig. 8) ------------------------------------------------------------------


def _face_plane_world(part, face_id, T_world_part):
    f = part.face(face_id)
    return T_world_part[:3, :3] @ f.normal, float(
        (T_world_part[:3, :3] @ f.normal) @ transform_points(T_world_part, f.point)
    )


def test_clamp_example_block_faces_touch_the_clamp(block, clamp):
    rng = np.random.default_rng(RNG_SEED + 5)
    first = None
    for _ in range(20):
        R0 = Rotation.random(random_state=rng).as_matrix()
        fp = solve_fixture_pose(block, clamp, GOAL_PAIRS, R_world_part0=R0)
        # the pose does not depend on where the block started
        if first is None:
            first = fp.T_world_fixtured
        assert np.allclose(fp.T_world_fixtured, first, atol=1e-9)
        # R of Sec. V maps the block normals (fixture frame, from R0) onto minus the jaw normals
        Rf = clamp.T_world_fixture[:3, :3]
        for pf, ff in GOAL_PAIRS:
            xi = Rf.T @ R0 @ block.face(pf).normal
            assert np.allclose(fp.R @ xi, -clamp.model.face(ff).normal, atol=1e-9)
    T = fp.T_world_fixtured
    Tw = clamp.T_world_fixture
    # bottom lies on the base plate, normals opposed
    n, d = _face_plane_world(block, "bottom", T)
    base = clamp.model.face("base")
    n_base = Tw[:3, :3] @ base.normal
    assert np.allclose(n, -n_base, atol=1e-9)
    assert d == pytest.approx(-(n_base @ transform_points(Tw, base.point)), abs=1e-9)
    # yneg lies on the fixed jaw
    n, d = _face_plane_world(block, "yneg", T)
    jaw = clamp.model.face("fixed_jaw")
    n_jaw = Tw[:3, :3] @ jaw.normal
    assert np.allclose(n, -n_jaw, atol=1e-9)
    assert d == pytest.approx(-(n_jaw @ transform_points(Tw, jaw.point)), abs=1e-9)
    # the width between the jaws is the block's y extent
    assert fp.width == pytest.approx(0.045, abs=1e-9)
    # PTm is FTm moved off the fixed jaw along the clamping axis, same orientation
    axis_w = Tw[:3, :3] @ clamp.model.clamping_axis
    assert np.allclose(fp.T_world_placed[:3, :3], T[:3, :3], atol=1e-12)
    assert np.allclose(fp.T_world_placed[:3, 3] - T[:3, 3], FIXTURE_PLACEMENT_OFFSET * axis_w)
    # centred on the datum along the jaws (x): centre of mass above the datum line
    com_f = transform_points(clamp.T_fixture_world, transform_points(T, block.center_mass))
    assert com_f[0] == pytest.approx(clamp.model.datum[0], abs=1e-9)


def test_fixture_pose_arrays_are_read_only_and_repeatable(block, clamp):
    a = solve_fixture_pose(block, clamp, GOAL_PAIRS)
    b = solve_fixture_pose(block, clamp, GOAL_PAIRS, Rotation.random(random_state=1).as_matrix())
    # every call solves afresh (nothing memoized): the pose agrees to rounding, whatever R_0
    assert np.allclose(a.T_world_fixtured, b.T_world_fixtured, rtol=0, atol=1e-12)
    assert np.array_equal(
        a.T_world_fixtured, solve_fixture_pose(block, clamp, GOAL_PAIRS).T_world_fixtured
    )
    for T in (a.R, a.T_fixture_part, a.T_world_placed, a.T_world_fixtured):
        with pytest.raises(ValueError):
            T[0, 0] = 0.0


def test_clamp_moving_jaw_pair_pushes_part_onto_fixed_jaw(block, clamp):
    fixed = solve_fixture_pose(block, clamp, GOAL_PAIRS)
    moving = solve_fixture_pose(block, clamp, [("bottom", "base"), ("ypos", "moving_jaw")])
    # ypos against the moving jaw is the same orientation as yneg against the fixed one
    assert np.allclose(moving.T_world_fixtured, fixed.T_world_fixtured, atol=1e-9)


def test_clamp_other_orientation_standing_on_a_side(block, clamp):
    fp = solve_fixture_pose(block, clamp, [("xneg", "base"), ("yneg", "fixed_jaw")])
    n, _ = _face_plane_world(block, "xneg", fp.T_world_fixtured)
    assert np.allclose(n, [0, 0, -1], atol=1e-9)
    assert fp.width == pytest.approx(0.045, abs=1e-9)


def test_clamp_errors_name_the_reason(block, clamp):
    with pytest.raises(CoplanarFacePairs):
        solve_fixture_pose(block, clamp, [("bottom", "base"), ("top", "fixed_jaw")])
    with pytest.raises(FixturePoseError, match="exactly two"):
        solve_fixture_pose(block, clamp, [("bottom", "base")])
    # the block's 90 mm length does not fit the 80 mm clamp
    with pytest.raises(FixturePoseError, match="wide between the jaws"):
        solve_fixture_pose(block, clamp, [("bottom", "base"), ("xneg", "fixed_jaw")])
    with pytest.raises(FixturePoseError, match="not planar"):
        solve_fixture_pose(block, clamp, [("hole_wall", "base"), ("yneg", "fixed_jaw")])
    with pytest.raises(IrasError, match="no face"):
        solve_fixture_pose(block, clamp, [("nosuch", "base"), ("yneg", "fixed_jaw")])
    with pytest.raises(IrasError, match="no face"):
        solve_fixture_pose(block, clamp, [("bottom", "nosuch"), ("yneg", "fixed_jaw")])


def test_all_block_face_pairs_in_a_turned_clamp(block, clamp):
    """Every pair of block faces against (base, fixed jaw), with the clamp turned to random
    yaws in the cell: either an IrasError that says why, or a pose whose faces touch."""
    from iras.geometry.cell import FixtureInstance
    from iras.geometry.transforms import make_transform, rotz

    rng = np.random.default_rng(RNG_SEED + 6)
    faces = [f.id for f in block.plane_faces() if f.id != "hole_floor"]
    solved = 0
    for _ in range(3):
        T_wf = make_transform(rotz(rng.uniform(-math.pi, math.pi)), [0.8, 0.3, 0.0])
        turned = FixtureInstance("clamp", clamp.model, T_wf)
        for a in faces:
            for b in faces:
                try:
                    fp = solve_fixture_pose(
                        block,
                        turned,
                        [(a, "base"), (b, "fixed_jaw")],
                        Rotation.random(random_state=rng).as_matrix(),
                    )
                except FixturePoseError as exc:
                    assert exc.reason
                    if a == b or block.face(a).normal @ block.face(b).normal < -0.5:
                        assert isinstance(exc, CoplanarFacePairs)
                    continue
                solved += 1
                for pf, ff in ((a, "base"), (b, "fixed_jaw")):
                    n, d = _face_plane_world(block, pf, fp.T_world_fixtured)
                    jf = clamp.model.face(ff)
                    nj = T_wf[:3, :3] @ jf.normal
                    assert np.allclose(n, -nj, atol=1e-9)
                    assert d == pytest.approx(-(nj @ transform_points(T_wf, jf.point)), abs=1e-9)
    # bottom/top/sides on the base against the 45 mm sides: at least these solve
    assert solved >= 3 * 6


def test_worked_example_of_the_docs(block, clamp):
    """docs/geometry.md's Fig. 8 example: the block on its yneg class face turned 30 deg."""
    from iras.geometry import placement_transform, pose_class
    from iras.geometry.fixture_pose.rotation import _align_first, _first_step, _to_z
    from iras.geometry.fixture_pose.trig import _ROOTS
    from iras.geometry.transforms import rotx, roty, rotz

    R0 = placement_transform(pose_class(block, "block_yneg"), math.radians(30))[:3, :3]
    xi1, xi2 = R0 @ block.face("bottom").normal, R0 @ block.face("yneg").normal
    assert np.allclose(xi1, [-0.5, math.sqrt(3) / 2, 0], atol=1e-12)
    assert np.allclose(xi2, [0, 0, -1], atol=1e-12)
    e1, e2 = clamp.model.face("base").normal, clamp.model.face("fixed_jaw").normal
    root = _ROOTS["brent"]
    R_hat1 = np.array(_first_step(tuple(xi1), tuple(e1), root))
    assert np.allclose(R_hat1, rotx(math.radians(90)), atol=1e-12)
    R1 = np.array(_align_first(tuple(xi1), tuple(e1), root))
    assert np.allclose(R1, roty(math.radians(-150)) @ R_hat1, atol=1e-12)
    assert np.allclose(R1 @ xi2, [0, 1, 0], atol=1e-12)
    assert np.allclose(np.array(_to_z(tuple(e1), root)), np.eye(3), atol=1e-12)
    R = fixture_rotation([xi1, xi2], [e1, e2])
    assert np.allclose(R @ R1.T, rotz(math.pi), atol=1e-12)
    assert np.allclose(R @ R0, np.eye(3), atol=1e-12)
    fp = solve_fixture_pose(block, clamp, GOAL_PAIRS, R0)
    assert np.allclose(fp.T_world_fixtured[:3, 3], [0.75, 0.5725, 0.010], atol=1e-12)
    assert np.allclose(fp.T_world_placed[:3, 3], [0.75, 0.5765, 0.010], atol=1e-12)


# -- scipy's private brentq and the public fallback ---------------------------------------


def test_public_brentq_fallback_gives_the_same_roots(monkeypatch):
    import iras.geometry.fixture_pose.trig as fpm

    rng = np.random.default_rng(RNG_SEED + 7)
    coeffs = [
        (a, b, rng.uniform(-0.9, 0.9) * math.hypot(a, b)) for a, b in rng.normal(size=(50, 2))
    ]
    private = np.array([solve_trig_brent(*c) for c in coeffs])
    x1, x2, e1, e2, R_true = _random_pairs(rng, 1)[0]
    # a scipy without the private routine
    monkeypatch.setattr(fpm, "_c_brentq", None)
    assert np.allclose([solve_trig_brent(*c) for c in coeffs], private, rtol=0, atol=1e-12)
    assert np.allclose(fixture_rotation([x1, x2], [e1, e2]), R_true, atol=1e-9)
    # a scipy whose private routine has another signature: the first TypeError switches to
    # the public brentq for good
    calls = []

    def changed_signature(*args):
        calls.append(args)
        raise TypeError("_brentq() takes 7 positional arguments")

    monkeypatch.setattr(fpm, "_c_brentq", changed_signature)
    assert np.allclose([solve_trig_brent(*c) for c in coeffs], private, rtol=0, atol=1e-12)
    assert len(calls) == 1 and fpm._c_brentq is None


def test_private_brentq_is_used_when_present():
    import iras.geometry.fixture_pose.trig as fpm

    # the fast path is the one measured by benchmarks/bench_geometry.py: keep it working
    assert fpm._c_brentq is not None
    assert fpm._brent(0.0, math.pi, (1.0, 0.0, 0.0)) == pytest.approx(math.pi / 2, abs=1e-14)


# -- bad input: an IrasError that names what, never a raw traceback -----------------------


NAN = float("nan")


@pytest.mark.parametrize(
    "xi, eta, what",
    [
        ([[NAN, 0, 0], [0, 1, 0]], [[1, 0, 0], [0, 1, 0]], "object normals xi"),
        ([[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [0, 1, 0]], "zero vector"),
        ([[1, 0], [0, 1, 0]], [[1, 0, 0], [0, 1, 0]], "expected"),
        ([[1, 0, 0]], [[1, 0, 0]], "two normals"),
        ([[1, 0, 0], [0, 1, 0]], [[1, 0, 0], [0, math.inf, 0]], "fixture normals eta"),
    ],
)
def test_fixture_rotation_bad_normals(xi, eta, what):
    with pytest.raises(InvalidValue, match=what):
        fixture_rotation(xi, eta)


def test_bad_orientations_and_methods_raise_invalid_value(block, clamp):
    R_nan = np.eye(3)
    R_nan[1, 1] = NAN
    for R0, why in (
        (R_nan, "NaN"),
        (2 * np.eye(3), "orthonormal"),
        (np.eye(4), "shape"),
        (np.diag([1.0, 1.0, -1.0]), "det"),
    ):
        with pytest.raises(InvalidValue, match=f"R_world_part0.*{why}") as info:
            solve_fixture_pose(block, clamp, GOAL_PAIRS, R0)
        assert "\n" not in str(info.value)  # one line for the CLI
    with pytest.raises(InvalidValue, match="root finder"):
        solve_fixture_pose(block, clamp, GOAL_PAIRS, method="newton")
    with pytest.raises(InvalidValue, match="eta_1"):
        align_first_pair([1.0, 0.0, 0.0], [NAN, 0.0, 0.0])
    from iras.geometry.cell import FixtureInstance

    T = np.eye(4)
    T[0, 3] = NAN
    with pytest.raises(InvalidValue, match="T_world_fixture of fixture 'clamp'"):
        FixtureInstance("clamp", clamp.model, T)


def _unchecked_fixtured_pose(part, clamp, pairs):
    """T_fixture_part and Wo of the pairs on the fixed faces, built independently of the
    solver's placement code and without any collision check."""
    pf = [part.face(x) for x, _ in pairs]
    ff = [clamp.model.face(y) for _, y in pairs]
    R = fixture_rotation([f.normal for f in pf], [f.normal for f in ff])  # part frame = R_0
    verts = np.asarray(part.mesh.vertices) @ R.T
    width = float(np.ptp(verts @ clamp.model.clamping_axis))
    free = np.cross(ff[0].normal, ff[1].normal)
    rhs = [float(f.normal @ f.point) + p.offset for f, p in zip(ff, pf, strict=True)]
    rhs.append(float(free @ (clamp.model.datum - R @ part.center_mass)))
    t = np.linalg.solve(np.array([ff[0].normal, ff[1].normal, free]), np.array(rhs))
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T, width


def test_penetration_verdicts_agree_with_the_exact_check_on_every_box():
    """The solver sends only boxes the part's bounding box overlaps to python-fcl; its
    verdict must be the one of the exact check of the part against every (shrunk) box."""
    from iras.geometry.collision import part_collider
    from iras.geometry.tolerances import CONTACT_SHRINK

    clamp = load_cell().fixture("clamp")
    counts = {True: 0, False: 0}
    for name in ("block", "peg"):
        part = load_part(name)
        faces = [f.id for f in part.plane_faces()]
        for a in faces:
            for b in faces:
                pairs = [(a, "base"), (b, "fixed_jaw")]
                try:
                    fp = solve_fixture_pose(part, clamp, pairs)
                    T_fp, width, hit = fp.T_fixture_part, fp.width, False
                except FixturePoseError as exc:
                    if "penetrate" not in exc.reason:
                        continue
                    (T_fp, width), hit = _unchecked_fixtured_pose(part, clamp, pairs), True
                boxes = [
                    (np.maximum(s - 2 * CONTACT_SHRINK, 1e-6), T)
                    for _, s, T in clamp.model.boxes_at(width)
                ]
                assert part_collider(part).collides_at(T_fp, boxes) == hit, (name, pairs)
                counts[hit] += 1
    assert counts[True] >= 8 and counts[False] >= 8


def test_table_check_in_a_tilted_fixture(block, clamp):
    """A fixture tilted about its x axis: the part is rejected exactly when a vertex of it,
    at the pose the pairs give, is below the table top."""
    from iras.geometry.cell import FixtureInstance
    from iras.geometry.tolerances import CONTACT_SHRINK
    from iras.geometry.transforms import make_transform, rotx

    T_fp, _ = _unchecked_fixtured_pose(block, clamp, GOAL_PAIRS)
    verdicts = set()
    for tilt in np.radians([-40.0, -20.0, 0.0, 20.0, 40.0]):
        for z in (0.0, 0.01, 0.04):
            T_wf = make_transform(rotx(tilt), [0.75, 0.55, z])
            z_min = float(
                transform_points(T_wf @ T_fp, np.asarray(block.mesh.vertices))[:, 2].min()
            )
            try:
                fp = solve_fixture_pose(
                    block, FixtureInstance("clamp", clamp.model, T_wf), GOAL_PAIRS
                )
            except FixturePoseError as exc:
                assert "below the table" in exc.reason and z_min < -CONTACT_SHRINK, (tilt, z)
                verdicts.add(False)
                continue
            assert z_min >= -CONTACT_SHRINK, (tilt, z)
            assert np.allclose(fp.T_world_fixtured, T_wf @ T_fp, atol=1e-12)
            verdicts.add(True)
    assert verdicts == {True, False}


# -- regression: the solver against a straightforward reference of the same algorithm ------
# The reference below is written plainly (numpy matrices, the public scipy.optimize.brentq,
# every vertex, every fixture box to python-fcl, no broad phase); it agreed with the solver
# to 1e-12 on these cases before the solver's fast path was written, and must still.


def _ref_root(a, b, c, branch):
    from scipy.optimize import brentq

    from iras.geometry.tolerances import BRENT_XTOL, TRIG_DOUBLE_ROOT_TOL

    r = math.hypot(a, b)
    if r <= TRIG_DOUBLE_ROOT_TOL:
        assert abs(c) <= TRIG_DOUBLE_ROOT_TOL
        return 0.0
    assert abs(c) <= r + TRIG_DOUBLE_ROOT_TOL
    phi = math.atan2(b, a)
    if abs(c) >= r * (1.0 - 8 * np.finfo(float).eps):  # a double root up to rounding: the extremum
        th = phi if c < 0 else phi + math.pi
    elif abs(c) < r - TRIG_DOUBLE_ROOT_TOL:
        lo = phi + branch * math.pi
        th = brentq(
            lambda t: a * math.cos(t) + b * math.sin(t) + c, lo, lo + math.pi, xtol=BRENT_XTOL
        )
    else:
        d = math.acos(max(-1.0, min(1.0, -c / r)))
        th = phi + d if branch == 0 else phi - d
    return th % (2 * math.pi)


def _ref_rotation(x1, x2, e1, e2):
    from iras.geometry.transforms import rotx, roty, rotz

    x, y, z = x1
    ty = -e1[1]
    if ty * ty <= y * y + z * z + 1e-12:
        R_hat = rotx(_ref_root(y, -z, -ty, 0))
    elif ty * ty <= x * x + y * y + 1e-12:
        R_hat = rotz(_ref_root(y, x, -ty, 0))
    else:
        Rz = rotz(_ref_root(x, -y, 0.0, 0))
        w = Rz @ x1
        R_hat = rotx(_ref_root(w[1], -w[2], -ty, 0)) @ Rz
    vx, _, vz = R_hat @ x1
    if math.hypot(vx, vz) <= 1e-12:
        R1 = R_hat
    else:
        R1 = roty(_ref_root(vx, vz, e1[0], 0 if -e1[2] <= 0.0 else 1)) @ R_hat
    Rx = rotx(_ref_root(e1[1], -e1[2], 0.0, 0)) if math.hypot(e1[1], e1[2]) > 1e-12 else np.eye(3)
    w = Rx @ e1
    R_hat2 = roty(_ref_root(w[0], w[2], 0.0, 1)) @ Rx
    s, t = R_hat2 @ R1 @ x2, R_hat2 @ -e2
    psi = math.atan2(t[1], t[0]) - math.atan2(s[1], s[0])
    return R_hat2.T @ rotz(psi) @ R_hat2 @ R1


def _ref_fixture_pose(part, fixture, pairs, R0):
    """(R, T_fixture_part, T_world_placed, T_world_fixtured, width) or the failure's kind."""
    from iras.geometry.collision import part_collider
    from iras.geometry.tolerances import CONTACT_SHRINK

    model = fixture.model
    pf = [part.face(a) for a, _ in pairs]
    ff = [model.face(b) for _, b in pairs]
    if any(f.kind != "plane" for f in pf):
        return "not planar"
    Tw = fixture.T_world_fixture
    M = Tw[:3, :3].T @ R0
    x1, x2 = (_unit(M @ f.normal) for f in pf)
    e1, e2 = (_unit(f.normal) for f in ff)
    if np.linalg.norm(np.cross(x1, x2)) < 1e-6 or np.linalg.norm(np.cross(e1, e2)) < 1e-6:
        return CoplanarFacePairs
    if abs(x1 @ x2 - e1 @ e2) > 1e-6:
        return ImpossibleFacePairs
    R = _ref_rotation(x1, x2, e1, e2)
    R_fp = R @ M
    verts = np.asarray(part.mesh.vertices, dtype=float) @ R_fp.T  # fixture axes, t = 0
    width = float(np.ptp(verts @ model.clamping_axis))
    if width > model.max_opening - FIXTURE_PLACEMENT_OFFSET + 1e-12:
        return "wide between the jaws"
    rows, rhs = [], []
    for p, f in zip(pf, ff, strict=True):
        if f.moves:
            jaw = model.fixed_jaw
            if abs(-(f.normal @ (R_fp @ p.point)) - (verts @ -f.normal).max()) > 1e-6:
                return "outermost face"
            rows.append(jaw.normal)
            rhs.append(float(jaw.normal @ jaw.point) - (verts @ jaw.normal).min())
        else:
            rows.append(f.normal)
            rhs.append(float(f.normal @ f.point) + float(p.normal @ p.point))
    free = _unit(np.cross(rows[0], rows[1]))
    rows.append(free)
    rhs.append(float(free @ (model.datum - R_fp @ part.center_mass)))
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R_fp, np.linalg.solve(np.array(rows), np.array(rhs))
    boxes = [(np.maximum(s - 2 * CONTACT_SHRINK, 1e-6), Tb) for _, s, Tb in model.boxes_at(width)]
    if part_collider(part).collides_at(T, boxes):
        return "penetrate"
    T_wf = Tw @ T
    if (np.asarray(part.mesh.vertices) @ T_wf[:3, :3].T + T_wf[:3, 3])[
        :, 2
    ].min() < -CONTACT_SHRINK:
        return "below the table"
    T_wp = T_wf.copy()
    T_wp[:3, 3] += FIXTURE_PLACEMENT_OFFSET * (Tw[:3, :3] @ model.clamping_axis)
    return R, T, T_wp, T_wf, width


def _regression_cases(n=200):
    """n random (part, fixture, pairs, R_0): the paper's parts, the clamp at its cell pose
    and turned or tilted, pairs biased towards ones that solve."""
    from iras.geometry.cell import FixtureInstance
    from iras.geometry.transforms import make_transform, rotx, rotz

    rng = np.random.default_rng(RNG_SEED + 9)
    clamp = load_cell().fixture("clamp")
    fixtures = [clamp] + [
        FixtureInstance(
            "clamp",
            clamp.model,
            make_transform(
                rotz(rng.uniform(-3, 3)) @ rotx(rng.uniform(-0.6, 0.6)),
                [0.8, 0.3, rng.uniform(0.0, 0.05)],
            ),
        )
        for _ in range(3)
    ]
    parts = [load_part("block"), load_part("peg")]
    jaw_pairs = [
        ("base", "fixed_jaw"),
        ("base", "moving_jaw"),
        ("fixed_jaw", "base"),
        ("moving_jaw", "fixed_jaw"),
    ]
    cases = []
    for _ in range(n):
        part = parts[rng.integers(2)]
        faces = (
            [f.id for f in part.faces.values()]
            if rng.random() < 0.1
            else [f.id for f in part.plane_faces()]
        )
        a, b = rng.choice(faces, 2)
        j1, j2 = jaw_pairs[rng.integers(len(jaw_pairs))]
        cases.append(
            (
                part,
                fixtures[rng.integers(len(fixtures))],
                [(str(a), j1), (str(b), j2)],
                Rotation.random(random_state=rng).as_matrix(),
            )
        )
    return cases


def test_regression_against_the_reference_on_random_cases():
    kinds = {}
    for part, fixture, pairs, R0 in _regression_cases():
        ref = _ref_fixture_pose(part, fixture, pairs, R0)
        if isinstance(ref, tuple):
            fp = solve_fixture_pose(part, fixture, pairs, R0)
            for got, want in zip(
                (fp.R, fp.T_fixture_part, fp.T_world_placed, fp.T_world_fixtured, fp.width),
                ref,
                strict=True,
            ):
                assert np.allclose(got, want, rtol=0, atol=1e-12), (part.name, pairs)
            assert fp.open_opening == fixture.model.max_opening
            kind = "solved"
        else:
            with pytest.raises(FixturePoseError) as info:
                solve_fixture_pose(part, fixture, pairs, R0)
            if isinstance(ref, str):
                assert ref in info.value.reason, (part.name, pairs, info.value.reason)
            else:
                assert type(info.value) is ref, (part.name, pairs)
            kind = ref if isinstance(ref, str) else ref.__name__
        kinds[kind] = kinds.get(kind, 0) + 1
    assert kinds.get("solved", 0) >= 40, kinds
    assert len(kinds) >= 4, kinds


def test_input_forms_give_the_same_pose(block, clamp):
    """Lists or an integer array for R_0, prefixed face ids and pairs as lists take the
    validating path and give the same pose as the plain float array and tuples."""
    R0 = Rotation.from_euler("z", 90, degrees=True).as_matrix().round()
    want = solve_fixture_pose(block, clamp, (("bottom", "base"), ("yneg", "fixed_jaw")), R0)
    for R, pairs in (
        (R0.tolist(), GOAL_PAIRS),
        (R0.astype(int), GOAL_PAIRS),
        (R0, [["block_bottom", "base"], ["block_yneg", "fixed_jaw"]]),
    ):
        got = solve_fixture_pose(block, clamp, pairs, R)
        assert np.array_equal(got.T_world_fixtured, want.T_world_fixtured)
        assert np.array_equal(got.R, want.R)
    with pytest.raises(InvalidValue, match="not orthonormal"):
        solve_fixture_pose(block, clamp, GOAL_PAIRS, 2 * R0)
