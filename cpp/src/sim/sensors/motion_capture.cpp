// Motion capture of the base (spidar/sim/sensors/motion_capture.hpp).
#include "spidar/sim/sensors/motion_capture.hpp"

#include <cmath>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

void MotionCaptureSettings::check_relations(const std::string& prefix, const PhysicsSettings& physics) const {
  if (mocap_rate * physics.dt > 1.0 + 1e-9)
    refuse_field(prefix + "mocap_rate", mocap_rate, "Hz",
                 "at most the physics rate 1 / dt = " + value_text(1.0 / physics.dt) + " Hz (0: every step)");
}

std::unique_ptr<MotionCapture> MotionCapture::make(const SimulationConfig& cfg, const RobotModel&) {
  auto mocap = std::make_unique<MotionCapture>(cfg, cfg.dt);
  if (cfg.mocap_rate == 0.0 && mocap->latency_steps_ == 0 && !cfg.mocap_noise) return nullptr;
  return mocap;
}

MotionCapture::MotionCapture(const Settings& settings, double dt)
    : settings_(settings), dt_(dt), latency_steps_(static_cast<int>(std::lround(settings.mocap_latency / dt))) {}

void MotionCapture::read_ideal(const SimView& view, SensorReadings& out) {
  const BaseSample b = view.base();
  out.mocap_time = b.time;
  out.p_WB = b.p_WB;
  out.R_WB = b.R_WB;
  out.v_WB = b.v_WB;
  out.w_B = b.w_B;
}

// Starts from the reset state, noise-free (no draw: a reset does not move the stream).
void MotionCapture::reset(const ResetState&, const SimView& view) {
  const BaseSample now = view.base();
  delay_line_.assign(latency_steps_ + 1, now);
  head_ = 0;
  held_ = now;
}

// Delay line of true samples, sampled at the rate, noise, hold.
void MotionCapture::sample(const SimView& view) {
  head_ = (head_ + 1) % static_cast<int>(delay_line_.size());
  delay_line_[head_] = view.base();
  bool due = true;
  if (settings_.mocap_rate > 0.0) {
    const long long steps = view.steps();
    const double k_now = std::floor(static_cast<double>(steps) * dt_ * settings_.mocap_rate + 1e-9);
    const double k_before = std::floor(static_cast<double>(steps - 1) * dt_ * settings_.mocap_rate + 1e-9);
    due = k_now > k_before;
  }
  if (!due) return;
  held_ = delay_line_[(head_ + 1) % static_cast<int>(delay_line_.size())];  // the oldest
  if (!settings_.mocap_noise) return;
  Eigen::Vector3d dp, dr, dv, dw;
  for (int i = 0; i < 3; ++i) dp[i] = noise_();
  for (int i = 0; i < 3; ++i) dr[i] = noise_();
  for (int i = 0; i < 3; ++i) dv[i] = noise_();
  for (int i = 0; i < 3; ++i) dw[i] = noise_();
  held_.p_WB += settings_.mocap_position_noise_std * dp;
  dr *= settings_.mocap_rotation_noise_std;
  if (dr.norm() > 0.0) held_.R_WB = (held_.R_WB * Eigen::AngleAxisd(dr.norm(), dr.normalized())).normalized();
  held_.v_WB += settings_.mocap_linear_velocity_noise_std * dv;
  held_.w_B += settings_.mocap_angular_velocity_noise_std * dw;
}

void MotionCapture::read(SensorReadings& out) const {
  out.mocap_time = held_.time;
  out.p_WB = held_.p_WB;
  out.R_WB = held_.R_WB;
  out.v_WB = held_.v_WB;
  out.w_B = held_.w_B;
}

}  // namespace spidar
