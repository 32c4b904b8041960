#include "spidar/mission/control.hpp"

#include <cmath>

namespace spidar {
namespace {

class ControlRun final : public TimedRun {
 public:
  explicit ControlRun(const Control& p) : TimedRun(p.duration), p_(p) {}
  bool sees_commands() const override { return true; }
  bool after_commands(PhaseContext&, ControlTick& tick) override { return p_.callback(tick); }

 private:
  const Control& p_;
};

}  // namespace

void Control::check(const RobotModel&, const MissionSettings&, MissionState& st) const {
  if (!callback) throw ModelError("callback is not set (a callable taking the ControlTick)");
  validate_fields(*this);
  st.bounded &= std::isfinite(duration);
  st.instant = duration == 0.0;
}

std::unique_ptr<PhaseRun> Control::start(PhaseContext&) const { return std::make_unique<ControlRun>(*this); }

}  // namespace spidar
