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
// - take_off(..., integral_gravity = true) is the authors' takeoff: their flight controller has
//   no gravity feed-forward, its z integrator carries gravity and starts from zero at the
//   takeoff. Here the gravity compensation of eq 11 is scaled by G / g, G growing from 0 by
//   K_f,i,z e_z dt per tick (never below 0) until it reaches g; while it grows it is the z
//   integral (the controller's own z integral is held at zero), afterwards eq 11 as printed.
//   commanded_vertical_acceleration() is then what the authors' code compares with its
//   takeoff thresholds: the world-z part of eq 11's acceleration, gravity included.
#pragma once

#include <Eigen/Dense>

#include "spidar/control/centroidal_control.hpp"

namespace spidar {

class FlightControl {
 public:
  /// `tick`: the control period [s]; `rate_filter_time`: time constant of the body-rate filter [s].
  FlightControl(double mass, const CentroidalGains& gains, double rate_filter_time, double tick);

  void take_off(double t, double gain_ramp, bool integral_gravity = false);
  /// Eqs 11-15 at time t: v_WB in W, w_B in B axes, q_dot (N_J) the measured joint rates.
  Vector6d update(double t, const ModelData& data, const CentroidalTarget& target, const Eigen::Vector3d& p_WB,
                  const Eigen::Vector3d& v_WB, const Eigen::Vector3d& w_B, const Eigen::VectorXd& q_dot);

  /// World z of the last update's commanded CoG acceleration (feedback, feed-forward and the
  /// gravity compensation), m/s^2.
  double commanded_vertical_acceleration() const { return vertical_acc_; }
  /// The share of gravity the takeoff's integrator carries (1 after it filled, or without it).
  double gravity_share() const { return gravity_ / kGravity; }

  CentroidalController& controller() { return controller_; }
  const CentroidalController& controller() const { return controller_; }

 private:
  double tick_, rate_alpha_, controller_mass_;
  CentroidalController controller_;
  CentroidalFeedback feedback_;
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero();  // filtered body rate
  bool started_ = false;
  double ramp_start_ = -1e300, ramp_ = 1.0;
  double gravity_ = kGravity;  // m/s^2 of gravity compensated (the takeoff's integrator)
  double vertical_acc_ = 0.0;
};

}  // namespace spidar
