// The robot's estimate of its base: motion capture fused with the flight board's IMU, as the
// real robot runs it (the paper plots this estimate, not the truth). Beyond the paper, which
// does not describe its estimator.
//
// Contract
// - Once per control tick, update(t, input) takes the sensors' readings and returns the base
//   pose and velocity the controller reads instead of the raw motion capture; the body rate
//   stays the gyro's (the controller's D term filters it).
// - Position and velocity: per world axis a Kalman filter on x = [p, v, b] (b: the
//   accelerometer's bias, taken as a world-axis bias: a small-tilt approximation), predicted
//   every tick with a_W = R_WB f_B + g_W (f_B: the specific force), corrected with the motion
//   capture's position when a new sample arrives.
// - Attitude: R_WB propagated with the gyro (R <- R exp([w_B] dt)) and pulled toward each new
//   motion-capture orientation by `attitude_gain` of the world-frame error.
// - Latency: a sample shows the pose at its mocap_time (earlier than now). The correction is
//   applied to the estimate kept at the last tick k at or before that time, comparing the
//   sample with that estimate predicted on to the sample's instant (tau = mocap_time - t_k:
//   H = [1, tau, -tau^2/2], the attitude turned by the gyro for tau), and the ticks since are
//   predicted again from their stored inputs. A world-frame attitude correction E at tick k is E
//   at every later tick (the gyro increments multiply on the right), so it is applied to the
//   history as it stands.
// - Off (enabled = false) the loop does not run it: the ideal presets read the sensors directly.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <vector>

namespace spidar {

/// What the estimator reads each tick: the motion capture's last sample and the IMU now.
struct EstimatorInput {
  double mocap_time = 0.0;  ///< s, the instant the motion capture's pose shows
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();  ///< W (used at reset only)
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();   ///< gyro, B axes
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();   ///< accelerometer: specific force a - g, B axes
};

/// The estimator's tuning (a filter's model of its sensors, not a property of the robot).
struct EstimatorConfig {
  bool enabled = false;
  double accel_noise = 0.2;        ///< m/s^2/sqrt(Hz): white acceleration noise of the prediction
  double accel_bias_walk = 0.01;   ///< m/s^3/sqrt(Hz): random walk of the accelerometer bias
  double position_noise = 0.002;   ///< m: std of a motion-capture position
  double attitude_gain = 0.2;      ///< share of the attitude error corrected per sample, (0, 1]
  double history = 0.2;            ///< s of ticks kept for late samples (at least the mocap latency)

  template <class V>
  static void fields(V&& v) {
    using S = EstimatorConfig;
    v(&S::enabled, {"enabled", "", "any", "the controller reads the estimate instead of the motion capture"});
    v(&S::accel_noise, {"accel_noise", "m/s^2/sqrt(Hz)", "> 0", "acceleration noise of the prediction"});
    v(&S::accel_bias_walk, {"accel_bias_walk", "m/s^3/sqrt(Hz)", ">= 0", "random walk of the accelerometer bias"});
    v(&S::position_noise, {"position_noise", "m", "> 0", "std of a motion-capture position"});
    v(&S::attitude_gain, {"attitude_gain", "", "(0, 1]", "share of the attitude error corrected per sample"});
    v(&S::history, {"history", "s", "> 0", "ticks kept for late motion-capture samples"});
  }
};

/// The base as the estimator sees it.
struct BaseEstimate {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< W axes
};

class StateEstimator {
 public:
  StateEstimator(const EstimatorConfig& config, double tick);
  /// Starts from the readings (their pose and velocity, no bias) at time t.
  void reset(double t, const EstimatorInput& readings);
  /// One control tick at time t (s, the simulation's clock, as mocap_time).
  const BaseEstimate& update(double t, const EstimatorInput& readings);
  const BaseEstimate& estimate() const { return now_; }

 private:
  using Cov = Eigen::Matrix3d;  // of [p, v, b] on one axis
  struct Tick {
    double time = 0.0;
    BaseEstimate x;
    std::array<Cov, 3> P;
    Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  // the acceleration input of the prediction into this tick
    Eigen::Vector3d w_B = Eigen::Vector3d::Zero();  // the body rate of that prediction
  };
  void predict(Tick& into, const Tick& from) const;
  /// The Kalman update of tick `at` with a position shown tau after it (a_W: the acceleration then).
  void correct(Tick& at, double tau, const Eigen::Vector3d& a_W, const EstimatorInput& readings) const;
  Tick& at(int k) { return ring_[(head_ + k) % ring_.size()]; }

  EstimatorConfig cfg_;
  double dt_;
  Eigen::Matrix3d F_, Q_;
  std::vector<Tick> ring_;  // the last ticks, oldest first from head_
  int head_ = 0, count_ = 0;
  double last_mocap_time_ = -1e300;
  BaseEstimate now_;
};

}  // namespace spidar
