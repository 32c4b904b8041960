"""The ground allocation on terrain: each stance foot's contact force acts along the normal of
the ground under it (the unilateral contact, eq 21) and stays inside the friction pyramid about
that normal; on the floor the normals are +z and nothing changes (the golden logs)."""
import math

import numpy as np
import pytest

import spidar
from spidar import _core, config, rotations
from spidar.missions import Stand, Walk

FRONT = 0.73  # m: just ahead of the standing robot's front feet (test_terrain_walk.py)
MU = 0.3      # the allocation's friction coefficient: below what the feet would take on the floor


@pytest.fixture(scope="module")
def model():
    return spidar.load_model()


def test_allocator_takes_normals_of_any_length_and_refuses_downward_ones(model):
    alloc = _core.Allocator(model)
    normals = np.tile([[0.0], [0.0], [1.0]], (1, model.num_feet))
    normals[:, 2] = [0.0, 0.34, 0.94]
    alloc.set_contact_normals(3.0 * normals)
    assert np.array_equal(alloc.contact_axes(0), np.eye(3))
    axes = alloc.contact_axes(2)
    assert np.allclose(axes @ axes.T, np.eye(3), atol=1e-12)
    assert np.allclose(axes[2], normals[:, 2] / np.linalg.norm(normals[:, 2]), atol=1e-15)
    normals[2, 1] = -0.5
    with pytest.raises(spidar.ModelError, match="normal 1 must be finite with a positive z"):
        alloc.set_contact_normals(normals)
    with pytest.raises(spidar.ModelError, match="expected N_c"):
        alloc.set_contact_normals(normals[:, :2])


def test_a_walk_up_a_slope_keeps_each_force_in_the_cone_about_the_slopes_normal(model):
    angle = math.radians(10.0)
    ramp = _core.Terrain(slopes=[_core.TerrainSlope(start=[FRONT, 0.0, 0.0], angle=angle, length=2.0, width=3.0)])
    cfg = config.resolve(mission=[Stand(duration=0.5), Walk(cycles=2)],
                         overrides={"terrestrial_allocation.friction_coefficient": MU})
    sc = cfg.build()
    sc.duration = 0.0
    sc.terrain = ramp
    lp = _core.ClosedLoop(model, sc, cfg.plan().phases())
    lp.run()
    log = lp.log()
    ground = _core.TerrainMap(ramp)
    stance = np.asarray(log["stance"]) > 0.5
    force = np.asarray(log["contact_force_command"]).reshape(len(stance), model.num_feet, 3)
    base, rpy, q = (np.asarray(log[k]) for k in ("base_position", "base_rpy", "q"))
    phi, theta = np.asarray(log["phi"]), np.asarray(log["theta"])
    on_slope, worst_slope, worst_world = 0, 0.0, 0.0
    for k in range(0, len(stance), 4):
        feet = model.compute(_core.RobotState(base[k], rotations.rpy_quaternion(rpy[k]), q[k], phi[k],
                                              theta[k])).contact_position_world
        for c in np.flatnonzero(stance[k]):
            f = force[k, c]
            n = np.asarray(ground.normal(feet[c, 0], feet[c, 1]))
            if n[2] > 1.0 - 1e-9 or f @ n < 1.0:
                continue  # on the floor, or carrying (almost) nothing
            on_slope += 1
            normal = f @ n
            worst_slope = max(worst_slope, np.linalg.norm(f - normal * n) / normal)
            worst_world = max(worst_world, np.linalg.norm(f[:2]) / f[2])
    assert on_slope > 50  # the front feet stood on the ramp for a while
    assert worst_slope <= MU + 1e-6  # inside the cone (the pyramid is inscribed in it)
    # The same forces measured against world z leave that cone by far (0.46 here): the slope's
    # normal made them lean. Taken about world z, as on the floor, they stayed within 0.3.
    assert worst_world > MU + 0.1
