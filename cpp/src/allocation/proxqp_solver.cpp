// ProxqpBallSolver: SQP on the ball constraints, each subproblem a dense ProxQP solve,
// plus the active-set polish used by the offset refinement.
// The only translation unit that includes proxsuite (header-only, no vectorisation).
#include <proxsuite/proxqp/dense/dense.hpp>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <optional>

#include "spidar/allocation/ball_qp.hpp"

namespace spidar {
namespace px = proxsuite::proxqp;

// Half-size of the cube around each ball, in radii: an outer bound that keeps the first
// linearisation rounds bounded; larger than 1 so that no face coincides with a tangent
// plane (parallel active constraints confuse ProxQP's infeasibility detection).
constexpr double kCube = 1.2;

struct ProxqpBallSolver::Impl {
  QpSettings settings;
  std::optional<px::dense::QP<double>> qp;  // (n, n_eq, n_in + num_balls), box constraints on
  std::optional<px::dense::QP<double>> qp_free;  // (n, n_eq, n_in): the balls left out
  int n = -1, n_eq = -1, n_in = -1, nb = -1;
  bool warm = false;         // qp holds a solution of a previous subproblem
  bool warm_free = false;    // qp_free likewise
  bool near_bound = true;    // some ball was near its bound last time: linearise them
  bool have_active = false;  // z_sub holds the multipliers of the last subproblem solution
  bool polished_last = false;  // the last solution came from polish(): warm-start ProxQP from it
  Eigen::VectorXd x_last, y_last;

  // The linearised subproblem: rows of C are [original; one plane per ball], plus the
  // cube |x_kj| <= r_k on the ball variables as ProxQP box constraints.
  BallQP sub;
  Eigen::VectorXd l_box, u_box;
  Eigen::Matrix3Xd normal;  // plane normal per ball (unit); zero column: no plane yet
  Eigen::VectorXd nu;       // curvature multiplier per ball
  Eigen::VectorXd z_sub;    // multipliers of the last subproblem: n_in + nb rows, then n box

  // Polish workspaces (sized once).
  Eigen::MatrixXd Hf, M, W, S;
  Eigen::VectorXd d, h, lambda, Mx;
  Eigen::VectorXi row_of;   // active constraint k: index into z_sub
  Eigen::VectorXd sign_of;  // +1: held at the upper bound, -1: at the lower

  void resize(const BallQP& in) {
    n = in.dim();
    n_eq = in.num_eq();
    n_in = in.num_in();
    nb = in.num_balls();
    const int m = n_in + nb, mmax = n_eq + m + n;
    qp.emplace(n, n_eq, m, true);
    qp_free.emplace(n, n_eq, n_in, false);
    l_box.setConstant(n, -kInfinity);
    u_box.setConstant(n, kInfinity);
    sub.H.resize(n, n);
    sub.g.resize(n);
    sub.A.resize(n_eq, n);
    sub.b.resize(n_eq);
    sub.C.setZero(m, n);
    sub.l.setConstant(m, -kInfinity);
    sub.u.setConstant(m, kInfinity);
    sub.ball_radius.resize(0);
    normal.setZero(3, nb);
    nu.setZero(nb);
    z_sub.setZero(m + n);
    x_last.setZero(n);
    y_last.setZero(n_eq);
    Hf.resize(n, n);
    M.resize(mmax, n);
    W.resize(n, mmax);
    S.resize(mmax, mmax);
    d.resize(mmax);
    h.resize(n);
    lambda.resize(mmax);
    Mx.resize(m);
    row_of.resize(mmax);
    sign_of.resize(mmax);
    warm = false;
    warm_free = false;
    near_bound = true;
    have_active = false;
    polished_last = false;
  }

  void configure(px::dense::QP<double>& q, px::InitialGuessStatus guess) {
    auto& s = q.settings;
    s.eps_abs = settings.tolerance;
    s.eps_rel = 0.0;
    s.max_iter = settings.max_iterations;
    s.verbose = false;
    s.compute_timings = false;
    s.initial_guess = guess;
    s.default_mu_eq = settings.mu_eq;
    s.default_mu_in = settings.mu_in;
    // ProxQP's certificate test can fire on feasible but degenerate problems.
    s.eps_primal_inf = settings.detect_infeasibility ? 1e-4 : 1e-300;
    s.eps_dual_inf = settings.detect_infeasibility ? 1e-4 : 1e-300;
  }

  // The parts of the subproblem that only depend on `in`.
  void copy_linear_part(const BallQP& in) {
    sub.g = in.g;
    sub.A = in.A;
    sub.b = in.b;
    sub.C.topRows(n_in) = in.C;
    sub.l.head(n_in) = in.l;
    sub.u.head(n_in) = in.u;
    sub.constant = in.constant;
    for (int k = 0; k < nb; ++k) {
      l_box.segment<3>(3 * k).setConstant(-kCube * in.ball_radius[k]);
      u_box.segment<3>(3 * k).setConstant(kCube * in.ball_radius[k]);
    }
  }

  // H plus the curvature nu_k / r_k (I - n n^T) of each linearised ball; one tangent plane
  // n_k^T x_k <= r_k per ball (none before a ball first comes near its bound).
  void linearise(const BallQP& in) {
    sub.H = in.H;
    for (int k = 0; k < nb; ++k) {
      const int row = n_in + k;
      sub.C.row(row).setZero();
      const Eigen::Vector3d nk = normal.col(k);
      if (nk.squaredNorm() == 0.0) {
        sub.u[row] = kInfinity;
        continue;
      }
      const double r = in.ball_radius[k];
      sub.C.block<1, 3>(row, 3 * k) = nk.transpose();
      sub.u[row] = r;
      if (nu[k] > 0.0)
        sub.H.block<3, 3>(3 * k, 3 * k) += (nu[k] / r) * (Eigen::Matrix3d::Identity() - nk * nk.transpose());
    }
  }

  // Exact-problem checks on the subproblem solution (x, z_sub). The reaction on ball k
  // (cube faces, plane, curvature term) must be nu_k x_k/|x_k| with nu_k >= 0: the KKT
  // conditions of |x_k| <= r_k. Re-linearises the balls near their bound. True: converged.
  bool check_balls(const BallQP& in, QpSolution& out) {
    bool converged = true;
    out.max_ball_violation = nb > 0 ? -kInfinity : 0.0;
    for (int k = 0; k < nb; ++k) {
      const Eigen::Vector3d xk = out.x.segment<3>(3 * k);
      const double r = in.ball_radius[k];
      const double norm = xk.norm();
      const double violation = norm - r;
      out.max_ball_violation = std::max(out.max_ball_violation, violation);
      const Eigen::Vector3d nk = normal.col(k);
      Eigen::Vector3d reaction = z_sub.segment<3>(n_in + nb + 3 * k);
      if (nk.squaredNorm() > 0.0) {
        reaction += z_sub[n_in + k] * nk;
        reaction += (nu[k] / r) * (xk - nk * nk.dot(xk));
      }
      double nu_k = 0.0, residual = reaction.lpNorm<Eigen::Infinity>();
      if (norm > 0.0) {
        const Eigen::Vector3d dir = xk / norm;
        nu_k = std::max(0.0, dir.dot(reaction));
        residual = (reaction - nu_k * dir).lpNorm<Eigen::Infinity>();
      }
      out.ball_multiplier[k] = nu_k;
      if (violation > settings.ball_tolerance * std::max(1.0, r) ||
          residual > settings.kkt_tolerance * std::max(1.0, nu_k))
        converged = false;

      // Re-linearise at or beyond the bound, for the next round or the next call.
      if (norm > 1e-6 * std::max(1.0, r) && (norm > r * (1.0 - 1e-3) || nu_k > 0.0)) {
        normal.col(k) = xk / norm;
        nu[k] = nu_k;
      } else {
        nu[k] = 0.0;
      }
    }
    return converged;
  }

  void size_solution(QpSolution& out) const {
    out.x.resize(n);
    out.y.resize(n_eq);
    out.z.resize(n_in);
    out.ball_multiplier.resize(nb);
  }
};

ProxqpBallSolver::ProxqpBallSolver(QpSettings settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
}
ProxqpBallSolver::~ProxqpBallSolver() = default;
ProxqpBallSolver::ProxqpBallSolver(ProxqpBallSolver&&) noexcept = default;
ProxqpBallSolver& ProxqpBallSolver::operator=(ProxqpBallSolver&&) noexcept = default;

QpSettings& ProxqpBallSolver::settings() { return impl_->settings; }

BallQP ProxqpBallSolver::last_subproblem() const {
  const Impl& w = *impl_;
  BallQP q = w.sub;
  if (w.nb <= 0) return q;
  // The cube |x_kj| <= r_k (ProxQP box constraints) as explicit rows after the planes.
  const int m = static_cast<int>(q.C.rows()), nbox = 3 * w.nb;
  q.C.conservativeResize(m + nbox, Eigen::NoChange);
  q.C.bottomRows(nbox).setZero();
  q.l.conservativeResize(m + nbox);
  q.u.conservativeResize(m + nbox);
  for (int j = 0; j < nbox; ++j) {
    q.C(m + j, j) = 1.0;
    q.l[m + j] = w.l_box[j];
    q.u[m + j] = w.u_box[j];
  }
  return q;
}

void ProxqpBallSolver::reset() {
  Impl& w = *impl_;
  w.warm = false;
  w.warm_free = false;
  w.near_bound = true;
  w.polished_last = false;
  w.have_active = false;
  if (w.nb > 0) {
    w.normal.setZero();
    w.nu.setZero();
  }
}

void ProxqpBallSolver::solve(const BallQP& in, QpSolution& out) {
  Impl& w = *impl_;
  if (in.dim() != w.n || in.num_eq() != w.n_eq || in.num_in() != w.n_in || in.num_balls() != w.nb)
    w.resize(in);
  if (!w.settings.warm_start) reset();
  const int n_in = w.n_in;
  w.size_solution(out);
  out.iterations = 0;
  out.rounds = 0;
  out.status = QpStatus::Failed;
  w.copy_linear_part(in);

  // Far from every thrust bound (the usual case): the QP without the balls; its solution
  // is the exact one if every ball holds. Otherwise, and near a bound, the SQP rounds.
  if (!w.near_bound && w.nb > 0) {
    auto& q = *w.qp_free;
    if (!w.warm_free) {
      w.configure(q, px::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS);
      q.init(in.H, in.g, in.A, in.b, in.C, in.l, in.u, true);
      q.solve();
    } else if (w.polished_last) {
      // Start from the polished solution (written into the results ProxQP warm-starts from).
      w.configure(q, px::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT);
      q.update(in.H, in.g, in.A, in.b, in.C, in.l, in.u, false);
      q.results.x = w.x_last;
      q.results.y = w.y_last;
      q.results.z = w.z_sub.head(n_in);
      q.solve();
    } else {
      w.configure(q, px::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT);
      q.update(in.H, in.g, in.A, in.b, in.C, in.l, in.u, false);
      q.solve();
    }
    w.polished_last = false;
    ++out.rounds;
    out.iterations += static_cast<int>(q.results.info.iter);
    const bool finite = q.results.x.allFinite() && q.results.y.allFinite() && q.results.z.allFinite();
    w.warm_free = finite;
    if (finite && q.results.info.status == px::QPSolverOutput::PROXQP_SOLVED) {
      double worst = 0.0;  // largest |x_k| / r_k
      for (int k = 0; k < w.nb; ++k)
        worst = std::max(worst, q.results.x.segment<3>(3 * k).norm() / in.ball_radius[k]);
      if (worst <= 1.0) {
        out.x = q.results.x;
        out.y = q.results.y;
        out.z = q.results.z;
        out.ball_multiplier.setZero();
        out.max_ball_violation = -kInfinity;
        for (int k = 0; k < w.nb; ++k)
          out.max_ball_violation =
              std::max(out.max_ball_violation, out.x.segment<3>(3 * k).norm() - in.ball_radius[k]);
        out.status = QpStatus::Solved;
        w.z_sub.setZero();
        w.z_sub.head(n_in) = q.results.z;
        w.nu.setZero();
        w.linearise(in);  // sub = the problem solved (planes, if any, are inactive)
        w.have_active = true;
        w.near_bound = worst > 0.9;
        return;
      }
    }
    // A ball is violated (or the free QP failed): linearise the balls from here on.
    w.near_bound = true;
  }

  const auto& results = w.qp->results;
  const int rounds = std::max(1, w.settings.max_rounds);
  for (int round = 0; round < rounds; ++round) {
    w.linearise(in);

    // Warm start from the previous subproblem (the same object, updated in place).
    if (!w.warm) {
      w.configure(*w.qp, px::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS);
      w.qp->init(w.sub.H, w.sub.g, w.sub.A, w.sub.b, w.sub.C, w.sub.l, w.sub.u, w.l_box, w.u_box, true);
      w.qp->solve();
    } else if (w.polished_last) {
      w.configure(*w.qp, px::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT);
      w.qp->update(w.sub.H, w.sub.g, w.sub.A, w.sub.b, w.sub.C, w.sub.l, w.sub.u, w.l_box, w.u_box, false);
      w.qp->results.x = w.x_last;
      w.qp->results.y = w.y_last;
      w.qp->results.z = w.z_sub;
      w.qp->solve();
    } else {
      w.configure(*w.qp, px::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT);
      w.qp->update(w.sub.H, w.sub.g, w.sub.A, w.sub.b, w.sub.C, w.sub.l, w.sub.u, w.l_box, w.u_box, false);
      w.qp->solve();
    }
    w.polished_last = false;
    ++out.rounds;
    out.iterations += static_cast<int>(results.info.iter);

    switch (results.info.status) {
      case px::QPSolverOutput::PROXQP_SOLVED: out.status = QpStatus::Solved; break;
      case px::QPSolverOutput::PROXQP_MAX_ITER_REACHED: out.status = QpStatus::MaxIterations; break;
      case px::QPSolverOutput::PROXQP_PRIMAL_INFEASIBLE: out.status = QpStatus::Infeasible; break;
      default: out.status = QpStatus::Failed; break;
    }
    const bool finite = results.x.allFinite() && results.y.allFinite() && results.z.allFinite();
    if (!finite) out.status = QpStatus::Failed;
    out.x = results.x;
    out.y = results.y;
    out.z = results.z.head(n_in);
    // A failed subproblem leaves nothing to warm-start from.
    w.warm = finite && out.status != QpStatus::Failed;
    w.have_active = out.status == QpStatus::Solved;
    if (out.status != QpStatus::Solved) {
      if (!w.warm) reset();
      break;
    }
    w.z_sub = results.z;
    if (w.check_balls(in, out)) {
      // Leave the linearisation when every ball is well inside its bound.
      double worst = 0.0;
      for (int k = 0; k < w.nb; ++k) worst = std::max(worst, out.x.segment<3>(3 * k).norm() / in.ball_radius[k]);
      w.near_bound = worst > 0.8;
      break;
    }
    if (round + 1 == rounds) out.status = QpStatus::MaxIterations;
  }
}

bool ProxqpBallSolver::polish(const BallQP& in, QpSolution& out) {
  Impl& w = *impl_;
  if (!w.have_active || in.dim() != w.n || in.num_eq() != w.n_eq || in.num_in() != w.n_in ||
      in.num_balls() != w.nb)
    return false;
  const int n = w.n, n_eq = w.n_eq, n_in = w.n_in, nb = w.nb, m = n_in + nb;
  w.copy_linear_part(in);
  w.linearise(in);

  // Active set of the last solution: the equalities, the rows and cube faces with a
  // nonzero multiplier (ProxQP leaves ~1e-30 on inactive ones), each held at the bound
  // its multiplier's sign names.
  const double z_active = w.settings.tolerance * std::max(1.0, w.z_sub.lpNorm<Eigen::Infinity>());
  int na = 0;
  w.M.topRows(n_eq) = w.sub.A;
  w.d.head(n_eq) = w.sub.b;
  na = n_eq;
  for (int i = 0; i < m; ++i) {
    const double zi = w.z_sub[i];
    if (std::abs(zi) <= z_active) continue;
    const double bound = zi > 0.0 ? w.sub.u[i] : w.sub.l[i];
    if (!std::isfinite(bound)) return false;
    w.M.row(na) = w.sub.C.row(i);
    w.d[na] = bound;
    w.row_of[na] = i;
    w.sign_of[na] = zi > 0.0 ? 1.0 : -1.0;
    ++na;
  }
  for (int j = 0; j < n; ++j) {
    const double zj = w.z_sub[m + j];
    if (std::abs(zj) <= z_active) continue;
    const double bound = zj > 0.0 ? w.u_box[j] : w.l_box[j];
    if (!std::isfinite(bound)) return false;
    w.M.row(na).setZero();
    w.M(na, j) = 1.0;
    w.d[na] = bound;
    w.row_of[na] = m + j;
    w.sign_of[na] = zj > 0.0 ? 1.0 : -1.0;
    ++na;
  }
  if (na > n) return false;

  // KKT of the equality-constrained QP by the Schur complement:
  //   H x + M^T lambda = -g,  M x = d  ->  (M H^-1 M^T) lambda = -(d + M H^-1 g).
  w.Hf = w.sub.H;
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt_H(w.Hf);
  if (llt_H.info() != Eigen::Success) return false;
  auto M = w.M.topRows(na);
  auto W = w.W.leftCols(na);
  W = M.transpose();
  llt_H.solveInPlace(W);
  w.h = w.sub.g;
  llt_H.solveInPlace(w.h);
  auto S = w.S.topLeftCorner(na, na);
  S.noalias() = M * W;
  auto lambda = w.lambda.head(na);
  lambda = -w.d.head(na);
  lambda.noalias() -= M * w.h;
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt_S(S);
  if (llt_S.info() != Eigen::Success) return false;  // degenerate active set
  llt_S.solveInPlace(lambda);
  out.x.resize(n);
  out.x = -w.h;
  out.x.noalias() -= W * lambda;
  if (!out.x.allFinite() || !lambda.allFinite()) return false;

  // Verify: multiplier signs of the active set, every other bound satisfied.
  const double tol = 10.0 * w.settings.tolerance;
  const double dual_tol = tol * std::max(1.0, lambda.lpNorm<Eigen::Infinity>());
  for (int k = n_eq; k < na; ++k)
    if (w.sign_of[k] * lambda[k] < -dual_tol) return false;
  w.Mx.noalias() = w.sub.C * out.x;
  for (int i = 0; i < m; ++i)
    if (w.Mx[i] > w.sub.u[i] + tol || w.Mx[i] < w.sub.l[i] - tol) return false;
  for (int j = 0; j < n; ++j)
    if (out.x[j] > w.u_box[j] + tol || out.x[j] < w.l_box[j] - tol) return false;
  w.z_sub.setZero();
  for (int k = n_eq; k < na; ++k) w.z_sub[w.row_of[k]] = lambda[k];

  // The linearised subproblem is solved exactly; the balls must hold as well.
  w.size_solution(out);
  out.y = lambda.head(n_eq);
  out.z = w.z_sub.head(n_in);
  out.iterations = 0;
  out.rounds = 1;
  if (!w.check_balls(in, out)) {
    w.have_active = false;
    return false;
  }
  out.status = QpStatus::Solved;
  w.x_last = out.x;
  w.y_last = out.y;
  w.polished_last = true;
  return true;
}

}  // namespace spidar
