// SlsqpBallSolver: NLopt LD_SLSQP on the exact problem (the reference solver).
#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "spidar/allocation/ball_qp.hpp"

namespace spidar {
namespace {

struct SlsqpProblem {
  const BallQP* qp = nullptr;
  std::vector<int> upper_rows, lower_rows;  // rows of C with a finite bound
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  const BallQP& qp = *static_cast<SlsqpProblem*>(data)->qp;
  Eigen::Map<const Eigen::VectorXd> xv(x, n);
  const Eigen::VectorXd Hx = qp.H * xv;
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = Hx + qp.g;
  return 0.5 * xv.dot(Hx) + qp.g.dot(xv);
}

// A x - b = 0; grad is m x n row-major.
void equalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const BallQP& qp = *static_cast<SlsqpProblem*>(data)->qp;
  Eigen::Map<const Eigen::VectorXd> xv(x, n);
  Eigen::Map<Eigen::VectorXd>(result, m) = qp.A * xv - qp.b;
  if (grad)
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) = qp.A;
}

// C x - u <= 0, l - C x <= 0, (|x_k|^2 - r_k^2) / (2 r_k) <= 0 (units of x).
void inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const SlsqpProblem& p = *static_cast<SlsqpProblem*>(data);
  const BallQP& qp = *p.qp;
  Eigen::Map<const Eigen::VectorXd> xv(x, n);
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> G(grad, grad ? m : 0,
                                                                                       grad ? n : 0);
  if (grad) G.setZero();
  unsigned i = 0;
  for (int r : p.upper_rows) {
    result[i] = qp.C.row(r).dot(xv) - qp.u[r];
    if (grad) G.row(i) = qp.C.row(r);
    ++i;
  }
  for (int r : p.lower_rows) {
    result[i] = qp.l[r] - qp.C.row(r).dot(xv);
    if (grad) G.row(i) = -qp.C.row(r);
    ++i;
  }
  for (int k = 0; k < qp.num_balls(); ++k) {
    const double rk = qp.ball_radius[k];
    const Eigen::Vector3d xk = xv.segment<3>(3 * k);
    result[i] = (xk.squaredNorm() - rk * rk) / (2.0 * rk);
    if (grad) G.block<1, 3>(i, 3 * k) = xk.transpose() / rk;
    ++i;
  }
}

}  // namespace

struct SlsqpBallSolver::Impl {
  QpSettings settings;
  std::vector<double> x;     // previous solution (warm start)
  bool warm = false;
  SlsqpProblem problem;
  std::vector<double> tol_eq, tol_in;
};

SlsqpBallSolver::SlsqpBallSolver(QpSettings settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
}
SlsqpBallSolver::~SlsqpBallSolver() = default;
SlsqpBallSolver::SlsqpBallSolver(SlsqpBallSolver&&) noexcept = default;
SlsqpBallSolver& SlsqpBallSolver::operator=(SlsqpBallSolver&&) noexcept = default;
QpSettings& SlsqpBallSolver::settings() { return impl_->settings; }
void SlsqpBallSolver::reset() { impl_->warm = false; }

void SlsqpBallSolver::solve(const BallQP& qp, QpSolution& out) {
  Impl& w = *impl_;
  const int n = qp.dim();
  if (static_cast<int>(w.x.size()) != n) {
    w.x.assign(n, 0.0);
    w.warm = false;
  }
  if (!w.settings.warm_start || !w.warm) std::fill(w.x.begin(), w.x.end(), 0.0);

  SlsqpProblem& p = w.problem;
  p.qp = &qp;
  p.upper_rows.clear();
  p.lower_rows.clear();
  for (int r = 0; r < qp.num_in(); ++r) {
    if (std::isfinite(qp.u[r])) p.upper_rows.push_back(r);
    if (std::isfinite(qp.l[r])) p.lower_rows.push_back(r);
  }
  const unsigned m_in = static_cast<unsigned>(p.upper_rows.size() + p.lower_rows.size() + qp.num_balls());
  w.tol_eq.assign(qp.num_eq(), w.settings.tolerance);
  w.tol_in.assign(m_in, w.settings.tolerance);

  nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
  nlopt_set_min_objective(opt, objective, &p);
  if (qp.num_eq() > 0)
    nlopt_add_equality_mconstraint(opt, static_cast<unsigned>(qp.num_eq()), equalities, &p, w.tol_eq.data());
  if (m_in > 0) nlopt_add_inequality_mconstraint(opt, m_in, inequalities, &p, w.tol_in.data());
  nlopt_set_ftol_rel(opt, 1e-14);
  nlopt_set_xtol_rel(opt, w.settings.tolerance);
  nlopt_set_maxeval(opt, std::max(1, w.settings.max_iterations));

  double f = 0.0;
  const nlopt_result rc = nlopt_optimize(opt, w.x.data(), &f);
  const int evaluations = nlopt_get_numevals(opt);
  nlopt_destroy(opt);

  out.x = Eigen::Map<const Eigen::VectorXd>(w.x.data(), n);
  out.y.setZero(qp.num_eq());
  out.z.setZero(qp.num_in());
  out.ball_multiplier.setZero(qp.num_balls());
  out.iterations = evaluations;
  out.rounds = 1;
  out.max_ball_violation = 0.0;
  for (int k = 0; k < qp.num_balls(); ++k)
    out.max_ball_violation =
        std::max(k == 0 ? -kInfinity : out.max_ball_violation, out.x.segment<3>(3 * k).norm() - qp.ball_radius[k]);
  const bool finite = out.x.allFinite();
  if (!finite) out.status = QpStatus::Failed;
  else if (rc == NLOPT_MAXEVAL_REACHED) out.status = QpStatus::MaxIterations;
  else if (rc > 0 || rc == NLOPT_ROUNDOFF_LIMITED) out.status = QpStatus::Solved;
  else out.status = QpStatus::Failed;
  // SLSQP may stop on round-off away from a feasible point: call that infeasible.
  if (finite && out.status != QpStatus::MaxIterations) {
    const KktResiduals r = kkt_residuals(qp, out);
    const double scale = std::max(1.0, qp.b.size() ? qp.b.lpNorm<Eigen::Infinity>() : 0.0);
    if (std::max({r.equality, r.inequality, r.ball}) > 1e-6 * scale) out.status = QpStatus::Infeasible;
  }
  w.warm = finite;
  if (!finite) std::fill(w.x.begin(), w.x.end(), 0.0);
}

}  // namespace spidar
