// Joint motion torque in the allocation: tau_q = eq 18 + tau_m stays inside its bounds,
// so the thrust of the moving leg takes what the servo may not carry.
#include <gtest/gtest.h>

#include "spidar/allocation/allocator.hpp"

namespace spidar {
namespace {

struct LiftedLeg : ::testing::Test {
  RobotModel model = RobotModel::from_urdf_file(std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf");
  RobotState s = model.neutral_state();
  ModelData data{model};
  AllocationConfig cfg;
  void SetUp() override {
    s.q = standing_joint_angles(model, -0.28, 1.5);
    s.q[1] = -0.45;  // leg 1's inner pitch lifted
    update(model, s, data);
    cfg.max_joint_torque = 1.5;
    cfg.refinement_tolerance = 1e-9;
  }
};

TEST_F(LiftedLeg, MotionTorqueIsPartOfEq18AndBounded) {
  Allocator alloc(model, cfg);
  alloc.set_terrestrial({false, true, true, true});
  const Vector6d w = gravity_compensation_wrench(model, data);
  const AllocationResult still = alloc.allocate(s, data, w);
  ASSERT_EQ(still.status, AllocationStatus::Optimal);
  const double hip_still = still.joint_torque[1];
  ASSERT_GT(std::abs(hip_still), 1.5 - 1e-4);  // the lifted hip is at its bound already

  // Accelerating the lifted leg upwards (q_1_pitch more negative) at 1 rad/s^2.
  Eigen::VectorXd qdd = Eigen::VectorXd::Zero(model.num_joints());
  qdd[1] = -1.0;
  Eigen::MatrixXd M;
  joint_inertia_matrix(model, data, M);
  const Eigen::VectorXd tau_m = M * qdd;
  ASSERT_GT(tau_m.norm(), 0.1);
  alloc.set_joint_motion_torque(tau_m);
  const AllocationResult& moving = alloc.allocate(s, data, w);
  ASSERT_EQ(moving.status, AllocationStatus::Optimal);
  EXPECT_LE(moving.joint_torque.cwiseAbs().maxCoeff(), 1.5 + 1e-6);
  EXPECT_LT(moving.residual.norm(), 1e-6);

  // The reported tau_q is eq 18 at the returned forces and commanded angles plus tau_m.
  RobotState commanded = s;
  commanded.phi = moving.phi;
  commanded.theta = moving.theta;
  ModelData at(model);
  update(model, commanded, at);
  const Eigen::Matrix3d R_CW = at.R_WB.transpose();
  Eigen::Matrix3Xd f_rotor(3, model.num_rotors()), f_contact(3, model.num_feet());
  for (int i = 0; i < model.num_rotors(); ++i) f_rotor.col(i) = at.R_CL[i] * moving.rotor_force.col(i);
  for (int c = 0; c < model.num_feet(); ++c) f_contact.col(c) = R_CW * moving.contact_force.col(c);
  EXPECT_LT((moving.joint_torque - static_joint_torques(at, f_rotor, f_contact) - tau_m).norm(), 1e-6);

  // The lifted leg's rotors changed to supply the acceleration torque; with tau_m = 0 again
  // the allocation returns to the still solution.
  EXPECT_GT((moving.rotor_force.leftCols(2) - still.rotor_force.leftCols(2)).norm(), 0.1);
  alloc.set_joint_motion_torque(Eigen::VectorXd::Zero(model.num_joints()));
  EXPECT_LT((alloc.allocate(s, data, w).lambda - still.lambda).norm(), 1e-6);

  EXPECT_THROW(alloc.set_joint_motion_torque(Eigen::VectorXd::Zero(3)), ModelError);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(model.num_joints());
  bad[2] = std::nan("");
  EXPECT_THROW(alloc.set_joint_motion_torque(bad), ModelError);
}

}  // namespace
}  // namespace spidar
