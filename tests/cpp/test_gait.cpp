// Gait layer: the analytic leg IK against the model's forward kinematics.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "spidar/gait/creeping_gait.hpp"
#include "spidar/gait/leg_kinematics.hpp"

namespace spidar {
namespace {

const std::string kSource = std::string(SPIDAR_SOURCE_DIR);

TEST(LegKinematics, RoundTripsThroughForwardKinematics) {
  const RobotModel model = RobotModel::from_urdf_file(kSource + "/urdf/spidar.urdf");
  const LegKinematics ik(model);
  ASSERT_EQ(ik.num_legs(), 4);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> yaw(-0.6, 0.6), hip(-0.6, 0.2), knee(0.6, 1.5);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_joints());
    for (int leg = 0; leg < 4; ++leg) {
      const LegJoints& j = ik.joints(leg);
      q[j.hip_yaw] = yaw(rng);
      q[j.hip_pitch] = hip(rng);
      q[j.knee_pitch] = knee(rng);
    }
    for (int leg = 0; leg < 4; ++leg) {
      const Eigen::Vector3d p = ik.contact_point(leg, q);
      Eigen::VectorXd solved = Eigen::VectorXd::Zero(model.num_joints());
      ik.solve(leg, p, solved);
      const LegJoints& j = ik.joints(leg);
      EXPECT_NEAR(solved[j.hip_yaw], q[j.hip_yaw], 1e-9);
      EXPECT_NEAR(solved[j.hip_pitch], q[j.hip_pitch], 1e-9);
      EXPECT_NEAR(solved[j.knee_pitch], q[j.knee_pitch], 1e-9);
    }
  }
}

TEST(LegKinematics, OutOfReachAndWrongLegsAreRefused) {
  const RobotModel model = RobotModel::from_urdf_file(kSource + "/urdf/spidar.urdf");
  const LegKinematics ik(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_joints());
  EXPECT_THROW(ik.solve(0, Eigen::Vector3d(3.0, 3.0, -0.3), q), ModelError);
  const RobotModel three_links = RobotModel::from_urdf_file(kSource + "/urdf/variants/spidar_3links.urdf");
  EXPECT_THROW(LegKinematics{three_links}, ModelError);
  const RobotModel six_legs = RobotModel::from_urdf_file(kSource + "/urdf/variants/spidar_6legs.urdf");
  EXPECT_EQ(LegKinematics(six_legs).num_legs(), 6);
}

// With load transfer, each leg step is Unload (the foot in the contact set, its load
// fraction ramping 1 -> 0), Lift/Swing/Lower without it, then Load (0 -> 1) after touchdown.
// The joints are taken to follow their targets exactly.
TEST(CreepingGait, LoadTransferWrapsEachLegStep) {
  const RobotModel model = RobotModel::from_urdf_file(kSource + "/urdf/spidar.urdf");
  GaitConfig cfg;
  cfg.load_transfer_time = 1.0;
  cfg.cycles = 1;
  const Eigen::VectorXd q_stand = standing_joint_angles(model, -0.28, 1.5);
  CreepingGait gait(model, cfg, q_stand, 0.36);
  const int first = gait.sequence()[0];
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_joints());
  std::vector<GaitPhase> phases;
  double last_load = 1.0, unload_start = -1.0, lift_start = -1.0;
  bool monotone_down = true, monotone_up = true;
  double lowest = 1.0;  // the first leg's load fraction while it unloads
  Eigen::VectorXd q = q_stand;
  for (int k = 0; k < 6000 && !gait.done(); ++k) {
    const double t = 0.01 * k;
    const GaitCommand& g = gait.update(t, q, zero);
    const bool new_phase = phases.empty() || phases.back() != g.phase;
    if (new_phase) {
      if (g.phase == GaitPhase::Unload && unload_start < 0.0) unload_start = t;
      if (g.phase == GaitPhase::Lift && lift_start < 0.0) lift_start = t;
    }
    const bool same_phase = !phases.empty() && phases.back() == g.phase;
    if (g.leg == first && g.phase == GaitPhase::Unload) {
      EXPECT_TRUE(g.stance[first]);
      if (same_phase) monotone_down &= g.load[first] <= last_load + 1e-12;
      lowest = std::min(lowest, g.load[first]);
    }
    if (g.leg == first && g.phase == GaitPhase::Load) {
      EXPECT_TRUE(g.stance[first]);
      if (same_phase) monotone_up &= g.load[first] >= last_load - 1e-12;
    }
    if (g.phase == GaitPhase::Lift || g.phase == GaitPhase::Swing) EXPECT_FALSE(g.stance[g.leg]);
    if (g.leg >= 0) last_load = g.load[g.leg];
    if (new_phase) phases.push_back(g.phase);
    q = g.q_target;
  }
  ASSERT_TRUE(gait.done());
  EXPECT_TRUE(monotone_down);
  EXPECT_TRUE(monotone_up);
  EXPECT_LT(lowest, 0.01);
  EXPECT_NEAR(lift_start - unload_start, 1.0, 0.011);
  ASSERT_GE(phases.size(), 5u);  // the joints start at their targets: no Stand tick
  const std::vector<GaitPhase> expected = {GaitPhase::Unload, GaitPhase::Lift, GaitPhase::Swing,
                                           GaitPhase::Lower, GaitPhase::Load};
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), phases.begin()));
  // Four legs, each wrapped, and one torso shift.
  EXPECT_EQ(std::count(phases.begin(), phases.end(), GaitPhase::Unload), 4);
  EXPECT_EQ(std::count(phases.begin(), phases.end(), GaitPhase::Load), 4);
  EXPECT_EQ(gait.command().load.minCoeff(), 1.0);

  GaitConfig instant = cfg;
  instant.load_transfer_time = 0.0;
  CreepingGait paper(model, instant, q_stand, 0.36);
  paper.update(0.0, q_stand, zero);
  EXPECT_EQ(paper.command().phase, GaitPhase::Lift);
}

// Rolling feet: in the torso shift the stance targets put each contact point where its
// sphere has rolled to, r (dphi x z) from where it was at the shift's start for a foot-link
// rotation dphi; without rolling the contact points stay put.
TEST(CreepingGait, RollingFeetMoveTheStanceContactsByTheRoll) {
  const RobotModel model = RobotModel::from_urdf_file(kSource + "/urdf/spidar.urdf");
  const Eigen::VectorXd q_stand = standing_joint_angles(model, -0.28, 1.5);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_joints());
  const auto& feet = model.description().feet;
  for (bool rolling : {false, true}) {
    GaitConfig cfg;
    cfg.rolling_feet = rolling;
    cfg.cycles = 1;
    CreepingGait gait(model, cfg, q_stand, 0.36);
    ModelData d(model);
    RobotState s = model.neutral_state();
    std::vector<Eigen::Vector3d> start_contact;
    std::vector<Eigen::Matrix3d> start_rotation;
    double worst = 0.0, largest_roll = 0.0;
    Eigen::VectorXd q = q_stand;
    for (int k = 0; k < 20000 && !gait.done(); ++k) {
      const GaitCommand& g = gait.update(0.01 * k, q, zero);
      q = g.q_target;
      if (g.phase != GaitPhase::TorsoShift) {
        if (!start_contact.empty()) break;  // the shift is over
        continue;
      }
      s.q = g.q_target;
      update(model, s, d);
      for (int c = 0; c < 4; ++c) {
        const Eigen::Vector3d contact = d.contact_position.col(c) + d.p_BC + g.torso_target_W;
        const Eigen::Matrix3d R = d.X_BL[feet[c].link].linear();
        if (start_contact.size() < 4) {
          start_contact.push_back(contact);
          start_rotation.push_back(R);
          continue;
        }
        const Eigen::AngleAxisd turn(R * start_rotation[c].transpose());
        const Eigen::Vector3d roll = feet[c].radius * (turn.angle() * turn.axis()).cross(Eigen::Vector3d::UnitZ());
        const Eigen::Vector3d expected = start_contact[c] + (rolling ? roll : Eigen::Vector3d::Zero());
        worst = std::max(worst, (contact - expected).head<2>().norm());
        largest_roll = std::max(largest_roll, roll.norm());
      }
    }
    ASSERT_EQ(start_contact.size(), 4u) << "no torso shift";
    EXPECT_GT(largest_roll, 0.005);  // the feet roll by millimetres in a 0.2 m shift
    EXPECT_LT(worst, rolling ? 2e-5 : 1e-9) << (rolling ? "rolling" : "fixed contacts");
  }
}

TEST(CreepingGait, NeedsFourLegs) {
  const RobotModel three = RobotModel::from_urdf_file(kSource + "/urdf/variants/spidar_3legs.urdf");
  try {
    CreepingGait gait(three, GaitConfig{}, standing_joint_angles(three, -0.28, 1.5), 0.36);
    FAIL() << "a 3-leg robot was accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 4 legs"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("spidar_3legs.urdf"), std::string::npos) << e.what();
  }
}

// Feedback footholds: the measured contact points become the stance legs' footholds, so
// their joint targets put the feet where they really stand (for the planned torso).
TEST(CreepingGait, FeedbackFootholdsFollowTheMeasuredContacts) {
  const RobotModel model = RobotModel::from_urdf_file(kSource + "/urdf/spidar.urdf");
  const LegKinematics ik(model);
  const Eigen::VectorXd q_stand = standing_joint_angles(model, -0.28, 1.5);
  const double height = 0.36;
  Eigen::Matrix3Xd measured(3, 4);
  for (int c = 0; c < 4; ++c) {
    measured.col(c) = ik.contact_point(c, q_stand) + Eigen::Vector3d(0.0, 0.0, height);
    measured.col(c) += Eigen::Vector3d(0.01 * (c + 1), -0.004 * c, 0.0);  // feet off the plan
  }
  measured.row(2).setZero();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_joints());
  for (bool feedback : {false, true}) {
    GaitConfig cfg;
    cfg.feedback_footholds = feedback;
    CreepingGait gait(model, cfg, q_stand, height);
    const GaitCommand& g = gait.update(0.0, q_stand, zero, &measured);
    for (int c = 0; c < 4; ++c) {
      if (!g.stance[c]) continue;  // the first leg may already be lifting
      const Eigen::Vector3d foot = ik.contact_point(c, g.q_target) + Eigen::Vector3d(0.0, 0.0, height);
      const double off = (foot - measured.col(c)).head<2>().norm();
      if (feedback)
        EXPECT_LT(off, 1e-9) << "foot " << c;
      else
        EXPECT_GT(off, 0.005) << "foot " << c;  // the open-loop plan ignores the measurement
    }
  }
}

}  // namespace
}  // namespace spidar
