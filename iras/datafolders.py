"""Where iras finds its data: the user's data folders first, then the data shipped in the package.

A data folder holds any of ``parts/*.json``, ``fixtures/*.json``, ``scenarios/*.json`` (with
the files they name, such as mesh files) and an optional ``cell.json``. The folders come from
``--data DIR`` (every command, repeatable: :func:`set_data_folders`) or from ``IRAS_DATA``
(folders separated by ``os.pathsep``); the shipped folder (``iras/data`` inside the
installed package, found through :mod:`importlib.resources`) comes last. A name is looked up
in that order, so a user's ``parts/peg.json`` overrides the shipped peg and a user's
``parts/peg3.json`` is added to the shipped parts; a mate partner resolves across all
folders alike.

A user's ``cell.json`` is an overlay on the shipped cell file: its top-level keys replace the
shipped ones, except ``instances`` and ``areas`` (merged by name, the user's entries win)
and ``fixtures`` (merged by ``name``). So ``{"format": "iras-cell/1", "instances":
{"peg3_a": "peg3", "peg3_b": "peg3"}}`` adds two instances and keeps everything else.

Nothing here writes anything: generated data goes to the user cache (:mod:`iras.cache`).
"""

from __future__ import annotations

import contextlib
import copy
import functools
import os
from collections.abc import Iterator, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from iras.errors import InvalidValue, IrasError

#: The environment variable naming user data folders (``os.pathsep``-separated).
ENV = "IRAS_DATA"

#: The kinds of named files a data folder holds, each in the sub-folder of that name.
KINDS = ("parts", "fixtures", "scenarios")

#: Keys of cell.json whose entries a user overlay merges by name instead of replacing.
_MERGED_BY_KEY = ("instances", "areas")
_MERGED_BY_NAME = ("fixtures",)


class DataFolderError(IrasError):
    """A data folder named by ``--data`` or ``IRAS_DATA`` is missing or not a folder.

    Args:
        folder: the folder as given.
        source: ``"--data"`` or ``"IRAS_DATA"``.
        problem: what is wrong with it.
    """

    def __init__(self, folder: str, source: str, problem: str):
        self.folder, self.source, self.problem = folder, source, problem
        super().__init__(f"data folder {folder!r} (from {source}): {problem}")


@functools.cache
def shipped_folder() -> Path:
    """The data folder inside the installed package (``iras/data``; found once)."""
    return Path(str(resources.files("iras").joinpath("data")))


_override: tuple[Path, ...] | None = None


def set_data_folders(folders: Sequence[str | Path] | None) -> tuple[Path, ...]:
    """Use ``folders`` (in this order, before the shipped data) for the rest of the process.

    Also exported as ``IRAS_DATA``, so worker processes see the same folders. ``None`` or an
    empty list leaves ``IRAS_DATA`` (if set) in force.

    Raises:
        DataFolderError: a folder does not exist or is not a folder.
    """
    global _override
    if not folders:
        return data_folders()
    checked = tuple(_checked(str(f), "--data") for f in folders)
    _override = checked
    os.environ[ENV] = os.pathsep.join(str(p) for p in checked)
    _invalidate()
    return data_folders()


@contextlib.contextmanager
def using_data_folders(folders: Sequence[str | Path] | None) -> Iterator[tuple[Path, ...]]:
    """:func:`set_data_folders` for the ``with`` block, then the folders (and ``IRAS_DATA``)
    as they were: what the CLI does for one command (in-process callers stay unaffected)."""
    global _override
    saved, saved_env = _override, os.environ.get(ENV)
    try:
        yield set_data_folders(folders)
    finally:
        _override = saved
        if saved_env is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = saved_env
        _invalidate()


def user_folders() -> tuple[Path, ...]:
    """The user's data folders in lookup order (``--data``, else ``IRAS_DATA``)."""
    if _override is not None:
        return _override
    text = os.environ.get(ENV, "")
    return tuple(_checked(p, ENV) for p in text.split(os.pathsep) if p.strip())


def data_folders() -> tuple[Path, ...]:
    """Every data folder in lookup order: the user's, then the shipped one."""
    return (*user_folders(), shipped_folder())


def _checked(text: str, source: str) -> Path:
    p = Path(text).expanduser()
    if not p.exists():
        raise DataFolderError(text, source, "no such folder")
    if not p.is_dir():
        raise DataFolderError(text, source, "is a file, not a folder")
    return p.resolve()


def _kind(kind: str) -> str:
    if kind not in KINDS:
        raise InvalidValue("data kind", kind, f"one of {', '.join(KINDS)}")
    return kind


_beside: dict[str, tuple[Path, ...]] = {}


@contextlib.contextmanager
def looking_beside(kind: str, folder: str | Path) -> Iterator[None]:
    """Within the block, files of ``kind`` lying directly in ``folder`` (``folder/<name>.json``)
    come first: ``iras cell --check DIR/peg3.json`` finds the mate partner ``DIR/block3.json``
    beside it, wherever DIR is."""
    _kind(kind)
    saved = _beside.get(kind)
    _beside[kind] = (Path(folder).resolve(), *(saved or ()))
    try:
        yield
    finally:
        if saved is None:
            _beside.pop(kind, None)
        else:
            _beside[kind] = saved


def _search(kind: str) -> list[Path]:
    """The folders holding ``kind``'s files, in lookup order."""
    return [*_beside.get(kind, ()), *(f / kind for f in data_folders())]


def find_file(kind: str, name: str) -> Path | None:
    """The file of ``kind`` (``"parts"``, ``"fixtures"``, ``"scenarios"``) named ``name``
    (without ``.json``) in the first data folder that has it, else None."""
    _kind(kind)
    for d in _search(kind):
        p = d / f"{name}.json"
        if p.is_file():
            return p
    return None


def names(kind: str) -> list[str]:
    """Every name of ``kind`` over all data folders, sorted."""
    _kind(kind)
    out: set[str] = set()
    for d in _search(kind):
        if d.is_dir():
            out.update(p.stem for p in d.glob("*.json"))
    return sorted(out)


def files(kind: str) -> list[Path]:
    """The file each name of ``kind`` resolves to (user folders first), sorted by name."""
    return [p for p in (find_file(kind, n) for n in names(kind)) if p is not None]


def origin(path: str | Path) -> str:
    """``"shipped"`` when ``path`` lies in the package's data, else ``"user"``."""
    p = Path(path).resolve()
    return "shipped" if p.is_relative_to(shipped_folder().resolve()) else "user"


def cell_files() -> list[Path]:
    """The cell files in force: the shipped ``cell.json``, then each user overlay (the last
    listed wins; user folders are applied from the last to the first)."""
    out = [shipped_folder() / "cell.json"]
    out += [f / "cell.json" for f in reversed(user_folders()) if (f / "cell.json").is_file()]
    return out


_cell_cache: dict[tuple, tuple[dict[str, Any], Path]] = {}


def _invalidate() -> None:
    _cell_cache.clear()


def cell_stamp() -> tuple:
    """A cheap signature of the cell in force: each cell file (shipped, then overlays) with
    its modification time and size. Equal stamps: :func:`cell_data` gives the same."""
    return tuple((str(p), *_stamp(p)) for p in cell_files())


def cell_data() -> tuple[dict[str, Any], Path]:
    """The cell file's content with the user overlays applied, and the file to name in
    errors (the last overlay, or the shipped file).

    Raises:
        InvalidValue: a cell file that cannot be read or is not a JSON object, naming it
            (the geometry layer validates the content: :func:`iras.geometry.cell.load_cell`).
    """
    paths = cell_files()
    stamp = tuple((str(p), *_stamp(p)) for p in paths)
    hit = _cell_cache.get(stamp)
    if hit is not None:
        return copy.deepcopy(hit[0]), hit[1]
    data = _read_json(paths[0])
    for p in paths[1:]:
        data = merge_cell(data, _read_json(p))
    _cell_cache.clear()
    _cell_cache[stamp] = (data, paths[-1])
    return copy.deepcopy(data), paths[-1]


def merge_cell(base: dict[str, Any], overlay: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``overlay`` applied (see the module docstring); neither is changed."""
    out = copy.deepcopy(base)
    for key, value in overlay.items():
        if key in _MERGED_BY_KEY and isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = {**out[key], **copy.deepcopy(value)}
        elif key in _MERGED_BY_NAME and isinstance(value, list) and isinstance(out.get(key), list):
            named = {f.get("name"): f for f in out[key] if isinstance(f, dict)}
            for f in value:
                if isinstance(f, dict):
                    named[f.get("name")] = copy.deepcopy(f)
            out[key] = list(named.values())
        else:
            out[key] = copy.deepcopy(value)
    return out


def _stamp(p: Path) -> tuple[int, int]:
    try:
        st = p.stat()
    except OSError:
        return (0, -1)
    return (st.st_mtime_ns, st.st_size)


def _read_json(p: Path) -> dict[str, Any]:
    """A cell file of a data folder as a JSON object (:func:`iras.jsonfile.read_json_file`).

    Raises:
        JsonFileError: unreadable, not UTF-8, invalid, nested too deep, or not an object.
    """
    from iras.jsonfile import read_json_file

    return read_json_file(p, dict)


__all__ = [
    "ENV",
    "KINDS",
    "DataFolderError",
    "cell_data",
    "cell_files",
    "cell_stamp",
    "data_folders",
    "files",
    "find_file",
    "looking_beside",
    "merge_cell",
    "names",
    "origin",
    "set_data_folders",
    "shipped_folder",
    "user_folders",
    "using_data_folders",
]
