#include "spidar/control/external_wrenches.hpp"

#include <cmath>
#include <sstream>

namespace spidar {

void ExternalWrench::check_relations(const std::string& prefix) const {
  if (std::isnan(stop) || !(stop > start)) {
    std::ostringstream os;
    os << prefix << "stop = " << stop << " s must be after start = " << start << " s (inf: never stops)";
    throw ModelError(os.str());
  }
}

KnownWrenches::KnownWrenches(const RobotModel& model, const std::vector<ExternalWrench>& wrenches)
    : model_(model), wrenches_(wrenches), torque_(Eigen::VectorXd::Zero(model.num_joints())),
      J_(3, model.num_joints()) {
  for (const ExternalWrench& w : wrenches_) {
    link_.push_back(model.description().link_index(w.link));
    any_known_ |= w.known;
  }
}

void KnownWrenches::update(double t, const ModelData& data) {
  wrench_.setZero();
  torque_.setZero();
  for (size_t i = 0; i < wrenches_.size(); ++i) {
    const ExternalWrench& w = wrenches_[i];
    if (!active(i, t) || !w.known) continue;
    const Eigen::Matrix3d R_CW = data.R_WB.transpose();
    const Eigen::Vector3d f_C = R_CW * w.force_W;
    const Eigen::Vector3d p_C = data.X_BL[link_[i]] * w.point_L - data.p_BC;
    wrench_.head<3>() += f_C;
    wrench_.tail<3>() += p_C.cross(f_C) + R_CW * w.torque_W;
    link_point_jacobian(model_, data, link_[i], w.point_L, J_);
    torque_.noalias() -= J_.transpose() * f_C;
  }
}

}  // namespace spidar
