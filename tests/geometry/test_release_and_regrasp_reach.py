"""Two things the geometry of a generated pair tells before any episode: whether the gripper can
let go of a part the clamp has moved (the fixture's OkGrasps), and whether any regrasp chain
reaches a grasp that serves the mate from each pose class (``iras cell --check`` warns)."""

from __future__ import annotations

import json

import pytest

from iras.cli import main
from iras.datafolders import using_data_folders
from iras.geometry import load_part
from iras.geometry.cell import load_cell
from iras.geometry.grasp_sets import fixture_boxes_world, fixture_grasps, fixture_pose_for
from iras.geometry.grasps import grasp_is_free, grasps
from iras.geometry.partgen import PairSpec, block_part, pair_parts

PAIRS = [("bottom", "base"), ("yneg", "fixed_jaw")]


def _write(folder, *specs):
    (folder / "parts").mkdir(exist_ok=True)
    for spec in specs:
        (folder / "parts" / f"{spec['name']}.json").write_text(json.dumps(spec))


def test_fixture_grasps_let_go_where_the_part_was_set_down(tmp_path):
    # An 80 mm block fills the clamp's length: the clamp closes 20 mm and moves the block to
    # its fixtured pose inside the jaws while the gripper still holds it where it set it
    # down; opening there, a finger of a grasp across the block's length meets the jaw.
    _write(tmp_path, block_part("longblock", (0.08, 0.06, 0.036), 0.013, 0.025))
    with using_data_folders([tmp_path]):
        part = load_part("longblock")
        pose = fixture_pose_for("longblock", "clamp", PAIRS)
        fixture = load_cell().fixture("clamp")
        open_boxes = fixture_boxes_world(fixture, pose.open_opening)
        closed_boxes = fixture_boxes_world(fixture, pose.width)
        ok = {g.id for g in fixture_grasps("longblock", "clamp", PAIRS)}
        assert ok
        set_and_fixtured = {
            g.id
            for g in grasps(part)
            if grasp_is_free(g, pose.T_world_placed, boxes=open_boxes)
            and grasp_is_free(g, pose.T_world_fixtured, boxes=closed_boxes)
        }
        refused = set_and_fixtured - ok
        assert refused, "some grasp free when set down and fixtured must hit the closed jaws"
        for g in grasps(part):
            if g.id in refused:
                assert not grasp_is_free(g, pose.T_world_placed, boxes=closed_boxes)
            if g.id in ok:
                assert grasp_is_free(g, pose.T_world_placed, boxes=closed_boxes)


@pytest.mark.parametrize(
    ("head", "warned"),
    [
        # a 36 mm hexagonal head lies on a side with its face pairs at 30 degrees to the
        # vertical, the lower finger below the table: only the shaft is picked up there,
        # and no chain reaches a grasp of the head that the mate permits
        ("hex", True),
        ("box", False),
    ],
)
def test_cell_check_warns_of_pose_classes_no_regrasp_chain_leaves(tmp_path, capsys, head, warned):
    if head == "hex":
        spec = PairSpec("p", 6, (0.036,), 0.030, 0.008, 0.025, (0.080, 0.050, 0.040))
    else:
        spec = PairSpec("p", 0, (0.045, 0.040), 0.030, 0.012, 0.025, (0.090, 0.045, 0.040))
    _write(tmp_path, *(part for part, _ in pair_parts(spec)))
    peg_file = tmp_path / "parts" / "p_peg.json"
    code = main(["cell", "--data", str(tmp_path), "--check", str(peg_file), "--json"])
    out = json.loads(capsys.readouterr().out)["part"]
    assert code == 0
    (mate,) = out["mates"]
    stuck = [w for w in out["warnings"] if "no chain of regrasps" in w]
    if warned:
        assert mate["p_no_regrasp_path"] > 0.9
        assert len(stuck) == 1 and "p_peg_side0" in stuck[0] and "NoRegraspPath" in stuck[0]
    else:
        assert mate["p_no_regrasp_path"] == 0.0 and not stuck
