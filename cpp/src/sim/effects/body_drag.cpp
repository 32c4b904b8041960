// Body drag (spidar/sim/effects/body_drag.hpp).
#include "spidar/sim/effects/body_drag.hpp"

#include <cmath>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<BodyDrag> BodyDrag::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!(cfg.body_drag_area > 0.0)) return nullptr;
  return std::make_unique<BodyDrag>(cfg);
}

void BodyDrag::body_wrench(SimView& view) {
  // Quadratic drag at the base's centre of mass; |v| summed in x, y, z order, as the
  // physics engine's own vector length.
  const Eigen::Vector3d v = view.base_com_velocity();
  const double speed = std::sqrt(v.x() * v.x() + v.y() * v.y() + v.z() * v.z());
  const double k = -0.5 * settings_.air_density * settings_.body_drag_area * speed;
  view.add_base_force(Eigen::Vector3d(v.x() * k, v.y() * k, v.z() * k));
}

}  // namespace spidar
