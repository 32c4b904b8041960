// Yaw (aerial): turn the heading while hovering.
#pragma once

#include "spidar/mission/phase.hpp"

namespace spidar {

/// The CoG target's attitude turns by `angle` about the world z axis over `time` (minimum-jerk,
/// its body rate fed forward), the position held; the phase ends when the turn is done.
struct Yaw final : PhaseOf<Yaw> {
  static constexpr PhaseKind kKind{"Yaw", Mode::Aerial};
  double angle = 0.5;  ///< rad, positive counter-clockwise seen from above
  double time = 4.0;   ///< s
  template <class V>
  static void fields(V&& v) {
    v(&Yaw::angle, {"angle", "rad", "finite", "turn about the world z axis"});
    v(&Yaw::time, {"time", "s", "> 0", "duration of the turn"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
