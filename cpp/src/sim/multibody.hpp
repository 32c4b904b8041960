// The Bullet side of the Simulation (private to src/sim/): the multibody built from the
// description (a floating base and one revolute Bullet link per movable joint, fixed-joint
// children merged into their movable parent), its world, and the frame and force helpers
// the simulation uses every step. Built in two steps: the bodies and their shapes once per
// Simulation, the world at every reset.
#pragma once

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <memory>
#include <vector>

#include "spidar/sim/component.hpp"
#include "spidar/sim/physics_settings.hpp"
#include "terrain_bodies.hpp"

namespace spidar {

// ---- Eigen <-> Bullet (both double precision) ----
inline btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d to_eigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
inline btQuaternion to_bt(const Eigen::Quaterniond& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
inline Eigen::Quaterniond to_eigen(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()); }
inline btTransform to_bt(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return btTransform(basis, to_bt(Eigen::Vector3d(X.translation())));
}
inline Eigen::Isometry3d to_eigen(const btTransform& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = b[r][c];
  X.translation() = to_eigen(t.getOrigin());
  return X;
}

// Where a link of the description sits in the multibody.
struct LinkPlacement {
  int body = 0;                                               // 0 = base, b >= 1 = Bullet link b-1
  Eigen::Isometry3d X_RL = Eigen::Isometry3d::Identity();     // in the body's reference link frame
  btTransform X_IL = btTransform::getIdentity();              // in the body's Bullet (inertial) frame
};

// One rigid body of the multibody: a movable link with its merged fixed-joint children.
struct Body {
  int joint = -1;          // description joint (-1 for the base)
  int ref_link = 0;        // the description link whose frame is the body's reference frame
  JointRole role = JointRole::Fixed;
  int index = -1;          // q index (Leg) or rotor index (gimbals)
  double mass = 0.0;
  Eigen::Isometry3d X_RI = Eigen::Isometry3d::Identity();  // principal inertial frame in R
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();       // principal moments
  btCollisionShape* shape = nullptr;                        // owned by Multibody::shapes
  std::vector<int> feet;                                    // foot indices carried by this body
  ServoGains gains;        // the gains the stability caps act on
  double effort = 0.0, velocity = 0.0, lower = 0.0, upper = 0.0;
};

struct Multibody {
  const RobotModel& model;
  explicit Multibody(const RobotModel& m) : model(m) {}
  ~Multibody() { destroy_world(); }

  // Built once from the description.
  std::vector<Body> bodies;                 // bodies[0] is the base
  std::vector<LinkPlacement> placement;     // per description link
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btStaticPlaneShape> ground_shape;
  std::vector<int> body_of_q, body_of_roll, body_of_pitch;  // body per q / rotor index
  std::vector<int> body_of_servo;                           // body per servo index

  // The Bullet world, rebuilt at every reset (destroyed world first, see destroy_world).
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::unique_ptr<btCollisionObject> ground;  // the plane z = 0 (unless the terrain has none)
  TerrainBodies* terrain = nullptr;            // not owned; null: the plane alone
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> stops;  // joint_stops

  // Per-step workspace: Bullet frame of every body in W, and of every rotor's thrust frame.
  std::vector<btTransform> X_WI;
  std::vector<btTransform> X_WF;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_mat;
  std::vector<btScalar> unit_force, response;

  // Servo gains in use per Bullet link (the nominal ones, capped for stability).
  Eigen::VectorXd kp_eff, kd_eff;
  Eigen::VectorXd q_at_gain_update;  // per Bullet link

  /// The bodies, their mass properties (from options.inertials) and servo gains.
  void build_bodies(const BuildOptions& options);
  void build_shapes();
  /// A fresh world with the robot at `state`, at rest; frames and servo gains updated.
  void build_world(const RobotState& state, const PhysicsSettings& physics, const BuildOptions& options);
  void destroy_world();

  /// Bullet frames of every body and thrust frame in W, from the multibody's state.
  void update_frames();
  /// The stability caps of every servo's gains (see update_servo_gains in multibody.cpp).
  void update_servo_gains(double dt);
  btTransform link_world(int link) const { return X_WI[placement[link].body] * placement[link].X_IL; }
  /// A force at a point and a torque on a body, all in W (Bullet applies forces at the COM).
  void apply_force(int body, const btVector3& f_W, const btVector3& p_W, const btVector3& torque_W);
  /// The base as SimulationState reports it.
  BaseSample true_base(double time) const;
};

}  // namespace spidar
