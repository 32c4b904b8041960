// Aerodynamic drag of the body in still air, -1/2 rho C_d A |v| v at the base's centre of
// mass with v its velocity: body_drag_area = C_d A, air_density rho.
//
// Contract
// - A force on the base body before each step, from the velocity at its start; off when
//   body_drag_area is 0.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

struct BodyDragSettings {
  double body_drag_area = 0.0;  ///< C_d A, m^2 (0: none)
  double air_density = 1.225;   ///< kg/m^3

  template <class V>
  static void fields(V&& v) {
    using S = BodyDragSettings;
    v(&S::body_drag_area, {"body_drag_area", "m^2", ">= 0; 0: none",
                           "C_d A of the body's quadratic drag at the base"});
    v(&S::air_density, {"air_density", "kg/m^3", "> 0", "density of the air"});
  }
};

class BodyDrag final : public Component {
 public:
  using Settings = BodyDragSettings;
  static std::unique_ptr<BodyDrag> make(const SimulationConfig& cfg, const RobotModel& model);
  explicit BodyDrag(const Settings& settings) : settings_(settings) {}

  const char* name() const override { return "body_drag"; }
  void body_wrench(SimView& view) override;

 private:
  Settings settings_;
};

}  // namespace spidar
