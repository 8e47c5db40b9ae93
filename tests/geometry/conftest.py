"""Fixtures shared by the geometry tests: the paper's two parts and the clamp."""

from __future__ import annotations

import pytest

from iras.geometry import load_cell, load_part

#: The paper's parts (Sec. III): a block with a round hole and a peg with a round shaft.
PAPER_PARTS = ("block", "peg")


@pytest.fixture(params=PAPER_PARTS)
def part(request):
    """Each of the paper's parts in turn (a test taking it runs once per part)."""
    return load_part(request.param)


@pytest.fixture
def block():
    return load_part("block")


@pytest.fixture
def clamp():
    """The pneumatic clamp as placed in the shipped cell."""
    return load_cell().fixture("clamp")
