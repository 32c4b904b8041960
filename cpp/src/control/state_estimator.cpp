// Motion capture and IMU fusion (spidar/control/state_estimator.hpp).
#include "spidar/control/state_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "spidar/model/robot_model.hpp"

namespace spidar {

StateEstimator::StateEstimator(const EstimatorConfig& config, double tick) : cfg_(config), dt_(tick) {
  const double dt = tick;
  // x' = F x + [dt^2/2, dt, 0] a on one axis, x = [p, v, b].
  F_ << 1.0, dt, -0.5 * dt * dt, 0.0, 1.0, -dt, 0.0, 0.0, 1.0;
  // White acceleration noise of density accel_noise integrated over the tick; the bias walks.
  const double qa = cfg_.accel_noise * cfg_.accel_noise, qb = cfg_.accel_bias_walk * cfg_.accel_bias_walk;
  Q_ << qa * dt * dt * dt / 3.0, qa * dt * dt / 2.0, 0.0, qa * dt * dt / 2.0, qa * dt, 0.0, 0.0, 0.0, qb * dt;
  const int n = std::max(2, static_cast<int>(std::ceil(cfg_.history / dt)) + 1);
  ring_.resize(n);
}

void StateEstimator::reset(double t, const EstimatorInput& r) {
  head_ = 0;
  count_ = 1;
  Tick& first = at(0);
  first.time = t;
  first.x.p_WB = r.p_WB;
  first.x.R_WB = r.R_WB;
  first.x.v_WB = r.v_WB;
  first.x.accel_bias.setZero();
  Cov P = Cov::Zero();
  P.diagonal() << cfg_.position_noise * cfg_.position_noise, 0.01, 0.01;  // v within 0.1 m/s, b within 0.1 m/s^2
  first.P.fill(P);
  first.a_W.setZero();
  last_mocap_time_ = r.mocap_time;
  now_ = first.x;
}

void StateEstimator::predict(Tick& into, const Tick& from) const {
  for (int i = 0; i < 3; ++i) {
    const double a = into.a_W[i] - from.x.accel_bias[i];
    into.x.p_WB[i] = from.x.p_WB[i] + from.x.v_WB[i] * dt_ + 0.5 * a * dt_ * dt_;
    into.x.v_WB[i] = from.x.v_WB[i] + a * dt_;
    into.x.accel_bias[i] = from.x.accel_bias[i];
    into.P[i] = F_ * from.P[i] * F_.transpose() + Q_;
  }
}

// The Kalman update with the motion-capture position shown tau after the tick, per axis:
// z = H x + (tau^2 / 2) a, H = [1, tau, -tau^2 / 2].
void StateEstimator::correct(Tick& tick, double tau, const Eigen::Vector3d& a_W, const EstimatorInput& r) const {
  const double r2 = cfg_.position_noise * cfg_.position_noise;
  const Eigen::RowVector3d H(1.0, tau, -0.5 * tau * tau);
  for (int i = 0; i < 3; ++i) {
    Cov& P = tick.P[i];
    const Eigen::Vector3d PH = P * H.transpose();
    const Eigen::Vector3d K = PH / (H.dot(PH) + r2);
    const Eigen::Vector3d x(tick.x.p_WB[i], tick.x.v_WB[i], tick.x.accel_bias[i]);
    const double innovation = r.p_WB[i] - (H.dot(x) + 0.5 * tau * tau * a_W[i]);
    tick.x.p_WB[i] += K[0] * innovation;
    tick.x.v_WB[i] += K[1] * innovation;
    tick.x.accel_bias[i] += K[2] * innovation;
    P -= K * PH.transpose();
  }
}

namespace {
Eigen::Quaterniond turned(const Eigen::Quaterniond& R, const Eigen::Vector3d& w_B, double t) {
  const Eigen::Vector3d rotation = w_B * t;
  const double angle = rotation.norm();
  return angle > 0.0 ? (R * Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle))).normalized() : R;
}
}  // namespace

const BaseEstimate& StateEstimator::update(double t, const EstimatorInput& r) {
  // A new tick: attitude from the gyro, position and velocity predicted with the accelerometer.
  // (The ring holds at least two ticks: the new one never takes the last one's place.)
  if (count_ == static_cast<int>(ring_.size())) head_ = (head_ + 1) % ring_.size();  // drop the oldest
  else ++count_;
  const Tick& last = at(count_ - 2);
  const Eigen::Quaterniond R_last = last.x.R_WB;
  Tick& next = at(count_ - 1);
  next.time = t;
  next.a_W = R_last * r.f_B + gravity_W();
  next.w_B = r.w_B;
  predict(next, last);
  next.x.R_WB = turned(R_last, r.w_B, dt_);

  // A new motion-capture sample: corrected where it belongs in time, the ticks since predicted again.
  if (r.mocap_time > last_mocap_time_) {
    last_mocap_time_ = r.mocap_time;
    int k = 0;
    while (k + 1 < count_ && at(k + 1).time <= r.mocap_time + 1e-9) ++k;
    Tick& sampled = at(k);
    // The sample's instant within the tick after k (0 when it is the newest).
    const bool inside = k + 1 < count_;
    const double tau = inside ? std::clamp(r.mocap_time - sampled.time, 0.0, dt_) : 0.0;
    const Tick& after = at(inside ? k + 1 : k);
    correct(sampled, tau, after.a_W, r);
    const Eigen::AngleAxisd error(r.R_WB * turned(sampled.x.R_WB, after.w_B, tau).conjugate());
    const Eigen::Quaterniond E(Eigen::AngleAxisd(cfg_.attitude_gain * error.angle(), error.axis()));
    for (int j = k; j < count_; ++j) at(j).x.R_WB = (E * at(j).x.R_WB).normalized();
    for (int j = k + 1; j < count_; ++j) predict(at(j), at(j - 1));
  }
  now_ = at(count_ - 1).x;
  return now_;
}

}  // namespace spidar
