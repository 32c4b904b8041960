// Each sensor alone (sensors/*.hpp), without a Simulation, against a FakeView
// (tests/cpp/fake_view.hpp): the motion capture's rate, latency, hold and noise; the encoders'
// noise and their reading of a servo law's horn; the gyro's bias, noise and low-pass; and the
// readings of the list, a sensor that is off giving the truth.
#include <gtest/gtest.h>

#include <cmath>

#include "fake_view.hpp"
#include "spidar/sim/effects/dynamixel_servo.hpp"
#include "spidar/sim/sensors/sensors.hpp"
#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

using testing::FakeView;
using testing::spidar_model;

constexpr double kPi = 3.14159265358979323846;

const Eigen::VectorXd& no_thrust() {
  static const Eigen::VectorXd zero = Eigen::VectorXd::Zero(spidar_model().num_rotors());
  return zero;
}

// The true base of step k: moving along x at 1 m/s, turning about z at 1 rad/s.
void move_base(FakeView& view, long long k) {
  view.step_count = k;
  const double t = static_cast<double>(k) * view.step_dt;
  view.truth.p_WB = Eigen::Vector3d(t, 0.0, 1.0);
  view.truth.R_WB = Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()));
  view.truth.v_WB = Eigen::Vector3d::UnitX();
  view.truth.w_B = Eigen::Vector3d::UnitZ();
}

TEST(MotionCapture, HoldsSamplesTakenAtItsRateAndShownAfterItsLatency) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(MotionCapture::make(c, model), nullptr);  // ideal: not built
  c.mocap_rate = 100.0;
  c.mocap_latency = 0.005;  // 5 steps
  auto mocap = MotionCapture::make(c, model);
  ASSERT_NE(mocap, nullptr);
  FakeView view(model);
  move_base(view, 0);
  mocap->reset({model.neutral_state(), no_thrust()}, view);
  SensorReadings out;
  for (long long k = 1; k <= 100; ++k) {
    move_base(view, k);
    mocap->sample(view);
    mocap->read(out);
    // Sampled at steps 10, 20, ... (t = 0.01 s, ...), each showing the pose of 5 steps before.
    const long long shown = k < 10 ? 0 : (k / 10) * 10 - 5;
    EXPECT_NEAR(out.mocap_time, shown * 1e-3, 1e-15) << "step " << k;
    EXPECT_NEAR(out.p_WB.x(), shown * 1e-3, 1e-15) << "step " << k;
  }
}

TEST(MotionCapture, NoiseHasItsStdPerAxisAndRepeatsFromTheSeed) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.mocap_noise = true;
  auto mocap = MotionCapture::make(c, model), again = MotionCapture::make(c, model);
  mocap->restart(5);
  again->restart(5);
  FakeView view(model);
  move_base(view, 0);
  mocap->reset({model.neutral_state(), no_thrust()}, view);
  again->reset({model.neutral_state(), no_thrust()}, view);
  const int n = 20000;
  double p2 = 0.0, r2 = 0.0, v2 = 0.0, w2 = 0.0;
  SensorReadings a, b;
  for (int k = 1; k <= n; ++k) {
    move_base(view, k);
    mocap->sample(view);
    again->sample(view);
    mocap->read(a);
    again->read(b);
    ASSERT_EQ(a.p_WB, b.p_WB);
    const BaseSample truth = view.base();
    p2 += (a.p_WB - truth.p_WB).squaredNorm();
    r2 += std::pow(Eigen::AngleAxisd(truth.R_WB.conjugate() * a.R_WB).angle(), 2);
    v2 += (a.v_WB - truth.v_WB).squaredNorm();
    w2 += (a.w_B - truth.w_B).squaredNorm();
  }
  // Three axes each: the mean squared error is 3 std^2 (the rotation's angle too).
  EXPECT_NEAR(std::sqrt(p2 / (3 * n)), c.mocap_position_noise_std, 0.02 * c.mocap_position_noise_std);
  EXPECT_NEAR(std::sqrt(r2 / (3 * n)), c.mocap_rotation_noise_std, 0.02 * c.mocap_rotation_noise_std);
  EXPECT_NEAR(std::sqrt(v2 / (3 * n)), c.mocap_linear_velocity_noise_std, 0.02 * c.mocap_linear_velocity_noise_std);
  EXPECT_NEAR(std::sqrt(w2 / (3 * n)), c.mocap_angular_velocity_noise_std,
              0.02 * c.mocap_angular_velocity_noise_std);
}

TEST(MotionCapture, RateAboveThePhysicsIsRefused) {
  SimulationConfig c;
  c.mocap_rate = 2000.0;
  try {
    c.validate("sim.");
    FAIL() << "accepted";
  } catch (const ModelError& e) {
    EXPECT_STREQ(e.what(), "sim.mocap_rate = 2000 Hz must be at most the physics rate 1 / dt = 1000 Hz (0: every step)");
  }
  c.mocap_rate = 1000.0;
  EXPECT_NO_THROW(c.validate());
}

TEST(Encoders, AddTheirNoiseToTheJointsEveryStep) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(Encoders::make(c, model), nullptr);
  c.encoder_noise = true;
  auto encoders = Encoders::make(c, model);
  encoders->restart(2);
  FakeView view(model);
  RobotState s0 = model.neutral_state();
  s0.q.setConstant(0.1);
  encoders->reset({s0, no_thrust()}, view);
  SensorReadings out;
  encoders->read(out);
  EXPECT_EQ(out.q, s0.q);  // the reset state, noise-free
  EXPECT_EQ(out.q_dot.norm(), 0.0);
  view.q.setConstant(0.2);
  view.q_dot.setConstant(-1.0);
  const int n = 4000, nj = model.num_joints(), nr = model.num_rotors();
  double e2 = 0.0, v2 = 0.0;
  for (int k = 0; k < n; ++k) {
    encoders->sample(view);
    encoders->read(out);
    e2 += (out.q.array() - 0.2).square().sum() + (out.phi.array() - 0.2).square().sum() +
          (out.theta.array() - 0.2).square().sum();
    v2 += (out.q_dot.array() + 1.0).square().sum() + (out.theta_dot.array() + 1.0).square().sum() +
          (out.phi_dot.array() + 1.0).square().sum();
  }
  const double m = static_cast<double>(n) * (nj + 2 * nr);
  EXPECT_NEAR(std::sqrt(e2 / m), c.encoder_noise_std, 0.02 * c.encoder_noise_std);
  EXPECT_NEAR(std::sqrt(v2 / m), c.encoder_velocity_noise_std, 0.02 * c.encoder_velocity_noise_std);
}

TEST(Encoders, ReadTheServoLawsHornWithTheServoModel) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.servo_model = true;  // encoders then read the servos, without noise
  auto encoders = Encoders::make(c, model);
  ASSERT_NE(encoders, nullptr);
  auto servos = DynamixelServos::make(c, model);
  FakeView view(model);
  view.law = servos.get();
  const RobotState s0 = model.neutral_state();
  servos->reset({s0, no_thrust()}, view);
  encoders->reset({s0, no_thrust()}, view);
  // The servo of leg joint 1 pushed off its goal: its horn moves, the encoder follows it.
  double setpoint = 0.0;
  servos->servo_torque({1, 0.0, 0.01, 0.3, 0.0, 1.0, 1.0, 1.0, 1.0, 1e-3}, setpoint);
  view.q[1] = 0.01;
  view.q_dot[1] = 0.3;
  encoders->sample(view);
  SensorReadings out;
  encoders->read(out);
  EXPECT_EQ(out.q[1], servos->servo(1).encoder_angle());
  EXPECT_EQ(out.q_dot[1], servos->servo(1).encoder_rate(0.3));
  EXPECT_NE(out.q[1], 0.01);  // the horn, not the joint
}

TEST(ImuGyro, BiasFromTheSeedAndFirstOrderLowPass) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(ImuGyro::make(c, model), nullptr);
  c.imu_gyro = true;
  c.imu_gyro_noise_density = 0.0;  // the filter alone
  c.imu_gyro_bias_std = 0.01;
  c.seed = 9;
  auto gyro = ImuGyro::make(c, model);
  NormalStream unit;
  unit.restart(9, ImuGyro::kBiasStream);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(gyro->bias()[i], 0.01 * unit());
  FakeView view(model);
  gyro->reset({model.neutral_state(), no_thrust()}, view);
  SensorReadings out;
  out.p_WB = Eigen::Vector3d(1, 2, 3);
  gyro->read(out);
  EXPECT_EQ(out.w_B, gyro->bias());             // the reset rate (0) plus the bias
  EXPECT_EQ(out.p_WB, Eigen::Vector3d(1, 2, 3));  // only the rate is the gyro's
  // A step of the true rate: w_k = w + bias - (1 - alpha)^k w, alpha = 1 - exp(-2 pi f dt).
  view.truth.w_B = Eigen::Vector3d(0.0, 0.0, 1.0);
  const double a = 1.0 - std::exp(-2.0 * kPi * c.imu_gyro_bandwidth * c.dt);
  for (int k = 1; k <= 20; ++k) {
    gyro->sample(view);
    gyro->read(out);
    EXPECT_NEAR(out.w_B.z(), 1.0 + gyro->bias().z() - std::pow(1.0 - a, k), 1e-12) << "step " << k;
  }
}

TEST(ImuGyro, WhiteNoiseOfItsDensityAtThePhysicsRate) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.imu_gyro = true;
  c.imu_gyro_bandwidth = 0.0;  // no low-pass: the sampled noise itself
  auto gyro = ImuGyro::make(c, model);
  gyro->restart(1);
  FakeView view(model);
  gyro->reset({model.neutral_state(), no_thrust()}, view);
  const int n = 20000;
  double e2 = 0.0;
  SensorReadings out;
  for (int k = 0; k < n; ++k) {
    gyro->sample(view);
    gyro->read(out);
    e2 += out.w_B.squaredNorm();
  }
  const double expected = c.imu_gyro_noise_density * std::sqrt(0.5 / c.dt);
  EXPECT_NEAR(std::sqrt(e2 / (3 * n)), expected, 0.02 * expected);
}

TEST(Sensors, OffGiveTheTruthAndTheGyroReplacesOnlyTheRate) {
  const RobotModel& model = spidar_model();
  FakeView view(model);
  move_base(view, 123);
  view.q.setLinSpaced(view.q.size(), -0.5, 0.5);
  view.q_dot.setConstant(0.25);
  // Nothing on: the readings are the true state at read time.
  ComponentSet none = Sensors::build(SimulationConfig(), model);
  EXPECT_TRUE(none.owned.empty());
  SensorReadings out;
  Sensors::read(none, view, out);
  EXPECT_EQ(out.mocap_time, 0.123);
  EXPECT_EQ(out.p_WB, view.truth.p_WB);
  EXPECT_EQ(out.w_B, view.truth.w_B);
  const int nj = model.num_joints(), nr = model.num_rotors();
  EXPECT_EQ(out.q, view.q.head(nj));
  EXPECT_EQ(out.phi, view.q.segment(nj, nr));
  EXPECT_EQ(out.theta, view.q.tail(nr));
  EXPECT_EQ(out.theta_dot, view.q_dot.tail(nr));
  // The gyro on: its rate, the rest still the truth.
  SimulationConfig c;
  c.imu_gyro = true;
  c.imu_gyro_noise_density = 0.0;
  ComponentSet gyro = Sensors::build(c, model);
  for (Component* s : gyro.reset) s->reset({model.neutral_state(), no_thrust()}, view);
  view.truth.w_B = Eigen::Vector3d(0.5, 0.0, 0.0);
  Sensors::read(gyro, view, out);
  EXPECT_EQ(out.w_B, Eigen::Vector3d(0.0, 0.0, 1.0));  // the rate at its reset, not the truth now
  EXPECT_EQ(out.p_WB, view.truth.p_WB);
  // With the motion capture on too, the gyro's rate still wins (it reads after).
  c.mocap_rate = 100.0;
  ComponentSet both = Sensors::build(c, model);
  for (Component* s : both.reset) s->reset({model.neutral_state(), no_thrust()}, view);
  view.truth.w_B = Eigen::Vector3d(0.0, 0.7, 0.0);
  Sensors::read(both, view, out);
  EXPECT_EQ(out.w_B, Eigen::Vector3d(0.5, 0.0, 0.0));
}

TEST(Sensors, ReadingsNameTheirFieldsAsPythonDoes) {
  std::vector<std::string> names;
  SensorReadings::fields([&](auto, const Field& f) { names.push_back(f.name); });
  // The motion capture's and the encoders' first, in the list's order (a new sensor's after them).
  const std::vector<std::string> first = {"mocap_time", "base_position", "base_orientation", "base_velocity",
                                          "base_angular_velocity", "q", "q_dot", "phi", "phi_dot", "theta",
                                          "theta_dot"};
  ASSERT_GE(names.size(), first.size());
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + first.size()), first);
}

}  // namespace
}  // namespace spidar
