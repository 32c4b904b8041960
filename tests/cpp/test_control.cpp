// Centroidal control (eqs 11-15): signs, gravity compensation, the SO(3) error.
#include <gtest/gtest.h>

#include "spidar/control/centroidal_control.hpp"
#include "spidar/control/ground_control.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;

TEST(TorsoAltitude, Eq26IsClampedAndNeverDownward) {
  EXPECT_EQ(torso_altitude_force(200.0, 0.40, 0.30), 20.0);   // clamped at 20 N
  EXPECT_EQ(torso_altitude_force(200.0, 0.30, 0.40), 0.0);    // never downward
  EXPECT_NEAR(torso_altitude_force(25.0, 0.40, 0.36), 1.0, 1e-12);
}

TEST(RotationError, ZeroAtTargetAndSmallAngleAxis) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_LT(rotation_error(R, R).norm(), 1e-15);
  // A small rotation delta about the body axis a: R_d = R exp(delta a) -> e_R ~ delta a.
  const Eigen::Vector3d a = Eigen::Vector3d(0.2, -0.5, 1.0).normalized();
  const Eigen::Matrix3d R_d = R * Eigen::AngleAxisd(1e-4, a).toRotationMatrix();
  EXPECT_LT((rotation_error(R, R_d) - 1e-4 * a).norm(), 1e-11);
  // Exactly sin(angle) for a finite rotation about one axis.
  const Eigen::Matrix3d R_far = R * Eigen::AngleAxisd(1.0, a).toRotationMatrix();
  EXPECT_LT((rotation_error(R, R_far) - std::sin(1.0) * a).norm(), 1e-12);
}

class ControllerTest : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(kUrdf);
  ModelData data{model};
  void SetUp() override { update(model, model.neutral_state(), data); }
};

TEST_F(ControllerTest, AtTargetTheWrenchHoldsGravityExactly) {
  CentroidalController c(model.total_mass());
  CentroidalFeedback fb;
  fb.p_WC = data.p_WC;
  CentroidalTarget t;
  t.p_WC = data.p_WC;
  const Vector6d w = c.update(data, fb, t, 0.01);
  EXPECT_NEAR(w[2], model.total_mass() * kGravity, 1e-12);
  EXPECT_LT(w.head<2>().norm() + w.tail<3>().norm(), 1e-12);
}

TEST_F(ControllerTest, PositionAndAttitudeErrorsPushBack) {
  CentroidalController c(model.total_mass());
  CentroidalFeedback fb;
  fb.p_WC = data.p_WC - Eigen::Vector3d(0.1, 0.0, 0.0);  // behind the target in x
  fb.R_WC = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // yawed left
  CentroidalTarget t;
  t.p_WC = data.p_WC;
  const Vector6d w = c.update(data, fb, t, 0.01);
  const Eigen::Vector3d f_W = fb.R_WC * w.head<3>();
  EXPECT_GT(f_W.x(), 0.0);   // pushes forward
  EXPECT_LT(w[5], 0.0);      // yaws right
  EXPECT_NEAR(f_W.x(), model.total_mass() * (3.6 * 0.1 + 0.03 * 0.1 * 0.01), 1e-9);
}

TEST(CogVelocity, MatchesFiniteDifferenceOfTheModel) {
  RobotModel model = RobotModel::from_urdf_file(kUrdf);
  ModelData a(model), b(model);
  RobotState s = model.neutral_state();
  s.q.setConstant(0.2);
  s.R_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()));
  const Eigen::Vector3d v(0.3, -0.2, 0.1), w_B(0.2, 0.5, -0.3);
  const Eigen::VectorXd qdot = Eigen::VectorXd::LinSpaced(model.num_joints(), -0.3, 0.3);
  update(model, s, a);
  const double h = 1e-6;
  RobotState s2 = s;
  s2.p_WB += v * h;
  s2.R_WB = Eigen::Quaterniond(s.R_WB.toRotationMatrix() * Eigen::AngleAxisd(h * w_B.norm(), w_B.normalized()));
  s2.q += qdot * h;
  update(model, s2, b);
  EXPECT_LT((cog_velocity(a, s.p_WB, v, w_B, qdot) - (b.p_WC - a.p_WC) / h).norm(), 1e-5);
}

}  // namespace
}  // namespace spidar
