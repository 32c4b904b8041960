// Hover (aerial): hold the CoG target, or step it to a new one.
#pragma once

#include <optional>

#include "spidar/mission/phase.hpp"

namespace spidar {

/// Hold the CoG target (or step it to `target`, W) for `duration` (kForever: until the run's limit).
struct Hover final : PhaseOf<Hover> {
  static constexpr PhaseKind kKind{"Hover", Mode::Aerial};
  double duration = 5.0;                   ///< s
  std::optional<Eigen::Vector3d> target;   ///< m, CoG in W (none: hold the current target)
  template <class V>
  static void fields(V&& v) {
    v(&Hover::duration, {"duration", "s", ">= 0 or inf", "how long"});
    v(&Hover::target, {"target", "m", "finite", "CoG target in W (none: hold the current one)"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
