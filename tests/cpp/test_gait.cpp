// Gait layer: the analytic leg IK against the model's forward kinematics.
#include <gtest/gtest.h>

#include <random>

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

}  // namespace
}  // namespace spidar
