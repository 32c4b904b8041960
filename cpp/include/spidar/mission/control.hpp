// Control (either mode): each tick handed to a callable that may replace the commands.
#pragma once

#include <functional>

#include "spidar/mission/phase.hpp"

namespace spidar {

/// Each tick the built-in controller runs with the targets held, then `callback` sees the tick
/// (sensors and commands) and may replace the commands; it returns true to end the phase. Ends
/// after `duration` otherwise (kForever: until the run's limit).
struct Control final : PhaseOf<Control> {
  static constexpr PhaseKind kKind{"Control", Mode::Keep};
  std::function<bool(ControlTick&)> callback;
  double duration = kForever;  ///< s
  template <class V>
  static void fields(V&& v) {
    v(&Control::duration, {"duration", "s", ">= 0 or inf", "how long at most"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
