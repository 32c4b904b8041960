// Dynamixel servo behind a pulley (see spidar/sim/effects/dynamixel_servo.hpp for the model
// and its sources), and the effect that runs one per servo.
#include "spidar/sim/effects/dynamixel_servo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

constexpr double kPwmFullScale = 885.0;  // PWM units of full voltage (e-Manual: 0.113 % each)
constexpr double kServoRpm = 2.0 * M_PI / 60.0;  // rad/s per rev/min

}  // namespace

DynamixelServo DynamixelServo::xl430_gimbal_roll() {
  DynamixelServo s;
  s.stall_torque = 1.5;               // XL430-W250-T at 12 V
  s.no_load_speed = 61.0 * kServoRpm;  // 61 rev/min at 12 V
  s.pulley_ratio = 5.0 / 3.0;         // the authors' 0.000920388 rad per pulse at the gimbal
  s.p_gain = 1200.0;
  s.i_gain = 0.0;
  s.d_gain = 10000.0;
  s.profile_velocity = 0.0;
  s.backlash = 0.0;                   // the XL430-W250 datasheet lists none
  s.pulley_stiffness = 0.0;
  return s;
}

DynamixelServo DynamixelServo::xl430_gimbal_pitch() {
  DynamixelServo s = xl430_gimbal_roll();
  s.pulley_ratio = 4.0 / 3.0;         // the authors' 0.00115048 rad per pulse at the gimbal
  s.p_gain = 3000.0;
  s.i_gain = 200.0;
  s.d_gain = 2500.0;
  return s;
}

double DynamixelServo::stiffness() const {
  // PWM per pulse KPP = P / 128; pulses per joint radian = ratio x pulses per horn radian.
  const double pulses_per_rad = pulley_ratio * pulses_per_rev / (2.0 * M_PI);
  return full_torque() * (p_gain / 128.0) * pulses_per_rad / kPwmFullScale;
}

double DynamixelServo::d_damping() const {
  // KPD = D / 16 per pulse of error change per sample.
  const double pulses_per_rad = pulley_ratio * pulses_per_rev / (2.0 * M_PI);
  return full_torque() * (d_gain / 16.0) * pulses_per_rad * sample_time / kPwmFullScale;
}

double DynamixelServo::emf_damping() const {
  // Horn torque falls by stall / no-load speed per horn rad/s; horn speed = ratio x joint speed.
  return full_torque() * pulley_ratio / no_load_speed;
}

double DynamixelServo::series_stiffness() const {
  const double k = stiffness();
  if (pulley_stiffness <= 0.0) return k;
  return k * pulley_stiffness / (k + pulley_stiffness);
}

double DynamixelServo::profile_speed() const {
  if (profile_velocity <= 0.0) return std::numeric_limits<double>::infinity();
  return profile_velocity * velocity_unit * kServoRpm / pulley_ratio;
}

double DynamixelServo::angle_resolution() const { return 2.0 * M_PI / (pulses_per_rev * pulley_ratio); }

double DynamixelServo::velocity_resolution() const { return velocity_unit * kServoRpm / pulley_ratio; }

ServoModel::ServoModel(const DynamixelServo& servo, double torque_limit)
    : servo_(servo),
      torque_limit_(torque_limit),
      stiffness_(servo.stiffness()),
      d_damping_(servo.d_damping()),
      emf_damping_(servo.emf_damping()),
      angle_resolution_(servo.angle_resolution()),
      velocity_resolution_(servo.velocity_resolution()),
      profile_speed_(servo.profile_speed()) {}

void ServoModel::reset(double q) {
  horn_ = q;
  integral_ = 0.0;
}

ServoModel::Output ServoModel::step(double goal, double goal_rate, double q, double q_dot, double tau_ff,
                                    double dt, double scale_p, double scale_d) {
  const DynamixelServo& s = servo_;
  const double T = s.full_torque();
  const double K = scale_p * stiffness_;
  const double kc = scale_p * s.pulley_stiffness;  // 0: rigid
  const double h = 0.5 * s.backlash / s.pulley_ratio;  // half play at the joint
  const double t_max = T * s.pwm_limit / kPwmFullScale;
  const double pulses_per_rad = s.pulley_ratio * s.pulses_per_rev / (2.0 * M_PI);

  // Torque the servo would command with the horn at the joint (x = horn - q = 0), apart from
  // the P term's dependence on x: D on the error rate (horn moves with the joint when
  // engaged), I from its sum, feed-forward.
  const double i_torque = T * (s.i_gain / 65536.0) * integral_ / kPwmFullScale;
  const double a0 = K * (goal - q) + scale_d * d_damping_ * (goal_rate - q_dot) + i_torque + tau_ff;
  const double emf = scale_d * emf_damping_ * q_dot;
  // Servo torque as a function of x: clamp(a0 - K x, -t_max, t_max) - emf (decreasing in x);
  // the pulley's torque: kc dz(x, h) (increasing). Solve for their equality.
  auto servo_torque = [&](double x) { return std::clamp(a0 - K * x, -t_max, t_max) - emf; };
  Output out;
  double x = 0.0;
  // Inside the play: the servo settles where its own torque is zero.
  bool free = false;
  if (K > 0.0 && std::abs(emf) < t_max) {
    const double x0 = (a0 - emf) / K;
    if (std::abs(x0) <= h) {
      x = x0;
      free = true;
    }
  } else if (h > 0.0 && std::abs(servo_torque(0.0)) == 0.0) {
    free = true;
  }
  if (free) {
    out.torque = 0.0;
    out.engaged = false;
  } else {
    const double sign = servo_torque(h) > 0.0 ? 1.0 : -1.0;  // which side of the play engages
    if (kc <= 0.0) {  // rigid pulley: the horn sits at the edge of the play
      x = sign * h;
      out.torque = servo_torque(x);
    } else {
      // Unsaturated: a0 - K x - emf = kc (x - sign h).
      x = (a0 - emf + kc * sign * h) / (K + kc);
      if (std::abs(a0 - K * x) > t_max) {  // saturated: the servo gives its limit
        out.torque = std::clamp(a0 - K * x, -t_max, t_max) - emf;
        x = out.torque / kc + sign * h;
      } else {
        out.torque = kc * (x - sign * h);
      }
    }
  }
  if (torque_limit_ > 0.0) out.torque = std::clamp(out.torque, -torque_limit_, torque_limit_);
  horn_ = q + x;
  out.horn = horn_;

  // The I term's sum of pulse errors per sample, with anti-windup at the PWM limit.
  if (s.i_gain > 0.0) {
    integral_ += (goal - horn_) * pulses_per_rad * dt / s.sample_time;
    const double limit = s.pwm_limit / (s.i_gain / 65536.0);
    integral_ = std::clamp(integral_, -limit, limit);
  }
  return out;
}

double ServoModel::encoder_angle() const {
  const double res = angle_resolution_;
  return std::round(horn_ / res) * res;
}

double ServoModel::encoder_rate(double q_dot) const {
  const double res = velocity_resolution_;
  return std::round(q_dot / res) * res;
}

std::unique_ptr<DynamixelServos> DynamixelServos::make(const SimulationConfig& cfg, const RobotModel& model) {
  if (!cfg.servo_model) return nullptr;
  return std::make_unique<DynamixelServos>(cfg, model);
}

DynamixelServos::DynamixelServos(const Settings& settings, const RobotModel& model) : settings_(settings) {
  const RobotDescription& d = model.description();
  const int nj = model.num_joints(), nr = model.num_rotors();
  servos_.resize(nj + 2 * nr);
  for (int s = 0; s < nj + 2 * nr; ++s) {
    const DynamixelServo& servo = s < nj ? settings.joint_servo : s < nj + nr ? settings.gimbal_roll_servo
                                                                           : settings.gimbal_pitch_servo;
    servos_[s] = ServoModel(servo, d.joints[servo_joint(d, s)].effort);
  }
}

void DynamixelServos::configure(BuildOptions& options) {
  options.joint_gains = linear_gains(settings_.joint_servo);
  options.gimbal_roll_gains = linear_gains(settings_.gimbal_roll_servo);
  options.gimbal_pitch_gains = linear_gains(settings_.gimbal_pitch_servo);
}

void DynamixelServos::reset(const ResetState& reset, const SimView& view) {
  const int nj = view.model().num_joints(), nr = view.model().num_rotors();
  const RobotState& s = reset.state;
  for (int k = 0; k < nj; ++k) servos_[k].reset(s.q[k]);
  for (int r = 0; r < nr; ++r) {
    servos_[nj + r].reset(s.phi[r]);
    servos_[nj + nr + r].reset(s.theta[r]);
  }
}

// The setpoint follows the servo's own velocity profile (none: it jumps to the target); the
// stability caps scale its stiffness and damping by the same factors as the linear gains.
double DynamixelServos::servo_torque(const ServoInput& in, double& setpoint) {
  ServoModel& m = servos_[in.servo];
  const double dt = in.dt;
  const double speed = m.profile_speed();
  double rate = 0.0;
  if (std::isfinite(speed)) {
    const double delta = std::clamp(in.target - setpoint, -speed * dt, speed * dt);
    setpoint += delta;
    rate = delta / dt;
  } else {
    setpoint = in.target;
  }
  const double scale_p = in.kp_nominal > 0.0 ? in.kp / in.kp_nominal : 1.0;
  const double scale_d = in.kd_nominal > 0.0 ? in.kd / in.kd_nominal : 1.0;
  return m.step(setpoint, rate, in.q, in.q_dot, in.feedforward, dt, scale_p, scale_d).torque;
}

// The encoder sits on the horn: quantised, and apart from the joint by the play and the pulley's stretch.
void DynamixelServos::servo_encoder(int servo, double q_dot, double& angle, double& rate) const {
  const ServoModel& m = servos_[servo];
  angle = m.encoder_angle();
  rate = m.encoder_rate(q_dot);
}

}  // namespace spidar
