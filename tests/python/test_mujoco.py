"""MuJoCo sees the robot the testbed sees: the URDF (its <mujoco> compiler block) loads with
every body's mass, and spidar.mjcf's model adds a free base; mass, CoG, inertia about the CoG
and the rotor frames agree with spidar.RobotModel in the extended and in a random pose."""
import importlib.util
import xml.etree.ElementTree as ET

import numpy as np
import pytest

if importlib.util.find_spec("mujoco") is None:
    pytest.skip("mujoco is not installed (scripts/install_deps.sh --test installs it)", allow_module_level=True)

import mujoco

from conftest import URDF, random_state
from spidar import mjcf


@pytest.fixture(scope="module")
def mj():
    return mjcf.model_spec(URDF).compile()


def _moving_joints(model):
    """Leg joints and gimbals: the model's q names, then gimbal{i}_roll / _pitch by rotor."""
    return list(model.joint_names), [f"gimbal{f[len('thrust'):]}_{a}" for f in model.rotor_names
                                     for a in ("roll", "pitch")]


def _set_pose(mj, data, model, state):
    legs, gimbals = _moving_joints(model)
    data.qpos[:] = 0.0
    data.qpos[:3] = state.base_position
    x, y, z, w = state.base_orientation
    data.qpos[3:7] = [w, x, y, z]
    for name, value in zip(legs, state.q):
        data.qpos[mj.joint(name).qposadr[0]] = value
    for k, name in enumerate(gimbals):
        data.qpos[mj.joint(name).qposadr[0]] = (state.phi if k % 2 == 0 else state.theta)[k // 2]
    mujoco.mj_forward(mj, data)


def _centroidal(mj, data):
    """(mass, CoG in world, inertia about the CoG in world axes) of the whole robot."""
    mass = mj.body_mass[1:].sum()
    com = (mj.body_mass[1:, None] * data.xipos[1:]).sum(axis=0) / mass
    inertia = np.zeros((3, 3))
    for b in range(1, mj.nbody):
        R = data.ximat[b].reshape(3, 3)
        r = data.xipos[b] - com
        inertia += R @ np.diag(mj.body_inertia[b]) @ R.T + mj.body_mass[b] * (r @ r * np.eye(3) - np.outer(r, r))
    return mass, com, inertia


def test_the_urdf_alone_loads_every_body(model):
    # MuJoCo's own URDF import, read through the <mujoco> block: no body fused away.
    direct = mujoco.MjModel.from_xml_path(str(URDF))
    assert direct.body_mass.sum() == pytest.approx(model.total_mass, rel=1e-14)
    assert direct.body(1).name == "baselink"
    assert direct.nbody == 1 + len(model.link_names)
    assert direct.nq == model.num_joints + 2 * model.num_rotors  # welded to the world: URDF has no free root


def test_the_base_is_free(mj, model):
    legs, gimbals = _moving_joints(model)
    assert mj.nq == 7 + len(legs) + len(gimbals) and mj.nv == 6 + len(legs) + len(gimbals)
    assert mj.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE and mj.body(mj.jnt_bodyid[0]).name == "baselink"
    # qpos after the base: the URDF's moving joints in the file's order.
    in_file = [j.get("name") for j in ET.parse(str(URDF)).getroot().findall("joint") if j.get("type") != "fixed"]
    assert [mj.joint(j).name for j in range(1, mj.njnt)] == in_file
    assert sorted(in_file) == sorted(legs + gimbals)
    assert [mj.jnt_qposadr[j] for j in range(1, mj.njnt)] == list(range(7, mj.nq))
    # Joint limits as the model's.
    for name, lo, hi in zip(legs, model.joint_lower, model.joint_upper):
        np.testing.assert_allclose(mj.joint(name).range, [lo, hi], rtol=1e-15)
    np.testing.assert_allclose(mj.opt.gravity, [0.0, 0.0, -9.80665])


def test_mass_cog_and_inertia_in_the_extended_pose(mj, model):
    data = mujoco.MjData(mj)
    state = model.neutral_state()  # all joints 0, base at the origin
    _set_pose(mj, data, model, state)
    ref = model.compute(state)
    mass, com, inertia = _centroidal(mj, data)
    assert mass == pytest.approx(model.total_mass, rel=1e-14)
    assert model.total_mass == pytest.approx(15.2105, abs=1e-9)
    np.testing.assert_allclose(com, ref.cog_base, rtol=0, atol=1e-12)
    np.testing.assert_allclose(data.subtree_com[mj.body("baselink").id], ref.cog_base, rtol=0, atol=1e-12)
    np.testing.assert_allclose(inertia, ref.inertia, rtol=0, atol=1e-12)


def test_random_poses_agree(mj, model):
    # The joints mapped by name: axes, origins and the order of every chain agree.
    data = mujoco.MjData(mj)
    rng = np.random.default_rng(11)
    for _ in range(5):
        state = random_state(model, rng)
        _set_pose(mj, data, model, state)
        ref = model.compute(state)
        R_wb = ref.rotation_world_base
        base = np.asarray(state.base_position)
        mass, com, inertia = _centroidal(mj, data)
        np.testing.assert_allclose(com, base + R_wb @ ref.cog_base, atol=1e-12)
        np.testing.assert_allclose(inertia, R_wb @ ref.inertia @ R_wb.T, atol=1e-12)
        for i, frame in enumerate(model.rotor_names):
            site = mj.site(frame).id
            pose = ref.link_pose_world(model.link_names.index(frame))
            np.testing.assert_allclose(data.site_xpos[site], pose[:3, 3], atol=1e-12)
            np.testing.assert_allclose(data.site_xmat[site].reshape(3, 3), pose[:3, :3], atol=1e-12)


def test_thrust_actuators_push_along_the_thrust_axes(mj, model):
    data = mujoco.MjData(mj)
    _set_pose(mj, data, model, model.neutral_state())
    assert mj.nu == model.num_rotors
    np.testing.assert_allclose(mj.actuator_ctrlrange, np.column_stack([np.zeros(model.num_rotors), model.max_thrust]))
    weight = model.total_mass * 9.80665
    data.ctrl[:] = weight / model.num_rotors
    mujoco.mj_forward(mj, data)
    # On the free joint's dofs (at rest, torso axes = world axes): the thrust lifts the weight, and
    # its torque about the torso origin is the model's sum of p_i x lambda_i u_i (zero but for the
    # URDF's 10-digit rounding of the rotor positions, ~1e-8 N m).
    ref = model.compute(model.neutral_state())
    torque = np.zeros(3)
    for frame in model.rotor_names:
        pose = ref.link_pose_world(model.link_names.index(frame))
        torque += np.cross(pose[:3, 3], pose[:3, 2] * weight / model.num_rotors)
    np.testing.assert_allclose(data.qfrc_actuator[:3], [0.0, 0.0, weight], rtol=0, atol=1e-12)
    np.testing.assert_allclose(data.qfrc_bias[:3], [0.0, 0.0, weight], rtol=0, atol=1e-12)
    np.testing.assert_allclose(data.qfrc_actuator[3:6], torque, rtol=0, atol=1e-12)
    assert np.abs(torque).max() < 1e-7


def test_the_mjcf_text_loads_the_same_model(mj, tmp_path):
    path = tmp_path / "spidar.xml"
    assert mjcf.main(["--urdf", str(URDF), "-o", str(path)]) == 0
    again = mujoco.MjModel.from_xml_path(str(path))
    assert (again.nq, again.nv, again.nu, again.nbody) == (mj.nq, mj.nv, mj.nu, mj.nbody)
    np.testing.assert_allclose(again.body_mass, mj.body_mass, rtol=1e-12)
    np.testing.assert_allclose(again.body_inertia, mj.body_inertia, rtol=1e-5)  # MJCF text keeps 6 digits
