// SimulationConfig (spidar/sim/simulation_config.hpp).
#include "spidar/sim/simulation_config.hpp"

namespace spidar {

SimulationConfig SimulationConfig::realistic() {
  SimulationConfig c;
  c.rotor_lag = true;
  c.rotor_noise = true;
  c.mocap_rate = 100.0;
  c.mocap_noise = true;
  c.encoder_noise = true;
  return c;
}

void SimulationConfig::validate(const std::string& prefix) const { validate_fields(*this, prefix); }

}  // namespace spidar
