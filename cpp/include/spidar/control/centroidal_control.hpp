// Centroidal motion control of Sec. IV-A: position PID (eq 11) and SO(3) attitude
// control (eqs 12-14, Lee et al. 2010) giving the desired wrench w^d (eq 15).
//
// Contract
// - Input: the model data of the current configuration (CoG, R_WB, I_Sigma), the
//   measured CoG motion, a target, and the control period dt.
// - Output: the desired wrench in CoG axes WITHOUT the contact-force terms of eqs 11-12:
//   those are allocation variables (their columns go into the allocation equality), so
//   w^d = w_free - sum_c [R_CW f_c ; p_c x R_CW f_c] and the allocator receives w_free.
// - Gravity is g_W = (0, 0, -9.80665) and enters once: f includes -m_Sigma R_CW g_W.
// - Terrestrial mode (Sec. IV-E) uses the gravity-only wrench of allocation/allocator.hpp.
#pragma once

#include <Eigen/Dense>

#include "spidar/common/fields.hpp"
#include "spidar/model/robot_model.hpp"

namespace spidar {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Diagonal gains of eqs 11-12. Defaults: the paper's aerial-transformation gains.
struct CentroidalGains {
  Eigen::Vector3d kf_p{3.6, 3.6, 2.8};
  Eigen::Vector3d kf_i{0.03, 0.03, 1.2};
  Eigen::Vector3d kf_d{4.0, 4.0, 2.8};
  Eigen::Vector3d kt_p{15.0, 15.0, 10.0};
  Eigen::Vector3d kt_i{0.3, 0.3, 0.1};
  Eigen::Vector3d kt_d{5.0, 5.0, 5.0};
  /// Anti-windup: each integral term is clamped to +- this (in m s and rad s).
  double integral_limit = 1.0;

  template <class V>
  static void fields(V&& v) {
    using G = CentroidalGains;
    v(&G::kf_p, {"kf_p", "1/s^2", ">= 0", "K_f,p of eq 11"});
    v(&G::kf_i, {"kf_i", "1/s^3", ">= 0", "K_f,i of eq 11"});
    v(&G::kf_d, {"kf_d", "1/s", ">= 0", "K_f,d of eq 11"});
    v(&G::kt_p, {"kt_p", "1/s^2", ">= 0", "K_tau,p of eq 12"});
    v(&G::kt_i, {"kt_i", "1/s^3", ">= 0", "K_tau,i of eq 12"});
    v(&G::kt_d, {"kt_d", "1/s", ">= 0", "K_tau,d of eq 12"});
    v(&G::integral_limit, {"integral_limit", "m s, rad s", ">= 0", "anti-windup clamp of each integral"});
  }
};

/// Desired CoG motion, world frame; attitude of the CoG frame (= baselink) in W.
struct CentroidalTarget {
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WC = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WC = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_C = Eigen::Vector3d::Zero();  ///< desired body rate, in C axes
  /// Feed-forward acceleration of the CoG target, W (a planned climb's; zero in the paper's
  /// hover): added to eq 11's PID acceleration, outside the gain scale.
  Eigen::Vector3d a_WC = Eigen::Vector3d::Zero();
};

/// Measured CoG motion: from the base twist (motion capture) and the model.
struct CentroidalFeedback {
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WC = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WC = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_C = Eigen::Vector3d::Zero();  ///< body rate, C axes
};

/// CoG velocity in W from the base twist and the joint rates (base fixed J_cog).
/// v_WB in W, omega_B in B axes, qdot size N_J.
Eigen::Vector3d cog_velocity(const ModelData& data, const Eigen::Vector3d& p_WB,
                             const Eigen::Vector3d& v_WB, const Eigen::Vector3d& omega_B,
                             const Eigen::VectorXd& qdot);

/// Eq 13: e_R = 1/2 (R^T R_d - R_d^T R)^vee.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_d);

class CentroidalController {
 public:
  explicit CentroidalController(double mass, CentroidalGains gains = {});

  /// Eqs 11-15 without the contact terms (see the header comment). dt > 0.
  /// gain_scale in [0, 1] multiplies every feedback term (not gravity, not w x I w);
  /// gravity_scale in [0, 1] the gravity compensation m_Sigma g (1: eq 11 as printed).
  Vector6d update(const ModelData& data, const CentroidalFeedback& feedback,
                  const CentroidalTarget& target, double dt, double gain_scale = 1.0,
                  double gravity_scale = 1.0);

  void reset();  ///< clears the integrals
  /// While held, the position integral's world z stays zero (a takeoff whose own integrator
  /// carries gravity, see flight_control.hpp); releasing it starts it from zero.
  void hold_z_integral(bool held) {
    z_integral_held_ = held;
    if (held) int_r_.z() = 0.0;
  }
  const CentroidalGains& gains() const { return gains_; }
  void set_gains(const CentroidalGains& gains) { gains_ = gains; }

  // Errors of the last update, for logging: e_r (W), e_R, e_omega (C axes).
  const Eigen::Vector3d& position_error() const { return e_r_; }
  const Eigen::Vector3d& rotation_error_vector() const { return e_R_; }

 private:
  double mass_;
  CentroidalGains gains_;
  Eigen::Vector3d int_r_ = Eigen::Vector3d::Zero(), int_R_ = Eigen::Vector3d::Zero();
  bool z_integral_held_ = false;
  Eigen::Vector3d e_r_ = Eigen::Vector3d::Zero(), e_R_ = Eigen::Vector3d::Zero();
};

}  // namespace spidar
