// Bullet simulation against the model: free fall, forward kinematics, static standing held
// by eq 18's torques, hover with the model's thrusts, servo speed limits, reproducibility,
// contact readout, external wrenches and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "spidar/model/robot_model.hpp"
#include "spidar/sim/simulation.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;
using testing::spidar_model;

// Tolerances, in one place.
constexpr double kFkTol = 1e-9;          // m and rad: FK of the simulator vs the model
constexpr double kStandDrift = 1e-3;     // m over 5 s: a static pose held by the predicted torques must not move
constexpr double kHoverDrift = 1e-2;     // m over 2 s
constexpr double kFreeFallTol = 1e-9;    // m: CoG height vs the discrete-time parabola

// Standing pose of the authors' model: inner pitch -0.3, knee pitch +1.5, the rest 0; gimbal
// pitch levels every rotor (thrust along +z) unless `level` is false.
RobotState standing_state(const RobotModel& model, bool level = true) {
  RobotState s = model.neutral_state();
  s.q = standing_joint_angles(model);
  if (level) {
    // Link i's absolute pitch is the sum of the pitches from the hip; the gimbal undoes it.
    for (int r = 0; r < model.num_rotors(); ++r) {
      const int i = r + 1;
      s.theta[r] = (i % 2 == 1) ? 0.3 : -1.2;
    }
  }
  s.p_WB.z() = base_height_on_ground(model, s);
  return s;
}

RobotState random_airborne_state(const RobotModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotState s = model.neutral_state();
  for (int i = 0; i < s.q.size(); ++i) s.q[i] = 1.5 * u(rng);
  for (int i = 0; i < s.phi.size(); ++i) s.phi[i] = 3.0 * u(rng), s.theta[i] = 1.5 * u(rng);
  s.p_WB = Eigen::Vector3d(u(rng), u(rng), 3.0 + u(rng));
  s.R_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  return s;
}

double rotation_angle(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

// The static problem of a stance: thrusts lambda (gimbals as in the state) and contact
// forces f_c (C axes) that balance gravity (6 equations) with a chosen total foot load,
// minimising |tau_q|^2 of eq 18 plus a small weight on the friction forces, with every
// lambda in [lo, hi]. An equality-constrained least-squares problem solved through its KKT
// system, with thrusts outside the bounds fixed at the bound and the problem solved again.
struct Stance {
  Eigen::VectorXd lambda;           // N_r
  Eigen::Matrix3Xd rotor_forces;    // 3 x N_r, C axes
  Eigen::Matrix3Xd contact_forces;  // 3 x N_c, C axes
  Eigen::VectorXd tau;              // N_J, eq 18
};

Stance solve_stance(const RobotModel& model, const ModelData& data, double foot_load, double lo,
                    double hi) {
  const int nr = model.num_rotors(), nc = model.num_feet(), nj = model.num_joints();
  const int n = nr + 3 * nc;
  // tau = a + B x with x = [lambda; f_c].
  Eigen::MatrixXd B(nj, n);
  for (int r = 0; r < nr; ++r)
    B.col(r) = -data.J_rotor.middleRows<3>(3 * r).transpose() * data.thrust_direction.col(r);
  B.rightCols(3 * nc) = -data.J_contact.transpose();
  const Eigen::VectorXd a = -data.gravity_torque;
  Eigen::MatrixXd H = B.transpose() * B;
  for (int c = 0; c < nc; ++c) {
    H(nr + 3 * c, nr + 3 * c) += 1e-3;
    H(nr + 3 * c + 1, nr + 3 * c + 1) += 1e-3;
  }
  std::vector<double> fixed(nr, std::nan(""));
  Eigen::VectorXd x;
  for (int pass = 0; pass <= nr; ++pass) {
    // Wrench balance about the CoG, the foot load, and the thrusts fixed at a bound.
    const int nfix = static_cast<int>(std::count_if(fixed.begin(), fixed.end(), [](double v) { return !std::isnan(v); }));
    const int m = 7 + nfix;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, n);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
    for (int r = 0; r < nr; ++r) A.block<6, 1>(0, r) = data.Q.col(r);
    for (int c = 0; c < nc; ++c) {
      A.block<3, 3>(0, nr + 3 * c).setIdentity();
      A.block<3, 3>(3, nr + 3 * c) = skew(data.contact_position.col(c));
      A(6, nr + 3 * c + 2) = 1.0;
    }
    b.head<3>() = -model.total_mass() * data.gravity;
    b[6] = foot_load;
    for (int r = 0, row = 7; r < nr; ++r) {
      if (std::isnan(fixed[r])) continue;
      A(row, r) = 1.0;
      b[row++] = fixed[r];
    }
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
    K.topLeftCorner(n, n) = H;
    K.topRightCorner(n, m) = A.transpose();
    K.bottomLeftCorner(m, n) = A;
    Eigen::VectorXd rhs(n + m);
    rhs.head(n) = -B.transpose() * a;
    rhs.tail(m) = b;
    x = K.fullPivLu().solve(rhs).head(n);
    bool changed = false;
    for (int r = 0; r < nr; ++r) {
      if (!std::isnan(fixed[r])) continue;
      if (x[r] < lo - 1e-9) fixed[r] = lo, changed = true;
      if (x[r] > hi + 1e-9) fixed[r] = hi, changed = true;
    }
    if (!changed) break;
  }

  Stance s;
  s.lambda = x.head(nr);
  s.rotor_forces.resize(3, nr);
  for (int r = 0; r < nr; ++r) s.rotor_forces.col(r) = s.lambda[r] * data.thrust_direction.col(r);
  s.contact_forces = Eigen::Map<const Eigen::Matrix3Xd>(x.data() + nr, 3, nc);
  s.tau = static_joint_torques(data, s.rotor_forces, s.contact_forces);
  return s;
}

TEST(Simulation, BuildsMergedMultibody) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  EXPECT_EQ(sim.num_bullet_links(), 32);
  EXPECT_NEAR(sim.total_mass(), model.total_mass(), 1e-12);
  // Built standing on its feet at rest.
  const SimulationState s = sim.state();
  EXPECT_EQ(s.q.size(), model.num_joints());
  EXPECT_EQ(s.phi.size(), model.num_rotors());
  EXPECT_EQ(s.theta_dot.size(), model.num_rotors());
  EXPECT_DOUBLE_EQ(sim.time(), 0.0);
}

TEST(Simulation, FreeFallFollowsGravity) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  RobotState s0 = model.neutral_state();
  s0.p_WB.z() = 3.0;
  sim.reset(s0);
  ModelData data(model);
  update(model, s0, data);
  const Eigen::Vector3d c0 = data.p_WC;
  const double dt = sim.dt();
  for (int n = 1; n <= 500; ++n) {
    sim.step();
    update(model, sim.state().robot_state(), data);
    // Semi-implicit Euler: z_n = z_0 - g dt^2 n (n + 1) / 2, i.e. 1/2 g t^2 + 1/2 g t dt.
    const double t = n * dt;
    const double drop = 0.5 * kGravity * dt * dt * n * (n + 1);
    ASSERT_NEAR(data.p_WC.z(), c0.z() - drop, kFreeFallTol) << "t = " << t;
    ASSERT_NEAR(c0.z() - data.p_WC.z(), 0.5 * kGravity * t * t, 0.5 * kGravity * t * dt + kFreeFallTol);
    ASSERT_LT((data.p_WC.head<2>() - c0.head<2>()).norm(), kFreeFallTol);
  }
  EXPECT_LT(sim.state().v_WB.z(), -4.8);  // 0.5 s of g
}

TEST(Simulation, LinkPosesEqualModelForwardKinematics) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  ModelData data(model);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const RobotState s = random_airborne_state(model, rng);
    sim.reset(s);
    update(model, s, data);
    const auto poses = sim.link_poses();
    ASSERT_EQ(static_cast<int>(poses.size()), model.num_links());
    for (int l = 0; l < model.num_links(); ++l) {
      const std::string& name = model.description().links[l].name;
      EXPECT_LT((poses[l].translation() - data.X_WL(l).translation()).norm(), kFkTol) << name;
      EXPECT_LT(rotation_angle(poses[l].linear(), data.X_WL(l).linear()), kFkTol) << name;
    }
    // The state read back is the state set.
    const SimulationState back = sim.state();
    EXPECT_LT((back.p_WB - s.p_WB).norm(), kFkTol);
    EXPECT_LT(back.R_WB.angularDistance(s.R_WB), kFkTol);
    EXPECT_LT((back.q - s.q).norm(), kFkTol);
    EXPECT_LT((back.phi - s.phi).norm(), kFkTol);
    EXPECT_LT((back.theta - s.theta).norm(), kFkTol);
    EXPECT_LT(back.v_WB.norm() + back.w_B.norm() + back.q_dot.norm(), kFkTol);
  }
  // And after moving: step a falling random configuration, compare again.
  sim.step(200);
  const SimulationState moved = sim.state();
  update(model, moved.robot_state(), data);
  const auto poses = sim.link_poses();
  for (int l = 0; l < model.num_links(); ++l) {
    EXPECT_LT((poses[l].translation() - data.X_WL(l).translation()).norm(), kFkTol);
    EXPECT_LT(rotation_angle(poses[l].linear(), data.X_WL(l).linear()), kFkTol);
  }
}

TEST(Simulation, StandingPoseHeldByStaticTorquesStaysStill) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  const RobotState s0 = standing_state(model);
  ModelData data(model);
  update(model, s0, data);
  // A quarter of the weight on the feet, the rest on the (levelled) rotors.
  const double weight = model.total_mass() * kGravity;
  const Stance st = solve_stance(model, data, 0.25 * weight, 2.0, 40.0);
  const Eigen::VectorXd tau_max = model.joint_max_torque();
  ASSERT_TRUE((st.lambda.array() >= 0.0).all() && (st.lambda.array() <= model.max_thrust().array()).all())
      << st.lambda.transpose();
  ASSERT_TRUE((st.tau.cwiseAbs().array() < tau_max.array()).all()) << st.tau.transpose();
  for (int c = 0; c < model.num_feet(); ++c) {
    const Eigen::Vector3d f = st.contact_forces.col(c);
    ASSERT_GT(f.z(), 0.0);
    ASSERT_LT(f.head<2>().norm(), 0.8 * f.z()) << "foot " << c << " needs more friction";
  }

  sim.reset(s0);
  sim.set_thrusts(st.lambda);
  sim.set_joint_feedforward(st.tau);
  sim.step(5000);  // 5 s
  const SimulationState s = sim.state();
  EXPECT_LT((s.p_WB - s0.p_WB).norm(), kStandDrift) << (s.p_WB - s0.p_WB).transpose();
  EXPECT_LT(s.R_WB.angularDistance(s0.R_WB), kStandDrift);
  // The servos end up applying the predicted torques.
  EXPECT_LT((sim.applied_joint_torques() - st.tau).cwiseAbs().maxCoeff(), 0.01);

  // Contact readout: the feet carry what the rotors do not (weight balance, W = C axes here).
  const FootContacts fc = sim.foot_contacts();
  for (int c = 0; c < model.num_feet(); ++c) EXPECT_TRUE(fc.in_contact[c]) << "foot " << c;
  EXPECT_NEAR(fc.normal.sum(), 0.25 * weight, 0.01 * weight);
  EXPECT_LT(fc.other_force_W.norm(), 1e-9);
  EXPECT_LT((fc.force_W.rowwise().sum() - st.contact_forces.rowwise().sum()).norm(), 0.01 * weight);
  for (int c = 0; c < model.num_feet(); ++c)
    EXPECT_NEAR(fc.point_W(2, c), 0.0, 1e-3) << "contact point of foot " << c << " on the ground";
}

TEST(Simulation, ServosDampAStandingRobotWithoutFeedForward) {
  // Three quarters of the weight on the rotors, the rest on the feet, no feed-forward: the
  // legs sag onto their PD springs and must come to rest (the heavy joints' damping).
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  const RobotState s0 = standing_state(model);
  const double weight = model.total_mass() * kGravity;
  sim.reset(s0);
  sim.set_thrusts(Eigen::VectorXd::Constant(model.num_rotors(), 0.75 * weight / model.num_rotors()));
  sim.step(1500);
  const SimulationState s = sim.state();
  EXPECT_LT(s.v_WB.norm(), 1e-4);
  EXPECT_LT(s.q_dot.norm(), 1e-3);
  EXPECT_NEAR(sim.foot_contacts().normal.sum(), 0.25 * weight, 0.01 * weight);
  // The caps only lower gains, and only where the effective inertia is small.
  const Eigen::VectorXd kd = sim.effective_kd_joints();
  EXPECT_LE(kd.maxCoeff(), sim.config().joint_gains.kd);
  EXPECT_GT(kd.minCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(sim.effective_kd_joints()[1], sim.config().joint_gains.kd);  // a hip pitch
}

TEST(Simulation, HoverWithModelThrustsDriftsLittle) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  RobotState s0 = model.neutral_state();  // extended, every u_i = +z
  s0.p_WB.z() = 1.5;
  ModelData data(model);
  update(model, s0, data);
  const int nr = model.num_rotors();
  const double lambda = model.total_mass() * kGravity / nr;
  Eigen::Matrix3Xd f = data.thrust_direction * lambda;
  ASSERT_LT((data.Q * Eigen::VectorXd::Constant(nr, lambda) +
             (Eigen::VectorXd(6) << model.total_mass() * data.gravity, Eigen::Vector3d::Zero()).finished())
                .norm(),
            1e-9);
  const Eigen::VectorXd tau = static_joint_torques(data, f, Eigen::Matrix3Xd::Zero(3, model.num_feet()));

  sim.reset(s0);
  sim.set_thrusts(Eigen::VectorXd::Constant(nr, lambda));
  sim.set_joint_feedforward(tau);
  sim.step(2000);  // 2 s
  const SimulationState s = sim.state();
  EXPECT_LT((s.p_WB - s0.p_WB).norm(), kHoverDrift) << (s.p_WB - s0.p_WB).transpose();
  EXPECT_LT(s.R_WB.angularDistance(s0.R_WB), kHoverDrift);
  EXPECT_LT((sim.applied_thrusts().array() - lambda).abs().maxCoeff(), 1e-12);
}

TEST(Simulation, RotorLagAndSpunUpReset) {
  const RobotModel& model = spidar_model();
  SimulationConfig cfg;
  cfg.rotor_lag = true;
  Simulation sim(model, cfg);
  RobotState s0 = model.neutral_state();
  s0.p_WB.z() = 3.0;
  const int nr = model.num_rotors();
  const double tc = model.description().rotors[0].time_constant;
  const Eigen::VectorXd hover = Eigen::VectorXd::Constant(nr, model.total_mass() * kGravity / nr);
  // From rest: one time constant after a step command the thrust is at 1 - 1/e.
  sim.reset(s0);
  sim.set_thrusts(hover);
  sim.step(static_cast<int>(std::lround(tc / sim.dt())));
  EXPECT_NEAR(sim.applied_thrusts()[0] / hover[0], 1.0 - std::exp(-1.0), 1e-9);
  // Spun up at reset: hovering from the first step.
  sim.reset(s0, hover);
  sim.step();
  EXPECT_EQ(sim.applied_thrusts(), hover);
  EXPECT_THROW(sim.reset(s0, Eigen::VectorXd::Zero(2)), ModelError);
}

TEST(Simulation, ServoIsNoFasterThanItsSpeedLimit) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  // The standing angles, high in the air: in free fall gravity loads no joint.
  RobotState s0 = standing_state(model);
  s0.p_WB.z() = 5.0;
  const int knee_yaw = 2;  // joint2_yaw
  ASSERT_EQ(model.joint_names()[knee_yaw], "joint2_yaw");
  const double v_joint = model.joint_max_velocity()[knee_yaw];
  const double v_gimbal = model.description().joints[model.description().rotors[0].pitch_joint].velocity;
  const double dq = 0.15, dtheta = 0.8;

  sim.reset(s0);
  Eigen::VectorXd q = s0.q, theta = s0.theta;
  q[knee_yaw] += dq;
  theta[0] += dtheta;
  sim.set_joint_targets(q);
  sim.set_gimbal_targets(s0.phi, theta);
  double t_joint = -1.0, t_gimbal = -1.0, max_rate_joint = 0.0, max_rate_gimbal = 0.0;
  double previous_setpoint = s0.q[knee_yaw];
  for (int n = 1; n <= 900; ++n) {
    sim.step();
    const SimulationState s = sim.state();
    const double t = sim.time();
    // The setpoint moves at the speed limit, then stops at the target.
    const double setpoint = sim.joint_setpoints()[knee_yaw];
    ASSERT_NEAR(setpoint - previous_setpoint, std::min(v_joint * sim.dt(), q[knee_yaw] - previous_setpoint), 1e-12);
    previous_setpoint = setpoint;
    // The joint is never ahead of it by more than a little (the PD's overshoot).
    ASSERT_LE(s.q[knee_yaw], setpoint + 0.02 * dq) << "t = " << t;
    ASSERT_LE(s.theta[0], sim.gimbal_pitch_setpoints()[0] + 0.02 * dtheta) << "t = " << t;
    max_rate_joint = std::max(max_rate_joint, std::abs(s.q_dot[knee_yaw]));
    max_rate_gimbal = std::max(max_rate_gimbal, std::abs(s.theta_dot[0]));
    if (t_joint < 0 && std::abs(s.q[knee_yaw] - q[knee_yaw]) < 0.01 * dq) t_joint = t;
    if (t_gimbal < 0 && std::abs(s.theta[0] - theta[0]) < 0.01 * dtheta) t_gimbal = t;
  }
  // Reached (within 1 %), but not before distance / speed limit; the PD with velocity
  // feed-forward overshoots the setpoint's rate a little at the start of the move.
  ASSERT_GT(t_joint, 0.0);
  ASSERT_GT(t_gimbal, 0.0);
  EXPECT_GE(t_joint, 0.97 * dq / v_joint);
  EXPECT_GE(t_gimbal, 0.97 * dtheta / v_gimbal);
  EXPECT_LE(t_joint, dq / v_joint + 0.3);
  EXPECT_LE(t_gimbal, dtheta / v_gimbal + 0.3);
  EXPECT_LE(max_rate_joint, 1.25 * v_joint);
  EXPECT_LE(max_rate_gimbal, 1.25 * v_gimbal);
}

// A run with every noise source on; returns the final state and sensor readings.
struct NoisyRun {
  SimulationState state;
  SensorReadings sensors;
};

NoisyRun noisy_run(const RobotModel& model, std::uint64_t seed, Simulation* reuse = nullptr) {
  SimulationConfig cfg = SimulationConfig::realistic();
  cfg.seed = seed;
  cfg.mocap_latency = 0.005;
  std::unique_ptr<Simulation> own;
  if (!reuse) own = std::make_unique<Simulation>(model, cfg);
  Simulation& sim = reuse ? *reuse : *own;
  if (reuse) sim.set_seed(seed);
  const RobotState s0 = standing_state(model);
  sim.reset(s0);
  sim.set_thrusts(Eigen::VectorXd::Constant(model.num_rotors(), 15.0));
  sim.step(300);
  return {sim.state(), sim.sensors()};
}

bool identical(const NoisyRun& a, const NoisyRun& b) {
  return a.state.p_WB == b.state.p_WB && a.state.R_WB.coeffs() == b.state.R_WB.coeffs() &&
         a.state.q == b.state.q && a.state.q_dot == b.state.q_dot && a.state.theta == b.state.theta &&
         a.sensors.p_WB == b.sensors.p_WB && a.sensors.q == b.sensors.q &&
         a.sensors.R_WB.coeffs() == b.sensors.R_WB.coeffs();
}

TEST(Simulation, SameSeedSameTrajectoryBitForBit) {
  const RobotModel& model = spidar_model();
  const NoisyRun a = noisy_run(model, 7), b = noisy_run(model, 7), c = noisy_run(model, 8);
  EXPECT_TRUE(identical(a, b));
  EXPECT_FALSE(identical(a, c));
  EXPECT_NE(a.state.p_WB, c.state.p_WB);  // rotor noise moves the robot itself
  // A reset simulation, re-seeded, repeats a fresh one exactly.
  SimulationConfig cfg = SimulationConfig::realistic();
  cfg.mocap_latency = 0.005;
  Simulation sim(model, cfg);
  sim.step(50);
  const NoisyRun d = noisy_run(model, 7, &sim);
  EXPECT_TRUE(identical(a, d));
}

TEST(Simulation, MocapHoldsSamplesAtItsRateWithLatency) {
  const RobotModel& model = spidar_model();
  SimulationConfig cfg;
  cfg.mocap_rate = 100.0;
  cfg.mocap_latency = 0.02;
  Simulation sim(model, cfg);
  RobotState s0 = model.neutral_state();
  s0.p_WB.z() = 3.0;
  sim.reset(s0);  // falling: the true height changes every step
  sim.step(55);
  const SensorReadings r = sim.sensors();
  // Last sample at t = 0.05 s shows the state of t = 0.03 s.
  EXPECT_NEAR(r.mocap_time, 0.03, 1e-12);
  sim.step(4);  // t = 0.059: still held
  EXPECT_EQ(sim.sensors().p_WB, r.p_WB);
  sim.step(1);  // t = 0.06: new sample
  EXPECT_NEAR(sim.sensors().mocap_time, 0.04, 1e-12);
  EXPECT_LT(sim.sensors().p_WB.z(), r.p_WB.z());
}

TEST(Simulation, ExternalForceAtTheCogAcceleratesTheHoveringRobot) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  RobotState s0 = model.neutral_state();
  s0.p_WB.z() = 1.5;
  ModelData data(model);
  update(model, s0, data);
  const int nr = model.num_rotors();
  const double lambda = model.total_mass() * kGravity / nr;
  const Eigen::VectorXd tau = static_joint_torques(data, data.thrust_direction * lambda,
                                                   Eigen::Matrix3Xd::Zero(3, model.num_feet()));
  const Eigen::Vector3d c0 = data.p_WC;
  sim.reset(s0);
  sim.set_thrusts(Eigen::VectorXd::Constant(nr, lambda));
  sim.set_joint_feedforward(tau);
  // 10 N along x at the CoG, applied on the base (the point is fixed on the base link).
  const double force = 10.0;
  sim.set_external_wrench("baselink", Eigen::Vector3d(force, 0, 0), Eigen::Vector3d::Zero(), data.p_BC);
  const int n = 500;
  sim.step(n);
  update(model, sim.state().robot_state(), data);
  const double dt = sim.dt();
  const double x = 0.5 * force / model.total_mass() * dt * dt * n * (n + 1);
  // (Not exact: the legs flex a little and tilt their thrusts.)
  EXPECT_NEAR(data.p_WC.x() - c0.x(), x, 1e-2 * x);
  EXPECT_LT((data.p_WC.tail<2>() - c0.tail<2>()).norm(), 1e-2 * x);
  EXPECT_LT(sim.state().R_WB.angularDistance(s0.R_WB), 1e-3);

  // A pure torque about z on the base turns the robot but leaves the CoG where it is.
  sim.reset(s0);
  sim.set_thrusts(Eigen::VectorXd::Constant(nr, lambda));
  sim.set_joint_feedforward(tau);
  sim.set_external_wrench("baselink", Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.0));
  sim.step(n);
  const double yaw_rate = n * dt * 1.0 / data.inertia(2, 2);  // tau t / I_zz, legs nearly rigid
  update(model, sim.state().robot_state(), data);
  EXPECT_LT((data.p_WC - c0).norm(), 1e-4);
  EXPECT_NEAR(sim.state().w_B.z(), yaw_rate, 0.1 * yaw_rate);
  sim.clear_external_wrenches();
  EXPECT_THROW(sim.set_external_wrench("no_such_link", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()),
               ModelError);
}

TEST(Simulation, BadInputIsRejectedWithTheFieldName) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  Eigen::VectorXd thrust = Eigen::VectorXd::Zero(model.num_rotors());
  thrust[3] = std::nan("");
  try {
    sim.set_thrusts(thrust);
    FAIL() << "NaN thrust accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("thrust[3]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sim.set_joint_targets(Eigen::VectorXd::Zero(3)), ModelError);
  EXPECT_THROW(sim.set_gimbal_targets(Eigen::VectorXd::Zero(model.num_rotors()),
                                      Eigen::VectorXd::Constant(model.num_rotors(), INFINITY)),
               ModelError);
  EXPECT_THROW(sim.step(-1), ModelError);
  try {
    sim.link_pose("leg9");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("leg9"), std::string::npos);
  }
  SimulationConfig cfg;
  cfg.dt = 0.0;
  try {
    Simulation bad(model, cfg);
    FAIL() << "dt = 0 accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("dt"), std::string::npos) << e.what();
  }
  RobotState out_of_range = model.neutral_state();
  out_of_range.q[0] = 2.0;
  EXPECT_THROW(sim.reset(out_of_range), ModelError);
}

TEST(Simulation, DivergenceStopsWithTimeAndBody) {
  const RobotModel& model = spidar_model();
  Simulation sim(model);
  RobotState s0 = model.neutral_state();
  s0.p_WB.z() = 3.0;
  sim.reset(s0);
  // An absurd torque about the vectoring-pitch axis spins gimbal1_pitch beyond any servo.
  const Eigen::Vector3d axis_W = sim.link_pose("thrust1").linear().col(1);
  sim.set_external_wrench("thrust1", Eigen::Vector3d::Zero(), 1e3 * axis_W);
  try {
    sim.step(1000);
    FAIL() << "no divergence detected";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("t = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("gimbal1_pitch"), std::string::npos) << msg;
  }
  EXPECT_THROW(sim.step(), SimulationError);  // until reset
  sim.reset(s0);
  EXPECT_NO_THROW(sim.step());
}

}  // namespace
}  // namespace spidar
