// The robot description: what the URDF says, parsed once, in our own plain types.
//
// Contract
// - `load_urdf_file` / `parse_urdf_string` read a URDF of the SPIDAR family (see
//   urdf/README.md for the naming convention) and return a RobotDescription, or throw
//   ModelError naming the file, line, element and value that is wrong.
// - Links are stored parent-before-child (index 0 is the root, the baselink); every
//   other link has exactly one parent joint. Nothing here assumes a number of legs,
//   links per leg or rotors.
// - This is the only place that sees urdfdom or XML; model/ and sim/ build on it.
#pragma once

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

namespace spidar {

/// Bad robot description or bad input: the message names the file, line, field, value.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The URDF file does not exist or cannot be read.
class FileNotFound : public ModelError {
 public:
  using ModelError::ModelError;
};

/// Mass properties of one link, in the link frame.
struct Inertial {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       ///< p_LoLcm_L
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   ///< about the COM, link axes
};

/// A geometric primitive attached to a link (a <collision> or a <visual> element).
struct CollisionShape {
  enum class Type { Sphere, Cylinder, Box };
  Type type = Type::Sphere;
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();  ///< shape pose in the link frame
  double radius = 0.0;                                       ///< sphere, cylinder
  double length = 0.0;                                       ///< cylinder (along its z)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();            ///< box edge lengths
  /// A <visual>'s colour (its <material>'s, or the named material's): red, green, blue, alpha.
  Eigen::Vector4d rgba = Eigen::Vector4d(0.6, 0.6, 0.6, 1.0);
};

struct LinkDescription {
  std::string name;
  int parent_joint = -1;  ///< index into RobotDescription::joints, -1 for the root
  Inertial inertial;
  std::vector<CollisionShape> collisions;
  std::vector<CollisionShape> visuals;  ///< <visual> primitives (meshes skipped): the body the air meets
  int line = 0;  ///< line of the <link> element in the source
};

enum class JointType { Fixed, Revolute };

enum class JointRole {
  Leg,          ///< one of the N_J joints of q (`joint{i}_yaw`, `joint{i}_pitch`, ...)
  GimbalRoll,   ///< vectoring roll phi_i (`gimbal{i}_roll`)
  GimbalPitch,  ///< vectoring pitch theta_i (`gimbal{i}_pitch`)
  Fixed,
};

struct JointDescription {
  std::string name;
  JointType type = JointType::Fixed;
  JointRole role = JointRole::Fixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< joint frame in the parent link
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          ///< unit, in the joint frame
  double lower = 0.0, upper = 0.0;   ///< rad
  double effort = 0.0;               ///< Nm
  double velocity = 0.0;             ///< rad/s
  int line = 0;
};

/// One spherically vectorable dual-rotor module (Sec. II-B, Fig. 2D).
struct RotorDescription {
  int number = 0;          ///< i of `thrust{i}`
  int link = -1;           ///< L_i: parent link of `gimbal{i}_roll`
  int roll_joint = -1;     ///< index into joints
  int pitch_joint = -1;    ///< index into joints
  int thrust_link = -1;    ///< `thrust{i}`: +z is the thrust direction
  double max_thrust = 0.0;         ///< N (lambda_bar)
  double time_constant = 0.0;      ///< s, first-order rotor lag
  double thrust_noise_std = 0.0;   ///< N
};

/// A foot: a sphere on a link named `foot{k}`; the contact point is its bottom.
struct FootDescription {
  int number = 0;      ///< k of `foot{k}`
  int link = -1;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< sphere centre in the link frame
  double radius = 0.0;
};

struct RobotDescription {
  std::string source;   ///< file path, or the name given to parse_urdf_string
  std::string name;     ///< <robot name=...>
  std::vector<LinkDescription> links;    ///< parent before child; 0 is the root
  std::vector<JointDescription> joints;
  std::vector<int> leg_joints;     ///< joint indices in q order (document order in the URDF)
  std::vector<RotorDescription> rotors;  ///< ordered by rotor number
  std::vector<FootDescription> feet;     ///< ordered by foot number

  int link_index(const std::string& name) const;   ///< -1 if absent
  int joint_index(const std::string& name) const;  ///< -1 if absent
};

RobotDescription load_urdf_file(const std::string& path);
RobotDescription parse_urdf_string(const std::string& xml, const std::string& source = "<string>");

}  // namespace spidar
