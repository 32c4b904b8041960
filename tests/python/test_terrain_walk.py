"""Walking on terrain with the mission settings: three creeping-gait cycles up a 10 degree ramp
and three back down it, three across random rough ground of +-2 cm, three onto a 5 cm step and
off it again. No fall, no foot slipping more than 1 cm over a stance, the servos' torque within
their limit; the drift reported (the numbers the README states; -s prints them)."""
import math

import numpy as np
import pytest

import spidar
from spidar import _core, config, experiments, rotations
from spidar.missions import Stand, Walk

FRONT = 0.73   # m: just ahead of the standing robot's front feet (at x = 0.68)


@pytest.fixture(scope="module")
def model():
    return spidar.load_model()


def walk(model, terrain, phases):
    cfg = config.resolve(mission=[Stand(duration=1.0), *phases, Stand(duration=1.0)])
    sc = cfg.build()
    sc.duration = 0.0      # the mission's own end
    sc.terrain = terrain
    lp = _core.ClosedLoop(model, sc, cfg.plan().phases())
    lp.run()
    return lp, experiments.measure(lp).metrics["phases"]


def rotation_vector(R):
    """The rotation vector of a rotation matrix (angle times unit axis)."""
    angle = math.acos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    if angle < 1e-12:
        return np.zeros(3)
    axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2.0 * math.sin(angle))
    return angle * axis


def largest_slip(model, log, every=5):
    """The largest slip of a foot over one stance (allocation stance and a normal force): its
    sphere's centre moved against where rolling without slip takes it, r (dphi x z) for the
    foot link's rotation dphi since the stance began; from the log's base pose and joints."""
    stance = np.asarray(log["stance"]) > 0.5
    loaded = np.asarray(log["contact_normal"]) > 1.0
    base, rpy, q = (np.asarray(log[k]) for k in ("base_position", "base_rpy", "q"))
    phi, theta = np.asarray(log["phi"]), np.asarray(log["theta"])
    links = [model.link_names.index(name) for name in model.foot_names]
    radius = 0.04  # m, the feet's spheres (urdf)
    rows = np.arange(0, len(base), every)
    centres, turns = [], []
    for k in rows:
        d = model.compute(_core.RobotState(base[k], rotations.rpy_quaternion(rpy[k]), q[k], phi[k], theta[k]))
        centres.append(d.contact_position_world)
        turns.append([d.link_pose_world(link)[:3, :3] for link in links])
    centres, turns = np.asarray(centres), np.asarray(turns)
    worst = 0.0
    for c in range(model.num_feet):
        down = stance[rows, c] & loaded[rows, c]
        edges = np.flatnonzero(np.diff(np.concatenate([[0], down.astype(int), [0]])))
        for start, stop in zip(edges[::2], edges[1::2]):
            for j in range(start + 1, stop):
                rolled = radius * np.cross(rotation_vector(turns[j, c] @ turns[start, c].T), [0.0, 0.0, 1.0])
                worst = max(worst, float(np.linalg.norm((centres[j, c] - centres[start, c] - rolled)[:2])))
    return worst


def check_walk(name, model, lp, phases, cycles):
    log = lp.log()
    walks = [p for p in phases if p["type"] == "Walk"]
    slip = largest_slip(model, log)
    torque = float(np.asarray(log["joint_torque_peak"]).max())
    limit = float(np.min(model.joint_max_torque))
    tilt = max(p["max_tilt_deg"] for p in phases)
    print(f"\n{name}: cycles {[p['cycles'] for p in walks]}, largest tilt {tilt:.2f} deg, largest slip "
          f"{1000 * slip:.1f} mm, largest torque {torque:.2f} N m (limit {limit:.2f}), drift "
          f"{[np.round(p['drift_m'], 4).tolist() for p in walks]} m, {lp.time:.0f} s simulated")
    assert [p["cycles"] for p in walks] == cycles
    assert tilt < 5.0                  # no fall
    assert slip < 0.01
    assert torque <= limit


def test_up_and_down_a_10_degree_slope(model):
    ramp = _core.Terrain(slopes=[_core.TerrainSlope(start=[FRONT, 0.0, 0.0], angle=math.radians(10.0), length=2.0,
                                                    width=3.0)])
    lp, phases = walk(model, ramp, [Walk(cycles=3), Walk(cycles=3, direction=math.pi)])
    check_walk("10 degree slope, 3 cycles up and 3 down", model, lp, phases, [3, 3])
    feet = model.compute(lp.state.robot_state()).contact_position_world
    assert np.allclose(feet[:, 2], 0.0, atol=3e-3)          # back down on the plane


def test_across_rough_ground(model):
    rough = _core.Terrain(rough=[_core.TerrainRough(length=4.0, width=3.0, amplitude=0.02, wavelength=0.3, seed=2,
                                                    border=0.2)])
    lp, phases = walk(model, rough, [Walk(cycles=3)])
    check_walk("rough ground +-2 cm, 3 cycles", model, lp, phases, [3])


def test_onto_a_5_cm_step_and_off(model):
    # The step 0.4 m deep: the front feet step onto it and off its far side within the cycles.
    step = _core.Terrain(boxes=[_core.TerrainBox(position=[FRONT + 0.2, 0.0, 0.0], size=[0.4, 3.0, 0.05])])
    lp, phases = walk(model, step, [Walk(cycles=3)])
    check_walk("5 cm step, 3 cycles on and off", model, lp, phases, [3])
    feet = model.compute(lp.state.robot_state()).contact_position_world
    assert np.allclose(feet[:, 2], 0.0, atol=3e-3)          # every foot off it again
