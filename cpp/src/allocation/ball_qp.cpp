#include "spidar/allocation/ball_qp.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "spidar/model/robot_description.hpp"

namespace spidar {
namespace {

void expect(bool ok, const char* field, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows,
            Eigen::Index want_cols) {
  if (ok) return;
  std::ostringstream os;
  os << "BallQP." << field << " is " << rows << " x " << cols << ", expected " << want_rows << " x "
     << want_cols;
  throw ModelError(os.str());
}

}  // namespace

void BallQP::check() const {
  const Eigen::Index n = g.size(), m = b.size(), p = l.size();
  expect(H.rows() == n && H.cols() == n, "H", H.rows(), H.cols(), n, n);
  expect(A.rows() == m && A.cols() == n, "A", A.rows(), A.cols(), m, n);
  expect(C.rows() == p && C.cols() == n, "C", C.rows(), C.cols(), p, n);
  expect(u.size() == p, "u", u.size(), 1, p, 1);
  if (3 * ball_radius.size() > n) {
    std::ostringstream os;
    os << "BallQP.ball_radius has " << ball_radius.size() << " balls, more than dim/3 = " << n / 3;
    throw ModelError(os.str());
  }
  if (!(ball_radius.array() > 0.0).all()) throw ModelError("BallQP.ball_radius must be positive");
}

double BallQP::objective(const Eigen::VectorXd& x) const {
  return 0.5 * x.dot(H * x) + g.dot(x) + constant;
}

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::Solved: return "solved";
    case QpStatus::MaxIterations: return "max_iterations";
    case QpStatus::Infeasible: return "infeasible";
    case QpStatus::Failed: return "failed";
  }
  return "?";
}

KktResiduals kkt_residuals(const BallQP& qp, const QpSolution& s) {
  KktResiduals r;
  const Eigen::VectorXd& x = s.x;
  Eigen::VectorXd grad = qp.H * x + qp.g;
  if (qp.num_eq() > 0) {
    grad += qp.A.transpose() * s.y;
    r.equality = (qp.A * x - qp.b).lpNorm<Eigen::Infinity>();
  }
  if (qp.num_in() > 0) {
    grad += qp.C.transpose() * s.z;
    const Eigen::VectorXd Cx = qp.C * x;
    for (int i = 0; i < qp.num_in(); ++i) {
      r.inequality = std::max({r.inequality, Cx[i] - qp.u[i], qp.l[i] - Cx[i]});
      const double zi = s.z[i];
      // z > 0 only where the upper bound can be active, z < 0 only at the lower bound.
      if (zi > 0.0) {
        r.dual_sign = std::max(r.dual_sign, std::isfinite(qp.u[i]) ? 0.0 : zi);
        if (std::isfinite(qp.u[i])) r.complementarity = std::max(r.complementarity, std::abs(zi * (qp.u[i] - Cx[i])));
      } else if (zi < 0.0) {
        r.dual_sign = std::max(r.dual_sign, std::isfinite(qp.l[i]) ? 0.0 : -zi);
        if (std::isfinite(qp.l[i])) r.complementarity = std::max(r.complementarity, std::abs(zi * (Cx[i] - qp.l[i])));
      }
    }
  }
  for (int k = 0; k < qp.num_balls(); ++k) {
    const Eigen::Vector3d xk = x.segment<3>(3 * k);
    const double norm = xk.norm(), nu = s.ball_multiplier[k];
    r.ball = std::max(r.ball, norm - qp.ball_radius[k]);
    r.dual_sign = std::max(r.dual_sign, -nu);
    r.complementarity = std::max(r.complementarity, std::abs(nu * (qp.ball_radius[k] - norm)));
    if (norm > 0.0) grad.segment<3>(3 * k) += nu * xk / norm;
  }
  r.stationarity = grad.lpNorm<Eigen::Infinity>();
  return r;
}

}  // namespace spidar
