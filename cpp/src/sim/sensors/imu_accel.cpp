// The flight board's accelerometer (spidar/sim/sensors/imu_accel.hpp).
#include "spidar/sim/sensors/imu_accel.hpp"

#include <cmath>

#include "spidar/sim/sensors/sensors.hpp"
#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<ImuAccel> ImuAccel::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!cfg.imu_accel) return nullptr;
  return std::make_unique<ImuAccel>(cfg, cfg.dt, cfg.seed);
}

ImuAccel::ImuAccel(const Settings& settings, double dt, std::uint64_t seed) : dt_(dt) {
  NormalStream unit;
  unit.restart(seed, kBiasStream);
  for (int i = 0; i < 3; ++i) bias_[i] = settings.imu_accel_bias_std * unit();
  sample_std_ = settings.imu_accel_noise_density * std::sqrt(0.5 / dt);
  alpha_ = settings.imu_accel_bandwidth > 0.0 ? 1.0 - std::exp(-2.0 * EIGEN_PI * settings.imu_accel_bandwidth * dt)
                                              : 1.0;
}

// At rest after a reset: the specific force is -g in B axes.
void ImuAccel::reset(const ResetState&, const SimView& view) {
  const BaseSample b = view.base();
  v_last_ = b.v_WB;
  f_B_ = b.R_WB.conjugate() * Eigen::Vector3d(-gravity_W()) + bias_;
}

// The step's mean acceleration minus gravity, in B axes, + noise + bias, then the low-pass.
void ImuAccel::sample(const SimView& view) {
  const BaseSample b = view.base();
  const Eigen::Vector3d a_W = (b.v_WB - v_last_) / dt_;
  v_last_ = b.v_WB;
  Eigen::Vector3d n;
  for (int i = 0; i < 3; ++i) n[i] = noise_();
  const Eigen::Vector3d f = b.R_WB.conjugate() * Eigen::Vector3d(a_W - gravity_W());
  f_B_ += alpha_ * (f + sample_std_ * n + bias_ - f_B_);
}

void ImuAccel::read(SensorReadings& out) const { out.f_B = f_B_; }

}  // namespace spidar
