"""Vision data for the parts a run uses: found in the shipped set or the cache, else trained.

The vision sensor needs an overhead calibration and, for every part model in the cell, the
exemplars of its stable pose classes (:mod:`iras.sensing.training`). Each is keyed by the
content it is made from (:func:`exemplar_key`, :func:`calibration_key`): the part file and
its mesh file, the camera file, the cell's table, throw region and cameras, the training
settings and :data:`TRAINING_VERSION`. :func:`vision_for` takes, per model, the first of

1. the exemplars shipped in the package (``iras/data/exemplars/``), when the key they were
   trained under (``meta.content_keys``) is the model's key now;
2. the cache's entry of that key (:mod:`iras.cache`, kind ``exemplars``);
3. training it now in the simulator's studio (one line says so; then stored in the cache).

So a part a user adds (``--data DIR``) is trained on first use, a part file that was edited
is trained again, and nothing is ever written into the installed package. The calibration
goes the same way (kind ``calibration``). This module lives in the harness because training
renders with the simulator's cameras, which the vision module itself never imports.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from iras import cache
from iras.datafolders import shipped_folder
from iras.geometry.cell import load_cell
from iras.geometry.parts import part_content
from iras.sensing.calibration import TwoPlaneCalibration
from iras.sensing.exemplars import FORMAT as EXEMPLAR_FORMAT
from iras.sensing.exemplars import ExemplarSet, alike_classes
from iras.sensing.training import calibrate_overhead, train_exemplars

#: Bump when the training or the rendering changes what training produces: every key changes,
#: so shipped and cached exemplars are trained again on first use.
TRAINING_VERSION = 1

#: The training settings of :func:`vision_for` (those of ``iras vision train`` by default).
TRAINING = {"views_per_face": 16, "template_views": 6, "overhead_views": 8, "seed": 0}

#: The shipped, pre-trained vision data (read only).
SHIPPED_EXEMPLARS = shipped_folder() / "exemplars" / "exemplars.json"
SHIPPED_CALIBRATION = shipped_folder() / "exemplars" / "overhead_calibration.json"


def _camera_content() -> dict:
    """What the cameras' images depend on besides the parts: the camera file, and the
    cell's table, throw region and camera entries."""
    cell = load_cell()
    region = cell.area("throw_region")
    camera_file = shipped_folder() / "cameras.json"
    return {
        "cameras_json": camera_file.read_text(encoding="utf-8"),
        "table": [cell.table.x_min, cell.table.x_max, cell.table.y_min, cell.table.y_max],
        "table_thickness": cell.table.thickness,
        "throw_region": [region.x_min, region.x_max, region.y_min, region.y_max],
        "cell_cameras": cell.cameras,
    }


def calibration_key(seed: int = 0) -> str:
    """The content key of the overhead calibration."""
    return cache.content_key(
        "calibration", TRAINING_VERSION, seed, _camera_content(), "iras-two-plane-calibration/1"
    )


def exemplar_key(model: str, settings: dict | None = None) -> str:
    """The content key of ``model``'s exemplars trained with ``settings`` (:data:`TRAINING`)."""
    s = {**TRAINING, **(settings or {})}
    return cache.content_key(
        "exemplars",
        TRAINING_VERSION,
        EXEMPLAR_FORMAT,
        sorted(s.items()),
        _camera_content(),
        part_content(model),
    )


@dataclass
class VisionData:
    """The vision data of a run.

    Attributes:
        exemplars: the exemplars of the models asked for.
        calibration: the overhead calibration.
        sources: per model, ``"shipped"``, ``"cache"`` or ``"trained"`` (and the calibration's
            under ``"<calibration>"``).
        seconds: per model trained now, its training time (s).
        alike: pairs of classes the 2-D features cannot tell apart, ``(a, b, d2)``.
    """

    exemplars: ExemplarSet
    calibration: TwoPlaneCalibration
    sources: dict[str, str] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    alike: list[tuple[str, str, float]] = field(default_factory=list)


def _shipped() -> tuple[ExemplarSet | None, dict]:
    try:
        ex = ExemplarSet.load(SHIPPED_EXEMPLARS)
    except (OSError, ValueError, KeyError):
        return None, {}
    return ex, dict(ex.meta.get("content_keys", {}))


def _load_calibration(seed: int, studio_factory, progress) -> tuple[TwoPlaneCalibration, str]:
    key = calibration_key(seed)
    try:
        shipped = json.loads(SHIPPED_CALIBRATION.read_text(encoding="utf-8"))
        if shipped.get("content_key") == key:
            return TwoPlaneCalibration.from_dict(shipped), "shipped"
    except (OSError, ValueError, KeyError):
        pass
    hit = cache.load_json("calibration", key)
    if isinstance(hit, dict):
        try:
            return TwoPlaneCalibration.from_dict(hit), "cache"
        except (KeyError, TypeError, ValueError):
            pass
    if progress:
        progress("vision: calibrating the overhead camera (first use of these cameras)")
    calib = calibrate_overhead(studio_factory(), seed)
    cache.store_json("calibration", key, calib.to_dict())
    return calib, "trained"


def vision_for(
    models: Iterable[str],
    *,
    progress: Callable[[str], None] | None = None,
    retrain: bool = False,
    settings: dict | None = None,
    studio_factory: Callable | None = None,
) -> VisionData:
    """The exemplars of ``models`` and the calibration (see the module docstring).

    Args:
        models: part model names.
        progress: called with one line per model trained now (and per class while training).
        retrain: train every model (and calibrate) even when shipped or cached data fits.
        settings: training settings over :data:`TRAINING`.
        studio_factory: makes the training studio (the simulator's by default).

    Raises:
        iras.errors.UnknownPart: a model has no part file.
        iras.sensing.training.TrainingError: a part cannot be trained (no polygon, no
            fiducial, an unstable corner count), naming the part and class.
    """
    if studio_factory is None:
        from iras.sim.studio import SimulatedStudio

        studio_factory = SimulatedStudio
    s = {**TRAINING, **(settings or {})}
    models = list(dict.fromkeys(models))
    sources: dict[str, str] = {}
    if retrain:
        if progress:
            progress("vision: calibrating the overhead camera")
        calib = calibrate_overhead(studio_factory(), s["seed"])
        cache.store_json("calibration", calibration_key(s["seed"]), calib.to_dict())
        sources["<calibration>"] = "trained"
    else:
        calib, sources["<calibration>"] = _load_calibration(s["seed"], studio_factory, progress)
    shipped, shipped_keys = _shipped()
    found: list[ExemplarSet] = []
    missing: list[str] = []
    keys = {m: exemplar_key(m, s) for m in models}
    for m in models:
        if retrain:
            missing.append(m)
            continue
        if shipped is not None and shipped_keys.get(m) == keys[m] and m in shipped.models:
            found.append(shipped.subset([m]))
            sources[m] = "shipped"
            continue
        hit = cache.load_json("exemplars", keys[m])
        if isinstance(hit, dict):
            try:
                found.append(ExemplarSet.from_dict(hit))
                sources[m] = "cache"
                continue
            except (KeyError, TypeError, ValueError):
                pass
        missing.append(m)
    seconds: dict[str, float] = {}
    if missing:
        if progress and not retrain:
            progress(
                f"vision: training exemplars for {', '.join(missing)} (first use of "
                f"{'this part file' if len(missing) == 1 else 'these part files'}; "
                "stored in the cache)"
            )
        studio = studio_factory()
        for m in missing:
            ex, _ = train_exemplars(
                studio,
                views_per_face=s["views_per_face"],
                template_views=s["template_views"],
                overhead_views=s["overhead_views"],
                seed=s["seed"],
                parts=[m],
                progress=progress if retrain else None,
                calibration=calib,
            )
            ex.meta["content_keys"] = {m: keys[m]}
            cache.store_json("exemplars", keys[m], ex.to_dict())
            seconds[m] = float(ex.meta["seconds_per_part"].get(m, 0.0))
            found.append(ex)
            sources[m] = "trained"
    merged = _merge(found)
    return VisionData(merged, calib, sources, seconds, alike_classes(merged))


def _merge(sets: Sequence[ExemplarSet]) -> ExemplarSet:
    if not sets:
        from iras.sensing.training import gripper_camera_height

        return ExemplarSet((), gripper_camera_height(), {})
    out = sets[0]
    keys = dict(out.meta.get("content_keys", {}))
    for s in sets[1:]:
        out = out.merged(s)
        keys.update(s.meta.get("content_keys", {}))
    meta = {k: v for k, v in out.meta.items() if k != "seconds_per_part"}
    meta["content_keys"] = keys
    return ExemplarSet(out.exemplars, out.camera_height, meta)


__all__ = [
    "SHIPPED_CALIBRATION",
    "SHIPPED_EXEMPLARS",
    "TRAINING",
    "TRAINING_VERSION",
    "VisionData",
    "calibration_key",
    "exemplar_key",
    "vision_for",
]
