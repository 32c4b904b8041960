// Transform (aerial): the paper's aerial transformation (Sec. V-A) as a phase.
#pragma once

#include <string>

#include "spidar/mission/phase.hpp"

namespace spidar {

/// All joints move together to a pose along a cosine profile over `time` while hovering.
/// `pose`: "standing" (the run's standing pose), "extended" (all zero), or "q" with the angles
/// in `q`.
struct Transform final : PhaseOf<Transform> {
  static constexpr PhaseKind kKind{"Transform", Mode::Aerial};
  std::string pose = "standing";
  Eigen::VectorXd q;   ///< N_J, rad, for pose = "q"
  double time = 8.0;   ///< s
  template <class V>
  static void fields(V&& v) {
    v(&Transform::pose, {"pose", "", "any", "'standing', 'extended' or 'q' (the angles in q)"});
    v(&Transform::q, {"q", "rad", "finite", "(N_J,) the pose for pose = 'q'"});
    v(&Transform::time, {"time", "s", "> 0", "duration of the motion"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
  /// The target pose (N_J) for this model and settings.
  Eigen::VectorXd target_pose(const RobotModel& model, const MissionSettings& settings) const;
};

}  // namespace spidar
