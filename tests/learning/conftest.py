"""Demonstrations shared by the learning tests (made once per session: seeds 11..14 are the
tests'; the benchmark uses seeds from 100000 on)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def clamp_demo():
    """A synthetic demonstration of the paper's goal (seed 11) and its info."""
    from iras.learning.synthetic import make_demonstration

    return make_demonstration("peg_in_block_clamp", 11)


@pytest.fixture(scope="session")
def clamp_file(clamp_demo, tmp_path_factory):
    """That demonstration written as an iras-demo/1 file."""
    from iras.learning.demo_format import write

    path = tmp_path_factory.mktemp("demo") / "clamp.jsonl"
    write(clamp_demo[0], path)
    return path
