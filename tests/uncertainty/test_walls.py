"""The uncertainty core's wall: it imports only numpy, scipy, iras.errors, iras.types,
iras.geometry and itself (what the execution planner, sensors and simulator may all use)."""

from __future__ import annotations

import ast
from pathlib import Path

import iras.uncertainty

ALLOWED = ("numpy", "scipy", "iras.errors", "iras.types", "iras.geometry", "iras.uncertainty")
STDLIB = ("__future__", "collections", "dataclasses", "functools", "math", "typing")


def test_uncertainty_imports_only_the_floor():
    folder = Path(iras.uncertainty.__file__).parent
    bad = []
    for path in sorted(folder.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for n in names:
                top = n.split(".")[0]
                if top in STDLIB:
                    continue
                if not any(n == a or n.startswith(a + ".") for a in ALLOWED):
                    bad.append(f"{path.name}: {n}")
    assert not bad, bad
