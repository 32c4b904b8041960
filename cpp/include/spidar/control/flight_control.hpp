// The aerial mode's controller over a run (Sec. IV-D): the measured CoG motion, the body rate
// through a first-order filter (a gyro's low-pass), eqs 11-15 through CentroidalController,
// and the gain ramp after a takeoff.
//
// Contract
// - The CoG target is not held here: the mission sets it (mission/) and the loop passes it to
//   update() every tick.
// - update() is called once per aerial control tick with the model at the measured state and
//   the measured base twist and joint rates; it returns the desired wrench of eq 15 in CoG
//   axes without the contact terms (see centroidal_control.hpp).
// - take_off() starts the controller over at a takeoff: integrals cleared, the rate filter
//   restarted from the next measured rate, the feedback gains ramped from 0 to 1 over
//   `gain_ramp` seconds (while the feet still touch the floor the torso alone answers the
//   rotors' yaw torque through the hip servos, and full gains excite that fast mode).
#pragma once

#include <Eigen/Dense>

#include "spidar/control/centroidal_control.hpp"

namespace spidar {

class FlightControl {
 public:
  /// `tick`: the control period [s]; `rate_filter_time`: time constant of the body-rate filter [s].
  FlightControl(double mass, const CentroidalGains& gains, double rate_filter_time, double tick);

  void take_off(double t, double gain_ramp);
  /// Eqs 11-15 at time t: v_WB in W, w_B in B axes, q_dot (N_J) the measured joint rates.
  Vector6d update(double t, const ModelData& data, const CentroidalTarget& target, const Eigen::Vector3d& p_WB,
                  const Eigen::Vector3d& v_WB, const Eigen::Vector3d& w_B, const Eigen::VectorXd& q_dot);

  CentroidalController& controller() { return controller_; }
  const CentroidalController& controller() const { return controller_; }

 private:
  double tick_, rate_alpha_;
  CentroidalController controller_;
  CentroidalFeedback feedback_;
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero();  // filtered body rate
  bool started_ = false;
  double ramp_start_ = -1e300, ramp_ = 1.0;
};

}  // namespace spidar
