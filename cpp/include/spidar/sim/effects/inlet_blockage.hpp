// Thrust lost at a rotor module's duct inlet to the link rod above it: the rod covers a share of
// the inlet that changes as the module tilts relative to its link,
//     T = T_in (1 - eta cos^2 alpha) / (1 - eta),   cos alpha = cos(phi) cos(theta),
// alpha the angle between the thrust axis and the link's z axis (by eq 22 the thrust direction
// in the link frame is [sin theta, -sin phi cos theta, cos phi cos theta]) and eta the share the
// rod takes with the module aligned (alpha = 0), where the URDF's thrust holds (the factor is 1
// there and 1 / (1 - eta) with the module turned away). The controller does not know it.
//
// Contract
// - Acts in the thrust pipeline's scale stage, after the thrust spread, from the gimbal angles at
//   the step's start.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

struct InletBlockageSettings {
  double inlet_blockage = 0.0;  ///< eta: share of the inlet's thrust the rod takes with the module aligned

  template <class V>
  static void fields(V&& v) {
    v(&InletBlockageSettings::inlet_blockage,
      {"inlet_blockage", "", "[0, 0.5]; 0: none",
       "share of a module's thrust the link rod takes at its inlet with the module aligned"});
  }
};

class InletBlockage final : public Component {
 public:
  using Settings = InletBlockageSettings;
  static std::unique_ptr<InletBlockage> make(const SimulationConfig& cfg, const RobotModel& model);
  InletBlockage(double eta, int num_joints, int num_rotors);

  const char* name() const override { return "inlet_blockage"; }
  void scale_thrust(RotorThrust& rotors, const SimView& view) override;

  /// The factor on a module's thrust at vectoring angles phi, theta (rad).
  double factor(double phi, double theta) const;

 private:
  double eta_;
  int nj_, nr_;
};

}  // namespace spidar
