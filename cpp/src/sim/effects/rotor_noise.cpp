// Rotor noise (spidar/sim/effects/rotor_noise.hpp).
#include "spidar/sim/effects/rotor_noise.hpp"

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<RotorNoise> RotorNoise::make(const SimulationConfig& cfg, const RobotModel& model) {
  if (!cfg.rotor_noise) return nullptr;
  return std::make_unique<RotorNoise>(model);
}

RotorNoise::RotorNoise(const RobotModel& model) : std_(model.num_rotors()) {
  for (int r = 0; r < model.num_rotors(); ++r) std_[r] = model.description().rotors[r].thrust_noise_std;
}

void RotorNoise::rotor_response(RotorThrust& rotors, const SimView&) {
  for (Eigen::Index r = 0; r < std_.size(); ++r)
    if (std_[r] > 0.0) rotors.thrust[r] += std_[r] * noise_();
}

}  // namespace spidar
