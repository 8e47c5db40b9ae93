"""Throws: reproducible, inside the throw region, not overlapping, classes by probability."""

import numpy as np

from iras.geometry import pose_class, stable_pose_classes
from iras.sim import footprint as fp
from iras.sim.cell import KinematicCell
from iras.sim.resting import lowest_z, yaw_of
from iras.sim.table import fixture_footprints
from iras.sim.tolerances import CLAMP_GAP, THROW_MIN_GAP


def _footprints(c):
    w = c.world
    return {n: fp.footprint(c.parts[n].mesh.vertices, T) for n, T in w.T_world_part.items()}


def test_throw_is_reproducible_from_seed():
    a, b = KinematicCell(seed=5), KinematicCell(seed=99)
    ra, rb = a.throw(seed=17), b.throw(seed=17)
    assert ra == rb
    for n in ra:
        np.testing.assert_allclose(a.world.T_world_part[n], b.world.T_world_part[n])
    assert a.throw(seed=18) != ra
    # the cell's own stream: same cell seed, same first throw
    assert KinematicCell(seed=3).world.same_as(KinematicCell(seed=3).world)
    assert not KinematicCell(seed=3).world.same_as(KinematicCell(seed=4).world)


def test_thrown_parts_rest_in_region_apart_and_clear_of_clamp():
    c = KinematicCell(seed=0)
    region = c.cell.area("throw_region")
    clamp = fixture_footprints(c._sim)["clamp"]
    for s in range(60):
        out = c.throw(seed=s)
        w = c.world
        F = _footprints(c)
        for n, (cls, x, y, theta) in out.items():
            assert w.resting_class[n] == cls
            assert fp.inside_rect(F[n], region.x_min, region.x_max, region.y_min, region.y_max)
            assert fp.separated(F[n], clamp, CLAMP_GAP)
            assert abs(lowest_z(c.parts[n], w.T_world_part[n])) < 1e-9
            com = w.T_world_part[n][:3, :3] @ c.parts[n].center_mass + w.T_world_part[n][:3, 3]
            np.testing.assert_allclose(com[:2], [x, y], atol=1e-12)
            yaw = yaw_of(pose_class(c.parts[n], cls), w.T_world_part[n])
            assert abs(np.angle(np.exp(1j * (yaw - theta)))) < 1e-9
        assert fp.separated(F["block"], F["peg"], THROW_MIN_GAP)
        assert c.violations() == []
        assert w.held is None and not any(w.clamped.values())


def test_pose_classes_are_drawn_by_their_probabilities():
    c = KinematicCell(seed=0)
    n = 400
    counts = {p: {} for p in c.parts}
    for s in range(n):
        for part, (cls, *_rest) in c.throw(seed=1000 + s).items():
            counts[part][cls] = counts[part].get(cls, 0) + 1
    for part, model in c.parts.items():
        for cls in stable_pose_classes(model):
            p = cls.probability
            k = counts[part].get(cls.name, 0)
            sigma = np.sqrt(n * p * (1 - p))
            assert abs(k - n * p) <= 4 * sigma + 1, (part, cls.name, k, n * p)


def test_part_instances_and_unknown_parts():
    import pytest

    from iras.errors import UnknownPart

    c = KinematicCell(parts=("block", "peg_1", "peg_2"), seed=2)
    # instance names come from the cell database (cell.json: peg_1, peg_2 of peg6)
    assert c.parts["peg_1"].name == "peg6" and c.parts["peg_2"].name == "peg6"
    out = c.throw(seed=4)
    assert set(out) == {"block", "peg_1", "peg_2"}
    F = _footprints(c)
    assert fp.separated(F["peg_1"], F["peg_2"], THROW_MIN_GAP)
    c2 = KinematicCell(parts={"b": "block", "p": "peg"})
    assert c2.parts["b"].name == "block"
    assert c2.mate_error("p", "b")[0] > 0.0  # a mate joins the instances by their models
    with pytest.raises(UnknownPart):
        KinematicCell(parts=("gear",))


def test_an_instance_name_the_cell_database_does_not_know_is_refused():
    import pytest

    from iras.errors import UnknownPart

    # one naming convention: instances come from the cell database, not from a name pattern
    with pytest.raises(UnknownPart):
        KinematicCell(parts=("block", "peg_77"))
