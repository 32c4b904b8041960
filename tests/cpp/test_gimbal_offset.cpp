// Gimbal zero offsets (effects/gimbal_offset.hpp) alone against a FakeView: the offsets drawn
// from the seed, and the thrust plus the effect's push equal to T times eq 22's direction at the
// offset angles, in the link frame of the model's own kinematics; off at a std of 0; pushing
// before the downwash.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fake_view.hpp"
#include "spidar/allocation/vectoring.hpp"
#include "spidar/sim/effects/effects.hpp"
#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

using testing::FakeView;
using testing::spidar_model;

TEST(GimbalOffset, OffsetsAreDrawnOnceFromTheSeed) {
  const RobotModel& model = spidar_model();
  SimulationConfig c;
  EXPECT_EQ(GimbalOffset::make(c, model), nullptr);
  c.gimbal_offset_std = 0.02;
  c.seed = 5;
  const auto effect = GimbalOffset::make(c, model);
  ASSERT_NE(effect, nullptr);
  NormalStream unit;
  unit.restart(5, GimbalOffset::kStream);
  for (int r = 0; r < model.num_rotors(); ++r) EXPECT_DOUBLE_EQ(effect->roll_offset()[r], 0.02 * unit());
  for (int r = 0; r < model.num_rotors(); ++r) EXPECT_DOUBLE_EQ(effect->pitch_offset()[r], 0.02 * unit());
  c.seed = 6;
  EXPECT_NE(GimbalOffset::make(c, model)->roll_offset(), effect->roll_offset());
}

TEST(GimbalOffset, ThrustLeavesAlongTheOffsetAnglesOfEq22) {
  const RobotModel& model = spidar_model();
  RobotState s = model.neutral_state();
  for (int j = 0; j < model.num_joints(); ++j) s.q[j] = 0.4 * std::sin(1.3 * j + 0.2);
  for (int r = 0; r < model.num_rotors(); ++r) {
    s.phi[r] = 0.3 * std::cos(0.7 * r);
    s.theta[r] = -0.5 + 0.15 * r;
  }
  FakeView view(model);
  view.pose(s);
  SimulationConfig c;
  c.gimbal_offset_std = 0.03;
  c.seed = 2;
  const auto effect = GimbalOffset::make(c, model);
  const double thrust = 12.5;
  for (int r = 0; r < model.num_rotors(); ++r) {
    view.forces.clear();
    effect->rotor_push(r, thrust, view);
    ASSERT_EQ(view.forces.size(), 1u);
    const RotorDescription& rotor = model.description().rotors[r];
    const Eigen::Isometry3d& X_WF = view.rotors[r];
    // The Simulation's thrust along +z of thrust{i}, plus the push.
    const Eigen::Vector3d total = thrust * X_WF.linear().col(2) + view.forces[0].f_W;
    // Eq 22 at the offset angles, in the rotor's link frame L_i (the model's kinematics).
    const Eigen::Matrix3d R_WL = view.links[rotor.link].linear();
    const Eigen::Vector3d expected =
        R_WL * force_from_vectoring(thrust, s.phi[r] + effect->roll_offset()[r], s.theta[r] + effect->pitch_offset()[r]);
    EXPECT_NEAR((total - expected).norm(), 0.0, 1e-9) << "rotor " << r;
    EXPECT_NEAR(total.norm(), thrust, 1e-9);  // only the direction turns
    EXPECT_EQ(view.forces[0].body, rotor.thrust_link);
    EXPECT_NEAR((view.forces[0].p_W - X_WF.translation()).norm(), 0.0, 1e-12);
    // the angle turned is the offsets' (first order): |dphi| and |dtheta| combined
    const double turned = std::acos(std::clamp(total.dot(X_WF.linear().col(2)) / thrust, -1.0, 1.0));
    EXPECT_NEAR(turned, std::hypot(effect->roll_offset()[r] * std::cos(s.theta[r]), effect->pitch_offset()[r]), 2e-3);
  }
}

TEST(GimbalOffset, PushesBeforeTheDownwash) {
  SimulationConfig cfg;
  cfg.gimbal_offset_std = 0.01;
  cfg.downwash = true;
  const ComponentSet set = Effects::build(cfg, spidar_model());
  std::vector<std::string> names;
  for (const Component* c : set.rotor_push) names.push_back(c->name());
  EXPECT_EQ(names, (std::vector<std::string>{"gimbal_offset", "downwash"}));
}

}  // namespace
}  // namespace spidar
