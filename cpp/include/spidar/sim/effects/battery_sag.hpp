// Battery sag: the largest thrust of each module follows the pack voltage,
//   min(URDF max_thrust, battery_max_thrust (v / battery_full_voltage)^2),
//   v = battery_voltage - battery_drain_rate t,
// since thrust ~ rotor speed^2 ~ voltage^2 at full throttle. The pack voltage is also the
// one the motor model (rotor_dynamics.hpp) drives the rotors with, with or without the sag.
//
// Contract
// - Acts in the thrust pipeline's limit stage: it lowers RotorThrust::max_thrust, to which
//   the command and the thrust are then clamped.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

/// Largest thrust at pack voltage v, from the largest thrust at full voltage (thrust ~ v^2).
double battery_max_thrust(double max_thrust_full, double v, double v_full);

struct BatterySettings {
  bool battery_sag = false;
  double battery_voltage = 25.2;       ///< V at t = 0
  double battery_full_voltage = 25.2;  ///< V (6S full)
  double battery_drain_rate = 0.0;     ///< V/s
  double battery_max_thrust = 40.52;   ///< N per module at full voltage

  /// The pack voltage after `steps` physics steps of dt, V.
  double voltage(long long steps, double dt) const {
    return battery_voltage - battery_drain_rate * static_cast<double>(steps) * dt;
  }

  template <class V>
  static void fields(V&& v) {
    using S = BatterySettings;
    v(&S::battery_sag, {"battery_sag", "", "any", "largest thrust follows the pack voltage"});
    v(&S::battery_voltage, {"battery_voltage", "V", "> 0", "pack voltage at t = 0"});
    v(&S::battery_full_voltage, {"battery_full_voltage", "V", "> 0", "pack voltage when full"});
    v(&S::battery_drain_rate, {"battery_drain_rate", "V/s", ">= 0", "linear fall of the pack voltage"});
    v(&S::battery_max_thrust, {"battery_max_thrust", "N", "> 0", "largest thrust per module at full voltage"});
  }
  void check_relations(const std::string& prefix) const;
};

class BatterySag final : public Component {
 public:
  using Settings = BatterySettings;
  static std::unique_ptr<BatterySag> make(const SimulationConfig& cfg, const RobotModel& model);
  BatterySag(const Settings& settings, double dt) : settings_(settings), dt_(dt) {}

  const char* name() const override { return "battery_sag"; }
  void limit_thrust(RotorThrust& rotors, const SimView& view) override;

 private:
  Settings settings_;
  double dt_;
};

}  // namespace spidar
