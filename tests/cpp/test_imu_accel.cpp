// The flight board's accelerometer (sensors/imu_accel.hpp): alone against a FakeView (rest,
// constant acceleration, its noise and bias, its low-pass), and in a whole simulation
// (standing: +g along the base's z; falling freely: about zero).
#include <gtest/gtest.h>

#include <cmath>

#include "fake_view.hpp"
#include "spidar/sim/sensors/sensors.hpp"
#include "spidar/sim/simulation.hpp"
#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

using testing::FakeView;
using testing::spidar_model;

ImuAccelSettings quiet() {
  ImuAccelSettings s;
  s.imu_accel = true;
  s.imu_accel_noise_density = 0.0;
  return s;
}

Eigen::Vector3d reading(const ImuAccel& accel) {
  SensorReadings r;
  accel.read(r);
  return r.f_B;
}

TEST(ImuAccel, ReadsTheSpecificForceInBodyAxes) {
  FakeView view(spidar_model());
  const Eigen::VectorXd thrust = Eigen::VectorXd::Zero(spidar_model().num_rotors());
  const RobotState state = spidar_model().neutral_state();
  ImuAccel accel(quiet(), view.step_dt, 0);
  // At rest, level: +g along z (the floor's push, what an accelerometer at rest reads).
  accel.reset({state, thrust}, view);
  EXPECT_LT((reading(accel) - Eigen::Vector3d(0.0, 0.0, kGravity)).norm(), 1e-12);
  // Accelerating at a = (2, 0, 0) m/s^2 with the base turned 90 deg about z: f_B = R^T (a - g).
  view.truth.R_WB = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  for (int k = 1; k <= 10; ++k) {
    view.truth.v_WB = Eigen::Vector3d(2.0 * k * view.step_dt, 0.0, 0.0);
    accel.sample(view);
  }
  EXPECT_LT((reading(accel) - Eigen::Vector3d(0.0, -2.0, kGravity)).norm(), 1e-9);
}

TEST(ImuAccel, NoiseAndBiasAreTheDensitysAndTheSeeds) {
  FakeView view(spidar_model());
  const Eigen::VectorXd thrust = Eigen::VectorXd::Zero(spidar_model().num_rotors());
  ImuAccelSettings s = quiet();
  s.imu_accel_noise_density = 2.2555e-3;
  s.imu_accel_bias_std = 0.1;
  ImuAccel a(s, view.step_dt, 7), b(s, view.step_dt, 7), c(s, view.step_dt, 8);
  EXPECT_EQ(a.bias(), b.bias());
  EXPECT_NE(a.bias(), c.bias());
  a.restart(7);
  a.reset({spidar_model().neutral_state(), thrust}, view);
  // Standing still: the readings scatter about g + bias with std density sqrt(1 / (2 dt)).
  const int n = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    a.sample(view);
    const Eigen::Vector3d f = reading(a) - Eigen::Vector3d(0.0, 0.0, kGravity) - a.bias();
    sum += f;
    sq += f.cwiseProduct(f);
  }
  const double expected = 2.2555e-3 * std::sqrt(0.5 / view.step_dt);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sum[i] / n, 0.0, 4.0 * expected / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sq[i] / n), expected, 0.03 * expected);
  }
}

TEST(ImuAccel, TheLowPassIsFirstOrder) {
  FakeView view(spidar_model());
  const Eigen::VectorXd thrust = Eigen::VectorXd::Zero(spidar_model().num_rotors());
  ImuAccelSettings s = quiet();
  s.imu_accel_bandwidth = 10.0;
  ImuAccel accel(s, view.step_dt, 0);
  accel.reset({spidar_model().neutral_state(), thrust}, view);
  // A step of 1 m/s^2 along x from the first sample on: 1 - exp(-2 pi f_c t) after t.
  for (int k = 1; k <= 16; ++k) {
    view.truth.v_WB = Eigen::Vector3d(k * view.step_dt, 0.0, 0.0);
    accel.sample(view);
  }
  EXPECT_NEAR(reading(accel).x(), 1.0 - std::exp(-2.0 * M_PI * 10.0 * 16 * view.step_dt), 1e-9);
}

TEST(ImuAccel, InTheSimulationStandingReadsGAndFallingReadsNothing) {
  SimulationConfig cfg;
  cfg.imu_accel = true;
  cfg.imu_accel_noise_density = 0.0;
  Simulation sim(spidar_model(), cfg);
  sim.step(2000);  // standing, the contacts settled: the floor's push, -g in the base's axes
  // (averaged over 0.5 s: each step's reading carries the contacts' small vibrations)
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k = 0; k < 500; ++k) {
    sim.step(1);
    mean += sim.sensors().f_B / 500.0;
  }
  const Eigen::Vector3d up_B = sim.state().R_WB.conjugate() * Eigen::Vector3d(0.0, 0.0, kGravity);
  EXPECT_LT((mean - up_B).norm(), 5e-3);
  // High above the floor, rotors off: free fall, the accelerometer reads about zero.
  RobotState up = spidar_model().neutral_state();
  up.p_WB.z() = 5.0;
  sim.reset(up);
  sim.step(100);
  EXPECT_LT(sim.sensors().f_B.norm(), 1e-6);
  // Off, the reading is zero.
  Simulation plain(spidar_model());
  plain.step(10);
  EXPECT_EQ(plain.sensors().f_B, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace spidar
