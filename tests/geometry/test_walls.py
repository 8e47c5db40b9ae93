"""Item 4 of the review (the architecture's wall): geometry is the floor of iras. It imports
no other iras package but ``iras.errors``, ``iras.types`` and the base modules that find data,
keep caches and read and write files (``iras.datafolders``, ``iras.cache``, ``iras.jsonfile``,
``iras.files``, which import nothing of iras but ``iras.errors`` and each other), neither in
its source (any import statement, also inside functions) nor when it runs."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

GEOMETRY = Path(__file__).resolve().parents[2] / "iras" / "geometry"
ALLOWED = {
    "iras",
    "iras.errors",
    "iras.types",
    "iras.datafolders",
    "iras.cache",
    "iras.files",
    "iras.jsonfile",
}


def _iras_imports(path: Path) -> list[str]:
    mods = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            mods += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # a relative import stays inside the package only at level 1
                mods.append("iras.geometry" if node.level == 1 else "iras.<relative>")
            elif node.module:
                mods.append(node.module)
    return [m for m in mods if m == "iras" or m.startswith("iras.")]


def test_sources_import_only_errors_and_types():
    files = sorted(GEOMETRY.rglob("*.py"))
    assert len(files) >= 10
    bad = [
        (p.relative_to(GEOMETRY).as_posix(), m)
        for p in files
        for m in _iras_imports(p)
        if not (m.startswith("iras.geometry") or m in ALLOWED)
    ]
    assert bad == []


def test_the_wall_check_sees_a_forbidden_import(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("def f():\n    from iras.kinematics import ik\n    from . import cell\n")
    assert _iras_imports(probe) == ["iras.kinematics", "iras.geometry"]


def test_importing_every_geometry_module_loads_no_other_iras_package():
    code = (
        "import importlib, pkgutil, sys\n"
        "import iras.geometry as g\n"
        "for m in pkgutil.iter_modules(g.__path__):\n"
        "    importlib.import_module('iras.geometry.' + m.name)\n"
        "print(' '.join(sorted(k for k in sys.modules\n"
        "                      if k.startswith('iras') and not k.startswith('iras.geometry'))))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True
    ).stdout.split()
    assert set(out) <= ALLOWED, out
