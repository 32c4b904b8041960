// Hardware effects in the whole Simulation (each effect alone against its equations:
// test_effects.cpp): joint stops, the joint command path, servo encoders, the settings'
// messages, thrust spread, the gyro, compliant contact, body drag, downwash.
#include <gtest/gtest.h>

#include <cmath>

#include "spidar/model/robot_model.hpp"
#include "paper_missions.hpp"
#include "spidar/sim/effects/effects.hpp"
#include "spidar/sim/simulation.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;
using testing::spidar_model;
constexpr double kPi = 3.14159265358979323846;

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

// The flat key the user writes, its value with its unit, and what is allowed.
TEST(HardwareConfig, MessagesNameTheKeyWithItsPrefix) {
  auto message = [](const SimulationConfig& c) {
    try {
      c.validate("sim.");
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SimulationConfig c;
  EXPECT_EQ(message(c), "");
  c.joint_servo.backlash = 0.6;
  EXPECT_EQ(message(c), "sim.joint_servo.backlash = 0.6 rad must be in [0, 0.5]");
  c = SimulationConfig();
  c.battery_voltage = 30.0;
  EXPECT_EQ(message(c), "sim.battery_voltage = 30 V must be at most battery_full_voltage = 25.2 V");
  c = SimulationConfig();
  c.gimbal_roll_gains.kd = -1.0;
  EXPECT_EQ(message(c), "sim.gimbal_roll_gains.kd = -1 N m s/rad must be >= 0 and finite");
  c = SimulationConfig();
  c.downwash_interval = 0;
  EXPECT_EQ(message(c), "sim.downwash_interval = 0 must be >= 1");
  c = SimulationConfig();
  c.mocap_latency = std::nan("");
  EXPECT_EQ(message(c), "sim.mocap_latency = nan s must be in [0, 1]");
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
