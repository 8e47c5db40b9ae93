"""The independent validator accepts every plan the planner returns and rejects a corpus of
known-bad plans (each a small edit of a good one), saying why."""

from __future__ import annotations

import copy

import pytest

from iras.planning import InvalidPlan, Plan, validate, validate_or_raise


def _ids(d, name, part=None):
    return [
        a["id"]
        for a in d["actions"]
        if a["name"] == name and (part is None or a["args"][0] == part)
    ]


def _drop_action(d, aid):
    d["actions"] = [a for a in d["actions"] if a["id"] != aid]
    d["prior_to"] = [p for p in d["prior_to"] if aid not in p]


def _act(d, aid):
    return next(a for a in d["actions"] if a["id"] == aid)


def _bad_no_locate(d):
    _drop_action(d, _ids(d, "locate", "peg")[0])


def _bad_no_gripper_order(d):
    fx, pp = _ids(d, "fixture")[0], _ids(d, "pickup", "peg")[0]
    d["prior_to"].remove([fx, pp])
    # keep the peg's pickup after the block's pickup so only the hand is wrong
    d["prior_to"].append([_ids(d, "pickup", "block")[0], pp])


def _bad_peg_first(d):
    fx, pp = _ids(d, "fixture")[0], _ids(d, "pickup", "peg")[0]
    d["prior_to"].remove([fx, pp])
    d["prior_to"].append([pp, fx])


def _bad_cycle(d):
    d["prior_to"].append([_ids(d, "assemble")[0], _ids(d, "locate", "peg")[0]])


def _bad_unknown_id(d):
    d["prior_to"].append(["a99", _ids(d, "assemble")[0]])


def _bad_duplicate_id(d):
    d["actions"][1]["id"] = d["actions"][0]["id"]


def _bad_empty_labels(d):
    g = _act(d, _ids(d, "pickup", "peg")[0])["args"][1]
    d["variables"][g] = []


def _bad_label_outside_constraint(d):
    g = _act(d, _ids(d, "pickup", "block")[0])["args"][1]
    d["variables"][g] = [*d["variables"][g], "block_g_not_ok"]


def _bad_no_assemble(d):
    _drop_action(d, _ids(d, "assemble")[0])


def _bad_fixture_keeps_fixture_free(d):
    fx = _act(d, _ids(d, "fixture")[0])
    fx["add"] = [t for t in fx["add"] if not (isinstance(t, dict) and t["f"] == "available")]


def _bad_pickup_leaves_part_on_table(d):
    pk = _act(d, _ids(d, "pickup", "block")[0])
    pk["del"] = [t for t in pk["del"] if not (isinstance(t, dict) and t["f"] == "loose")]


def _bad_neq_forced(d):
    g = _act(d, _ids(d, "pickup", "block")[0])["args"][1]
    d["variables"][g] = d["variables"][g][:1]
    d["neq"].append([g, d["variables"][g][0]])


def _bad_gripper_closed_initially(d):
    d["initial"] = [t for t in d["initial"] if t != {"f": "gripper", "args": ["open"]}]
    d["initial"].append({"f": "gripper", "args": ["closed"]})


def _bad_other_goal(d):
    d["goal"].append({"f": "fixtured", "args": ["peg", "clamp", [], "x", "y"]})


def _bad_held_twice(d):
    # pickup of the peg that does not need an open gripper: two parts in the hand at once
    fx, pp = _ids(d, "fixture")[0], _ids(d, "pickup", "peg")[0]
    pk = _act(d, pp)
    pk["pre"] = [t for t in pk["pre"] if t != {"f": "gripper", "args": ["open"]}]
    d["prior_to"].remove([fx, pp])
    d["prior_to"] += [[pp, fx], [_ids(d, "pickup", "block")[0], pp]]


CORPUS = {
    "no_locate": (_bad_no_locate, "precondition"),
    "no_gripper_order": (_bad_no_gripper_order, "precondition"),
    "peg_before_fixture": (_bad_peg_first, "precondition"),
    "cycle": (_bad_cycle, "order"),
    "unknown_id": (_bad_unknown_id, "order"),
    "duplicate_id": (_bad_duplicate_id, "structure"),
    "empty_labels": (_bad_empty_labels, "labels"),
    "label_outside_constraint": (_bad_label_outside_constraint, "labels"),
    "no_assemble": (_bad_no_assemble, "goal"),
    "fixture_keeps_fixture_free": (_bad_fixture_keeps_fixture_free, "effects"),
    "pickup_leaves_part_on_table": (_bad_pickup_leaves_part_on_table, "effects"),
    "neq_forced": (_bad_neq_forced, "labels"),
    "gripper_closed_initially": (_bad_gripper_closed_initially, "precondition"),
    "goal_not_reached": (_bad_other_goal, "goal"),
    "held_twice": (_bad_held_twice, "gripper"),
}


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_known_bad_plans_are_rejected(paper, name):
    edit, kind = CORPUS[name]
    d = copy.deepcopy(paper[0].to_dict())
    edit(d)
    problems = validate(d)
    assert problems, f"{name}: the validator accepted a bad plan"
    assert kind in {p.kind for p in problems}, [str(p) for p in problems]
    with pytest.raises(InvalidPlan):
        validate_or_raise(Plan.from_dict(d))


@pytest.mark.parametrize(
    "goal",
    [
        "paper",
        "peg_in_block_table",
        "peg_in_block_stored",
        "two_pegs_two_holes",
        "kpeg_1",
        "kpeg_4",
        "kpeg_6",
    ],
)
def test_every_planned_plan_is_valid(plan_of, goal):
    plan = plan_of("peg_in_block_clamp" if goal == "paper" else goal)
    assert validate(plan) == []
    assert validate(plan.to_dict()) == []
    validate_or_raise(plan)


def test_failing_order_is_reported(paper):
    d = copy.deepcopy(paper[0].to_dict())
    _bad_no_gripper_order(d)
    (p,) = [x for x in validate(d) if x.kind == "precondition"]
    assert p.order and p.order[-1] == p.action
    assert "gripper(open)" in p.message


def test_spliced_regrasp_pair_is_valid(paper):
    """The execution layer splices putdown/pickup (a regrasp) between the block's pickup and
    the fixture; with their STRIPS lists and orders the augmented plan must still validate."""
    d = copy.deepcopy(paper[0].to_dict())
    pb, fx = _ids(d, "pickup", "block")[0], _ids(d, "fixture")[0]
    pick = _act(d, pb)
    held = next(t for t in pick["add"] if t["f"] == "holding")
    g0, p0 = held["args"][1], held["args"][2]
    H = lambda g, p: {"f": "holding", "args": ["block", g, p]}  # noqa: E731
    F = lambda f, *a: {"f": f, "args": list(a)}  # noqa: E731
    d["actions"] += [
        {
            "id": "r1",
            "name": "putdown",
            "args": ["block", "regrasp_area", "regrasp_area_s1", "rp"],
            "pre": [F("slot_free", "regrasp_area", "regrasp_area_s1"), H(g0, p0)],
            "add": [
                F("placed", "block", "regrasp_area", "block_bottom", "rp"),
                F("loose", "block"),
                F("located", "block", "rp"),
                F("gripper", "open"),
            ],
            "del": [
                H(g0, p0),
                F("gripper", "closed"),
                F("slot_free", "regrasp_area", "regrasp_area_s1"),
            ],
            "uncertainty_check": "none",
            "geometric": [],
        },
        {
            "id": "r2",
            "name": "pickup",
            "args": ["block", "rg", "rp"],
            "pre": [F("gripper", "open"), F("loose", "block"), F("located", "block", "rp")],
            "add": [H("rg", "rp"), F("gripper", "closed")],
            "del": [F("gripper", "open"), F("loose", "block"), F("located", "block", "rp")],
            "uncertainty_check": "none",
            "geometric": [],
        },
    ]
    fix = _act(d, fx)
    fix["pre"] = [H("rg", "rp") if t == H(g0, p0) else t for t in fix["pre"]]
    fix["del"] = [H("rg", "rp") if t == H(g0, p0) else t for t in fix["del"]]
    d["prior_to"].remove([pb, fx])
    d["prior_to"] += [[pb, "r1"], ["r1", "r2"], ["r2", fx]]
    assert validate(d) == []
    # without the order between the pair and the fixture it is wrong again
    d["prior_to"].remove(["r2", fx])
    assert validate(d)
