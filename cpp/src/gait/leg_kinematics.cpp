#include "spidar/gait/leg_kinematics.hpp"

#include <cmath>
#include <sstream>

namespace spidar {
namespace {

double wrap_angle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

LegKinematics::LegKinematics(const RobotModel& model) : model_(&model) {
  const RobotDescription& d = model.description();
  ModelData data(model);
  update(model, model.neutral_state(), data);  // zero pose, base at the origin

  std::vector<int> q_of(d.joints.size(), -1);
  for (size_t k = 0; k < d.leg_joints.size(); ++k) q_of[d.leg_joints[k]] = static_cast<int>(k);

  for (const FootDescription& foot : d.feet) {
    // The leg joints from the base down to the foot.
    std::vector<int> chain;
    for (int l = foot.link; d.links[l].parent_joint >= 0; l = d.joints[d.links[l].parent_joint].parent_link)
      if (d.joints[d.links[l].parent_joint].role == JointRole::Leg) chain.insert(chain.begin(), d.links[l].parent_joint);
    const std::string name = d.links[foot.link].name;
    if (chain.size() != 4)
      throw ModelError("LegKinematics: leg of '" + name + "' has " + std::to_string(chain.size()) +
                       " leg joints; the analytic IK needs two yaw-pitch modules (4 joints)");
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    auto axis = [&](int j) { return Eigen::Vector3d(data.joint_axis.col(j)); };
    auto origin = [&](int j) { return Eigen::Vector3d(data.joint_origin.col(j)); };
    if (std::abs(axis(chain[0]).dot(z)) < 0.999 || std::abs(axis(chain[2]).dot(z)) < 0.999)
      throw ModelError("LegKinematics: leg of '" + name + "': the yaw joints must be vertical at the zero pose");

    Leg leg;
    leg.joints = {q_of[chain[0]], q_of[chain[1]], q_of[chain[2]], q_of[chain[3]]};
    leg.yaw_origin = origin(chain[0]);
    leg.radius = foot.radius;
    const Eigen::Vector3d centre = data.X_BL[foot.link] * foot.center;
    Eigen::Vector3d e = centre - leg.yaw_origin;
    e.z() = 0.0;
    e.normalize();
    leg.mount_yaw = std::atan2(e.y(), e.x());
    const Eigen::Vector3d side = z.cross(e);  // +pitch axis for "positive pitch turns down"
    for (int j : {chain[1], chain[3]})
      if (std::abs(std::abs(axis(j).dot(side)) - 1.0) > 1e-6)
        throw ModelError("LegKinematics: leg of '" + name + "': the pitch joints must be horizontal and across the leg");
    const bool signs_ok = axis(chain[0]).dot(z) > 0 && axis(chain[1]).dot(side) > 0 && axis(chain[3]).dot(side) > 0;
    if (!signs_ok)
      throw ModelError("LegKinematics: leg of '" + name + "': expected yaw about +z and pitch turning the link down");

    const Eigen::Vector3d P = origin(chain[1]), K = origin(chain[3]);
    const auto plane = [&](const Eigen::Vector3d& v) { return Eigen::Vector2d(v.dot(e), v.z()); };
    for (const Eigen::Vector3d& v : {Eigen::Vector3d(P - leg.yaw_origin), Eigen::Vector3d(K - P), Eigen::Vector3d(centre - K)})
      if (std::abs(v.dot(side)) > 1e-6)
        throw ModelError("LegKinematics: leg of '" + name + "' is not planar at the zero pose");
    leg.pitch_offset = plane(P - leg.yaw_origin).x();
    leg.pitch_height = plane(P - leg.yaw_origin).y();
    const Eigen::Vector2d inner = plane(K - P), outer = plane(centre - K);
    leg.inner_length = inner.norm();
    leg.inner_angle = std::atan2(inner.y(), inner.x());
    leg.outer_length = outer.norm();
    leg.outer_angle = std::atan2(outer.y(), outer.x());
    legs_.push_back(leg);
  }
}

void LegKinematics::solve(int foot, const Eigen::Vector3d& p_B, Eigen::VectorXd& q) const {
  const Leg& leg = legs_.at(foot);
  // Foot-sphere centre above the contact point; hip yaw points the leg plane at it.
  const Eigen::Vector3d c = p_B + leg.radius * Eigen::Vector3d::UnitZ() - leg.yaw_origin;
  const double psi = wrap_angle(std::atan2(c.y(), c.x()) - leg.mount_yaw);
  const double r = std::hypot(c.x(), c.y()) - leg.pitch_offset;
  const double h = c.z() - leg.pitch_height;
  // Two-link planar IK in the leg plane; the outer link bends downward (gamma < 0).
  const double L1 = leg.inner_length, L2 = leg.outer_length;
  const double D = (r * r + h * h - L1 * L1 - L2 * L2) / (2.0 * L1 * L2);
  if (!(std::abs(D) <= 1.0)) {
    std::ostringstream os;
    os << "LegKinematics: target (" << p_B.transpose() << ") of leg " << foot + 1 << " is out of reach";
    throw ModelError(os.str());
  }
  const double gamma = -std::acos(D);
  const double beta = std::atan2(h, r) - std::atan2(L2 * std::sin(gamma), L1 + L2 * std::cos(gamma));
  // beta = inner_angle - a and beta + gamma = outer_angle - a - b (pitch turns down).
  const double a = leg.inner_angle - beta;
  const double b = leg.outer_angle - a - (beta + gamma);
  q[leg.joints.hip_yaw] = psi;
  q[leg.joints.hip_pitch] = a;
  q[leg.joints.knee_yaw] = 0.0;
  q[leg.joints.knee_pitch] = b;
}

LegKinematics::Reach LegKinematics::reach(int foot, const Eigen::Vector3d& p_B) const {
  const Leg& leg = legs_.at(foot);
  const Eigen::Vector3d c = p_B + leg.radius * Eigen::Vector3d::UnitZ() - leg.yaw_origin;
  Reach out;
  out.distance = std::hypot(std::hypot(c.x(), c.y()) - leg.pitch_offset, c.z() - leg.pitch_height);
  out.shortest = std::abs(leg.inner_length - leg.outer_length);
  out.longest = leg.inner_length + leg.outer_length;
  return out;
}

Eigen::Vector3d LegKinematics::contact_point(int foot, const Eigen::VectorXd& q) const {
  RobotState s = model_->neutral_state();
  s.q = q;
  ModelData data(*model_);
  update(*model_, s, data);
  return data.contact_position.col(foot) + data.p_BC;
}

}  // namespace spidar
