// The Yaw phase: the heading turns by its angle while the position holds; its fields are checked.
#include <gtest/gtest.h>

#include "paper_missions.hpp"
#include "spidar/mission/yaw.hpp"

namespace spidar {
namespace {

TEST(YawPhase, TurnsTheHeadingAndHoldsThePosition) {
  const RobotModel model = RobotModel::from_urdf_file(std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf");
  Scenario sc;
  sc.duration = 0.0;
  sc.allocation.w2 = 0.0;
  auto yaw = std::make_shared<Yaw>();
  yaw->angle = 0.6;
  yaw->time = 4.0;
  const ClosedLoopLog log = run_scenario(model, sc, {test::hover(1.0), yaw, test::hover(3.0)});
  const int n = log.rows(), end_of_turn = static_cast<int>(5.0 * sc.control_rate);
  ASSERT_EQ(n, 800);
  EXPECT_EQ(log.phases[1].type, "Yaw");
  EXPECT_NEAR(log.phases[1].end_time, 5.0, 1e-9);
  // The base turned (its yaw is the CoG frame's), the rotation error stayed small on the way.
  EXPECT_NEAR(log.base_rpy(n - 1, 2), 0.6, 0.01);
  EXPECT_NEAR(log.base_rpy(50, 2), 0.0, 1e-3);
  EXPECT_LT(log.rotation_error.cwiseAbs().maxCoeff(), 0.02);
  EXPECT_LT(log.position_error.topRows(end_of_turn).rowwise().norm().maxCoeff(), 0.01);
}

TEST(YawPhase, FieldsAreCheckedByName) {
  const RobotModel model = RobotModel::from_urdf_file(std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf");
  auto yaw = std::make_shared<Yaw>();
  yaw->time = 0.0;
  MissionSettings settings;
  settings.run_has_limit = true;
  try {
    validate_mission(model, settings, {yaw});
    FAIL() << "time = 0 accepted";
  } catch (const ModelError& e) {
    EXPECT_STREQ(e.what(), "mission[0] Yaw: time = 0 s must be > 0 and finite");
  }
  auto walk = std::make_shared<Walk>();
  try {  // a Yaw needs the air
    validate_mission(model, settings, {walk, std::make_shared<Yaw>()});
    FAIL() << "a Yaw on the ground accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("mission[1] Yaw: needs the robot in the air"), std::string::npos);
  }
}

}  // namespace
}  // namespace spidar
