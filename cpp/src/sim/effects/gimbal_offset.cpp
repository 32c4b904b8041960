// Gimbal zero offsets (spidar/sim/effects/gimbal_offset.hpp).
#include "spidar/sim/effects/gimbal_offset.hpp"

#include <cmath>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

// Eq 22's thrust direction in the link frame: Rx(phi) Ry(theta) e_z.
Eigen::Vector3d thrust_direction(double phi, double theta) {
  const double ct = std::cos(theta);
  return {std::sin(theta), -std::sin(phi) * ct, std::cos(phi) * ct};
}

}  // namespace

std::unique_ptr<GimbalOffset> GimbalOffset::make(const SimulationConfig& cfg, const RobotModel& model) {
  if (!(cfg.gimbal_offset_std > 0.0)) return nullptr;
  return std::make_unique<GimbalOffset>(cfg.gimbal_offset_std, cfg.seed, model);
}

GimbalOffset::GimbalOffset(double std, std::uint64_t seed, const RobotModel& model)
    : nj_(model.num_joints()), nr_(model.num_rotors()), d_phi_(nr_), d_theta_(nr_) {
  NormalStream unit;
  unit.restart(seed, kStream);
  for (int r = 0; r < nr_; ++r) d_phi_[r] = std * unit();
  for (int r = 0; r < nr_; ++r) d_theta_[r] = std * unit();
  for (const RotorDescription& r : model.description().rotors) thrust_link_.push_back(r.thrust_link);
}

// Servo indices: the leg joints, then the gimbal rolls, then the gimbal pitches.
void GimbalOffset::rotor_push(int rotor, double thrust, SimView& view) {
  const double phi = view.joint_angle(nj_ + rotor), theta = view.joint_angle(nj_ + nr_ + rotor);
  const Eigen::Isometry3d X_WF = view.rotor_pose(rotor);
  // R_LF = Rx(phi) Ry(theta): the thrust frame in the link (eq 22's f is its z axis).
  const Eigen::Matrix3d R_LF =
      (Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Eigen::Vector3d delta_L =
      thrust_direction(phi + d_phi_[rotor], theta + d_theta_[rotor]) - thrust_direction(phi, theta);
  const Eigen::Vector3d delta_W = X_WF.linear() * (R_LF.transpose() * delta_L);
  const int body = view.body_of_link(thrust_link_[rotor]);
  view.add_body_force(body, view.direction_in_body(body, delta_W), thrust, view.point_in_body(body, X_WF.translation()));
}

}  // namespace spidar
