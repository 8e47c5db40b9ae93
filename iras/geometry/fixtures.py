"""Fixture models: the pneumatic clamp as boxes, named faces and an opening.

A fixture file (``iras/data/fixtures/<name>.json``, format ``iras-fixture/1``, described in
``docs/geometry.md``) gives, in the fixture frame: axis-aligned boxes (base plate, fixed jaw,
moving jaw), the named contact faces on them (id, outward unit normal, a point), the clamping
axis, the maximum opening, the datum point on which a part is centred along the jaws, and the
approach point above the fixture. The moving jaw's box and face are given at opening 0 and
move by ``opening * clamping_axis``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from iras.datafolders import find_file, names, shipped_folder
from iras.geometry._io import Reader, read_json
from iras.geometry.errors import ModelFileError, UnknownFace, UnknownName
from iras.geometry.tolerances import MODEL_FACE_TOL
from iras.geometry.transforms import translation
from iras.types import Mat4, Vec3

#: Where the shipped fixture files live (user data folders come first: :mod:`iras.datafolders`).
FIXTURE_DIR = shipped_folder() / "fixtures"

FORMAT = "iras-fixture/1"


@dataclass(frozen=True)
class FixtureBox:
    """One box of a fixture, in the fixture frame (at opening 0 if it moves).

    Attributes:
        id: box name.
        size: edge lengths along fixture x, y, z (m).
        center: box centre (m).
        moves: True for the moving jaw.
    """

    id: str
    size: Vec3
    center: Vec3
    moves: bool


@dataclass(frozen=True)
class FixtureFace:
    """A named contact face of a fixture (fixture frame; at opening 0 if it moves).

    Attributes:
        id: face name, e.g. ``"base"``.
        normal: outward unit normal (pointing out of the fixture material).
        point: a point on the face (m).
        box: the box the face belongs to.
        moves: True when the face belongs to the moving jaw.
    """

    id: str
    normal: Vec3
    point: Vec3
    box: str
    moves: bool

    @functools.cached_property
    def normal_xyz(self) -> tuple[float, float, float]:
        """``normal`` as three floats (for the plain-float solvers)."""
        return tuple(self.normal.tolist())


@dataclass(frozen=True)
class FixtureModel:
    """A fixture: boxes and faces in the fixture frame (see the module docstring).

    Attributes:
        name: fixture model name, e.g. ``"clamp"``.
        path: the file it came from.
        clamping_axis: unit vector along which the moving jaw opens (fixture frame).
        max_opening: largest distance between the jaw faces (m).
        datum: point (fixture frame, m) on which a fixtured part's centroid is centred along
            the directions the contact faces leave free.
        approach_point: point above the fixture from which the gripper approaches (m).
        boxes: the boxes.
        faces: the named faces by id.
    """

    name: str
    path: Path
    clamping_axis: Vec3
    max_opening: float
    datum: Vec3
    approach_point: Vec3
    boxes: tuple[FixtureBox, ...]
    faces: dict[str, FixtureFace]

    def face(self, face_id: str) -> FixtureFace:
        """The face named ``face_id``; raises :class:`UnknownFace` otherwise."""
        try:
            return self.faces[face_id]
        except (KeyError, TypeError):
            raise UnknownFace(f"fixture {self.name}", face_id, list(self.faces)) from None

    @functools.cached_property
    def fixed_jaw(self) -> FixtureFace | None:
        """The fixed face whose normal is the clamping axis (the moving jaw pushes a part
        onto it), or None."""
        return next(
            (
                f
                for f in self.faces.values()
                if not f.moves and float(f.normal @ self.clamping_axis) > 1 - 1e-9
            ),
            None,
        )

    @functools.cached_property
    def datum_xyz(self) -> tuple[float, float, float]:
        """``datum`` as three floats."""
        return tuple(self.datum.tolist())

    @functools.cached_property
    def clamping_axis_xyz(self) -> tuple[float, float, float]:
        """``clamping_axis`` as three floats."""
        return tuple(self.clamping_axis.tolist())

    @functools.cached_property
    def offsets(self) -> dict[str, float]:
        """Plane offset ``d`` of ``normal · x = d`` of each face (m; at opening 0)."""
        return {f.id: float(f.normal @ f.point) for f in self.faces.values()}

    @functools.cached_property
    def _shrunk_bounds(self) -> dict[float, tuple[tuple[tuple[float, ...], ...], ...]]:
        return {}  # shrink -> per box (lower, upper, moves) at opening 0

    def box_bounds(
        self, opening: float, shrink: float = 0.0
    ) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
        """``(lower, upper)`` corners of each box (fixture frame, m, float triples; the boxes
        are axis-aligned) with the jaws at ``opening``, each shrunk by ``shrink`` on every
        side (to half an edge of at least 0.5 µm)."""
        static = self._shrunk_bounds.get(shrink)
        if static is None:
            static = self._shrunk_bounds[shrink] = tuple(
                (tuple((b.center - h).tolist()), tuple((b.center + h).tolist()), b.moves)
                for b in self.boxes
                for h in [np.maximum(b.size / 2.0 - shrink, 5e-7)]
            )
        dx, dy, dz = (opening * self.clamping_axis).tolist()
        return [
            ((lo[0] + dx, lo[1] + dy, lo[2] + dz), (hi[0] + dx, hi[1] + dy, hi[2] + dz))
            if moves
            else (lo, hi)
            for lo, hi, moves in static
        ]

    def boxes_at(self, opening: float) -> list[tuple[str, Vec3, Mat4]]:
        """The boxes as ``(id, size, T_fixture_box)`` with the jaws at ``opening`` (m)."""
        out = []
        for b in self.boxes:
            c = b.center + (opening * self.clamping_axis if b.moves else 0.0)
            out.append((b.id, b.size, translation(c)))
        return out


def fixture_path(name: str) -> Path:
    """Path of the fixture file for model ``name``: the first data folder holding
    ``fixtures/<name>.json`` (:mod:`iras.datafolders`), else where the shipped one would be."""
    found = find_file("fixtures", name)
    return found if found is not None else FIXTURE_DIR / f"{name}.json"


def known_fixture_models() -> list[str]:
    """Names of the fixture model files present in every data folder."""
    return names("fixtures")


def load_fixture(name_or_path: str | Path) -> FixtureModel:
    """Load a fixture model by name (``"clamp"``) or from a file path.

    Raises:
        UnknownName: no such fixture model file.
        ModelFileError: the file is malformed (missing key, NaN, duplicate id, a face that
            does not lie on the surface of its box, ...), naming the file and the problem.
    """
    path = Path(name_or_path)
    if path.suffix != ".json":
        path = fixture_path(str(name_or_path))
        if not path.is_file():
            raise UnknownName("fixture model", str(name_or_path), known_fixture_models())
    r = Reader(path, read_json(path))
    if r.str("format") != FORMAT:
        r.fail(f"format is {r.raw('format')!r}, expected {FORMAT!r}")
    boxes: list[FixtureBox] = []
    for br in r.items("boxes"):
        size = br.vector("size")
        if np.any(size <= 0):
            br.fail(f"{br.where}.size must be positive, got {size.tolist()}")
        boxes.append(
            FixtureBox(br.str("id"), size, br.vector("center"), bool(br.raw("moves", False)))
        )
    box_ids = [b.id for b in boxes]
    _no_duplicates(path, "box", box_ids)
    by_box = {b.id: b for b in boxes}
    faces: dict[str, FixtureFace] = {}
    for fr in r.items("faces"):
        fid = fr.str("id")
        if fid in faces:
            fr.fail(f"face {fid!r} is named twice")
        box_id = fr.str("box")
        if box_id not in by_box:
            fr.fail(f"{fr.where}.box {box_id!r} is not one of the boxes {box_ids}")
        box = by_box[box_id]
        normal = fr.vector("normal", unit=True)
        point = fr.vector("point")
        _check_face_on_box(path, fid, normal, point, box)
        faces[fid] = FixtureFace(fid, normal, point, box_id, box.moves)
    axis = r.vector("clamping_axis", unit=True)
    model = FixtureModel(
        name=r.str("name"),
        path=path,
        clamping_axis=axis,
        max_opening=r.number("max_opening", positive=True),
        datum=r.vector("datum"),
        approach_point=r.vector("approach_point"),
        boxes=tuple(boxes),
        faces=faces,
    )
    if not faces:
        r.fail("a fixture needs at least one face")
    return model


def _no_duplicates(path: Path, kind: str, ids: list[str]) -> None:
    seen: set[str] = set()
    for i in ids:
        if i in seen:
            raise ModelFileError(path, f"{kind} {i!r} is named twice")
        seen.add(i)


def _check_face_on_box(path: Path, fid: str, normal: Vec3, point: Vec3, box: FixtureBox) -> None:
    axis = int(np.argmax(np.abs(normal)))
    if abs(abs(normal[axis]) - 1.0) > 1e-9:
        raise ModelFileError(
            path,
            f"face {fid!r}: normal {normal.tolist()} is not along a box "
            "axis (fixture boxes are axis-aligned)",
        )
    plane = box.center[axis] + np.sign(normal[axis]) * box.size[axis] / 2.0
    inside = np.abs(point - box.center) <= box.size / 2.0 + MODEL_FACE_TOL
    inside[axis] = abs(point[axis] - plane) <= MODEL_FACE_TOL
    if not np.all(inside):
        raise ModelFileError(
            path,
            f"face {fid!r}: point {point.tolist()} does not lie on the "
            f"{'+-'[int(normal[axis] < 0)]}{'xyz'[axis]} face of box {box.id!r}",
        )
