// Compliant contact (spidar/sim/effects/compliant_contact.hpp).
#include "spidar/sim/effects/compliant_contact.hpp"

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

void CompliantContactSettings::check_relations(const std::string& prefix) const {
  if (contact_damping > 0.0 && contact_stiffness == 0.0)
    refuse_field(prefix + "contact_damping", contact_damping, "N s/m",
                 "0 without contact_stiffness (0 and 0: rigid contact)");
}

std::unique_ptr<CompliantContact> CompliantContact::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!(cfg.contact_stiffness > 0.0)) return nullptr;
  return std::make_unique<CompliantContact>(cfg);
}

void CompliantContact::configure(BuildOptions& options) {
  options.contact_stiffness = settings_.contact_stiffness;
  options.contact_damping = settings_.contact_damping;
}

}  // namespace spidar
