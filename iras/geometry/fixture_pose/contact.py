"""The contact area of each contact pair at the fixtured pose
(:mod:`iras.geometry.fixture_pose`): with ``check_contact`` each part face must overlap its
fixture face by :data:`MIN_FIXTURE_CONTACT_AREA`; faces that meet only along an edge cannot
hold the part."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from iras.geometry.cell import FixtureInstance
from iras.geometry.errors import FixturePoseError
from iras.geometry.parts import PartModel
from iras.geometry.tolerances import CONTACT_SHRINK, MIN_FIXTURE_CONTACT_AREA

if TYPE_CHECKING:
    from iras.geometry.fixture_pose.solver import FixturePose


class InsufficientContact(FixturePoseError):
    """A contact pair's part face overlaps its fixture face by less than
    :data:`MIN_FIXTURE_CONTACT_AREA` at the solved pose (e.g. they meet only along an edge).

    Attributes:
        areas: ``{(part_face, fixture_face): area in m²}`` of the pairs refused.
        minimum: the area a pair needs (m²).
    """

    def __init__(self, part: str, fixture: str, pairs, areas: dict, minimum: float):
        self.areas, self.minimum = dict(areas), float(minimum)
        reason = "; ".join(
            f"contact pair {pf}-{ff}: the part face overlaps the fixture face by "
            f"{a * 1e6:.1f} mm^2, less than the {minimum * 1e6:.1f} mm^2 a contact needs"
            for (pf, ff), a in self.areas.items()
        )
        super().__init__(part, fixture, pairs, reason + " (MIN_FIXTURE_CONTACT_AREA)")


def fixture_face_rectangle(
    fixture: FixtureInstance, face_id: str, opening: float
) -> tuple[int, tuple[int, int], float, np.ndarray, np.ndarray]:
    """The rectangle of fixture face ``face_id`` (fixture frame, jaws at ``opening``): the
    axis ``k`` its normal runs along, the two other axes ``(i, j)``, the plane's coordinate
    along ``k`` and the rectangle's lower and upper corners on ``(i, j)`` (m). Fixture boxes
    are axis-aligned, so each face is the whole side of its box."""
    model = fixture.model
    f = model.face(face_id)
    box = next(b for b in model.boxes if b.id == f.box)
    k = int(np.argmax(np.abs(f.normal)))
    ij = tuple(a for a in range(3) if a != k)
    center = box.center + (opening * model.clamping_axis if box.moves else 0.0)
    half = box.size / 2.0
    plane = float(center[k] + np.sign(f.normal[k]) * half[k])
    idx = list(ij)
    return k, ij, plane, center[idx] - half[idx], center[idx] + half[idx]


def contact_areas(
    part: PartModel, fixture: FixtureInstance, pose: FixturePose
) -> tuple[float, ...]:
    """For each contact pair of ``pose``, the area (m²) over which the part face, at the
    fixtured pose (FTm, jaws closed at ``pose.width``), overlaps its fixture face.

    The part face's mesh triangles are carried into the fixture frame; those lying in the
    fixture face's plane (to :data:`CONTACT_SHRINK`) are clipped against the face's rectangle
    (:func:`clipped_triangle_areas`) and the clipped areas summed.
    """
    T = pose.T_fixture_part
    out = []
    for pf_id, ff_id in pose.pairs:
        pf = part.face(pf_id)
        k, ij, plane, lo, hi = fixture_face_rectangle(fixture, ff_id, pose.width)
        tris = part.mesh.triangles[pf.triangles] @ T[:3, :3].T + T[:3, 3]  # (K, 3, 3)
        on_plane = np.all(np.abs(tris[:, :, k] - plane) <= CONTACT_SHRINK, axis=1)
        flat = tris[on_plane][:, :, list(ij)]
        out.append(float(clipped_triangle_areas(flat, lo, hi).sum()))
    return tuple(out)


def check_contact_areas(
    part: PartModel,
    fixture: FixtureInstance,
    pose: FixturePose,
    minimum: float = MIN_FIXTURE_CONTACT_AREA,
) -> tuple[float, ...]:
    """:func:`contact_areas` of ``pose``, each at least ``minimum`` (m²).

    Raises:
        InsufficientContact: a pair overlaps less, naming each such pair and its area.
    """
    areas = contact_areas(part, fixture, pose)
    small = {p: a for p, a in zip(pose.pairs, areas, strict=True) if a < minimum}
    if small:
        raise InsufficientContact(part.name, fixture.name, list(pose.pairs), small, minimum)
    return areas


def clipped_triangle_areas(tris: np.ndarray, lo, hi) -> np.ndarray:
    """Area of each 2-D triangle ``(K, 3, 2)`` inside the axis-aligned rectangle
    [lo, hi] (Sutherland–Hodgman clipping against the rectangle's four sides, vectorized).

    Each side's clip keeps a vertex inside and the crossing point of every edge that crosses
    the side, as Sutherland–Hodgman does, but moves a vertex outside onto the side instead of
    dropping it: the polygon's stretches outside are then replaced by stretches along the side
    line, which enclose no area, so every polygon keeps a fixed vertex count (doubling per
    side) and the shoelace formula gives the clipped area."""
    P = np.asarray(tris, dtype=float).reshape(-1, 3, 2)
    if len(P) == 0:
        return np.zeros(0)
    for axis, bound, sign in ((0, lo[0], 1.0), (0, hi[0], -1.0), (1, lo[1], 1.0), (1, hi[1], -1.0)):
        Q = np.roll(P, -1, axis=1)  # each vertex's successor
        dp, dq = sign * (P[..., axis] - bound), sign * (Q[..., axis] - bound)
        kept = P.copy()
        kept[..., axis] = np.where(dp >= 0.0, P[..., axis], bound)
        crosses = (dp >= 0.0) != (dq >= 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(crosses, dp / (dp - dq), 0.0)
        cut = P + s[..., None] * (Q - P)
        cut[..., axis] = np.where(crosses, bound, kept[..., axis])
        cut = np.where(crosses[..., None], cut, kept)
        P = np.stack((kept, cut), axis=2).reshape(len(P), -1, 2)
    x, y = P[..., 0], P[..., 1]
    return 0.5 * np.abs((x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1))
