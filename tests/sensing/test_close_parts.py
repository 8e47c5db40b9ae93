"""Parts as close as the cell throws them (THROW_MIN_GAP, 3 mm between footprints): the
overhead camera sees one blob, the gripper camera looks from above points of it until the
parts come apart (re-centred, beside a measured neighbour, along the blob's principal axis);
and a gripper view blocked by a part held in the gripper is reported, not analysed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iras.errors import SensingFailure
from iras.sensing import VisionSensor
from iras.sim.cameras import CameraImage
from iras.sim.cameras_rig import CameraRig

from .conftest import part_object

#: Where the parts wait while the others are placed (outside the throw region).
STAGING = {"block_kh": (0.35, 0.35), "peg_1": (0.35, -0.35), "peg_2": (0.35, 0.0)}

CLOSE_PAIRS = {
    # Two pegs: one overhead blob larger than one part (it used to fail with "overlap").
    "pegs": (
        31,
        {
            "peg_1": (
                "peg6_bottom",
                0.7672730814100364,
                -0.005491058804152682,
                -2.7163575899037347,
            ),
            "peg_2": ("peg6_xneg", 0.730614893569043, -0.017711151548822197, -2.89241374444516),
        },
    ),
    # The block and a peg: from above the block's middle its top edge hangs over the peg.
    "block_peg": (
        18,
        {
            "block_kh": (
                "block6_top",
                0.7280823328036004,
                -0.08345501640037674,
                1.3660567184688812,
            ),
            "peg_1": ("peg6_bottom", 0.7767828511811228, -0.021220782546348398, 0.4016635872317269),
        },
    ),
}


def _close_cell(seed: int, placements: dict):
    """A kinematic cell with the parts of ``placements`` (instance -> (class, x, y, theta)),
    the cameras attached as the episode harness does (``make_sensor``)."""
    from iras.geometry.cell import load_cell
    from iras.sim.cameras import gripper_camera, overhead_camera
    from iras.sim.cell import KinematicCell

    models = {p: "block6" if p.startswith("block") else "peg6" for p in placements}
    cell = KinematicCell(load_cell(), parts=models, seed=seed)
    for p in placements:  # out of the way of the thrown parts first
        cell.place(p, placements[p][0], *STAGING[p], 0.0)
    for p, (cls, x, y, theta) in placements.items():
        cell.place(p, cls, x, y, theta)
    cell.attach_camera("overhead", overhead_camera())
    cell.attach_camera("gripper", gripper_camera())
    return cell, models


@pytest.mark.parametrize("case", sorted(CLOSE_PAIRS))
def test_parts_three_millimetres_apart_are_both_located(case, exemplars):
    from iras.sim import footprint as fp
    from iras.sim.truth_sensor import placement_of

    seed, placements = CLOSE_PAIRS[case]
    cell, models = _close_cell(seed, placements)
    a, b = (
        fp.footprint(cell.parts[p].mesh.vertices, cell.world.T_world_part[p]) for p in placements
    )
    assert fp.separated(a, b, 0.0025) and not fp.separated(a, b, 0.004)  # 3 mm apart
    vs = VisionSensor(cell, exemplars=exemplars, models=models)
    blobs = vs.overhead()
    assert len(blobs) == 1  # the overhead camera does not tell them apart
    if case == "pegs":
        assert blobs[0].overlap
    truth = {p: placement_of(p, cell.world.T_world_part[p], cell.parts[p]) for p in models}
    taken: dict[str, str] = {}
    for inst, model in models.items():
        avoid = [truth[taken[o]][1:3] for o in taken if models[o] == model]
        d = vs.locate(inst, avoid_xy=avoid)
        assert d.info["looks"] <= vs.max_looks
        err, hit = min(
            (math.hypot(d.x - t[1], d.y - t[2]), o)
            for o, t in truth.items()
            if models[o] == model and o not in taken.values()
        )
        taken[inst] = hit
        cls, _, _, theta = truth[hit]
        assert d.pose_class == cls
        assert err < 0.001
        assert abs(math.remainder(d.theta - theta, d.info["theta_period"])) < math.radians(0.5)
    assert sorted(taken.values()) == sorted(models)


class _HeldPartRig(CameraRig):
    """A rig whose gripper camera sees as the simulated one does with a part in the
    gripper: the camera sits inside the held part, whose dark inside fills most of the view
    (the table shows only through a hole)."""

    def take_image(self, camera, at_xy=None):
        img = super().take_image(camera, at_xy)
        if camera != "gripper":
            return img
        px = np.array(img.pixels)
        H, W = px.shape
        rr, cc = np.mgrid[:H, :W]
        px[(rr - H / 2) ** 2 + (cc - W / 2) ** 2 > (0.35 * H) ** 2] = 3
        return CameraImage(px, img.camera, img.name)


def test_a_blocked_gripper_view_is_reported_not_analysed(exemplars):
    rig = _HeldPartRig([part_object("peg", "peg_bottom", 0.3, (0.75, 0.0))], seed=9)
    vs = VisionSensor(rig, exemplars=exemplars)
    with pytest.raises(SensingFailure) as e:
        vs.locate("peg")
    assert e.value.reason == "unreachable_view" and "blocked" in e.value.detail
    assert len(vs.last_trace.looks) == 1  # every view would be: no more are taken
    # The same scene seen clearly is located.
    d = VisionSensor(CameraRig(rig.objects, seed=9), exemplars=exemplars).locate("peg")
    assert d.pose_class == "peg_bottom"
