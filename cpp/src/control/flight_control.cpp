#include "spidar/control/flight_control.hpp"

#include <algorithm>

namespace spidar {

FlightControl::FlightControl(double mass, const CentroidalGains& gains, double rate_filter_time, double tick)
    : tick_(tick), rate_alpha_(tick / (rate_filter_time + tick)), controller_mass_(mass), controller_(mass, gains) {}

void FlightControl::take_off(double t, double gain_ramp, bool integral_gravity) {
  gravity_ = integral_gravity ? 0.0 : kGravity;
  ramp_start_ = t;
  ramp_ = gain_ramp;
  started_ = false;  // the rate filter starts again from the measured rate
  controller_.reset();
  controller_.hold_z_integral(false);
}

Vector6d FlightControl::update(double t, const ModelData& data, const CentroidalTarget& target,
                               const Eigen::Vector3d& p_WB, const Eigen::Vector3d& v_WB, const Eigen::Vector3d& w_B,
                               const Eigen::VectorXd& q_dot) {
  feedback_.p_WC = data.p_WC;
  feedback_.v_WC = cog_velocity(data, p_WB, v_WB, w_B, q_dot);
  feedback_.R_WC = data.R_WB;
  // Body rate through a first-order filter: the D term of eq 12 on the raw torso rate excites
  // the legs' yaw compliance at the control rate.
  omega_ = started_ ? Eigen::Vector3d(omega_ + rate_alpha_ * (w_B - omega_)) : w_B;
  started_ = true;
  feedback_.omega_C = omega_;
  const double scale = ramp_start_ >= -1e299 ? std::clamp((t - ramp_start_) / ramp_, 0.0, 1.0) : 1.0;
  // The authors' takeoff: gravity carried by a z integrator that starts from zero (see the header).
  const bool filling = gravity_ < kGravity;
  if (filling) {
    const double e_z = target.p_WC.z() - data.p_WC.z();
    gravity_ = std::clamp(gravity_ + controller_.gains().kf_i.z() * e_z * tick_, 0.0, kGravity);
  }
  controller_.hold_z_integral(filling);
  const Vector6d w = filling ? controller_.update(data, feedback_, target, tick_, scale, gravity_ / kGravity)
                             : controller_.update(data, feedback_, target, tick_, scale);
  vertical_acc_ = (data.R_WB * w.head<3>()).z() / controller_mass_;
  return w;
}

}  // namespace spidar
