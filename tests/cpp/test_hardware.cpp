// Hardware effects against their own models (effects/*.hpp): the Dynamixel register mapping,
// backlash, pulley compliance, the torque-speed line, encoder quantisation, ground effect,
// battery sag; and in the Simulation: joint stops, the joint command path, servo encoders.
#include <gtest/gtest.h>

#include <cmath>

#include "spidar/model/robot_model.hpp"
#include "spidar/sim/closed_loop.hpp"
#include "spidar/sim/effects/effects.hpp"
#include "spidar/sim/simulation.hpp"

namespace spidar {
namespace {

const std::string kUrdf = std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf";
constexpr double kPi = 3.14159265358979323846;

const RobotModel& spidar_model() {
  static const RobotModel model = RobotModel::from_urdf_file(kUrdf);
  return model;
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

// ---- In the simulation ----

// A hip pitch pushed hard past its +90 deg end (the servo saturates at 6.5 N m): with stops
// it stays inside its range.
double hip_angle_after_push(bool stops) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.joint_stops = stops;
  Simulation sim(model, c);
  RobotState s = model.neutral_state();
  s.p_WB.z() = 2.0;
  s.q[1] = 1.4;  // joint1_pitch near its stop
  sim.reset(s);
  sim.set_joint_targets(s.q);
  const std::string base = model.description().links[0].name;
  const double weight = model.total_mass() * kGravity;
  for (int i = 0; i < 1500; ++i) {
    // 40 N across the inner link's rod at 0.5 m (20 N m about the hip), along -z of the link
    // frame, which turns the pitch positive; the base is held up against gravity and the push.
    const Eigen::Matrix3d R = sim.link_pose("link1").linear();
    const Eigen::Vector3d f = R * Eigen::Vector3d(0.0, 0.0, -40.0);
    sim.set_external_wrench("link1", f, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5, 0.0, 0.0));
    sim.set_external_wrench(base, Eigen::Vector3d(0.0, 0.0, weight) - f, Eigen::Vector3d::Zero());
    sim.step();
  }
  return sim.state().q[1];
}

TEST(JointStops, HipCannotFoldPastItsRange) {
  const double upper = spidar_model().description().joints[spidar_model().description().joint_index("joint1_pitch")].upper;
  const double with = hip_angle_after_push(true);
  const double without = hip_angle_after_push(false);
  EXPECT_LE(with, upper + 0.01);
  EXPECT_GT(without, upper + 0.05);  // the same push folds it without the stop
}

TEST(JointCommands, TargetsAreSampledAtTheRateAndDelayed) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.joint_command_rate = 10.0;
  c.joint_command_latency = 0.02;
  Simulation sim(model, c);
  RobotState s = model.neutral_state();
  s.p_WB.z() = 2.0;
  sim.reset(s);
  sim.step();  // the first instant (t = 0) sampled the reset targets
  Eigen::VectorXd target = s.q;
  target[1] = 0.3;
  sim.set_joint_targets(target);
  const double q0 = sim.joint_setpoints()[1];
  sim.step(118);  // t = 0.119 s: the 0.1 s sample is still on its way (20 ms)
  EXPECT_EQ(sim.joint_setpoints()[1], q0);
  sim.step(2);  // t = 0.121 s: it arrived at 0.12 s and the setpoint moves
  EXPECT_GT(sim.joint_setpoints()[1], q0);
}

TEST(ServoModelInSimulation, EncodersAreQuantisedAndSameSeedIsBitIdentical) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.servo_model = true;
  Simulation a(model, c), b(model, c);
  RobotState s = model.neutral_state();
  s.p_WB.z() = 2.0;
  a.reset(s);
  b.reset(s);
  a.step(200);
  b.step(200);
  const SensorReadings ra = a.sensors(), rb = b.sensors();
  const double res = c.joint_servo.angle_resolution();
  for (int k = 0; k < model.num_joints(); ++k) {
    EXPECT_NEAR(ra.q[k] / res, std::round(ra.q[k] / res), 1e-6);
    EXPECT_EQ(ra.q[k], rb.q[k]);
  }
  EXPECT_EQ(a.state().p_WB, b.state().p_WB);
}

TEST(HardwareConfig, BadValuesAreRefusedWithTheFieldName) {
  const RobotModel& model = spidar_model();
  auto message = [&](const SimulationConfig& c) {
    try {
      Simulation sim(model, c);
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SimulationConfig c;
  c.joint_servo.p_gain = -1.0;
  EXPECT_NE(message(c).find("joint_servo.p_gain = -1"), std::string::npos) << message(c);
  c = SimulationConfig();
  c.gimbal_pitch_servo.pwm_limit = 900.0;
  EXPECT_NE(message(c).find("gimbal_pitch_servo.pwm_limit"), std::string::npos);
  c = SimulationConfig();
  c.joint_command_rate = -10.0;
  EXPECT_NE(message(c).find("joint_command_rate"), std::string::npos);
  c = SimulationConfig();
  c.battery_voltage = 30.0;
  EXPECT_NE(message(c).find("battery_voltage"), std::string::npos);
  c = SimulationConfig();
  c.motor_model = true;  // without its values
  EXPECT_NE(message(c).find("rotor_motor.resistance"), std::string::npos);
  c = SimulationConfig();
  c.thrust_spread_std = 0.6;
  EXPECT_NE(message(c).find("thrust_spread_std"), std::string::npos);
  c = SimulationConfig();
  c.contact_damping = 10.0;  // a damper without its spring
  EXPECT_EQ(message(c), "contact_damping = 10 N s/m must be 0 without contact_stiffness (0 and 0: rigid contact)");
  c = SimulationConfig();
  c.imu_gyro_noise_density = -1.0;
  EXPECT_NE(message(c).find("imu_gyro_noise_density"), std::string::npos);
  c = SimulationConfig();
  c.air_density = 0.0;
  EXPECT_NE(message(c).find("air_density"), std::string::npos);
}

TEST(ThrustSpread, EachRotorGivesItsOwnShareOfTheCommand) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.thrust_spread_std = 0.05;
  c.seed = 3;
  Simulation sim(model, c), again(model, c);
  RobotState s = model.neutral_state();
  s.p_WB.z() = 2.0;
  sim.reset(s);
  again.reset(s);
  const Eigen::VectorXd cmd = Eigen::VectorXd::Constant(model.num_rotors(), 10.0);
  sim.set_thrusts(cmd);
  again.set_thrusts(cmd);
  sim.step();
  again.step();
  const Eigen::VectorXd& t = sim.applied_thrusts();
  EXPECT_EQ(t, again.applied_thrusts());  // drawn from the seed
  double spread = 0.0;
  for (int r = 0; r < t.size(); ++r) spread = std::max(spread, std::abs(t[r] / 10.0 - 1.0));
  EXPECT_GT(spread, 0.005);
  EXPECT_LT(spread, 0.25);
}

// The robot standing still on its four feet after `settle` steps (the servos hold the pose).
Simulation standing(const SimulationConfig& c, int settle) {
  const RobotModel& model = spidar_model();
  Simulation sim(model, c);
  RobotState s = model.neutral_state();
  s.q = standing_pose(model, Scenario());
  s.p_WB.z() = base_height_on_ground(model, s);
  sim.reset(s);
  sim.set_joint_targets(s.q);
  sim.step(settle);
  return sim;
}

TEST(ImuGyro, NoiseBiasAndLowPassFollowTheirModel) {
  SimulationConfig c;
  c.imu_gyro = true;
  c.imu_gyro_noise_density = 1e-3;  // large against the standing robot's own motion
  c.imu_gyro_bias_std = 0.02;
  c.seed = 5;
  Simulation sim = standing(c, 500);
  const int n = 10000;
  Eigen::MatrixXd w(3, n), truth(3, n);
  for (int k = 0; k < n; ++k) {
    sim.step();
    w.col(k) = sim.sensors().w_B;
    truth.col(k) = sim.state().w_B;
  }
  const Eigen::MatrixXd e = w - truth;
  const Eigen::Vector3d mean = e.rowwise().mean();
  const double expected_std = c.imu_gyro_noise_density * std::sqrt(kPi / 2.0 * c.imu_gyro_bandwidth);
  const double a = std::exp(-2.0 * kPi * c.imu_gyro_bandwidth * c.dt);  // lag-1 correlation
  for (int i = 0; i < 3; ++i) {
    const Eigen::VectorXd d = e.row(i).transpose().array() - mean[i];
    const double var = d.squaredNorm() / n;
    // A first-order filter of white noise: variance (1 - a) / (1 + a) of the sampled noise's.
    const double sampled = c.imu_gyro_noise_density * std::sqrt(0.5 / c.dt);
    EXPECT_NEAR(std::sqrt(var), sampled * std::sqrt((1.0 - a) / (1.0 + a)), 0.05 * std::sqrt(var));
    EXPECT_NEAR(std::sqrt(var), expected_std, 0.12 * expected_std);  // the datasheet form
    const double lag1 = d.head(n - 1).dot(d.tail(n - 1)) / (n - 1) / var;
    EXPECT_NEAR(lag1, a, 0.03);
    EXPECT_GT(std::abs(mean[i]), 0.0);
  }
  // The bias is drawn from the seed: the same for the same seed, another for another seed.
  Simulation again = standing(c, 500);
  c.seed = 6;
  Simulation other = standing(c, 500);
  const double bias_0 = mean.norm();
  EXPECT_GT(bias_0, 0.002);  // |N(0, 0.02)^3| this small has probability < 1e-4
  EXPECT_EQ(again.sensors().w_B, standing([] {
              SimulationConfig d;
              d.imu_gyro = true;
              d.imu_gyro_noise_density = 1e-3;
              d.imu_gyro_bias_std = 0.02;
              d.seed = 5;
              return d;
            }(), 500).sensors().w_B);
  EXPECT_NE(again.sensors().w_B, other.sensors().w_B);
}

TEST(ContactCompliance, FeetSinkByTheirLoadOverTheStiffness) {
  SimulationConfig rigid;
  SimulationConfig soft;
  soft.contact_stiffness = 20000.0;
  soft.contact_damping = 400.0;
  Simulation a = standing(rigid, 2000), b = standing(soft, 2000);
  const FootContacts fa = a.foot_contacts(), fb = b.foot_contacts();
  const double sink = a.state().p_WB.z() - b.state().p_WB.z();
  // Each foot's spring carries its own normal force: the base sinks by about their mean over k.
  const double expected = fb.normal.mean() / soft.contact_stiffness;
  EXPECT_GT(fb.normal.minCoeff(), 0.0);
  EXPECT_NEAR(sink, expected, 0.2 * expected) << "sink " << sink << " m, expected " << expected;
  // Both carry the weight on the feet alone.
  EXPECT_NEAR(fb.normal.sum(), a.total_mass() * kGravity, 0.01 * fb.normal.sum());
  EXPECT_NEAR(fa.normal.sum(), a.total_mass() * kGravity, 0.01 * fa.normal.sum());
}

TEST(BodyDrag, FallReachesTheTerminalSpeed) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.body_drag_area = 1.0;
  Simulation sim(model, c);
  RobotState s = model.neutral_state();
  s.p_WB.z() = 200.0;
  sim.reset(s);
  sim.step(6000);
  const double m = sim.total_mass();
  const double terminal = std::sqrt(2.0 * m * kGravity / (c.air_density * c.body_drag_area));
  // v(t) = v_t tanh(g t / v_t): 6 s is several time constants here.
  const double expected = terminal * std::tanh(kGravity * 6.0 / terminal);
  EXPECT_NEAR(-sim.state().v_WB.z(), expected, 0.01 * expected);
  EXPECT_GT(expected, 0.99 * terminal);
}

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

// The robot in the air with its gimbals at `theta` (every rotor), after one step.
Eigen::VectorXd blocked_fraction(double theta, double length = 1.0) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  c.downwash = true;
  c.downwash_length = length;
  Simulation sim(model, c);
  RobotState s = model.neutral_state();
  s.p_WB.z() = 2.0;
  s.theta.setConstant(theta);
  sim.reset(s);
  sim.step();
  return sim.downwash_blocked_fraction();
}

TEST(Downwash, JetsMeetOtherLinksOnlyWhenTheyPointAtThem) {
  // Extended pose: each module hangs below its own link and blows down into free air.
  EXPECT_EQ(blocked_fraction(0.0).maxCoeff(), 0.0);
  // Gimbals pitched 1.5 rad: the jets run along the links, into the junctions, the base and
  // the next module; the robot's fourfold symmetry gives one value per inner and outer rotor.
  const Eigen::VectorXd f = blocked_fraction(1.5);
  EXPECT_GT(f.minCoeff(), 0.0);
  EXPECT_LT(f.maxCoeff(), 1.0);
  for (int r = 2; r < 8; ++r) EXPECT_EQ(f[r], f[r % 2]) << "rotor " << r + 1;
  // Short jets reach nothing.
  EXPECT_EQ(blocked_fraction(1.5, 0.01).maxCoeff(), 0.0);
}

TEST(Downwash, PushOnTheOtherLinksIsTheBlockedShareOfTheJet) {
  // Rotor 1 alone, its gimbal pitched so that its jet blows along its link into the
  // junction and the base: the robot's linear momentum after one step differs by dt times
  // the push, C_d T / (2 n) per blocked ray along the air (the rays spread by at most
  // atan(0.1), so their sum is within 0.5 % of the sum of their sizes).
  const RobotModel& model = spidar_model();
  RobotState s = model.neutral_state();
  s.p_WB.z() = 2.0;
  s.theta.setConstant(1.5);
  auto momentum_after_step = [&](bool downwash) {
    SimulationConfig c;
    c.downwash = downwash;
    Simulation sim(model, c);
    sim.reset(s);
    Eigen::VectorXd thrust = Eigen::VectorXd::Zero(model.num_rotors());
    thrust[0] = 10.0;
    sim.set_thrusts(thrust);
    sim.step();
    return std::make_pair(sim.linear_momentum(), sim.downwash_blocked_fraction());
  };
  const auto [p_on, frac] = momentum_after_step(true);
  const auto [p_off, unused] = momentum_after_step(false);
  (void)unused;
  const double dt = SimulationConfig().dt;
  const double expected = 1.2 * 10.0 / 2.0 * frac[0] * dt;  // size of the impulse
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR((p_on - p_off).norm(), expected, 0.02 * expected);
}

}  // namespace
}  // namespace spidar
