// Rotor noise: Gaussian noise on each module's thrust, of the rotor's URDF thrust_noise_std,
// drawn every physics step from its own seeded stream (tag 0x1).
//
// Contract
// - Acts in the thrust pipeline's response stage, after the rotor dynamics; the noisy thrust
//   is then clamped to [0, max_thrust]. A rotor whose std is 0 draws nothing.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

struct RotorNoiseSettings {
  bool rotor_noise = false;  ///< Gaussian thrust noise with each rotor's URDF thrust_noise_std

  template <class V>
  static void fields(V&& v) {
    v(&RotorNoiseSettings::rotor_noise, {"rotor_noise", "", "any", "Gaussian thrust noise (URDF thrust_noise_std)"});
  }
};

class RotorNoise final : public NoisyComponent<0x1> {
 public:
  using Settings = RotorNoiseSettings;
  static std::unique_ptr<RotorNoise> make(const SimulationConfig& cfg, const RobotModel& model);
  explicit RotorNoise(const RobotModel& model);

  const char* name() const override { return "rotor_noise"; }
  void rotor_response(RotorThrust& rotors, const SimView& view) override;

 private:
  Eigen::VectorXd std_;  // N per rotor
};

}  // namespace spidar
