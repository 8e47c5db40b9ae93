"""Errors raised by the geometry layer, each a subclass of :class:`iras.errors.IrasError`
carrying the values that explain it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from iras.errors import IrasError


class ModelFileError(IrasError):
    """A part, fixture or cell file is malformed.

    Args:
        path: the file.
        problem: what is wrong, e.g. ``"face 'top' is named twice"``.
    """

    def __init__(self, path: str | Path, problem: str):
        self.path, self.problem = str(path), problem
        super().__init__(f"{self.path}: {problem}")


class UnknownFace(IrasError):
    """A face id that the part or fixture does not have."""

    def __init__(self, owner: str, face: Any, known: list[str]):
        self.owner, self.face, self.known = owner, face, sorted(known)
        super().__init__(f"{owner} has no face {face!r}; its faces: {', '.join(self.known)}")


class UnknownName(IrasError):
    """A symbolic id (fixture, pose class, grasp, pose, mate) that is not known.

    Args:
        kind: what kind of id, e.g. ``"pose class"``.
        name: the id asked for.
        known: the ids that exist (may be abbreviated by the caller).
    """

    def __init__(self, kind: str, name: Any, known: list[str]):
        self.kind, self.name, self.known = kind, name, sorted(known)
        shown = ", ".join(self.known[:20]) + (" ..." if len(self.known) > 20 else "")
        super().__init__(f"unknown {kind} {name!r}; known: {shown}")


class FixturePoseError(IrasError):
    """The contact face pairs do not determine a pose of the part in the fixture.

    Args:
        part: the part.
        fixture: the fixture.
        pairs: the ``(part_face, fixture_face)`` pairs asked for.
        reason: why no pose exists (parallel normals, angle mismatch, too wide, ...).
    """

    def __init__(self, part: str, fixture: str, pairs: Any, reason: str):
        self.part, self.fixture, self.pairs, self.reason = part, fixture, pairs, reason
        super().__init__(f"no pose of {part} in {fixture} for contact pairs {pairs}: {reason}")


class CoplanarFacePairs(FixturePoseError):
    """The two contact pairs have parallel normals, so the rotation about them is free."""


class ImpossibleFacePairs(FixturePoseError):
    """The object faces cannot touch the fixture faces at once (angle mismatch, no root)."""


class NoRegraspPath(IrasError):
    """No chain of grasps and placements connects the initial to the final placement.

    Args:
        part: the part.
        reason: what was missing (no pickup grasp, no common grasp, ...).
    """

    def __init__(self, part: str, reason: str):
        self.part, self.reason = part, reason
        super().__init__(f"no regrasp sequence for {part}: {reason}")
