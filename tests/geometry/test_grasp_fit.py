"""Item 4 of issue 11: grasp steps that fit the part, their part-file override, the
``iras cell --check`` warnings about empty grasp sets and the planner's reason for them."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from iras.cli import main
from iras.geometry import grasps, load_cell, load_part
from iras.geometry.errors import ModelFileError
from iras.geometry.grasps import GraspQuantization, enumerate_grasps, feature_steps
from iras.geometry.parts import PART_DIR
from iras.geometry.tolerances import (
    GRASP_APPROACH_STEP,
    GRASP_CYLINDER_ROLL_STEP,
    GRASP_FINE_APPROACH_STEP,
    GRASP_POSITION_STEP,
)

#: The plain quantization every grasp was enumerated with before the fit (15 mm, 45°, 45°).
PLAIN = GraspQuantization(GRASP_POSITION_STEP, GRASP_APPROACH_STEP, GRASP_CYLINDER_ROLL_STEP)

#: Count and digest (:func:`_digest`) of the grasps of each shipped part, recorded before
#: the fit was introduced: the vision exemplars, cached plans and tests use these grasp ids.
SHIPPED = {
    "block": (308, "82df48f6cff75f62f0ef7dc47886f5c36a9bdd4e8efa589735e3b5ca2778852b"),
    "peg": (146, "38ff162156253c6af8e722f8c8a29cd4d25033c5379aad5cc6a79c601f1e6b69"),
    "block2": (296, "db242f2043d350f026e1c89487286efd6e57f0255ed4a94aacb1a6d027e9aa1b"),
    "peg2": (146, "a20752723df12dd1ccb62ff59b187564fd6c29b935ea89722fc89db81a39ea14"),
    "block6": (382, "d9ad8a9a11b859b2904527236549a60290d65ff7f2bb2c4f5d9434b3af24715d"),
    "peg6": (150, "010fe9b0cccc4c83769a976f5244ac2026b65ab808bce98a880462345c1b886b"),
}


def _digest(gs) -> str:
    """SHA-256 over (id, feature, T_part_tcp to 1e-9, width to 1e-9) of every grasp."""
    rows = [
        (
            g.id,
            g.feature,
            [round(float(x), 9) + 0.0 for x in np.asarray(g.T_part_tcp).ravel()],
            round(g.width, 9),
        )
        for g in gs
    ]
    return hashlib.sha256(json.dumps(rows).encode()).hexdigest()


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_parts_keep_their_grasps(name):
    part = load_part(name)
    gs = grasps(part)
    assert (len(gs), _digest(gs)) == SHIPPED[name]
    plain = grasps(part, PLAIN)
    assert [g.id for g in gs] == [g.id for g in plain]
    for a, b in zip(gs, plain, strict=True):
        assert np.array_equal(a.T_part_tcp, b.T_part_tcp)
    for feat in part.grasp_features:
        s = feature_steps(part, feat)
        assert s.position == (GRASP_POSITION_STEP, GRASP_POSITION_STEP)
        assert (s.approach, s.roll) == (GRASP_APPROACH_STEP, GRASP_CYLINDER_ROLL_STEP)
        assert s.source == ("fitted", "fitted", "fitted")


def _peg_data(name: str, head=(0.032, 0.032, 0.020), steps=None, mate_id=None) -> dict:
    """The shipped peg with a head of ``head`` (x, y, z; m), mated into the block's hole."""
    data = json.loads((PART_DIR / "peg.json").read_text())
    sx, sy, h = head
    dz = h - data["shape"]["size"][2]
    data["name"] = name
    data["shape"]["size"] = [sx, sy, h]
    for f in data["faces"]:
        if f["id"] in ("shoulder", "shaft_tip"):
            f["point"][2] += dz
        elif f["id"] in ("xpos", "xneg"):
            f["point"] = [f["normal"][0] * sx / 2, 0.0, h / 2]
        elif f["id"] in ("ypos", "yneg"):
            f["point"] = [0.0, f["normal"][1] * sy / 2, h / 2]
        elif f["id"] == "shaft_side":
            f["axis_point"][2] += dz
    data["fiducials"] = []
    data["mate_features"][0]["base_point"][2] += dz
    data["mates"][0]["id"] = mate_id or f"{name}_in_block_hole"
    if steps is not None:
        data["grasp_steps"] = steps
    return data


def _write(tmp_path, data) -> str:
    path = tmp_path / f"{data['name']}.json"
    path.write_text(json.dumps(data))
    return str(path)


def _check_json(capsys, path):
    code = main(["cell", "--check", path, "--json"])
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    return code, json.loads(out[0])


def test_fit_rule_on_a_low_head(tmp_path):
    part = load_part(_write(tmp_path, _peg_data("pegfit")))
    for feat in ("x_pair", "y_pair"):
        s = feature_steps(part, feat)
        # 32 mm across keeps 15 mm; 20 mm tall gets 20 / 2 = 10 mm: edges and centre
        assert sorted(s.position) == pytest.approx([0.010, GRASP_POSITION_STEP])
        assert s.approach == GRASP_FINE_APPROACH_STEP
    shaft = feature_steps(part, "shaft")
    assert shaft.approach == GRASP_APPROACH_STEP
    # the plain grid puts one row of points at mid-height; the fit adds both edges
    z_plain = {round(g.T_part_tcp[2, 3], 6) for g in grasps(part, PLAIN) if g.feature == "x_pair"}
    z_fit = {round(g.T_part_tcp[2, 3], 6) for g in grasps(part) if g.feature == "x_pair"}
    assert z_plain == {0.01} and {0.0, 0.01} <= z_fit
    # a given step beats the fit, per step
    q = GraspQuantization(position_step=0.02)
    s = feature_steps(part, "x_pair", q)
    assert s.position == (0.02, 0.02) and s.approach == GRASP_FINE_APPROACH_STEP
    assert s.source == ("given", "fitted", "fitted")
    assert GraspQuantization().key() != PLAIN.key() != q.key()


def test_a_20mm_head_has_mate_grasps_only_with_fitted_steps(tmp_path, capsys):
    """The benefit: on the plain 15 mm / 45° grid no grasp of a peg with a 20 mm head keeps
    the fingers off the block at the mate; with the fitted steps some do."""
    fitted = _write(tmp_path, _peg_data("pegfit"))
    plain = _write(tmp_path, _peg_data("pegplain", steps={"position_m": 0.015, "approach_deg": 45}))
    a, b = load_part(fitted), load_part(plain)
    assert [g.T_part_tcp.tolist() for g in grasps(b)] == [
        g.T_part_tcp.tolist() for g in grasps(a, PLAIN)
    ]
    code, d = _check_json(capsys, plain)
    assert code == 0
    (mate,) = d["part"]["mates"]
    assert mate["grasps"] == 0
    assert any("no grasp of pegplain permits the mate" in w for w in d["part"]["warnings"])
    code, d = _check_json(capsys, fitted)
    assert code == 0
    (mate,) = d["part"]["mates"]
    assert mate["grasps"] > 0
    assert not any("permits the mate" in w for w in d["part"]["warnings"])
    assert len(grasps(a)) > len(grasps(a, PLAIN))


def test_part_file_grasp_steps(tmp_path):
    steps = {"position_m": 0.02, "approach_deg": 30, "roll_deg": 90}
    part = load_part(_write(tmp_path, _peg_data("pegsteps", head=(0.045, 0.04, 0.03), steps=steps)))
    for feat in part.grasp_features:
        s = feature_steps(part, feat)
        assert s.position == (0.02, 0.02)
        assert s.approach == pytest.approx(math.radians(30))
        assert s.roll == pytest.approx(math.radians(90))
        assert s.source == ("part file", "part file", "part file")
    # only one key: the others are fitted
    part = load_part(_write(tmp_path, _peg_data("pegone", steps={"approach_deg": 15})))
    s = feature_steps(part, "shaft")
    assert s.approach == pytest.approx(math.radians(15)) and s.source[1] == "part file"
    assert s.position == (GRASP_POSITION_STEP, GRASP_POSITION_STEP)
    # enumerate_grasps without a quantization uses the part's own steps
    assert len(enumerate_grasps(part, load_cell().gripper)) == len(grasps(part))


@pytest.mark.parametrize(
    ("steps", "message"),
    [
        ({"spacing_m": 0.005}, "unknown key(s) ['spacing_m']"),
        ({"position_m": -0.005}, "grasp_steps.position_m must be positive"),
        ({"position_m": 0.0001}, "must be at least 0.001 m"),
        ({"approach_deg": 1}, "grasp_steps.approach_deg is 1"),
        ({"roll_deg": 270}, "grasp_steps.roll_deg is 270"),
        ({"approach_deg": "15"}, "grasp_steps.approach_deg must be a number"),
        ([15], "grasp_steps must be an object"),
    ],
)
def test_bad_grasp_steps_name_the_file_and_key(tmp_path, capsys, steps, message):
    path = _write(tmp_path, _peg_data("pegbad", steps=steps))
    with pytest.raises(ModelFileError, match=r"pegbad\.json") as err:
        grasps(load_part(path))
    assert message in str(err.value)
    code, d = _check_json(capsys, path)
    assert code == 2 and message in d["error"]


def test_check_warns_about_pose_classes_without_pickup_grasps(tmp_path, capsys):
    data = json.loads((PART_DIR / "block.json").read_text())
    data["name"] = "blocky"
    data["grasp_features"] = [g for g in data["grasp_features"] if g["id"] == "y_pair"]
    path = _write(tmp_path, data)
    code, d = _check_json(capsys, path)
    assert code == 0
    empty = [c["name"] for c in d["part"]["stable_pose_classes"] if c["pickup_grasps"] == 0]
    assert empty == ["blocky_yneg"]
    (warning,) = d["part"]["warnings"]
    assert warning.startswith("pose class blocky_yneg (p = 0.405) has no pickup grasp")
    assert main(["cell", "--check", path]) == 0
    captured = capsys.readouterr()
    assert "(0 pickup grasps)" in captured.out
    assert "warning: pose class blocky_yneg" in captured.err


def test_check_of_a_shipped_peg_counts_its_goals_mate_grasps(capsys):
    code, d = _check_json(capsys, str(PART_DIR / "peg.json"))
    assert code == 0 and d["part"]["warnings"] == []
    (mate,) = d["part"]["mates"]
    assert mate["id"] == "peg_in_block_hole" and mate["grasps"] > 0
    goals = {g["goal"]: g for g in mate["goals"]}
    assert {"peg_in_block_clamp", "peg_in_block_table"} <= set(goals)
    clamp = goals["peg_in_block_clamp"]
    assert clamp["fixture"] == "clamp" and 0 < clamp["grasps"] <= mate["grasps"]
    assert goals["peg_in_block_table"]["fixture"] is None


@pytest.fixture
def part_dir(tmp_path, monkeypatch):
    """The parts folder of a user data folder (IRAS_DATA) that a test writes parts into."""
    d = tmp_path / "parts"
    d.mkdir()
    monkeypatch.setenv("IRAS_DATA", str(tmp_path))
    return d


def _mate_goal(peg: str) -> str:
    return (
        f"[assembled({peg}_in_block, gripper_held_object({peg}), fixtured_object(block), "
        "mate_faces([shaft_side-hole_wall, shoulder-top]), "
        f"mate_transform({peg}_in_block_hole), mate_vector([0, 0, -1]), fixture(clamp), "
        "contact_face_pairs([bottom-base, yneg-fixed_jaw]))]"
    )


def test_planner_names_the_empty_mate_grasp_set(part_dir):
    from iras.planning import PlanningFailed, plan_goal

    _write(part_dir, _peg_data("pegplan0", steps={"position_m": 0.015, "approach_deg": 45}))
    with pytest.raises(PlanningFailed) as err:
        plan_goal(_mate_goal("pegplan0"), use_cache=False)
    reason = err.value.reason
    assert "no grasp of pegplan0 permits the mate pegplan0_in_block_hole" in reason
    assert "max_actions" not in reason
    # the same head with the fitted steps assembles
    _write(part_dir, _peg_data("pegplan1"))
    plan, _ = plan_goal(_mate_goal("pegplan1"), use_cache=False)
    assert "assemble" in [a.name for a in plan.actions]
