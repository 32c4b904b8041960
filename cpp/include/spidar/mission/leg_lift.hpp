// LegLift (terrestrial): the paper's leg-lifting experiment (Sec. V-B) as a phase.
#pragma once

#include "spidar/mission/phase.hpp"

namespace spidar {

/// Foot `leg`'s load ramped out over load_transfer_time, its inner pitch raised to `pitch`,
/// held `hold`, lowered back to the standing angle until touchdown (the gait's detector,
/// Sec. IV-E), the load ramped back in. Ends when the foot carries its load again (or `timeout`
/// after the lowering began, without touchdown).
struct LegLift final : PhaseOf<LegLift> {
  static constexpr PhaseKind kKind{"LegLift", Mode::Terrestrial};
  int leg = 0;                      ///< foot index, 0-based
  double pitch = -0.4887;           ///< rad, inner pitch with the leg up (-28 deg)
  double hold = 30.0;               ///< s
  double load_transfer_time = 1.0;  ///< s (0: the contact set switches at once, as in the paper)
  double timeout = 20.0;            ///< s from the lowering to touchdown at most
  template <class V>
  static void fields(V&& v) {
    v(&LegLift::leg, {"leg", "", ">= 0", "foot index, 0-based"});
    v(&LegLift::pitch, {"pitch", "rad", "finite", "inner pitch with the leg up (within the joint's range)"});
    v(&LegLift::hold, {"hold", "s", ">= 0", "how long the leg stays up"});
    v(&LegLift::load_transfer_time,
      {"load_transfer_time", "s", ">= 0", "the foot's load ramped out before and in after (0: at once)"});
    v(&LegLift::timeout, {"timeout", "s", "> 0", "from the lowering to touchdown at most"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
