// Missions and the steppable loop: validation before anything runs, stepping in chunks,
// phase boundaries, landing from a hover, walking in another direction.
#include <gtest/gtest.h>

#include "spidar/loop/closed_loop.hpp"
#include "spidar/mission/control.hpp"
#include "spidar/mission/fly_to.hpp"
#include "spidar/mission/hover.hpp"
#include "spidar/mission/land.hpp"
#include "spidar/mission/leg_lift.hpp"
#include "spidar/mission/stand.hpp"
#include "spidar/mission/takeoff.hpp"
#include "spidar/mission/transform.hpp"
#include "spidar/mission/walk.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;

template <class P, class F>
std::shared_ptr<P> phase(F&& set) {
  auto p = std::make_shared<P>();
  set(*p);
  return p;
}

class MissionTest : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(kUrdf);

  // The presets' terrestrial settings (spidar.experiments._terrestrial).
  static Scenario both_modes() {
    Scenario sc;
    sc.duration = 0.0;
    sc.inner_pitch = -16.0 * M_PI / 180.0;
    sc.terrestrial_allocation.w1 = 1.0;
    sc.terrestrial_allocation.w2 = 1.0;
    sc.terrestrial_allocation.max_joint_torque = 1.5;
    sc.terrestrial_allocation.friction_cone = true;
    sc.joint_feedforward = true;
    sc.joint_motion_feedforward = true;
    sc.allocation.w2 = 0.0;
    return sc;
  }
  std::string refusal(const Scenario& sc, const Mission& m) {
    try {
      validate_mission(model, mission_settings(model, sc), m);
    } catch (const ModelError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(MissionTest, BadMissionsAreRefusedBeforeAnythingRuns) {
  const Scenario sc = both_modes();
  auto stand = phase<Stand>([](Stand& s) { s.duration = 1.0; });
  auto walk = phase<Walk>([](Walk&) {});
  auto takeoff = phase<Takeoff>([](Takeoff&) {});
  auto land = phase<Land>([](Land&) {});
  // Walking while airborne, landing on the ground.
  EXPECT_NE(refusal(sc, {stand, takeoff, walk}).find("mission[2] Walk: needs the robot on the ground"),
            std::string::npos);
  EXPECT_NE(refusal(sc, {stand, land}).find("mission[1] Land: needs the robot in the air"), std::string::npos);
  // Fields, with the value.
  auto bad_leg = phase<LegLift>([](LegLift& l) { l.leg = 7; });
  EXPECT_NE(refusal(sc, {bad_leg}).find("mission[0] LegLift: leg = 7 must be a foot index (0..3)"), std::string::npos);
  auto bad_walk = phase<Walk>([](Walk& w) { w.cycles = 0; });
  EXPECT_NE(refusal(sc, {bad_walk}).find("cycles = 0 must be >= 1"), std::string::npos);
  auto fast = phase<Transform>([](Transform& t) { t.time = 1.0; });
  EXPECT_NE(refusal(sc, {fast}).find("above their limit"), std::string::npos);
  auto nowhere = phase<FlyTo>([](FlyTo&) {});
  EXPECT_NE(refusal(sc, {nowhere}).find("waypoints is empty"), std::string::npos);
  // A phase that lasts forever needs the run's limit.
  auto forever = phase<Hover>([](Hover& h) { h.duration = kForever; });
  EXPECT_NE(refusal(sc, {forever}).find("lasts forever"), std::string::npos);
  Scenario limited = sc;
  limited.duration = 1.0;
  EXPECT_EQ(refusal(limited, {forever}), "");
  EXPECT_THROW(ClosedLoop(model, sc, {}), ModelError);
  EXPECT_THROW(ClosedLoop(model, sc, {stand, land}), ModelError);
}

TEST_F(MissionTest, WhatTheLegsOrRotorsCannotReachOrWhatLastsNoTickIsRefused) {
  Scenario sc = both_modes();
  sc.duration = 10.0;
  // A stride beyond the legs: refused naming the stride and the largest one that reaches.
  auto far = phase<Walk>([](Walk& w) { w.stride = 5.0; });
  const std::string walk = refusal(sc, {far});
  EXPECT_NE(walk.find("mission[0] Walk: stride = 5 m is beyond the legs' reach"), std::string::npos) << walk;
  EXPECT_EQ(refusal(sc, {phase<Walk>([](Walk& w) { w.stride = 0.2; })}), "");
  // The largest stride it names is accepted, a little more is not.
  const double at_most = std::stod(walk.substr(walk.find("at most ") + 8));
  EXPECT_GT(at_most, 0.2);
  EXPECT_EQ(refusal(sc, {phase<Walk>([&](Walk& w) { w.stride = at_most; })}), "");
  EXPECT_NE(refusal(sc, {phase<Walk>([&](Walk& w) { w.stride = at_most + 0.01; })}), "");
  // A waypoint below where the feet touch the floor, a speed the thrust margin cannot reach.
  auto hover = phase<Hover>([](Hover& h) { h.duration = 1.0; });
  auto low = phase<FlyTo>([](FlyTo& f) { f.waypoints = {Eigen::Vector3d(0.0, 0.0, 0.01)}; });
  EXPECT_NE(refusal(sc, {hover, low}).find("mission[1] FlyTo: waypoints[0] = [0, 0, 0.01]: z is below"),
            std::string::npos);
  auto fast = phase<FlyTo>([](FlyTo& f) {
    f.waypoints = {Eigen::Vector3d(1.0, 0.0, 0.0)};
    f.relative = true;
    f.speed = 1000.0;
  });
  EXPECT_NE(refusal(sc, {hover, fast}).find("speed = 1000 m/s cannot be reached on the 1 m segment"),
            std::string::npos);
  auto fine = phase<FlyTo>([](FlyTo& f) {
    f.waypoints = {Eigen::Vector3d(0.0, 0.3, 0.0)};
    f.relative = true;
  });
  EXPECT_EQ(refusal(sc, {hover, fine}), "");
  // Nothing would tick: every phase 0 s long, or a run shorter than one tick.
  auto none = phase<Hover>([](Hover& h) { h.duration = 0.0; });
  EXPECT_NE(refusal(sc, {none, none}).find("every phase lasts 0 s"), std::string::npos);
  EXPECT_EQ(refusal(sc, {none, hover}), "");
  Scenario short_run = sc;
  short_run.duration = 0.001;
  try {
    ClosedLoop(model, short_run, {hover});
    ADD_FAILURE() << "a run shorter than a tick was accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("duration = 0.001 s is shorter than one control tick"), std::string::npos)
        << e.what();
  }
}

TEST_F(MissionTest, SteppingInChunksGivesTheSameLog) {
  Scenario sc = both_modes();
  sc.sim = SimulationConfig::realistic();
  sc.sim.seed = 5;
  auto stand = phase<Stand>([](Stand& s) { s.duration = 0.5; });
  auto takeoff = phase<Takeoff>([](Takeoff& t) { t.time = 1.0; });
  auto hover = phase<Hover>([](Hover& h) { h.duration = 0.5; });
  const Mission m{stand, takeoff, hover};
  const ClosedLoopLog whole = run_scenario(model, sc, m);
  for (int chunk : {1, 7, 100}) {
    ClosedLoop loop(model, sc, m);
    while (!loop.done()) loop.step(chunk);
    const ClosedLoopLog log = loop.log();
    ASSERT_EQ(log.rows(), whole.rows()) << chunk;
    EXPECT_EQ((log.base_position - whole.base_position).cwiseAbs().maxCoeff(), 0.0) << chunk;
    EXPECT_EQ((log.thrust - whole.thrust).cwiseAbs().maxCoeff(), 0.0) << chunk;
    EXPECT_EQ((log.q - whole.q).cwiseAbs().maxCoeff(), 0.0) << chunk;
  }
  // Phase boundaries: nominal times, rows that tile the log, the mode of each.
  ASSERT_EQ(whole.phases.size(), 3u);
  EXPECT_EQ(whole.phases[0].end_time, 0.5);
  EXPECT_EQ(whole.phases[1].start_time, 0.5);
  EXPECT_EQ(whole.phases[2].start_time, 1.5);
  EXPECT_EQ(whole.phases[0].end_row, whole.phases[1].start_row);
  EXPECT_EQ(whole.phases[2].end_row, whole.rows());
  EXPECT_FALSE(whole.phases[0].aerial);
  EXPECT_TRUE(whole.phases[1].aerial);
  EXPECT_EQ(whole.mode[whole.phases[1].start_row], 1);
  EXPECT_EQ(whole.mode[whole.phases[1].start_row - 1], 0);
  EXPECT_EQ(whole.phase[whole.rows() - 1], 2);
  // Reset repeats the run; another seed does not.
  ClosedLoop loop(model, sc, m);
  loop.run();
  loop.reset();
  loop.run();
  EXPECT_EQ((loop.log().base_position - whole.base_position).cwiseAbs().maxCoeff(), 0.0);
  loop.reset(6);
  loop.run();
  EXPECT_GT((loop.log().base_position - whole.base_position).cwiseAbs().maxCoeff(), 0.0);
}

// The run's limit ends the phase in progress: its record is closed at the limit, in its mode,
// like a phase that ended itself (before, it stayed "still running" with end_time -1).
TEST_F(MissionTest, TheRunsLimitClosesTheLastPhasesRecord) {
  Scenario sc = both_modes();
  sc.duration = 1.2;
  auto stand = phase<Stand>([](Stand& s) { s.duration = 0.5; });
  auto takeoff = phase<Takeoff>([](Takeoff& t) { t.time = 3.0; });
  const ClosedLoopLog log = run_scenario(model, sc, Mission{stand, takeoff});
  ASSERT_EQ(log.phases.size(), 2u);
  EXPECT_NEAR(log.phases[1].end_time, 1.2, 1e-9);
  EXPECT_EQ(log.phases[1].end_row, log.rows());
  EXPECT_TRUE(log.phases[1].aerial);
  // A loop stepped by hand and not at its limit keeps the record open.
  ClosedLoop loop(model, sc, Mission{stand, takeoff});
  loop.step(70);
  const ClosedLoopLog part = loop.log();
  EXPECT_EQ(part.phases.back().end_time, -1.0);
  EXPECT_EQ(part.phases.back().end_row, -1);
}

TEST_F(MissionTest, LandsFromAHoverOntoItsFeetAndStands) {
  // Start in the air in the extended pose: the landing first transforms to the standing pose.
  Scenario sc = both_modes();
  auto hover = phase<Hover>([](Hover& h) { h.duration = 0.5; });
  auto land = phase<Land>([](Land& l) { l.descent_speed = 0.3; });
  auto stand = phase<Stand>([](Stand& s) { s.duration = 1.0; });
  ClosedLoop loop(model, sc, {hover, land, stand});
  loop.run();
  const ClosedLoopLog log = loop.log();
  ASSERT_EQ(log.phases.size(), 3u);
  const PhaseRecord& landing = log.phases[1];
  double touchdown = -1.0;
  for (const auto& [name, value] : landing.events)
    if (name == "touchdown_time") touchdown = value;
  ASSERT_GT(touchdown, 0.0) << "no touchdown";
  EXPECT_FALSE(landing.aerial);
  const int n = log.rows();
  // On its feet: every foot loaded, torso at the standing height, level, not moving.
  EXPECT_GT(log.contact_normal.row(n - 1).minCoeff(), 10.0);
  EXPECT_EQ(log.mode[n - 1], 0);
  EXPECT_NEAR(log.base_position(n - 1, 2), log.base_target(n - 1, 2), 0.01);
  EXPECT_LT(log.base_rpy.row(n - 1).head<2>().cwiseAbs().maxCoeff() * 180.0 / M_PI, 1.0);
  EXPECT_LT(log.base_velocity.row(n - 1).norm(), 0.01);
  // Gently: the base came down slower than 0.3 m/s when the feet met the floor.
  const int row = landing.start_row + static_cast<int>(std::lround((touchdown - landing.start_time) / 0.01));
  EXPECT_LT(-log.base_velocity(row, 2), 0.3);
  EXPECT_LE(log.joint_torque.cwiseAbs().maxCoeff(), model.joint_max_torque().minCoeff() + 1e-9);
}

TEST_F(MissionTest, WalksAlongItsDirection) {
  Scenario sc = both_modes();
  sc.gait.load_transfer_time = 0.5;
  sc.gait.rolling_feet = true;
  auto walk = phase<Walk>([](Walk& w) {
    w.cycles = 1;
    w.direction = 0.5 * M_PI;  // along +y, the torso keeps facing +x
  });
  const ClosedLoopLog log = run_scenario(model, sc, {walk});
  const int n = log.rows();
  ASSERT_EQ(log.phases.size(), 1u);
  ASSERT_EQ(log.phases[0].events.size(), 1u);
  EXPECT_EQ(log.phases[0].events[0], std::make_pair(std::string("cycles"), 1.0));
  EXPECT_NEAR(log.base_position(n - 1, 1) - log.base_position(0, 1), 0.2, 0.02);
  EXPECT_NEAR(log.base_position(n - 1, 0) - log.base_position(0, 0), 0.0, 0.02);
  EXPECT_LT(std::abs(log.base_rpy(n - 1, 2)) * 180.0 / M_PI, 1.0);
  EXPECT_GT(log.base_position.col(2).minCoeff(), 0.3);
}

TEST_F(MissionTest, ExtendedMissionsGoOnAndTargetsChangeBetweenSteps) {
  Scenario sc;
  sc.allocation.w2 = 0.0;
  auto hover = phase<Hover>([](Hover& h) { h.duration = 1.0; });
  ClosedLoop loop(model, sc, {hover});
  loop.run();
  EXPECT_TRUE(loop.done());
  EXPECT_EQ(loop.ticks(), 100);
  // A new target between steps is held by the next Hover.
  CentroidalTarget target = loop.cog_target();
  target.p_WC.x() += 0.05;
  loop.extend({phase<Hover>([](Hover& h) { h.duration = 4.0; })});
  loop.set_cog_target(target);
  EXPECT_FALSE(loop.done());
  loop.run();
  const ClosedLoopLog log = loop.log();
  EXPECT_EQ(log.rows(), 500);
  EXPECT_NEAR(log.cog_position(499, 0), target.p_WC.x(), 0.01);
  ASSERT_EQ(log.phases.size(), 2u);
  EXPECT_EQ(log.phases[1].start_row, 100);
}

}  // namespace
}  // namespace spidar
