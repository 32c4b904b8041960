// The authors' controller (Scenario: joint_stretch_bias, takeoff_gimbal_hold,
// takeoff_integral_gravity): each piece alone against its equation, then in a closed loop.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "paper_missions.hpp"
#include "spidar/allocation/vectoring.hpp"
#include "spidar/control/flight_control.hpp"
#include "spidar/loop/closed_loop.hpp"
#include "spidar/loop/takeoff_hold.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;
using testing::spidar_model;


// ---- Alone ----

TEST(TakeoffGimbalHold, NominalAnglesPointEveryThrustAlongTheCogZ) {
  const RobotModel& model = spidar_model();
  RobotState s = model.neutral_state();
  for (int j = 0; j < model.num_joints(); ++j) s.q[j] = 0.3 * std::sin(1.7 * j + 0.4);  // a crooked pose
  ModelData data(model);
  update(model, s, data);
  const TakeoffGimbalHold hold(8.0);
  Eigen::VectorXd phi = Eigen::VectorXd::Zero(model.num_rotors()), theta = phi;
  hold.nominal_angles(data, phi, theta);
  for (int i = 0; i < model.num_rotors(); ++i) {
    const Eigen::Vector3d u_C = data.R_CL[i] * force_from_vectoring(1.0, phi[i], theta[i]);
    EXPECT_NEAR((u_C - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12) << "rotor " << i;
  }
}

TEST(TakeoffGimbalHold, HoldsUntilTheAccelerationOrTheLiftOffAndThenNeverAgain) {
  TakeoffGimbalHold hold(8.0);
  EXPECT_FALSE(hold.holding());  // not before a takeoff
  hold.start(0.36);
  EXPECT_TRUE(hold.update(2.0, 0.36));
  EXPECT_TRUE(hold.update(7.99, 0.365));
  EXPECT_FALSE(hold.update(8.0, 0.365));  // the threshold reached
  EXPECT_FALSE(hold.update(0.0, 0.36));   // and it stays released
  hold.start(0.36);
  EXPECT_TRUE(hold.update(1.0, 0.369));
  EXPECT_FALSE(hold.update(1.0, 0.36 + TakeoffGimbalHold::kLiftOff + 1e-6));  // risen 1 cm
  TakeoffGimbalHold off(0.0);
  off.start(0.36);
  EXPECT_FALSE(off.update(0.0, 0.36));
}

TEST(FlightControlTakeoff, IntegralGravityFillsAtKiTimesTheHeightError) {
  const RobotModel& model = spidar_model();
  RobotState s = model.neutral_state();
  ModelData data(model);
  update(model, s, data);
  CentroidalGains gains;  // K_f,i,z = 1.2
  const double tick = 0.025;
  CentroidalTarget target;
  target.p_WC = data.p_WC + Eigen::Vector3d(0.0, 0.0, 0.5);  // 0.5 m above the CoG
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(model.num_joints());
  FlightControl authors(model.total_mass(), gains, 0.0, tick), ours(model.total_mass(), gains, 0.0, tick);
  authors.take_off(0.0, 1e-9, true);
  ours.take_off(0.0, 1e-9, false);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (int k = 1; k <= 10; ++k) {
    authors.update(k * tick, data, target, s.p_WB, zero, zero, qd);
    ours.update(k * tick, data, target, s.p_WB, zero, zero, qd);
    EXPECT_NEAR(authors.gravity_share(), k * 1.2 * 0.5 * tick / kGravity, 1e-12);
    EXPECT_EQ(ours.gravity_share(), 1.0);
  }
  // The commanded vertical acceleration: the PD terms (K_p e, the integral held at zero) plus
  // the gravity carried so far; ours carries all of it, plus its own integral.
  const double g10 = 10 * 1.2 * 0.5 * tick;
  EXPECT_NEAR(authors.commanded_vertical_acceleration(), 2.8 * 0.5 + g10, 1e-9);
  EXPECT_NEAR(ours.commanded_vertical_acceleration(), 2.8 * 0.5 + 1.2 * 10 * 0.5 * tick + kGravity, 1e-9);
  // Once full, it stays full (eq 11 as printed).
  for (int k = 11; k < 2000; ++k) authors.update(k * tick, data, target, s.p_WB, zero, zero, qd);
  EXPECT_EQ(authors.gravity_share(), 1.0);
}

// ---- In a closed loop ----

Scenario hardware_servos() {
  Scenario sc;
  sc.control_rate = 40.0;
  sc.sim.servo_model = true;
  sc.sim.joint_servo.pulley_ratio = 2.0;
  sc.sim.joint_servo.pulley_stiffness = 200.0;  // the authors' 0.005 rad/(N m)
  sc.terrestrial_allocation.w1 = 1.0;
  sc.terrestrial_allocation.w2 = 1.0;
  sc.terrestrial_allocation.max_joint_torque = 1.5;
  return sc;
}

// Standing on compliant pulleys: the bias moves each target by the stretch its torque causes, so
// the joints stand nearer the planned pose than without it.
TEST(StretchBias, MovesTheTargetsByTheStretchAndStandsNearerThePose) {
  const RobotModel& model = spidar_model();
  auto stand_error = [&](double bias, Eigen::VectorXd* offset) {
    Scenario sc = hardware_servos();
    sc.joint_stretch_bias = bias;
    sc.duration = 2.0;
    ClosedLoop loop(model, sc, {test::stand(kForever)});
    loop.run();
    const ClosedLoopLog log = loop.log();
    const Eigen::Index last = log.time.size() - 1;
    const Eigen::VectorXd pose = standing_pose(model, sc);
    if (offset) *offset = log.q_target.row(last).transpose() - pose;
    // The last row's target bias against the allocation's torque of that row (eq 18's tau_q).
    if (offset) EXPECT_NEAR((*offset - bias * log.joint_torque_command.row(last).transpose()).norm(), 0.0, 1e-12);
    return (log.q.row(last).transpose() - pose).norm();
  };
  Eigen::VectorXd offset;
  const double without = stand_error(0.0, nullptr);
  const double with = stand_error(0.005, &offset);
  EXPECT_GT(offset.cwiseAbs().maxCoeff(), 1e-3);  // the torques are not small: the bias moved targets
  EXPECT_LT(with, 0.6 * without);
}

// The takeoff with the authors' hold: the number of aerial ticks whose vectoring angles are the
// nominal ones (thrust along the CoG z, from the readings the controller used) before the first
// tick that is not, and the number of ticks after it.
std::pair<int, int> held_and_released(bool integral_gravity) {
  const RobotModel& model = spidar_model();
  Scenario sc;
  sc.control_rate = 40.0;
  sc.takeoff_gimbal_hold = 8.0;
  sc.takeoff_integral_gravity = integral_gravity;
  sc.duration = 1.5;
  int held = 0, released = 0;
  const TakeoffGimbalHold nominal(8.0);
  ModelData data(model);
  Eigen::VectorXd phi(model.num_rotors()), theta(model.num_rotors());
  auto hook = [&](ControlTick& c) {
    if (!c.aerial) return;
    RobotState st = model.neutral_state();
    st.p_WB = c.sensors.p_WB;
    st.R_WB = c.sensors.R_WB;
    st.q = c.sensors.q;
    update(model, st, data);
    phi = c.phi;
    theta = c.theta;
    nominal.nominal_angles(data, phi, theta);
    const bool at_nominal = (phi - c.phi).norm() < 1e-9 && (theta - c.theta).norm() < 1e-9;
    if (at_nominal && released == 0) ++held;
    if (!at_nominal) ++released;
  };
  ClosedLoop loop(model, sc, {test::stand(0.5), test::phase<Takeoff>(), test::hover(kForever)}, hook);
  loop.run();
  return {held, released};
}

// With the authors' integral takeoff the command starts near zero: the gimbals are held from the
// first aerial tick (until the thrust the joint-torque bounds ask for, all of it vertical while
// held, lifts the torso 1 cm), then follow the allocation. With gravity fed forward (ours) the
// command starts near g > 8 m/s^2 and the hold ends at once.
TEST(AuthorsTakeoff, GimbalsHeldAtNominalOnlyWhileTheCommandIsLow) {
  const auto [held, released] = held_and_released(true);
  EXPECT_GE(held, 1);
  EXPECT_GT(released, 10);
  const auto [held_ours, released_ours] = held_and_released(false);
  EXPECT_EQ(held_ours, 0);
  EXPECT_EQ(released_ours, held + released);  // every aerial tick
}

}  // namespace
}  // namespace spidar
