// Analytic inverse kinematics of one leg on a flat floor (Sec. IV-E): the three joints
// q_(2k-1)_yaw, q_(2k-1)_pitch, q_(2k)_pitch that put the foot's contact point on a target,
// with the knee yaw held at zero.
//
// Contract
// - Works for any robot of the family whose legs have two links (yaw-pitch, yaw-pitch):
//   lengths and offsets come from the model at its zero pose, nothing is hard-coded.
//   Legs with another number of links are refused with ModelError.
// - Targets are contact points (the sphere bottom) in the baselink frame B, for a level
//   base (B's z parallel to W's z). The solution is unique in the joint range: the knee
//   bends downward (outer pitch > inner pitch).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <vector>

#include "spidar/model/robot_model.hpp"

namespace spidar {

struct LegJoints {
  int hip_yaw = -1, hip_pitch = -1, knee_yaw = -1, knee_pitch = -1;  ///< indices into q
};

class LegKinematics {
 public:
  explicit LegKinematics(const RobotModel& model);

  int num_legs() const { return static_cast<int>(legs_.size()); }
  /// The q indices of leg `foot` (foot order of the model).
  const LegJoints& joints(int foot) const { return legs_[foot].joints; }
  /// Direction of the leg at the zero pose (yaw of its hip mount in B), rad.
  double mount_yaw(int foot) const { return legs_[foot].mount_yaw; }

  /// Writes hip yaw, hip pitch, knee pitch of leg `foot` into q (knee yaw set to 0) so the
  /// contact point reaches p_B. Throws ModelError if the target is out of reach.
  void solve(int foot, const Eigen::Vector3d& p_B, Eigen::VectorXd& q) const;

  /// How far the foot-sphere centre for the contact point p_B lies from the hip pitch axis, in
  /// the leg plane, against the longest and shortest the two links reach (|L1 - L2|, L1 + L2):
  /// what an out-of-reach message states.
  struct Reach {
    double distance = 0.0, shortest = 0.0, longest = 0.0;
    bool within() const { return distance >= shortest && distance <= longest; }
  };
  Reach reach(int foot, const Eigen::Vector3d& p_B) const;

  /// Contact point of leg `foot` in B for joint angles q (level base), by the model's FK.
  Eigen::Vector3d contact_point(int foot, const Eigen::VectorXd& q) const;

 private:
  struct Leg {
    LegJoints joints;
    double mount_yaw = 0.0;
    Eigen::Vector3d yaw_origin;    // hip yaw axis point, B
    double pitch_offset = 0.0;     // horizontal distance yaw axis -> hip pitch axis
    double pitch_height = 0.0;     // hip pitch axis height above the yaw origin
    // Links in the leg plane (r outward, z up) at zero pitch: inner from hip pitch to knee
    // pitch, outer from knee pitch to the foot-sphere centre.
    double inner_length = 0.0, inner_angle = 0.0;
    double outer_length = 0.0, outer_angle = 0.0;
    double radius = 0.0;
  };
  const RobotModel* model_;
  std::vector<Leg> legs_;
};

}  // namespace spidar
