// Inlet blockage (effects/inlet_blockage.hpp) alone against a FakeView: the factor of its
// equation at the vectoring angles, cos(alpha) = cos(phi) cos(theta) checked against the
// geometry of the model (the thrust axis against the link's z), and off when eta = 0.
#include <gtest/gtest.h>

#include <cmath>

#include "fake_view.hpp"
#include "spidar/sim/effects/effects.hpp"
#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

using testing::FakeView;
using testing::spidar_model;

TEST(InletBlockage, ScalesEachRotorByItsTilt) {
  const RobotModel& model = spidar_model();
  const int nj = model.num_joints(), nr = model.num_rotors();
  const double eta = 0.05;
  InletBlockage effect(eta, nj, nr);
  // Aligned: the URDF's thrust; turned away by 90 deg: 1 / (1 - eta).
  EXPECT_DOUBLE_EQ(effect.factor(0.0, 0.0), 1.0);
  EXPECT_NEAR(effect.factor(0.0, M_PI / 2), 1.0 / (1.0 - eta), 1e-15);
  EXPECT_NEAR(effect.factor(M_PI / 2, 0.0), 1.0 / (1.0 - eta), 1e-15);

  // In a pose with every module tilted differently, each rotor's thrust is scaled by the
  // equation with cos(alpha) = z_F . z_L from the model's forward kinematics.
  RobotState state = model.neutral_state();
  for (int r = 0; r < nr; ++r) {
    state.phi[r] = 0.1 * (r + 1) - 0.4;
    state.theta[r] = 0.15 * r - 0.5;
  }
  FakeView view(model);
  view.pose(state);
  RotorThrust rotors{Eigen::VectorXd::Constant(nr, 40.0), Eigen::VectorXd::Constant(nr, 18.0)};
  effect.scale_thrust(rotors, view);
  ModelData data(model);
  update(model, state, data);
  for (int r = 0; r < nr; ++r) {
    const RotorDescription& rotor = model.description().rotors[r];
    const double c = data.X_WL(rotor.thrust_link).linear().col(2).dot(data.X_WL(rotor.link).linear().col(2));
    EXPECT_NEAR(rotors.thrust[r], 18.0 * (1.0 - eta * c * c) / (1.0 - eta), 1e-12) << "rotor " << r;
  }
}

TEST(InletBlockage, ScalesAfterTheSpreadAndBeforeTheGroundEffect) {
  SimulationConfig cfg;
  cfg.thrust_spread_std = 0.02;
  cfg.inlet_blockage = 0.05;
  cfg.ground_effect = true;
  const ComponentSet set = Effects::build(cfg, spidar_model());
  std::vector<std::string> names;
  for (const Component* c : set.scale_thrust) names.push_back(c->name());
  EXPECT_EQ(names, (std::vector<std::string>{"thrust_spread", "inlet_blockage", "ground_effect"}));
}

TEST(InletBlockage, OffItIsNotInTheList) {
  SimulationConfig cfg;
  EXPECT_EQ(InletBlockage::make(cfg, spidar_model()), nullptr);
  cfg.inlet_blockage = 0.05;
  EXPECT_NE(InletBlockage::make(cfg, spidar_model()), nullptr);
  cfg.inlet_blockage = 0.6;
  try {
    cfg.validate("sim.");
    FAIL() << "0.6 accepted";
  } catch (const ModelError& e) {
    EXPECT_STREQ(e.what(), "sim.inlet_blockage = 0.6 must be in [0, 0.5] (0: none)");
  }
}

}  // namespace
}  // namespace spidar
