"""The cell layout (``cell.json``) as arrays: table, robot base, gripper, fixtures, areas,
approach distances, part instances and cameras.

World frame: on the table top, z up. :func:`load_cell` reads and validates the cell in force
(the shipped file with the user data folders' overlays, :mod:`iras.datafolders`) once per
content; the kinematics, simulation and sensing layers read the layout only through it.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from iras.datafolders import cell_data, cell_stamp, shipped_folder
from iras.errors import InvalidValue
from iras.geometry._io import Reader, parse_json_text, read_json
from iras.geometry.errors import ModelFileError, UnknownName
from iras.geometry.fixtures import FixtureModel, load_fixture
from iras.geometry.gripper import GripperModel
from iras.geometry.transforms import (
    check_transform,
    invert,
    transform_points,
    xyz_rpy_to_transform,
)
from iras.types import Mat4, Vec3

#: The cell file shipped with iras (user data folders may overlay it: :mod:`iras.datafolders`).
CELL_PATH = shipped_folder() / "cell.json"

FORMAT = "iras-cell/1"


@dataclass(frozen=True)
class Area:
    """An axis-aligned rectangle of the table top (world frame, m)."""

    name: str
    x_min: float
    x_max: float
    y_min: float
    y_max: float
    purpose: str = "storage"
    capacity: int = 1

    @property
    def slot_names(self) -> tuple[str, ...]:
        """The slots of the area, one part each: ``<area>_s1`` ... ``<area>_s<capacity>``
        (the names the task planner's ``slot_free(Area, Slot)`` facts use)."""
        return tuple(f"{self.name}_s{k}" for k in range(1, self.capacity + 1))

    def slot_center(self, slot: str) -> Vec3:
        """Centre of ``slot`` on the table top (m): the area is cut into a grid of
        ``cols x rows`` equal cells, ``cols = ceil(sqrt(capacity))`` along its longer side,
        numbered row by row from the ``x_min, y_min`` corner."""
        try:
            k = self.slot_names.index(slot)
        except ValueError:
            raise UnknownName(f"slot of {self.name}", slot, list(self.slot_names)) from None
        sx, sy = self.size
        cols = math.ceil(math.sqrt(self.capacity))
        rows = math.ceil(self.capacity / cols)
        nx, ny = (cols, rows) if sx >= sy else (rows, cols)
        i, j = (k % nx, k // nx) if sx >= sy else (k // ny, k % ny)
        return np.array([self.x_min + (i + 0.5) * sx / nx, self.y_min + (j + 0.5) * sy / ny, 0.0])

    @property
    def center(self) -> Vec3:
        """Centre of the rectangle on the table top (z = 0), m."""
        return np.array([(self.x_min + self.x_max) / 2, (self.y_min + self.y_max) / 2, 0.0])

    @property
    def size(self) -> tuple[float, float]:
        """Extent along world x and y (m)."""
        return (self.x_max - self.x_min, self.y_max - self.y_min)

    def contains(self, xy: Any) -> bool:
        """True when the point ``(x, y[, z])`` lies inside the rectangle (edges included)."""
        x, y = float(xy[0]), float(xy[1])
        return self.x_min <= x <= self.x_max and self.y_min <= y <= self.y_max


@dataclass(frozen=True)
class Table:
    """The table: its top is the world plane z = 0 over the rectangle; thickness below (m)."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    thickness: float

    @property
    def box(self) -> tuple[Vec3, Mat4]:
        """The table as a box ``(size, T_world_box)``."""
        size = np.array([self.x_max - self.x_min, self.y_max - self.y_min, self.thickness])
        T = np.eye(4)
        T[:3, 3] = [
            (self.x_min + self.x_max) / 2,
            (self.y_min + self.y_max) / 2,
            -self.thickness / 2,
        ]
        return size, T


@dataclass(frozen=True)
class FixtureInstance:
    """A fixture placed in the cell.

    Attributes:
        name: the fixture's name in the cell (``"clamp"``).
        model: its model (boxes and faces in the fixture frame).
        T_world_fixture: its pose in the world frame.
    """

    name: str
    model: FixtureModel
    T_world_fixture: Mat4

    def __post_init__(self) -> None:
        T = check_transform(self.T_world_fixture, f"T_world_fixture of fixture {self.name!r}")
        if T is not self.T_world_fixture:
            object.__setattr__(self, "T_world_fixture", T)

    @property
    def approach_point_world(self) -> Vec3:
        """The approach point in the world frame (m)."""
        return transform_points(self.T_world_fixture, self.model.approach_point)

    @functools.cached_property
    def rows_world_fixture(self) -> tuple[tuple[float, ...], ...]:
        """``T_world_fixture`` as four rows of floats (for the plain-float solvers)."""
        return tuple(map(tuple, self.T_world_fixture.tolist()))

    @property
    def T_fixture_world(self) -> Mat4:
        return invert(self.T_world_fixture)


@dataclass(frozen=True)
class CellModel:
    """The work cell (world frame on the table top, z up; metres, radians).

    Attributes:
        path: the cell file.
        table: the table.
        robot_name: robot model name (``"puma762"``).
        T_world_base: robot base frame in the world.
        pedestal_radius, pedestal_bottom_z: the robot pedestal cylinder (m; bottom_z is a world-frame z, the floor under the table).
        gripper: the parallel-jaw gripper.
        fixtures: fixtures by name.
        areas: named table areas (``throw_region``, ``regrasp_area``).
        cameras: the raw camera entries of the file (used by the sensing layer).
        approach_distances: ``table`` and ``mate`` approach distances (m), the one source of
            the numbers the task planner posts in ``reachable`` / ``mate_reachable``.
        instances: part instance name -> model name (a model is also an instance of itself).
    """

    path: Path
    table: Table
    robot_name: str
    T_world_base: Mat4
    pedestal_radius: float
    pedestal_bottom_z: float
    gripper: GripperModel
    fixtures: dict[str, FixtureInstance]
    areas: dict[str, Area]
    cameras: dict[str, Any] = field(default_factory=dict)
    approach_distances: dict[str, float] = field(default_factory=dict)
    instances: dict[str, str] = field(default_factory=dict)

    def model_of(self, part: str) -> str:
        """The model of part instance ``part`` (the instances of the cell database; else the
        name itself, a model name)."""
        return self.instances.get(part, part)

    def fixture(self, name: str) -> FixtureInstance:
        """The fixture named ``name``; raises :class:`UnknownName` otherwise."""
        try:
            return self.fixtures[name]
        except (KeyError, TypeError):
            raise UnknownName("fixture", name, list(self.fixtures)) from None

    def area(self, name: str) -> Area:
        """The area named ``name``; raises :class:`UnknownName` otherwise."""
        try:
            return self.areas[name]
        except (KeyError, TypeError):
            raise UnknownName("area", name, list(self.areas)) from None


def _pose(r: Reader, key: str) -> Mat4:
    p = r.sub(key)
    return xyz_rpy_to_transform(p.vector("xyz"), p.vector("rpy"))


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def load_cell(path: str | Path | None = None) -> CellModel:
    """Load and validate a cell file; cached per file and content.

    ``path`` None is the cell in force: the shipped ``cell.json`` with the overlays of the
    user's data folders applied (:func:`iras.datafolders.cell_data`); errors then name the
    last overlay (or the shipped file). A path is read as a whole cell file.

    Raises:
        ModelFileError: missing key, wrong type, NaN, or a malformed fixture model, naming
            the file and the key.
    """
    if path is not None:
        p = Path(path).resolve()
        return _load_cell(p, _file_stamp(p), None)
    stamp = cell_stamp()
    hit = _in_force.get(stamp)
    if hit is not None:
        return hit
    try:
        data, where = cell_data()
    except InvalidValue as exc:
        raise ModelFileError(Path(str(exc.value)), str(exc.why)) from None
    text = json.dumps(data, sort_keys=True)
    cell = _load_cell(where, (), text)
    _in_force.clear()
    _in_force[stamp] = cell
    return cell


#: The cell in force, by :func:`~iras.datafolders.cell_stamp` (a lookup costs a stat per file).
_in_force: dict[tuple, CellModel] = {}


def _file_stamp(p: Path) -> tuple[int, int]:
    try:
        st = p.stat()
    except OSError:
        return (0, -1)
    return (st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=8)
def _load_cell(path: Path, _stamp: tuple, text: str | None) -> CellModel:
    """The cell of file ``path`` (``text`` None) or of the JSON ``text`` (errors name
    ``path``); ``_stamp`` keys the cache to the file's version."""
    r = Reader(path, read_json(path) if text is None else parse_json_text(path, text))
    if r.str("format") != FORMAT:
        r.fail(f"format is {r.raw('format')!r}, expected {FORMAT!r}")
    t = r.sub("table")
    table = Table(
        t.number("x_min"),
        t.number("x_max"),
        t.number("y_min"),
        t.number("y_max"),
        t.number("thickness", positive=True),
    )
    if table.x_min >= table.x_max or table.y_min >= table.y_max:
        t.fail("table: x_min < x_max and y_min < y_max are required")
    rob = r.sub("robot")
    ped = rob.sub("pedestal")
    g = r.sub("gripper")
    ft, palm, finger = g.sub("ft_sensor"), g.sub("palm"), g.sub("finger")
    gripper = GripperModel(
        name=g.str("name"),
        max_opening=g.number("max_opening", positive=True),
        T_flange_tcp=_readonly(_pose(g, "T_flange_tcp")),
        ft_radius=ft.number("radius", positive=True),
        ft_z=(ft.number("z_min"), ft.number("z_max")),
        palm_size=_readonly(palm.vector("size")),
        palm_z_min=palm.number("z_min"),
        finger_size=_readonly(finger.vector("size")),
        finger_z_min=finger.number("z_min"),
    )
    for name, v in (("palm", gripper.palm_size), ("finger", gripper.finger_size)):
        if np.any(v <= 0):
            g.fail(f"gripper.{name}.size must be positive, got {v.tolist()}")
    fixtures: dict[str, FixtureInstance] = {}
    for fr in r.items("fixtures"):
        name = fr.str("name")
        if name in fixtures:
            fr.fail(f"fixture {name!r} is named twice")
        try:
            model = load_fixture(fr.str("model"))
        except UnknownName as exc:
            fr.fail(f"{fr.where}.model: {exc}")
        fixtures[name] = FixtureInstance(name, model, _readonly(_pose(fr, "T_world_fixture")))
    areas: dict[str, Area] = {}
    ar = r.sub("areas")
    for name in ar.data:
        a = ar.sub(name)
        capacity = a.raw("capacity", 1)
        if isinstance(capacity, bool) or not isinstance(capacity, int) or capacity < 0:
            a.fail(f"areas.{name}.capacity must be an integer >= 0, got {capacity!r}")
        area = Area(
            name,
            a.number("x_min"),
            a.number("x_max"),
            a.number("y_min"),
            a.number("y_max"),
            purpose=str(a.raw("purpose", "storage")),
            capacity=capacity,
        )
        if area.x_min >= area.x_max or area.y_min >= area.y_max:
            a.fail(f"areas.{name}: x_min < x_max and y_min < y_max are required")
        areas[name] = area
    return CellModel(
        path=path,
        table=table,
        robot_name=rob.str("name"),
        T_world_base=_readonly(_pose(rob, "T_world_base")),
        pedestal_radius=ped.number("radius", positive=True),
        pedestal_bottom_z=ped.number("bottom_z"),
        gripper=gripper,
        fixtures=fixtures,
        areas=areas,
        cameras=dict(r.raw("cameras", {})),
        approach_distances=_approach_distances(r),
        instances=_instances(r),
    )


def _approach_distances(r: Reader) -> dict[str, float]:
    out = {"table": 0.10, "mate": 0.05}
    if "approach_distances" in r.data:
        a = r.sub("approach_distances")
        for k in a.data:
            if k != "description":
                out[k] = a.number(k, positive=True)
    return out


def _instances(r: Reader) -> dict[str, str]:
    raw = r.raw("instances", {})
    if not isinstance(raw, dict):
        r.fail("instances must be an object: instance name -> model name")
    out = {}
    for k, v in raw.items():
        if k == "description":
            continue
        if not isinstance(v, str) or not v:
            r.fail(f"instances.{k} must be a model name, got {v!r}")
        out[str(k)] = v
    return out
