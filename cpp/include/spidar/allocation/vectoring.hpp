// Vectoring conversion of Sec. IV-B: a link-frame rotor force f'_i to the commands of a
// spherically vectorable dual-rotor module (thrust lambda_i, roll phi_i, pitch theta_i).
//
// Contract
// - f' is expressed in the link frame L_i: f' = L_iR_F_i(phi, theta) (0, 0, lambda) with
//   L_iR_F_i = R_x(phi) R_y(theta), hence f' = lambda [sin th, -sin ph cos th, cos ph cos th].
// - Eqs 22-24 with atan2: lambda = |f'|, phi = atan2(-f'_y, f'_z) in (-pi, pi],
//   theta = atan2(f'_x, -f'_y sin phi + f'_z cos phi) in [-pi/2, pi/2].
// - Undefined angles: if |f'| < min_thrust both angles are held (the previous command);
//   if the force lies along the roll axis (cos theta < min_cos_theta) phi is held and theta
//   follows from the held phi, clamped to [-pi/2, pi/2]. Held angles never jump.
#pragma once

#include "spidar/common/fields.hpp"

#include <Eigen/Core>

namespace spidar {

/// Which vectoring angles a conversion had to hold (undefined from the force alone).
enum class AngleHold : int {
  None = 0,       ///< both angles follow eqs 23-24
  Roll = 1,       ///< phi held: the force is (nearly) along the roll axis, theta ~ +-90 deg
  Both = 2,       ///< phi and theta held: |f'| below min_thrust
};

/// Thresholds below which the vectoring angles are undefined.
struct VectoringTolerance {
  double min_thrust = 1e-3;     ///< [N] |f'| below this holds phi and theta
  double min_cos_theta = 1e-3;  ///< cos(theta) below this holds phi
  template <class V>
  static void fields(V&& v) {
    v(&VectoringTolerance::min_thrust, {"min_thrust", "N", ">= 0", "|f'| below this holds phi and theta"});
    v(&VectoringTolerance::min_cos_theta, {"min_cos_theta", "", "[0, 1)", "cos(theta) below this holds phi"});
  }
};

/// Commands of one rotor module.
struct VectoringCommand {
  double lambda = 0.0;  ///< thrust [N], = |f'| (eq 22)
  double phi = 0.0;     ///< vectoring roll [rad] (eq 23)
  double theta = 0.0;   ///< vectoring pitch [rad] (eq 24)
  AngleHold held = AngleHold::None;
};

/// Eqs 22-24: thrust and vectoring angles from the link-frame force f' (3, L_i axes).
/// phi_prev, theta_prev: the previous command, kept when an angle is undefined.
VectoringCommand vectoring_from_force(const Eigen::Vector3d& f_L, double phi_prev, double theta_prev,
                                      const VectoringTolerance& tolerance = {});

/// The inverse map: f' = lambda [sin th, -sin ph cos th, cos ph cos th] (L_i axes).
Eigen::Vector3d force_from_vectoring(double lambda, double phi, double theta);

}  // namespace spidar
