"""Fixtures shared by the whole suite."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def engine():
    """The process-wide embedded SWI-Prolog engine."""
    from iras.logic.engine import get_engine

    return get_engine()


@pytest.fixture(scope="session")
def repo() -> Path:
    """The repository root."""
    return REPO
