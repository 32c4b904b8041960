#include "spidar/allocation/allocator.hpp"

#include <algorithm>
#include <chrono>
#include <iterator>
#include <cmath>
#include <map>
#include <sstream>

namespace spidar {
namespace {

// Throws ModelError, its message the parts streamed one after the other.
template <class... Parts>
[[noreturn]] void refuse_input(const Parts&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  throw ModelError(os.str());
}

// One contact set: its QPs (exact and slack-relaxed), solvers and warm starts.
struct Problem {
  std::vector<int> feet;  // stance feet, model order
  int n = 0;              // 3 N_r + 3 N_s
  // 3x3 blocks (a, b), a <= b, of T^T T that can be nonzero: variable blocks whose joint
  // supports overlap (the same leg), with the shared joint rows.
  struct Pair {
    int a, b;
    std::vector<int> rows;
  };
  std::vector<Pair> pairs;
  BallQP qp, slack;
  ProxqpBallSolver proxqp, proxqp_slack;
  SlsqpBallSolver slsqp, slsqp_slack;
  QpSolution solution, slack_solution;
};

}  // namespace

const char* to_string(AllocationStatus status) {
  switch (status) {
    case AllocationStatus::Optimal: return "optimal";
    case AllocationStatus::MaxIterations: return "max_iterations";
    case AllocationStatus::Infeasible: return "infeasible";
  }
  return "?";
}

void AllocationConfig::check(const std::string& prefix) const { validate_fields(*this, prefix); }

Vector6d gravity_compensation_wrench(const RobotModel& model, const ModelData& data) {
  Vector6d w = Vector6d::Zero();
  w.head<3>() = -model.total_mass() * data.gravity;
  return w;
}

struct Allocator::Impl {
  const RobotModel* model;
  AllocationConfig config;
  int nr, nj, nc;
  Eigen::VectorXd tau_bar, lambda_bar;
  std::vector<bool> stance;
  Eigen::VectorXd normal_limit;  // N_c, bound of n.f_c and of |t1.f_c|, |t2.f_c| (+inf: none)
  // Per foot, the ground's axes in W as rows: tangents t1, t2 and normal n (the identity: the
  // floor z = 0; terrain: set_contact_normals).
  std::vector<Eigen::Matrix3d> contact_axes;
  Eigen::VectorXd motion_torque;  // N_J, added to eq 18 (M qdd of the planned joint motion)
  unsigned mask = 0;
  std::map<unsigned, Problem> problems;

  // Workspaces.
  ModelData data[2];
  RobotState work_state;
  Eigen::MatrixXd T;            // N_J x n: tau_q = T x + tau0
  std::vector<std::vector<int>> rotor_support, foot_support;  // joints moving each point
  Eigen::VectorXd tau0;
  Eigen::VectorXd phi_hold, theta_hold;  // the previous commands (held when undefined)
  bool has_hold = false;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Q_inner;  // Q~ of eq 28
  Eigen::VectorXd df;                                // Delta f' of the inner rotors
  Eigen::VectorXd x_qp;                              // the QP part of the solution
  AllocationResult result;
  bool infeasible_this_call = false;
  const BallQP* last_problem = nullptr;
  const QpSolution* last_solution = nullptr;
  BallQP empty_qp;
  QpSolution empty_solution;

  Impl(const RobotModel& m, const AllocationConfig& c)
      : model(&m), config(c), nr(m.num_rotors()), nj(m.num_joints()), nc(m.num_feet()),
        data{ModelData(m), ModelData(m)} {
    config.check("AllocationConfig.");
    apply_limits();
    stance.assign(nc, false);
    normal_limit = Eigen::VectorXd::Constant(nc, kInfinity);
    contact_axes.assign(nc, Eigen::Matrix3d::Identity());
    motion_torque.setZero(nj);
    work_state = m.neutral_state();
    phi_hold.setZero(nr);
    theta_hold.setZero(nr);
    const int ni = static_cast<int>(m.inner_rotors().size());
    Q_inner.setZero(6, 3 * ni);
    df.setZero(3 * ni);
    tau0.setZero(nj);
    find_supports();
    AllocationResult& r = result;
    r.lambda.setZero(nr);
    r.phi.setZero(nr);
    r.theta.setZero(nr);
    r.angle_hold.setZero(nr);
    r.rotor_force.setZero(3, nr);
    r.contact_force.setZero(3, nc);
    r.joint_torque.setZero(nj);
    r.residual.setZero();
    r.altitude_wrench.setZero();
  }

  void apply_limits() {
    tau_bar = model->joint_max_torque();
    if (config.max_joint_torque > 0.0) tau_bar.setConstant(config.max_joint_torque);
    lambda_bar = model->max_thrust();
    if (config.max_thrust > 0.0) lambda_bar.setConstant(config.max_thrust);
    if (!(lambda_bar.array() > 0.0).all()) throw ModelError("max_thrust: every rotor needs lambda_bar > 0");
    if (!(tau_bar.array() >= 0.0).all()) throw ModelError("joint_max_torque: tau_bar must be >= 0");
  }

  // Joints whose motion moves each rotor point / contact point: the nonzero rows of the
  // Jacobians in a generic configuration (the structure of the kinematic tree).
  void find_supports() {
    RobotState s = model->neutral_state();
    for (int j = 0; j < nj; ++j) s.q[j] = 0.3 + 0.1 * std::sin(1.7 * j + 0.4);
    for (int i = 0; i < nr; ++i) {
      s.phi[i] = 0.2 + 0.1 * std::cos(2.3 * i);
      s.theta[i] = -0.3 + 0.1 * std::sin(0.7 * i);
    }
    ModelData& d = data[0];
    update(*model, s, d);
    auto support = [&](const Eigen::MatrixXd& J, int point) {
      std::vector<int> rows;
      for (int j = 0; j < nj; ++j)
        if (J.block<3, 1>(3 * point, j).lpNorm<Eigen::Infinity>() > 0.0) rows.push_back(j);
      return rows;
    };
    rotor_support.resize(nr);
    for (int i = 0; i < nr; ++i) rotor_support[i] = support(d.J_rotor, i);
    foot_support.resize(nc);
    for (int c = 0; c < nc; ++c) foot_support[c] = support(d.J_contact, c);
  }

  // Inequality rows per stance foot, in the ground's axes (t1, t2, n) under it: n.f bounds,
  // then |t1.f|, |t2.f| <= limit (friction off) or the four faces of the friction pyramid.
  int rows_per_foot() const { return config.friction_cone ? 5 : 3; }

  QpSettings qp_settings() const {
    QpSettings s;
    s.tolerance = config.solver_tolerance;
    s.max_iterations = config.solver_max_iterations;
    s.max_rounds = config.thrust_rounds;
    return s;
  }

  Problem& problem() {
    auto it = problems.find(mask);
    if (it != problems.end()) return it->second;
    Problem& p = problems[mask];
    for (int c = 0; c < nc; ++c)
      if (stance[c]) p.feet.push_back(c);
    p.n = 3 * nr + 3 * static_cast<int>(p.feet.size());
    const QpSettings s = qp_settings();
    p.proxqp = ProxqpBallSolver(s);
    QpSettings relaxed = s;
    relaxed.detect_infeasibility = false;  // the relaxed QP is feasible by construction
    p.proxqp_slack = ProxqpBallSolver(relaxed);
    p.slsqp = SlsqpBallSolver(s);
    p.slsqp_slack = SlsqpBallSolver(s);
    const int ns = static_cast<int>(p.feet.size());
    const int n_in = nj + rows_per_foot() * ns;
    std::vector<const std::vector<int>*> blocks;
    for (int i = 0; i < nr; ++i) blocks.push_back(&rotor_support[i]);
    for (int f : p.feet) blocks.push_back(&foot_support[f]);
    for (int a = 0; a < static_cast<int>(blocks.size()); ++a)
      for (int b = a; b < static_cast<int>(blocks.size()); ++b) {
        Problem::Pair pair{a, b, {}};
        std::set_intersection(blocks[a]->begin(), blocks[a]->end(), blocks[b]->begin(), blocks[b]->end(),
                              std::back_inserter(pair.rows));
        if (!pair.rows.empty()) p.pairs.push_back(std::move(pair));
      }
    BallQP& q = p.qp;
    q.H.setZero(p.n, p.n);
    q.g.setZero(p.n);
    q.A.setZero(6, p.n);
    q.b.setZero(6);
    q.C.setZero(n_in, p.n);
    q.l.setConstant(n_in, -kInfinity);
    q.u.setConstant(n_in, kInfinity);
    q.ball_radius = lambda_bar;
    const int m = p.n + 6 + nj;
    BallQP& sq = p.slack;
    sq.H.setZero(m, m);
    sq.g.setZero(m);
    sq.A.setZero(6, m);
    sq.b.setZero(6);
    sq.C.setZero(n_in, m);
    sq.l.setConstant(n_in, -kInfinity);
    sq.u.setConstant(n_in, kInfinity);
    sq.ball_radius = lambda_bar;
    T.resize(nj, std::max<Eigen::Index>(T.cols(), p.n));
    x_qp.resize(std::max<Eigen::Index>(x_qp.size(), p.n));
    return p;
  }

  // Eqs 16-21 at the model quantities `d`, into p.qp (and p.slack when asked).
  void build(Problem& p, const ModelData& d, const Vector6d& wd, bool with_slack) {
    const int n = p.n, ns = static_cast<int>(p.feet.size()), nf = 3 * nr;
    const Eigen::Matrix3d R_CW = d.R_WB.transpose();
    auto Tn = T.leftCols(n);

    // Eq 18 as tau_q = T x + tau0.
    for (int i = 0; i < nr; ++i)
      Tn.middleCols<3>(3 * i).noalias() = -d.J_rotor.middleRows<3>(3 * i).transpose() * d.R_CL[i];
    for (int s = 0; s < ns; ++s)
      Tn.middleCols<3>(nf + 3 * s).noalias() = -d.J_contact.middleRows<3>(3 * p.feet[s]).transpose() * R_CW;
    tau0 = motion_torque - d.gravity_torque;

    // Cost (eq 16) as 1/2 x^T H x + g^T x + constant.
    BallQP& q = p.qp;
    q.H.setZero();
    if (config.w2 > 0.0)
      for (const Problem::Pair& pr : p.pairs) {
        Eigen::Matrix3d block = Eigen::Matrix3d::Zero();
        for (int j : pr.rows)
          block.noalias() += Tn.block<1, 3>(j, 3 * pr.a).transpose() * Tn.block<1, 3>(j, 3 * pr.b);
        q.H.block<3, 3>(3 * pr.a, 3 * pr.b) = (2.0 * config.w2) * block;
        if (pr.b != pr.a) q.H.block<3, 3>(3 * pr.b, 3 * pr.a) = (2.0 * config.w2) * block.transpose();
      }
    q.H.diagonal().head(nf).array() += 2.0 * config.w1;
    q.H.diagonal().tail(3 * ns).array() += 2.0 * config.contact_weight;
    q.g.noalias() = (2.0 * config.w2) * Tn.transpose() * tau0;
    q.constant = config.w2 * tau0.squaredNorm();

    // Wrench equality (eq 17 with the contact terms): [Q_link, G_c] x = w^d.
    q.A.leftCols(nf) = d.Q_link;
    for (int s = 0; s < ns; ++s) {
      q.A.block<3, 3>(0, nf + 3 * s) = R_CW;
      q.A.block<3, 3>(3, nf + 3 * s).noalias() = skew(d.contact_position.col(p.feet[s])) * R_CW;
    }
    q.b = wd;

    // Joint torque bounds (eq 20), unilateral contacts (eq 21, along the ground's normal),
    // optional friction pyramid (about it).
    q.C.topRows(nj) = Tn;
    q.l.head(nj) = -tau_bar - tau0;
    q.u.head(nj) = tau_bar - tau0;
    // A foot being unloaded (normal_limit) loses its tangential force with its normal force,
    // so that the force it had is gone when the contact set drops it: |t.f| <= limit
    // without the friction pyramid; with it, the pyramid and n.f <= limit imply as much.
    for (int s = 0; s < ns; ++s) {
      const int row = nj + rows_per_foot() * s, col = nf + 3 * s;
      const Eigen::Matrix3d& E = contact_axes[p.feet[s]];
      const double limit = normal_limit[p.feet[s]];
      q.C.block<1, 3>(row, col) = E.row(2);
      q.l[row] = 0.0;
      q.u[row] = limit;
      if (config.friction_cone) continue;
      for (int a = 0; a < 2; ++a) {
        q.C.block<1, 3>(row + 1 + a, col) = E.row(a);
        q.l[row + 1 + a] = -limit;
        q.u[row + 1 + a] = limit;
      }
    }
    if (config.friction_cone) {
      const double mu = config.friction_coefficient / std::sqrt(2.0);
      for (int s = 0; s < ns; ++s) {
        const int row = nj + rows_per_foot() * s + 1, col = nf + 3 * s;
        const Eigen::Matrix3d& E = contact_axes[p.feet[s]];
        for (int a = 0; a < 2; ++a)
          for (int sign = 0; sign < 2; ++sign) {
            const int r = row + 2 * a + sign;  // +-t_a.f - mu n.f <= 0
            for (int k = 0; k < 3; ++k) {
              // 0.0 - ...: a zero entry stays +0 (the floor's rows are exactly the axis-aligned ones).
              double v = 0.0 - mu * E(2, k);
              if (E(a, k) != 0.0) v += sign == 0 ? E(a, k) : -E(a, k);
              q.C(r, col + k) = v;
            }
            q.u[r] = 0.0;
          }
      }
    }
    if (with_slack) build_slack(p);
  }

  // The relaxed problem: x_s = [x; s_w (6); s_tau (N_J)] with A x + s_w = w^d and
  // -tau_bar <= tau_q - s_tau <= tau_bar. Objective: (eq 16 + W |s|^2) / W, W = slack_weight
  // (divided so that its gradient stays O(|s|) and ProxQP's absolute tolerance is reachable).
  void build_slack(Problem& p) {
    const int n = p.n;
    const double W = config.slack_weight;
    const BallQP& q = p.qp;
    BallQP& s = p.slack;
    s.H.topLeftCorner(n, n) = q.H / W;
    s.H.diagonal().tail(6 + nj).setConstant(2.0);
    s.g.head(n) = q.g / W;
    s.constant = q.constant / W;
    s.A.leftCols(n) = q.A;
    s.A.middleCols<6>(n).setIdentity();
    s.b = q.b;
    s.C.leftCols(n) = q.C;
    s.C.block(0, n + 6, nj, nj) = -Eigen::MatrixXd::Identity(nj, nj);
    s.l = q.l;
    s.u = q.u;
  }

  // A solver that stopped early may have stopped far from feasibility: then the
  // request is treated as infeasible.
  static bool usable(const BallQP& q, const QpSolution& s) {
    if (s.status == QpStatus::Solved) return true;
    if (s.status != QpStatus::MaxIterations) return false;
    const KktResiduals r = kkt_residuals(q, s);
    const double scale = std::max(1.0, q.b.lpNorm<Eigen::Infinity>());
    return std::max(r.equality, r.inequality) <= 1e-6 * scale;  // balls: clamped later
  }

  // Solve p's exact QP, falling back to the relaxed one. Returns the QP status class.
  AllocationStatus solve(Problem& p, const ModelData& d, const Vector6d& wd, bool refining,
                         unsigned& gave_way) {
    const bool nlopt = config.solver == AllocationSolver::NloptSlsqp;
    gave_way = kNoConstraint;

    build(p, d, wd, false);
    const bool reuse = config.active_set_reuse == ActiveSetReuse::Always ||
                       (refining && config.active_set_reuse == ActiveSetReuse::Refinement);

    // Within one call, a request found infeasible stays so while the gimbals settle.
    if (refining && infeasible_this_call) return solve_relaxed(p, reuse && !nlopt, gave_way);

    // A QP close to the last one (refinement: geometry moved ~mm; next tick): first try the
    // last active set; the polish keeps its result only if it verifies as the optimum.
    if (reuse && !nlopt && p.proxqp.polish(p.qp, p.solution)) {
      ++result.polish_solves;
      x_qp.head(p.n) = p.solution.x;
      last_problem = &p.qp;
      last_solution = &p.solution;
      return AllocationStatus::Optimal;
    }
    if (nlopt) p.slsqp.solve(p.qp, p.solution);
    else p.proxqp.solve(p.qp, p.solution);
    result.qp_solves += p.solution.rounds;
    result.solver_iterations += p.solution.iterations;
    last_problem = &p.qp;
    last_solution = &p.solution;
    if (usable(p.qp, p.solution)) {
      x_qp.head(p.n) = p.solution.x;
      return p.solution.status == QpStatus::Solved ? AllocationStatus::Optimal
                                                   : AllocationStatus::MaxIterations;
    }

    // Infeasible (or failed): the best bounded solution of the relaxed QP.
    infeasible_this_call = true;
    return solve_relaxed(p, reuse && !nlopt, gave_way);
  }

  AllocationStatus solve_relaxed(Problem& p, bool reuse, unsigned& gave_way) {
    const double tol = 1e-6;
    build_slack(p);
    QpSolution& s = p.slack_solution;
    if (reuse && p.proxqp_slack.polish(p.slack, s)) {
      ++result.polish_solves;
    } else {
      if (config.solver == AllocationSolver::NloptSlsqp) p.slsqp_slack.solve(p.slack, s);
      else p.proxqp_slack.solve(p.slack, s);
      result.qp_solves += s.rounds;
      result.solver_iterations += s.iterations;
    }
    last_problem = &p.slack;
    last_solution = &p.slack_solution;
    if (usable(p.slack, s)) {
      x_qp.head(p.n) = s.x.head(p.n);
      if (s.x.segment<6>(p.n).lpNorm<Eigen::Infinity>() > tol) gave_way |= kWrenchEquality;
      if (s.x.tail(nj).lpNorm<Eigen::Infinity>() > tol) gave_way |= kTorqueBound;
    } else {
      // Nothing usable: no thrust, no contact force (bounded, never NaN).
      x_qp.head(p.n).setZero();
      gave_way |= kWrenchEquality | kTorqueBound;
    }
    return AllocationStatus::Infeasible;
  }

  // Eqs 27-28 on the inner rotors, scaled so the thrust bounds still hold.
  void add_altitude(const ModelData& d, double fz) {
    AllocationResult& r = result;
    r.altitude_wrench.setZero();
    r.altitude_scale = 1.0;
    if (fz == 0.0) return;
    const auto& inner = model->inner_rotors();
    const int ni = static_cast<int>(inner.size());
    if (ni == 0) {
      r.altitude_scale = 0.0;
      return;
    }
    for (int k = 0; k < ni; ++k) Q_inner.middleCols<3>(3 * k) = d.Q_link.middleCols<3>(3 * inner[k]);
    Vector6d dw = Vector6d::Zero();
    dw.head<3>() = d.R_WB.transpose().col(2) * fz;
    // Minimum-norm solution Q~^T (Q~ Q~^T)^-1 dw (Q~ has full row rank in practice;
    // the tiny damping keeps it finite otherwise).
    Eigen::Matrix<double, 6, 6> M;
    M.noalias() = Q_inner * Q_inner.transpose();
    M.diagonal().array() += 1e-12 * std::max(1.0, M.trace());
    const Vector6d mult = M.ldlt().solve(dw);
    df.noalias() = Q_inner.transpose() * mult;

    // Largest scale in [0, 1] keeping |f'_i + s df_i| <= lambda_bar_i.
    double scale = 1.0;
    for (int k = 0; k < ni; ++k) {
      const Eigen::Vector3d a = r.rotor_force.col(inner[k]);
      const Eigen::Vector3d v = df.segment<3>(3 * k);
      const double vv = v.squaredNorm(), lb = lambda_bar[inner[k]];
      if (vv == 0.0) continue;
      const double av = a.dot(v), c = std::min(0.0, a.squaredNorm() - lb * lb);
      const double s = (-av + std::sqrt(std::max(0.0, av * av - vv * c))) / vv;
      scale = std::min(scale, std::max(0.0, s));
    }
    for (int k = 0; k < ni; ++k) r.rotor_force.col(inner[k]) += scale * df.segment<3>(3 * k);
    r.altitude_wrench = scale * (Q_inner * df);
    r.altitude_scale = scale;
  }

  void check_inputs(const RobotState& state, const ModelData& d, const Vector6d& wd, double fz) const {
    model->check_state(state);
    if (d.Q_link.cols() != 3 * nr || d.J_rotor.rows() != 3 * nr || d.J_rotor.cols() != nj ||
        d.J_contact.rows() != 3 * nc || d.gravity_torque.size() != nj ||
        static_cast<int>(d.R_CL.size()) != nr)
      throw ModelError("Allocator.allocate: data does not match the model (use ModelData(model) and update)");
    for (int i = 0; i < 6; ++i)
      if (!std::isfinite(wd[i])) {
        refuse_input("Allocator.allocate: desired_wrench[", i, "] is not finite (", wd[i], ")");
      }
    if (!std::isfinite(fz) || fz < 0.0) {
      refuse_input("Allocator.allocate: altitude_force must be finite and >= 0 (eq 26 never pulls down), got ", fz);
    }
    if (fz != 0.0 && mask == 0)
      throw ModelError("Allocator.allocate: altitude_force is for the terrestrial mode (eqs 26-28)");
  }

  void allocate(const RobotState& state, const ModelData& in_data, const Vector6d& wd, double fz) {
    const auto t0 = std::chrono::steady_clock::now();
    check_inputs(state, in_data, wd, fz);
    AllocationResult& r = result;
    r.solver_iterations = 0;
    r.qp_solves = 0;
    r.polish_solves = 0;
    r.refinement_iterations = 0;
    r.refinement_converged = false;
    r.gave_way = kNoConstraint;
    r.saturated = kNoConstraint;
    infeasible_this_call = false;

    Problem& p = problem();
    const int nf = 3 * nr, ns = static_cast<int>(p.feet.size());
    if (!has_hold) {
      phi_hold = state.phi;
      theta_hold = state.theta;
      has_hold = true;
    }
    work_state = state;
    const ModelData* d = &in_data;
    AllocationStatus status = AllocationStatus::Optimal;
    unsigned gave_way = kNoConstraint;

    for (int it = 0;; ++it) {
      // The QP at the current angles, then the altitude term and the conversion.
      status = solve(p, *d, wd, it > 0, gave_way);
      r.rotor_force = Eigen::Map<const Eigen::Matrix3Xd>(x_qp.data(), 3, nr);
      add_altitude(*d, fz);
      for (int i = 0; i < nr; ++i) {
        // Bounds are hard: clamp what a stopped solver left outside (reported below).
        const double lam = r.rotor_force.col(i).norm();
        if (lam > lambda_bar[i]) {
          r.rotor_force.col(i) *= lambda_bar[i] / lam;
          if (lam > lambda_bar[i] * (1.0 + 1e-7)) gave_way |= kWrenchEquality;  // beyond solver tolerance
        }
        const VectoringCommand c = vectoring_from_force(r.rotor_force.col(i), phi_hold[i], theta_hold[i],
                                                        config.vectoring);
        r.lambda[i] = c.lambda;
        r.phi[i] = c.phi;
        r.theta[i] = c.theta;
        r.angle_hold[i] = static_cast<int>(c.held);
      }

      // Offset refinement: the model at the commanded angles; stop when p_i settles.
      work_state.phi = r.phi;
      work_state.theta = r.theta;
      ModelData& next = data[it % 2];
      update(*model, work_state, next);
      const double move = (next.rotor_position - d->rotor_position).colwise().norm().maxCoeff();
      d = &next;
      if (move < config.refinement_tolerance) {
        r.refinement_converged = true;
        break;
      }
      if (it >= config.refinement_iterations) break;
      ++r.refinement_iterations;
    }

    // Outputs at the commanded angles: contact forces, eq 18, the residual.
    r.contact_force.setZero();
    for (int s = 0; s < ns; ++s) r.contact_force.col(p.feet[s]) = x_qp.segment<3>(nf + 3 * s);
    const Eigen::Matrix3d R_CW = d->R_WB.transpose();
    r.joint_torque = motion_torque - d->gravity_torque;
    Vector6d w = Vector6d::Zero();
    for (int i = 0; i < nr; ++i) {
      const Eigen::Vector3d f_C = d->R_CL[i] * r.rotor_force.col(i);
      r.joint_torque.noalias() -= d->J_rotor.middleRows<3>(3 * i).transpose() * f_C;
      w.noalias() += d->Q_link.middleCols<3>(3 * i) * r.rotor_force.col(i);
    }
    for (int s = 0; s < ns; ++s) {
      const int c = p.feet[s];
      const Eigen::Vector3d f_C = R_CW * r.contact_force.col(c);
      r.joint_torque.noalias() -= d->J_contact.middleRows<3>(3 * c).transpose() * f_C;
      w.head<3>() += f_C;
      w.tail<3>() += d->contact_position.col(c).cross(f_C);
    }
    r.residual = wd + r.altitude_wrench - w;

    // Objective and the checks of the bounds.
    const auto fprime = x_qp.head(nf);
    r.objective = config.w1 * fprime.squaredNorm() + config.w2 * r.joint_torque.squaredNorm() +
                  config.contact_weight * x_qp.segment(nf, 3 * ns).squaredNorm();
    r.thrust_violation = (r.lambda - lambda_bar).maxCoeff();
    r.torque_violation = nj > 0 ? (r.joint_torque.cwiseAbs() - tau_bar).maxCoeff() : 0.0;
    const double tol = 1e-6;
    if ((r.lambda.array() >= lambda_bar.array() * (1.0 - tol)).any()) r.saturated |= kThrustBound;
    if (nj > 0 && (r.joint_torque.cwiseAbs().array() >= tau_bar.array() - tol).any())
      r.saturated |= kTorqueBound;
    r.status = status;
    r.gave_way = gave_way;
    if (status == AllocationStatus::Optimal && gave_way != kNoConstraint)
      r.status = AllocationStatus::MaxIterations;

    phi_hold = r.phi;
    theta_hold = r.theta;
    r.solve_time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  }

  void reset() {
    for (auto& [mask_, p] : problems) {
      p.proxqp.reset();
      p.proxqp_slack.reset();
      p.slsqp.reset();
      p.slsqp_slack.reset();
    }
    has_hold = false;
  }
};

Allocator::Allocator(const RobotModel& model, AllocationConfig config)
    : impl_(std::make_unique<Impl>(model, config)) {}
Allocator::~Allocator() = default;
Allocator::Allocator(Allocator&&) noexcept = default;
Allocator& Allocator::operator=(Allocator&&) noexcept = default;

const RobotModel& Allocator::model() const { return *impl_->model; }
const AllocationConfig& Allocator::config() const { return impl_->config; }

void Allocator::set_config(const AllocationConfig& config) {
  config.check("AllocationConfig.");
  Impl& w = *impl_;
  w.config = config;
  w.apply_limits();
  w.problems.clear();
  w.last_problem = nullptr;
  w.last_solution = nullptr;
  w.has_hold = false;
}

void Allocator::set_aerial() {
  impl_->stance.assign(impl_->nc, false);
  impl_->mask = 0;
}

void Allocator::set_terrestrial(const std::vector<bool>& stance) {
  Impl& w = *impl_;
  if (static_cast<int>(stance.size()) != w.nc) {
    refuse_input("Allocator.set_terrestrial: stance has ", stance.size(), " entries, expected N_c = ", w.nc);
  }
  if (w.nc > 31) throw ModelError("Allocator.set_terrestrial: at most 31 feet");
  w.stance = stance;
  w.mask = 0;
  for (int c = 0; c < w.nc; ++c)
    if (stance[c]) w.mask |= 1u << c;
  // A terrestrial mode without any stance foot is the aerial problem; keep the flag.
  w.mask |= 1u << 31;
}

AllocationMode Allocator::mode() const {
  return impl_->mask == 0 ? AllocationMode::Aerial : AllocationMode::Terrestrial;
}
const std::vector<bool>& Allocator::stance() const { return impl_->stance; }

void Allocator::set_contact_normal_limit(const Eigen::VectorXd& max_normal) {
  Impl& w = *impl_;
  if (max_normal.size() != w.nc) {
    refuse_input("Allocator.set_contact_normal_limit: max_normal has ", max_normal.size(),
                 " entries, expected N_c = ", w.nc);
  }
  for (int c = 0; c < w.nc; ++c)
    if (std::isnan(max_normal[c]) || max_normal[c] < 0.0) {
      refuse_input("Allocator.set_contact_normal_limit: max_normal[", c, "] must be >= 0 (+inf: none), got ",
                   max_normal[c]);
    }
  w.normal_limit = max_normal;
}

void Allocator::set_contact_normals(const Eigen::Matrix3Xd& normals) {
  Impl& w = *impl_;
  if (normals.cols() != w.nc) {
    refuse_input("Allocator.set_contact_normals: normals has ", normals.cols(), " columns, expected N_c = ", w.nc);
  }
  for (int c = 0; c < w.nc; ++c)
    if (!normals.col(c).allFinite() || normals(2, c) <= 0.0 || normals.col(c).norm() < 1e-9) {
      refuse_input("Allocator.set_contact_normals: normal ", c, " must be finite with a positive z (the ground ",
                   "pushes up), got [", normals.col(c).transpose(), "]");
    }
  for (int c = 0; c < w.nc; ++c) w.contact_axes[c] = spidar::contact_axes(normals.col(c));
}

const Eigen::Matrix3d& Allocator::contact_axes(int foot) const {
  if (foot < 0 || foot >= impl_->nc) {
    refuse_input("Allocator.contact_axes: foot ", foot, " out of range [0, ", impl_->nc, ")");
  }
  return impl_->contact_axes[foot];
}

Eigen::Matrix3d contact_axes(const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = normal.normalized();
  if (n == Eigen::Vector3d::UnitZ()) return Eigen::Matrix3d::Identity();  // the floor: W's axes exactly
  // t1: W's x projected onto the ground (its y where the ground faces along x), t2 = n x t1.
  const Eigen::Vector3d e = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = (e - e.dot(n) * n).normalized();
  Eigen::Matrix3d E;
  E.row(0) = t1.transpose();
  E.row(1) = n.cross(t1).transpose();
  E.row(2) = n.transpose();
  return E;
}

void Allocator::set_joint_motion_torque(const Eigen::VectorXd& tau) {
  Impl& w = *impl_;
  if (tau.size() != w.nj) {
    refuse_input("Allocator.set_joint_motion_torque: tau has ", tau.size(), " entries, expected N_J = ", w.nj);
  }
  for (int j = 0; j < w.nj; ++j)
    if (!std::isfinite(tau[j])) {
      refuse_input("Allocator.set_joint_motion_torque: tau[", j, "] is not finite (", tau[j], ")");
    }
  w.motion_torque = tau;
}

const AllocationResult& Allocator::allocate(const RobotState& state, const ModelData& data,
                                            const Vector6d& desired_wrench, double altitude_force) {
  impl_->allocate(state, data, desired_wrench, altitude_force);
  return impl_->result;
}

const AllocationResult& Allocator::allocate(const RobotState& state, const Vector6d& desired_wrench,
                                            double altitude_force) {
  Impl& w = *impl_;
  // data[1] is free at entry: the refinement writes data[0] first.
  update(*w.model, state, w.data[1]);
  w.allocate(state, w.data[1], desired_wrench, altitude_force);
  return w.result;
}

const AllocationResult& Allocator::result() const { return impl_->result; }
void Allocator::reset() { impl_->reset(); }

const BallQP& Allocator::last_problem() const {
  return impl_->last_problem ? *impl_->last_problem : impl_->empty_qp;
}
BallQP Allocator::last_subproblem() const {
  const Impl& w = *impl_;
  if (!w.last_problem || w.config.solver != AllocationSolver::ProxQP) return w.empty_qp;
  for (const auto& [mask, p] : w.problems) {
    if (w.last_problem == &p.qp) return p.proxqp.last_subproblem();
    if (w.last_problem == &p.slack) return p.proxqp_slack.last_subproblem();
  }
  return w.empty_qp;
}
const QpSolution& Allocator::last_solution() const {
  return impl_->last_solution ? *impl_->last_solution : impl_->empty_solution;
}

}  // namespace spidar
