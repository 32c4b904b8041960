// Ground effect (spidar/sim/effects/ground_effect.hpp).
#include "spidar/sim/effects/ground_effect.hpp"

#include <algorithm>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

double ground_effect_ratio(double z, double radius) {
  if (!(radius > 0.0)) return 1.0;
  const double zz = std::max(z, 0.5 * radius);
  const double r = radius / (4.0 * zz);
  return 1.0 / (1.0 - r * r);
}

std::unique_ptr<GroundEffect> GroundEffect::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!cfg.ground_effect) return nullptr;
  return std::make_unique<GroundEffect>(cfg.rotor_radius);
}

void GroundEffect::scale_thrust(RotorThrust& rotors, const SimView& view) {
  for (Eigen::Index r = 0; r < rotors.thrust.size(); ++r) {
    const Eigen::Vector3d p = view.rotor_pose(static_cast<int>(r)).translation();
    rotors.thrust[r] *= ground_effect_ratio(p.z() - view.ground_height(p.x(), p.y()), radius_);
  }
}

}  // namespace spidar
