// Thrust-coefficient spread between rotors: rotor i gives (1 + e_i) times the thrust it is
// commanded (and applies with lag and noise), e_i ~ N(0, thrust_spread_std) drawn once per
// construction from the seed (stream tag 0x5), the factor at least 0.2. The controller does
// not know e_i.
//
// Contract
// - Acts in the thrust pipeline's scale stage, first (on the clamped thrust).
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

struct ThrustSpreadSettings {
  double thrust_spread_std = 0.0;  ///< relative std of each rotor's thrust against its command

  template <class V>
  static void fields(V&& v) {
    v(&ThrustSpreadSettings::thrust_spread_std,
      {"thrust_spread_std", "", "[0, 0.5]; 0: none",
       "relative std of each rotor's thrust against its command, drawn once from seed"});
  }
};

class ThrustSpread final : public Component {
 public:
  using Settings = ThrustSpreadSettings;
  static constexpr std::uint64_t kStream = 0x5;
  static std::unique_ptr<ThrustSpread> make(const SimulationConfig& cfg, const RobotModel& model);
  ThrustSpread(double std, std::uint64_t seed, int num_rotors);

  const char* name() const override { return "thrust_spread"; }
  void scale_thrust(RotorThrust& rotors, const SimView& view) override;

  const Eigen::VectorXd& scale() const { return scale_; }  ///< 1 + e_i per rotor

 private:
  Eigen::VectorXd scale_;
};

}  // namespace spidar
