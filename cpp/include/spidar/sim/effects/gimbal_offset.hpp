// Gimbal zero offsets: each module's vectoring angles stand off what its encoders read by a
// constant (assembly, belt tension, the module's flex), so its thrust leaves along
//     d_L = f(phi + dphi_i, theta + dtheta_i),  f(phi, theta) = Rx(phi) Ry(theta) e_z  (eq 22)
// instead of f(phi, theta), phi and theta the joints' angles (what the servos hold and the
// encoders read). dphi_i, dtheta_i ~ N(0, gimbal_offset_std) are drawn once per construction
// from the seed (stream tag 0xA). The controller does not know them.
//
// Contract
// - A rotor_push: with thrust T, the force T R_WL (d_L - f(phi, theta)) at the rotor's origin,
//   on the body of its thrust frame, turns the Simulation's T along +z of thrust{i} into T d_L.
//   The module's origin is not moved (a 1 deg roll offset moves it by 0.45 mm).
#pragma once

#include <cstdint>
#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

struct GimbalOffsetSettings {
  double gimbal_offset_std = 0.0;  ///< rad, std of each gimbal axis's zero offset

  template <class V>
  static void fields(V&& v) {
    v(&GimbalOffsetSettings::gimbal_offset_std,
      {"gimbal_offset_std", "rad", "[0, 0.2]; 0: none",
       "std of each gimbal roll and pitch zero offset against its encoder, drawn once from seed"});
  }
};

class GimbalOffset final : public Component {
 public:
  using Settings = GimbalOffsetSettings;
  static constexpr std::uint64_t kStream = 0xA;
  static std::unique_ptr<GimbalOffset> make(const SimulationConfig& cfg, const RobotModel& model);
  GimbalOffset(double std, std::uint64_t seed, const RobotModel& model);

  const char* name() const override { return "gimbal_offset"; }
  void rotor_push(int rotor, double thrust, SimView& view) override;

  const Eigen::VectorXd& roll_offset() const { return d_phi_; }    ///< dphi_i, rad
  const Eigen::VectorXd& pitch_offset() const { return d_theta_; }  ///< dtheta_i, rad

 private:
  int nj_, nr_;
  std::vector<int> thrust_link_;
  Eigen::VectorXd d_phi_, d_theta_;
};

}  // namespace spidar
