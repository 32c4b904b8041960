"""The downwash model (sim.downwash) against an independent ray caster written here from
its description in spidar/sim/effects/downwash.hpp: the URDF's <visual> primitives at the link
poses of the model's kinematics (not Bullet's), the 37 disc points, rays spreading at
dr/ds = 0.1, ending at the floor or after 1 m, the rotor's own leg link not counted."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import spidar
from spidar import viewer

SPREAD, LENGTH = 0.1, 1.0


def disc_points(R):
    points = [(0.0, 0.0)]
    for k in (1, 2, 3):
        r = R * np.sqrt((1 + 3 * k * k) / 37)
        points += [(r * np.cos(2 * np.pi * i / (6 * k)), r * np.sin(2 * np.pi * i / (6 * k))) for i in range(6 * k)]
    return np.array(points)


def entry(shape, size, X, o, d, t_max):
    """First t in [0, t_max] where o + t d is inside the primitive at pose X, or None."""
    Xi = np.linalg.inv(X)
    o, d = Xi[:3, :3] @ o + Xi[:3, 3], Xi[:3, :3] @ d
    lo, hi = 0.0, t_max

    def clip_slab(oi, di, a, b):
        nonlocal lo, hi
        if abs(di) < 1e-15:
            return a <= oi <= b
        t0, t1 = sorted(((a - oi) / di, (b - oi) / di))
        lo, hi = max(lo, t0), min(hi, t1)
        return lo <= hi

    def clip_round(oo, dd, r):
        nonlocal lo, hi
        A, B, C = dd @ dd, oo @ dd, oo @ oo - r * r
        if A < 1e-30:
            return C <= 0
        disc = B * B - A * C
        if disc < 0:
            return False
        lo, hi = max(lo, (-B - np.sqrt(disc)) / A), min(hi, (-B + np.sqrt(disc)) / A)
        return lo <= hi

    if shape == "sphere":
        ok = clip_round(o, d, size[0])
    elif shape == "cylinder":
        flat = np.array([1.0, 1.0, 0.0])
        ok = clip_slab(o[2], d[2], -size[1] / 2, size[1] / 2) and clip_round(o * flat, d * flat, size[0])
    else:
        ok = all(clip_slab(o[i], d[i], -size[i] / 2, size[i] / 2) for i in range(3))
    return lo if ok else None


def reference_fractions(model, state, R):
    root = ET.fromstring(open(model.source).read())
    parent = {j.find("child").get("link"): (j.find("parent").get("link"), j.get("name")) for j in root.findall("joint")}
    legs = set(model.joint_names)

    def segment(link):
        while link in parent:
            up, joint = parent[link]
            if joint in legs:
                return link
            link = up
        return link

    data = model.compute(state)
    index = {name: i for i, name in enumerate(model.link_names)}
    pose = {name: data.link_pose_world(i) for name, i in index.items()}
    visuals = viewer.model_visuals(model)
    points = disc_points(R)
    out = []
    for r in range(model.num_rotors):
        thrust = f"thrust{r + 1}"
        X = pose[thrust]
        own = segment(thrust)
        hits = 0
        for x, y in points:
            o = X[:3, :3] @ np.array([x, y, 0.0]) + X[:3, 3]
            d = X[:3, :3] @ np.array([SPREAD * x / R, SPREAD * y / R, -1.0])
            d /= np.linalg.norm(d)
            t_max = min(LENGTH, max(0.0, o[2]) / -d[2]) if d[2] < 0 else LENGTH
            if any(entry(v.shape, v.size, pose[v.body] @ v.origin, o, d, t_max) is not None
                   for v in visuals if segment(v.body) != own):
                hits += 1
        out.append(hits / len(points))
    return np.array(out)


@pytest.mark.parametrize("pitch, knee_yaw", [(0.0, 0.0), (1.5, 0.0), (-1.5, 0.0), (1.2, 0.8), (0.7, -1.2)])
def test_blocked_share_equals_an_independent_ray_caster(model, pitch, knee_yaw):
    config = spidar.SimulationConfig(downwash=True, downwash_spread=SPREAD, downwash_length=LENGTH)
    sim = spidar.Simulation(model, config)
    state = model.neutral_state()
    state.base_position = np.array([0.0, 0.0, 1.0])
    q = np.zeros(model.num_joints)
    q[2::4] = knee_yaw  # joint2_yaw, joint4_yaw, ...: the knees
    state.q = q
    state.theta = np.full(model.num_rotors, pitch)
    sim.reset(state)
    sim.step()  # the rays are cast at the step's start, from the reset pose
    got = np.asarray(sim.downwash_blocked_fraction)
    want = reference_fractions(model, state, config.rotor_radius)
    # Both count whole rays; a ray grazing an edge may fall either way in floating point.
    assert np.all(np.abs(got - want) <= 1.0 / 37 + 1e-12), (got, want)
    if pitch == 0.0:
        assert got.max() == 0.0  # modules hang below their links and blow into free air
    if abs(pitch) == 1.5:
        assert got.max() > 0.0


def test_downwash_is_off_by_default_and_refuses_bad_values(model):
    assert spidar.SimulationConfig().downwash is False
    sim = spidar.Simulation(model)
    assert np.all(np.asarray(sim.downwash_blocked_fraction) == 0.0)
    with pytest.raises(spidar.ModelError, match="downwash_interval"):
        spidar.Simulation(model, spidar.SimulationConfig(downwash=True, downwash_interval=0))
    with pytest.raises(spidar.ModelError, match="downwash_length"):
        spidar.Simulation(model, spidar.SimulationConfig(downwash_length=0.0))
