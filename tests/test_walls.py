"""The walls of docs/architecture.md that import-linter cannot see (``make lint`` checks the
imports): the simulator's cameras satisfy the camera port, and one file of iras/logic/prolog/ calls janus."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from iras.interfaces import camera as port

PROLOG = Path(__file__).resolve().parents[1] / "iras" / "logic" / "prolog"

#: What calling Python from Prolog looks like: janus' library, its py_* predicates, janus:Goal.
JANUS_USE = re.compile(r"library\(janus\)|\bjanus:|\bpy_(call|iter|import|run|setattr|free)\(")


def test_the_simulated_cameras_satisfy_the_camera_port():
    from iras.sim.cameras import CameraRenderer
    from iras.sim.studio import SimulatedStudio

    studio = SimulatedStudio()
    assert isinstance(studio, port.TrainingStudio)
    for r in (studio.overhead, studio.gripper):
        assert isinstance(r, CameraRenderer)
        assert isinstance(r, port.Renderer) and isinstance(r, port.CameraSource)
    img = studio.overhead.render([], None, np.random.default_rng(0))
    assert isinstance(img, port.Snapshot) and isinstance(img.camera, port.CameraModel)
    assert isinstance(studio.nominal_overhead_camera(), port.CameraModel)
    targets = studio.calibration_targets()
    assert targets and all(isinstance(t, port.CalibrationTarget) for t in targets)
    assert all(isinstance(t.object, port.SceneObject) for t in targets)
    T = studio.gripper_camera_pose(0.7, 0.0, 0.45, 0.3)
    assert T.shape == (4, 4)


def test_the_simulator_reuses_the_ports_scene_object():
    from iras.sim import scene

    assert scene.SceneObject is port.SceneObject
    assert scene.CameraSource is port.CameraSource


def test_only_the_bridge_calls_python_from_prolog():
    files = sorted(PROLOG.glob("*.pl")) + sorted(PROLOG.glob("*.plt"))
    assert any(f.name == "bridge.pl" for f in files)
    offenders = []
    for f in files:
        if f.name == "bridge.pl":
            continue
        for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("%", 1)[0]
            if JANUS_USE.search(code):
                offenders.append(f"{f.name}:{n}: {line.strip()}")
    assert not offenders, "janus used outside iras/logic/prolog/bridge.pl:\n" + "\n".join(offenders)
