"""Where the part sits in the fixture once its orientation is fixed
(:mod:`iras.geometry.fixture_pose`): each object face in the plane of its fixture face (a pair
on the moving jaw replaced by the fixed jaw, onto which the jaw pushes the part), the centre
of mass on the fixture datum along the direction left free, the width Wo between the jaws;
then the checks against the opening, the fixture boxes and the table."""

from __future__ import annotations

import numpy as np

from iras.geometry.cell import FixtureInstance
from iras.geometry.collision import part_collider
from iras.geometry.errors import FixturePoseError
from iras.geometry.fixture_pose.constants import _FixtureConstants, _part_constants, _PartConstants
from iras.geometry.fixture_pose.rows import _cross, _dot, _mv, _solve3, _tr, _transform, _unit
from iras.geometry.fixtures import FixtureFace
from iras.geometry.parts import Face, PartModel
from iras.geometry.tolerances import CONTACT_SHRINK, FIXTURE_PLACEMENT_OFFSET
from iras.geometry.transforms import translation


def _placement(
    part: PartModel,
    fixture: FixtureInstance,
    pc: _PartConstants,
    fc: _FixtureConstants,
    pairs: tuple[tuple[str, str], ...],
    pfaces: tuple[Face, Face],
    ffaces: tuple[FixtureFace, FixtureFace],
    R_fp,
) -> tuple[tuple, float]:
    """The translation t (fixture frame, m) of the fixtured pose with orientation ``R_fp``
    (rows of floats) and the width Wo: each part face in its fixture face's plane, centred
    on the datum along the free direction; checked against the opening, the fixture boxes
    and the table."""
    model = fixture.model
    # the part's (hull) vertices turned into the fixture axes (t = 0), projected on x, y, z
    # and the clamping axis and on minus those, in one product (row d of R_fp projects on
    # the fixture's axis d, and aᵀ·R_fp on a): the maxima give the bounding box and Wo
    a0, a1, a2 = fc.axis
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_fp
    l0, l1, l2 = (
        a0 * r00 + a1 * r10 + a2 * r20,
        a0 * r01 + a1 * r11 + a2 * r21,
        a0 * r02 + a1 * r12 + a2 * r22,
    )
    ext = (
        (
            np.array(
                (
                    (r00, r01, r02),
                    (r10, r11, r12),
                    (r20, r21, r22),
                    (l0, l1, l2),
                    (-r00, -r01, -r02),
                    (-r10, -r11, -r12),
                    (-r20, -r21, -r22),
                    (-l0, -l1, -l2),
                )
            )
            @ pc.hull_cols
        )
        .max(axis=1)
        .tolist()
    )
    hx, hy, hz, ha = ext[0], ext[1], ext[2], ext[3]
    lx, ly, lz, la = -ext[4], -ext[5], -ext[6], -ext[7]
    width = ha - la
    if width > fc.max_opening - FIXTURE_PLACEMENT_OFFSET + 1e-12:
        raise FixturePoseError(
            part.name,
            fixture.name,
            list(pairs),
            f"the part is {width * 1000:.1f} mm wide between the jaws; the "
            f"{fixture.name} opens to {model.max_opening * 1000:.1f} mm, "
            f"less the {FIXTURE_PLACEMENT_OFFSET * 1000:.1f} mm set-down gap",
        )
    # planes the part must lie in: a pair on the moving jaw is replaced by the fixed jaw,
    # onto which the moving jaw pushes the part
    rows, rhs = [], []
    offsets = model.offsets
    for pf, ff in zip(pfaces, ffaces, strict=True):
        if ff.moves:
            jaw = model.fixed_jaw
            if jaw is None:
                raise FixturePoseError(
                    part.name,
                    fixture.name,
                    list(pairs),
                    "the fixture has no fixed jaw opposite its moving jaw",
                )
            far = float(_project(R_fp, tuple(-v for v in ff.normal_xyz), pc).max())
            face_level = -_dot(ff.normal_xyz, _mv(R_fp, pf.point.tolist()))
            if abs(face_level - far) > 1e-6:  # the part's face towards the jaw is not pf
                raise FixturePoseError(
                    part.name,
                    fixture.name,
                    list(pairs),
                    f"part face {pf.id!r} is not the part's outermost face "
                    "towards the moving jaw, so the jaw cannot touch it",
                )
            rows.append(jaw.normal_xyz)
            rhs.append(offsets[jaw.id] - float(_project(R_fp, jaw.normal_xyz, pc).min()))
        else:
            rows.append(ff.normal_xyz)
            rhs.append(offsets[ff.id] + pf.offset)
    free = _unit(_cross(rows[0], rows[1]))
    c0, c1, c2 = part.center_mass_xyz
    d0, d1, d2 = model.datum_xyz
    rows.append(free)
    rhs.append(
        free[0] * (d0 - (r00 * c0 + r01 * c1 + r02 * c2))
        + free[1] * (d1 - (r10 * c0 + r11 * c1 + r12 * c2))
        + free[2] * (d2 - (r20 * c0 + r21 * c1 + r22 * c2))
    )
    t = _solve3(rows, rhs)
    _check_no_penetration(part, fixture, fc, R_fp, t, (lx, ly, lz), (hx, hy, hz), width, pairs)
    return t, width


def _project(R_fp, n, pc: _PartConstants) -> np.ndarray:
    """``n · (R_fp v)`` for every hull vertex v of the part (fixture frame, t = 0)."""
    return np.array(_mv(_tr(R_fp), n)) @ pc.hull_cols


def _check_no_penetration(
    part: PartModel,
    fixture: FixtureInstance,
    fc: _FixtureConstants,
    R_fp,
    t,
    lo,
    hi,
    width: float,
    pairs,
) -> None:
    """Raise when the part at (``R_fp``, ``t``) in the fixture frame reaches into a fixture
    box (each shrunk by :data:`CONTACT_SHRINK`, the jaws at ``width``) or below the table;
    ``lo``, ``hi`` bound its turned vertices before the translation ``t``.

    The boxes are axis-aligned in the fixture frame, so a box that the part's bounding box
    does not overlap is separated from it along a fixture axis; only an overlapping box
    goes to the exact test (python-fcl, and the part's inside test on the box centre)."""
    t0, t1, t2 = t
    x0, y0, z0 = lo[0] + t0, lo[1] + t1, lo[2] + t2
    x1, y1, z1 = hi[0] + t0, hi[1] + t1, hi[2] + t2
    boxes = None
    dx, dy, dz = width * fc.axis[0], width * fc.axis[1], width * fc.axis[2]
    for moves, group in ((False, fc.static_boxes), (True, fc.moving_boxes)):
        for lo_b, hi_b in group:
            if moves:
                lo_b = (lo_b[0] + dx, lo_b[1] + dy, lo_b[2] + dz)
                hi_b = (hi_b[0] + dx, hi_b[1] + dy, hi_b[2] + dz)
            if (
                x1 > lo_b[0]
                and x0 < hi_b[0]
                and y1 > lo_b[1]
                and y0 < hi_b[1]
                and z1 > lo_b[2]
                and z0 < hi_b[2]
            ):
                if boxes is None:
                    boxes = []
                boxes.append((np.subtract(hi_b, lo_b), translation(np.add(hi_b, lo_b) / 2.0)))
    if boxes and part_collider(part).collides_at(_transform(R_fp, t), boxes):
        raise FixturePoseError(
            part.name,
            fixture.name,
            list(pairs),
            "in that orientation the part would penetrate the fixture",
        )
    up = fc.up  # world z of a fixture point p: up[:3]·p + up[3]
    if up[0] == 0.0 and up[1] == 0.0 and up[2] == 1.0:  # fixture upright on the table
        z_min = z0 + up[3]
    else:
        z_min = float(_project(R_fp, up[:3], _part_constants(part)).min()) + _dot(up[:3], t) + up[3]
    if z_min < -CONTACT_SHRINK:
        raise FixturePoseError(
            part.name,
            fixture.name,
            list(pairs),
            "in that orientation the part would reach below the table",
        )
