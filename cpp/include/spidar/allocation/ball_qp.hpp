// The convex problem behind the wrench allocation, and the two solvers for it.
//
//   min  1/2 x^T H x + g^T x + constant
//   s.t. A x = b,   l <= C x <= u,   |x[3k : 3k+3]| <= r_k   for k < num_balls
//
// The balls are the thrust bounds |f'_i| <= lambda_bar of eq 19 (second-order cones on the
// first 3 num_balls variables); everything else is linear.
//
// Solvers
// - ProxqpBallSolver: ProxQP (proxsuite, dense backend, warm-started) on the QP without
//   the balls while every |x_k| stays below 0.9 r_k (its solution is then the exact one:
//   checked after every solve). Near a bound, SQP on the exact constraint |x_k| - r_k <= 0:
//   each ball becomes the cube |x_kj| <= 1.2 r_k plus one tangent plane n_k^T x_k <= r_k
//   (outer approximations: they never cut off a feasible point), and the ball's curvature
//   nu_k / r_k (I - n_k n_k^T) is added to H (nu_k: the ball's multiplier of the previous
//   round). Rounds repeat until every |x_k| <= r_k (to ball_tolerance) and the ball's
//   reaction is nu_k x_k/|x_k| with nu_k >= 0 (the exact KKT conditions, to kkt_tolerance);
//   convergence is quadratic, and planes and multipliers carry over to the next call.
//   polish() re-solves a slightly changed problem on the last active set by one KKT
//   solve, accepted only when it verifies as the exact optimum.
// - SlsqpBallSolver: NLopt LD_SLSQP with analytic gradients and the exact constraints
//   |x_k|^2 <= r_k^2; the reference and the nonlinear option.
// Both keep their workspaces between calls; only a change of dimensions allocates.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>

namespace spidar {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct BallQP {
  Eigen::MatrixXd H;             ///< n x n, symmetric positive semi-definite
  Eigen::VectorXd g;             ///< n
  Eigen::MatrixXd A;             ///< n_eq x n
  Eigen::VectorXd b;             ///< n_eq
  Eigen::MatrixXd C;             ///< n_in x n
  Eigen::VectorXd l, u;          ///< n_in, +-kInfinity where unbounded
  Eigen::VectorXd ball_radius;   ///< num_balls: ball k bounds x.segment<3>(3k)
  double constant = 0.0;         ///< added to the objective value

  int dim() const { return static_cast<int>(g.size()); }
  int num_eq() const { return static_cast<int>(b.size()); }
  int num_in() const { return static_cast<int>(l.size()); }
  int num_balls() const { return static_cast<int>(ball_radius.size()); }
  /// Sizes: H n x n, A n_eq x n, C n_in x n, ..., 3 num_balls <= n. Throws ModelError.
  void check() const;
  double objective(const Eigen::VectorXd& x) const;
};

enum class QpStatus {
  Solved,         ///< to the requested tolerance
  MaxIterations,  ///< iteration or linearisation-round limit: x is the last iterate
  Infeasible,     ///< the constraints cannot all hold (x is not meaningful)
  Failed,         ///< numerical failure
};
const char* to_string(QpStatus status);

struct QpSolution {
  Eigen::VectorXd x;                ///< n
  Eigen::VectorXd y;                ///< n_eq: multipliers of A x = b
  Eigen::VectorXd z;                ///< n_in: > 0 where C x = u is active, < 0 where C x = l
  Eigen::VectorXd ball_multiplier;  ///< num_balls: nu_k >= 0 of |x_k| - r_k <= 0
  QpStatus status = QpStatus::Failed;
  int iterations = 0;               ///< inner solver iterations (summed over rounds)
  int rounds = 0;                   ///< QPs solved (ProxQP) or 1 (SLSQP)
  double max_ball_violation = 0.0;  ///< max_k |x_k| - r_k
};

struct QpSettings {
  double tolerance = 1e-9;        ///< ProxQP eps_abs / SLSQP constraint tolerance
  int max_iterations = 200;       ///< ProxQP iterations per QP; SLSQP evaluations
  int max_rounds = 12;            ///< ProxQP linearisation rounds of the balls
  double ball_tolerance = 1e-9;   ///< allowed |x_k| - r_k, relative to r_k
  double kkt_tolerance = 1e-7;    ///< ball reaction not along x_k, relative to max(1, nu_k)
  bool warm_start = true;         ///< start from the previous call's solution
  double mu_eq = 1e-5;            ///< ProxQP initial proximal step of the equalities
  double mu_in = 1e-3;            ///< ProxQP initial proximal step of the inequalities
  bool detect_infeasibility = true;  ///< false for problems feasible by construction
};

/// KKT residuals of the exact problem at a solution (for checks and tests).
struct KktResiduals {
  double stationarity = 0.0;      ///< |H x + g + A^T y + C^T z + sum nu_k x_k/|x_k||_inf
  double equality = 0.0;          ///< |A x - b|_inf
  double inequality = 0.0;        ///< max violation of l <= C x <= u
  double ball = 0.0;              ///< max(0, max_k |x_k| - r_k)
  double dual_sign = 0.0;         ///< max violation of the multipliers' signs
  double complementarity = 0.0;   ///< max |multiplier * slack| of the active side
};
KktResiduals kkt_residuals(const BallQP& qp, const QpSolution& solution);

class ProxqpBallSolver {
 public:
  explicit ProxqpBallSolver(QpSettings settings = {});
  ~ProxqpBallSolver();
  ProxqpBallSolver(ProxqpBallSolver&&) noexcept;
  ProxqpBallSolver& operator=(ProxqpBallSolver&&) noexcept;

  /// Solves `qp` into `solution` (resized on the first call only).
  void solve(const BallQP& qp, QpSolution& solution);
  /// Re-solves `qp` (same sizes as the last solve, slightly different data: the offset
  /// refinement) on the active set of the last solution, by one Schur-complement solve of
  /// its KKT system. Accepted only if the result verifies (multiplier signs of the active
  /// set, every other bound, the balls' KKT conditions): then it is the exact solution and
  /// true is returned. Otherwise false, `solution` is unspecified: call solve().
  bool polish(const BallQP& qp, QpSolution& solution);
  /// Forget the warm start (planes, multipliers, previous solution).
  void reset();
  QpSettings& settings();
  /// The last linearised QP handed to ProxQP, without balls: C = [original rows; one
  /// tangent plane per ball (zero row, u = inf if none); the cube |x_kj| <= r_k], H with
  /// the curvature terms. Its solution is the returned x. (A copy: allocates.)
  BallQP last_subproblem() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class SlsqpBallSolver {
 public:
  explicit SlsqpBallSolver(QpSettings settings = {});
  ~SlsqpBallSolver();
  SlsqpBallSolver(SlsqpBallSolver&&) noexcept;
  SlsqpBallSolver& operator=(SlsqpBallSolver&&) noexcept;

  /// Solves `qp` into `solution`; SLSQP reports no multipliers (y, z, nu are set to 0).
  void solve(const BallQP& qp, QpSolution& solution);
  void reset();
  QpSettings& settings();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spidar
