// Load transfer: an upper bound on a stance foot's normal force moves its load to the
// other feet and the rotors, so a foot can be unloaded before it lifts.
#include <gtest/gtest.h>

#include "spidar/allocation/allocator.hpp"

namespace spidar {
namespace {

void unload_first_foot(bool friction_cone) {
  SCOPED_TRACE(friction_cone ? "friction pyramid" : "no friction bound");
  const RobotModel model = RobotModel::from_urdf_file(std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf");
  RobotState s = model.neutral_state();
  s.q = standing_joint_angles(model, -0.28, 1.5);
  ModelData data(model);
  update(model, s, data);
  AllocationConfig cfg;
  cfg.max_joint_torque = 1.5;
  cfg.friction_cone = friction_cone;
  cfg.refinement_tolerance = 1e-8;  // converge the offset refinement fully (default 1e-4 m)
  Allocator alloc(model, cfg);
  alloc.set_terrestrial({true, true, true, true});
  const Vector6d w = gravity_compensation_wrench(model, data);

  const double free = alloc.allocate(s, data, w).contact_force(2, 0);
  ASSERT_GT(free, 10.0);
  for (double limit : {0.5 * free, 0.0}) {
    Eigen::VectorXd max_normal = Eigen::VectorXd::Constant(4, kInfinity);
    max_normal[0] = limit;
    alloc.set_contact_normal_limit(max_normal);
    const AllocationResult& r = alloc.allocate(s, data, w);
    EXPECT_EQ(r.status, AllocationStatus::Optimal);
    EXPECT_LE(r.contact_force(2, 0), limit + 1e-6);
    EXPECT_GE(r.contact_force(2, 0), -1e-9);
    EXPECT_LT(r.residual.norm(), 1e-5);
    EXPECT_LE(r.joint_torque.cwiseAbs().maxCoeff(), 1.5 + 1e-4);
    EXPECT_LE(r.contact_force.col(0).head<2>().cwiseAbs().maxCoeff(), limit + 1e-6);
  }
  // Fully unloaded, the foot carries nothing: the allocation equals the one without it, so
  // dropping it from the contact set does not jump the thrusts.
  const AllocationResult unloaded = alloc.allocate(s, data, w);
  EXPECT_LT(unloaded.contact_force.col(0).norm(), 1e-6);
  alloc.set_terrestrial({false, true, true, true});
  const AllocationResult& lifted = alloc.allocate(s, data, w);
  EXPECT_LT((lifted.lambda - unloaded.lambda).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((lifted.joint_torque - unloaded.joint_torque).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_THROW(alloc.set_contact_normal_limit(Eigen::VectorXd::Zero(3)), ModelError);
  EXPECT_THROW(alloc.set_contact_normal_limit(Eigen::VectorXd::Constant(4, -1.0)), ModelError);
}

TEST(LoadTransfer, NormalLimitBoundsTheFootsForce) { unload_first_foot(false); }
TEST(LoadTransfer, NormalLimitBoundsTheFootsForceWithTheFrictionPyramid) { unload_first_foot(true); }

}  // namespace
}  // namespace spidar
