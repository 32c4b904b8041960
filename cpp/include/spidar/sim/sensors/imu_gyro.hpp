// The flight board's gyro (ICM-20948) gives the base angular rate instead of the motion
// capture: the true rate plus white noise of imu_gyro_noise_density, sampled every physics
// step (its own seeded stream, tag 0x6), plus a constant bias per axis drawn once per
// construction from the seed (N(0, imu_gyro_bias_std), tag 0x7), through the gyro's digital
// low-pass (first order, imu_gyro_bandwidth; 0: none). The noise of a density sampled at 1/dt
// has std density sqrt(1 / (2 dt)) over the Nyquist band; the low-pass leaves about
// density sqrt(pi / 2 bandwidth).
//
// Contract
// - Replaces MocapReading::w_B (B axes, rad/s); the rest of the readings are the others'.
// - After a reset it reads the reset rate plus the bias, until the first step.
#pragma once

#include <memory>

#include "spidar/sim/component.hpp"
#include "spidar/sim/sensors/imu_channel.hpp"

namespace spidar {

struct ImuGyroSettings {
  bool imu_gyro = false;
  double imu_gyro_noise_density = 2.618e-4;  ///< rad/s/sqrt(Hz) (0.015 deg/s/sqrt(Hz))
  double imu_gyro_bias_std = 0.0;            ///< rad/s per axis
  double imu_gyro_bandwidth = 51.2;          ///< Hz, 3 dB

  template <class V>
  static void fields(V&& v) {
    using S = ImuGyroSettings;
    v(&S::imu_gyro, {"imu_gyro", "", "any", "the base angular rate from the flight board's gyro"});
    v(&S::imu_gyro_noise_density, {"imu_gyro_noise_density", "rad/s/sqrt(Hz)", ">= 0", "rate noise density"});
    v(&S::imu_gyro_bias_std, {"imu_gyro_bias_std", "rad/s", ">= 0", "per axis, drawn once from seed"});
    v(&S::imu_gyro_bandwidth,
      {"imu_gyro_bandwidth", "Hz", ">= 0; 0: none", "3 dB of the gyro's first-order low-pass"});
  }
  ImuChannelSpec channel() const { return {imu_gyro_noise_density, imu_gyro_bias_std, imu_gyro_bandwidth}; }
};

class ImuGyro final : public ImuSensor<0x6, 0x7> {
 public:
  using Settings = ImuGyroSettings;
  static std::unique_ptr<ImuGyro> make(const SimulationConfig& cfg, const RobotModel& model);
  ImuGyro(const Settings& s, double dt, std::uint64_t seed) : ImuSensor(s.channel(), dt, seed) {}
  /// Without the gyro the rate is the motion capture's: nothing to add.
  static void read_ideal(const SimView&, SensorReadings&) {}

  const char* name() const override { return "imu_gyro"; }
  void reset(const ResetState& reset, const SimView& view) override;
  void sample(const SimView& view) override;
  void read(SensorReadings& out) const override;
};

}  // namespace spidar
