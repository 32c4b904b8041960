// The flight board's gyro (spidar/sim/sensors/imu_gyro.hpp).
#include "spidar/sim/sensors/imu_gyro.hpp"

#include <cmath>

#include "spidar/sim/sensors/sensors.hpp"
#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<ImuGyro> ImuGyro::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!cfg.imu_gyro) return nullptr;
  return std::make_unique<ImuGyro>(cfg, cfg.dt, cfg.seed);
}

ImuGyro::ImuGyro(const Settings& settings, double dt, std::uint64_t seed) {
  NormalStream unit;
  unit.restart(seed, kBiasStream);
  for (int i = 0; i < 3; ++i) bias_[i] = settings.imu_gyro_bias_std * unit();
  sample_std_ = settings.imu_gyro_noise_density * std::sqrt(0.5 / dt);
  alpha_ = settings.imu_gyro_bandwidth > 0.0 ? 1.0 - std::exp(-2.0 * EIGEN_PI * settings.imu_gyro_bandwidth * dt) : 1.0;
}

void ImuGyro::reset(const ResetState&, const SimView& view) { w_B_ = view.base().w_B + bias_; }

// Rate + white noise + bias, then the first-order low-pass.
void ImuGyro::sample(const SimView& view) {
  const Eigen::Vector3d w_true = view.base().w_B;
  Eigen::Vector3d n;
  for (int i = 0; i < 3; ++i) n[i] = noise_();
  w_B_ += alpha_ * (w_true + sample_std_ * n + bias_ - w_B_);
}

void ImuGyro::read(SensorReadings& out) const { out.w_B = w_B_; }

}  // namespace spidar
