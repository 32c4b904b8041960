// FlyTo (aerial): the CoG target through waypoints.
#pragma once

#include <vector>

#include "spidar/mission/phase.hpp"

namespace spidar {

/// The CoG target flies through `waypoints` (W; offsets from the current target if
/// `relative`), on straight minimum-jerk segments with peak speed `speed` (velocity and
/// acceleration fed forward), then holds the last one for `hold`.
struct FlyTo final : PhaseOf<FlyTo> {
  static constexpr PhaseKind kKind{"FlyTo", Mode::Aerial};
  std::vector<Eigen::Vector3d> waypoints;  ///< m
  bool relative = false;
  double speed = 0.3;   ///< m/s
  double hold = 1.0;    ///< s
  template <class V>
  static void fields(V&& v) {
    v(&FlyTo::waypoints, {"waypoints", "m", "finite", "CoG targets in W, in order (offsets if relative)"});
    v(&FlyTo::relative, {"relative", "", "any", "waypoints are offsets from the target at the start"});
    v(&FlyTo::speed, {"speed", "m/s", "> 0", "peak speed of each segment"});
    v(&FlyTo::hold, {"hold", "s", ">= 0", "how long the last waypoint is held"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
