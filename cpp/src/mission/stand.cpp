#include "spidar/mission/stand.hpp"

#include <cmath>

namespace spidar {

void Stand::check(const RobotModel&, const MissionSettings&, MissionState& st) const {
  validate_fields(*this);
  st.bounded &= std::isfinite(duration);
  st.instant = duration == 0.0;
}

std::unique_ptr<PhaseRun> Stand::start(PhaseContext&) const { return std::make_unique<TimedRun>(duration); }

}  // namespace spidar
