// Model error (spidar/sim/effects/model_error.hpp).
#include "spidar/sim/effects/model_error.hpp"

#include <algorithm>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<MassPropertyError> MassPropertyError::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!(cfg.mass_error_std > 0.0) && !(cfg.com_error_std > 0.0)) return nullptr;
  return std::make_unique<MassPropertyError>(cfg, cfg.seed);
}

void MassPropertyError::configure(BuildOptions& options) {
  NormalStream unit;
  unit.restart(seed_, kStream);
  for (Inertial& in : options.inertials) {
    if (in.mass <= 0.0) continue;
    if (settings_.mass_error_std > 0.0) {
      const double scale = std::max(0.2, 1.0 + settings_.mass_error_std * unit());
      in.mass *= scale;
      in.inertia *= scale;
    }
    if (settings_.com_error_std > 0.0)
      for (int a = 0; a < 3; ++a) in.com[a] += settings_.com_error_std * unit();
  }
}

}  // namespace spidar
