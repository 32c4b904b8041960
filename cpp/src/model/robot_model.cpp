#include "spidar/model/robot_model.hpp"

#include <cmath>
#include <sstream>

namespace spidar {
namespace {

void check_vector(const Eigen::VectorXd& v, int size, const char* field) {
  if (v.size() != size) {
    std::ostringstream os;
    os << "RobotState." << field << " has size " << v.size() << ", expected " << size;
    throw ModelError(os.str());
  }
  for (int i = 0; i < size; ++i)
    if (!std::isfinite(v[i])) {
      std::ostringstream os;
      os << "RobotState." << field << "[" << i << "] is not finite (" << v[i] << ")";
      throw ModelError(os.str());
    }
}

// Translational Jacobian columns of a point p_B (in B) on a link, w.r.t. the leg joints
// above that link: column = axis x (p - joint origin). Writes those columns of the 3 rows
// starting at `row` and no other: the caller keeps the other columns zero (ModelData's
// Jacobians are zero from its constructor on, and update writes only these columns).
void point_jacobian(const ModelData& data, const std::vector<int>& leg_ancestors,
                    const std::vector<int>& q_index, const Eigen::Vector3d& p_B,
                    Eigen::MatrixXd& J, int row) {
  for (int j : leg_ancestors)
    J.block<3, 1>(row, q_index[j]) = data.joint_axis.col(j).cross(p_B - data.joint_origin.col(j));
}

}  // namespace

ModelData::ModelData(const RobotModel& model) {
  const int nl = model.num_links(), nj = model.num_joints(), nr = model.num_rotors();
  const int nc = model.num_feet(), ns = model.num_segments();
  const int njoints = static_cast<int>(model.description().joints.size());
  X_WB.setIdentity();
  X_BL.assign(nl, Eigen::Isometry3d::Identity());
  R_WB.setIdentity();
  p_WC.setZero();
  p_BC.setZero();
  inertia.setZero();
  gravity = gravity_W();
  rotor_position.setZero(3, nr);
  thrust_direction.setZero(3, nr);
  R_CL.assign(nr, Eigen::Matrix3d::Identity());
  Q.setZero(6, nr);
  Q_link.setZero(6, 3 * nr);
  contact_position.setZero(3, nc);
  contact_position_W.setZero(3, nc);
  segment_com.setZero(3, ns);
  J_contact.setZero(3 * nc, nj);
  J_rotor.setZero(3 * nr, nj);
  J_segment.setZero(3 * ns, nj);
  gravity_torque.setZero(nj);
  J_cog.setZero(3, nj);
  joint_origin.setZero(3, njoints);
  joint_axis.setZero(3, njoints);
}

RobotModel::RobotModel(RobotDescription description) : description_(std::move(description)) {
  const auto& d = description_;
  const int njoints = static_cast<int>(d.joints.size());

  q_index_.assign(njoints, -1);
  for (size_t k = 0; k < d.leg_joints.size(); ++k) q_index_[d.leg_joints[k]] = static_cast<int>(k);
  rotor_of_joint_.assign(njoints, -1);
  for (size_t r = 0; r < d.rotors.size(); ++r) {
    rotor_of_joint_[d.rotors[r].roll_joint] = static_cast<int>(r);
    rotor_of_joint_[d.rotors[r].pitch_joint] = static_cast<int>(r);
  }

  // Leg joints above each link (links are stored parent first).
  leg_ancestors_.assign(d.links.size(), {});
  for (size_t l = 1; l < d.links.size(); ++l) {
    const JointDescription& j = d.joints[d.links[l].parent_joint];
    leg_ancestors_[l] = leg_ancestors_[j.parent_link];
    if (j.role == JointRole::Leg) leg_ancestors_[l].push_back(d.links[l].parent_joint);
  }

  // Segments: every link with mass.
  std::vector<double> masses;
  for (size_t l = 0; l < d.links.size(); ++l)
    if (d.links[l].inertial.mass > 0.0) {
      segment_links_.push_back(static_cast<int>(l));
      masses.push_back(d.links[l].inertial.mass);
      total_mass_ += d.links[l].inertial.mass;
    }
  segment_mass_ = Eigen::Map<Eigen::VectorXd>(masses.data(), static_cast<Eigen::Index>(masses.size()));
  if (!(total_mass_ > 0.0)) throw ModelError(d.source + ": the robot has no mass");

  // Inner rotors: those whose link has the fewest leg joints above it (first link of a leg).
  size_t fewest = SIZE_MAX;
  for (const auto& r : d.rotors) fewest = std::min(fewest, leg_ancestors_[r.link].size());
  for (size_t r = 0; r < d.rotors.size(); ++r)
    if (leg_ancestors_[d.rotors[r].link].size() == fewest) inner_rotors_.push_back(static_cast<int>(r));
}

RobotModel RobotModel::from_urdf_file(const std::string& path) {
  return RobotModel(load_urdf_file(path));
}

std::vector<std::string> RobotModel::joint_names() const {
  std::vector<std::string> names;
  for (int j : description_.leg_joints) names.push_back(description_.joints[j].name);
  return names;
}

std::vector<std::string> RobotModel::rotor_names() const {
  std::vector<std::string> names;
  for (const auto& r : description_.rotors) names.push_back(description_.links[r.thrust_link].name);
  return names;
}

std::vector<std::string> RobotModel::foot_names() const {
  std::vector<std::string> names;
  for (const auto& f : description_.feet) names.push_back(description_.links[f.link].name);
  return names;
}

std::vector<std::string> RobotModel::segment_names() const {
  std::vector<std::string> names;
  for (int l : segment_links_) names.push_back(description_.links[l].name);
  return names;
}

namespace {
template <class F>
Eigen::VectorXd per_leg_joint(const RobotDescription& d, F f) {
  Eigen::VectorXd v(d.leg_joints.size());
  for (size_t k = 0; k < d.leg_joints.size(); ++k) v[k] = f(d.joints[d.leg_joints[k]]);
  return v;
}
}  // namespace

Eigen::VectorXd RobotModel::joint_lower() const {
  return per_leg_joint(description_, [](const JointDescription& j) { return j.lower; });
}
Eigen::VectorXd RobotModel::joint_upper() const {
  return per_leg_joint(description_, [](const JointDescription& j) { return j.upper; });
}
Eigen::VectorXd RobotModel::joint_max_torque() const {
  return per_leg_joint(description_, [](const JointDescription& j) { return j.effort; });
}
Eigen::VectorXd RobotModel::joint_max_velocity() const {
  return per_leg_joint(description_, [](const JointDescription& j) { return j.velocity; });
}
Eigen::VectorXd RobotModel::max_thrust() const {
  Eigen::VectorXd v(num_rotors());
  for (int r = 0; r < num_rotors(); ++r) v[r] = description_.rotors[r].max_thrust;
  return v;
}

RobotState RobotModel::neutral_state() const {
  RobotState s;
  s.q.setZero(num_joints());
  s.phi.setZero(num_rotors());
  s.theta.setZero(num_rotors());
  return s;
}

void RobotModel::check_state(const RobotState& s) const {
  check_vector(s.q, num_joints(), "q");
  check_vector(s.phi, num_rotors(), "phi");
  check_vector(s.theta, num_rotors(), "theta");
  if (!s.p_WB.allFinite()) throw ModelError("RobotState.base_position is not finite");
  if (!s.R_WB.coeffs().allFinite() || s.R_WB.norm() < 1e-9)
    throw ModelError("RobotState.base_orientation must be a finite, non-zero quaternion");
}

void update_cog(const RobotModel& model, const RobotState& state, ModelData& data) {
  model.check_state(state);
  const RobotDescription& d = model.description_;
  const int nl = model.num_links();

  // Forward kinematics in B, parents first; joint frames kept for the Jacobians.
  data.X_BL[0].setIdentity();
  for (int l = 1; l < nl; ++l) {
    const int ji = d.links[l].parent_joint;
    const JointDescription& j = d.joints[ji];
    const Eigen::Isometry3d X_BJ = data.X_BL[j.parent_link] * j.X_PJ;
    data.joint_origin.col(ji) = X_BJ.translation();
    data.joint_axis.col(ji) = X_BJ.linear() * j.axis;
    double angle = 0.0;
    switch (j.role) {
      case JointRole::Leg: angle = state.q[model.q_index_[ji]]; break;
      case JointRole::GimbalRoll: angle = state.phi[model.rotor_of_joint_[ji]]; break;
      case JointRole::GimbalPitch: angle = state.theta[model.rotor_of_joint_[ji]]; break;
      case JointRole::Fixed: break;
    }
    data.X_BL[l] = X_BJ;
    if (j.type == JointType::Revolute) data.X_BL[l].rotate(Eigen::AngleAxisd(angle, j.axis));
  }

  data.R_WB = state.R_WB.normalized().toRotationMatrix();
  data.X_WB.linear() = data.R_WB;
  data.X_WB.translation() = state.p_WB;
  data.gravity = data.R_WB.transpose() * gravity_W();

  // The CoG, C axes = B axes.
  const auto& segs = model.segment_links_;
  const int ns = model.num_segments();
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (int s = 0; s < ns; ++s) {
    const LinkDescription& link = d.links[segs[s]];
    data.segment_com.col(s) = data.X_BL[segs[s]] * link.inertial.com;
    weighted += link.inertial.mass * data.segment_com.col(s);
  }
  data.p_BC = weighted / model.total_mass_;
  data.p_WC = data.X_WB * data.p_BC;
}

void update(const RobotModel& model, const RobotState& state, ModelData& data) {
  update_cog(model, state, data);  // X_BL, X_WB, R_WB, gravity, segment_com (in B), p_BC, p_WC
  const RobotDescription& d = model.description_;
  const auto& segs = model.segment_links_;
  const int ns = model.num_segments();
  const Eigen::Isometry3d& X_WB = data.X_WB;

  // The composite inertia about the CoG (parallel-axis theorem) and the segments' Jacobians.
  data.inertia.setZero();
  for (int s = 0; s < ns; ++s) {
    const Inertial& in = d.links[segs[s]].inertial;
    const Eigen::Matrix3d R = data.X_BL[segs[s]].linear();
    const Eigen::Vector3d r = data.segment_com.col(s) - data.p_BC;
    data.inertia += R * in.inertia * R.transpose() +
                    in.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    point_jacobian(data, model.leg_ancestors_[segs[s]], model.q_index_, data.segment_com.col(s),
                   data.J_segment, 3 * s);
    data.segment_com.col(s) = r;
  }
  // sum_s m_si J_si / m_Sigma over the columns of the joints above each segment only: the
  // other columns of J_si are +0, and adding +0 to a sum that starts at +0 changes no bit.
  data.J_cog.setZero();
  for (int s = 0; s < ns; ++s)
    for (int j : model.leg_ancestors_[segs[s]]) {
      const int k = model.q_index_[j];
      data.J_cog.col(k) += model.segment_mass_[s] * data.J_segment.block<3, 1>(3 * s, k);
    }
  data.J_cog /= model.total_mass_;
  // Sum_s J_si^T m_si g = m_Sigma J_cog^T g.
  data.gravity_torque.noalias() = data.J_cog.transpose() * (model.total_mass_ * data.gravity);

  // Rotors: p_i, u_i (eq 2), Q (eq 4) and the link-frame blocks Q_i (eq 17).
  for (int r = 0; r < model.num_rotors(); ++r) {
    const RotorDescription& rotor = d.rotors[r];
    const Eigen::Isometry3d& X_BF = data.X_BL[rotor.thrust_link];
    const Eigen::Vector3d p = X_BF.translation() - data.p_BC;
    const Eigen::Vector3d u = X_BF.linear().col(2);
    data.rotor_position.col(r) = p;
    data.thrust_direction.col(r) = u;
    data.R_CL[r] = data.X_BL[rotor.link].linear();
    data.Q.block<3, 1>(0, r) = u;
    data.Q.block<3, 1>(3, r) = p.cross(u);
    data.Q_link.block<3, 3>(0, 3 * r) = data.R_CL[r];
    data.Q_link.block<3, 3>(3, 3 * r) = skew(p) * data.R_CL[r];
    point_jacobian(data, model.leg_ancestors_[rotor.thrust_link], model.q_index_,
                   X_BF.translation(), data.J_rotor, 3 * r);
  }

  // Contacts: the bottom of each foot sphere along world z.
  const Eigen::Vector3d down_B = data.R_WB.transpose() * Eigen::Vector3d(0.0, 0.0, -1.0);
  for (int c = 0; c < model.num_feet(); ++c) {
    const FootDescription& foot = d.feet[c];
    const Eigen::Vector3d p_B = data.X_BL[foot.link] * foot.center + foot.radius * down_B;
    data.contact_position.col(c) = p_B - data.p_BC;
    data.contact_position_W.col(c) = X_WB * p_B;
    point_jacobian(data, model.leg_ancestors_[foot.link], model.q_index_, p_B, data.J_contact, 3 * c);
  }
}

void joint_inertia_matrix(const RobotModel& model, const ModelData& data, Eigen::MatrixXd& M) {
  const int nj = model.num_joints();
  if (M.rows() != nj || M.cols() != nj) M.resize(nj, nj);
  M.setZero();
  const auto& segs = model.segment_links_;
  for (int s = 0; s < model.num_segments(); ++s) {
    const std::vector<int>& above = model.leg_ancestors_[segs[s]];
    if (above.empty()) continue;  // the torso: no joint moves it
    const Inertial& in = model.description_.links[segs[s]].inertial;
    const Eigen::Matrix3d R = data.X_BL[segs[s]].linear();
    const Eigen::Matrix3d I_C = R * in.inertia * R.transpose();
    const auto J = data.J_segment.middleRows<3>(3 * s);
    // Only the columns of the joints above the segment are non-zero.
    for (int a : above) {
      const int qa = model.q_index_[a];
      const Eigen::Vector3d Iw = I_C * data.joint_axis.col(a);
      for (int b : above) {
        const int qb = model.q_index_[b];
        M(qa, qb) += in.mass * J.col(qa).dot(J.col(qb)) + data.joint_axis.col(b).dot(Iw);
      }
    }
  }
}

void centroidal_momentum_matrix(const RobotModel& model, const ModelData& data, Eigen::MatrixXd& A) {
  const int nj = model.num_joints();
  if (A.rows() != 6 || A.cols() != nj) A.resize(6, nj);
  A.topRows<3>() = model.total_mass_ * data.J_cog;
  A.bottomRows<3>().setZero();
  const auto& segs = model.segment_links_;
  for (int s = 0; s < model.num_segments(); ++s) {
    const std::vector<int>& above = model.leg_ancestors_[segs[s]];
    if (above.empty()) continue;
    const Inertial& in = model.description_.links[segs[s]].inertial;
    const Eigen::Matrix3d R = data.X_BL[segs[s]].linear();
    const Eigen::Matrix3d I_C = R * in.inertia * R.transpose();
    const Eigen::Vector3d r = data.segment_com.col(s);  // from the CoG (see update)
    const auto J = data.J_segment.middleRows<3>(3 * s);
    for (int a : above) {
      const int qa = model.q_index_[a];
      A.block<3, 1>(3, qa) += in.mass * r.cross(J.col(qa)) + I_C * data.joint_axis.col(a);
    }
  }
}

void link_point_jacobian(const RobotModel& model, const ModelData& data, int link, const Eigen::Vector3d& p_L,
                         Eigen::MatrixXd& J) {
  if (link < 0 || link >= model.num_links()) {
    std::ostringstream os;
    os << "link_point_jacobian: link index " << link << " is not in 0.." << model.num_links() - 1;
    throw ModelError(os.str());
  }
  if (J.rows() != 3 || J.cols() != model.num_joints()) J.resize(3, model.num_joints());
  J.setZero();
  point_jacobian(data, model.leg_ancestors_[link], model.q_index_, data.X_BL[link] * p_L, J, 0);
}

Eigen::VectorXd standing_joint_angles(const RobotModel& model, double inner_pitch, double outer_pitch) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_joints());
  const RobotDescription& d = model.description();
  for (int k = 0; k < model.num_joints(); ++k) {
    const JointDescription& j = d.joints[d.leg_joints[k]];
    if (std::abs(j.axis.y()) < 0.9) continue;  // yaw joints stay at 0
    bool inner = false;
    for (int r : model.inner_rotors()) inner |= d.rotors[r].link == j.child_link;
    q[k] = inner ? inner_pitch : outer_pitch;
  }
  return q;
}

Eigen::VectorXd static_joint_torques(const ModelData& data, const Eigen::Matrix3Xd& rotor_forces,
                                     const Eigen::Matrix3Xd& contact_forces) {
  const Eigen::Index nr = data.rotor_position.cols(), nc = data.contact_position.cols();
  if (rotor_forces.cols() != nr || contact_forces.cols() != nc) {
    std::ostringstream os;
    os << "static_joint_torques: rotor_forces must be 3 x " << nr << " and contact_forces 3 x "
       << nc << ", got 3 x " << rotor_forces.cols() << " and 3 x " << contact_forces.cols();
    throw ModelError(os.str());
  }
  if (!rotor_forces.allFinite() || !contact_forces.allFinite())
    throw ModelError("static_joint_torques: forces must be finite");
  // Eq 18, all terms in C axes.
  Eigen::VectorXd tau = -data.gravity_torque;
  tau.noalias() -= data.J_rotor.transpose() * Eigen::Map<const Eigen::VectorXd>(rotor_forces.data(), 3 * nr);
  tau.noalias() -= data.J_contact.transpose() * Eigen::Map<const Eigen::VectorXd>(contact_forces.data(), 3 * nc);
  return tau;
}

}  // namespace spidar
