"""A part held in the gripper fills the gripper camera's view: when the cell refuses a transfer
because of a part execution has not located, the held part is put back where it was picked up
(back along the stopped path, straight down, let go), the obstacle is located with the freed
camera, and the chain of the put-back part is planned again (its pickup undone in the network,
so the augmented plan stays valid)."""

from __future__ import annotations

import pytest

from iras.harness.episode import EpisodeRunner


@pytest.fixture(scope="module")
def runner():
    return EpisodeRunner("kpeg_4", sensor="vision")


def test_a_held_block_is_put_back_to_look_at_an_unseen_peg(runner):
    # seed 10002: block_kh is held when the transfer to the regrasp area meets peg_4, unseen;
    # before the put-back this episode ended "sensing: unreachable_view"
    res = runner.run(10002)
    kinds = [r["kind"] for r in res.recoveries]
    assert "put_back_to_look" in kinds, kinds
    put = next(r for r in res.recoveries if r["kind"] == "put_back_to_look")
    assert put["part"] == "block_kh" and put["obstacle"] == "peg_4" and put["undone"]
    assert res.success, res.reason
    assert res.plan_problems == []
