// Inlet blockage (spidar/sim/effects/inlet_blockage.hpp).
#include "spidar/sim/effects/inlet_blockage.hpp"

#include <cmath>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<InletBlockage> InletBlockage::make(const SimulationConfig& cfg, const RobotModel& model) {
  if (!(cfg.inlet_blockage > 0.0)) return nullptr;
  return std::make_unique<InletBlockage>(cfg.inlet_blockage, model.num_joints(), model.num_rotors());
}

InletBlockage::InletBlockage(double eta, int num_joints, int num_rotors) : eta_(eta), nj_(num_joints), nr_(num_rotors) {}

double InletBlockage::factor(double phi, double theta) const {
  const double c = std::cos(phi) * std::cos(theta);
  return (1.0 - eta_ * c * c) / (1.0 - eta_);
}

// Servo indices: the leg joints, then the gimbal rolls, then the gimbal pitches.
void InletBlockage::scale_thrust(RotorThrust& rotors, const SimView& view) {
  for (int r = 0; r < nr_; ++r) rotors.thrust[r] *= factor(view.joint_angle(nj_ + r), view.joint_angle(nj_ + nr_ + r));
}

}  // namespace spidar
