// Compliant contact of the robot's colliders (the feet in practice): a spring of
// contact_stiffness and a damper of contact_damping per contact, the physics engine's contact
// stiffness and damping (turned into the step's ERP and CFM). Both 0: rigid contact.
//
// Contract
// - Acts before the multibody is built (BuildOptions::contact_*), on every collider of the
//   robot; the ground stays rigid. A damper needs its spring.
#pragma once

#include <memory>
#include <string>

#include "spidar/sim/component.hpp"

namespace spidar {

struct CompliantContactSettings {
  double contact_stiffness = 0.0;  ///< N/m (0: rigid)
  double contact_damping = 0.0;    ///< N s/m

  template <class V>
  static void fields(V&& v) {
    using S = CompliantContactSettings;
    v(&S::contact_stiffness, {"contact_stiffness", "N/m", ">= 0; 0: rigid",
                              "compliant contact of the robot's colliders"});
    v(&S::contact_damping, {"contact_damping", "N s/m", ">= 0", "damping of the compliant contact"});
  }
  void check_relations(const std::string& prefix) const;
};

class CompliantContact final : public Component {
 public:
  using Settings = CompliantContactSettings;
  static std::unique_ptr<CompliantContact> make(const SimulationConfig& cfg, const RobotModel& model);
  explicit CompliantContact(const Settings& settings) : settings_(settings) {}

  const char* name() const override { return "compliant_contact"; }
  void configure(BuildOptions& options) override;

 private:
  Settings settings_;
};

}  // namespace spidar
