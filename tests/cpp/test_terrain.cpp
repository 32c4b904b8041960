// Terrain: the description's validation, the map's height and normal on every kind of element
// against Bullet's ray test in the simulated world, and the robot standing on terrain.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "spidar/gait/creeping_gait.hpp"
#include "spidar/loop/scenario.hpp"
#include "spidar/model/robot_model.hpp"
#include "spidar/sim/simulation.hpp"
#include "spidar/terrain/terrain_map.hpp"
#include "spidar_robot.hpp"

using namespace spidar;

namespace {

using spidar::testing::kUrdf;
using spidar::testing::spidar_model;

// The standing pose of the default Scenario, its feet on the terrain of `sim` under base (x, y).
RobotState standing_on(const Simulation& sim, double x = 0.0, double y = 0.0, double pitch = 0.0) {
  RobotState s = sim.model().neutral_state();
  s.R_WB = Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));
  s.q = standing_pose(sim.model(), Scenario());
  s.p_WB.x() = x;
  s.p_WB.y() = y;
  s.p_WB.z() = base_height_on_terrain(sim.model(), s, sim.terrain());
  return s;
}

// Map against ray: heights agree to this (Bullet's ray test on triangles and boxes is exact up
// to rounding; the heightfield's is a DDA over the same triangles).
constexpr double kHeightTol = 1e-6;  // m
constexpr double kNormalTol = 1e-6;

Terrain one_of_each() {
  Terrain t;
  TerrainBox box;
  box.position = {1.5, 0.0, 0.0};
  box.size = {0.6, 0.8, 0.05};
  box.yaw = 0.3;
  box.friction = 0.7;
  t.boxes.push_back(box);
  TerrainBox platform;
  platform.position = {-2.0, 1.5, 0.0};
  platform.size = {1.0, 1.0, 0.3};
  t.boxes.push_back(platform);
  TerrainSlope slope;
  slope.start = {0.0, 2.0, 0.0};
  slope.angle = 10.0 * M_PI / 180.0;
  slope.yaw = 0.5 * M_PI;
  slope.length = 1.5;
  slope.width = 1.0;
  t.slopes.push_back(slope);
  TerrainStairs stairs;
  stairs.start = {0.0, -2.0, 0.0};
  stairs.yaw = -0.5 * M_PI;
  stairs.steps = 4;
  t.stairs.push_back(stairs);
  TerrainSteppingStones stones;
  stones.position = {3.5, 0.0, 0.0};
  stones.length = 1.0;
  stones.width = 1.0;
  stones.yaw = 0.2;
  t.stepping_stones.push_back(stones);
  TerrainRough rough;
  rough.position = {-2.0, -2.0, 0.0};
  rough.length = 1.5;
  rough.width = 1.2;
  rough.yaw = 0.4;
  rough.seed = 7;
  rough.border = 0.2;
  t.rough.push_back(rough);
  TerrainHeightfield hf;
  hf.position = {-4.0, 0.0, 0.1};
  hf.rows = 5;
  hf.cols = 7;
  hf.spacing = 0.2;
  hf.scale = 0.05;
  hf.heights.resize(35);
  for (int k = 0; k < 35; ++k) hf.heights[k] = std::sin(1.7 * k) + 0.3 * (k % 4);
  hf.yaw = -0.6;
  t.heightfields.push_back(hf);
  return t;
}

}  // namespace

TEST(Terrain, DefaultIsThePlaneAlone) {
  const TerrainMap map;
  EXPECT_TRUE(map.flat());
  const TerrainSample s = map.sample(3.0, -7.0);
  EXPECT_TRUE(s.found);
  EXPECT_EQ(s.height, 0.0);
  EXPECT_EQ(s.normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(map.element_at(0.0, 0.0), "plane");
}

TEST(Terrain, RefusesBadElementsNamingTheKey) {
  Terrain t;
  t.boxes.emplace_back();
  t.boxes[0].size = {0.5, -0.1, 0.1};
  try {
    t.validate();
    FAIL() << "a negative size was accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("terrain.boxes[0].size"), std::string::npos) << e.what();
  }
  Terrain h;
  h.heightfields.emplace_back();
  h.heightfields[0].rows = 3;  // heights still has 4 values
  EXPECT_THROW(h.validate(), ModelError);
  try {
    TerrainMap map(h);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("terrain.heightfields[0].heights has 4 values"), std::string::npos) << e.what();
  }
  Terrain s;
  s.slopes.emplace_back();
  s.slopes[0].angle = 2.0;
  EXPECT_THROW(Simulation(spidar_model(), SimulationConfig(), s), ModelError);
}

TEST(Terrain, ElementsWhereTheyAreDescribed) {
  const TerrainMap map(one_of_each());
  // The box's top at its centre, the slope's rise along +y, the fourth stair's tread.
  EXPECT_DOUBLE_EQ(map.height(1.5, 0.0), 0.05);
  EXPECT_EQ(map.element_at(1.5, 0.0), "boxes[0]");
  EXPECT_NEAR(map.height(0.0, 2.75), 0.75 * std::tan(10.0 * M_PI / 180.0), 1e-12);
  EXPECT_NEAR(map.normal(0.0, 2.75).dot(Eigen::Vector3d::UnitZ()), std::cos(10.0 * M_PI / 180.0), 1e-12);
  EXPECT_NEAR(map.height(0.0, -2.0 - 3.5 * 0.3), 4 * 0.05, 1e-12);
  EXPECT_EQ(map.element_at(0.0, -2.0 - 3.5 * 0.3), "stairs[0]");
  // The heightfield's samples, in its rotated frame.
  const TerrainGeometry& g = map.geometry();
  const TerrainGrid& grid = g.grids.back();
  for (int i : {1, 2, 3})
    for (int j : {1, 3, 5}) {
      const Eigen::Vector3d p = grid.pose * Eigen::Vector3d((j - 3) * 0.2, (i - 2) * 0.2, 0.0);
      const double expected = 0.1 + 0.05 * (std::sin(1.7 * (i * 7 + j)) + 0.3 * ((i * 7 + j) % 4));
      EXPECT_NEAR(map.height(p.x(), p.y()), std::max(expected, 0.0), 1e-12) << i << "," << j;
    }
  // Rough ground: within [base, base + 2 amplitude], the extremes reached, flat at its border.
  const TerrainGrid& rough = g.grids.front();
  EXPECT_GE(rough.lowest, 0.0);
  EXPECT_LE(rough.highest, 0.04 + 1e-12);
  EXPECT_GT(rough.highest - rough.lowest, 0.02);
  EXPECT_DOUBLE_EQ(rough.heights.front(), 0.0);
  // The stones: a gap between the two central ones reaches the plane.
  const TerrainGeometry& geo = map.geometry();
  int stones = 0;
  for (const TerrainSolid& s : geo.solids) stones += geo.names[s.element] == "stepping_stones[0]";
  EXPECT_EQ(stones, 9);  // (1.0 + 0.1) / 0.3 -> 3 per side
}

TEST(Terrain, NoGroundWithoutThePlane) {
  Terrain t;
  t.plane = false;
  t.boxes.emplace_back();
  const TerrainMap map(t);
  EXPECT_TRUE(map.sample(0.0, 0.0).found);
  const TerrainSample none = map.sample(5.0, 0.0);
  EXPECT_FALSE(none.found);
  EXPECT_TRUE(std::isinf(none.height) && none.height < 0.0);
  EXPECT_EQ(map.element_at(5.0, 0.0), "");
}

// The one source of truth: a vertical ray in the Bullet world meets the surface where the map
// says, with the map's normal, on every kind of element and between them.
TEST(Terrain, MapMatchesBulletRayTest) {
  const Terrain terrain = one_of_each();
  const Simulation sim(spidar_model(), SimulationConfig(), terrain);
  const TerrainMap& map = sim.terrain();
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> ux(-5.0, 4.5), uy(-3.0, 3.0);
  int on_elements = 0;
  std::vector<int> per_element(map.geometry().names.size(), 0);
  for (int k = 0; k < 20000; ++k) {
    const double x = ux(gen), y = uy(gen);
    const TerrainSample s = map.sample(x, y);
    const TerrainHit hit = sim.cast_terrain_ray({x, y, 5.0}, {x, y, -5.0});
    ASSERT_TRUE(hit.hit) << x << ", " << y;
    ASSERT_NEAR(hit.point.z(), s.height, kHeightTol) << x << ", " << y << " on " << map.element_at(x, y);
    ASSERT_LT((hit.normal - s.normal).norm(), kNormalTol) << x << ", " << y << " on " << map.element_at(x, y);
    if (s.element >= 0) {
      ++on_elements;
      ++per_element[s.element];
    }
  }
  for (size_t e = 0; e < per_element.size(); ++e) EXPECT_GT(per_element[e], 20) << map.geometry().names[e];
  EXPECT_GT(on_elements, 2000);
}

TEST(Terrain, MapMatchesRayTestWithoutThePlane) {
  Terrain t;
  t.plane = false;
  TerrainRough rough;
  rough.length = rough.width = 2.4;
  rough.amplitude = 0.03;
  rough.wavelength = 0.15;
  rough.resolution = 0.01;
  rough.seed = 11;
  t.rough.push_back(rough);
  const Simulation sim(spidar_model(), SimulationConfig(), t);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  int misses = 0;
  for (int k = 0; k < 5000; ++k) {
    const double x = u(gen), y = u(gen);
    const TerrainSample s = sim.terrain().sample(x, y);
    const TerrainHit hit = sim.cast_terrain_ray({x, y, 1.0}, {x, y, -1.0});
    ASSERT_EQ(hit.hit, s.found) << x << ", " << y;
    if (!s.found) {
      ++misses;
      continue;
    }
    ASSERT_NEAR(hit.point.z(), s.height, kHeightTol);
    // Bullet's triangle test accepts a hit a hair past a triangle's edge (a relative 1e-4 of
    // the cell): there the normal is the neighbouring triangle's, the map's 10 um away.
    bool normal_ok = (hit.normal - s.normal).norm() < kNormalTol;
    for (double dx : {-1e-5, 0.0, 1e-5})
      for (double dy : {-1e-5, 0.0, 1e-5})
        normal_ok = normal_ok || (hit.normal - sim.terrain().normal(x + dx, y + dy)).norm() < kNormalTol;
    ASSERT_TRUE(normal_ok) << x << ", " << y << ": " << hit.normal.transpose() << " vs " << s.normal.transpose();
  }
  EXPECT_GT(misses, 1000);  // outside the patch nothing holds the robot up
}

// The robot placed standing on a step, on a slope (its torso parallel to it: level, the
// standing pose's torso touches a slope's downhill side) and on rough ground stays there: its
// feet in contact where the map puts the surface (within 2 mm after 1 s), with the map's
// normals on faces, and the feet alone carry its weight.
TEST(Terrain, StandsOnTerrain) {
  const RobotModel& model = spidar_model();
  const double weight = model.total_mass() * 9.80665;
  auto check = [&](const Terrain& t, const char* what, double normal_tol, double pitch = 0.0) {
    Simulation sim(model, SimulationConfig(), t);
    const RobotState start = standing_on(sim, 0.0, 0.0, pitch);
    sim.reset(start);
    sim.set_joint_targets(start.q);
    sim.step(1000);
    const FootContacts contacts = sim.foot_contacts();
    for (int c = 0; c < model.num_feet(); ++c) {
      EXPECT_TRUE(contacts.in_contact[c]) << what << " foot " << c;
      const Eigen::Vector3d p = contacts.point_W.col(c);
      EXPECT_NEAR(p.z(), sim.terrain().height(p.x(), p.y()), 2e-3) << what << " foot " << c;
      // A sphere resting on a ridge or in a crease pushes along a normal between the faces'
      // within its radius: the tolerance is the spread of the map's normals there.
      const Eigen::Vector3d n = sim.terrain().normal(p.x(), p.y());
      double spread = 0.0;
      const double r = model.description().feet[c].radius;
      for (double dx = -r; dx <= r; dx += 0.1 * r)
        for (double dy = -r; dy <= r; dy += 0.1 * r)
          spread = std::max(spread, (sim.terrain().normal(p.x() + dx, p.y() + dy) - n).norm());
      EXPECT_LT((contacts.normal_W.col(c) - n).norm(), spread + normal_tol) << what << " foot " << c;
      EXPECT_GT(contacts.normal[c], 0.0) << what;
      // The normal part along the contact normal, the rest tangential.
      EXPECT_NEAR(contacts.tangential_W.col(c).dot(contacts.normal_W.col(c)), 0.0, 1e-9) << what;
    }
    EXPECT_NEAR(contacts.force_W.row(2).sum(), weight, 0.02 * weight) << what;
    EXPECT_LT(contacts.other_force_W.norm(), 1e-9) << what;
    EXPECT_LT((sim.state().p_WB - start.p_WB).head<2>().norm(), 5e-3) << what;
  };
  Terrain step;
  step.boxes.emplace_back();
  step.boxes[0].size = {2.0, 2.0, 0.05};
  check(step, "on a box", 1e-6);
  Terrain slope;
  slope.plane = false;
  slope.slopes.emplace_back();
  slope.slopes[0].start = {-1.5, 0.0, -0.26};
  slope.slopes[0].length = 3.0;
  slope.slopes[0].width = 3.0;
  slope.slopes[0].angle = 10.0 * M_PI / 180.0;
  check(slope, "on a 10 degree slope", 1e-6, -slope.slopes[0].angle);
  Terrain rough;
  rough.rough.emplace_back();
  rough.rough[0].length = rough.rough[0].width = 2.0;
  rough.rough[0].amplitude = 0.01;
  // On a grid a sphere meets the triangles' shared edges too, and Bullet's normal there points
  // from the edge to the sphere's centre: the readout's normal tilts up to ~5 degrees from the
  // faces' (the forces stay those of the plane: FlatHeightfieldStandsLikeThePlane).
  check(rough, "on rough ground", 0.1);
}

// A flat heightfield in place of the plane gives the same contact forces within Bullet's
// solver tolerance (the plane stays bit for bit itself: the golden logs).
TEST(Terrain, FlatHeightfieldStandsLikeThePlane) {
  const RobotModel& model = spidar_model();
  Terrain t;
  t.plane = false;
  TerrainHeightfield hf;
  hf.rows = hf.cols = 41;
  hf.spacing = 0.1;
  hf.heights = Eigen::VectorXd::Zero(41 * 41);
  t.heightfields.push_back(hf);
  Simulation plane(model), field(model, SimulationConfig(), t);
  EXPECT_EQ(plane.state().p_WB, field.state().p_WB);
  for (Simulation* s : {&plane, &field}) {
    const RobotState start = standing_on(*s);
    s->reset(start);
    s->set_joint_targets(start.q);
    s->step(500);
  }
  const FootContacts a = plane.foot_contacts(), b = field.foot_contacts();
  const double weight = model.total_mass() * 9.80665;
  for (int c = 0; c < model.num_feet(); ++c) EXPECT_NEAR(a.normal[c], b.normal[c], 0.01 * weight) << c;
  EXPECT_LT((plane.state().p_WB - field.state().p_WB).norm(), 1e-3);
}

// The creeping gait's footholds on a known map: the start footholds and every new one at the
// height of a resting foot sphere's lowest point there; no map (or the plane) is the floor.
TEST(TerrainGait, FootholdsTakeTheMapsHeight) {
  const RobotModel& model = spidar_model();
  const Eigen::VectorXd q = standing_pose(model, Scenario());
  CreepingGait flat(model, GaitConfig(), q, 0.3);
  EXPECT_EQ(flat.foothold_height(0, 0.5, 0.5), 0.0);
  const TerrainMap plane;
  flat.set_terrain(&plane, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  EXPECT_EQ(flat.foothold_height(0, 0.5, 0.5), 0.0);

  Terrain t;
  t.slopes.emplace_back();
  t.slopes[0].start = {-3.0, 0.0, 0.0};
  t.slopes[0].length = 6.0;
  t.slopes[0].width = 6.0;
  t.slopes[0].angle = 10.0 * M_PI / 180.0;
  const TerrainMap map(t);
  CreepingGait gait(model, GaitConfig(), q, 0.3);
  // The walking frame at (1, 0) turned by 90 degrees: its x is the world's y.
  const Eigen::Matrix3d R_WI = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  gait.set_terrain(&map, Eigen::Vector3d(1.0, 0.0, 0.0), R_WI);
  const double r = model.description().feet[0].radius, a = t.slopes[0].angle;
  // Walking-frame (0.2, 0.1) is world (0.9, 0.2): the slope 3.9 m up its run.
  EXPECT_NEAR(gait.foothold_height(0, 0.2, 0.1), 3.9 * std::tan(a) + r / std::cos(a) - r, 1e-12);
  Terrain gap;
  gap.plane = false;
  gap.boxes.emplace_back();
  const TerrainMap none(gap);
  CreepingGait blind(model, GaitConfig(), q, 0.3);
  EXPECT_THROW(blind.set_terrain(&none, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()), ModelError);
}

// Ground effect sees the terrain under each rotor: over a 0.3 m platform a rotor's thrust is
// scaled for its height above the platform's top, not above z = 0.
TEST(Terrain, GroundEffectOverAPlatform) {
  const RobotModel& model = spidar_model();
  SimulationConfig cfg;
  cfg.ground_effect = true;
  Terrain t;
  t.boxes.emplace_back();
  t.boxes[0].size = {4.0, 4.0, 0.3};
  Simulation plane(model, cfg), platform(model, cfg, t);
  RobotState s = model.neutral_state();
  s.p_WB.z() = 0.5;  // the rotors some 0.2 m above the platform
  const Eigen::VectorXd thrust = Eigen::VectorXd::Constant(model.num_rotors(), 5.0);
  for (Simulation* sim : {&plane, &platform}) {
    sim->reset(s);
    sim->set_thrusts(thrust);
    sim->step(1);
  }
  for (int r = 0; r < model.num_rotors(); ++r) {
    // The ratio from the rotor poses at the start of the step: the reset state's.
    Simulation probe(model, cfg);
    probe.reset(s);
    const std::string frame = model.description().links[model.description().rotors[r].thrust_link].name;
    const double z = probe.link_pose(frame).translation().z();
    EXPECT_NEAR(plane.applied_thrusts()[r], 5.0 * ground_effect_ratio(z, cfg.rotor_radius), 1e-9) << r;
    EXPECT_NEAR(platform.applied_thrusts()[r], 5.0 * ground_effect_ratio(z - 0.3, cfg.rotor_radius), 1e-9) << r;
    EXPECT_GT(platform.applied_thrusts()[r], plane.applied_thrusts()[r] + 1e-3) << r;
  }
}
