#include "spidar/control/centroidal_control.hpp"

namespace spidar {

Eigen::Vector3d cog_velocity(const ModelData& data, const Eigen::Vector3d& p_WB,
                             const Eigen::Vector3d& v_WB, const Eigen::Vector3d& omega_B,
                             const Eigen::VectorXd& qdot) {
  // v_C = v_B + omega x (p_C - p_B) + R_WB J_cog qdot
  const Eigen::Vector3d omega_W = data.R_WB * omega_B;
  return v_WB + omega_W.cross(data.p_WC - p_WB) + data.R_WB * (data.J_cog * qdot);
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_d) {
  const Eigen::Matrix3d E = R.transpose() * R_d - R_d.transpose() * R;
  return 0.5 * Eigen::Vector3d(E(2, 1), E(0, 2), E(1, 0));
}

CentroidalController::CentroidalController(double mass, CentroidalGains gains)
    : mass_(mass), gains_(std::move(gains)) {}

void CentroidalController::reset() {
  int_r_.setZero();
  int_R_.setZero();
}

Vector6d CentroidalController::update(const ModelData& data, const CentroidalFeedback& fb,
                                      const CentroidalTarget& target, double dt, double gain_scale,
                                      double gravity_scale) {
  const double lim = gains_.integral_limit;
  const Eigen::Matrix3d R_CW = fb.R_WC.transpose();

  // Eq 11 (contact terms excluded): f = m R_CW (Kp e + Ki int e + Kd de) - m R_CW g_W.
  e_r_ = target.p_WC - fb.p_WC;
  const Eigen::Vector3d de_r = target.v_WC - fb.v_WC;
  int_r_ = (int_r_ + e_r_ * dt).cwiseMax(-lim).cwiseMin(lim);
  if (z_integral_held_) int_r_.z() = 0.0;
  const Eigen::Vector3d acc = gains_.kf_p.cwiseProduct(e_r_) + gains_.kf_i.cwiseProduct(int_r_) +
                              gains_.kf_d.cwiseProduct(de_r);

  // Eqs 12-14: tau = I (Kp e_R + Ki int e_R + Kd e_w) + w x I w.
  e_R_ = rotation_error(fb.R_WC, target.R_WC);
  const Eigen::Vector3d e_w = fb.R_WC.transpose() * target.R_WC * target.omega_C - fb.omega_C;
  int_R_ = (int_R_ + e_R_ * dt).cwiseMax(-lim).cwiseMin(lim);
  const Eigen::Vector3d alpha = gains_.kt_p.cwiseProduct(e_R_) + gains_.kt_i.cwiseProduct(int_R_) +
                                gains_.kt_d.cwiseProduct(e_w);

  Vector6d w;
  w.head<3>() = mass_ * (R_CW * (gain_scale * acc + target.a_WC)) - gravity_scale * mass_ * data.gravity;
  w.tail<3>() = gain_scale * (data.inertia * alpha) + fb.omega_C.cross(data.inertia * fb.omega_C);
  return w;
}

}  // namespace spidar
