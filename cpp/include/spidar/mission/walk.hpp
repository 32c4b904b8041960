// Walk (terrestrial): the creeping gait of Sec. IV-E as a phase.
#pragma once

#include "spidar/mission/phase.hpp"

namespace spidar {

/// `cycles` cycles of the creeping gait with the run's gait settings, `stride` per cycle along
/// `direction` (rad from the world x axis; the torso keeps its heading). The walking frame
/// starts at the torso target where the phase begins.
struct Walk final : PhaseOf<Walk> {
  static constexpr PhaseKind kKind{"Walk", Mode::Terrestrial};
  int cycles = 1;
  double stride = 0.2;     ///< m
  double direction = 0.0;  ///< rad
  template <class V>
  static void fields(V&& v) {
    v(&Walk::cycles, {"cycles", "", ">= 1", "gait cycles"});
    v(&Walk::stride, {"stride", "m", ">= 0", "torso displacement per cycle"});
    v(&Walk::direction, {"direction", "rad", "finite", "walking direction from the world x axis"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
