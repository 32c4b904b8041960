"""Landing on terrain: the legs pre-shaped to the ground under each foot, on a 0.3 m platform at
a chosen spot (Land(target=...)) and on a 10 degree slope, with the touchdown speed, the largest
foot force, the settled error and tilt (the numbers the README states); no foot leaves the ground
after the touchdown. A spot the legs cannot stand on is refused naming the foot."""
import math

import numpy as np
import pytest

import spidar
from spidar import _core, config, experiments
from spidar.missions import Hover, Land

SLOPE = math.radians(10.0)


@pytest.fixture(scope="module")
def model():
    return spidar.load_model()


def land(model, terrain, phases, hover_height):
    cfg = config.resolve(mission=phases, overrides={"duration": 30.0, "hover_height": hover_height})
    sc = cfg.build()       # the mission preset's settings (those of the example missions)
    sc.terrain = terrain
    lp = _core.ClosedLoop(model, sc, cfg.plan().phases())
    lp.run()
    result = experiments.measure(lp)
    feet = model.compute(lp.state.robot_state()).contact_position_world
    return result.metrics["phases"][-1], feet, lp


def report(name, m):
    print(f"\n{name}: touchdown speed {m['touchdown_speed_mps']:.3f} m/s, largest foot force "
          f"{m['touchdown_max_foot_force_n']:.1f} N, settled error {1000 * m['settled_position_error_m']:.1f} mm, "
          f"tilt {m['settled_tilt_deg']:.2f} deg, stable after {m['time_to_stable_s']} s")


@pytest.fixture(scope="module")
def flat(model):
    """The same landing on the plane (the paper's floor), for the impact's scale."""
    m, _, _ = land(model, _core.Terrain(), [Hover(duration=0.5), Land()], 0.7)
    report("plane", m)
    return m


def check_landing(m, flat):
    assert m["touchdown_time_s"] >= m["first_contact_time_s"] > m["start_time_s"]
    assert 0.0 < m["touchdown_speed_mps"] < 0.2
    assert not m["foot_left_floor"]
    # The feet meet the ground together (the legs shaped for it): the impact's largest foot
    # force (one physics step's) is of the plane's order (the hulls' contacts are stiffer).
    assert m["touchdown_max_foot_force_n"] < 2.0 * flat["touchdown_max_foot_force_n"]
    assert m["settled_tilt_deg"] < 1.0
    assert m["settled_position_error_m"] < 0.01


def test_land_on_a_platform_at_a_chosen_spot(model, flat):
    platform = _core.Terrain(boxes=[_core.TerrainBox(position=[0.6, 0.2, 0.0], size=[2.0, 2.0, 0.3])])
    target = np.array([0.6, 0.2])
    m, feet, lp = land(model, platform, [Hover(duration=0.5), Land(target=target, approach_speed=0.3)], 0.9)
    report("platform 0.3 m", m)
    check_landing(m, flat)
    assert np.allclose(feet[:, 2], 0.3, atol=3e-3)                    # every foot on the platform
    assert np.linalg.norm(np.asarray(lp.log()["cog_position"])[-1, :2] - target) < 0.02   # over the chosen spot


def test_land_on_a_slope(model, flat):
    # The slope's middle at the origin; the feet's heights differ by some 8 cm across the robot.
    slope = _core.Terrain(plane=False, slopes=[_core.TerrainSlope(start=[-1.5, 0.0, -1.5 * math.tan(SLOPE)],
                                                                  angle=SLOPE, length=3.0, width=3.0)])
    m, feet, lp = land(model, slope, [Hover(duration=0.5), Land()], 0.7)
    report("10 degree slope", m)
    check_landing(m, flat)
    ground = _core.TerrainMap(slope)
    for x, y, z in feet:
        # The sphere's lowest point rests r / cos(a) - r (< 0.5 mm) above the surface under its centre.
        assert z - ground.height(x, y) == pytest.approx(0.0, abs=4e-3)
    assert np.ptp(feet[:, 2]) > 0.05                       # the legs took the slope's heights


def test_a_spot_the_legs_cannot_stand_on_is_refused(model):
    # Over a wall's edge: two feet 2 m higher than the other two (1 m they would reach).
    edge = _core.Terrain(boxes=[_core.TerrainBox(position=[0.6, 0.0, 0.0], size=[1.2, 3.0, 2.0])])
    with pytest.raises(spidar.ModelError, match=r"Land: the legs cannot be shaped for the ground under the "
                                                r"landing spot \(0, 0\) in W: foot \d \('.+'\) at height"):
        land(model, edge, [Hover(duration=0.1), Land(target=[0.0, 0.0])], 3.0)
    # A target over nothing (no plane, a slab under the start alone).
    slab = _core.Terrain(plane=False, boxes=[_core.TerrainBox(size=[3.0, 3.0, 0.1])])
    with pytest.raises(spidar.ModelError, match=r"landing spot \(5, 0\) in W: foot \d \('.+'\) has no ground under it"):
        land(model, slab, [Hover(duration=0.1), Land(target=[5.0, 0.0])], 0.9)
