// Rotor dynamics: first-order lag or the motor model (spidar/sim/effects/rotor_dynamics.hpp).
#include "spidar/sim/effects/rotor_dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

constexpr double kRpm = 2.0 * 3.14159265358979323846 / 60.0;  // rad/s per rev/min

}  // namespace

double RotorMotor::torque_constant() const { return 1.0 / (kv * kRpm); }

double RotorMotor::speed_for_thrust(double rotor_thrust) const {
  return std::sqrt(std::max(rotor_thrust, 0.0) / thrust_coefficient);
}

double RotorMotor::duty_for_speed(double speed, double voltage) const {
  // d V = w / Kv + R i with Kt i = k_Q w^2.
  const double kt = torque_constant();
  const double back_emf = speed * kt;  // w / Kv, volts (Kv in rad/s per volt = 1 / Kt)
  const double current = torque_coefficient * speed * speed / kt;
  return std::clamp((back_emf + resistance * current) / voltage, 0.0, 1.0);
}

double RotorMotor::time_constant(double speed) const {
  const double kt = torque_constant();
  return inertia / (kt * kt / resistance + 2.0 * torque_coefficient * std::abs(speed));
}

double RotorMotor::step(double speed, double duty, double voltage, double dt) const {
  const double kt = torque_constant();
  auto accel = [&](double w) {
    const double current = (duty * voltage - kt * w) / resistance;
    return (kt * current - torque_coefficient * w * std::abs(w)) / inertia;
  };
  const double k1 = accel(speed);
  const double k2 = accel(speed + 0.5 * dt * k1);
  const double k3 = accel(speed + 0.5 * dt * k2);
  const double k4 = accel(speed + dt * k3);
  return std::max(0.0, speed + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
}

void RotorDynamicsSettings::check_relations(const std::string& prefix) const {
  if (!motor_model) return;
  RotorMotor::fields([&](auto member, const Field& f) {
    const double value = rotor_motor.*member;
    if (!(value > 0.0)) refuse_field(prefix + "rotor_motor." + f.name, value, f.unit, "> 0 with motor_model on");
  });
}

std::unique_ptr<RotorDynamics> RotorDynamics::make(const SimulationConfig& cfg, const RobotModel& model) {
  if (!cfg.rotor_lag && !cfg.motor_model) return nullptr;
  return std::make_unique<RotorDynamics>(cfg, cfg, model, cfg.dt);
}

RotorDynamics::RotorDynamics(const Settings& settings, const BatterySettings& battery, const RobotModel& model,
                             double dt)
    : settings_(settings), battery_(battery), dt_(dt) {
  const int nr = model.num_rotors();
  alpha_.resize(nr);
  for (int r = 0; r < nr; ++r) {
    const double tc = model.description().rotors[r].time_constant;
    alpha_[r] = tc > 0.0 ? 1.0 - std::exp(-dt / tc) : 1.0;
  }
  state_.setZero(nr);
  speed_.setZero(nr);
}

void RotorDynamics::reset(const ResetState& reset, const SimView&) {
  state_ = reset.thrust;
  speed_.setZero(state_.size());
  if (settings_.motor_model)
    for (Eigen::Index r = 0; r < state_.size(); ++r) speed_[r] = settings_.rotor_motor.speed_for_thrust(0.5 * state_[r]);
}

void RotorDynamics::rotor_response(RotorThrust& rotors, const SimView& view) {
  if (settings_.motor_model) {
    // Two rotors share the module's thrust; the duty holds the command at this voltage.
    const RotorMotor& m = settings_.rotor_motor;
    const double v = battery_.voltage(view.steps(), dt_);
    for (Eigen::Index r = 0; r < state_.size(); ++r) {
      const double duty = m.duty_for_speed(m.speed_for_thrust(0.5 * rotors.thrust[r]), v);
      speed_[r] = m.step(speed_[r], duty, v, dt_);
      state_[r] = 2.0 * m.thrust_coefficient * speed_[r] * speed_[r];
      rotors.thrust[r] = state_[r];
    }
    return;
  }
  // First-order lag, exact for a command held over the step.
  for (Eigen::Index r = 0; r < state_.size(); ++r) {
    state_[r] = state_[r] + alpha_[r] * (rotors.thrust[r] - state_[r]);
    rotors.thrust[r] = state_[r];
  }
}

}  // namespace spidar
