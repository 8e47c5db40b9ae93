"""Scenarios: which parts are thrown, which goal is planned, how noisy the truth sensor is.

A scenario file lives in ``iras/data/scenarios/<name>.json`` (format ``iras-scenario/1``):
``goal`` (a goal name of ``prolog/goals.pl``), ``parts`` (thrown), ``held`` and ``base`` (the
parts of the final mate the episode checks), ``regrasp_area`` and ``sensor_noise``
(``xy_m``: standard deviation per axis, m; ``theta_rad``). The default scenario is the
paper's: the peg into the block held in the clamp.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from iras.errors import InvalidValue

SCENARIO_DIR = Path(__file__).resolve().parents[1] / "data" / "scenarios"
FORMAT = "iras-scenario/1"
DEFAULT = "peg_in_block_clamp"


@dataclass(frozen=True)
class Scenario:
    """One scenario (see the module docstring)."""

    name: str
    goal: str
    parts: tuple[str, ...]
    held: str
    base: str
    regrasp_area: str = "regrasp_area"
    noise_xy_m: float = 0.0
    noise_theta_rad: float = 0.0
    description: str = ""


def scenario_names() -> list[str]:
    """The scenarios shipped in ``iras/data/scenarios``."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.json"))


def load_scenario(name: str = DEFAULT) -> Scenario:
    """The scenario ``name`` (a shipped name or a path to a scenario file).

    Raises:
        InvalidValue: no such scenario, or the file is not a valid scenario.
    """
    path = Path(name)
    if not path.suffix:
        path = SCENARIO_DIR / f"{name}.json"
    if not path.is_file():
        raise InvalidValue("scenario", name, f"known scenarios: {', '.join(scenario_names())}")
    try:
        d = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise InvalidValue("scenario file", str(path), f"not readable JSON: {e}") from None
    if d.get("format") != FORMAT:
        raise InvalidValue("scenario file", str(path), f"format must be {FORMAT!r}")
    try:
        noise = d.get("sensor_noise", {})
        sc = Scenario(
            name=str(d["name"]),
            goal=str(d["goal"]),
            parts=tuple(str(p) for p in d["parts"]),
            held=str(d["held"]),
            base=str(d["base"]),
            regrasp_area=str(d.get("regrasp_area", "regrasp_area")),
            noise_xy_m=float(noise.get("xy_m", 0.0)),
            noise_theta_rad=float(noise.get("theta_rad", 0.0)),
            description=str(d.get("description", "")),
        )
    except (KeyError, TypeError, ValueError) as e:
        raise InvalidValue("scenario file", str(path), f"missing or bad field: {e}") from None
    if sc.held not in sc.parts or sc.base not in sc.parts:
        raise InvalidValue("scenario file", str(path), "held and base must be thrown parts")
    for key, v in (("xy_m", sc.noise_xy_m), ("theta_rad", sc.noise_theta_rad)):
        if not (math.isfinite(v) and v >= 0):
            raise InvalidValue(
                f"sensor_noise.{key} in scenario file {path}", v, "must be a finite number >= 0"
            )
    return sc
