"""Scenarios: which parts are thrown, which goal is planned (with which rule files), how
noisy the truth sensor is.

A scenario file lives in ``iras/data/scenarios/<name>.json`` (or anywhere, given by path);
``docs/scenarios.md`` describes the format. Format ``iras-scenario/2``::

    {"format": "iras-scenario/2", "name": "...", "description": "...",
     "goal": "peg_in_block_clamp",            # a goal name, or goal term text (or a list of them)
     "parts": {"peg_a": "peg2", "block2": "block2"},   # instance -> model (or a list of names)
     "rules": ["my_rules.pl"],                # relative to the scenario file's folder
     "regrasp_area": "regrasp_area",
     "sensor_noise": {"xy_m": 0.0005, "theta_rad": 0.005},
     "noise": {"camera_xy_mm": 1, "clamp_xy_mm": 0.5}}   # the cell's declared accuracy

``noise`` holds the keys of :data:`iras.interfaces.noise.KEYS` in their units (``docs/noise.md``);
``iras run --noise SPEC`` overrides the keys it names.

Files of format ``iras-scenario/1`` (``parts`` a list, ``held`` and ``base`` naming the final
mate) still load; ``held`` and ``base`` are not needed any more: the goal says what must hold.

A part given by name alone (a list of names) stands for its model: the name itself when it
is a part model (``iras/data/parts/<name>.json``), else the instance's model in the cell
database (``instances`` of ``iras/data/cell.json``); any other name is an error.

The default scenario is the paper's: the peg into the block held in the clamp.
"""

from __future__ import annotations

import functools
import json
import math
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from iras.datafolders import find_file, names, origin, shipped_folder
from iras.errors import InvalidValue, RuleFileError
from iras.interfaces.noise import NoiseSpec, parse_noise

#: The shipped scenarios (user data folders come first: :mod:`iras.datafolders`).
SCENARIO_DIR = shipped_folder() / "scenarios"
FORMAT = "iras-scenario/2"
FORMAT_V1 = "iras-scenario/1"
FORMATS = (FORMAT, FORMAT_V1)
DEFAULT = "peg_in_block_clamp"

_KEYS_V2 = frozenset(
    {"format", "name", "description", "goal", "parts", "rules", "regrasp_area", "sensor_noise"}
    | {"noise"}
)
_KEYS_V1 = frozenset(
    {"format", "name", "description", "goal", "parts", "held", "base", "regrasp_area"}
    | {"sensor_noise"}
)
_NOISE_KEYS = ("xy_m", "theta_rad")
#: a part instance name: a plain Prolog atom
_ATOM = re.compile(r"[a-z][A-Za-z0-9_]*")


class PartMap(Mapping[str, str]):
    """An immutable, hashable, picklable mapping part instance -> model name, in the order of
    the scenario file. Iterating it gives the instance names."""

    __slots__ = ("_items",)

    def __init__(self, items: Mapping[str, str] | Sequence[tuple[str, str]] = ()):
        pairs = list(items.items()) if isinstance(items, Mapping) else list(items)
        out: dict[str, str] = {}
        for k, v in pairs:
            out[str(k)] = str(v)
        object.__setattr__(self, "_items", tuple(out.items()))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("PartMap is immutable")

    def __getstate__(self) -> tuple[tuple[str, str], ...]:
        return self._items

    def __setstate__(self, state: tuple[tuple[str, str], ...]) -> None:
        object.__setattr__(self, "_items", tuple(state))

    def __getitem__(self, key: str) -> str:
        for k, v in self._items:
            if k == key:
                return v
        raise KeyError(key)

    def __iter__(self) -> Iterator[str]:
        return (k for k, _ in self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __hash__(self) -> int:
        return hash(frozenset(self._items))

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Mapping):
            return dict(self._items) == dict(other.items())
        return NotImplemented

    def __repr__(self) -> str:
        return f"PartMap({dict(self._items)!r})"


@dataclass(frozen=True)
class Scenario:
    """One scenario (see the module docstring).

    Attributes:
        name: the scenario's name.
        goal: a goal name or goal term text, as :func:`iras.planning.plan_goal` accepts.
        parts: the thrown part instances -> model name (ordered as in the file).
        rules: absolute paths of the rule files the goal is planned with.
        regrasp_area: the cell area of the regrasp slots.
        noise_xy_m: standard deviation of the truth sensor's x and y (m, per axis).
        noise_theta_rad: standard deviation of its yaw (rad).
        noise: the cell's declared accuracy (:class:`~iras.interfaces.noise.NoiseSpec`, the
            file's ``noise`` object; the default when it has none).
        description: a sentence for people.
        path: the scenario file (absolute), or None for one made in code.
    """

    name: str
    goal: str
    parts: Mapping[str, str]
    rules: tuple[str, ...] = ()
    regrasp_area: str = "regrasp_area"
    noise_xy_m: float = 0.0
    noise_theta_rad: float = 0.0
    noise: NoiseSpec = field(default_factory=NoiseSpec)
    description: str = ""
    path: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.parts, PartMap):
            object.__setattr__(self, "parts", PartMap(self.parts))
        object.__setattr__(self, "rules", tuple(str(r) for r in self.rules))

    def with_overrides(self, goal: str | None = None, rules: Sequence[str] = ()) -> Scenario:
        """This scenario with ``goal`` in place of its own (the parts kept) and ``rules``
        (paths relative to the working directory) loaded after its own rule files.

        Raises:
            InvalidValue: ``goal`` is an empty text.
            RuleFileError: a rule file does not exist or is not a file.
        """
        new_goal = self.goal
        if goal is not None:
            if not isinstance(goal, str) or not goal.strip():
                raise InvalidValue(
                    "--goal", goal, "a goal is a goal name or the text of a goal term"
                )
            new_goal = goal.strip()
        extra = []
        for r in rules or ():
            p = Path(r).expanduser().resolve()
            _check_rule_file(p)
            extra.append(str(p))
        merged = tuple(dict.fromkeys((*self.rules, *extra)))
        if new_goal == self.goal and merged == self.rules:
            return self
        return replace(self, goal=new_goal, rules=merged)

    def to_json(self) -> dict[str, Any]:
        """The scenario as a JSON object (format ``iras-scenario/2``, rule paths absolute)."""
        d: dict[str, Any] = {
            "format": FORMAT,
            "name": self.name,
            "description": self.description,
            "goal": self.goal,
            "parts": dict(self.parts),
            "rules": list(self.rules),
            "regrasp_area": self.regrasp_area,
            "sensor_noise": {"xy_m": self.noise_xy_m, "theta_rad": self.noise_theta_rad},
        }
        if not self.noise.is_default:
            d["noise"] = self.noise.as_dict()
        return d


def scenario_names() -> list[str]:
    """The scenarios of every data folder (``scenarios/*.json``: the user's, then the shipped
    ones, :mod:`iras.datafolders`)."""
    return names("scenarios")


def list_scenarios() -> list[dict[str, Any]]:
    """``[{"name", "goal", "description", "parts", "origin"}]`` of the scenarios of every data
    folder (sorted by name; ``parts`` maps instance -> model; ``origin`` is ``"shipped"`` or
    ``"user"``).

    Raises:
        InvalidValue: a scenario file is not valid.
    """
    out = []
    for n in scenario_names():
        sc = load_scenario(n)
        out.append(
            {
                "name": sc.name,
                "goal": sc.goal,
                "description": sc.description,
                "parts": dict(sc.parts),
                "origin": origin(_scenario_path(n)),
            }
        )
    return out


def load_scenario(name_or_path: str = DEFAULT) -> Scenario:
    """The scenario ``name_or_path``: a scenario's name (looked up in the data folders), or
    the path of a scenario file.

    Raises:
        InvalidValue: no such scenario, or the file is not a valid scenario (naming the file
            and the key).
    """
    path = _scenario_path(name_or_path)
    return _load(path)


# -- the file ------------------------------------------------------------------------------


def _scenario_path(name: str) -> Path:
    if not isinstance(name, str) or not name.strip():
        raise InvalidValue("scenario", name, f"known scenarios: {', '.join(scenario_names())}")
    looks_like_path = "/" in name or "\\" in name or bool(Path(name).suffix)
    if not looks_like_path:
        found = find_file("scenarios", name)
        if found is None:
            raise InvalidValue(
                "scenario",
                name,
                f"no such scenario; known scenarios: {', '.join(scenario_names())}",
            )
        return found
    path = Path(name).expanduser()
    if path.is_dir():
        raise InvalidValue("scenario file", str(path), "is a directory, not a scenario file")
    if not path.is_file():
        raise InvalidValue(
            "scenario",
            name,
            f"no such scenario file; known scenarios: {', '.join(scenario_names())}",
        )
    return path.resolve()


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise _Duplicate(k)
        out[k] = v
    return out


class _Duplicate(ValueError):
    pass


def _load(path: Path) -> Scenario:
    where = f"scenario file {path}"
    from iras.jsonfile import JsonFileError, read_json_file

    try:
        d = read_json_file(path, dict, object_pairs_hook=_no_duplicates)
    except _Duplicate as e:
        raise InvalidValue(f"key {e.args[0]!r} in {where}", e.args[0], "given twice") from None
    except JsonFileError as e:
        raise InvalidValue("scenario file", str(path), e.why) from None

    def bad(key: str, value: Any, why: str) -> InvalidValue:
        return InvalidValue(f"{key} in {where}", value, why)

    fmt = d.get("format")
    if fmt not in FORMATS:
        raise bad("format", fmt, f"must be {FORMAT!r} (or the older {FORMAT_V1!r})")
    v1 = fmt == FORMAT_V1
    allowed = _KEYS_V1 if v1 else _KEYS_V2
    for k in d:
        if k not in allowed:
            hint = (
                "held and base are keys of iras-scenario/1; the goal says what must hold"
                if k in ("held", "base")
                else "rules needs format iras-scenario/2"
                if k == "rules"
                else f"known keys: {', '.join(sorted(allowed))}"
            )
            raise bad(k, d[k], f"not a key of {fmt} ({hint})")

    name = d.get("name", path.stem)
    if not isinstance(name, str) or not name.strip():
        raise bad("name", name, "must be a non-empty text")
    description = d.get("description", "")
    if not isinstance(description, str):
        raise bad("description", description, "must be a text")
    if "goal" not in d:
        raise bad("goal", None, "missing: a goal name or the text of a goal term")
    goal = _goal_text(d["goal"], bad)
    parts = _parts(d.get("parts"), bad)
    if v1:
        for k in ("held", "base"):
            if k in d and d[k] not in parts:
                raise bad(k, d[k], f"must be one of the thrown parts {list(parts)}")
    rules = _rules(d.get("rules", []), path.parent, bad)
    area = d.get("regrasp_area", "regrasp_area")
    if not isinstance(area, str) or not area:
        raise bad("regrasp_area", area, "must be the name of a cell area")
    _check_area(area, bad)
    noise = d.get("sensor_noise", {})
    if not isinstance(noise, dict):
        raise bad("sensor_noise", noise, 'must be an object {"xy_m": m, "theta_rad": rad}')
    for k in noise:
        if k not in _NOISE_KEYS:
            raise bad(f"sensor_noise.{k}", noise[k], f"not a key (known: {', '.join(_NOISE_KEYS)})")
    values = {}
    for k in _NOISE_KEYS:
        v = noise.get(k, 0.0)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise bad(f"sensor_noise.{k}", v, "must be a number")
        v = float(v)
        if not (math.isfinite(v) and v >= 0):
            raise bad(f"sensor_noise.{k}", v, "must be a finite number >= 0")
        values[k] = v
    cell_noise = parse_noise(d.get("noise"), where=f"noise in {where}")
    return Scenario(
        name=name.strip(),
        goal=goal,
        parts=parts,
        rules=rules,
        regrasp_area=area,
        noise_xy_m=values["xy_m"],
        noise_theta_rad=values["theta_rad"],
        noise=cell_noise,
        description=description,
        path=str(path),
    )


def _goal_text(goal: Any, bad) -> str:
    """A goal name or term text; a JSON list of term texts becomes the text of a list."""
    if isinstance(goal, str) and goal.strip():
        return goal.strip()
    if isinstance(goal, list) and goal and all(isinstance(g, str) and g.strip() for g in goal):
        return "[" + ", ".join(g.strip() for g in goal) + "]"
    raise bad("goal", goal, "must be a goal name, the text of a goal term, or a list of them")


def _parts(raw: Any, bad) -> PartMap:
    from iras.geometry.parts import known_parts

    if raw is None:
        raise bad("parts", None, "missing: the thrown parts")
    known = known_parts()
    pairs: list[tuple[str, str]] = []
    if isinstance(raw, list):
        for i, n in enumerate(raw):
            if not isinstance(n, str) or not _ATOM.fullmatch(n):
                raise bad(f"parts[{i}]", n, "a part name is a lower-case identifier")
            model = _model_of(n, known)
            if model is None:
                raise bad(
                    f"parts[{i}]",
                    n,
                    f"neither a part model (known: {', '.join(known)}) nor a part instance "
                    "of the cell database; write parts as an object instance -> model",
                )
            pairs.append((n, model))
    elif isinstance(raw, dict):
        for n, model in raw.items():
            if not _ATOM.fullmatch(n):
                raise bad(f"parts.{n}", n, "a part name is a lower-case identifier")
            if not isinstance(model, str) or model not in known:
                raise bad(f"parts.{n}", model, f"unknown part model (known: {', '.join(known)})")
            db = n if n in known else _cell_instances().get(n)
            if db is not None and db != model:
                raise bad(
                    f"parts.{n}",
                    model,
                    f"the cell database knows {n} as a {db}"
                    if n not in known
                    else f"{n} is the name of a part model; an instance of {model} needs "
                    "another name",
                )
            pairs.append((n, model))
    else:
        raise bad("parts", raw, "must be an object instance -> model or a list of part names")
    if not pairs:
        raise bad("parts", raw, "at least one part must be thrown")
    names = [n for n, _ in pairs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise bad("parts", raw, f"{', '.join(dup)} named twice")
    return PartMap(pairs)


def _model_of(name: str, known: Sequence[str]) -> str | None:
    """The model of the part named ``name`` (see the module docstring), or None."""
    if name in known:
        return name
    model = _cell_instances().get(name)
    if model is not None:
        return model if model in known else None
    return None


def _cell_instances() -> dict[str, str]:
    """Part instance -> model of the cell database (``instances`` of the cell file)."""
    from iras.geometry import load_cell

    cell = load_cell()
    inst = getattr(cell, "instances", None)
    if inst is None:  # a cell model without instances: read the file's own entry
        inst = _json_instances(str(cell.path), Path(cell.path).stat().st_mtime_ns)
    return _normalize_instances(inst)


@functools.lru_cache(maxsize=4)
def _json_instances(path: str, _mtime: int) -> Any:
    try:
        raw = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None  # load_cell() read it: it reports a broken file itself
    return raw.get("instances") if isinstance(raw, dict) else None


def _normalize_instances(inst: Any) -> dict[str, str]:
    """``{instance: model}`` from a mapping (its ``description`` left out), or from a list of
    ``{"name"|"instance", "model"}`` objects or ``[instance, model]`` pairs."""
    out: dict[str, str] = {}
    if isinstance(inst, Mapping):
        for k, v in inst.items():
            m = v.get("model") if isinstance(v, Mapping) else v
            if k != "description" and isinstance(m, str):
                out[str(k)] = m
        return out
    for e in inst or ():
        if isinstance(e, Mapping):
            n = e.get("name", e.get("instance"))
            if n is not None and isinstance(e.get("model"), str):
                out[str(n)] = e["model"]
        elif isinstance(e, (list, tuple)) and len(e) == 2:
            out[str(e[0])] = str(e[1])
    return out


def _rules(raw: Any, folder: Path, bad) -> tuple[str, ...]:
    if isinstance(raw, str):
        raw = [raw]
    if not isinstance(raw, list):
        raise bad("rules", raw, "must be a list of rule files (.pl)")
    out = []
    for i, r in enumerate(raw):
        if not isinstance(r, str) or not r.strip():
            raise bad(f"rules[{i}]", r, "must be the path of a rule file")
        p = (folder / Path(r).expanduser()).resolve()
        if p.is_dir():
            raise bad(f"rules[{i}]", r, f"{p} is a directory, not a rule file")
        if not p.is_file():
            raise bad(f"rules[{i}]", r, f"no such rule file: {p}")
        out.append(str(p))
    return tuple(dict.fromkeys(out))


def _check_area(area: str, bad) -> None:
    from iras.geometry import load_cell

    areas = load_cell().areas
    if area not in areas:
        raise bad("regrasp_area", area, f"not an area of the cell (areas: {', '.join(areas)})")


def _check_rule_file(path: Path) -> None:
    if path.is_dir():
        raise RuleFileError(path, None, "is a directory, not a rule file")
    if not path.is_file():
        raise RuleFileError(path, None, "no such rule file")
