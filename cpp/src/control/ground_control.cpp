#include "spidar/control/ground_control.hpp"

#include <algorithm>
#include <limits>

#include "spidar/common/profiles.hpp"

namespace spidar {

double torso_altitude_force(double k_b, double z_desired, double z_base, double max_force) {
  return std::clamp(k_b * (z_desired - z_base), 0.0, std::max(0.0, max_force));
}

JointSmoother::JointSmoother(const Eigen::VectorXd& q, double speed) : from_(q), to_(q), cmd_(q), speed_(speed) {}

void JointSmoother::reset(const Eigen::VectorXd& q) {
  from_ = to_ = cmd_ = q;
  t0_ = duration_ = 0.0;
}

const Eigen::VectorXd& JointSmoother::update(double t, const Eigen::VectorXd& raw) {
  constexpr double kStep = 1e-3;  // rad: larger jumps start a segment
  const bool moving = t < t0_ + duration_;
  if ((raw - (moving ? to_ : cmd_)).cwiseAbs().maxCoeff() > kStep) {
    from_ = cmd_;
    to_ = raw;
    t0_ = t;
    duration_ = 1.875 * (to_ - from_).cwiseAbs().maxCoeff() / speed_;  // peak rate 15/8 of the mean
  } else if (!moving) {
    cmd_ = raw;
    return cmd_;
  }
  cmd_ = from_ + min_jerk_profile((t - t0_) / duration_) * (to_ - from_);
  return cmd_;
}

void JointSmoother::velocity(double t, Eigen::VectorXd& v) const {
  const double u = duration_ > 0.0 ? (t - t0_) / duration_ : 1.0;
  v = (min_jerk_rate(u) / std::max(duration_, 1e-12)) * (to_ - from_);
}

FootLoadLimits::FootLoadLimits(int nc) : reference_(Eigen::VectorXd::Constant(nc, -1.0)) {}

void FootLoadLimits::update(const Eigen::VectorXd& load, const std::vector<bool>& stance,
                            const Eigen::VectorXd& last_normal, Eigen::VectorXd& normal_limit) {
  for (int c = 0; c < reference_.size(); ++c) {
    if (load[c] < 1.0) {
      if (reference_[c] < 0.0) reference_[c] = std::max(last_normal[c], 1.0);
      normal_limit[c] = load[c] * reference_[c];
    } else {
      normal_limit[c] = std::numeric_limits<double>::infinity();
      if (stance[c]) reference_[c] = -1.0;  // fully loaded again
    }
  }
}

PlannedMotion::PlannedMotion(int nj)
    : v0_(nj), v1_(nj), qdd_(Eigen::VectorXd::Zero(nj)), torque_(Eigen::VectorXd::Zero(nj)), M_(nj, nj), A_(6, nj) {}

void PlannedMotion::update(const RobotModel& model, const ModelData& data, const JointSmoother& smoother, double t,
                           double tick) {
  smoother.velocity(t, v0_);
  smoother.velocity(t + tick, v1_);
  qdd_ = (v1_ - v0_) / tick;
  if ((qdd_.array() == 0.0).all()) {
    clear();
    return;
  }
  joint_inertia_matrix(model, data, M_);
  torque_.noalias() = M_ * qdd_;
  centroidal_momentum_matrix(model, data, A_);
  momentum_rate_.noalias() = A_ * qdd_;
}

void PlannedMotion::clear() {
  torque_.setZero();
  momentum_rate_.setZero();
}

}  // namespace spidar
