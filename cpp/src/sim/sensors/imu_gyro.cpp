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

void ImuGyro::reset(const ResetState&, const SimView& view) { channel_.reset(view.base().w_B); }

void ImuGyro::sample(const SimView& view) { sample_true(view.base().w_B); }

void ImuGyro::read(SensorReadings& out) const { out.w_B = channel_.reading(); }

}  // namespace spidar
