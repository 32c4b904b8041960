// The base estimator (control/state_estimator.hpp): its Kalman step against the equations,
// bias estimation, latency compensation and attitude correction on synthetic sensor streams.
#include <gtest/gtest.h>

#include <cmath>

#include "spidar/control/state_estimator.hpp"
#include "spidar/model/robot_model.hpp"

namespace spidar {
namespace {

// Readings of a base at p, v, a (W), attitude R, rate w (B), the pose shown taken at mocap_time.
EstimatorInput reading(const Eigen::Vector3d& p, const Eigen::Quaterniond& R, const Eigen::Vector3d& v,
                       const Eigen::Vector3d& a, const Eigen::Vector3d& w, double mocap_time) {
  EstimatorInput r;
  r.p_WB = p;
  r.R_WB = R;
  r.v_WB = v;
  r.w_B = w;
  r.f_B = R.conjugate() * (a - gravity_W());
  r.mocap_time = mocap_time;
  return r;
}

TEST(StateEstimatorTest, OneTickIsThePredictionAndTheKalmanUpdateOfEachAxis) {
  EstimatorConfig cfg;
  cfg.accel_noise = 0.3;
  cfg.accel_bias_walk = 0.02;
  cfg.position_noise = 0.004;
  const double dt = 0.01;
  StateEstimator est(cfg, dt);
  const Eigen::Quaterniond I = Eigen::Quaterniond::Identity();
  est.reset(0.0, reading(Eigen::Vector3d::Zero(), I, Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d::Zero(),
                         Eigen::Vector3d::Zero(), 0.0));
  // Accelerating at 2 m/s^2 in x; the sample shows p_x = 0.012 at t = dt.
  const BaseEstimate& e = est.update(dt, reading(Eigen::Vector3d(0.012, 0, 0), I, Eigen::Vector3d::Zero(),
                                                 Eigen::Vector3d(2.0, 0, 0), Eigen::Vector3d::Zero(), dt));
  // By hand: x = F x0 + [dt^2/2, dt, 0] a; P = F P0 F^T + Q; K = P e1 / (P11 + r^2).
  Eigen::Matrix3d F, Q, P0 = Eigen::Matrix3d::Zero();
  F << 1, dt, -dt * dt / 2, 0, 1, -dt, 0, 0, 1;
  const double qa = 0.09, qb = 0.0004;
  Q << qa * dt * dt * dt / 3, qa * dt * dt / 2, 0, qa * dt * dt / 2, qa * dt, 0, 0, 0, qb * dt;
  P0.diagonal() << 0.004 * 0.004, 0.01, 0.01;
  const Eigen::Matrix3d P = F * P0 * F.transpose() + Q;
  Eigen::Vector3d x(0.5 * dt + 0.5 * 2.0 * dt * dt, 0.5 + 2.0 * dt, 0.0);
  const Eigen::Vector3d K = P.col(0) / (P(0, 0) + 0.004 * 0.004);
  x += K * (0.012 - x[0]);
  EXPECT_NEAR(e.p_WB.x(), x[0], 1e-12);
  EXPECT_NEAR(e.v_WB.x(), x[1], 1e-12);
  EXPECT_NEAR(e.accel_bias.x(), x[2], 1e-12);
  EXPECT_NEAR(e.p_WB.y(), 0.0, 1e-15);  // the other axes saw no innovation
}

TEST(StateEstimatorTest, LearnsAnAccelerometerBiasAtRest) {
  EstimatorConfig cfg;
  const double dt = 0.01;
  StateEstimator est(cfg, dt);
  const Eigen::Quaterniond I = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d p(0.1, -0.2, 0.3), zero = Eigen::Vector3d::Zero(), bias(0.3, -0.2, 0.1);
  est.reset(0.0, reading(p, I, zero, zero, zero, 0.0));
  for (int k = 1; k <= 6000; ++k) {  // a minute: the bias is slow to observe from positions alone
    EstimatorInput r = reading(p, I, zero, zero, zero, k * dt);
    r.f_B += bias;
    est.update(k * dt, r);
  }
  EXPECT_LT((est.estimate().accel_bias - bias).norm(), 0.01);
  EXPECT_LT((est.estimate().p_WB - p).norm(), 1e-4);
  EXPECT_LT(est.estimate().v_WB.norm(), 1e-3);
}

TEST(StateEstimatorTest, ALateMotionCaptureIsCorrectedWhereItBelongsInTime) {
  // Accelerating along x with a 30 ms latency at a 40 Hz tick: the pose shown lies between two
  // ticks and lags by centimetres; the estimate does not.
  EstimatorConfig cfg;
  const double dt = 0.025, latency = 0.03, v0 = 0.2, a = 0.5;
  StateEstimator est(cfg, dt);
  const Eigen::Quaterniond I = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero(), acc(a, 0, 0);
  auto truth = [&](double t) { return Eigen::Vector3d(v0 * t + 0.5 * a * t * t, 0, 1); };
  auto speed = [&](double t) { return Eigen::Vector3d(v0 + a * t, 0, 0); };
  est.reset(0.0, reading(truth(0.0), I, speed(0.0), acc, zero, 0.0));
  double worst_raw = 0.0, worst_estimate = 0.0;
  for (int k = 1; k <= 120; ++k) {
    const double t = k * dt, shown = std::max(0.0, t - latency);
    est.update(t, reading(truth(shown), I, speed(shown), acc, zero, shown));
    if (k > 40) {
      worst_raw = std::max(worst_raw, (truth(shown) - truth(t)).norm());
      worst_estimate = std::max(worst_estimate, (est.estimate().p_WB - truth(t)).norm());
    }
  }
  EXPECT_GT(worst_raw, 0.03);  // (v0 + a t) latency at the end: 1.7 m/s x 30 ms
  EXPECT_LT(worst_estimate, 1e-4);
}

TEST(StateEstimatorTest, GyroAttitudeIsPulledToTheMotionCapture) {
  EstimatorConfig cfg;
  cfg.attitude_gain = 0.2;
  const double dt = 0.01, latency = 0.02;
  StateEstimator est(cfg, dt);
  const Eigen::Vector3d w(0.0, 0.0, 0.5), zero = Eigen::Vector3d::Zero();
  auto attitude = [&](double t) { return Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitZ())); };
  // Start 5 degrees off in roll.
  EstimatorInput first = reading(zero, attitude(0.0), zero, zero, w, 0.0);
  first.R_WB = Eigen::Quaterniond(Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  est.reset(0.0, first);
  for (int k = 1; k <= 100; ++k) {
    const double t = k * dt, shown = std::max(0.0, t - latency);
    est.update(t, reading(zero, attitude(shown), zero, zero, w, shown));
  }
  // After 100 samples at 20 % each the 5 degrees are gone; the latency is bridged by the gyro.
  EXPECT_LT(est.estimate().R_WB.angularDistance(attitude(1.0)), 1e-6);
}

}  // namespace
}  // namespace spidar
