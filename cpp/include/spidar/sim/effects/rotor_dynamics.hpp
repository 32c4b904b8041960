// Rotor dynamics: how a module's thrust follows its clamped command. Either a first-order lag
// with each rotor's URDF time_constant (rotor_lag), exact for a command held over the step,
// or the motor model (motor_model), which wins when both are on:
// - RotorMotor: each module's two rotors as brushless DC motors driven by a voltage
//   (ESC duty d times the pack voltage V), J w' = Kt i - k_Q w^2, i = (d V - w / Kv) / R,
//   thrust k_T w^2 per rotor; the duty for a commanded thrust is the steady-state one at the
//   present voltage (the flight board's voltage-compensated thrust-to-PWM map). Linearised
//   about w0 the speed's time constant is J / (Kt^2 / R + 2 k_Q w0): it follows from the
//   rotor's inertia and speed instead of being set. The voltage is the pack's
//   (battery_sag.hpp), falling at battery_drain_rate whether or not the sag is on.
//
// Contract
// - Acts in the thrust pipeline's response stage, first (before the noise). Its state (the
//   lagged thrust, the rotor speeds) starts at the reset's thrust: zero, or already running.
#pragma once

#include <memory>
#include <string>

#include "spidar/sim/component.hpp"
#include "spidar/sim/effects/battery_sag.hpp"

namespace spidar {

/// Brushless motor and propeller of one rotor (a module has two, each giving half its thrust).
struct RotorMotor {
  double kv = 1550.0;                 ///< rev/min per volt (paper Table I)
  double resistance = 0.0;            ///< winding resistance, ohm (0: not set)
  double inertia = 0.0;               ///< rotor bell and propeller about the shaft, kg m^2 (0: not set)
  double thrust_coefficient = 0.0;    ///< k_T, N / (rad/s)^2 per rotor (0: not set)
  double torque_coefficient = 0.0;    ///< k_Q, N m / (rad/s)^2 per rotor (0: not set)

  template <class V>
  static void fields(V&& v) {
    using S = RotorMotor;
    v(&S::kv, {"kv", "rev/min/V", ">= 0; 0: not set", "velocity constant"});
    v(&S::resistance, {"resistance", "ohm", ">= 0; 0: not set", "winding resistance"});
    v(&S::inertia, {"inertia", "kg m^2", ">= 0; 0: not set", "rotor and propeller about the shaft"});
    v(&S::thrust_coefficient, {"thrust_coefficient", "N/(rad/s)^2", ">= 0; 0: not set", "k_T per rotor"});
    v(&S::torque_coefficient, {"torque_coefficient", "N m/(rad/s)^2", ">= 0; 0: not set", "k_Q per rotor"});
  }

  double torque_constant() const;     ///< Kt = 1 / Kv in N m / A (Kv in rad/s per volt)
  double speed_for_thrust(double rotor_thrust) const;  ///< rad/s
  /// Duty cycle (0..1) that holds `speed` at `voltage` in steady state.
  double duty_for_speed(double speed, double voltage) const;
  double time_constant(double speed) const;  ///< linearised, s
  /// Advances the speed by dt at duty d and voltage V (RK4), returns the new speed.
  double step(double speed, double duty, double voltage, double dt) const;
};

struct RotorDynamicsSettings {
  bool rotor_lag = false;    ///< first-order lag with each rotor's URDF time_constant
  /// Rotor speed dynamics instead of the lag; needs every rotor_motor value set.
  bool motor_model = false;
  RotorMotor rotor_motor;

  template <class V>
  static void fields(V&& v) {
    using S = RotorDynamicsSettings;
    v(&S::rotor_lag, {"rotor_lag", "", "any", "first-order lag (URDF time_constant)"});
    v(&S::motor_model, {"motor_model", "", "any", "rotor speed dynamics (rotor_motor) instead of the lag"});
    v(&S::rotor_motor, {"rotor_motor", "", "any", "motor and propeller of every rotor (motor_model)"});
  }
  /// With the motor model on, every rotor_motor value must be set.
  void check_relations(const std::string& prefix) const;
};

class RotorDynamics final : public Component {
 public:
  using Settings = RotorDynamicsSettings;
  static std::unique_ptr<RotorDynamics> make(const SimulationConfig& cfg, const RobotModel& model);
  RotorDynamics(const Settings& settings, const BatterySettings& battery, const RobotModel& model, double dt);

  const char* name() const override { return "rotor_dynamics"; }
  void reset(const ResetState& reset, const SimView& view) override;
  void rotor_response(RotorThrust& rotors, const SimView& view) override;

  const Eigen::VectorXd& rotor_speed() const { return speed_; }  ///< motor model, rad/s

 private:
  Settings settings_;
  BatterySettings battery_;
  double dt_;
  Eigen::VectorXd alpha_;   // lag factor per rotor
  Eigen::VectorXd state_;   // the lagged thrust, N
  Eigen::VectorXd speed_;   // motor model: speed of each module's rotors, rad/s
};

}  // namespace spidar
