"""The prior_to scheduling rule of Sec. VIII."""

from __future__ import annotations

import itertools
import random

import pytest

from iras.execution.scheduler import CyclicOrder, ready, schedule, select_next


def test_action_without_predecessor_runs_first():
    assert select_next(["b", "a"], [("a", "b")]) == "a"


def test_tie_goes_to_the_one_preceding_more_actions():
    # locate_peg precedes only pickup_peg; locate_block precedes pickup, fixture and the mate
    actions = ["locate_peg", "locate_block", "pickup_peg", "pickup_block", "fixture", "assemble"]
    prior = [
        ("locate_peg", "pickup_peg"),
        ("pickup_peg", "assemble"),
        ("locate_block", "pickup_block"),
        ("pickup_block", "fixture"),
        ("fixture", "pickup_peg"),
        ("fixture", "assemble"),
    ]
    assert ready(actions, prior) == ["locate_peg", "locate_block"]
    assert select_next(actions, prior) == "locate_block"
    # after pickup_block, fixture and locate_peg tie (2 descendants each): sensing waits,
    # so the peg is located only when it is needed, as in the paper's Appendix
    order = schedule(actions, prior, defer={"locate_peg", "locate_block"})
    assert order == [
        "locate_block",
        "pickup_block",
        "fixture",
        "locate_peg",
        "pickup_peg",
        "assemble",
    ]
    assert schedule(actions, prior)[2] == "locate_peg"  # without deferral plan order decides


def test_remaining_ties_follow_plan_order():
    assert select_next(["x", "y", "z"], []) == "x"


def test_pairs_with_executed_actions_are_ignored():
    assert select_next(["b"], [("a", "b")]) == "b"


def test_cycle_is_reported():
    with pytest.raises(CyclicOrder) as info:
        select_next(["a", "b"], [("a", "b"), ("b", "a")])
    assert {a for a, _ in info.value.cycle} == {"a", "b"}


def test_schedule_is_a_linearization_of_random_orders():
    rng = random.Random(3)
    for _ in range(200):
        n = rng.randint(1, 9)
        acts = [f"a{i}" for i in range(n)]
        perm = acts[:]
        rng.shuffle(perm)
        pairs = [
            (perm[i], perm[j]) for i, j in itertools.combinations(range(n), 2) if rng.random() < 0.3
        ]
        order = schedule(acts, pairs)
        assert sorted(order) == sorted(acts)
        pos = {a: i for i, a in enumerate(order)}
        assert all(pos[a] < pos[b] for a, b in pairs)
