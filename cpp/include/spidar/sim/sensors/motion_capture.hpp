// Motion capture of the base: the true base pose and twist through a delay line of whole
// physics steps (mocap_latency), sampled at mocap_rate and held in between, with optional
// Gaussian noise (position per axis in W, rotation per axis in B, both velocities per axis)
// from its own seeded stream (tag 0x2).
//
// Contract
// - Ideal when the rate is 0 (every step), the latency 0 and the noise off: then it is not
//   built and the readings are the true base at read time.
// - The reading's mocap_time is the true time of the pose shown (sample instant minus latency).
// - After a reset it shows the reset state, noise-free, until its first sample.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "spidar/sim/component.hpp"

namespace spidar {

struct MotionCaptureSettings {
  double mocap_rate = 0.0;       ///< Hz; 0 samples every physics step (the real robot: 100)
  double mocap_latency = 0.0;    ///< s, rounded to whole physics steps
  bool mocap_noise = false;
  double mocap_position_noise_std = 0.001;          ///< m
  double mocap_rotation_noise_std = 0.001;          ///< rad, per axis (body frame)
  double mocap_linear_velocity_noise_std = 0.01;    ///< m/s
  double mocap_angular_velocity_noise_std = 0.01;   ///< rad/s

  template <class V>
  static void fields(V&& v) {
    using S = MotionCaptureSettings;
    v(&S::mocap_rate, {"mocap_rate", "Hz", ">= 0; 0: every physics step", "motion-capture rate"});
    v(&S::mocap_latency, {"mocap_latency", "s", "[0, 1]", "motion-capture delay, rounded to whole steps"});
    v(&S::mocap_noise, {"mocap_noise", "", "any", "Gaussian noise on the motion capture"});
    v(&S::mocap_position_noise_std, {"mocap_position_noise_std", "m", ">= 0", "per axis"});
    v(&S::mocap_rotation_noise_std, {"mocap_rotation_noise_std", "rad", ">= 0", "per axis (body frame)"});
    v(&S::mocap_linear_velocity_noise_std, {"mocap_linear_velocity_noise_std", "m/s", ">= 0", "per axis"});
    v(&S::mocap_angular_velocity_noise_std,
      {"mocap_angular_velocity_noise_std", "rad/s", ">= 0", "per axis (body frame)"});
  }
  /// A camera system samples at most once per physics step.
  void check_relations(const std::string& prefix, const PhysicsSettings& physics) const;
};

/// The base as the motion capture shows it (held between samples).
struct MocapReading {
  double mocap_time = 0.0;   ///< true time of the pose shown (sample instant minus latency), s
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();   ///< W
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();    ///< B axes

  template <class V>
  static void fields(V&& v) {
    using S = MocapReading;
    v(&S::mocap_time, {"mocap_time", "s", "any", "true time of the pose shown (sample instant minus latency)"});
    v(&S::p_WB, {"base_position", "m", "any", "(3,) base origin in W"});
    v(&S::R_WB, {"base_orientation", "", "any", "(4,) quaternion [x, y, z, w] of B in W"});
    v(&S::v_WB, {"base_velocity", "m/s", "any", "(3,) velocity of the base origin, W"});
    v(&S::w_B, {"base_angular_velocity", "rad/s", "any", "(3,) base angular velocity, B axes"});
  }
};

class MotionCapture final : public NoisyComponent<0x2> {
 public:
  using Settings = MotionCaptureSettings;
  using Reading = MocapReading;
  static std::unique_ptr<MotionCapture> make(const SimulationConfig& cfg, const RobotModel& model);
  MotionCapture(const Settings& settings, double dt);
  /// The reading without a motion-capture model: the true base now.
  static void read_ideal(const SimView& view, SensorReadings& out);

  const char* name() const override { return "motion_capture"; }
  void reset(const ResetState& reset, const SimView& view) override;
  void sample(const SimView& view) override;
  void read(SensorReadings& out) const override;

 private:
  Settings settings_;
  double dt_;
  int latency_steps_;
  std::vector<BaseSample> delay_line_;  // ring buffer of latency_steps + 1 true samples
  int head_ = 0;
  BaseSample held_;
};

}  // namespace spidar
