// The takeoff gimbal hold of the authors' flight controller (the authors' robot software, DRAGON's
// full-vectoring controller, `full_vectoring_control.cpp`, parameter `takeoff_acc_z_thresh`
// 8 m/s^2): until the robot has left the ground, every vectoring angle is held at its nominal
// value while the commanded vertical acceleration is below the threshold.
//
// Contract
// - Nominal angles: those that point each module's thrust along the CoG frame's z axis in the
//   current pose, eqs 22-24 of f' = R_CL^T e_z (the authors take them from each link's
//   roll-pitch-yaw in the CoG frame, which is the same direction).
// - start(z) at a takeoff, with the measured base height; update() once per aerial tick gives
//   true while it holds. It lets go for the rest of the flight once the commanded vertical
//   acceleration reaches the threshold or the base has risen kLiftOff above its height at the
//   takeoff (the authors' roll-pitch integration starts 1 cm up: `start_integration_height`).
// - Off (never holds) with a threshold of 0. Nothing is allocated per call after construction.
#pragma once

#include <Eigen/Dense>

#include "spidar/model/robot_model.hpp"

namespace spidar {

class TakeoffGimbalHold {
 public:
  static constexpr double kLiftOff = 0.01;  ///< m above the takeoff height that ends the hold

  /// `threshold`: m/s^2 of commanded vertical acceleration that ends the hold (0: off).
  explicit TakeoffGimbalHold(double threshold) : threshold_(threshold) {}

  void start(double base_z);
  /// True while the gimbals are held; `vertical_acc` the commanded CoG acceleration's world z [m/s^2].
  bool update(double vertical_acc, double base_z);
  bool holding() const { return holding_; }

  /// The nominal angles of every rotor (N_r each, rad) at the model's configuration.
  void nominal_angles(const ModelData& data, Eigen::VectorXd& phi, Eigen::VectorXd& theta) const;

 private:
  double threshold_;
  bool holding_ = false;
  double z0_ = 0.0;
};

}  // namespace spidar
