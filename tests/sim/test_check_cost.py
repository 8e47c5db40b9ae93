"""The episode checks and the collision scene build each part's BVH once, not per call."""

import numpy as np

from iras.geometry.transforms import make_transform
from iras.sim import meshes as meshes_mod

from .scenario import carry_to, make_cell, mate_goal, peg_for_mate


def test_mesh_collisions_reuse_one_bvh_per_mesh():
    cache = meshes_mod.MeshCache()
    cell = make_cell()
    peg, block = cell.parts["peg"].mesh, cell.parts["block"].mesh
    T_block = cell.world.T_world_part["block"]
    T_in = T_block.copy()
    T_far = make_transform(np.eye(3), T_block[:3, 3] + [0.5, 0.0, 0.0])
    results = [cache.collide(peg, T, block, T_block) for T in (T_in, T_far) * 20]
    assert results == [True, False] * 20  # right answers at every pose ...
    assert cache.builds == 2  # ... from one BVH per mesh
    # one mesh at two poses: overlapping when the same, apart when shifted
    assert cache.collide(block, T_block, block, T_block)
    assert not cache.collide(block, T_block, block, T_far)
    assert cache.builds == 2


def test_violations_and_moves_build_no_bvh_once_the_meshes_are_known():
    cell = make_cell()
    peg_for_mate(cell)
    carry_to(cell, mate_goal(cell), back=0.06, vertical=True)
    assert cell.violations() == []
    built = {"n": 0}
    real = meshes_mod.mesh_bvh
    from iras.kinematics import collision as coll

    real_k = coll.mesh_bvh

    def counting(mesh, _f=real):
        built["n"] += 1
        return _f(mesh)

    def counting_k(mesh, _f=real_k):
        built["n"] += 1
        return _f(mesh)

    meshes_mod.mesh_bvh, coll.mesh_bvh = counting, counting_k
    try:
        T = cell.world.T_world_part["peg"].copy()
        T[2, 3] += 0.05
        carry_to(cell, T, back=0.0)  # moves while holding: no new BVH for the scene
        moves_built = built["n"]
        assert cell.violations() == []
    finally:
        meshes_mod.mesh_bvh, coll.mesh_bvh = real, real_k
    assert moves_built == 0
    # the checks' own scene gets each part (and the held part) once, not once per motion
    assert built["n"] <= len(cell.parts) + 1
