// Stand (terrestrial): hold the standing pose for a while.
#pragma once

#include "spidar/mission/phase.hpp"

namespace spidar {

/// Stand still in the standing pose for `duration` (kForever: until the run's limit).
struct Stand final : PhaseOf<Stand> {
  static constexpr PhaseKind kKind{"Stand", Mode::Terrestrial};
  double duration = 2.0;  ///< s
  template <class V>
  static void fields(V&& v) {
    v(&Stand::duration, {"duration", "s", ">= 0 or inf", "how long"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
