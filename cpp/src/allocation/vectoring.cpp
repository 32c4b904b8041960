#include "spidar/allocation/vectoring.hpp"

#include <algorithm>
#include <cmath>

namespace spidar {

VectoringCommand vectoring_from_force(const Eigen::Vector3d& f_L, double phi_prev, double theta_prev,
                                      const VectoringTolerance& tolerance) {
  VectoringCommand c;
  c.lambda = f_L.norm();

  // No thrust: no direction, hold both angles.
  if (!(c.lambda >= tolerance.min_thrust)) {
    c.phi = phi_prev;
    c.theta = theta_prev;
    c.held = AngleHold::Both;
    return c;
  }

  // Eq 23, unless the force is along the roll axis (then phi is free: hold it).
  const double yz = std::hypot(f_L.y(), f_L.z());
  if (yz >= tolerance.min_cos_theta * c.lambda) {
    c.phi = std::atan2(-f_L.y(), f_L.z());
  } else {
    c.phi = phi_prev;
    c.held = AngleHold::Roll;
  }

  // Eq 24; with phi from eq 23 the denominator is sqrt(f_y^2 + f_z^2) >= 0.
  const double den = -f_L.y() * std::sin(c.phi) + f_L.z() * std::cos(c.phi);
  c.theta = std::atan2(f_L.x(), std::max(den, 0.0));
  return c;
}

Eigen::Vector3d force_from_vectoring(double lambda, double phi, double theta) {
  const double ct = std::cos(theta);
  return lambda * Eigen::Vector3d(std::sin(theta), -std::sin(phi) * ct, std::cos(phi) * ct);
}

}  // namespace spidar
