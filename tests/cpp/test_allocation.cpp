// Wrench allocation: the vectoring conversion, the QP against its own KKT conditions and
// against NLopt SLSQP on the same data, the offset refinement, eqs 27-28, the infeasible
// cases and bad input. Poses: standing (inner pitch -0.3, knee pitch +1.5, feet on the
// floor), extended flight (all angles 0), standing with leg 1 lifted (q_1_pitch = -28 deg).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "spidar/allocation/allocator.hpp"

namespace spidar {
namespace {

const std::string kAllocUrdf = std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf";
constexpr double kBound = 1e-6;      // constraints hold to this
constexpr double kAgree = 1e-5;      // independent solvers agree to this (relative)
const double kDeg = M_PI / 180.0;

RobotState standing_pose(const RobotModel& model, double q1_pitch = 0.0) {
  RobotState s = model.neutral_state();
  s.q = standing_joint_angles(model);
  ModelData d(model);
  update(model, s, d);
  s.p_WB.z() = -d.contact_position_W.row(2).minCoeff();  // lowest foot on the floor
  if (q1_pitch != 0.0) s.q[1] = q1_pitch;
  return s;
}

double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

// Every bound of eqs 19-21 on a result.
void expect_bounds(const RobotModel& model, const AllocationConfig& c, const std::vector<bool>& stance,
                   const AllocationResult& r) {
  const Eigen::VectorXd lb = c.max_thrust > 0 ? Eigen::VectorXd::Constant(model.num_rotors(), c.max_thrust)
                                               : model.max_thrust();
  const Eigen::VectorXd tb = c.max_joint_torque > 0
                                 ? Eigen::VectorXd::Constant(model.num_joints(), c.max_joint_torque)
                                 : model.joint_max_torque();
  ASSERT_TRUE(r.lambda.allFinite() && r.phi.allFinite() && r.theta.allFinite());
  ASSERT_TRUE(r.rotor_force.allFinite() && r.contact_force.allFinite() && r.joint_torque.allFinite());
  for (int i = 0; i < model.num_rotors(); ++i) {
    EXPECT_LE(r.rotor_force.col(i).norm(), lb[i] + kBound) << "rotor " << i;
    EXPECT_NEAR(r.lambda[i], r.rotor_force.col(i).norm(), 1e-12);
  }
  for (int j = 0; j < model.num_joints(); ++j) EXPECT_LE(std::abs(r.joint_torque[j]), tb[j] + kBound) << "joint " << j;
  for (int f = 0; f < model.num_feet(); ++f) {
    if (stance.empty() || !stance[f]) {
      EXPECT_EQ(r.contact_force.col(f).norm(), 0.0) << "swing foot " << f;
    } else {
      EXPECT_GE(r.contact_force(2, f), -kBound) << "foot " << f;
      if (c.friction_cone) {
        const double mu = c.friction_coefficient / std::sqrt(2.0);
        EXPECT_LE(std::abs(r.contact_force(0, f)), mu * r.contact_force(2, f) + kBound);
        EXPECT_LE(std::abs(r.contact_force(1, f)), mu * r.contact_force(2, f) + kBound);
      }
    }
  }
}

class AllocationTest : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(kAllocUrdf);
  const std::vector<bool> all_feet{true, true, true, true};
  const std::vector<bool> leg1_lifted{false, true, true, true};
};

// ---------------------------------------------------------------- vectoring (eqs 22-24)

TEST(Vectoring, RoundTrip) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 10.0);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d f(n(rng), n(rng), std::abs(n(rng)) * (k % 3 == 0 ? -1.0 : 1.0));
    const VectoringCommand c = vectoring_from_force(f, 0.0, 0.0);
    EXPECT_EQ(c.held, AngleHold::None);
    EXPECT_NEAR(c.lambda, f.norm(), 1e-12);
    EXPECT_LE(std::abs(c.theta), M_PI / 2 + 1e-15);
    EXPECT_LE(std::abs(c.phi), M_PI + 1e-15);
    EXPECT_LT((force_from_vectoring(c.lambda, c.phi, c.theta) - f).norm(), 1e-12 * (1.0 + f.norm()));
  }
  // Angles -> force -> angles, inside the servo ranges.
  for (int k = 0; k < 200; ++k) {
    const double phi = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
    const double theta = std::uniform_real_distribution<double>(-1.5, 1.5)(rng);
    const VectoringCommand c = vectoring_from_force(force_from_vectoring(7.0, phi, theta), 0.0, 0.0);
    EXPECT_NEAR(c.phi, phi, 1e-12);
    EXPECT_NEAR(c.theta, theta, 1e-12);
    EXPECT_NEAR(c.lambda, 7.0, 1e-12);
  }
}

TEST(Vectoring, UndefinedAnglesAreHeld) {
  // No thrust: both angles held.
  VectoringCommand c = vectoring_from_force(Eigen::Vector3d(1e-5, 0.0, 0.0), 0.4, -0.2);
  EXPECT_EQ(c.held, AngleHold::Both);
  EXPECT_EQ(c.phi, 0.4);
  EXPECT_EQ(c.theta, -0.2);
  // Force along the roll axis (theta = +-90 deg): phi held, theta from it.
  c = vectoring_from_force(Eigen::Vector3d(5.0, 1e-6, -1e-6), 0.7, 0.0);
  EXPECT_EQ(c.held, AngleHold::Roll);
  EXPECT_EQ(c.phi, 0.7);
  EXPECT_NEAR(c.theta, M_PI / 2, 1e-3);
  EXPECT_LT((force_from_vectoring(c.lambda, c.phi, c.theta) - Eigen::Vector3d(5.0, 1e-6, -1e-6)).norm(), 1e-4);
  c = vectoring_from_force(Eigen::Vector3d(-5.0, 0.0, 0.0), 0.7, 0.0);
  EXPECT_NEAR(c.theta, -M_PI / 2, 1e-12);
}

TEST_F(AllocationTest, VectoringMatchesTheModelsThrustDirection) {
  // u_i of the model at (phi, theta) is R_CL_i f'(phi, theta) / lambda.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  RobotState s = standing_pose(model);
  for (int i = 0; i < model.num_rotors(); ++i) s.phi[i] = u(rng), s.theta[i] = u(rng);
  ModelData d(model);
  update(model, s, d);
  for (int i = 0; i < model.num_rotors(); ++i) {
    const Eigen::Vector3d f = force_from_vectoring(1.0, s.phi[i], s.theta[i]);
    EXPECT_LT((d.R_CL[i] * f - d.thrust_direction.col(i)).norm(), 1e-12) << "rotor " << i;
  }
}

// ---------------------------------------------------------------- the QP

TEST_F(AllocationTest, StandingHoldsEveryConstraintAndEq18) {
  AllocationConfig c;  // paper's terrestrial weights w1 = w2 = 1
  Allocator alloc(model, c);
  alloc.set_terrestrial(all_feet);
  const RobotState s = standing_pose(model);
  ModelData d(model);
  update(model, s, d);
  const AllocationResult& r = alloc.allocate(s, d, gravity_compensation_wrench(model, d));
  EXPECT_EQ(r.status, AllocationStatus::Optimal);
  EXPECT_EQ(r.gave_way, kNoConstraint);
  expect_bounds(model, c, all_feet, r);
  EXPECT_LT(r.residual.norm(), 1e-3);  // default refinement tolerance (1e-4 m)

  // tau_q against the model's eq 18 at the commanded angles.
  RobotState cmd = s;
  cmd.phi = r.phi;
  cmd.theta = r.theta;
  ModelData dc(model);
  update(model, cmd, dc);
  Eigen::Matrix3Xd f_C(3, model.num_rotors()), fc_C(3, model.num_feet());
  for (int i = 0; i < model.num_rotors(); ++i) f_C.col(i) = dc.R_CL[i] * r.rotor_force.col(i);
  fc_C = dc.R_WB.transpose() * r.contact_force;
  EXPECT_LT((static_joint_torques(dc, f_C, fc_C) - r.joint_torque).lpNorm<Eigen::Infinity>(), 1e-9);
  // The rotor commands reproduce f': lambda u_i = R_CL f'_i.
  for (int i = 0; i < model.num_rotors(); ++i)
    EXPECT_LT((r.lambda[i] * dc.thrust_direction.col(i) - f_C.col(i)).norm(), 1e-9);
  // Every foot pushes up; the outer rotors push outward and the feet push back.
  for (int f = 0; f < 4; ++f) EXPECT_GT(r.contact_force(2, f), 1.0);
}

TEST_F(AllocationTest, KktConditionsHold) {
  for (ActiveSetReuse reuse : {ActiveSetReuse::Never, ActiveSetReuse::Always}) {
    AllocationConfig c;
    c.max_joint_torque = 1.5;  // leg-lift experiment: torque bounds active
    // tau_q is reported at the commanded angles, which differ from the last QP's by the
    // refinement tolerance: 1e-4 m moves active torques by ~1e-5 N m, so tighten it here.
    c.refinement_tolerance = 1e-8;
    c.active_set_reuse = reuse;
    Allocator alloc(model, c);
    alloc.set_terrestrial(leg1_lifted);
    const RobotState s = standing_pose(model, -28 * kDeg);
    ModelData d(model);
    update(model, s, d);
    for (int call = 0; call < 3; ++call) {
      const AllocationResult& r = alloc.allocate(s, gravity_compensation_wrench(model, d));
      ASSERT_EQ(r.status, AllocationStatus::Optimal);
      expect_bounds(model, c, leg1_lifted, r);
      const QpSolution& sol = alloc.last_solution();
      ASSERT_EQ(sol.status, QpStatus::Solved);
      const KktResiduals k = kkt_residuals(alloc.last_problem(), sol);
      const double scale = std::max(1.0, alloc.last_problem().g.lpNorm<Eigen::Infinity>());
      EXPECT_LT(k.stationarity, 1e-6 * scale) << "call " << call;
      EXPECT_LT(k.equality, kBound);
      EXPECT_LT(k.inequality, kBound);
      EXPECT_LT(k.ball, kBound);
      EXPECT_LT(k.dual_sign, 1e-6 * scale);
      EXPECT_LT(k.complementarity, 1e-6 * scale);
    }
    // Some torque bounds are active, as in the paper's Fig. of the leg lift.
    EXPECT_TRUE(alloc.result().saturated & kTorqueBound);
  }
}

// The same BallQP solved by ProxQP (linearisation rounds) and SLSQP (exact cone).
void expect_solvers_agree(const BallQP& qp, const char* what) {
  ProxqpBallSolver px;
  SlsqpBallSolver sl;
  QpSolution a, b;
  px.solve(qp, a);
  sl.solve(qp, b);
  ASSERT_EQ(a.status, QpStatus::Solved) << what;
  ASSERT_EQ(b.status, QpStatus::Solved) << what;
  EXPECT_LT(relative(a.x, b.x), kAgree) << what;
  EXPECT_LT(std::abs(qp.objective(a.x) - qp.objective(b.x)) / std::max(1.0, std::abs(qp.objective(b.x))), kAgree)
      << what;
  EXPECT_LE(a.max_ball_violation, kBound) << what;
  // A cold ProxQP, and a warm one after a different problem, give the same x.
  ProxqpBallSolver px2;
  QpSolution c;
  BallQP other = qp;
  other.b *= 0.9;
  px2.solve(other, c);
  px2.solve(qp, c);
  EXPECT_LT(relative(c.x, a.x), 1e-7) << what;
}

TEST_F(AllocationTest, ProxqpAndSlsqpAgreeOnTheSameQp) {
  ModelData d(model);
  {  // flying, extended pose, w2 = 0
    AllocationConfig c;
    c.w2 = 0.0;
    Allocator alloc(model, c);
    const RobotState s = model.neutral_state();
    update(model, s, d);
    Vector6d w = gravity_compensation_wrench(model, d);
    w.tail<3>() << 1.0, -2.0, 0.5;
    alloc.allocate(s, d, w);
    expect_solvers_agree(alloc.last_problem(), "flying");
  }
  {  // standing
    Allocator alloc(model);
    alloc.set_terrestrial(all_feet);
    const RobotState s = standing_pose(model);
    update(model, s, d);
    alloc.allocate(s, d, gravity_compensation_wrench(model, d));
    expect_solvers_agree(alloc.last_problem(), "standing");
  }
  {  // leg 1 lifted, torque bounds active
    AllocationConfig c;
    c.max_joint_torque = 1.5;
    Allocator alloc(model, c);
    alloc.set_terrestrial(leg1_lifted);
    const RobotState s = standing_pose(model, -28 * kDeg);
    update(model, s, d);
    alloc.allocate(s, d, gravity_compensation_wrench(model, d));
    expect_solvers_agree(alloc.last_problem(), "one leg lifted");
  }
  {  // thrust cones active: 300 N of the 336 N available and a roll torque, strong joints
    AllocationConfig c;
    c.w2 = 0.0;
    c.max_joint_torque = 100.0;
    Allocator alloc(model, c);
    const RobotState s = model.neutral_state();
    update(model, s, d);
    Vector6d w = Vector6d::Zero();
    w[2] = 300.0;
    w[3] = 20.0;  // the rotors on one side saturate
    const AllocationResult& r = alloc.allocate(s, d, w);
    EXPECT_EQ(r.status, AllocationStatus::Optimal);
    EXPECT_TRUE(r.saturated & kThrustBound);
    expect_bounds(model, c, {}, r);
    expect_solvers_agree(alloc.last_problem(), "thrust-saturated flight");
  }
}

TEST_F(AllocationTest, AllocatorResultsAgreeAcrossSolvers) {
  for (double q1 : {0.0, -28 * kDeg}) {
    AllocationConfig c;
    c.max_joint_torque = 1.5;
    c.refinement_tolerance = 1e-9;
    c.refinement_iterations = 10;
    const std::vector<bool>& stance = q1 == 0.0 ? all_feet : leg1_lifted;
    Allocator px(model, c);
    c.solver = AllocationSolver::NloptSlsqp;
    Allocator sl(model, c);
    px.set_terrestrial(stance);
    sl.set_terrestrial(stance);
    const RobotState s = standing_pose(model, q1);
    ModelData d(model);
    update(model, s, d);
    const Vector6d w = gravity_compensation_wrench(model, d);
    const AllocationResult a = px.allocate(s, d, w);
    const AllocationResult b = sl.allocate(s, d, w);
    EXPECT_EQ(a.status, AllocationStatus::Optimal);
    EXPECT_EQ(b.status, AllocationStatus::Optimal);
    EXPECT_LT(relative(a.lambda, b.lambda), kAgree);
    EXPECT_LT(relative(a.joint_torque, b.joint_torque), kAgree);
    EXPECT_LT(std::abs(a.objective - b.objective) / b.objective, kAgree);
  }
}

TEST_F(AllocationTest, ActiveSetReuseGivesTheProxqpSolution) {
  // A slowly varying sequence: reuse Always (KKT re-solves) against Never (ProxQP only).
  AllocationConfig c;
  c.max_joint_torque = 1.5;
  Allocator fast(model, c);
  c.active_set_reuse = ActiveSetReuse::Never;
  Allocator plain(model, c);
  fast.set_terrestrial(leg1_lifted);
  plain.set_terrestrial(leg1_lifted);
  RobotState s = standing_pose(model, -28 * kDeg);
  ModelData d(model);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  int reused = 0;
  for (int k = 0; k < 40; ++k) {
    update(model, s, d);
    Vector6d w = gravity_compensation_wrench(model, d);
    for (int i = 0; i < 6; ++i) w[i] += 0.3 * n(rng);
    const AllocationResult& a = fast.allocate(s, d, w);
    const AllocationResult& b = plain.allocate(s, d, w);
    ASSERT_EQ(a.status, AllocationStatus::Optimal);
    ASSERT_EQ(b.status, AllocationStatus::Optimal);
    EXPECT_LT(relative(a.rotor_force.reshaped(), b.rotor_force.reshaped()), 1e-6) << "call " << k;
    EXPECT_LT(relative(a.joint_torque, b.joint_torque), 1e-6) << "call " << k;
    reused += a.polish_solves;
    EXPECT_EQ(b.polish_solves, 0);
    s.phi = a.phi;
    s.theta = a.theta;
  }
  EXPECT_GT(reused, 20);
}

// ---------------------------------------------------------------- refinement

TEST_F(AllocationTest, RefinementDrivesTheResidualDown) {
  AllocationConfig c;
  c.w2 = 0.0;
  c.refinement_tolerance = 1e-10;
  c.refinement_iterations = 20;
  RobotState s = model.neutral_state();
  s.q[1] = 0.4;   // a bent pose, gimbals far from their final angles
  s.q[3] = -0.6;
  for (int i = 0; i < model.num_rotors(); ++i) s.phi[i] = 0.5;
  ModelData d(model);
  update(model, s, d);
  Vector6d w = gravity_compensation_wrench(model, d);
  w.tail<3>() << 2.0, -1.0, 0.5;
  w[0] = 10.0;

  Allocator refined(model, c);
  const AllocationResult& r = refined.allocate(s, d, w);
  EXPECT_TRUE(r.refinement_converged);
  EXPECT_GE(r.refinement_iterations, 2);
  EXPECT_LT(r.residual.norm(), 1e-6);

  c.refinement_iterations = 0;
  Allocator once(model, c);
  const AllocationResult& r0 = once.allocate(s, d, w);
  EXPECT_GT(r0.residual.norm(), 1e-4);  // the offset of the pitch axis matters

  // The paper's setting (1e-4 m, 5 iterations) stops early with a small residual.
  Allocator paper(model);
  AllocationConfig pc;
  pc.w2 = 0.0;
  paper.set_config(pc);
  const AllocationResult& rp = paper.allocate(s, d, w);
  EXPECT_TRUE(rp.refinement_converged);
  EXPECT_LE(rp.refinement_iterations, 5);
  EXPECT_LT(rp.residual.norm(), 5e-3);
}

// ---------------------------------------------------------------- eqs 26-28

TEST_F(AllocationTest, TorsoAltitudeUsesTheInnerRotors) {
  AllocationConfig c;
  c.refinement_iterations = 0;  // the same geometry with and without the term
  Allocator with(model, c), without(model, c);
  with.set_terrestrial(all_feet);
  without.set_terrestrial(all_feet);
  const RobotState s = standing_pose(model);
  ModelData d(model);
  update(model, s, d);
  const Vector6d w = gravity_compensation_wrench(model, d);
  const AllocationResult a = with.allocate(s, d, w, 8.0);
  const AllocationResult b = without.allocate(s, d, w);
  EXPECT_EQ(a.altitude_scale, 1.0);
  Vector6d dw = Vector6d::Zero();
  dw[2] = 8.0;  // the torso is level: world z = C z
  EXPECT_LT((a.altitude_wrench - dw).norm(), 1e-9);
  const auto& inner = model.inner_rotors();
  Eigen::VectorXd df_sum = Eigen::VectorXd::Zero(6);
  for (int i = 0; i < model.num_rotors(); ++i) {
    const bool is_inner = std::find(inner.begin(), inner.end(), i) != inner.end();
    const Eigen::Vector3d df = a.rotor_force.col(i) - b.rotor_force.col(i);
    if (!is_inner) EXPECT_LT(df.norm(), 1e-9) << "outer rotor " << i;
    else df_sum += d.Q_link.middleCols<3>(3 * i) * df;
  }
  EXPECT_LT((df_sum - dw).norm(), 1e-9);  // eq 27 holds exactly

  // A large request is scaled down so the thrust bounds still hold.
  const AllocationResult& big = with.allocate(s, d, w, 1000.0);
  EXPECT_LT(big.altitude_scale, 1.0);
  EXPECT_GT(big.altitude_scale, 0.0);
  EXPECT_LE(big.thrust_violation, kBound);
  EXPECT_TRUE(big.saturated & kThrustBound);
}

// ---------------------------------------------------------------- infeasible requests

TEST_F(AllocationTest, ThrustDemandBeyondAllRotorsGivesTheBestBoundedSolution) {
  for (AllocationSolver solver : {AllocationSolver::ProxQP, AllocationSolver::NloptSlsqp}) {
    AllocationConfig c;
    c.w2 = 0.0;
    c.max_joint_torque = 100.0;  // only the thrust limits the request
    c.solver = solver;
    Allocator alloc(model, c);
    const RobotState s = model.neutral_state();
    ModelData d(model);
    update(model, s, d);
    Vector6d w = Vector6d::Zero();
    w[2] = 8 * 42.0 + 50.0;  // beyond 8 lambda_bar
    for (int call = 0; call < 2; ++call) {
      const AllocationResult& r = alloc.allocate(s, d, w);
      EXPECT_EQ(r.status, AllocationStatus::Infeasible);
      EXPECT_EQ(r.gave_way, kWrenchEquality);
      EXPECT_TRUE(r.saturated & kThrustBound);
      expect_bounds(model, c, {}, r);
      for (int i = 0; i < 8; ++i) EXPECT_NEAR(r.lambda[i], 42.0, 1e-5);
      EXPECT_NEAR(r.residual[2], 50.0, 1e-3);  // all thrust points up: 336 N delivered
    }
    // Back to a feasible request: Optimal again.
    w[2] = 150.0;
    EXPECT_EQ(alloc.allocate(s, d, w).status, AllocationStatus::Optimal);
    EXPECT_EQ(alloc.result().gave_way, kNoConstraint);
  }
}

TEST_F(AllocationTest, TorqueBoundsThatCannotHoldAreRelaxedAndReported) {
  for (AllocationSolver solver : {AllocationSolver::ProxQP, AllocationSolver::NloptSlsqp}) {
    AllocationConfig c;
    c.max_joint_torque = 0.05;  // the legs cannot hold the torso ...
    c.max_thrust = 1.0;         // ... and the rotors cannot lift it
    c.solver = solver;
    Allocator alloc(model, c);
    alloc.set_terrestrial(all_feet);
    const RobotState s = standing_pose(model);
    ModelData d(model);
    update(model, s, d);
    const AllocationResult& r = alloc.allocate(s, d, gravity_compensation_wrench(model, d));
    EXPECT_EQ(r.status, AllocationStatus::Infeasible);
    EXPECT_TRUE(r.gave_way & kTorqueBound);
    EXPECT_GT(r.torque_violation, 0.1);
    EXPECT_LE(r.thrust_violation, kBound);  // the thrust bound never gives way
    EXPECT_TRUE(r.residual.allFinite() && r.joint_torque.allFinite() && r.lambda.allFinite());
  }
}

// ---------------------------------------------------------------- modes and options

TEST_F(AllocationTest, FrictionConeAndContactSetChanges) {
  AllocationConfig c;
  c.friction_cone = true;
  c.friction_coefficient = 0.3;  // well below the 0.44-0.52 the paper's QP asks for
  Allocator alloc(model, c);
  const RobotState s = standing_pose(model);
  ModelData d(model);
  update(model, s, d);
  const Vector6d w = gravity_compensation_wrench(model, d);
  alloc.set_terrestrial(all_feet);
  const AllocationResult& r = alloc.allocate(s, d, w);
  EXPECT_EQ(r.status, AllocationStatus::Optimal);
  expect_bounds(model, c, all_feet, r);
  for (int f = 0; f < 4; ++f) EXPECT_LE(r.contact_force.col(f).head<2>().norm(), 0.3 * r.contact_force(2, f) + kBound);

  // 4 -> 3 -> 4 feet: each contact set keeps its own warm start; results match fresh ones.
  alloc.set_terrestrial(leg1_lifted);
  const AllocationResult three = alloc.allocate(s, d, w);
  alloc.set_terrestrial(all_feet);
  const AllocationResult four = alloc.allocate(s, d, w);
  Allocator fresh(model, c);
  fresh.set_terrestrial(leg1_lifted);
  EXPECT_LT(relative(three.lambda, fresh.allocate(s, d, w).lambda), 1e-6);
  EXPECT_EQ(three.contact_force.col(0).norm(), 0.0);
  EXPECT_LT(relative(four.lambda, r.lambda), 1e-6);
  alloc.set_aerial();
  EXPECT_EQ(alloc.mode(), AllocationMode::Aerial);
}

TEST(ContactAxes, AreARightHandedFrameAboutTheNormalAndTheFloorsAreWorlds) {
  EXPECT_EQ(contact_axes(Eigen::Vector3d::UnitZ()), Eigen::Matrix3d::Identity());
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(0.3, 0.0, 1.0), Eigen::Vector3d(-0.2, 0.5, 2.0),
                                   Eigen::Vector3d(1.0, 0.0, 0.05)}) {
    const Eigen::Matrix3d E = contact_axes(n);
    EXPECT_LT((E * E.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(E.determinant(), 1.0, 1e-12);
    EXPECT_LT((E.row(2).transpose() - n.normalized()).norm(), 1e-15);
  }
}

// On ground tilted 20 degrees about y under every foot with mu = 0.3, no contact force can be
// vertical (the pyramid about the tilted normal reaches 12 degrees from it): each leans at
// least 8 degrees toward +x, the thrust takes the sideways part, and the bounds hold in the
// ground's axes. Normals of +z give the floor's allocation bit for bit.
TEST_F(AllocationTest, ContactNormalsTurnTheUnilateralContactAndThePyramid) {
  AllocationConfig c;
  c.friction_cone = true;
  c.friction_coefficient = 0.3;
  const RobotState s = standing_pose(model);
  ModelData d(model);
  update(model, s, d);
  const Vector6d w = gravity_compensation_wrench(model, d);
  Allocator floor(model, c), ground(model, c);
  floor.set_terrestrial(all_feet);
  ground.set_terrestrial(all_feet);
  Eigen::Matrix3Xd up = Eigen::Matrix3Xd::Zero(3, 4);
  up.row(2).setOnes();
  ground.set_contact_normals(up);
  const AllocationResult flat = floor.allocate(s, d, w);
  const AllocationResult& same = ground.allocate(s, d, w);
  EXPECT_EQ(same.lambda, flat.lambda);
  EXPECT_EQ(same.contact_force, flat.contact_force);

  const double tilt = 20.0 * kDeg;
  const Eigen::Vector3d n(std::sin(tilt), 0.0, std::cos(tilt));
  Eigen::Matrix3Xd normals(3, 4);
  normals.colwise() = 2.0 * n;  // any length
  ground.set_contact_normals(normals);
  const AllocationResult& r = ground.allocate(s, d, w);
  ASSERT_EQ(r.status, AllocationStatus::Optimal);
  const double mu = c.friction_coefficient / std::sqrt(2.0);
  double thrust = 0.0, flat_thrust = 0.0;
  for (int i = 0; i < model.num_rotors(); ++i) thrust += r.lambda[i], flat_thrust += flat.lambda[i];
  for (int f = 0; f < 4; ++f) {
    const Eigen::Matrix3d& E = ground.contact_axes(f);
    EXPECT_LT((E.row(2).transpose() - n).norm(), 1e-15);
    const Eigen::Vector3d g = E * r.contact_force.col(f);  // (t1.f, t2.f, n.f)
    EXPECT_GE(g.z(), -kBound) << "foot " << f;
    EXPECT_LE(std::abs(g.x()), mu * g.z() + kBound) << "foot " << f;
    EXPECT_LE(std::abs(g.y()), mu * g.z() + kBound) << "foot " << f;
    if (g.z() > 1.0) {
      const Eigen::Vector3d& fw = r.contact_force.col(f);
      EXPECT_GT(std::atan2(fw.x(), fw.z()), 8.0 * kDeg) << "foot " << f << ": " << fw.transpose();
    }
  }
  EXPECT_GT(thrust, flat_thrust + 1.0);
  EXPECT_LT(r.residual.norm(), 1e-3);

}

TEST_F(AllocationTest, OtherRobotsOfTheFamily) {
  const RobotModel three = RobotModel::from_urdf_file(std::string(SPIDAR_SOURCE_DIR) +
                                                      "/urdf/variants/spidar_3legs.urdf");
  AllocationConfig c;
  c.w2 = 0.0;
  Allocator alloc(three, c);
  const RobotState s = three.neutral_state();
  ModelData d(three);
  update(three, s, d);
  const AllocationResult& r = alloc.allocate(s, d, gravity_compensation_wrench(three, d));
  EXPECT_EQ(r.status, AllocationStatus::Optimal);
  EXPECT_EQ(r.lambda.size(), three.num_rotors());
  EXPECT_LT(r.residual.norm(), 1e-3);
}

// ---------------------------------------------------------------- bad input

template <class F>
void expect_model_error(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no ModelError (expected one naming " << needle << ")";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST_F(AllocationTest, BadInputNamesTheField) {
  Allocator alloc(model);
  RobotState s = model.neutral_state();
  ModelData d(model);
  update(model, s, d);
  Vector6d w = gravity_compensation_wrench(model, d);
  w[2] = std::nan("");
  expect_model_error([&] { alloc.allocate(s, d, w); }, "desired_wrench[2]");
  w = gravity_compensation_wrench(model, d);
  RobotState bad = s;
  bad.q.resize(3);
  expect_model_error([&] { alloc.allocate(bad, d, w); }, "q");
  bad = s;
  bad.phi[0] = std::nan("");
  expect_model_error([&] { alloc.allocate(bad, d, w); }, "phi");
  expect_model_error([&] { alloc.allocate(s, d, w, -1.0); }, "altitude_force");
  expect_model_error([&] { alloc.allocate(s, d, w, 5.0); }, "terrestrial");
  expect_model_error([&] { alloc.set_terrestrial({true, false}); }, "stance");
  expect_model_error([&] { alloc.set_contact_normals(Eigen::Matrix3Xd::Zero(3, 3)); }, "expected N_c = 4");
  Eigen::Matrix3Xd down = Eigen::Matrix3Xd::Zero(3, 4);
  down.row(2).setConstant(1.0);
  down(2, 1) = -1.0;
  expect_model_error([&] { alloc.set_contact_normals(down); }, "normal 1 must be finite with a positive z");
  down(2, 1) = std::nan("");
  expect_model_error([&] { alloc.set_contact_normals(down); }, "normal 1");
  expect_model_error([&] { alloc.contact_axes(4); }, "foot 4 out of range");
  AllocationConfig c;
  c.w1 = 0.0;
  expect_model_error([&] { alloc.set_config(c); }, "w1");
  c = AllocationConfig{};
  c.refinement_tolerance = -1.0;
  expect_model_error([&] { Allocator a(model, c); }, "refinement_tolerance");
  const RobotModel three = RobotModel::from_urdf_file(std::string(SPIDAR_SOURCE_DIR) +
                                                      "/urdf/variants/spidar_3legs.urdf");
  ModelData d3(three);
  expect_model_error([&] { alloc.allocate(s, d3, w); }, "data does not match");
  // Nothing was left half-done: the allocator still works.
  EXPECT_EQ(alloc.allocate(s, d, w).status, AllocationStatus::Optimal);
}

}  // namespace
}  // namespace spidar
