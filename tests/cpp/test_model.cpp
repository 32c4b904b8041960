// Model numerics: Jacobians against finite differences of the forward kinematics, mass,
// Q against its definition, eq 18 against virtual work, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "spidar/model/robot_model.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;

RobotState random_state(const RobotModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotState s = model.neutral_state();
  for (int i = 0; i < s.q.size(); ++i) s.q[i] = 1.5 * u(rng);
  for (int i = 0; i < s.phi.size(); ++i) s.phi[i] = 1.2 * u(rng), s.theta[i] = 1.2 * u(rng);
  s.p_WB = Eigen::Vector3d(u(rng), u(rng), u(rng));
  s.R_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  return s;
}

class ModelTest : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(kUrdf);
};

// A point on a link: at a thrust frame's origin it is the rotor Jacobian; elsewhere it
// matches finite differences of the point's position.
TEST_F(ModelTest, LinkPointJacobian) {
  std::mt19937 rng(7);
  const RobotState s = random_state(model, rng);
  ModelData d(model);
  update(model, s, d);
  Eigen::MatrixXd J;
  for (int r = 0; r < model.num_rotors(); ++r) {
    link_point_jacobian(model, d, model.description().rotors[r].thrust_link, Eigen::Vector3d::Zero(), J);
    EXPECT_LT((J - d.J_rotor.middleRows<3>(3 * r)).norm(), 1e-12);
  }
  const int link = model.description().link_index("foot2");
  const Eigen::Vector3d p_L(0.01, -0.02, 0.03);
  link_point_jacobian(model, d, link, p_L, J);
  const double h = 1e-6;
  for (int j = 0; j < model.num_joints(); ++j) {
    RobotState plus = s, minus = s;
    plus.q[j] += h;
    minus.q[j] -= h;
    ModelData dp(model), dm(model);
    update(model, plus, dp);
    update(model, minus, dm);
    const Eigen::Vector3d fd = (dp.X_BL[link] * p_L - dm.X_BL[link] * p_L) / (2.0 * h);
    EXPECT_LT((J.col(j) - fd).norm(), 1e-6) << "joint " << j;
  }
  EXPECT_THROW(link_point_jacobian(model, d, model.num_links(), p_L, J), ModelError);
}

// update writes only the Jacobian columns of the joints above each point and leaves the
// others as ModelData's constructor made them: a workspace that held other states gives
// what a fresh one gives, bit for bit.
TEST_F(ModelTest, UpdateOnAReusedWorkspaceIsAFreshOne) {
  std::mt19937 rng(12);
  ModelData reused(model);
  for (int i = 0; i < 3; ++i) update(model, random_state(model, rng), reused);
  const RobotState s = random_state(model, rng);
  ModelData fresh(model);
  update(model, s, fresh);
  update(model, s, reused);
  EXPECT_EQ(reused.J_segment, fresh.J_segment);
  EXPECT_EQ(reused.J_rotor, fresh.J_rotor);
  EXPECT_EQ(reused.J_contact, fresh.J_contact);
  EXPECT_EQ(reused.J_cog, fresh.J_cog);
  EXPECT_EQ(reused.gravity_torque, fresh.gravity_torque);
  EXPECT_EQ(reused.Q, fresh.Q);
  EXPECT_EQ(reused.inertia, fresh.inertia);
  // The CoG Jacobian is the mass-weighted sum of every segment's, zero columns included.
  Eigen::MatrixXd J_cog = Eigen::MatrixXd::Zero(3, model.num_joints());
  for (int k = 0; k < model.num_segments(); ++k)
    J_cog += model.segment_mass()[k] * fresh.J_segment.middleRows<3>(3 * k);
  EXPECT_EQ(fresh.J_cog, J_cog / model.total_mass());
}

// update_cog gives the poses and the CoG of update bit for bit, from a workspace that last
// held another state, and checks the state as update does.
TEST_F(ModelTest, UpdateCogIsUpdatesFirstPart) {
  std::mt19937 rng(11);
  ModelData full(model), cog(model);
  update(model, random_state(model, rng), cog);  // stale values of another state
  const RobotState s = random_state(model, rng);
  update(model, s, full);
  update_cog(model, s, cog);
  EXPECT_EQ(cog.p_WC, full.p_WC);
  EXPECT_EQ(cog.p_BC, full.p_BC);
  EXPECT_EQ(cog.R_WB, full.R_WB);
  EXPECT_EQ(cog.gravity, full.gravity);
  EXPECT_EQ(cog.X_WB.matrix(), full.X_WB.matrix());
  for (int l = 0; l < model.num_links(); ++l) {
    EXPECT_EQ(cog.X_BL[l].matrix(), full.X_BL[l].matrix()) << "link " << l;
  }
  RobotState bad = s;
  bad.q[0] = std::nan("");
  EXPECT_THROW(update_cog(model, bad, cog), ModelError);
}

TEST_F(ModelTest, MassAndCounts) {
  EXPECT_NEAR(model.total_mass(), 15.2, 0.1);
  EXPECT_EQ(model.num_joints(), 16);
  EXPECT_EQ(model.num_rotors(), 8);
  EXPECT_EQ(model.num_feet(), 4);
  EXPECT_EQ(model.joint_names().front(), "joint1_yaw");
  EXPECT_EQ(model.joint_names().back(), "joint8_pitch");
  EXPECT_EQ(model.inner_rotors(), (std::vector<int>{0, 2, 4, 6}));
}

TEST_F(ModelTest, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(1);
  ModelData data(model), plus(model), minus(model);
  const double h = 1e-6;
  for (int trial = 0; trial < 3; ++trial) {
    const RobotState s = random_state(model, rng);
    update(model, s, data);
    for (int j = 0; j < model.num_joints(); ++j) {
      RobotState sp = s, sm = s;
      sp.q[j] += h;
      sm.q[j] -= h;
      update(model, sp, plus);
      update(model, sm, minus);
      // Points in B (add the CoG back: p_i and the segment CoGs are stored from the CoG).
      for (int r = 0; r < model.num_rotors(); ++r) {
        const Eigen::Vector3d d = ((plus.rotor_position.col(r) + plus.p_BC) -
                                   (minus.rotor_position.col(r) + minus.p_BC)) / (2 * h);
        EXPECT_LT((data.J_rotor.block<3, 1>(3 * r, j) - d).norm(), 1e-6) << "rotor " << r << " joint " << j;
      }
      for (int g = 0; g < model.num_segments(); ++g) {
        const Eigen::Vector3d d = ((plus.segment_com.col(g) + plus.p_BC) -
                                   (minus.segment_com.col(g) + minus.p_BC)) / (2 * h);
        EXPECT_LT((data.J_segment.block<3, 1>(3 * g, j) - d).norm(), 1e-6) << "segment " << g;
      }
      // Contact points: the material point of the foot link that touches the floor.
      for (int c = 0; c < model.num_feet(); ++c) {
        const int link = model.description().feet[c].link;
        const Eigen::Vector3d p_L = data.X_BL[link].inverse() * (data.contact_position.col(c) + data.p_BC);
        const Eigen::Vector3d d = (plus.X_BL[link] * p_L - minus.X_BL[link] * p_L) / (2 * h);
        EXPECT_LT((data.J_contact.block<3, 1>(3 * c, j) - d).norm(), 1e-6) << "foot " << c;
      }
    }
  }
}

TEST_F(ModelTest, CogJacobianIsMassWeightedSegmentJacobian) {
  std::mt19937 rng(2);
  ModelData data(model), plus(model), minus(model);
  const RobotState s = random_state(model, rng);
  update(model, s, data);
  Eigen::MatrixXd J_cog = Eigen::MatrixXd::Zero(3, model.num_joints());
  for (int g = 0; g < model.num_segments(); ++g)
    J_cog += model.segment_mass()[g] * data.J_segment.middleRows<3>(3 * g);
  J_cog /= model.total_mass();
  for (int j = 0; j < model.num_joints(); ++j) {
    RobotState sp = s, sm = s;
    sp.q[j] += 1e-6;
    sm.q[j] -= 1e-6;
    update(model, sp, plus);
    update(model, sm, minus);
    EXPECT_LT((J_cog.col(j) - (plus.p_BC - minus.p_BC) / 2e-6).norm(), 1e-7);
  }
}

TEST_F(ModelTest, QColumnsAreThrustWrenches) {
  std::mt19937 rng(3);
  ModelData data(model);
  update(model, random_state(model, rng), data);
  for (int r = 0; r < model.num_rotors(); ++r) {
    const Eigen::Vector3d u = data.thrust_direction.col(r), p = data.rotor_position.col(r);
    EXPECT_NEAR(u.norm(), 1.0, 1e-12);
    EXPECT_LT((data.Q.block<3, 1>(0, r) - u).norm(), 1e-12);
    EXPECT_LT((data.Q.block<3, 1>(3, r) - p.cross(u)).norm(), 1e-12);
  }
}

TEST_F(ModelTest, StaticTorquesAreVirtualWork) {
  // tau_q^T dq = -(sum f . dp) for a small joint motion dq (eq 18 as virtual work).
  std::mt19937 rng(4);
  ModelData data(model), moved(model);
  RobotState s = random_state(model, rng);
  update(model, s, data);
  Eigen::Matrix3Xd fr = Eigen::Matrix3Xd::Random(3, model.num_rotors()) * 10.0;
  Eigen::Matrix3Xd fc = Eigen::Matrix3Xd::Zero(3, model.num_feet());
  const Eigen::VectorXd tau = static_joint_torques(data, fr, fc);
  Eigen::VectorXd dq = Eigen::VectorXd::Random(model.num_joints()) * 1e-7;
  RobotState s2 = s;
  s2.q += dq;
  update(model, s2, moved);
  double work = 0.0;
  for (int r = 0; r < model.num_rotors(); ++r)
    work += fr.col(r).dot((moved.rotor_position.col(r) + moved.p_BC) - (data.rotor_position.col(r) + data.p_BC));
  for (int g = 0; g < model.num_segments(); ++g)
    work += model.segment_mass()[g] * data.gravity.dot((moved.segment_com.col(g) + moved.p_BC) -
                                                       (data.segment_com.col(g) + data.p_BC));
  EXPECT_NEAR(tau.dot(dq), -work, 1e-10);
}

TEST_F(ModelTest, StandingPoseGeometry) {
  RobotState s = model.neutral_state();
  s.q = standing_joint_angles(model);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(s.q[4 * k + 1], -0.3) << "inner pitch of leg " << k + 1;
  ModelData data(model);
  update(model, s, data);
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(data.contact_position_W(2, c), -0.3625, 2e-3);
    EXPECT_NEAR(data.contact_position_W.col(c).head<2>().norm(), 0.96, 0.01);
  }
  EXPECT_NEAR(data.p_WC.z() - data.contact_position_W(2, 0), 0.34, 0.01);
}

TEST_F(ModelTest, BadStateNamesTheField) {
  ModelData data(model);
  RobotState s = model.neutral_state();
  s.q.resize(3);
  try {
    update(model, s, data);
    FAIL() << "no exception";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("q has size 3, expected 16"), std::string::npos) << e.what();
  }
  s = model.neutral_state();
  s.theta[2] = std::nan("");
  try {
    update(model, s, data);
    FAIL() << "no exception";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("theta[2] is not finite"), std::string::npos) << e.what();
  }
}

TEST(ModelLoading, MissingFileAndMalformedXml) {
  EXPECT_THROW(RobotModel::from_urdf_file("/nonexistent/robot.urdf"), FileNotFound);
  try {
    parse_urdf_string("<robot name='x'>\n<link name='a'>\n</robot>", "bad.urdf");
    FAIL() << "no exception";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.urdf:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed XML"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spidar
