// Dynamixel servos behind pulleys (servo_model): the servo law that replaces the ideal PD of
// every leg joint and gimbal axis, and what the servo's own encoder reads.
//
// Contract
// - Units are SI at the joint (after the pulley) unless a name says "horn" (the servo's own
//   output shaft, before the pulley) or "register" (Dynamixel control-table units).
// - DynamixelServo holds a servo's datasheet values and control-table registers;
//   ServoModel turns them into the torque on the joint, every physics step:
//   * the servo's position PID in its own units (ROBOTIS e-Manual, X series, "Position PID
//     Gain"): PWM = KPP e + KPD (e_k - e_{k-1}) + KPI sum(e), with KPP = P/128,
//     KPD = D/16, KPI = I/65536, e in encoder pulses at the horn, PWM in units of 1/885 of
//     full voltage, clamped at the PWM limit. The manual says the constants include the
//     sampling time but not its value; `sample_time` is that time base (1 ms assumed, the
//     resolution of the servo's Realtime Tick register). The I term has anti-windup.
//   * the DC motor's torque-speed line: horn torque = stall (PWM / 885 - horn speed /
//     no-load speed), so the torque falls to zero at the no-load speed.
//   * the pulley: joint torque = ratio x horn torque, joint angle = horn angle / ratio.
//   * gear backlash (total play `backlash` at the horn) and the pulley's compliance
//     (`pulley_stiffness` at the joint) in series between the horn and the joint. The horn
//     is taken massless (quasi-static): each step solves
//         servo torque(horn) = k_c dz(horn/ratio - q, play/2)
//     in closed form, dz the dead zone. Inside the play no torque reaches the joint.
//   * what the servo's encoder reads: the horn angle (not the joint's), quantised to
//     `pulses_per_rev`, and its velocity quantised to `velocity_unit` rev/min.
// - In the Simulation (DynamixelServos): the setpoint follows the servo's own velocity
//   profile instead of the URDF velocity limit (none: it jumps to the target); the stability
//   caps act on the servo's linear gains (P in series with the pulley; D loop plus the
//   torque-speed line) and scale its stiffness and damping by the same factors. A
//   joint_feedforward torque is added to the PWM.
#pragma once

#include <memory>
#include <vector>

#include "spidar/sim/component.hpp"

namespace spidar {

/// A Dynamixel servo behind a pulley: datasheet values and control-table registers.
/// The defaults are the leg joints' (Dynamixel XH430-V350-R behind a 1:2 pulley, the
/// authors' registers).
struct DynamixelServo {
  double stall_torque = 3.3;        ///< N m at the horn at the supply voltage (XH430-V350-R, 24 V)
  double no_load_speed = 31.0 * 0.10471975511965977;  ///< rad/s at the horn (XH430-V350-R: 31 rev/min at 24 V)
  double pulley_ratio = 2.0;        ///< horn turns per joint turn (paper: joint pulley 1:2)
  double p_gain = 3000.0;           ///< Position P Gain register (84)
  double i_gain = 0.0;              ///< Position I Gain register (82)
  double d_gain = 2500.0;           ///< Position D Gain register (80)
  double profile_velocity = 30.0;   ///< Profile Velocity register (112), 0.229 rev/min units; 0 = none
  double pwm_limit = 885.0;         ///< PWM Limit register (36), of 885 = full voltage
  double pulses_per_rev = 4096.0;   ///< encoder pulses per horn turn
  double velocity_unit = 0.229;     ///< rev/min per unit of Present Velocity (128)
  double backlash = 0.0043633;      ///< total gear play at the horn, rad (datasheet: 0.25 deg)
  double pulley_stiffness = 200.0;  ///< N m / rad at the joint; 0 = rigid
  double sample_time = 1e-3;        ///< s, the time base of KPD and KPI (not stated by the manual)

  template <class V>
  static void fields(V&& v) {
    using S = DynamixelServo;
    v(&S::stall_torque, {"stall_torque", "N m", "> 0", "at the horn, at the supply voltage"});
    v(&S::no_load_speed, {"no_load_speed", "rad/s", "> 0", "at the horn"});
    v(&S::pulley_ratio, {"pulley_ratio", "", "> 0", "horn turns per joint turn"});
    v(&S::p_gain, {"p_gain", "", "[0, 16383]", "Position P Gain register (KPP = P / 128)"});
    v(&S::i_gain, {"i_gain", "", "[0, 16383]", "Position I Gain register (KPI = I / 65536)"});
    v(&S::d_gain, {"d_gain", "", "[0, 16383]", "Position D Gain register (KPD = D / 16)"});
    v(&S::profile_velocity, {"profile_velocity", "", "[0, 32767]; 0: no profile",
                             "Profile Velocity register, 0.229 rev/min at the horn"});
    v(&S::pwm_limit, {"pwm_limit", "", "(0, 885]", "PWM Limit register (885 = full voltage)"});
    v(&S::pulses_per_rev, {"pulses_per_rev", "", "> 0", "encoder pulses per horn turn"});
    v(&S::velocity_unit, {"velocity_unit", "rev/min", "> 0", "per unit of Present Velocity"});
    v(&S::backlash, {"backlash", "rad", "[0, 0.5]", "total gear play at the horn"});
    v(&S::pulley_stiffness, {"pulley_stiffness", "N m/rad", ">= 0; 0: rigid", "at the joint"});
    v(&S::sample_time, {"sample_time", "s", "> 0", "time base of the D and I registers"});
  }

  /// The gimbals' servos (Dynamixel XL430-W250-T, 12 V) with the authors' registers.
  static DynamixelServo xl430_gimbal_roll();
  static DynamixelServo xl430_gimbal_pitch();

  // Derived gains at the joint (before any stability cap).
  double full_torque() const { return pulley_ratio * stall_torque; }   ///< N m at PWM 885, at rest
  double stiffness() const;      ///< the P loop, N m / rad at the joint
  double d_damping() const;      ///< the D loop, N m s / rad at the joint
  double emf_damping() const;    ///< the torque-speed line's slope, N m s / rad at the joint
  double series_stiffness() const;  ///< P loop in series with the pulley, N m / rad
  double profile_speed() const;  ///< joint speed of the profile, rad/s (infinity without)
  double angle_resolution() const;     ///< rad per pulse at the joint
  double velocity_resolution() const;  ///< rad/s per velocity unit at the joint
};

/// One servo's state and its torque law (see the header comment).
class ServoModel {
 public:
  ServoModel() = default;
  ServoModel(const DynamixelServo& servo, double torque_limit);

  struct Output {
    double torque = 0.0;     ///< on the joint, N m
    double horn = 0.0;       ///< horn angle / pulley ratio, rad (what the servo controls)
    bool engaged = true;     ///< false inside the backlash (no torque through the pulley)
  };
  /// Restarts at rest with the horn at the joint angle q and no integral.
  void reset(double q);
  /// One physics step: goal (the profile's position at the joint) and its rate, the joint's
  /// angle and rate, a feed-forward torque (added to the PWM as torque / full_torque), the
  /// step dt. scale_p and scale_d (<= 1) scale the stiffnesses and dampings for the
  /// simulation's explicit-integration stability caps.
  Output step(double goal, double goal_rate, double q, double q_dot, double tau_ff, double dt,
              double scale_p = 1.0, double scale_d = 1.0);
  double horn() const { return horn_; }
  /// The encoder's reading of the horn at the joint: quantised angle and rate.
  double encoder_angle() const;
  double encoder_rate(double q_dot) const;
  const DynamixelServo& servo() const { return servo_; }
  double profile_speed() const { return profile_speed_; }  ///< the servo's, rad/s at the joint

 private:
  DynamixelServo servo_;
  double torque_limit_ = 0.0;
  // The servo's derived gains and resolutions, fixed with it (computed once, not every step).
  double stiffness_ = 0.0, d_damping_ = 0.0, emf_damping_ = 0.0;
  double angle_resolution_ = 0.0, velocity_resolution_ = 0.0, profile_speed_ = 0.0;
  double horn_ = 0.0;       // horn angle / ratio
  double integral_ = 0.0;   // sum of errors, pulses x samples
};

/// The linear gains a servo presents at the joint, which the stability caps act on.
inline ServoGains linear_gains(const DynamixelServo& s) {
  return {s.series_stiffness(), s.d_damping() + s.emf_damping()};
}

struct DynamixelServoSettings {
  /// Dynamixel servos instead of the PD servos: the servo's own PID in register units, its PWM
  /// limit and torque-speed line, its velocity profile (instead of the URDF velocity limit),
  /// gear backlash and pulley compliance; the encoders read the servo's horn, quantised. The
  /// PD gains are then unused (the stability caps apply to the servo's own stiffness and damping).
  bool servo_model = false;
  DynamixelServo joint_servo;                                               ///< leg joints
  DynamixelServo gimbal_roll_servo = DynamixelServo::xl430_gimbal_roll();   ///< vectoring roll
  DynamixelServo gimbal_pitch_servo = DynamixelServo::xl430_gimbal_pitch(); ///< vectoring pitch

  template <class V>
  static void fields(V&& v) {
    using S = DynamixelServoSettings;
    v(&S::servo_model, {"servo_model", "", "any", "Dynamixel servos instead of the PD servos"});
    v(&S::joint_servo, {"joint_servo", "", "any", "leg-joint servo (servo_model)"});
    v(&S::gimbal_roll_servo, {"gimbal_roll_servo", "", "any", "vectoring-roll servo (servo_model)"});
    v(&S::gimbal_pitch_servo, {"gimbal_pitch_servo", "", "any", "vectoring-pitch servo (servo_model)"});
  }
};

class DynamixelServos final : public Component {
 public:
  using Settings = DynamixelServoSettings;
  static std::unique_ptr<DynamixelServos> make(const SimulationConfig& cfg, const RobotModel& model);
  DynamixelServos(const Settings& settings, const RobotModel& model);

  const char* name() const override { return "dynamixel_servo"; }
  void configure(BuildOptions& options) override;
  void reset(const ResetState& reset, const SimView& view) override;
  double servo_torque(const ServoInput& in, double& setpoint) override;
  void servo_encoder(int servo, double q_dot, double& angle, double& rate) const override;

  const ServoModel& servo(int s) const { return servos_[s]; }

 private:
  Settings settings_;
  std::vector<ServoModel> servos_;  // per servo index
};

}  // namespace spidar
