// Each effect alone (effects/*.hpp), without a Simulation: its model against its equations,
// and the component against a FakeView (tests/cpp/fake_view.hpp). The Dynamixel register
// mapping, backlash, pulley compliance, the torque-speed line, encoder quantisation; the
// command path; battery sag; rotor lag and motor model; rotor noise; thrust spread; ground
// effect; downwash rays and pushes; body drag; model error; compliant contact; and the list
// that orders them.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>

#include "fake_view.hpp"
#include "spidar/sim/effects/effects.hpp"
#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

using testing::FakeView;
using testing::spidar_model;

constexpr double kPi = 3.14159265358979323846;

int num_rotors() { return spidar_model().num_rotors(); }

// A thrust pipeline stage's input: every rotor at `thrust`, the URDF's largest thrust.
RotorThrust rotor_thrust(double thrust) {
  RotorThrust t;
  t.max_thrust = spidar_model().max_thrust();
  t.thrust = Eigen::VectorXd::Constant(num_rotors(), thrust);
  return t;
}

// A servo without backlash or compliance, for the pure servo laws.
DynamixelServo rigid_servo() {
  DynamixelServo s;
  s.backlash = 0.0;
  s.pulley_stiffness = 0.0;
  return s;
}

TEST(Dynamixel, RegisterGainsFollowTheControlTable) {
  const DynamixelServo s;  // XH430-V350-R, P 3000, D 2500, 1:2
  // e-Manual: PWM = KPP e with KPP = P / 128, e in pulses at the horn; PWM 885 = stall torque.
  const double pulses_per_joint_rad = 2.0 * 4096.0 / (2.0 * kPi);
  const double pwm_per_joint_rad = 3000.0 / 128.0 * pulses_per_joint_rad;
  const double joint_torque_per_pwm = 2.0 * 3.3 / 885.0;
  EXPECT_NEAR(s.stiffness(), pwm_per_joint_rad * joint_torque_per_pwm, 1e-9);
  EXPECT_NEAR(s.stiffness(), 227.9, 0.1);
  // KPD = D / 16 per pulse of error change in one 1 ms sample.
  EXPECT_NEAR(s.d_damping(), 2500.0 / 16.0 * pulses_per_joint_rad * 1e-3 * joint_torque_per_pwm, 1e-12);
  // Torque-speed line at the joint: ratio^2 stall / no-load speed.
  EXPECT_NEAR(s.emf_damping(), 4.0 * 3.3 / (31.0 * 2.0 * kPi / 60.0), 1e-9);
  // Profile Velocity 30 x 0.229 rev/min at the horn, halved by the pulley: the paper's 0.34 rad/s.
  EXPECT_NEAR(s.profile_speed(), 30.0 * 0.229 * 2.0 * kPi / 60.0 / 2.0, 1e-12);
  EXPECT_NEAR(s.profile_speed(), 0.34, 0.03);
  // The authors' 0.00076699 rad per pulse at the joint.
  EXPECT_NEAR(s.angle_resolution(), 0.00076699, 1e-8);
  EXPECT_NEAR(DynamixelServo::xl430_gimbal_roll().angle_resolution(), 0.000920388, 1e-9);
  EXPECT_NEAR(DynamixelServo::xl430_gimbal_pitch().angle_resolution(), 0.00115048, 1e-8);
}

TEST(Dynamixel, SmallErrorGivesTheProportionalTorque) {
  const DynamixelServo s = rigid_servo();
  ServoModel m(s, 6.5);
  m.reset(0.0);
  const double e = 0.002;  // rad at the joint: well inside the PWM limit
  const ServoModel::Output out = m.step(e, 0.0, 0.0, 0.0, 0.0, 1e-3);
  EXPECT_NEAR(out.torque, s.stiffness() * e, 1e-12);
  EXPECT_TRUE(out.engaged);
}

TEST(Dynamixel, TorqueSpeedLineLimitsTheSaturatedServo) {
  DynamixelServo s = rigid_servo();
  s.d_gain = 0.0;  // only P (saturated) and the motor's line
  ServoModel m(s, 100.0);
  const double w_nl_joint = s.no_load_speed / s.pulley_ratio;
  for (double frac : {0.0, 0.25, 0.5, 1.0}) {
    m.reset(0.0);
    const double qd = frac * w_nl_joint;
    const ServoModel::Output out = m.step(1.0, 0.0, 0.0, qd, 0.0, 1e-3);  // 1 rad error: full PWM
    EXPECT_NEAR(out.torque, s.full_torque() * (1.0 - frac), 1e-9) << "at " << frac << " of the no-load speed";
  }
  // The torque limit (6.5 N m at the joint) caps the 6.6 N m stall torque.
  ServoModel limited(s, 6.5);
  limited.reset(0.0);
  EXPECT_NEAR(limited.step(1.0, 0.0, 0.0, 0.0, 0.0, 1e-3).torque, 6.5, 1e-12);
}

TEST(Dynamixel, BacklashPassesNoTorqueInsideThePlay) {
  DynamixelServo s = rigid_servo();
  s.d_gain = 0.0;
  s.backlash = 0.25 * kPi / 180.0;  // at the horn
  const double h = 0.5 * s.backlash / s.pulley_ratio;  // half play at the joint
  ServoModel m(s, 6.5);
  for (double q : {-0.99 * h, -0.5 * h, 0.0, 0.5 * h, 0.99 * h}) {
    m.reset(0.0);
    const ServoModel::Output out = m.step(0.0, 0.0, q, 0.0, 0.0, 1e-3);
    EXPECT_EQ(out.torque, 0.0) << "q = " << q;
    EXPECT_FALSE(out.engaged);
    EXPECT_NEAR(out.horn, 0.0, 1e-15);  // the servo holds its goal
  }
  // Past the play the servo pushes back with its stiffness on the excess only.
  for (double excess : {1e-4, 5e-4}) {
    m.reset(0.0);
    const ServoModel::Output out = m.step(0.0, 0.0, h + excess, 0.0, 0.0, 1e-3);
    EXPECT_TRUE(out.engaged);
    EXPECT_NEAR(out.torque, -s.stiffness() * excess, 1e-9);
    m.reset(0.0);
    EXPECT_NEAR(m.step(0.0, 0.0, -h - excess, 0.0, 0.0, 1e-3).torque, s.stiffness() * excess, 1e-9);
  }
}

TEST(Dynamixel, PulleyComplianceIsInSeriesWithTheServo) {
  DynamixelServo s = rigid_servo();
  s.d_gain = 0.0;
  s.pulley_stiffness = 200.0;  // the authors' belt and PLA pulley
  ServoModel m(s, 6.5);
  m.reset(0.0);
  const double q = 0.004;  // joint pushed off the goal 0, unsaturated
  const ServoModel::Output out = m.step(0.0, 0.0, q, 0.0, 0.0, 1e-3);
  const double k = s.stiffness(), kc = 200.0;
  EXPECT_NEAR(out.torque, -k * kc / (k + kc) * q, 1e-9);
  // The horn sits where the servo's torque equals the pulley's: between the goal and the joint.
  EXPECT_NEAR(out.torque, kc * (out.horn - q), 1e-9);
  EXPECT_NEAR(out.torque, -k * out.horn, 1e-9);
  // A static load of 2 N m deflects the joint by 2 / k_series from the goal.
  EXPECT_NEAR(s.series_stiffness(), k * kc / (k + kc), 1e-12);
}

TEST(Dynamixel, EncoderReadsTheHornQuantised) {
  DynamixelServo s;  // with compliance
  ServoModel m(s, 6.5);
  m.reset(0.0);
  const double q = 0.01;
  m.step(0.0, 0.0, q, 0.0, 0.0, 1e-3);
  const double res = s.angle_resolution();
  const double reading = m.encoder_angle();
  EXPECT_NEAR(reading / res, std::round(reading / res), 1e-9);
  EXPECT_LE(std::abs(reading - m.horn()), 0.5 * res + 1e-15);
  EXPECT_LT(reading, q - 0.001);  // the horn, not the joint: the pulley stretched
  const double vres = s.velocity_resolution();
  EXPECT_NEAR(m.encoder_rate(0.123), std::round(0.123 / vres) * vres, 1e-15);
}

TEST(Dynamixel, IntegralRemovesAStaticError) {
  DynamixelServo s = DynamixelServo::xl430_gimbal_pitch();  // I 200
  ServoModel m(s, 1.5);
  m.reset(0.0);
  // A joint held at 0 while the goal is 0.01: the I term grows the torque each step.
  double first = m.step(0.01, 0.0, 0.0, 0.0, 0.0, 1e-3).torque;
  double later = first;
  for (int i = 0; i < 100; ++i) later = m.step(0.01, 0.0, 0.0, 0.0, 0.0, 1e-3).torque;
  const double per_step = s.full_torque() * (200.0 / 65536.0) * 0.01 * s.pulley_ratio * 4096.0 / (2.0 * kPi) / 885.0;
  EXPECT_NEAR(later - first, 100.0 * per_step, 1e-9);
}

TEST(GroundEffect, CheesemanBennettRatio) {
  const double R = 0.0635;
  EXPECT_NEAR(ground_effect_ratio(R, R), 16.0 / 15.0, 1e-12);  // h/R = 1
  EXPECT_NEAR(ground_effect_ratio(2.0 * R, R), 1.0 / (1.0 - 1.0 / 64.0), 1e-12);
  EXPECT_NEAR(ground_effect_ratio(100.0, R), 1.0, 1e-6);
  // Held at its z = R/2 value below that height.
  EXPECT_NEAR(ground_effect_ratio(0.1 * R, R), 4.0 / 3.0, 1e-12);
  EXPECT_EQ(ground_effect_ratio(0.0, R), ground_effect_ratio(0.5 * R, R));
}

TEST(Battery, MaxThrustFollowsTheAuthorsMeasurements) {
  // The authors' largest thrust per rotor at four pack voltages; the model scales the
  // full-pack value by (v / v_full)^2.
  const double v[] = {25.2, 24.2, 23.2, 22.2};
  const double measured[] = {20.26, 18.07, 17.35, 15.91};
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(battery_max_thrust(20.26, v[i], 25.2) / measured[i], 1.0, 0.04) << v[i] << " V";
}

TEST(RotorMotor, StepResponseHasTheComputedTimeConstant) {
  // Illustrative values of a 5-inch rotor (the test checks the model against itself).
  RotorMotor m;
  m.resistance = 0.05;
  m.inertia = 1e-5;
  m.thrust_coefficient = 1e-6;
  m.torque_coefficient = 1.5e-8;
  const double v = 24.0;
  const double w0 = m.speed_for_thrust(9.0), w1 = m.speed_for_thrust(9.3);
  // The steady-state duty holds its speed.
  double w = w0;
  const double d0 = m.duty_for_speed(w0, v);
  for (int i = 0; i < 1000; ++i) w = m.step(w, d0, v, 1e-4);
  EXPECT_NEAR(w, w0, 1e-6 * w0);
  // A small step of the duty: the speed reaches 63.2 % of the change after one time constant.
  const double d1 = m.duty_for_speed(w1, v);
  const double tau = m.time_constant(0.5 * (w0 + w1));
  const double dt = 1e-5;
  double t = 0.0;
  w = w0;
  while (w < w0 + (1.0 - std::exp(-1.0)) * (w1 - w0)) {
    w = m.step(w, d1, v, dt);
    t += dt;
  }
  EXPECT_NEAR(t, tau, 0.02 * tau);
  // The time constant comes from the inertia: doubling it doubles the time constant.
  RotorMotor heavy = m;
  heavy.inertia *= 2.0;
  EXPECT_NEAR(heavy.time_constant(w1), 2.0 * m.time_constant(w1), 1e-12);
}


// ---- Dynamixel servos as the servo law ----

TEST(DynamixelServos, ReplaceTheServoLawWithTheServosOwnGains) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(DynamixelServos::make(c, model), nullptr);  // off: not built
  c.servo_model = true;
  auto servos = DynamixelServos::make(c, model);
  ASSERT_NE(servos, nullptr);
  // The stability caps act on the servo's linear gains: P in series with the pulley, D plus EMF.
  BuildOptions options;
  servos->configure(options);
  EXPECT_EQ(options.joint_gains.kp, c.joint_servo.series_stiffness());
  EXPECT_EQ(options.joint_gains.kd, c.joint_servo.d_damping() + c.joint_servo.emf_damping());
  EXPECT_EQ(options.gimbal_pitch_gains.kp, c.gimbal_pitch_servo.series_stiffness());

  FakeView view(model);
  const RobotState s0 = model.neutral_state();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(num_rotors());
  servos->reset({s0, zero}, view);
  // A leg joint: the setpoint moves at the profile speed; the torque is the servo model's for it.
  const double dt = 1e-3, speed = c.joint_servo.profile_speed();
  double setpoint = 0.0;
  const ServoInput in{1, 0.5, 0.0, 0.0, 0.0, c.joint_servo.series_stiffness(), 1.0, c.joint_servo.series_stiffness(),
                      2.0, dt};
  const double tau = servos->servo_torque(in, setpoint);
  EXPECT_NEAR(setpoint, speed * dt, 1e-15);
  ServoModel alone(c.joint_servo, model.description().joints[model.description().leg_joints[1]].effort);
  alone.reset(0.0);
  EXPECT_EQ(tau, alone.step(speed * dt, speed, 0.0, 0.0, 0.0, dt, 1.0, 0.5).torque);
  // Its encoder reads the horn, quantised to the pulses at the joint.
  double angle = 0.0, rate = 0.0;
  servos->servo_encoder(1, 0.123, angle, rate);
  const double res = c.joint_servo.angle_resolution();
  EXPECT_NEAR(angle / res, std::round(angle / res), 1e-9);
  EXPECT_EQ(angle, servos->servo(1).encoder_angle());
  EXPECT_EQ(rate, servos->servo(1).encoder_rate(0.123));
  // A gimbal without a profile jumps to its target.
  const int roll = model.num_joints();
  setpoint = 0.0;
  servos->servo_torque({roll, 0.2, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, dt}, setpoint);
  EXPECT_EQ(setpoint, 0.2);
}

// ---- Leg-joint command path ----

TEST(JointCommandPath, SamplesTheTargetAtItsRateAndReleasesItLater) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(JointCommandPath::make(c, model), nullptr);
  c.joint_command_rate = 10.0;
  c.joint_command_latency = 0.02;  // 20 steps
  auto path = JointCommandPath::make(c, model);
  ASSERT_NE(path, nullptr);
  FakeView view(model);
  const RobotState s0 = model.neutral_state();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(num_rotors());
  path->reset({s0, zero}, view);
  Eigen::VectorXd given = s0.q, target = s0.q;
  JointCommands commands{given, target};
  for (long long k = 0; k <= 250; ++k) {
    view.step_count = k;
    given[0] = 0.001 * static_cast<double>(k);  // a new target every step
    target = given;
    path->command(commands, view);
    // Sampled at 0, 100, 200 steps (t = 0, 0.1, 0.2 s), each released 20 steps later.
    const long long sampled = k < 20 ? -1 : ((k - 20) / 100) * 100;
    EXPECT_EQ(target[0], sampled < 0 ? s0.q[0] : 0.001 * static_cast<double>(sampled)) << "step " << k;
  }
}

// ---- Battery sag ----

TEST(BatterySag, LimitsTheLargestThrustByTheSquaredPackVoltage) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(BatterySag::make(c, model), nullptr);
  c.battery_sag = true;
  c.battery_voltage = 25.0;
  c.battery_drain_rate = 0.01;
  c.battery_max_thrust = 40.0;
  auto sag = BatterySag::make(c, model);
  FakeView view(model);
  view.step_count = 100000;  // t = 100 s: v = 24 V
  RotorThrust t = rotor_thrust(10.0);
  sag->limit_thrust(t, view);
  const double expected = 40.0 * std::pow(24.0 / 25.2, 2);
  for (int r = 0; r < num_rotors(); ++r) EXPECT_NEAR(t.max_thrust[r], std::min(expected, model.max_thrust()[r]), 1e-12);
  EXPECT_EQ(t.thrust, Eigen::VectorXd::Constant(num_rotors(), 10.0));  // the command is not its business
  // An empty pack gives nothing.
  view.step_count = 10000000;
  t = rotor_thrust(10.0);
  sag->limit_thrust(t, view);
  EXPECT_EQ(t.max_thrust.maxCoeff(), 0.0);
}

// ---- Rotor dynamics ----

TEST(RotorDynamics, LagFollowsTheExactFirstOrderStep) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(RotorDynamics::make(c, model), nullptr);
  c.rotor_lag = true;
  auto lag = RotorDynamics::make(c, model);
  FakeView view(model);
  const RobotState s0 = model.neutral_state();
  const Eigen::VectorXd running = Eigen::VectorXd::Constant(num_rotors(), 5.0);
  lag->reset({s0, running}, view);  // already spinning at 5 N
  RotorThrust t = rotor_thrust(15.0);
  lag->rotor_response(t, view);
  for (int r = 0; r < num_rotors(); ++r) {
    const double tc = model.description().rotors[r].time_constant;
    ASSERT_GT(tc, 0.0);
    EXPECT_NEAR(t.thrust[r], 15.0 - 10.0 * std::exp(-c.dt / tc), 1e-12);
  }
  // After n steps of the same command: 15 - 10 exp(-n dt / tc).
  for (int k = 1; k < 30; ++k) {
    t.thrust.setConstant(15.0);
    lag->rotor_response(t, view);
  }
  const double tc = model.description().rotors[0].time_constant;
  EXPECT_NEAR(t.thrust[0], 15.0 - 10.0 * std::exp(-30.0 * c.dt / tc), 1e-10);
}

TEST(RotorDynamics, MotorModelHoldsItsThrustAndSpinsUpWithItsTimeConstant) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.motor_model = true;
  c.rotor_motor.resistance = 0.05;
  c.rotor_motor.inertia = 1e-5;
  c.rotor_motor.thrust_coefficient = 1e-6;
  c.rotor_motor.torque_coefficient = 1.5e-8;
  c.dt = 1e-4;
  auto motor = RotorDynamics::make(c, model);
  FakeView view(model, c.dt);
  const RobotState s0 = model.neutral_state();
  const Eigen::VectorXd running = Eigen::VectorXd::Constant(num_rotors(), 18.0);
  motor->reset({s0, running}, view);
  EXPECT_NEAR(motor->rotor_speed()[0], c.rotor_motor.speed_for_thrust(9.0), 1e-9);
  // Held: the duty of the commanded thrust keeps it (2 k_T w^2 per module).
  RotorThrust t = rotor_thrust(18.0);
  for (int k = 0; k < 100; ++k) {
    t.thrust.setConstant(18.0);
    motor->rotor_response(t, view);
  }
  EXPECT_NEAR(t.thrust[0], 18.0, 1e-6);
  EXPECT_EQ(t.thrust[0], 2.0 * c.rotor_motor.thrust_coefficient * motor->rotor_speed()[0] * motor->rotor_speed()[0]);
  // A small step up: 63 % of the speed change after one linearised time constant.
  const double w0 = c.rotor_motor.speed_for_thrust(9.0), w1 = c.rotor_motor.speed_for_thrust(9.3);
  const double tau = c.rotor_motor.time_constant(0.5 * (w0 + w1));
  const int n = static_cast<int>(std::lround(tau / c.dt));
  for (int k = 0; k < n; ++k) {
    t.thrust.setConstant(18.6);
    motor->rotor_response(t, view);
  }
  EXPECT_NEAR((motor->rotor_speed()[0] - w0) / (w1 - w0), 1.0 - std::exp(-1.0), 0.02);
}

TEST(RotorDynamics, MotorModelNeedsEveryMotorValue) {
  SimulationConfig c;
  c.motor_model = true;
  c.rotor_motor.resistance = 0.05;
  c.rotor_motor.inertia = 1e-5;
  c.rotor_motor.thrust_coefficient = 1e-6;
  try {
    c.validate("sim.");
    FAIL() << "accepted";
  } catch (const ModelError& e) {
    EXPECT_STREQ(e.what(), "sim.rotor_motor.torque_coefficient = 0 N m/(rad/s)^2 must be > 0 with motor_model on");
  }
  c.motor_model = false;  // unused without the motor model
  EXPECT_NO_THROW(c.validate());
}

// ---- Rotor noise ----

TEST(RotorNoise, AddsEachRotorsStdFromItsOwnSeededStream) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(RotorNoise::make(c, model), nullptr);
  c.rotor_noise = true;
  auto noise = RotorNoise::make(c, model), again = RotorNoise::make(c, model);
  noise->restart(7);
  again->restart(7);
  FakeView view(model);
  const int n = 20000;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(num_rotors()), sum2 = sum;
  for (int k = 0; k < n; ++k) {
    RotorThrust t = rotor_thrust(10.0), u = rotor_thrust(10.0);
    noise->rotor_response(t, view);
    again->rotor_response(u, view);
    ASSERT_EQ(t.thrust, u.thrust);  // the same seed, the same draws
    sum += t.thrust;
    sum2 += (t.thrust.array() - 10.0).square().matrix();
  }
  for (int r = 0; r < num_rotors(); ++r) {
    const double std = model.description().rotors[r].thrust_noise_std;
    EXPECT_NEAR(sum[r] / n, 10.0, 5.0 * std / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sum2[r] / n), std, 0.03 * std);
  }
  // Restarting repeats the stream.
  noise->restart(7);
  again->restart(8);
  RotorThrust a = rotor_thrust(10.0), b = rotor_thrust(10.0);
  noise->rotor_response(a, view);
  again->rotor_response(b, view);
  EXPECT_NE(a.thrust, b.thrust);
}

// ---- Thrust spread ----

TEST(ThrustSpread, ScalesEachRotorByItsFactorDrawnFromTheSeed) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(ThrustSpread::make(c, model), nullptr);
  c.thrust_spread_std = 0.05;
  c.seed = 3;
  auto spread = ThrustSpread::make(c, model);
  FakeView view(model);
  RotorThrust t = rotor_thrust(10.0);
  spread->scale_thrust(t, view);
  EXPECT_EQ(t.thrust, 10.0 * spread->scale());
  // Drawn once from the seed: 1 + N(0, std) per rotor, at least 0.2.
  NormalStream unit;
  unit.restart(3, ThrustSpread::kStream);
  for (int r = 0; r < num_rotors(); ++r) EXPECT_EQ(spread->scale()[r], std::max(0.2, 1.0 + 0.05 * unit()));
  c.seed = 4;
  EXPECT_NE(ThrustSpread::make(c, model)->scale(), spread->scale());
  c.thrust_spread_std = 0.5;  // the floor: no rotor pushes downwards or vanishes
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    c.seed = seed;
    EXPECT_GE(ThrustSpread::make(c, model)->scale().minCoeff(), 0.2);
  }
}

// ---- Ground effect ----

TEST(GroundEffect, ScalesEachRotorAtTheHeightOfItsThrustFrame) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(GroundEffect::make(c, model), nullptr);
  c.ground_effect = true;
  auto effect = GroundEffect::make(c, model);
  FakeView view(model);
  for (int r = 0; r < num_rotors(); ++r) view.rotors[r].translation().z() = 0.05 * (r + 1);
  RotorThrust t = rotor_thrust(10.0);
  effect->scale_thrust(t, view);
  for (int r = 0; r < num_rotors(); ++r) {
    const double q = c.rotor_radius / (4.0 * std::max(0.05 * (r + 1), 0.5 * c.rotor_radius));
    EXPECT_NEAR(t.thrust[r], 10.0 / (1.0 - q * q), 1e-12) << "rotor " << r;
  }
}

// ---- Downwash ----

TEST(Downwash, RayEntryOfEachPrimitive) {
  CollisionShape sphere;
  sphere.type = CollisionShape::Type::Sphere;
  sphere.radius = 0.1;
  const Eigen::Vector3d down(0, 0, -1);
  EXPECT_NEAR(ray_entry(sphere, Eigen::Vector3d(0, 0, 1), down, 2.0), 0.9, 1e-12);
  EXPECT_LT(ray_entry(sphere, Eigen::Vector3d(0.11, 0, 1), down, 2.0), 0.0);   // passes beside
  EXPECT_LT(ray_entry(sphere, Eigen::Vector3d(0, 0, 1), down, 0.5), 0.0);      // ends before it
  EXPECT_EQ(ray_entry(sphere, Eigen::Vector3d(0, 0, 0.05), down, 2.0), 0.0);    // starts inside
  CollisionShape rod;  // along z, then hit from the side
  rod.type = CollisionShape::Type::Cylinder;
  rod.radius = 0.012;
  rod.length = 0.5;
  EXPECT_NEAR(ray_entry(rod, Eigen::Vector3d(0.2, 0, 0.1), Eigen::Vector3d(-1, 0, 0), 1.0), 0.188, 1e-12);
  EXPECT_LT(ray_entry(rod, Eigen::Vector3d(0.2, 0, 0.3), Eigen::Vector3d(-1, 0, 0), 1.0), 0.0);  // above its end
  EXPECT_NEAR(ray_entry(rod, Eigen::Vector3d(0, 0.01, 1), down, 2.0), 0.75, 1e-12);            // its end cap
  CollisionShape box;
  box.type = CollisionShape::Type::Box;
  box.size = Eigen::Vector3d(0.2, 0.1, 0.05);
  EXPECT_NEAR(ray_entry(box, Eigen::Vector3d(0.09, 0.04, 1), down, 2.0), 0.975, 1e-12);
  EXPECT_LT(ray_entry(box, Eigen::Vector3d(0.09, 0.06, 1), down, 2.0), 0.0);
  // A slanted ray: it crosses the top face's plane outside the box, enters through the side.
  const Eigen::Vector3d slant = Eigen::Vector3d(1, 0, -1).normalized();
  EXPECT_NEAR(ray_entry(box, Eigen::Vector3d(-0.5, 0, 0.4), slant, 2.0), std::sqrt(2.0) * 0.4, 1e-12);
}

TEST(Downwash, DiscPointsShareTheAreaEvenly) {
  const double R = 0.0635;
  const auto points = jet_disc_points(R);
  ASSERT_EQ(points.size(), 37u);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double second_moment = 0.0;
  for (const auto& p : points) {
    EXPECT_LT(p.norm(), R);
    mean += p / 37.0;
    second_moment += p.squaredNorm() / 37.0;
  }
  EXPECT_LT(mean.norm(), 1e-15);
  // A uniform disc has E|p|^2 = R^2 / 2; the 37 points come within 1 %.
  EXPECT_NEAR(second_moment, 0.5 * R * R, 0.01 * 0.5 * R * R);
  // Rays spread outwards with the point's radius; the centre's goes straight down.
  EXPECT_EQ(jet_ray_direction(points[0], R, 0.1), Eigen::Vector3d(0, 0, -1));
  const Eigen::Vector3d edge = jet_ray_direction(Eigen::Vector2d(R, 0), R, 0.1);
  EXPECT_NEAR(edge.x() / -edge.z(), 0.1, 1e-12);
}


// A pose whose jets blow along the links into the junctions, the base and the next module.
RobotState pitched(double theta) {
  RobotState s = spidar_model().neutral_state();
  s.p_WB.z() = 2.0;
  s.theta.setConstant(theta);
  return s;
}

TEST(Downwash, EachBlockedRayPushesWithItsShareOfTheJet) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(Downwash::make(c, model), nullptr);
  c.downwash = true;
  auto downwash = Downwash::make(c, model);
  FakeView view(model);
  downwash->attach(view);
  // Extended pose: each module blows down into free air.
  view.pose(pitched(0.0));
  downwash->cast(view);
  EXPECT_EQ(downwash->blocked_fraction().maxCoeff(), 0.0);
  downwash->rotor_push(0, 10.0, view);
  EXPECT_TRUE(view.forces.empty());
  // Pitched: some rays meet other links; each pushes C_d T / (2 x 37) along the air, at the
  // point it met, on another segment's body.
  view.pose(pitched(1.5));
  downwash->cast(view);
  const Eigen::VectorXd f = downwash->blocked_fraction();
  EXPECT_GT(f.minCoeff(), 0.0);
  EXPECT_LT(f.maxCoeff(), 1.0);
  for (int r = 2; r < 8; ++r) EXPECT_EQ(f[r], f[r % 2]) << "rotor " << r + 1;  // fourfold symmetry
  downwash->rotor_push(0, 10.0, view);
  ASSERT_EQ(static_cast<long>(view.forces.size()), std::lround(f[0] * 37.0));
  const Eigen::Isometry3d X_WF = view.rotors[0];
  const int own = model.description().rotors[0].link;
  for (const auto& push : view.forces) {
    EXPECT_NEAR(push.f_W.norm(), 1.2 * 10.0 / (2.0 * 37.0), 1e-12);
    EXPECT_LT(push.f_W.normalized().dot(-X_WF.linear().col(2)), 1.0 + 1e-12);
    EXPECT_GT(push.f_W.normalized().dot(-X_WF.linear().col(2)), std::cos(std::atan(0.1)) - 1e-12);  // the spread
    EXPECT_NE(push.body, own);
    EXPECT_LT((push.p_W - X_WF.translation()).norm(), c.downwash_length + 1e-9);
  }
  // Short jets reach nothing.
  c.downwash_length = 0.01;
  auto short_jets = Downwash::make(c, model);
  short_jets->attach(view);
  short_jets->cast(view);
  EXPECT_EQ(short_jets->blocked_fraction().maxCoeff(), 0.0);
}

TEST(Downwash, CastsEveryIntervalAndForgetsItsHitsAtAReset) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.downwash = true;
  c.downwash_interval = 10;
  auto downwash = Downwash::make(c, model);
  FakeView view(model);
  downwash->attach(view);
  view.pose(pitched(1.5));
  view.step_count = 3;  // not a casting step
  downwash->prepare(view);
  EXPECT_EQ(downwash->blocked_fraction().maxCoeff(), 0.0);
  view.step_count = 20;
  downwash->prepare(view);
  EXPECT_GT(downwash->blocked_fraction().minCoeff(), 0.0);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(num_rotors());
  downwash->reset({model.neutral_state(), zero}, view);
  EXPECT_EQ(downwash->blocked_fraction().maxCoeff(), 0.0);
}

// ---- Body drag ----

TEST(BodyDrag, PushesTheBaseAgainstItsVelocityQuadratically) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(BodyDrag::make(c, model), nullptr);
  c.body_drag_area = 0.23;
  auto drag = BodyDrag::make(c, model);
  FakeView view(model);
  view.v_com = Eigen::Vector3d(3.0, -4.0, 12.0);  // |v| = 13 m/s
  drag->body_wrench(view);
  ASSERT_EQ(view.forces.size(), 1u);
  EXPECT_EQ(view.forces[0].body, 0);
  const Eigen::Vector3d expected = -0.5 * 1.225 * 0.23 * 13.0 * view.v_com;
  EXPECT_NEAR((view.forces[0].f_W - expected).norm(), 0.0, 1e-12);
}

// ---- Model error ----

TEST(ModelError, PerturbsEveryMassiveLinkFromTheSeed) {
  const RobotModel& model = spidar_model();
  const RobotDescription& d = model.description();
  SimulationConfig c;
  EXPECT_EQ(MassPropertyError::make(c, model), nullptr);
  c.mass_error_std = 0.1;
  c.com_error_std = 0.01;
  c.seed = 11;
  auto urdf = [&] {
    BuildOptions o;
    for (const LinkDescription& l : d.links) o.inertials.push_back(l.inertial);
    return o;
  };
  BuildOptions a = urdf(), b = urdf(), other = urdf();
  MassPropertyError::make(c, model)->configure(a);
  MassPropertyError::make(c, model)->configure(b);
  c.seed = 12;
  MassPropertyError::make(c, model)->configure(other);
  // Link by link: scale = max(0.2, 1 + std N), then three COM offsets, from the seed's stream.
  NormalStream unit;
  unit.restart(11, MassPropertyError::kStream);
  int changed = 0;
  for (size_t l = 0; l < d.links.size(); ++l) {
    const Inertial& in = d.links[l].inertial;
    EXPECT_EQ(a.inertials[l].mass, b.inertials[l].mass);
    if (in.mass <= 0.0) {
      EXPECT_EQ(a.inertials[l].mass, in.mass);
      continue;
    }
    const double scale = std::max(0.2, 1.0 + 0.1 * unit());
    EXPECT_EQ(a.inertials[l].mass, in.mass * scale);
    EXPECT_EQ(a.inertials[l].inertia, in.inertia * scale);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(a.inertials[l].com[i], in.com[i] + 0.01 * unit());
    changed += a.inertials[l].mass != other.inertials[l].mass;
  }
  EXPECT_GT(changed, 10);
}

// ---- Compliant contact ----

TEST(CompliantContact, GivesTheCollidersItsSpringAndDamper) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(CompliantContact::make(c, model), nullptr);
  c.contact_stiffness = 20000.0;
  c.contact_damping = 551.6;
  BuildOptions o;
  CompliantContact::make(c, model)->configure(o);
  EXPECT_EQ(o.contact_stiffness, 20000.0);
  EXPECT_EQ(o.contact_damping, 551.6);
  c.contact_stiffness = 0.0;  // a damper without its spring
  EXPECT_THROW(c.validate(), ModelError);
}

// ---- The list ----

std::vector<std::string> names(const std::vector<Component*>& list) {
  std::vector<std::string> out;
  for (const Component* c : list) out.push_back(c->name());
  return out;
}

// The names of `list` that are among `of`, in the list's order.
std::vector<std::string> among(const std::vector<Component*>& list, const std::vector<std::string>& of) {
  std::vector<std::string> out;
  for (const std::string& n : names(list))
    if (std::find(of.begin(), of.end(), n) != of.end()) out.push_back(n);
  return out;
}

// The effects named here, in the stages the header of effects.hpp writes; an effect added to
// the list checks its own place in its own test (so this one need not change).
TEST(Effects, OffAreNotBuiltAndOnActOnTheThrustInTheListsOrder) {
  const RobotModel& model = spidar_model();
  EXPECT_TRUE(Effects::build(SimulationConfig(), model).owned.empty());  // the ideal world: nothing runs
  SimulationConfig c;
  c.servo_model = c.rotor_lag = c.rotor_noise = c.ground_effect = c.battery_sag = c.downwash = true;
  c.joint_command_rate = 10.0;
  c.thrust_spread_std = 0.02;
  c.body_drag_area = 0.2;
  c.mass_error_std = 0.01;
  c.contact_stiffness = 2e4;
  const ComponentSet set = Effects::build(c, model);
  EXPECT_EQ(set.owned.size(), 11u);  // the ones switched on above
  using Names = std::vector<std::string>;
  EXPECT_EQ(among(set.limit_thrust, {"battery_sag"}), Names{"battery_sag"});
  EXPECT_EQ(among(set.rotor_response, {"rotor_dynamics", "rotor_noise"}), (Names{"rotor_dynamics", "rotor_noise"}));
  EXPECT_EQ(among(set.scale_thrust, {"thrust_spread", "ground_effect"}), (Names{"thrust_spread", "ground_effect"}));
  EXPECT_EQ(among(set.rotor_push, {"downwash"}), Names{"downwash"});
  EXPECT_EQ(among(set.body_wrench, {"body_drag"}), Names{"body_drag"});
  EXPECT_EQ(among(set.command, {"joint_command_path"}), Names{"joint_command_path"});
  EXPECT_EQ(among(set.configure, {"dynamixel_servo", "model_error", "compliant_contact"}),
            (Names{"dynamixel_servo", "model_error", "compliant_contact"}));
  EXPECT_EQ(among(set.restart, {"rotor_noise"}), Names{"rotor_noise"});
  ASSERT_NE(set.servo_law, nullptr);
  EXPECT_STREQ(set.servo_law->name(), "dynamixel_servo");
  EXPECT_NE(set.find<Downwash>(), nullptr);
}

}  // namespace
}  // namespace spidar
