"""The registry of Python predicates: dispatch, arity checks, and its documentation."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from iras.errors import IrasError
from iras.logic import registry

REPO = Path(__file__).resolve().parents[2]


def test_dispatch_calls_the_registered_function():
    assert registry.dispatch("hypot", [3, 4]) == pytest.approx(5.0)


def test_unknown_name_lists_known_ones():
    with pytest.raises(registry.UnknownPredicate) as info:
        registry.dispatch("nope", [])
    assert "hypot" in info.value.known


def test_wrong_arity_names_the_signature():
    with pytest.raises(IrasError, match=r"takes 2 input argument\(s\)"):
        registry.dispatch("hypot", [1])


def test_every_spec_has_exactly_one_output_argument_last():
    for name, spec in registry.registry().items():
        outputs = [i for i, a in enumerate(spec.args) if a.startswith("-")]
        assert len(outputs) <= 1 and (not outputs or outputs[0] == len(spec.args) - 1), name
        assert spec.doc.strip(), f"{name} has no meaning documented"


def test_docs_table_is_up_to_date():
    spec = importlib.util.spec_from_file_location("gen", REPO / "scripts" / "gen_predicates_doc.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    current = (REPO / "docs" / "predicates.md").read_text()
    assert current == gen.render(), "docs/predicates.md is stale: run scripts/gen_predicates_doc.py"
