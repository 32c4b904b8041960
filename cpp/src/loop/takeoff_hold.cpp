// Takeoff gimbal hold (spidar/loop/takeoff_hold.hpp).
#include "spidar/loop/takeoff_hold.hpp"

#include "spidar/allocation/vectoring.hpp"

namespace spidar {

void TakeoffGimbalHold::start(double base_z) {
  holding_ = threshold_ > 0.0;
  z0_ = base_z;
}

bool TakeoffGimbalHold::update(double vertical_acc, double base_z) {
  if (holding_ && (vertical_acc >= threshold_ || base_z - z0_ > kLiftOff)) holding_ = false;
  return holding_;
}

void TakeoffGimbalHold::nominal_angles(const ModelData& data, Eigen::VectorXd& phi, Eigen::VectorXd& theta) const {
  // The CoG frame's z in each link frame, turned into angles by eqs 22-24.
  for (Eigen::Index i = 0; i < phi.size(); ++i) {
    const Eigen::Vector3d up_L = data.R_CL[i].transpose().col(2);
    const VectoringCommand v = vectoring_from_force(up_L, phi[i], theta[i]);
    phi[i] = v.phi;
    theta[i] = v.theta;
  }
}

}  // namespace spidar
