"""Checking a part file with its mates (:mod:`iras.geometry.parts`): beyond what
:func:`~iras.geometry.parts.loader.load_part` checks, each mate must name an existing part
and a hole feature of the peg's shape."""

from __future__ import annotations

from pathlib import Path

from iras.datafolders import looking_beside
from iras.errors import UnknownPart
from iras.geometry.errors import ModelFileError
from iras.geometry.parts.loader import load_part
from iras.geometry.parts.model import HOLE_KIND_OF_PEG, Mate, PartModel


def check_model(name_or_path: str | Path) -> None:
    """Load a part file and raise :class:`ModelFileError` if it or its mates are malformed.

    Checks, beyond :func:`load_part`, that each mate names an existing part (a part file
    beside this one, else one of the data folders') and a hole feature of the peg's shape
    (a ``round_peg`` into a ``round_hole``, a ``rect_peg`` into a ``rect_hole``).
    """
    part = load_part(name_or_path)
    # the partner: a file beside this one first (a part file checked from its own folder)
    with looking_beside("parts", Path(part.path).parent):
        for mate in part.mates.values():
            try:
                other = load_part(mate.other_part)
            except UnknownPart:
                raise ModelFileError(
                    part.path, f"mate {mate.id!r}: unknown other_part {mate.other_part!r}"
                ) from None
            check_mate_kinds(part, mate, other)


def check_mate_kinds(part: PartModel, mate: Mate, other: PartModel) -> None:
    """Raise :class:`ModelFileError` (naming ``part``'s file) unless ``other`` has the hole
    feature ``mate`` names, of the kind that mates with the peg's (round with round, rect
    with rect); a mismatch names both kinds."""
    peg = part.mate_features[mate.feature]
    want = HOLE_KIND_OF_PEG[peg.kind]
    f = other.mate_features.get(mate.other_feature)
    if f is None:
        raise ModelFileError(
            part.path,
            f"mate {mate.id!r}: {mate.other_part} has no {want} feature {mate.other_feature!r}",
        )
    if f.kind != want:
        raise ModelFileError(
            part.path,
            f"mate {mate.id!r}: the {peg.kind} feature {peg.id!r} of {part.name} cannot mate "
            f"with the {f.kind} feature {f.id!r} of {other.name} (a {peg.kind} mates with a "
            f"{want} only)",
        )
