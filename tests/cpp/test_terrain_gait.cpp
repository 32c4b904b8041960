// The creeping gait's footholds on terrain: edges and gaps kept at a margin, and the refusals
// (no safe foothold, one out of the leg's reach) naming the cycle, the foot and the reach.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fake_view.hpp"
#include "spidar/gait/creeping_gait.hpp"
#include "spidar/loop/scenario.hpp"
#include "spidar/sim/simulation.hpp"

using namespace spidar;
using spidar::testing::spidar_model;

namespace {

struct Standing {
  Eigen::VectorXd q;
  double height = 0.0;
  double front_x = 0.0;  // the front feet's contact points, walking frame
};

Standing standing() {
  const RobotModel& model = spidar_model();
  Standing s;
  s.q = standing_pose(model, Scenario());
  RobotState state = model.neutral_state();
  state.q = s.q;
  s.height = base_height_on_ground(model, state);
  const LegKinematics ik(model);
  s.front_x = -1e9;
  for (int c = 0; c < ik.num_legs(); ++c) s.front_x = std::max(s.front_x, ik.contact_point(c, s.q).x());
  return s;
}

// A box across the walk whose near edge is at x = edge, `height` tall, 1 m deep.
Terrain step_at(double edge, double height) {
  Terrain t;
  t.boxes.emplace_back();
  t.boxes[0].position = {edge + 0.5, 0.0, 0.0};
  t.boxes[0].size = {1.0, 3.0, height};
  return t;
}

GaitConfig one_cycle(double margin) {
  GaitConfig cfg;
  cfg.cycles = 1;
  cfg.edge_margin = margin;
  return cfg;
}

std::string refusal(const CreepingGait& proto, const TerrainMap& map) {
  CreepingGait gait = proto;
  try {
    gait.set_terrain(&map, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A step's edge 1 cm beyond where the front feet would step: with a 3 cm margin they step
// short of it by at least the margin (the nearest safe point, on the floor); without a margin
// the plan is the nominal one; feet far from the edge keep theirs.
TEST(TerrainGait, FootholdsKeepTheMarginFromAnEdge) {
  const RobotModel& model = spidar_model();
  const Standing s = standing();
  const double stride = GaitConfig().stride, edge = s.front_x + stride + 0.01;
  const TerrainMap map(step_at(edge, 0.03));
  const LegKinematics ik(model);
  for (double margin : {0.0, 0.03}) {
    CreepingGait gait(model, one_cycle(margin), s.q, s.height);
    gait.set_terrain(&map, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
    const auto& plan = gait.terrain_plan();
    ASSERT_EQ(plan.size(), static_cast<size_t>(model.num_feet()));
    for (int c = 0; c < model.num_feet(); ++c) {
      const Eigen::Vector3d nominal = ik.contact_point(c, s.q) + Eigen::Vector3d(stride, 0.0, 0.0);
      const bool front = nominal.x() > stride;  // the front feet would step to within the margin
      if (margin == 0.0 || !front) {
        EXPECT_NEAR(plan[c].x(), nominal.x(), 1e-12) << margin << " foot " << c;
        EXPECT_NEAR(plan[c].y(), nominal.y(), 1e-12) << margin << " foot " << c;
        continue;
      }
      EXPECT_LE(plan[c].x(), edge - margin) << "foot " << c;
      EXPECT_GT(plan[c].x(), edge - margin - 0.02) << "foot " << c;  // the nearest: moved by little
      EXPECT_NEAR(plan[c].y(), nominal.y(), 1e-12) << "foot " << c;
      EXPECT_EQ(plan[c].z(), 0.0) << "foot " << c;
      EXPECT_TRUE(gait.safe_foothold(plan[c].x(), plan[c].y()));
      EXPECT_FALSE(gait.safe_foothold(nominal.x(), nominal.y()));
    }
  }
}

// No plane: a foothold over a gap moves back onto the slab the feet stand on, at the margin
// from its edge, at its height.
TEST(TerrainGait, FootholdsAvoidGaps) {
  const RobotModel& model = spidar_model();
  const Standing s = standing();
  const LegKinematics ik(model);
  Terrain t;
  t.plane = false;
  // Under the start a slab ending 2 cm short of the front feet's nominal footholds, then a
  // gap of 0.1 m, then stones 0.2 m with 0.1 m gaps.
  const double stride = GaitConfig().stride, gap_x = s.front_x + stride;
  t.boxes.emplace_back();
  t.boxes[0].size = {2.0 * (gap_x - 0.02), 3.0, 0.02};
  t.stepping_stones.emplace_back();
  t.stepping_stones[0].position = {gap_x + 0.08 + 0.4, 0.0, 0.0};  // stones from gap_x + 0.08 on
  t.stepping_stones[0].length = 0.8;
  t.stepping_stones[0].width = 2.9;
  t.stepping_stones[0].height = 0.02;
  const TerrainMap map(t);
  ASSERT_FALSE(map.sample(gap_x + 0.01, 0.0).found);  // the nominal lies off the slab or in a gap
  CreepingGait gait(model, one_cycle(0.03), s.q, s.height);
  gait.set_terrain(&map, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  for (int c = 0; c < model.num_feet(); ++c) {
    const Eigen::Vector3d p = gait.terrain_plan()[c];
    EXPECT_TRUE(gait.safe_foothold(p.x(), p.y())) << c;
    for (double dx : {-0.03, 0.03})
      for (double dy : {-0.03, 0.03}) EXPECT_TRUE(map.sample(p.x() + dx, p.y() + dy).found) << c;
    EXPECT_NEAR(p.z(), 0.02, 1e-12) << c;
    EXPECT_LE((p - ik.contact_point(c, s.q)).head<2>().norm(), stride + GaitConfig().foothold_search + 1e-9);
  }
}

// Refused before anything moves: a ledge too far down for any foothold within the search (no
// safe point), and a wall too high for the legs (out of reach, with the distance and reach).
TEST(TerrainGait, RefusesFootholdsItCannotStep) {
  const RobotModel& model = spidar_model();
  const Standing s = standing();
  const CreepingGait proto(model, one_cycle(0.03), s.q, s.height);
  Terrain ledge;
  ledge.plane = false;
  ledge.boxes.emplace_back();
  ledge.boxes[0].size = {2.0 * s.front_x + 0.02, 3.0, 0.02};  // the feet stand on its edge
  std::string why = refusal(proto, TerrainMap(ledge));
  EXPECT_NE(why.find("creeping gait, cycle 1: foot "), std::string::npos) << why;
  EXPECT_NE(why.find("has no safe foothold within foothold_search = 0.1 m"), std::string::npos) << why;
  EXPECT_NE(why.find("edge_margin = 0.03 m"), std::string::npos) << why;

  const double high = 0.5;
  why = refusal(proto, TerrainMap(step_at(s.front_x + 0.05, high)));
  EXPECT_NE(why.find("creeping gait, cycle 1: foot "), std::string::npos) << why;
  EXPECT_NE(why.find("out of reach"), std::string::npos) << why;
  const bool names_reach =
      why.find("the leg reaches") != std::string::npos || why.find("outside its range") != std::string::npos;
  EXPECT_TRUE(names_reach) << why;
  // A 3 cm step the same distance ahead is stepped.
  EXPECT_EQ(refusal(proto, TerrainMap(step_at(s.front_x + 0.05, 0.03))), "");
}
