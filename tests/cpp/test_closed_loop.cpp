// The closed loop in the air: hover holds the target, the aerial transformation stays
// within bounds, and the loop is reproducible. Short runs; the full-length numbers come
// from `spidar run aerial_transformation`.
#include <gtest/gtest.h>

#include "paper_missions.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;

using namespace test;

Eigen::Vector3d rms(const Eigen::MatrixXd& m) {
  return (m.array().square().colwise().mean()).sqrt();
}

class ClosedLoopTest : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(kUrdf);
};

TEST_F(ClosedLoopTest, HoverHoldsTheTargetWithNoise) {
  Scenario sc;
  sc.duration = 3.0;
  sc.allocation.w2 = 0.0;
  sc.sim = SimulationConfig::realistic();
  sc.sim.seed = 3;
  const ClosedLoopLog log = run_scenario(model, sc, hover_mission());
  ASSERT_EQ(log.time.size(), 300);
  EXPECT_LT(rms(log.position_error).maxCoeff(), 0.01);
  EXPECT_LT(rms(log.rotation_error).maxCoeff() * 180.0 / M_PI, 0.5);
  EXPECT_LE(log.thrust.maxCoeff(), model.max_thrust().minCoeff() + 1e-9);
  EXPECT_GE(log.thrust.minCoeff(), 0.0);
}

TEST_F(ClosedLoopTest, TransformationStartStaysWithinBounds) {
  Scenario sc;
  sc.duration = 6.0;  // hover 2 s, then half of the first motion
  sc.allocation.w2 = 0.0;
  const ClosedLoopLog log = run_scenario(model, sc, aerial_transformation_mission());
  // The joints moved toward the standing pose.
  EXPECT_GT(log.q(log.q.rows() - 1, 3), 0.5);
  EXPECT_LT(log.position_error.cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LT(log.rotation_error.cwiseAbs().maxCoeff() * 180.0 / M_PI, 3.0);
  EXPECT_LE(log.joint_torque.cwiseAbs().maxCoeff(), model.joint_max_torque().minCoeff() + 1e-9);
  EXPECT_LE(log.thrust.maxCoeff(), model.max_thrust().minCoeff() + 1e-9);
  EXPECT_LT(log.allocation_residual.maxCoeff(), 1e-3);
}

TEST_F(ClosedLoopTest, SameSeedSameRun) {
  Scenario sc;
  sc.duration = 1.0;
  sc.sim = SimulationConfig::realistic();
  sc.sim.seed = 11;
  const ClosedLoopLog a = run_scenario(model, sc, hover_mission()), b = run_scenario(model, sc, hover_mission());
  EXPECT_EQ((a.base_position - b.base_position).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.thrust - b.thrust).cwiseAbs().maxCoeff(), 0.0);
}

TEST_F(ClosedLoopTest, BadScenarioIsRefused) {
  Scenario sc;
  sc.control_rate = 5000.0;  // faster than the 1 kHz physics
  EXPECT_THROW(run_scenario(model, sc, hover_mission()), ModelError);
  sc = Scenario();
  // 1 s would need 2.4 rad/s from 0.34 rad/s servos.
  EXPECT_THROW(run_scenario(model, sc, aerial_transformation_mission(2.0, 1.0)), ModelError);
}

// The paper's terrestrial settings (spidar.experiments presets "leg_lift", "walk").
Scenario terrestrial() {
  Scenario sc;
  sc.inner_pitch = -16.0 * M_PI / 180.0;
  sc.terrestrial_allocation.w1 = 1.0;
  sc.terrestrial_allocation.w2 = 1.0;
  sc.terrestrial_allocation.max_joint_torque = 1.5;
  sc.joint_feedforward = true;
  sc.allocation.w2 = 0.0;
  return sc;
}

// The paper's leg lift (k_b = 25, inner pitch to -28 deg), shortened: lift at 1 s.
constexpr double kLiftPitch = -28.0 * M_PI / 180.0, kLiftStart = 1.0;
Scenario leg_lift(double duration) {
  Scenario sc = terrestrial();
  sc.altitude_gain = 25.0;
  sc.duration = duration;
  return sc;
}
Mission leg_lift_phases(double hold) { return leg_lift_mission(kLiftStart, hold, 1.0, kLiftPitch); }

TEST_F(ClosedLoopTest, LegLiftUnloadsTheFootAndTouchesDownAgain) {
  const Scenario sc = leg_lift(8.0);
  const double hold = 4.0;
  const ClosedLoopLog log = run_scenario(model, sc, leg_lift_phases(hold));
  const int up = static_cast<int>(4.5 * sc.control_rate);  // leg up, settled
  EXPECT_EQ(log.stance(up, 0), 0);
  EXPECT_LT(log.contact_normal(up, 0), 1e-9);               // the foot is in the air
  EXPECT_NEAR(log.q(up, 1), kLiftPitch, 0.02);            // joint1_pitch at the lift angle
  // Leg 1's rotors carry it: their thrust is well above the other legs' mean.
  const double mine = log.thrust(up, 0) + log.thrust(up, 1);
  const double others = (log.thrust.row(up).sum() - mine) / 3.0;
  EXPECT_GT(mine, 1.5 * others);
  EXPECT_LT(log.position_error.row(up).norm(), 0.01);
  EXPECT_LT(log.rotation_error.row(up).norm() * 180.0 / M_PI, 0.5);
  EXPECT_GT(log.touchdown_time, kLiftStart + hold);
  EXPECT_GT(log.contact_normal(log.time.size() - 1, 0), 1.0);  // back on the floor
}

// The planned acceleration of the lifted leg in the allocation (M qdd in eq 18, A_G qdd in
// the wrench): the rotors take the inertial load, so the servos need less torque while the
// leg rises than with the quasi-static allocation alone.
TEST_F(ClosedLoopTest, PlannedAccelerationLowersTheLiftTorques) {
  Scenario sc = leg_lift(2.7);
  auto lift_torque = [&](bool motion) {
    sc.joint_motion_feedforward = motion;
    const ClosedLoopLog log = run_scenario(model, sc, leg_lift_phases(2.0));
    double peak = 0.0;  // while the leg rises (the profile takes ~1.5 s)
    for (int k = 0; k < log.time.size(); ++k)
      if (log.time[k] >= 1.05 && log.time[k] < 2.7) peak = std::max(peak, log.joint_torque_peak.row(k).maxCoeff());
    return peak;
  };
  const double quasi_static = lift_torque(false), with_motion = lift_torque(true);
  EXPECT_GT(quasi_static, 2.0);
  EXPECT_LT(with_motion, quasi_static - 0.4);
}

// The tick hook: called once per control tick with the commands, which it may replace.
TEST_F(ClosedLoopTest, TickHookSeesEveryTickAndItsCommandsAreApplied) {
  Scenario sc;
  sc.duration = 0.5;
  int calls = 0;
  const Mission hover = hover_mission();
  const ClosedLoopLog plain = run_scenario(model, sc, hover);
  const ClosedLoopLog same = run_scenario(model, sc, hover, [&](ControlTick&) { ++calls; });
  EXPECT_EQ(calls, plain.time.size());
  EXPECT_EQ((same.base_position - plain.base_position).cwiseAbs().maxCoeff(), 0.0);
  const ClosedLoopLog off = run_scenario(model, sc, hover, [](ControlTick& tick) { tick.thrust.setZero(); });
  EXPECT_EQ(off.thrust_command.cwiseAbs().maxCoeff(), 0.0);
  // Rotors off from the start: free fall (0.44 m in 0.3 s, before the feet reach the floor).
  // (semi-implicit Euler at 1 ms: g dt^2 n (n + 1) / 2 after n = 300 steps)
  EXPECT_NEAR(off.base_position(0, 2) - off.base_position(30, 2), kGravity * 1e-6 * 300 * 301 / 2, 1e-3);
  EXPECT_THROW(run_scenario(model, sc, hover, [](ControlTick& tick) { tick.phi.resize(2); }), ModelError);
  EXPECT_THROW(run_scenario(model, sc, hover, [](ControlTick& tick) { tick.joint_targets[0] = std::nan(""); }), ModelError);
}

TEST_F(ClosedLoopTest, OneGaitCycleWalksOneStrideThenTakesOff) {
  Scenario sc = terrestrial();
  sc.duration = 60.0;
  const double stride = 0.2;
  const ClosedLoopLog log = run_scenario(model, sc, seamless_mission(1, stride, 3.0));
  ASSERT_GT(log.takeoff_time, 0.0) << "the gait did not finish";
  EXPECT_EQ(log.gait_cycle.maxCoeff(), 1);
  const int n = static_cast<int>(log.time.size());
  const int before = static_cast<int>(std::lround((log.takeoff_time - log.time[0]) * sc.control_rate)) - 1;
  // One stride forward, within a few centimetres, without falling.
  EXPECT_NEAR(log.base_position(before, 0) - log.base_position(0, 0), stride, 0.05);
  EXPECT_GT(log.base_position.col(2).head(before).minCoeff(), 0.3);
  EXPECT_LT(log.base_rpy.topRows(before).leftCols(2).cwiseAbs().maxCoeff() * 180.0 / M_PI, 5.0);
  // Airborne at the end, near the climb target.
  EXPECT_LT(log.contact_normal.row(n - 1).maxCoeff(), 1e-9);
  EXPECT_LT(log.position_error.row(n - 1).norm(), 0.15);
  EXPECT_LE(log.thrust.maxCoeff(), model.max_thrust().minCoeff() + 1e-9);
}

}  // namespace
}  // namespace spidar
