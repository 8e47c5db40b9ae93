"""Run every plunit suite (``iras/logic/prolog/*.plt``) inside the embedded engine.

One pytest test per ``.plt`` file; a failure names each failed Prolog test as
``unit:test``. The suites run in the same process as the Python predicates they call.
"""

from __future__ import annotations

from pathlib import Path

import pytest

PROLOG = Path(__file__).resolve().parents[1] / "iras" / "logic" / "prolog"
PLT_FILES = sorted(PROLOG.glob("*.plt"))


def test_every_prolog_file_has_a_suite():
    missing = [p.name for p in sorted(PROLOG.glob("*.pl")) if not p.with_suffix(".plt").exists()]
    assert not missing, f"Prolog files without a plunit suite beside them: {missing}"


@pytest.mark.parametrize("plt", PLT_FILES, ids=[p.name for p in PLT_FILES])
def test_plunit_suite(engine, plt):
    report = engine.run_test_file(plt)
    assert not report["failed"], f"{plt.name}: failed Prolog tests: {', '.join(report['failed'])}"
    assert report["passed"] > 0, f"{plt.name}: no Prolog test ran"
