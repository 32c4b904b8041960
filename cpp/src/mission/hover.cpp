#include "spidar/mission/hover.hpp"

#include <cmath>

namespace spidar {

void Hover::check(const RobotModel&, const MissionSettings&, MissionState& st) const {
  validate_fields(*this);
  st.bounded &= std::isfinite(duration);
  st.instant = duration == 0.0;
}

std::unique_ptr<PhaseRun> Hover::start(PhaseContext& c) const {
  // The target stands still: a moving phase before may have left a velocity and acceleration.
  CentroidalTarget& cog = c.targets.cog;
  if (target) cog.p_WC = *target;
  cog.v_WC.setZero();
  cog.a_WC.setZero();
  return std::make_unique<TimedRun>(duration);
}

}  // namespace spidar
