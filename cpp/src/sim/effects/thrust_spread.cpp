// Thrust spread (spidar/sim/effects/thrust_spread.hpp).
#include "spidar/sim/effects/thrust_spread.hpp"

#include <algorithm>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<ThrustSpread> ThrustSpread::make(const SimulationConfig& cfg, const RobotModel& model) {
  if (!(cfg.thrust_spread_std > 0.0)) return nullptr;
  return std::make_unique<ThrustSpread>(cfg.thrust_spread_std, cfg.seed, model.num_rotors());
}

ThrustSpread::ThrustSpread(double std, std::uint64_t seed, int num_rotors) : scale_(num_rotors) {
  NormalStream unit;
  unit.restart(seed, kStream);
  for (int r = 0; r < num_rotors; ++r) scale_[r] = std::max(0.2, 1.0 + std * unit());
}

void ThrustSpread::scale_thrust(RotorThrust& rotors, const SimView&) {
  for (Eigen::Index r = 0; r < scale_.size(); ++r) rotors.thrust[r] *= scale_[r];
}

}  // namespace spidar
