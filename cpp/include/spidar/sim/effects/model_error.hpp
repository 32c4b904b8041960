// Model error: the simulated robot differs from the URDF the controller's model uses. Each
// link's mass and inertia are scaled by 1 + N(0, mass_error_std) (at least 0.2), its COM
// moved by N(0, com_error_std) per axis; drawn once per construction from the seed (stream
// tag 0x4), link by link in description order.
//
// Contract
// - Acts before the multibody is built (BuildOptions::inertials); massless links keep their
//   values. Off when both stds are 0.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

struct ModelErrorSettings {
  double mass_error_std = 0.0;  ///< relative
  double com_error_std = 0.0;   ///< m per axis

  template <class V>
  static void fields(V&& v) {
    using S = ModelErrorSettings;
    v(&S::mass_error_std, {"mass_error_std", "", ">= 0",
                           "relative std of each link's mass (and inertia) in the simulated robot"});
    v(&S::com_error_std, {"com_error_std", "m", ">= 0",
                          "std of each link's COM offset per axis in the simulated robot"});
  }
};

class MassPropertyError final : public Component {
 public:
  using Settings = ModelErrorSettings;
  static constexpr std::uint64_t kStream = 0x4;
  static std::unique_ptr<MassPropertyError> make(const SimulationConfig& cfg, const RobotModel& model);
  MassPropertyError(const Settings& settings, std::uint64_t seed) : settings_(settings), seed_(seed) {}

  const char* name() const override { return "model_error"; }
  void configure(BuildOptions& options) override;

 private:
  Settings settings_;
  std::uint64_t seed_;
};

}  // namespace spidar
