"""Item 7: ``iras cell [--json]``."""

from __future__ import annotations

import json

import pytest

from iras.cli import main
from iras.geometry import grasps, load_part, stable_pose_classes


def _json(capsys, argv):
    code = main(argv)
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1, "--json prints exactly one line"
    return code, json.loads(out[0])


def test_cell_json_keys(capsys):
    code, d = _json(capsys, ["cell", "--json"])
    assert code == 0
    assert {"parts", "fixtures", "mate"} <= set(d)
    names = {p["name"] for p in d["parts"]}
    assert {"block", "peg"} <= names
    for p in d["parts"]:
        part = load_part(p["name"])
        assert p["faces"] == list(part.faces)
        assert p["grasps"] == len(grasps(part))
        classes = stable_pose_classes(part)
        assert [c["name"] for c in p["stable_pose_classes"]] == [c.name for c in classes]
        assert sum(c["probability"] for c in p["stable_pose_classes"]) == pytest.approx(1.0)
    assert d["fixtures"][0]["name"] == "clamp"
    assert d["fixtures"][0]["opening_m"] == pytest.approx(0.08)
    m = d["mate"]
    block, peg = load_part("block"), load_part("peg")
    assert m["hole_radius_m"] == pytest.approx(block.mate_features["hole"].radius)
    assert m["peg_radius_m"] == pytest.approx(peg.mate_features["shaft"].radius)


def test_cell_text(capsys):
    assert main(["cell"]) == 0
    out = capsys.readouterr().out
    assert "part block" in out and "fixture clamp" in out and "clearance 1.0 mm" in out


def test_cell_check_good_and_bad_file(capsys, tmp_path):
    src = load_part("peg").path
    data = json.loads(src.read_text())
    data["name"] = "peg2"
    data["mates"] = []
    good = tmp_path / "peg2.json"
    good.write_text(json.dumps(data))
    code, d = _json(capsys, ["cell", "--check", str(good), "--json"])
    assert code == 0 and d["part"]["name"] == "peg2"
    data["faces"].append(dict(data["faces"][0]))
    bad = tmp_path / "peg3.json"
    data["name"] = "peg3"
    bad.write_text(json.dumps(data))
    code, d = _json(capsys, ["cell", "--check", str(bad), "--json"])
    assert code == 2
    assert d["ok"] is False and "named twice" in d["error"] and "peg3.json" in d["error"]
    # a mate naming a part the database does not have
    data = json.loads(src.read_text())
    data["name"] = "peg4"
    data["mates"][0]["other_part"] = "anvil"
    (tmp_path / "peg4.json").write_text(json.dumps(data))
    code, d = _json(capsys, ["cell", "--check", str(tmp_path / "peg4.json"), "--json"])
    assert code == 2 and "unknown other_part 'anvil'" in d["error"]
    assert main(["cell", "--check", str(tmp_path / "missing.json")]) == 2
    assert "iras: error" in capsys.readouterr().err


def test_cell_check_fixture_and_cell_files(capsys, tmp_path):
    from iras.geometry.cell import CELL_PATH
    from iras.geometry.fixtures import FIXTURE_DIR

    clamp = json.loads((FIXTURE_DIR / "clamp.json").read_text())
    good = tmp_path / "vise.json"
    good.write_text(json.dumps(clamp))
    code, d = _json(capsys, ["cell", "--check", str(good), "--json"])
    assert code == 0 and d["fixture"]["name"] == "clamp" and d["fixture"]["opening_m"] == 0.08
    clamp["boxes"][0]["size"] = [0.16, float("nan"), 0.01]
    bad = tmp_path / "vise2.json"
    bad.write_text(json.dumps(clamp))
    code, d = _json(capsys, ["cell", "--check", str(bad), "--json"])
    assert code == 2 and "vise2.json" in d["error"] and "boxes[0].size" in d["error"]
    cell = json.loads(CELL_PATH.read_text())
    cell["fixtures"][0]["model"] = "anvil"
    bad_cell = tmp_path / "cell.json"
    bad_cell.write_text(json.dumps(cell))
    code, d = _json(capsys, ["cell", "--check", str(bad_cell), "--json"])
    assert code == 2 and "cell.json" in d["error"] and "fixtures[0].model" in d["error"]
    assert "unknown fixture model 'anvil'" in d["error"]
    code, d = _json(capsys, ["cell", "--check", str(CELL_PATH), "--json"])
    assert code == 0 and d["cell"]["fixtures"] == ["clamp"]
