// Joint and gimbal encoders: every physics step, what each servo's encoder reads (the joint,
// or with the servo model its horn, quantised: dynamixel_servo.hpp) plus optional Gaussian
// noise on the angle and the rate, from its own seeded stream (tag 0x3).
//
// Contract
// - Ideal without noise and without the servo model: then it is not built and the readings
//   are the true angles and rates at read time.
// - Draw order per step: the leg joints in URDF order, then per rotor its roll and its pitch;
//   per servo the angle, then the rate.
// - After a reset the readings are the reset angles and zero rates, until the first step.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"

namespace spidar {

struct EncoderSettings {
  bool encoder_noise = false;
  double encoder_noise_std = 0.001;          ///< rad
  double encoder_velocity_noise_std = 0.01;  ///< rad/s

  template <class V>
  static void fields(V&& v) {
    using S = EncoderSettings;
    v(&S::encoder_noise, {"encoder_noise", "", "any", "Gaussian noise on the joint and gimbal encoders"});
    v(&S::encoder_noise_std, {"encoder_noise_std", "rad", ">= 0", "angle noise"});
    v(&S::encoder_velocity_noise_std, {"encoder_velocity_noise_std", "rad/s", ">= 0", "rate noise"});
  }
};

/// Joint and gimbal angles and rates as the encoders read them.
struct EncoderReading {
  Eigen::VectorXd q, q_dot;          ///< N_J, rad and rad/s
  Eigen::VectorXd phi, phi_dot;      ///< N_r
  Eigen::VectorXd theta, theta_dot;  ///< N_r

  template <class V>
  static void fields(V&& v) {
    using S = EncoderReading;
    v(&S::q, {"q", "rad", "any", "(N_J,) leg joints, URDF order"});
    v(&S::q_dot, {"q_dot", "rad/s", "any", "(N_J,)"});
    v(&S::phi, {"phi", "rad", "any", "(N_r,) vectoring roll"});
    v(&S::phi_dot, {"phi_dot", "rad/s", "any", "(N_r,)"});
    v(&S::theta, {"theta", "rad", "any", "(N_r,) vectoring pitch"});
    v(&S::theta_dot, {"theta_dot", "rad/s", "any", "(N_r,)"});
  }
};

class Encoders final : public NoisyComponent<0x3> {
 public:
  using Settings = EncoderSettings;
  using Reading = EncoderReading;
  static std::unique_ptr<Encoders> make(const SimulationConfig& cfg, const RobotModel& model);
  explicit Encoders(const Settings& settings) : settings_(settings) {}
  /// The reading without an encoder model: the true angles and rates now.
  static void read_ideal(const SimView& view, SensorReadings& out);

  const char* name() const override { return "encoders"; }
  void reset(const ResetState& reset, const SimView& view) override;
  void sample(const SimView& view) override;
  void read(SensorReadings& out) const override;

 private:
  Settings settings_;
  EncoderReading reading_;
};

}  // namespace spidar
