"""The model (spidar.RobotModel) against Pinocchio, an independent implementation."""
import numpy as np
import pytest

import spidar
from conftest import VARIANTS, random_state
from tolerances import MASS_KG, MODEL_VS_PINOCCHIO as TOL

pin = pytest.importorskip("pinocchio")


class PinocchioTwin:
    """The same URDF in Pinocchio, with our state mapped onto its configuration vector."""

    def __init__(self, urdf_path, model):
        self.model = model
        self.pm = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
        self.pm.gravity.linear = np.array([0.0, 0.0, -spidar.GRAVITY])  # Pinocchio's default is 9.81
        self.pd = self.pm.createData()
        ids = {name: jid for jid, name in enumerate(self.pm.names)}
        self.leg_q = [self.pm.joints[ids[n]].idx_q for n in model.joint_names]
        self.leg_v = [self.pm.joints[ids[n]].idx_v for n in model.joint_names]
        nums = [int(n[len("thrust"):]) for n in model.rotor_names]
        self.roll_q = [self.pm.joints[ids[f"gimbal{i}_roll"]].idx_q for i in nums]
        self.pitch_q = [self.pm.joints[ids[f"gimbal{i}_pitch"]].idx_q for i in nums]

    def configure(self, state):
        q = pin.neutral(self.pm)
        q[:3] = state.base_position
        q[3:7] = state.base_orientation  # [x, y, z, w], as Pinocchio's free flyer
        q[self.leg_q] = state.q
        q[self.roll_q] = state.phi
        q[self.pitch_q] = state.theta
        pin.forwardKinematics(self.pm, self.pd, q)
        pin.updateFramePlacements(self.pm, self.pd)
        pin.computeJointJacobians(self.pm, self.pd, q)
        pin.ccrba(self.pm, self.pd, q, np.zeros(self.pm.nv))
        self.com = pin.centerOfMass(self.pm, self.pd, q).copy()
        self.Jcom = pin.jacobianCenterOfMass(self.pm, self.pd, q)
        self.gravity = pin.computeGeneralizedGravity(self.pm, self.pd, q).copy()
        return q

    def frame(self, name):
        return self.pd.oMf[self.pm.getFrameId(name)]

    def point_jacobian(self, frame, offset_world=np.zeros(3)):
        """World-axes translational Jacobian (leg columns) of frame origin + offset."""
        J = pin.getFrameJacobian(self.pm, self.pd, self.pm.getFrameId(frame), pin.LOCAL_WORLD_ALIGNED)
        Jp = J[:3] - pin.skew(offset_world) @ J[3:]
        return Jp[:, self.leg_v]


@pytest.fixture(scope="module")
def twin(urdf_path, model):
    return PinocchioTwin(urdf_path, model)


def test_total_mass_matches_paper(model, twin):
    assert abs(model.total_mass - 15.2) < MASS_KG
    assert model.total_mass == pytest.approx(sum(i.mass for i in twin.pm.inertias), abs=1e-12)


def test_counts_and_names(model):
    assert model.num_joints == 16 and model.num_rotors == 8 and model.num_feet == 4
    assert model.joint_names[:4] == ["joint1_yaw", "joint1_pitch", "joint2_yaw", "joint2_pitch"]
    assert model.rotor_names == [f"thrust{i}" for i in range(1, 9)]
    assert model.inner_rotors == [0, 2, 4, 6]
    assert np.allclose(model.max_thrust, 42.0)
    assert np.allclose(model.joint_max_torque, 6.5)


@pytest.mark.parametrize("seed", range(5))
def test_kinematics_cog_inertia_against_pinocchio(model, twin, seed):
    rng = np.random.default_rng(seed)
    state = random_state(model, rng)
    twin.configure(state)
    data = model.compute(state)
    R = data.rotation_world_base

    for index, name in enumerate(model.link_names):
        assert np.allclose(data.link_pose_world(index), twin.frame(name).homogeneous, atol=TOL), name
    assert np.allclose(data.cog_world, twin.com, atol=TOL)
    # Pinocchio's centroidal composite inertia is in world axes at the CoG.
    assert np.allclose(R @ data.inertia @ R.T, twin.pd.Ig.inertia, atol=TOL)


@pytest.mark.parametrize("seed", range(5))
def test_jacobians_against_pinocchio(model, twin, seed):
    rng = np.random.default_rng(100 + seed)
    state = random_state(model, rng)
    twin.configure(state)
    data = model.compute(state)
    R = data.rotation_world_base

    for r, name in enumerate(model.rotor_names):
        assert np.allclose(R @ data.J_rotor[3 * r:3 * r + 3], twin.point_jacobian(name), atol=TOL)
    for c, name in enumerate(model.foot_names):
        radius = 0.04
        J = twin.point_jacobian(name, offset_world=np.array([0.0, 0.0, -radius]))
        assert np.allclose(R @ data.J_contact[3 * c:3 * c + 3], J, atol=TOL)
    # Mass-weighted segment Jacobians give the CoG Jacobian.
    m = model.segment_mass
    Js = data.J_segment.reshape(model.num_segments, 3, model.num_joints)
    J_cog = np.einsum("s,sij->ij", m, Js) / model.total_mass
    assert np.allclose(R @ J_cog, twin.Jcom[:, twin.leg_v], atol=TOL)
    assert np.allclose(R @ data.J_cog, twin.Jcom[:, twin.leg_v], atol=TOL)


@pytest.mark.parametrize("seed", range(3))
def test_Q_against_its_definition(model, twin, seed):
    rng = np.random.default_rng(200 + seed)
    state = random_state(model, rng)
    twin.configure(state)
    data = model.compute(state)
    R = data.rotation_world_base
    for r, name in enumerate(model.rotor_names):
        X = twin.frame(name)
        u = R.T @ X.rotation[:, 2]
        p = R.T @ (X.translation - twin.com)
        assert np.allclose(data.Q[:3, r], u, atol=TOL)
        assert np.allclose(data.Q[3:, r], np.cross(p, u), atol=TOL)
        # Q_i f'_i with f'_i = lambda e_z in F_i, rotated into L_i, gives the same column.
        link = name.replace("thrust", "link")
        R_LF = twin.frame(link).rotation.T @ X.rotation
        assert np.allclose(data.Q_link[:, 3 * r:3 * r + 3] @ R_LF[:, 2], data.Q[:, r], atol=TOL)


@pytest.mark.parametrize("seed", range(3))
def test_static_joint_torques_against_pinocchio_gravity(model, twin, seed):
    """Eq 18 vs Pinocchio's generalised gravity minus J^T f on the leg-joint rows."""
    rng = np.random.default_rng(300 + seed)
    state = random_state(model, rng)
    twin.configure(state)
    data = model.compute(state)
    R = data.rotation_world_base
    f_rotor = rng.normal(scale=10.0, size=(model.num_rotors, 3))
    f_contact = rng.normal(scale=30.0, size=(model.num_feet, 3))
    tau = model.static_joint_torques(data, f_rotor, f_contact)

    expected = twin.gravity[twin.leg_v].copy()
    for r, name in enumerate(model.rotor_names):
        expected -= twin.point_jacobian(name).T @ (R @ f_rotor[r])
    for c, name in enumerate(model.foot_names):
        J = twin.point_jacobian(name, offset_world=np.array([0.0, 0.0, -0.04]))
        expected -= J.T @ (R @ f_contact[c])
    assert np.allclose(tau, expected, atol=1e-8)


@pytest.mark.parametrize("seed", range(3))
def test_joint_inertia_matrix_against_pinocchio_crba(model, twin, seed):
    """Fixed-base joint inertia = the leg-joint block of Pinocchio's floating-base mass matrix."""
    rng = np.random.default_rng(400 + seed)
    state = random_state(model, rng)
    q = twin.configure(state)
    M_pin = pin.crba(twin.pm, twin.pd, q)
    M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
    M = model.joint_inertia_matrix(model.compute(state))
    assert np.allclose(M, M_pin[np.ix_(twin.leg_v, twin.leg_v)], atol=TOL)
    assert np.allclose(M, M.T, atol=0.0)
    assert np.linalg.eigvalsh(M).min() > 0.0


@pytest.mark.parametrize("seed", range(3))
def test_centroidal_momentum_matrix_against_pinocchio(model, twin, seed):
    """A_G = the joint columns of Pinocchio's centroidal map (world axes), rotated to C axes."""
    rng = np.random.default_rng(500 + seed)
    state = random_state(model, rng)
    twin.configure(state)
    data = model.compute(state)
    R = data.rotation_world_base
    Ag = twin.pd.Ag[:, twin.leg_v]
    expected = np.vstack([R.T @ Ag[:3], R.T @ Ag[3:]])
    assert np.allclose(model.centroidal_momentum_matrix(data), expected, atol=TOL)


@pytest.mark.parametrize("seed", range(2))
def test_link_point_jacobian_against_pinocchio(model, twin, seed):
    rng = np.random.default_rng(600 + seed)
    state = random_state(model, rng)
    twin.configure(state)
    data = model.compute(state)
    R = data.rotation_world_base
    point = np.array([0.01, -0.02, 0.03])
    offset_world = twin.frame("foot2").rotation @ point
    expected = R.T @ twin.point_jacobian("foot2", offset_world)
    assert np.allclose(model.link_point_jacobian(data, "foot2", point), expected, atol=TOL)
    with pytest.raises(spidar.ModelError, match="no link 'nope'"):
        model.link_point_jacobian(data, "nope")


def test_point_symmetric_pose_gives_point_symmetric_Q(model):
    """Legs k and k+2 are opposite: rotating the robot by 180 deg about z maps one to the other."""
    state = model.neutral_state()
    rng = np.random.default_rng(7)
    half_q = rng.uniform(-0.5, 0.5, model.num_joints // 2)
    half_phi = rng.uniform(-0.5, 0.5, model.num_rotors // 2)
    half_theta = rng.uniform(-0.5, 0.5, model.num_rotors // 2)
    state.q = np.concatenate([half_q, half_q])           # legs 3, 4 copy legs 1, 2
    state.phi = np.concatenate([half_phi, half_phi])
    state.theta = np.concatenate([half_theta, half_theta])
    data = model.compute(state)
    n = model.num_rotors // 2
    Rz = np.diag([-1.0, -1.0, 1.0])
    # The torso COM is on the axis, so the CoG stays on the z axis.
    assert np.allclose(data.cog_base[:2], 0.0, atol=1e-9)
    for i in range(n):
        a, b = data.Q[:, i], data.Q[:, i + n]
        assert np.allclose(b[:3], Rz @ a[:3], atol=1e-9)
        assert np.allclose(b[3:], Rz @ a[3:], atol=1e-9)


@pytest.mark.parametrize("path", VARIANTS, ids=lambda p: p.stem)
def test_variants_load_and_agree_with_pinocchio(path):
    model = spidar.RobotModel(str(path))
    twin = PinocchioTwin(path, model)
    state = random_state(model, np.random.default_rng(11))
    twin.configure(state)
    data = model.compute(state)
    R = data.rotation_world_base
    assert model.total_mass == pytest.approx(sum(i.mass for i in twin.pm.inertias), abs=1e-12)
    assert np.allclose(data.cog_world, twin.com, atol=TOL)
    assert np.allclose(R @ data.inertia @ R.T, twin.pd.Ig.inertia, atol=TOL)
    assert np.allclose(R @ data.J_rotor[-3:], twin.point_jacobian(model.rotor_names[-1]), atol=TOL)
    assert model.num_rotors == model.num_joints // 2
    legs = model.num_feet
    assert len(model.inner_rotors) == legs


def test_state_angles_change_in_place_and_as_a_whole(model):
    state = model.neutral_state()
    state.q[1::4] = -0.3                   # the README's example
    state.phi[2] = 0.1
    assert state.q[1] == -0.3 and state.q[5] == -0.3 and state.phi[2] == 0.1
    state.theta = np.full(model.num_rotors, 0.2)
    assert np.all(state.theta == 0.2)
    other = state.copy()
    other.q[0] = 1.0
    assert state.q[0] == 0.0               # a copy does not share its arrays
    bent = model.compute(state).contact_position_world
    straight = model.compute(model.neutral_state()).contact_position_world
    assert not np.allclose(bent, straight)  # the model sees the in-place change
