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

// At rest after a reset: the specific force is -g in B axes.
void ImuAccel::reset(const ResetState&, const SimView& view) {
  const BaseSample b = view.base();
  v_last_ = b.v_WB;
  channel_.reset(b.R_WB.conjugate() * Eigen::Vector3d(-gravity_W()));
}

// The step's mean acceleration minus gravity, in B axes.
void ImuAccel::sample(const SimView& view) {
  const BaseSample b = view.base();
  const Eigen::Vector3d a_W = (b.v_WB - v_last_) / dt_;
  v_last_ = b.v_WB;
  sample_true(b.R_WB.conjugate() * Eigen::Vector3d(a_W - gravity_W()));
}

void ImuAccel::read_ideal(const SimView&, SensorReadings& out) { out.f_B.setZero(); }

void ImuAccel::read(SensorReadings& out) const { out.f_B = channel_.reading(); }

}  // namespace spidar
