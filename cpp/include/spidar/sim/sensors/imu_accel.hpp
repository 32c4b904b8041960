// The flight board's accelerometer (ICM-20948): the specific force of the base origin in B axes,
// f_B = R_WB^T (a_W - g_W), a_W the base origin's acceleration over the last physics step
// (the change of its velocity over dt), plus white noise of imu_accel_noise_density sampled
// every physics step (its own seeded stream, tag 0x8), plus a constant bias per axis drawn once
// per construction from the seed (N(0, imu_accel_bias_std), tag 0x9), through a first-order
// low-pass of imu_accel_bandwidth (0: none). As the gyro's, the noise of a density sampled at
// 1/dt has std density sqrt(1 / (2 dt)).
//
// Contract
// - Reads AccelReading::f_B ("base_specific_force", m/s^2, B axes); at rest on the floor it is
//   +g along the base's z (the floor holds the robot up). Off: zero (no accelerometer).
// - After a reset it reads the specific force at rest plus the bias, until the first step.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"
#include "spidar/sim/sensors/imu_channel.hpp"

namespace spidar {

struct ImuAccelSettings {
  bool imu_accel = false;
  double imu_accel_noise_density = 2.2555e-3;  ///< m/s^2/sqrt(Hz) (230 ug/sqrt(Hz))
  double imu_accel_bias_std = 0.0;             ///< m/s^2 per axis
  double imu_accel_bandwidth = 0.0;            ///< Hz, 3 dB (0: none)

  template <class V>
  static void fields(V&& v) {
    using S = ImuAccelSettings;
    v(&S::imu_accel, {"imu_accel", "", "any", "the base's specific force from the flight board's accelerometer"});
    v(&S::imu_accel_noise_density, {"imu_accel_noise_density", "m/s^2/sqrt(Hz)", ">= 0", "noise density"});
    v(&S::imu_accel_bias_std, {"imu_accel_bias_std", "m/s^2", ">= 0", "per axis, drawn once from seed"});
    v(&S::imu_accel_bandwidth, {"imu_accel_bandwidth", "Hz", ">= 0; 0: none",
                                "3 dB of the accelerometer's first-order low-pass"});
  }
  ImuChannelSpec channel() const { return {imu_accel_noise_density, imu_accel_bias_std, imu_accel_bandwidth}; }
};

/// The accelerometer's part of the readings.
struct AccelReading {
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();  ///< specific force of the base origin, B axes

  template <class V>
  static void fields(V&& v) {
    v(&AccelReading::f_B, {"base_specific_force", "m/s^2", "any", "(3,) accelerometer: a - g of the base, B axes"});
  }
};

class ImuAccel final : public ImuSensor<0x8, 0x9> {
 public:
  using Settings = ImuAccelSettings;
  static std::unique_ptr<ImuAccel> make(const SimulationConfig& cfg, const RobotModel& model);
  ImuAccel(const Settings& s, double dt, std::uint64_t seed) : ImuSensor(s.channel(), dt, seed), dt_(dt) {}
  /// Without an accelerometer the reading is zero.
  static void read_ideal(const SimView&, SensorReadings& out);

  const char* name() const override { return "imu_accel"; }
  void reset(const ResetState& reset, const SimView& view) override;
  void sample(const SimView& view) override;
  void read(SensorReadings& out) const override;

 private:
  Eigen::Vector3d v_last_ = Eigen::Vector3d::Zero();  // the base origin's velocity at the last sample, W
  double dt_;
};

}  // namespace spidar
