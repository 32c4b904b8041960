// Battery sag (spidar/sim/effects/battery_sag.hpp).
#include "spidar/sim/effects/battery_sag.hpp"

#include <algorithm>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

double battery_max_thrust(double max_thrust_full, double v, double v_full) {
  const double ratio = std::max(v, 0.0) / v_full;
  return max_thrust_full * ratio * ratio;
}

void BatterySettings::check_relations(const std::string& prefix) const {
  if (battery_voltage > battery_full_voltage)
    refuse_field(prefix + "battery_voltage", battery_voltage, "V",
                 "at most battery_full_voltage = " + value_text(battery_full_voltage) + " V");
}

std::unique_ptr<BatterySag> BatterySag::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!cfg.battery_sag) return nullptr;
  return std::make_unique<BatterySag>(cfg, cfg.dt);
}

void BatterySag::limit_thrust(RotorThrust& rotors, const SimView& view) {
  const double v = settings_.voltage(view.steps(), dt_);
  const double limit = battery_max_thrust(settings_.battery_max_thrust, v, settings_.battery_full_voltage);
  for (Eigen::Index r = 0; r < rotors.max_thrust.size(); ++r) rotors.max_thrust[r] = std::min(rotors.max_thrust[r], limit);
}

}  // namespace spidar
