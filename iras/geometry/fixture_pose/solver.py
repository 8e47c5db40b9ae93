"""The fixture pose solver's API (:mod:`iras.geometry.fixture_pose`):
:func:`solve_fixture_pose` gives the placement pose PTm, the fixtured pose FTm and the width
Wo of a part in a fixture for two contact face pairs, as a :class:`FixturePose`."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.cell import FixtureInstance
from iras.geometry.errors import FixturePoseError
from iras.geometry.fixture_pose.constants import _fixture_constants, _part_constants
from iras.geometry.fixture_pose.contact import check_contact_areas
from iras.geometry.fixture_pose.rotation import _check_pairs, _rotation
from iras.geometry.fixture_pose.rows import _mm, _mv, _rows, _unit
from iras.geometry.fixture_pose.translation import _placement
from iras.geometry.fixture_pose.trig import _root_finder
from iras.geometry.parts import PartModel
from iras.geometry.tolerances import FIXTURE_PLACEMENT_OFFSET
from iras.geometry.transforms import check_rotation
from iras.types import Mat3, Mat4


@dataclass(frozen=True)
class FixturePose:
    """The pose of a part in a fixture for given contact pairs.

    Attributes:
        part: part name.
        fixture: fixture name (in the cell).
        pairs: ``((part_face, fixture_face), ...)`` as solved.
        R: the rotation of Sec. V (fixture frame) for the given ``R_world_part0``.
        T_fixture_part: part pose in the fixture frame, jaws closed (fixtured).
        T_world_placed: PTm, the placement pose (jaws open, part clear of the fixed jaw).
        T_world_fixtured: FTm, the fixtured pose (jaws closed on the part).
        width: Wo, the part's extent between the jaws (m).
        open_opening: jaw opening when the part is set down (the fixture's maximum), m.
        contact_areas: per pair, the area (m²) over which the part face overlaps its fixture
            face at FTm, when the solve checked it (``check_contact``), else ``None``.
    """

    part: str
    fixture: str
    pairs: tuple[tuple[str, str], ...]
    R: Mat3 = field(repr=False)
    T_fixture_part: Mat4 = field(repr=False)
    T_world_placed: Mat4 = field(repr=False)
    T_world_fixtured: Mat4 = field(repr=False)
    width: float = 0.0
    open_opening: float = 0.0
    contact_areas: tuple[float, ...] | None = None


def solve_fixture_pose(
    part: PartModel,
    fixture: FixtureInstance,
    pairs: Sequence[tuple[str, str]],
    R_world_part0: Mat3 | None = None,
    method: str = "brent",
    check_contact: bool = False,
) -> FixturePose:
    """Placement and fixtured poses of ``part`` in ``fixture`` for two contact face pairs.

    Nothing is memoized: every call solves R of Sec. V, the translation and the checks
    (callers that ask again for the same pairs cache the result, e.g.
    :func:`iras.geometry.grasp_sets.fixture_pose_for`).

    Args:
        part: the part.
        fixture: the fixture in the cell (its model and ``T_world_fixture``).
        pairs: two ``(part_face_id, fixture_face_id)`` pairs.
        R_world_part0: the part's current orientation R_0 (world); identity if None. The
            resulting pose does not depend on it (two pairs fix the orientation), only ``R``.
        method: root finder for Sec. V's angles, ``"brent"`` or ``"closed"``.
        check_contact: also require each part face to overlap its fixture face by
            :data:`MIN_FIXTURE_CONTACT_AREA` at FTm (:func:`check_contact_areas`; the result's
            ``contact_areas``). Off by default: the bare solve (timed by
            ``benchmarks/bench_geometry.py``, used by the simulator to find where the jaws
            push a part) does not measure areas.

    Raises:
        InvalidValue: ``R_world_part0`` is not a rotation (NaN, wrong shape, not
            orthonormal); an unknown method.
        FixturePoseError: not two pairs; a pair on a moving face whose part face would not
            touch it; the part wider than the fixture opens; the part would penetrate the
            fixture or reach below the table. Subclasses :class:`CoplanarFacePairs` and
            :class:`ImpossibleFacePairs` for parallel or incompatible normals,
            :class:`InsufficientContact` (with ``check_contact``) for a pair whose faces
            overlap too little.
        UnknownFace: a face id the part or fixture does not have.
    """
    root = _root_finder(method)
    if not (
        type(pairs) is tuple
        and len(pairs) == 2
        and type(pairs[0]) is tuple
        and type(pairs[1]) is tuple
        and len(pairs[0]) == 2
        and len(pairs[1]) == 2
        and type(pairs[0][0]) is str
        and type(pairs[0][1]) is str
        and type(pairs[1][0]) is str
        and type(pairs[1][1]) is str
    ):
        pairs = tuple((str(a), str(b)) for a, b in pairs)
    if len(pairs) != 2:
        raise FixturePoseError(
            part.name,
            fixture.name,
            list(pairs),
            f"exactly two contact face pairs are needed, got {len(pairs)}",
        )
    (a1, b1), (a2, b2) = pairs
    pc = _part_constants(part)
    fc = _fixture_constants(fixture)
    faces, ffs = pc.faces, fc.faces
    p1 = faces[a1] if a1 in faces else part.face(a1)
    p2 = faces[a2] if a2 in faces else part.face(a2)
    f1 = ffs[b1] if b1 in ffs else fixture.model.face(b1)
    f2 = ffs[b2] if b2 in ffs else fixture.model.face(b2)
    for pf in (p1, p2):
        if pf.kind != "plane":
            raise FixturePoseError(
                part.name, fixture.name, list(pairs), f"part face {pf.id!r} is not planar"
            )
    R0 = _rotation_rows(R_world_part0, part, fixture)
    M = R0 if fc.upright_identity else _mm(fc.RwT, R0)  # R_fixture_part0
    x1, x2 = _unit(_mv(M, p1.normal_xyz)), _unit(_mv(M, p2.normal_xyz))
    units = fc.unit_normals
    e1 = units[b1] if b1 in units else _unit(f1.normal_xyz)
    e2 = units[b2] if b2 in units else _unit(f2.normal_xyz)
    _check_pairs(x1, x2, e1, e2, part.name, fixture.name, pairs)
    R = _rotation(x1, x2, e1, e2, root)
    R_fp = _mm(R, M)  # part orientation in the fixture frame, fixed by the pairs
    t, width = _placement(part, fixture, pc, fc, pairs, (p1, p2), (f1, f2), R_fp)
    # FTm and PTm in the world: T_world_fixture · (R_fp, t), PTm off the fixed jaw
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_fp
    t0, t1, t2 = t
    if fc.upright_identity:
        R_wp, (tw0, tw1, tw2) = R_fp, t
    else:
        R_wp = _mm(fc.Rw_rows, R_fp)
        tw0, tw1, tw2 = _mv(fc.Rw_rows, t)
    p0, p1_, p2_ = fc.tw
    tw0, tw1, tw2 = tw0 + p0, tw1 + p1_, tw2 + p2_
    o0, o1, o2 = fc.off
    (w00, w01, w02), (w10, w11, w12), (w20, w21, w22) = R_wp
    (q00, q01, q02), (q10, q11, q12), (q20, q21, q22) = R
    flat = np.array(
        (
            r00,
            r01,
            r02,
            t0,
            r10,
            r11,
            r12,
            t1,
            r20,
            r21,
            r22,
            t2,
            0.0,
            0.0,
            0.0,
            1.0,
            w00,
            w01,
            w02,
            tw0 + FIXTURE_PLACEMENT_OFFSET * o0,
            w10,
            w11,
            w12,
            tw1 + FIXTURE_PLACEMENT_OFFSET * o1,
            w20,
            w21,
            w22,
            tw2 + FIXTURE_PLACEMENT_OFFSET * o2,
            0.0,
            0.0,
            0.0,
            1.0,
            w00,
            w01,
            w02,
            tw0,
            w10,
            w11,
            w12,
            tw1,
            w20,
            w21,
            w22,
            tw2,
            0.0,
            0.0,
            0.0,
            1.0,
            q00,
            q01,
            q02,
            q10,
            q11,
            q12,
            q20,
            q21,
            q22,
        )
    )
    flat.setflags(write=False)  # and so its views
    Ts = flat[:48].reshape(3, 4, 4)
    pose = FixturePose(
        part=part.name,
        fixture=fixture.name,
        pairs=pairs,
        R=flat[48:].reshape(3, 3),
        T_fixture_part=Ts[0],
        T_world_placed=Ts[1],
        T_world_fixtured=Ts[2],
        width=width,
        open_opening=fc.max_opening,
    )
    if check_contact:
        areas = check_contact_areas(part, fixture, pose)
        pose = dataclasses.replace(pose, contact_areas=areas)
    return pose


def _rotation_rows(R: object, part: PartModel, fixture: FixtureInstance):
    """``R_world_part0`` as rows of floats (identity if None), checked as
    :func:`check_rotation` checks it (which names the problem when it fails)."""
    if R is None:
        return ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    if type(R) is np.ndarray and R.shape == (3, 3) and R.dtype == np.float64:
        rows = (a, b, c), (d, e, f), (g, h, i) = R.tolist()
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
        # NaN or infinity fails a comparison and goes to check_rotation, which raises
        if (
            abs(a * a + d * d + g * g - 1.0) <= _ROT_TOL
            and abs(b * b + e * e + h * h - 1.0) <= _ROT_TOL
            and abs(c * c + f * f + i * i - 1.0) <= _ROT_TOL
            and abs(a * b + d * e + g * h) <= _ROT_TOL
            and abs(a * c + d * f + g * i) <= _ROT_TOL
            and abs(b * c + e * f + h * i) <= _ROT_TOL
            and abs(det - 1.0) <= _ROT_TOL
        ):
            return rows
    return _rows(_orientation(R, part, fixture))


_ROT_TOL = 1e-6  # check_rotation's default tolerance


def _orientation(R: object, part: PartModel, fixture: FixtureInstance) -> Mat3:
    try:
        return check_rotation(R, "R_world_part0")
    except InvalidValue as exc:  # name its owner (the message is built only on failure)
        raise InvalidValue(
            f"R_world_part0 (orientation of {part.name} before {fixture.name})", exc.value, exc.why
        ) from None
