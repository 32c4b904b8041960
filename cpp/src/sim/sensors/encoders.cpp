// Joint and gimbal encoders (spidar/sim/sensors/encoders.hpp).
#include "spidar/sim/sensors/encoders.hpp"

#include "spidar/sim/sensors/sensors.hpp"
#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<Encoders> Encoders::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!cfg.encoder_noise && !cfg.servo_model) return nullptr;
  return std::make_unique<Encoders>(cfg);
}

void Encoders::read_ideal(const SimView& view, SensorReadings& out) {
  const int nj = view.model().num_joints(), nr = view.model().num_rotors();
  out.q.resize(nj);
  out.q_dot.resize(nj);
  out.phi.resize(nr);
  out.phi_dot.resize(nr);
  out.theta.resize(nr);
  out.theta_dot.resize(nr);
  for (int k = 0; k < nj; ++k) {
    out.q[k] = view.joint_angle(k);
    out.q_dot[k] = view.joint_rate(k);
  }
  for (int r = 0; r < nr; ++r) {
    out.phi[r] = view.joint_angle(nj + r);
    out.phi_dot[r] = view.joint_rate(nj + r);
    out.theta[r] = view.joint_angle(nj + nr + r);
    out.theta_dot[r] = view.joint_rate(nj + nr + r);
  }
}

void Encoders::reset(const ResetState& reset, const SimView&) {
  const RobotState& s = reset.state;
  reading_.q = s.q;
  reading_.phi = s.phi;
  reading_.theta = s.theta;
  reading_.q_dot.setZero(s.q.size());
  reading_.phi_dot.setZero(s.phi.size());
  reading_.theta_dot.setZero(s.theta.size());
}

void Encoders::sample(const SimView& view) {
  const int nj = view.model().num_joints(), nr = view.model().num_rotors();
  const bool noisy = settings_.encoder_noise;
  auto read = [&](int servo, double& angle, double& rate) {
    view.servo_encoder(servo, angle, rate);
    if (noisy) {
      angle += settings_.encoder_noise_std * noise_();
      rate += settings_.encoder_velocity_noise_std * noise_();
    }
  };
  for (int k = 0; k < nj; ++k) read(k, reading_.q[k], reading_.q_dot[k]);
  for (int r = 0; r < nr; ++r) {
    read(nj + r, reading_.phi[r], reading_.phi_dot[r]);
    read(nj + nr + r, reading_.theta[r], reading_.theta_dot[r]);
  }
}

void Encoders::read(SensorReadings& out) const { static_cast<EncoderReading&>(out) = reading_; }

}  // namespace spidar
