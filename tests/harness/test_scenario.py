"""Scenario files (``iras-scenario/2`` and ``/1``), their overrides, the shipped scenarios and
``iras run --list``."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import pytest

from iras.cli import main
from iras.errors import InvalidValue, RuleFileError
from iras.harness.scenario import (
    DEFAULT,
    SCENARIO_DIR,
    Scenario,
    list_scenarios,
    load_scenario,
    scenario_names,
)

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
V1_FILE = HERE / "scenario_v1.json"
RULES = REPO / "examples" / "rules" / "tool_rack.pl"


def write(folder: Path, name: str, body: dict | str) -> Path:
    p = folder / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(body if isinstance(body, str) else json.dumps(body))
    return p


def v2(**kw) -> dict:
    d = {
        "format": "iras-scenario/2",
        "name": "t",
        "goal": "peg_in_block_clamp",
        "parts": {"block": "block", "peg": "peg"},
    }
    d.update(kw)
    return {k: v for k, v in d.items() if v is not None}


# -- loading ---------------------------------------------------------------------------------


def test_v2_with_dict_parts(tmp_path):
    f = write(
        tmp_path,
        "s.json",
        v2(
            parts={"block2": "block2", "peg_a": "peg2", "peg_b": "peg2"},
            goal="two_pegs_two_holes",
            description="two pegs",
            sensor_noise={"xy_m": 0.001, "theta_rad": 0.01},
        ),
    )
    sc = load_scenario(str(f))
    assert sc.name == "t" and sc.goal == "two_pegs_two_holes" and sc.description == "two pegs"
    assert list(sc.parts.items()) == [("block2", "block2"), ("peg_a", "peg2"), ("peg_b", "peg2")]
    assert list(sc.parts) == ["block2", "peg_a", "peg_b"]
    assert (sc.noise_xy_m, sc.noise_theta_rad) == (0.001, 0.01)
    assert sc.rules == () and sc.regrasp_area == "regrasp_area" and sc.path == str(f)


def test_v2_with_a_list_of_names_takes_the_models_from_the_cell(tmp_path):
    f = write(tmp_path, "s.json", v2(parts=["block_kh", "peg_1", "peg_a", "peg", "peg_3"]))
    sc = load_scenario(str(f))
    assert dict(sc.parts) == {
        "block_kh": "block6",
        "peg_1": "peg6",
        "peg_a": "peg2",
        "peg": "peg",
        "peg_3": "peg6",
    }
    assert list(sc.parts) == ["block_kh", "peg_1", "peg_a", "peg", "peg_3"]


def test_v2_defaults(tmp_path):
    sc = load_scenario(str(write(tmp_path, "plain.json", v2(name=None))))
    assert sc.name == "plain"  # the file's stem
    assert (sc.noise_xy_m, sc.noise_theta_rad, sc.description) == (0.0, 0.0, "")


def test_a_list_of_goal_terms_is_one_goal_text(tmp_path):
    f = write(tmp_path, "s.json", v2(goal=["a(x)", " b(y) "]))
    assert load_scenario(str(f)).goal == "[a(x), b(y)]"


def test_v1_still_loads():
    sc = load_scenario(str(V1_FILE))
    assert json.loads(V1_FILE.read_text())["format"] == "iras-scenario/1"
    assert sc.name == "peg_in_block_clamp" and sc.goal == "peg_in_block_clamp"
    assert dict(sc.parts) == {"block": "block", "peg": "peg"}
    assert (sc.noise_xy_m, sc.noise_theta_rad) == (0.0005, 0.005)
    assert sc.rules == ()


def test_the_scenario_is_hashable_and_picklable():
    sc = load_scenario(DEFAULT).with_overrides(rules=[str(RULES)])
    assert hash(sc) == hash(load_scenario(DEFAULT).with_overrides(rules=[str(RULES)]))
    back = pickle.loads(pickle.dumps(sc))
    assert (
        back == sc and back.rules == sc.rules and list(back.parts.items()) == list(sc.parts.items())
    )
    with pytest.raises(AttributeError):
        sc.parts._items = ()  # type: ignore[attr-defined]
    with pytest.raises(TypeError):
        sc.parts["peg"] = "peg2"  # type: ignore[index]


def test_a_scenario_made_in_code_takes_a_dict():
    sc = Scenario("x", "kpeg_1", {"block_kh": "block", "peg_1": "peg"})
    assert hash(sc) and sc.parts == {"block_kh": "block", "peg_1": "peg"}


# -- rules and overrides -----------------------------------------------------------------------


def test_rule_files_are_relative_to_the_scenario_file(tmp_path):
    write(tmp_path, "rules/one.pl", "ok.\n")
    write(tmp_path, "scen/two.pl", "ok.\n")
    f = write(tmp_path, "scen/s.json", v2(rules=["../rules/one.pl", "two.pl"]))
    sc = load_scenario(str(f))
    assert sc.rules == (
        str((tmp_path / "rules" / "one.pl").resolve()),
        str((tmp_path / "scen" / "two.pl").resolve()),
    )


def test_overrides_replace_the_goal_and_add_the_rules(tmp_path, monkeypatch):
    write(tmp_path, "own.pl", "ok.\n")
    extra = write(tmp_path, "cwd/extra.pl", "ok.\n")
    sc = load_scenario(str(write(tmp_path, "s.json", v2(rules=["own.pl"]))))
    monkeypatch.chdir(tmp_path / "cwd")
    o = sc.with_overrides(goal=" kpeg_1 ", rules=["extra.pl", str(tmp_path / "own.pl")])
    assert o.goal == "kpeg_1" and o.parts == sc.parts and o.name == sc.name
    assert o.rules == (str((tmp_path / "own.pl").resolve()), str(extra.resolve()))
    assert sc.goal == "peg_in_block_clamp"  # the original is unchanged
    assert sc.with_overrides() is sc
    assert sc.with_overrides(goal=None, rules=()) == sc


def test_override_errors(tmp_path):
    sc = load_scenario(DEFAULT)
    with pytest.raises(RuleFileError, match="no such rule file") as e:
        sc.with_overrides(rules=[str(tmp_path / "missing.pl")])
    assert "missing.pl" in str(e.value)
    with pytest.raises(RuleFileError, match="directory"):
        sc.with_overrides(rules=[str(tmp_path)])
    with pytest.raises(InvalidValue, match="--goal"):
        sc.with_overrides(goal="  ")


def test_the_goal_plans_with_the_scenarios_rules():
    from iras.planning import plan_goal

    sc = load_scenario(DEFAULT).with_overrides(rules=[str(RULES)])
    plan, info = plan_goal(sc.goal, rules=sc.rules)
    assert plan.actions and info.rules == (str(RULES.resolve()),)


# -- the shipped scenarios ---------------------------------------------------------------------


def test_every_named_goal_has_its_scenario():
    from iras.planning.planner import goal_names

    assert set(goal_names()) <= set(scenario_names())
    assert DEFAULT in scenario_names()


@pytest.mark.parametrize("name", scenario_names())
def test_every_shipped_scenario_loads_and_plans(name):
    from iras.planning import plan_goal

    raw = json.loads((SCENARIO_DIR / f"{name}.json").read_text())
    assert raw["format"] == "iras-scenario/2"
    sc = load_scenario(name)
    assert sc.name == name and sc.goal == name
    assert sc.parts and sc.noise_xy_m > 0 and sc.noise_theta_rad > 0
    plan, _ = plan_goal(sc.goal, rules=sc.rules)
    assert plan.actions
    # every thrown part appears in the plan
    text = json.dumps(plan.to_dict())
    for p in sc.parts:
        assert p in text, (name, p)


def test_the_shipped_parts():
    assert dict(load_scenario("two_pegs_two_holes").parts) == {
        "block2": "block2",
        "peg_a": "peg2",
        "peg_b": "peg2",
    }
    for k in range(1, 7):
        sc = load_scenario(f"kpeg_{k}")
        assert list(sc.parts) == ["block_kh"] + [f"peg_{i}" for i in range(1, k + 1)]
        raw = json.loads((SCENARIO_DIR / f"kpeg_{k}.json").read_text())
        assert isinstance(raw["parts"], list)  # the models come from the cell database


def test_list_scenarios():
    rows = list_scenarios()
    assert [r["name"] for r in rows] == scenario_names()
    for r in rows:
        assert set(r) == {"name", "goal", "description", "parts", "origin"}
        assert r["description"] and isinstance(r["parts"], dict)
        assert r["origin"] == "shipped"


# -- bad files: the error names the file and the key -------------------------------------------

BAD = [
    ({"format": "iras-scenario/3"}, ["format", "iras-scenario/2"]),
    ({"parts": {"peg": "nosuchmodel"}}, ["parts.peg", "nosuchmodel", "unknown part model"]),
    ({"parts": ["nosuchpart"]}, ["parts[0]", "nosuchpart"]),
    ({"parts": {"peg_a": "peg"}}, ["parts.peg_a", "peg2"]),
    ({"parts": {"peg": "peg2"}}, ["parts.peg", "part model"]),
    ({"parts": ["peg", "peg"]}, ["parts", "peg named twice"]),
    ({"parts": []}, ["parts", "at least one"]),
    ({"parts": "peg"}, ["parts"]),
    ({"parts": None}, ["parts", "missing"]),
    ({"goal": None}, ["goal", "missing"]),
    ({"goal": ""}, ["goal"]),
    ({"sensor_noise": {"xy_m": -0.1}}, ["sensor_noise.xy_m", "-0.1", ">= 0"]),
    ({"sensor_noise": {"theta_rad": "big"}}, ["sensor_noise.theta_rad", "number"]),
    ({"sensor_noise": {"z_m": 0.1}}, ["sensor_noise.z_m"]),
    ({"rules": ["missing.pl"]}, ["rules[0]", "missing.pl", "no such rule file"]),
    ({"rules": 3}, ["rules"]),
    ({"regrasp_area": "nowhere"}, ["regrasp_area", "nowhere"]),
    ({"held": "peg"}, ["held", "iras-scenario/1"]),
    ({"parst": ["peg"]}, ["parst", "not a key"]),
]


@pytest.mark.parametrize("change, words", BAD, ids=[str(c) for c, _ in BAD])
def test_bad_scenario_file(tmp_path, change, words):
    f = write(tmp_path, "bad.json", v2(**{k: v for k, v in change.items() if v is not None}))
    if None in change.values():  # a missing key
        d = json.loads(f.read_text())
        for k, v in change.items():
            if v is None:
                d.pop(k, None)
        f.write_text(json.dumps(d))
    with pytest.raises(InvalidValue) as e:
        load_scenario(str(f))
    msg = str(e.value)
    assert str(f) in msg, msg
    for w in words:
        assert w in msg, (w, msg)


@pytest.mark.parametrize("value", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_noise(tmp_path, value):
    f = write(
        tmp_path,
        "nan.json",
        '{"format": "iras-scenario/2", "name": "x", "goal": "peg_in_block_clamp", '
        '"parts": ["peg", "block"], "sensor_noise": {"xy_m": 0.001, "theta_rad": ' + value + "}}",
    )
    with pytest.raises(InvalidValue) as e:
        load_scenario(str(f))
    assert str(f) in str(e.value) and "sensor_noise.theta_rad" in str(e.value)


def test_v1_keys(tmp_path):
    d = json.loads(V1_FILE.read_text())
    f = write(tmp_path, "v1.json", {**d, "held": "gear"})
    with pytest.raises(InvalidValue, match="held") as e:
        load_scenario(str(f))
    assert str(f) in str(e.value)
    f = write(tmp_path, "v1r.json", {**d, "rules": ["x.pl"]})
    with pytest.raises(InvalidValue, match="iras-scenario/2"):
        load_scenario(str(f))


@pytest.mark.parametrize(
    "text, words",
    [
        ("{bad", ["json"]),
        ("[1, 2]", ["object"]),
        ('{"format": "iras-scenario/2", "name": "a", "name": "b"}', ["'name'", "twice"]),
    ],
)
def test_unreadable_scenario_file(tmp_path, text, words):
    f = write(tmp_path, "s.json", text)
    with pytest.raises(InvalidValue) as e:
        load_scenario(str(f))
    assert str(f) in str(e.value)
    for w in words:
        assert w in str(e.value).lower()


def test_unknown_scenario_names_the_known_ones(tmp_path):
    with pytest.raises(InvalidValue) as e:
        load_scenario("nosuch")
    assert "nosuch" in str(e.value) and DEFAULT in str(e.value)
    with pytest.raises(InvalidValue, match="no such scenario file"):
        load_scenario(str(tmp_path / "missing.json"))
    with pytest.raises(InvalidValue, match="directory"):
        load_scenario(str(tmp_path) + "/")


# -- the CLI ---------------------------------------------------------------------------------


def test_run_list_json(capsys):
    assert main(["run", "--list", "--json"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    obj = json.loads(out[0])
    assert obj["ok"] is True
    assert [s["name"] for s in obj["scenarios"]] == scenario_names()
    by = {s["name"]: s for s in obj["scenarios"]}
    assert by[DEFAULT]["goal"] == DEFAULT
    assert by["kpeg_2"]["parts"] == {"block_kh": "block6", "peg_1": "peg6", "peg_2": "peg6"}


def test_run_list_human(capsys):
    assert main(["run", "--list"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == len(scenario_names())
    assert any(ln.startswith("two_pegs_two_holes ") and "peg_a" in ln for ln in lines)


@pytest.mark.parametrize("command", [["run"], ["batch", "--trials", "1"]])
def test_cli_bad_scenario_input_is_exit_2(tmp_path, capsys, command):
    bad = write(tmp_path, "bad.json", v2(parts={"peg": "nosuchmodel"}))
    assert main([*command, "--scenario", str(bad), "--json"]) == 2
    obj = json.loads(capsys.readouterr().out)
    assert obj["ok"] is False and "parts.peg" in obj["error"] and str(bad) in obj["error"]
    assert main([*command, "--rules", str(tmp_path / "missing.pl"), "--json"]) == 2
    obj = json.loads(capsys.readouterr().out)
    assert "missing.pl" in obj["error"] and obj["type"] == "RuleFileError"
    assert main([*command, "--goal", " ", "--json"]) == 2
    assert "--goal" in json.loads(capsys.readouterr().out)["error"]


def test_run_and_batch_take_goal_and_repeated_rules():
    from iras.cli import build_parser

    p = build_parser()
    for cmd in (["run"], ["batch", "--trials", "1"]):
        a = p.parse_args([*cmd, "--goal", "kpeg_2", "--rules", "a.pl", "--rules", "b.pl"])
        assert a.goal == "kpeg_2" and a.rules == ["a.pl", "b.pl"]
        a = p.parse_args(cmd)
        assert a.goal is None and not a.rules and a.scenario == DEFAULT
