"""The grasp-placement graph G* (Sec. VIII): vertices, edge labels, cache, regrasp paths,
the feasibility filter and the regrasp statistics of random throws."""

from __future__ import annotations

import itertools
import json
import math
import pickle

import networkx as nx
import numpy as np
import pytest

from iras.errors import InvalidValue
from iras.geometry import gstar as gs
from iras.geometry.errors import NoRegraspPath, UnknownName
from iras.geometry.grasp_sets import fixture_grasps, mate_grasps
from iras.geometry.grasps import (
    GraspQuantization,
    grasp_by_id,
    grasp_is_free,
    grasps,
    pickup_grasps,
)
from iras.geometry.gstar import store as gstore
from iras.geometry.parts import load_part, part_path
from iras.geometry.stable_poses import canonicalize, part_symmetries, pose_class
from iras.geometry.transforms import make_transform, rotz

FIXTURE_PAIRS = (("bottom", "base"), ("yneg", "fixed_jaw"))  # as iras/logic/prolog/goals.pl uses


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    d = tmp_path_factory.mktemp("iras-cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("IRAS_CACHE_DIR", str(d))
        gs.clear_memory_cache()
        yield d
    gs.clear_memory_cache()


@pytest.fixture(scope="module")
def block_g(cache):
    return gs.load_gstar("block")


@pytest.fixture(scope="module")
def peg_g(cache):
    return gs.load_gstar("peg")


@pytest.fixture(scope="module")
def block_goal():
    return {g.id for g in fixture_grasps("block", "clamp", FIXTURE_PAIRS)}


@pytest.fixture(scope="module")
def peg_goal():
    return {g.id for g in mate_grasps("peg", "peg_in_block_hole", "clamp", FIXTURE_PAIRS)}


# -- vertices and feasibility ---------------------------------------------------------------
@pytest.mark.parametrize("name", ["block", "peg"])
def test_vertices_are_resting_placements_of_every_class_and_yaw(cache, name):
    g = gs.load_gstar(name)
    part = load_part(name)
    assert g.n_yaw == round(2 * math.pi / g.yaw_step) == 12
    assert g.n_vertices == len(g.classes) * g.n_yaw == len(g.placements)
    assert len(g.classes) >= 3
    verts = np.asarray(part.mesh.vertices)
    for v, p in enumerate(g.placements):
        assert g.vertex(p.cls, p.k) == v
        T = g.T_world_part(v, g.regrasp_xy)
        z = verts @ T[2, :3] + T[2, 3]
        assert abs(z.min()) < 1e-9  # resting on the table
        cls, yaw, _ = canonicalize(part, T)
        assert cls.name == p.cls
        assert abs(math.remainder(yaw - p.yaw, 2 * math.pi)) < 1e-9
        com = T[:3, :3] @ part.center_mass + T[:3, 3]
        np.testing.assert_allclose(com[:2], g.regrasp_xy, atol=1e-9)


@pytest.mark.parametrize("name", ["block", "peg"])
def test_feasible_grasps_are_exactly_those_free_of_the_table(cache, name):
    """Checked box by box with geometry's own grasp_is_free at every vertex pose (a different
    code path from the vectorized build), in both directions."""
    g = gs.load_gstar(name)
    part = load_part(name)
    all_grasps = grasps(part)
    assert list(g.grasp_ids) == [x.id for x in all_grasps]
    for v in range(0, g.n_vertices, 5):
        T = g.T_world_part(v, g.regrasp_xy)
        free = {x.id for x in all_grasps if grasp_is_free(x, T)}
        assert set(g.feasible_grasps(v)) == free
    for cls in g.classes:
        want = {x.id for x in pickup_grasps(part, cls)}
        assert set(g.ids(g.class_free[g.class_index(cls)])) == want


@pytest.mark.parametrize("name", ["block", "peg"])
def test_every_edge_is_labelled_with_exactly_the_common_grasps(cache, name):
    g = gs.load_gstar(name)
    G = g.graph
    feasible = [set(g.feasible_grasps(v)) for v in range(g.n_vertices)]
    assert G.number_of_nodes() == g.n_vertices
    n_edges = 0
    for u in range(g.n_vertices):
        for v in range(u + 1, g.n_vertices):
            common = feasible[u] & feasible[v]
            assert G.has_edge(u, v) == bool(common)
            if common:
                n_edges += 1
                label = G.edges[u, v]["grasps"]
                assert set(label) == common and len(label) == len(common)
    assert n_edges == G.number_of_edges() > 0
    assert not any(u == v for u, v in G.edges)


def test_every_edge_grasp_is_free_in_both_placements(block_g):
    """The paper's edge condition, checked on the networkx graph itself."""
    part = load_part("block")
    by_id = {x.id: x for x in grasps(part)}
    G = block_g.graph
    rng = np.random.default_rng(3)
    edges = list(G.edges)
    for i in rng.choice(len(edges), size=40, replace=False):
        u, v = edges[i]
        Tu = block_g.T_world_part(u, block_g.regrasp_xy)
        Tv = block_g.T_world_part(v, (0.1, -0.2))  # x, y do not matter
        for gid in G.edges[u, v]["grasps"]:
            assert grasp_is_free(by_id[gid], Tu) and grasp_is_free(by_id[gid], Tv)


def test_feasibility_agrees_with_fcl_against_a_table_box(block_g):
    """An independent check of the vectorized table test: python-fcl boxes against a table
    slab whose top lies just below z = 0 (so grazing contact does not count)."""
    import fcl

    part = load_part("block")
    all_grasps = grasps(part)
    table = fcl.CollisionObject(
        fcl.Box(10.0, 10.0, 1.0), fcl.Transform(np.eye(3), np.array([0.0, 0.0, -0.5 - 1e-7]))
    )
    rng = np.random.default_rng(5)
    seen = set()
    for v in rng.choice(block_g.n_vertices, size=6, replace=False):
        T = block_g.T_world_part(int(v), block_g.regrasp_xy)
        for j in rng.choice(len(all_grasps), size=60, replace=False):
            hit = False
            for size, T_part_box in all_grasps[j].boxes_part:
                Tb = T @ T_part_box
                box = fcl.CollisionObject(fcl.Box(*size), fcl.Transform(Tb[:3, :3], Tb[:3, 3]))
                hit |= fcl.collide(box, table, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
            assert block_g.feasible[v, j] == (not hit), (int(v), all_grasps[j].id)
            seen.add(hit)
    assert seen == {True, False}


def test_distances_agree_with_networkx(block_g, peg_g):
    for g in (block_g, peg_g):
        lengths = dict(nx.all_pairs_shortest_path_length(g.graph))
        for u in range(g.n_vertices):
            for v in range(g.n_vertices):
                assert g.dist[u, v] == lengths[u].get(v, -1)
                if g.dist[u, v] >= 0:
                    path = g.path_between(u, v)
                    assert path[0] == u and path[-1] == v and len(path) == g.dist[u, v] + 1
                    assert all(g.graph.has_edge(a, b) for a, b in itertools.pairwise(path))


# -- regrasp paths ------------------------------------------------------------------------
def _check_path(g, path, start_mask, goal_mask):
    """Every pickup uses a grasp feasible where the part lies and where it is put down."""
    feas = [set(g.ids(start_mask))] + [set(g.feasible_grasps(v)) for v in path.vertices]
    for i, step in enumerate(path.steps):
        assert step.grasp == step.alternatives[0]
        assert set(step.alternatives) == feas[i] & feas[i + 1]
        assert g.vertex(step.placement.cls, step.placement.k) == path.vertices[i]
    assert path.final_grasp in g.ids(goal_mask)
    assert path.final_grasp in feas[-1]
    assert set(path.final_alternatives) == feas[-1] & set(g.ids(goal_mask))
    pickups = path.pickups()
    assert pickups[0][1] == path.start and pickups[-1][0] == path.final_grasp
    assert len(pickups) == path.n_regrasps + 1


def test_regrasp_paths_are_valid_and_shortest(block_g, peg_g, block_goal, peg_goal):
    rng = np.random.default_rng(7)
    for g, goal in ((block_g, block_goal), (peg_g, peg_goal)):
        for _ in range(30):
            cls = g.classes[rng.integers(len(g.classes))]
            yaw = float(rng.uniform(0, 2 * math.pi))
            s = g.class_free[g.class_index(cls)]
            # restrict P0 to a random half of its grasps, as reachability at P0 might
            keep = set(rng.choice(g.ids(s), size=max(1, int(s.sum()) // 2), replace=False))
            p = g.regrasp_path((cls, yaw), goal, start_grasps=keep)
            s_mask = s & g.grasp_mask(keep)
            _check_path(g, p, s_mask, g.grasp_mask(goal))
            assert p.start.cls == cls and abs(p.start.yaw - yaw) < 1e-12
            G = g.with_endpoints(g.ids(s_mask), goal)
            assert p.n_regrasps == nx.shortest_path_length(G, "P0", "Pf") - 1
            assert g.regrasp_count((cls, yaw), goal, start_grasps=keep) == p.n_regrasps


def test_fig3_block_needs_two_regrasps_from_its_top(block_g, block_goal):
    p = block_g.regrasp_path(("block_top", 0.4), block_goal)
    assert p.n_regrasps == 2
    # among two-regrasp paths the one with the most alternative grasps per step is chosen
    assert all(len(s.alternatives) > 1 for s in p.steps)
    assert block_g.regrasp_path(("block_bottom", 1.0), block_goal).n_regrasps == 0


def test_path_between_random_vertices_goal_as_placement(block_g):
    rng = np.random.default_rng(11)
    for _ in range(20):
        u, v = (int(x) for x in rng.integers(block_g.n_vertices, size=2))
        p = block_g.regrasp_path(u, block_g.placement(v))
        assert p.goal == block_g.placement(v)
        _check_path(block_g, p, block_g.feasible[u], block_g.feasible[v])
        # reaching vertex v takes dist(u, v) pick-and-places; the last is the final pickup
        assert p.n_regrasps == max(0, block_g.dist[u, v] - 1)


def test_start_from_a_sensed_pose(block_g, block_goal):
    part = load_part("block")
    S = next(s for s in part_symmetries(part) if not np.allclose(s, np.eye(3)))
    c = part.center_mass
    S_hat = make_transform(S, c - S @ c)
    cls = pose_class(part, "block_top")
    T = make_transform(rotz(0.7)) @ cls.T_table_part
    T[:2, 3] += (0.8, 0.1)
    for T_sensed in (T, T @ S_hat):  # the same solid in two frames
        pl, Tc = block_g.placement_of(T_sensed)
        assert pl.cls == "block_top" and pl.k is None
        want_cls, want_yaw, want_T = canonicalize(part, T_sensed)
        assert want_cls.name == pl.cls
        assert abs(math.remainder(want_yaw - pl.yaw, 2 * math.pi)) < 1e-9
        np.testing.assert_allclose(Tc, want_T, atol=1e-9)
        path = block_g.regrasp_path(T_sensed, block_goal)
        assert path.n_regrasps == 2
        np.testing.assert_allclose(path.T_world_part0, want_T, atol=1e-9)
        # the first grasp is free of the table in the canonical frame
        first = grasp_by_id(part, path.steps[0].grasp)
        assert grasp_is_free(first, path.T_world_part0)


def test_start_from_a_detection(block_g, block_goal):
    from iras.interfaces.sensor import PartDetection

    det = PartDetection("block", "block_top", 0.8, 0.1, -2.0, source="truth")
    p = block_g.regrasp_path(det, block_goal)
    assert p.start == gs.Placement("block_top", -2.0 % (2 * math.pi))
    assert p == block_g.regrasp_path(("block_top", -2.0), block_goal)


def test_goal_as_predicate_matches_goal_as_set(block_g, block_goal):
    a = block_g.regrasp_path(("block_yneg", 0.0), block_goal)
    b = block_g.regrasp_path(("block_yneg", 0.0), lambda gid: gid in block_goal)
    assert a == b


def test_exclusions_replan_around_a_failed_grasp_or_placement(block_g, block_goal):
    p = block_g.regrasp_path(("block_top", 0.0), block_goal)
    first = p.steps[0]
    q = block_g.regrasp_path(("block_top", 0.0), block_goal, exclude_grasps={first.grasp})
    assert first.grasp not in {s.grasp for s in q.steps} | {q.final_grasp}
    assert all(first.grasp not in s.alternatives for s in q.steps)
    assert q.n_regrasps == 2
    r = block_g.regrasp_path(("block_top", 0.0), block_goal, exclude_placements=[first.placement])
    assert first.placement not in [s.placement for s in r.steps]
    # with every xneg vertex excluded the route must go through yneg, whose arcs carry one grasp
    xneg = [v for v, pl in enumerate(block_g.placements) if pl.cls == "block_xneg"]
    t = block_g.regrasp_path(("block_top", 0.0), block_goal, exclude_placements=xneg)
    assert [s.placement.cls for s in t.steps] == ["block_yneg", "block_bottom"]
    G = block_g.with_endpoints(
        block_g.ids(block_g.class_free[block_g.class_index("block_top")]), block_goal
    )
    G.remove_nodes_from(xneg)
    assert t.n_regrasps == nx.shortest_path_length(G, "P0", "Pf") - 1
    # without any bottom vertex no goal grasp can be reached
    bottom = [v for v, pl in enumerate(block_g.placements) if pl.cls == "block_bottom"]
    with pytest.raises(NoRegraspPath):
        block_g.regrasp_path(("block_top", 0.0), block_goal, exclude_placements=bottom)


def test_no_path_errors(block_g):
    with pytest.raises(NoRegraspPath):
        block_g.regrasp_path(("block_top", 0.0), set())
    with pytest.raises(NoRegraspPath):
        block_g.regrasp_path(("block_top", 0.0), {"block_g9"}, start_grasps=set())
    with pytest.raises(UnknownName):
        block_g.regrasp_path(("block_side", 0.0), {"block_g9"})
    with pytest.raises(UnknownName):
        block_g.regrasp_path(("block_top", 0.0), {"peg_g1"})
    with pytest.raises(UnknownName):
        block_g.placement_of(make_transform(np.array([[1, 0, 0], [0, 0.8, -0.6], [0, 0.6, 0.8]])))


def test_bad_numbers_and_ids_raise_iras_errors(block_g, block_goal):
    nan = float("nan")
    with pytest.raises(InvalidValue, match="yaw of a placement of block"):
        block_g.nearest_vertex("block_bottom", nan)
    with pytest.raises(InvalidValue, match="yaw index"):
        block_g.vertex("block_bottom", 1.5)
    with pytest.raises(InvalidValue, match="yaw of P0 of block"):
        block_g.regrasp_path(("block_bottom", nan), block_goal)
    with pytest.raises(UnknownName, match="G\\* vertex"):
        block_g.placement(block_g.n_vertices)
    with pytest.raises(InvalidValue, match="grasps of block"):
        block_g.regrasp_path(0, 3)


# -- feasibility filter ---------------------------------------------------------------------
class _FacingFilter:
    """Accept a grasp only when its approach, in the world, has a non-positive x component:
    a stand-in for reach that depends on the yaw."""

    id = "test-facing-minus-x/1"

    def __init__(self):
        self.calls = []

    def __call__(self, part, grasps_, T_world_part):
        self.calls.append((part.name, len(grasps_), T_world_part.shape))
        a = np.stack([g.T_part_tcp[:3, 2] for g in grasps_])  # (G, 3) part frame
        ax = np.einsum("vj,gj->vg", T_world_part[:, 0, :3], a)
        return ax <= 1e-9


def test_filter_restricts_feasibility_and_makes_yaw_matter(cache, block_g, block_goal):
    f = _FacingFilter()
    g = gs.load_gstar("block", feasibility_filter=f)
    assert f.calls == [("block", len(block_g.grasp_ids), (block_g.n_vertices, 4, 4))]
    assert g.filter_id == f.id and g.key != block_g.key
    assert np.all(g.feasible <= block_g.feasible)
    assert g.feasible.sum() < block_g.feasible.sum()
    by_id = {x.id: x for x in grasps(load_part("block"))}
    for v in range(g.n_vertices):
        T = g.T_world_part(v)
        for gid in g.feasible_grasps(v):
            assert (T[:3, :3] @ by_id[gid].T_part_tcp[:3, 2])[0] <= 1e-9
    # rows of one class now differ with the yaw
    c = g.class_index("block_bottom")
    rows = g.feasible[c * g.n_yaw : (c + 1) * g.n_yaw]
    assert len({r.tobytes() for r in rows}) > 1
    p = g.regrasp_path(("block_top", 0.0), block_goal)
    _check_path(g, p, g.class_free[g.class_index("block_top")], g.grasp_mask(block_goal))
    assert gs.load_gstar("block", feasibility_filter=f) is g  # memory cache, no second call
    assert len(f.calls) == 1


def test_filter_needs_an_identity_and_the_right_shape(cache):
    with pytest.raises(InvalidValue):
        gs.build_gstar("block", feasibility_filter=lambda p, g, T: np.ones((len(T), len(g))))
    bad = lambda p, g, T: np.ones((len(T), 3), dtype=bool)  # noqa: E731
    with pytest.raises(InvalidValue):
        gs.build_gstar("block", feasibility_filter=bad, filter_id="bad/1")
    with pytest.raises(InvalidValue):
        gs.build_gstar("block", yaw_step=0.5)  # does not divide a full turn


# -- cache --------------------------------------------------------------------------------
def test_second_load_comes_from_disk_with_the_same_graph(cache, block_g):
    path = gs.cache_path(block_g.key)
    assert path.is_file() and path.parent == cache / "gstar"
    gs.clear_memory_cache()
    again = gs.load_gstar("block")
    assert again is not block_g
    for f in gstore._FIELDS:
        a, b = getattr(again, f), getattr(block_g, f)
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b


def test_corrupt_or_foreign_cache_file_is_rebuilt(cache, block_g, capsys):
    path = gs.cache_path(block_g.key)
    good = path.read_bytes()
    try:
        # truncated: reported in one line, rebuilt, stored again
        path.write_bytes(good[: len(good) // 2])
        gs.clear_memory_cache()
        g = gs.load_gstar("block")
        assert np.array_equal(g.feasible, block_g.feasible)
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "is corrupt" in err and str(path) in err
        assert path.read_bytes() == good
        # a pickle (code could run on load) is refused, never unpickled
        path.write_bytes(pickle.dumps({"key": block_g.key}))
        gs.clear_memory_cache()
        assert gs.load_gstar("block").key == block_g.key
        assert "is corrupt" in capsys.readouterr().err
        # an entry of another key (a renamed file) is not used
        other = gs.cache_path("0" * 64)
        other.write_bytes(good)
        assert gstore._load(other, "0" * 64) is None
        assert not other.exists()
        # a payload edited behind the digest's back
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["dist"] = arrays["dist"] + 1
        np.savez(path, **arrays)
        assert gstore._load(path, block_g.key) is None
        assert "do not match" in capsys.readouterr().err
    finally:
        path.write_bytes(good)


def test_key_changes_with_model_quantization_and_filter(cache, tmp_path):
    base = gs.gstar_key("block")
    assert gs.gstar_key(load_part("block")) == base
    assert gs.gstar_key("block", yaw_step=math.radians(45)) != base
    assert gs.gstar_key("block", quantization=GraspQuantization(position_step=0.01)) != base
    assert gs.gstar_key("block", filter_id="reach/1") != gs.gstar_key("block", filter_id="reach/2")
    assert gs.gstar_key("block", regrasp_xy=(0.7, -0.5)) != base
    same = tmp_path / "same" / "block.json"
    same.parent.mkdir()
    same.write_bytes(part_path("block").read_bytes())
    assert gs.gstar_key(same) == base  # content, not location
    data = json.loads(part_path("block").read_text())
    data["shape"]["size"] = [0.09, 0.05, 0.04]
    data["faces"] = [
        f
        if f["id"] not in ("ypos", "yneg")
        else {**f, "point": [0, 0.025 * (1 if f["id"] == "ypos" else -1), 0.02]}
        for f in data["faces"]
    ]
    for fid in data["fiducials"]:
        if fid["face"] in ("ypos", "yneg"):
            fid["vertices"] = [
                [x, 0.025 * (1 if fid["face"] == "ypos" else -1), z] for x, _, z in fid["vertices"]
            ]
    changed = tmp_path / "block.json"
    changed.write_text(json.dumps(data))
    assert gs.gstar_key(changed) != base
    g2 = gs.load_gstar(load_part(changed))
    assert g2.key == gs.gstar_key(changed) and gs.cache_path(g2.key).is_file()
    assert g2.key != gs.load_gstar("block").key


# -- regrasps over random throws -------------------------------------------------------------
def test_block_throws_need_zero_one_and_two_regrasps(block_g, block_goal):
    a = gs.regrasp_analysis(block_g, block_goal, n_throws=4000, seed=1)
    assert set(a.histogram) == {0, 1, 2}
    assert a.by_class["block_bottom"] == 0 and a.by_class["block_top"] == 2
    assert abs(sum(a.probability.values()) - 1) < 1e-9
    for n, p in a.probability.items():  # sampled frequencies match the exact ones
        sigma = math.sqrt(p * (1 - p) / a.n_throws)
        assert abs(a.histogram[n] / a.n_throws - p) < 4 * sigma + 1e-9
    for cls, n in a.by_class.items():
        assert block_g.regrasp_path((cls, 0.0), block_goal).n_regrasps == n


def test_peg_throws_need_zero_or_one_regrasp(peg_g, peg_goal):
    a = gs.regrasp_analysis(peg_g, peg_goal, n_throws=2000, seed=2)
    assert {0, 1} <= set(a.histogram) and None not in a.histogram
    assert a.by_class["peg_bottom"] == 1  # shaft up: the mate grasps close on the head


def test_analysis_with_a_start_filter_counts_impossible_throws(block_g, block_goal):
    def reachable_at_p0(cls, yaw):  # nothing is reachable in half of the yaws
        return () if yaw < math.pi else block_g.ids(block_g.class_free[block_g.class_index(cls)])

    a = gs.regrasp_analysis(block_g, block_goal, n_throws=300, seed=4, start_filter=reachable_at_p0)
    assert 0 < a.histogram.get(None, 0) < 300
    assert sum(a.histogram.values()) == 300
