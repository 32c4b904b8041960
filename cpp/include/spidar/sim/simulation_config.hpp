// Everything that can be set about a Simulation: the physics itself (physics_settings.hpp),
// every hardware effect (effects/effects.hpp) and every sensor (sensors/sensors.hpp), each
// settings struct a base whose fields are flat keys ("sim.rotor_lag", "sim.joint_servo.backlash").
//
// Contract
// - The defaults are ideal: no lag, no noise, sensors sampled every step without latency;
//   `realistic()` gives the reference values of the authors' model.
// - validate(prefix) checks every field against its range (fields()), then the relations
//   between fields; the first refusal throws ModelError naming prefix + key, the value and
//   what is allowed: "sim.joint_servo.backlash = 0.6 rad must be in [0, 0.5]".
#pragma once

#include <string>

#include "spidar/sim/effects/effects.hpp"
#include "spidar/sim/physics_settings.hpp"
#include "spidar/sim/sensors/sensors.hpp"

namespace spidar {

struct SimulationConfig : PhysicsSettings, EffectSettings, SensorSettings {
  template <class V>
  static void fields(V&& v) {
    PhysicsSettings::fields(v);
    EffectSettings::fields(v);
    SensorSettings::fields(v);
  }
  /// The relations of every settings struct (a bound from another field, a value needed only
  /// when a switch is on, a rate bounded by the physics step).
  void check_relations(const std::string& prefix) const {
    EffectSettings::check_relations(prefix, *this);
    SensorSettings::check_relations(prefix, *this);
  }

  /// The reference sensing and actuation of the authors' model: rotor lag and noise on, motion
  /// capture at 100 Hz with 1 mm / 1 mrad noise, encoder noise on. Latency stays 0 (no
  /// reference value).
  static SimulationConfig realistic();
  /// Throws ModelError naming prefix + the first field out of range (or relation broken).
  void validate(const std::string& prefix = "") const;
};

}  // namespace spidar
