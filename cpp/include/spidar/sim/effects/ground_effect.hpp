// Ground effect on every rotor module at the height of its thrust frame: Cheeseman and
// Bennett (1955), T_IGE / T_OGE = 1 / (1 - (R / 4z)^2), with z the rotor's height above the
// floor and R its radius, held at its value at z = R / 2 below that height (the model is not
// meant for z < R / 2). The floor is the terrain's top surface straight under the rotor (none
// there: no ground effect).
//
// Contract
// - Acts in the thrust pipeline's scale stage, after the thrust spread, from the thrust
//   frame's height at the start of the step. rotor_radius is also the downwash's.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

/// Thrust ratio in / out of ground effect at rotor height z above the floor, rotor radius R
/// (held at z = R / 2 below that; 1 for R <= 0).
double ground_effect_ratio(double z, double radius);

struct GroundEffectSettings {
  bool ground_effect = false;
  double rotor_radius = 0.0635;  ///< m (5-inch propellers)

  template <class V>
  static void fields(V&& v) {
    using S = GroundEffectSettings;
    v(&S::ground_effect, {"ground_effect", "", "any", "Cheeseman-Bennett ground effect"});
    v(&S::rotor_radius, {"rotor_radius", "m", "> 0", "propeller radius (ground effect, downwash)"});
  }
};

class GroundEffect final : public Component {
 public:
  using Settings = GroundEffectSettings;
  static std::unique_ptr<GroundEffect> make(const SimulationConfig& cfg, const RobotModel& model);
  explicit GroundEffect(double radius) : radius_(radius) {}

  const char* name() const override { return "ground_effect"; }
  void scale_thrust(RotorThrust& rotors, const SimView& view) override;

 private:
  double radius_;
};

}  // namespace spidar
