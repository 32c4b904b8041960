// The terrestrial mode's control pieces (Sec. IV-E) beside the allocation: the torso altitude
// law (eq 26), the joint-target profiles the servos follow, the planned motion's inertial load,
// and the bounds on each foot's allocated force while its load is handed over.
//
// Contract
// - JointSmoother turns a planner's step changes of the joint targets into minimum-jerk
//   segments of bounded peak rate (slow continuous changes pass through); it is sampled at
//   the physics rate by the loop.
// - PlannedMotion gives the joint torque M(q) qdd and the momentum rate A_G qdd of the
//   profiles' acceleration over one tick (beyond the paper, whose allocation is quasi-static).
// - FootLoadLimits bounds a foot's allocated normal force by a load fraction of the force it
//   carried when its unloading began (the creeping gait's Unload and Load phases).
// - Nothing here allocates heap memory per call after construction.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "spidar/model/robot_model.hpp"

namespace spidar {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Eq 26: torso altitude P control, f_z = k_b (z_d - z_b), clamped to [0, max_force] (never
/// downward).
double torso_altitude_force(double k_b, double z_desired, double z_base, double max_force = 20.0);

class JointSmoother {
 public:
  /// Starts at rest at q; `speed` is the segments' peak rate [rad/s].
  JointSmoother(const Eigen::VectorXd& q, double speed);
  /// Starts again at rest at q (after a flight, whose joint targets bypass the smoother).
  void reset(const Eigen::VectorXd& q);
  /// The profile's joint targets at time t for the planner's targets `raw`.
  const Eigen::VectorXd& update(double t, const Eigen::VectorXd& raw);
  /// Rate of the current segment at time t (zero outside it), rad/s.
  void velocity(double t, Eigen::VectorXd& v) const;

 private:
  Eigen::VectorXd from_, to_, cmd_;
  double speed_, t0_ = 0.0, duration_ = 0.0;
};

class FootLoadLimits {
 public:
  explicit FootLoadLimits(int nc);
  /// `load` (N_c): the fraction of its load each foot may carry (< 1 while it is handed over),
  /// `stance` the contact set, `last_normal` the allocated normal forces of the last tick;
  /// writes each foot's bound [N] into normal_limit (infinity when fully loaded).
  void update(const Eigen::VectorXd& load, const std::vector<bool>& stance, const Eigen::VectorXd& last_normal,
              Eigen::VectorXd& normal_limit);

 private:
  Eigen::VectorXd reference_;  // N at the start of each foot's unloading (-1: loaded)
};

class PlannedMotion {
 public:
  explicit PlannedMotion(int nj);
  /// The profiles' mean acceleration over [t, t + tick] and what it asks for at the model's
  /// configuration (no model work when nothing moves).
  void update(const RobotModel& model, const ModelData& data, const JointSmoother& smoother, double t, double tick);
  void clear();
  const Eigen::VectorXd& torque() const { return torque_; }        ///< M(q) qdd, N_J [N m]
  const Vector6d& momentum_rate() const { return momentum_rate_; }  ///< A_G qdd [N, N m]

 private:
  Eigen::VectorXd v0_, v1_, qdd_, torque_;
  Eigen::MatrixXd M_, A_;
  Vector6d momentum_rate_ = Vector6d::Zero();
};

}  // namespace spidar
