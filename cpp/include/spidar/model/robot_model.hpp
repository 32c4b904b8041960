// The multibody model of Sec. III: kinematics, centroidal quantities, the thrust
// wrench map Q (eqs 3-4, 17) and the Jacobians of the joint equilibrium (eq 10 / 18).
//
// Contract
// - RobotModel is built once from a RobotDescription and never changes; ModelData is
//   the per-run workspace that `update` fills. Many simulations can share one model.
// - Frames (Drake-style names): W world (z up), B baselink, C the CoG frame (origin at
//   the whole-body CoG, axes of B), L_i link i, F_i rotor i (z = thrust).
// - Sizes: N_J = num_joints() leg joints (q), N_r = num_rotors() (phi, theta, lambda),
//   N_c = num_feet(), N_s = num_segments() (every link with mass).
// - Everything returned by ModelData is expressed in C axes unless its name ends in _W.
// - Jacobians are translational, 3 x N_J, with respect to the leg joints q only
//   (gimbal angles are parameters), for points fixed on their links.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "spidar/model/robot_description.hpp"

namespace spidar {

/// Standard gravity, world frame: g_W = (0, 0, -kGravity). Used with one sign everywhere.
constexpr double kGravity = 9.80665;
inline Eigen::Vector3d gravity_W() { return Eigen::Vector3d(0.0, 0.0, -kGravity); }

/// Configuration of the robot: floating base pose plus all joint angles.
struct RobotState {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();               ///< base origin in W
  Eigen::Quaterniond R_WB = Eigen::Quaterniond::Identity();     ///< base orientation
  Eigen::VectorXd q;      ///< size N_J, leg joints, URDF order
  Eigen::VectorXd phi;    ///< size N_r, vectoring roll
  Eigen::VectorXd theta;  ///< size N_r, vectoring pitch
};

class RobotModel;

/// Workspace filled by update(); sized for one model.
struct ModelData {
  explicit ModelData(const RobotModel& model);

  std::vector<Eigen::Isometry3d> X_BL;   ///< pose of every link in B (description order)
  Eigen::Isometry3d X_WB;                ///< pose of the base in W
  Eigen::Matrix3d R_WB;                  ///< = R_WC
  Eigen::Vector3d p_WC;                  ///< CoG in W
  Eigen::Vector3d p_BC;                  ///< CoG in B
  Eigen::Matrix3d inertia;               ///< I_Sigma about the CoG, C axes
  Eigen::Vector3d gravity;               ///< g in C axes (R_WB^T g_W)

  Eigen::Matrix3Xd rotor_position;       ///< p_i, 3 x N_r, from the CoG (origin of F_i)
  Eigen::Matrix3Xd thrust_direction;     ///< u_i, 3 x N_r (eq 2)
  std::vector<Eigen::Matrix3d> R_CL;     ///< rotation of L_i in C, per rotor
  Eigen::Matrix<double, 6, Eigen::Dynamic> Q;        ///< 6 x N_r, eq 4
  Eigen::Matrix<double, 6, Eigen::Dynamic> Q_link;   ///< 6 x 3N_r, blocks Q_i of eq 17

  Eigen::Matrix3Xd contact_position;     ///< p_ci, 3 x N_c, foot sphere bottoms
  Eigen::Matrix3Xd contact_position_W;   ///< the same in W
  Eigen::Matrix3Xd segment_com;          ///< 3 x N_s, segment CoGs from the CoG
  Eigen::MatrixXd J_contact;             ///< 3N_c x N_J, rows 3c..3c+2 are J_ci
  Eigen::MatrixXd J_rotor;               ///< 3N_r x N_J, J_ri (points p_i)
  Eigen::MatrixXd J_segment;             ///< 3N_s x N_J, J_si (segment CoGs)
  Eigen::VectorXd gravity_torque;        ///< N_J: sum_s J_si^T m_si g, the last term of eq 10
  Eigen::MatrixXd J_cog;                 ///< 3 x N_J: the CoG's Jacobian, sum_s m_si J_si / m_Sigma

  Eigen::Matrix3Xd joint_origin;         ///< per joint of the description, in B
  Eigen::Matrix3Xd joint_axis;           ///< per joint of the description, unit, in B

  /// Pose of link `link` (description order) in W: X_WB X_BL, formed on demand (most ticks
  /// need no link in W).
  Eigen::Isometry3d X_WL(int link) const { return X_WB * X_BL[link]; }
};

class RobotModel {
 public:
  explicit RobotModel(RobotDescription description);
  static RobotModel from_urdf_file(const std::string& path);

  const RobotDescription& description() const { return description_; }

  int num_joints() const { return static_cast<int>(description_.leg_joints.size()); }
  int num_rotors() const { return static_cast<int>(description_.rotors.size()); }
  int num_feet() const { return static_cast<int>(description_.feet.size()); }
  int num_segments() const { return static_cast<int>(segment_links_.size()); }
  int num_links() const { return static_cast<int>(description_.links.size()); }

  double total_mass() const { return total_mass_; }
  std::vector<std::string> joint_names() const;
  std::vector<std::string> rotor_names() const;   ///< thrust frame names
  std::vector<std::string> foot_names() const;
  std::vector<std::string> segment_names() const;
  const std::vector<int>& segment_links() const { return segment_links_; }
  const Eigen::VectorXd& segment_mass() const { return segment_mass_; }

  /// Limits of the leg joints, size N_J (URDF <limit>).
  Eigen::VectorXd joint_lower() const;
  Eigen::VectorXd joint_upper() const;
  Eigen::VectorXd joint_max_torque() const;
  Eigen::VectorXd joint_max_velocity() const;
  /// Per-rotor maximum thrust lambda_bar, size N_r (<spidar_rotor max_thrust>).
  Eigen::VectorXd max_thrust() const;

  /// Rotors on the first link of each leg (the "inner" links of eqs 27-28).
  const std::vector<int>& inner_rotors() const { return inner_rotors_; }

  /// The q index of a joint of the description (-1 if it is not a leg joint).
  int q_index_of_joint(int joint) const { return q_index_[joint]; }
  /// Rotor index (0-based) driven by a gimbal joint, -1 otherwise.
  int rotor_of_joint(int joint) const { return rotor_of_joint_[joint]; }

  /// A state of the right sizes: base at the origin, all angles zero.
  RobotState neutral_state() const;
  /// Throws ModelError naming the field if a size is wrong or a value is not finite.
  void check_state(const RobotState& state) const;

 private:
  RobotDescription description_;
  double total_mass_ = 0.0;
  std::vector<int> segment_links_;
  Eigen::VectorXd segment_mass_;
  std::vector<int> inner_rotors_;
  std::vector<int> q_index_;          // per joint
  std::vector<int> rotor_of_joint_;   // per joint
  std::vector<std::vector<int>> leg_ancestors_;  // per link: joint indices of leg joints above it

  friend void update(const RobotModel&, const RobotState&, ModelData&);
  friend void update_cog(const RobotModel&, const RobotState&, ModelData&);
  friend void joint_inertia_matrix(const RobotModel&, const ModelData&, Eigen::MatrixXd&);
  friend void centroidal_momentum_matrix(const RobotModel&, const ModelData&, Eigen::MatrixXd&);
  friend void link_point_jacobian(const RobotModel&, const ModelData&, int, const Eigen::Vector3d&,
                                  Eigen::MatrixXd&);
};

/// Forward kinematics and every model quantity above for one state.
/// Throws ModelError if the state has wrong sizes or non-finite values.
void update(const RobotModel& model, const RobotState& state, ModelData& data);

/// The first part of update(): the link poses (X_BL), X_WB, R_WB, gravity and the CoG (p_BC,
/// p_WC), computed exactly as update() computes them; every other field of `data` is left as
/// it was (stale). For a caller that needs only where the CoG is.
void update_cog(const RobotModel& model, const RobotState& state, ModelData& data);

/// Eq 18: the joint torques tau_q (size N_J) that hold the pose quasi-statically,
///   tau_q = -sum J_ci^T f_ci - sum J_ri^T f_i - sum J_si^T m_si g,
/// with rotor forces f_i (3 x N_r) and contact forces f_ci (3 x N_c) in C axes.
Eigen::VectorXd static_joint_torques(const ModelData& data,
                                     const Eigen::Matrix3Xd& rotor_forces,
                                     const Eigen::Matrix3Xd& contact_forces);

/// Joint-space inertia of the leg joints with the base held fixed (N_J x N_J, symmetric):
///   M = sum_s m_si J_si^T J_si + J_wi^T I_si J_wi,
/// with J_wi the angular Jacobian of segment s and I_si its inertia in C axes, at the
/// gimbal angles of `data` (= update(model, state)). M qdd is the joint torque that a
/// planned joint acceleration needs on top of the quasi-static eq 18 (joint rows of eq 5,
/// base acceleration and velocity products neglected). Writes into `M` (resized once).
void joint_inertia_matrix(const RobotModel& model, const ModelData& data, Eigen::MatrixXd& M);

/// Centroidal momentum of the joint motion with the base held still (6 x N_J, C axes):
///   [m_Sigma v_CoG; L_CoG] = A_G qdot,  A_G = [m_Sigma J_cog; sum_s m_si [r_si x] J_si + I_si J_wi],
/// r_si the segment CoG from the whole-body CoG. A_G qdd is the rate of centroidal momentum
/// that a planned joint acceleration asks of the external forces (velocity products
/// neglected): the left side of eqs 8-9 for a body that is not rigid. Writes into `A`.
void centroidal_momentum_matrix(const RobotModel& model, const ModelData& data, Eigen::MatrixXd& A);

/// Translational Jacobian (3 x N_J, C axes) of the point p_L fixed on link `link` (index of
/// the description), w.r.t. the leg joints: the J of an external force's term in eq 18.
/// Writes into `J`; throws ModelError for a link index out of range.
void link_point_jacobian(const RobotModel& model, const ModelData& data, int link, const Eigen::Vector3d& p_L,
                         Eigen::MatrixXd& J);

/// Joint angles (size N_J) of a standing pose: `inner_pitch` on the pitch joint of the first
/// link of every leg, `outer_pitch` on the other pitch joints, yaw joints 0 (the authors' model:
/// -0.3 and +1.5 rad).
Eigen::VectorXd standing_joint_angles(const RobotModel& model, double inner_pitch = -0.3,
                                      double outer_pitch = 1.5);

/// Skew-symmetric matrix [v x].
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

}  // namespace spidar
