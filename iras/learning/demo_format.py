"""The demonstration format ``iras-demo/1``: a data glove and a wrist tracker, time-stamped.

A demonstration is a JSON-lines file (UTF-8, one JSON object a line). The first line is the
**header**; every further line is one **sample**. Full description, with the conversion of a
real glove + tracker log, in ``docs/learning.md``.

Header::

    {"format": "iras-demo/1", "rate_hz": 120.0,
     "channels": ["thumb_mcp", "thumb_ip", "index_mcp", ...],
     "hand": {"side": "right", "pinch_point_wrist": [0.10, 0.0, -0.02]},
     "scene": {"parts": [{"instance": "block", "model": "block", "pose_class": "block_bottom",
                          "x": 0.71, "y": -0.12, "theta": 1.05}, ...],
               "fixtures": [{"name": "clamp", "opening": 0.08}]},
     "source": {...}}

Sample::

    {"t": 0.0083, "wrist": [x, y, z, qw, qx, qy, qz], "flex": [12.1, 8.0, ...]}

Units and frames: seconds; metres in the cell's world frame (origin on the table top, z up:
``iras/data/cell.json``); the wrist orientation a unit quaternion (w first) of the wrist frame
(origin at the centre of the wrist, x along the back of the hand towards the fingers, y towards
the thumb for a right hand, z = x × y out of the back of the hand); flexion in degrees (0 =
straight, positive = flexed), one value per channel. ``wrist`` may be ``null`` (the tracker lost
the sensor); a missing line is a dropped sample. ``t`` strictly increases.

:func:`validate` reads a file and returns a :class:`Demonstration`; any defect is a
:class:`DemoFormatError` naming the file, the line and the field.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from iras.errors import IrasError

FORMAT = "iras-demo/1"

#: The flexion channels the synthetic demonstrations write (MCP and PIP/IP of each finger).
DEFAULT_CHANNELS = (
    "thumb_mcp",
    "thumb_ip",
    "index_mcp",
    "index_pip",
    "middle_mcp",
    "middle_pip",
    "ring_mcp",
    "ring_pip",
    "little_mcp",
    "little_pip",
)

#: Where the thumb and index fingertips meet in a pinch, in the wrist frame (m): the nominal
#: hand of the synthetic demonstrations (a real hand's goes into the header).
DEFAULT_PINCH_POINT = (0.10, 0.0, -0.02)

_ATOM = re.compile(r"[a-z][a-z0-9_]*")
#: A quaternion whose norm is further than this from 1 is a defect (not renormalized).
QUATERNION_NORM_TOL = 1e-3


class DemoFormatError(IrasError):
    """A demonstration file that does not follow ``iras-demo/1``.

    Args:
        path: the file.
        line: the line (1 = the header), or None for the file as a whole.
        field: the field (``"scene.parts[1].pose_class"``, ``"wrist"``).
        problem: what is wrong.
    """

    def __init__(self, path: str | Path, line: int | None, field: str, problem: str):
        self.path, self.line, self.field, self.problem = str(path), line, field, problem
        where = f"{self.path}:{line}" if line else self.path
        super().__init__(f"demonstration {where}: field {field}: {problem}")


@dataclass(frozen=True)
class ScenePart:
    """A part as the cameras located it before the demonstration: instance, model, stable
    pose class, centre of mass above (x, y) m, yaw theta rad (``placement_transform``)."""

    instance: str
    model: str
    pose_class: str
    x: float
    y: float
    theta: float


@dataclass(frozen=True)
class SceneFixture:
    """A fixture of the cell and its jaw opening (m) during the demonstration."""

    name: str
    opening: float


@dataclass(frozen=True)
class Demonstration:
    """A validated demonstration.

    Attributes:
        path: the file (None when made in memory).
        rate_hz: the nominal sample rate (Hz).
        channels: the flexion channel names.
        pinch_point_wrist: where the fingertips meet, wrist frame (m).
        side: ``"right"`` or ``"left"``.
        parts, fixtures: the scene before the demonstration.
        t: (N,) s; wrist: (N, 7) ``x y z qw qx qy qz`` (NaN rows: tracker lost);
            flex: (N, C) degrees.
        source: the header's ``source`` object (provenance; never read by the learner).
    """

    path: str | None
    rate_hz: float
    channels: tuple[str, ...]
    pinch_point_wrist: tuple[float, float, float]
    side: str
    parts: tuple[ScenePart, ...]
    fixtures: tuple[SceneFixture, ...]
    t: np.ndarray = field(repr=False)
    wrist: np.ndarray = field(repr=False)
    flex: np.ndarray = field(repr=False)
    source: dict[str, Any] = field(default_factory=dict, repr=False)

    def header(self) -> dict[str, Any]:
        """The header line's object."""
        return {
            "format": FORMAT,
            "rate_hz": self.rate_hz,
            "channels": list(self.channels),
            "hand": {"side": self.side, "pinch_point_wrist": list(self.pinch_point_wrist)},
            "scene": {
                "parts": [
                    {
                        "instance": p.instance,
                        "model": p.model,
                        "pose_class": p.pose_class,
                        "x": p.x,
                        "y": p.y,
                        "theta": p.theta,
                    }
                    for p in self.parts
                ],
                "fixtures": [{"name": f.name, "opening": f.opening} for f in self.fixtures],
            },
            "source": dict(self.source),
        }


def write(demo: Demonstration, path: str | Path) -> None:
    """Write ``demo`` as an ``iras-demo/1`` file (samples rounded to 10 µm, 1e-6, 0.01°)."""
    lines = [json.dumps(demo.header())]
    for t, w, f in zip(demo.t, demo.wrist, demo.flex, strict=True):
        wrist = None if not np.all(np.isfinite(w)) else [round(float(v), 6) for v in w]
        lines.append(
            json.dumps(
                {
                    "t": round(float(t), 5),
                    "wrist": wrist,
                    "flex": [round(float(v), 2) for v in f],
                }
            )
        )
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _read_header(obj: Any, path: str, err) -> dict[str, Any]:
    from iras.geometry import load_cell, load_part
    from iras.geometry.stable_poses import stable_pose_classes

    if not isinstance(obj, dict):
        raise err(1, "(header)", "the first line must be a JSON object")
    if obj.get("format") != FORMAT:
        raise err(1, "format", f"{obj.get('format')!r} (expected {FORMAT!r})")
    known = {"format", "rate_hz", "channels", "hand", "scene", "source", "description"}
    extra = sorted(set(obj) - known)
    if extra:
        raise err(1, extra[0], f"unknown header key (known: {', '.join(sorted(known))})")
    rate: Any = obj.get("rate_hz")
    if not _finite(rate) or rate <= 0:
        raise err(1, "rate_hz", f"{rate!r} (must be a number > 0, Hz)")
    ch = obj.get("channels")
    if not isinstance(ch, list) or not ch or not all(isinstance(c, str) and c for c in ch):
        raise err(1, "channels", f"{ch!r} (must be a non-empty list of names)")
    if len(set(ch)) != len(ch):
        raise err(1, "channels", "a channel is named twice")
    hand = obj.get("hand", {})
    if not isinstance(hand, dict):
        raise err(1, "hand", "must be an object")
    side = hand.get("side", "right")
    if side not in ("right", "left"):
        raise err(1, "hand.side", f"{side!r} (right or left)")
    pp = hand.get("pinch_point_wrist", list(DEFAULT_PINCH_POINT))
    if not (isinstance(pp, list) and len(pp) == 3 and all(_finite(v) for v in pp)):
        raise err(1, "hand.pinch_point_wrist", f"{pp!r} (three numbers, m)")
    scene = obj.get("scene")
    if not isinstance(scene, dict):
        raise err(1, "scene", "missing (the parts as the cameras located them)")
    raw_parts = scene.get("parts")
    if not isinstance(raw_parts, list) or not raw_parts:
        raise err(1, "scene.parts", "must be a non-empty list")
    parts: list[ScenePart] = []
    seen: set[str] = set()
    for i, p in enumerate(raw_parts):
        f = f"scene.parts[{i}]"
        if not isinstance(p, dict):
            raise err(1, f, "must be an object")
        for key in ("instance", "model", "pose_class", "x", "y", "theta"):
            if key not in p:
                raise err(1, f"{f}.{key}", "missing")
        inst = p["instance"]
        if not isinstance(inst, str) or not _ATOM.fullmatch(inst):
            raise err(1, f"{f}.instance", f"{inst!r} (a lower-case identifier)")
        if inst in seen:
            raise err(1, f"{f}.instance", f"{inst!r} is named twice")
        seen.add(inst)
        try:
            model = load_part(str(p["model"]))
        except IrasError as exc:
            raise err(1, f"{f}.model", str(exc)) from None
        classes = [c.name for c in stable_pose_classes(model)]
        if p["pose_class"] not in classes:
            raise err(
                1, f"{f}.pose_class", f"{p['pose_class']!r} (classes of {model.name}: {classes})"
            )
        for key in ("x", "y", "theta"):
            if not _finite(p[key]):
                raise err(1, f"{f}.{key}", f"{p[key]!r} (must be a finite number)")
        parts.append(
            ScenePart(
                inst, model.name, p["pose_class"], float(p["x"]), float(p["y"]), float(p["theta"])
            )
        )
    cell = load_cell()
    fixtures: list[SceneFixture] = []
    for i, fx in enumerate(scene.get("fixtures", [])):
        f = f"scene.fixtures[{i}]"
        if not isinstance(fx, dict) or "name" not in fx:
            raise err(1, f, "must be an object with a name")
        if fx["name"] not in cell.fixtures:
            raise err(
                1, f"{f}.name", f"{fx['name']!r} (fixtures of the cell: {sorted(cell.fixtures)})"
            )
        inst = cell.fixture(fx["name"])
        op: Any = fx.get("opening", inst.model.max_opening)
        if not _finite(op) or not 0 <= op <= inst.model.max_opening + 1e-9:
            raise err(1, f"{f}.opening", f"{op!r} (0 .. {inst.model.max_opening} m)")
        fixtures.append(SceneFixture(fx["name"], float(op)))
    source = obj.get("source", {})
    if not isinstance(source, dict):
        raise err(1, "source", "must be an object")
    return {
        "rate_hz": float(rate),
        "channels": tuple(ch),
        "side": side,
        "pinch_point_wrist": tuple(float(v) for v in pp),
        "parts": tuple(parts),
        "fixtures": tuple(fixtures),
        "source": source,
    }


def _samples(lines: Iterable[tuple[int, str]], n_ch: int, err):
    ts: list[float] = []
    ws: list[list[float]] = []
    fs: list[list[float]] = []
    last_t: float = -math.inf
    nan7 = [math.nan] * 7
    for no, text in lines:
        if not text.strip():
            continue
        try:
            s = json.loads(text)
        except json.JSONDecodeError as exc:
            raise err(no, "(line)", f"not JSON ({exc.msg}, column {exc.colno})") from None
        if not isinstance(s, dict):
            raise err(no, "(line)", "a sample must be a JSON object")
        extra = sorted(set(s) - {"t", "wrist", "flex"})
        if extra:
            raise err(no, extra[0], "unknown sample key (t, wrist, flex)")
        t: Any = s.get("t")
        if not _finite(t):
            raise err(no, "t", f"{t!r} (a finite number, s)")
        if t <= last_t:
            raise err(no, "t", f"{t} does not follow {last_t} (t must strictly increase)")
        last_t = t
        w = s.get("wrist")
        if w is None:
            w = nan7
        else:
            if not (isinstance(w, list) and len(w) == 7 and all(_finite(v) for v in w)):
                raise err(no, "wrist", f"{w!r} (x, y, z m and qw, qx, qy, qz, or null)")
            qn = math.sqrt(sum(v * v for v in w[3:]))
            if abs(qn - 1.0) > QUATERNION_NORM_TOL:
                raise err(no, "wrist", f"quaternion norm {qn:.6f} (must be 1 within 1e-3)")
            w = [*w[:3], *(v / qn for v in w[3:])]
        f = s.get("flex")
        if f is None:
            f = [math.nan] * n_ch
        elif not (isinstance(f, list) and len(f) == n_ch and all(_finite(v) for v in f)):
            raise err(no, "flex", f"{str(f)[:60]} ({n_ch} numbers, degrees, or null)")
        ts.append(float(t))
        ws.append([float(v) for v in w])
        fs.append([float(v) for v in f])
    return ts, ws, fs


def validate(path: str | Path) -> Demonstration:
    """Read and check an ``iras-demo/1`` file.

    Raises:
        DemoFormatError: naming the line and the field of the first defect (an unreadable
            file, bad JSON, a missing or ill-typed field, an unknown part model or pose
            class, t not increasing, a quaternion that is not unit, too few samples).
    """
    p = Path(path)

    def err(line, fld, problem):
        return DemoFormatError(p, line, fld, problem)

    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise DemoFormatError(p, None, "(file)", f"cannot be read ({exc})") from None
    lines = text.splitlines()
    if not lines:
        raise err(None, "(file)", "is empty (no header line)")
    try:
        head = json.loads(lines[0])
    except json.JSONDecodeError as exc:
        raise err(1, "(header)", f"not JSON ({exc.msg}, column {exc.colno})") from None
    h = _read_header(head, str(p), err)
    ts, ws, fs = _samples(((i + 2, s) for i, s in enumerate(lines[1:])), len(h["channels"]), err)
    if len(ts) < 2:
        raise err(None, "(samples)", f"{len(ts)} samples (need at least 2)")
    return Demonstration(
        path=str(p),
        t=np.asarray(ts),
        wrist=np.asarray(ws).reshape(-1, 7),
        flex=np.asarray(fs).reshape(-1, len(h["channels"])),
        **h,
    )


__all__ = [
    "DEFAULT_CHANNELS",
    "DEFAULT_PINCH_POINT",
    "FORMAT",
    "DemoFormatError",
    "Demonstration",
    "SceneFixture",
    "ScenePart",
    "validate",
    "write",
]
