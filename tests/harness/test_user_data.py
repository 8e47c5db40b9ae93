"""A data folder of the user's own (``--data DIR``, ``IRAS_DATA``): parts, a scenario and a cell
overlay added to the shipped data, vision trained for the new parts on first use, nothing
written into the package (issue 11, item 1 and 2)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from iras.cli import main
from iras.datafolders import (
    DataFolderError,
    cell_data,
    find_file,
    names,
    shipped_folder,
    user_folders,
    using_data_folders,
)

SHIPPED = shipped_folder()


def _renamed(model: str, new: str, partner: tuple[str, str] | None = None) -> dict:
    """The shipped part ``model`` as a new part named ``new`` (its mates renamed to
    ``partner`` = (old other part, new other part))."""
    data = json.loads((SHIPPED / "parts" / f"{model}.json").read_text())
    data["name"] = new
    data["description"] = f"A user's copy of {model}."
    if partner is not None:
        for m in data.get("mates", []):
            m["id"] = m["id"].replace(model, new).replace(partner[0], partner[1])
            m["other_part"] = partner[1]
    return data


#: The user's peg4 into the shipped block on the table (a mate partner across folders).
GOAL = (
    "assembled(peg4_on_block, gripper_held_object(peg4), "
    "placed_object(block, regrasp_area, block_bottom), "
    "mate_faces([shaft_side-hole_wall, shoulder-top]), mate_transform(peg4_in_block_hole), "
    "mate_vector([0, 0, -1]))"
)


@pytest.fixture
def user_dir(tmp_path):
    """A folder with a block and a peg of the user's own (block3, peg3 into it), another peg
    (peg4, into the shipped block) and a scenario for peg4."""
    d = tmp_path / "mydata"
    (d / "parts").mkdir(parents=True)
    (d / "scenarios").mkdir()
    (d / "parts" / "block3.json").write_text(json.dumps(_renamed("block", "block3")))
    (d / "parts" / "peg3.json").write_text(json.dumps(_renamed("peg", "peg3", ("block", "block3"))))
    (d / "parts" / "peg4.json").write_text(json.dumps(_renamed("peg", "peg4", ("block", "block"))))
    (d / "scenarios" / "peg4_on_block.json").write_text(
        json.dumps(
            {
                "format": "iras-scenario/2",
                "description": "The user's peg into the shipped block on the table.",
                "goal": GOAL,
                "parts": {"block": "block", "peg4": "peg4"},
            }
        )
    )
    return d


def _package_stamps() -> dict[str, int]:
    return {str(p): p.stat().st_mtime_ns for p in SHIPPED.rglob("*") if p.is_file()}


def test_folders_come_before_the_shipped_data_and_are_restored(user_dir, monkeypatch):
    monkeypatch.delenv("IRAS_DATA", raising=False)
    assert "peg3" not in names("parts")
    with using_data_folders([user_dir]):
        assert user_folders() == (user_dir.resolve(),)
        assert os.environ["IRAS_DATA"] == str(user_dir.resolve())
        assert {"peg3", "block3", "peg", "block"} <= set(names("parts"))
        assert find_file("parts", "peg3") == user_dir.resolve() / "parts" / "peg3.json"
        assert find_file("scenarios", "peg4_on_block") is not None
        # a user's file of a shipped name overrides the shipped one
        (user_dir / "parts" / "peg.json").write_text("{}")
        assert find_file("parts", "peg") == user_dir.resolve() / "parts" / "peg.json"
    assert user_folders() == () and "IRAS_DATA" not in os.environ
    assert find_file("parts", "peg") == SHIPPED / "parts" / "peg.json"


def test_a_missing_folder_is_one_clear_error(tmp_path, capsys):
    with (
        pytest.raises(DataFolderError, match="no such folder"),
        using_data_folders([tmp_path / "nope"]),
    ):
        pass
    code = main(["cell", "--data", str(tmp_path / "nope"), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 2 and out["ok"] is False and "nope" in out["error"]
    assert out["type"] == "DataFolderError"


def test_the_cell_overlay_merges_instances_and_areas(user_dir):
    (user_dir / "cell.json").write_text(
        json.dumps(
            {
                "format": "iras-cell/1",
                "instances": {"peg3_a": "peg3", "peg3_b": "peg3"},
                "areas": {"my_bin": {"x_min": 0.9, "x_max": 1.0, "y_min": 0.0, "y_max": 0.1}},
            }
        )
    )
    with using_data_folders([user_dir]):
        data, where = cell_data()
        assert where == user_dir.resolve() / "cell.json"
        assert data["instances"]["peg3_a"] == "peg3" and data["instances"]["peg_1"] == "peg6"
        assert {"throw_region", "regrasp_area", "storage_bin", "my_bin"} <= set(data["areas"])
        from iras.geometry.cell import load_cell

        cell = load_cell()
        assert cell.model_of("peg3_b") == "peg3" and "my_bin" in cell.areas
    from iras.geometry.cell import load_cell

    assert "my_bin" not in load_cell().areas


def test_a_part_file_checked_in_its_own_folder_finds_its_partner(user_dir, capsys):
    code = main(["cell", "--check", str(user_dir / "parts" / "peg3.json"), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["ok"], out


def test_a_user_scenario_assembles_with_vision_trained_on_first_use(
    user_dir, tmp_path, monkeypatch, capsys
):
    """The issue's "done when", small: two part files and a scenario in a folder of one's own,
    `iras batch --data DIR --scenario NAME --sensor vision` assembles; the new parts' vision
    is trained once (one line says so) into the cache, the package is untouched."""
    monkeypatch.setenv("IRAS_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("IRAS_PLAN_CACHE", raising=False)
    before = _package_stamps()
    argv = ["batch", "--data", str(user_dir), "--scenario", "peg4_on_block"]
    argv += ["--trials", "3", "--seed", "40", "--sensor", "vision", "--json"]
    code = main(argv)
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert code == 0, out
    assert out["success_rate"] == 1.0, [r["reason"] for r in out["rows"]]
    lines = [ln for ln in captured.err.splitlines() if "vision: training exemplars" in ln]
    assert len(lines) == 1 and "peg4" in lines[0] and "block" not in lines[0]
    cache = Path(tmp_path / "cache")
    assert len(list((cache / "exemplars").glob("*.json"))) == 1  # the shipped block's fit
    assert list((cache / "gstar").glob("*.npz")) and list((cache / "plans").glob("*.json"))
    # the second run reads what the first stored: no training
    again = ["batch", "--data", str(user_dir), "--scenario", "peg4_on_block"]
    code = main([*again, "--trials", "1", "--seed", "50", "--sensor", "vision", "--json"])
    captured = capsys.readouterr()
    assert code == 0 and "vision: training" not in captured.err
    assert json.loads(captured.out)["success_rate"] == 1.0
    assert _package_stamps() == before


def test_an_edited_part_file_is_never_used_with_stale_vision(user_dir, tmp_path, monkeypatch):
    from iras.harness.vision import exemplar_key

    monkeypatch.setenv("IRAS_CACHE_DIR", str(tmp_path / "cache"))
    with using_data_folders([user_dir]):
        k1 = exemplar_key("peg3")
        path = user_dir / "parts" / "peg3.json"
        data = json.loads(path.read_text())
        data["description"] += " Edited."
        path.write_text(json.dumps(data))
        assert exemplar_key("peg3") != k1
        assert exemplar_key("peg") == exemplar_key("peg")  # the shipped one is untouched


def test_an_edited_part_file_gives_fresh_grasp_sets_in_the_same_process(user_dir):
    """The geometry's caches are keyed by the loaded model: after an edit of the part file, the
    mate grasps are those of the new file, not a stale entry under the same part name."""
    from iras.geometry.grasp_sets import fixture_grasps, mate_grasps

    path = user_dir / "parts" / "peg4.json"
    with using_data_folders([user_dir]):
        before = len(mate_grasps("peg4", "peg4_in_block_hole"))
        fixtured = len(
            fixture_grasps("block", "clamp", [("bottom", "base"), ("yneg", "fixed_jaw")])
        )
        data = json.loads(path.read_text())
        data["grasp_steps"] = {"position_m": 0.006, "approach_deg": 22.5}
        path.write_text(json.dumps(data))
        st = path.stat()
        os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))
        after = len(mate_grasps("peg4", "peg4_in_block_hole"))
        assert after > before > 0
        assert (
            len(fixture_grasps("block", "clamp", [("bottom", "base"), ("yneg", "fixed_jaw")]))
            == fixtured
        )
