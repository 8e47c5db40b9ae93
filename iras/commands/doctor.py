"""``iras doctor``: which SWI-Prolog and janus iras runs on, and whether each library works."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from importlib.metadata import PackageNotFoundError, version
from typing import Any

from iras.commands._output import emit_json, say

HELP = "report the SWI-Prolog, janus and library versions in use and whether each works"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``doctor`` takes no arguments besides ``--json``."""


def _numpy() -> None:
    import numpy as np

    a = np.array([[2.0, 1.0], [1.0, 3.0]])
    if not np.allclose(a @ np.linalg.solve(a, [1.0, 2.0]), [1.0, 2.0]):
        raise RuntimeError("linear solve is wrong")


def _scipy() -> None:
    import math

    from scipy.optimize import brentq

    root = brentq(lambda t: 0.3 * math.cos(t) - 0.4 * math.sin(t) + 0.2, 0.0, 2.0)
    if abs(root - 1.0550) > 1e-3:
        raise RuntimeError(f"brentq gave {root}")


def _pin() -> None:
    import numpy as np
    import pinocchio as pin

    model = pin.buildSampleModelManipulator()
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    if not np.all(np.isfinite(data.oMi[model.njoints - 1].translation)):
        raise RuntimeError("forward kinematics not finite")


def _fcl() -> None:
    import fcl
    import numpy as np

    a = fcl.CollisionObject(fcl.Box(0.1, 0.1, 0.1), fcl.Transform())
    b = fcl.CollisionObject(fcl.Box(0.1, 0.1, 0.1), fcl.Transform(np.array([0.05, 0.0, 0.0])))
    c = fcl.CollisionObject(fcl.Box(0.1, 0.1, 0.1), fcl.Transform(np.array([0.5, 0.0, 0.0])))
    req, res = fcl.CollisionRequest(), fcl.CollisionResult()
    if not fcl.collide(a, b, req, res) or fcl.collide(a, c, req, fcl.CollisionResult()):
        raise RuntimeError("box-box collision answers are wrong")


def _trimesh() -> None:
    import trimesh

    if not trimesh.creation.box((0.1, 0.2, 0.3)).is_watertight:
        raise RuntimeError("box mesh not watertight")


def _networkx() -> None:
    import networkx as nx

    if nx.shortest_path(nx.path_graph(4), 0, 3) != [0, 1, 2, 3]:
        raise RuntimeError("shortest path wrong")


#: distribution name -> (JSON key, smoke test)
CHECKS: dict[str, tuple[str, Callable[[], None]]] = {
    "numpy": ("numpy", _numpy),
    "scipy": ("scipy", _scipy),
    "pin": ("pin", _pin),
    "python-fcl": ("python_fcl", _fcl),
    "trimesh": ("trimesh", _trimesh),
    "networkx": ("networkx", _networkx),
}


def _check(dist: str, test: Callable[[], None]) -> dict[str, Any]:
    try:
        ver = version(dist)
    except PackageNotFoundError:
        return {"version": None, "ok": False, "error": "not installed"}
    try:
        test()
    except Exception as exc:  # a broken library is what doctor exists to report
        return {"version": ver, "ok": False, "error": f"{type(exc).__name__}: {exc}"}
    return {"version": ver, "ok": True}


def _prolog() -> dict[str, Any]:
    from iras.logic.engine import get_engine

    t0 = time.perf_counter()
    engine = get_engine()
    start_ms = (time.perf_counter() - t0) * 1e3
    inst = engine.installation
    h = engine.query_once("bridge:iras_call(hypot, [3, 4], H)")["H"]
    janus_version = engine.query_once("bridge:iras_call(versions, [], V)")["V"]["janus_swi"]
    ok = abs(h - 5.0) < 1e-12
    return {
        "swipl_version": inst.version_str,
        "swipl_path": inst.executable,
        "swipl_home": inst.home,
        "swipl_chosen_by": inst.source,
        "janus_version": str(janus_version),
        "janus_path": _janus_path(),
        "prolog_to_python": ok,
        "engine_start_ms": round(start_ms, 1),
    }


def _janus_path() -> str:
    import importlib.util

    spec = importlib.util.find_spec("janus_swi")
    return str(spec.origin) if spec and spec.origin else ""


def run(args: argparse.Namespace) -> int:
    """Check the environment; exit 0 when everything works, 1 otherwise."""
    report: dict[str, Any] = _prolog()  # raises SetupError (exit 2) when SWI-Prolog is unusable
    packages = {key: _check(dist, test) for dist, (key, test) in CHECKS.items()}
    ok = report["prolog_to_python"] and all(p["ok"] for p in packages.values())
    out = {"ok": ok, **report, **packages}
    if args.json:
        emit_json(out)
    else:
        say(
            f"SWI-Prolog {report['swipl_version']} at {report['swipl_path']} "
            f"(chosen by {report['swipl_chosen_by']}; home {report['swipl_home']})"
        )
        say(
            f"janus-swi {report['janus_version']} at {report['janus_path']}; "
            f"Prolog -> Python call {'works' if report['prolog_to_python'] else 'FAILS'}; "
            f"engine start {report['engine_start_ms']} ms"
        )
        for key, p in packages.items():
            state = "ok" if p["ok"] else f"BROKEN ({p.get('error')})"
            say(f"{key:<11} {p['version'] or '-':<10} {state}")
        say("all good" if ok else "some checks failed")
    return 0 if ok else 1
