// The closed loop in the air: hover holds the target, the aerial transformation stays
// within bounds, and the loop is reproducible. Short runs; the full-length numbers come
// from `spidar run aerial_transformation`.
#include <gtest/gtest.h>

#include "spidar/sim/closed_loop.hpp"

namespace spidar {
namespace {

const std::string kUrdf = std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf";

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
  const ClosedLoopLog log = run_scenario(model, sc);
  ASSERT_EQ(log.time.size(), 300);
  EXPECT_LT(rms(log.position_error).maxCoeff(), 0.01);
  EXPECT_LT(rms(log.rotation_error).maxCoeff() * 180.0 / M_PI, 0.5);
  EXPECT_LE(log.thrust.maxCoeff(), model.max_thrust().minCoeff() + 1e-9);
  EXPECT_GE(log.thrust.minCoeff(), 0.0);
}

TEST_F(ClosedLoopTest, TransformationStartStaysWithinBounds) {
  Scenario sc;
  sc.kind = ScenarioKind::AerialTransformation;
  sc.duration = 6.0;  // hover 2 s, then half of the first motion
  sc.allocation.w2 = 0.0;
  const ClosedLoopLog log = run_scenario(model, sc);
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
  const ClosedLoopLog a = run_scenario(model, sc), b = run_scenario(model, sc);
  EXPECT_EQ((a.base_position - b.base_position).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.thrust - b.thrust).cwiseAbs().maxCoeff(), 0.0);
}

TEST_F(ClosedLoopTest, BadScenarioIsRefused) {
  Scenario sc;
  sc.control_rate = 5000.0;  // faster than the 1 kHz physics
  EXPECT_THROW(run_scenario(model, sc), ModelError);
  sc = Scenario();
  sc.kind = ScenarioKind::AerialTransformation;
  sc.transform_time = 1.0;  // would need 2.4 rad/s from 0.34 rad/s servos
  EXPECT_THROW(run_scenario(model, sc), ModelError);
}

}  // namespace
}  // namespace spidar
