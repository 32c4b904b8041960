// The Bullet multibody of the Simulation: the builder (description -> btMultiBody), its
// world, frames, forces and servo-gain caps. See multibody.hpp.
#include "multibody.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace spidar {
namespace {

// Massless or flat bodies would break Bullet's articulated-body algorithm.
constexpr double kMinMass = 1e-6;     // kg
constexpr double kMinInertia = 1e-9;  // kg m^2

}  // namespace

void Multibody::build_bodies(const BuildOptions& options) {
  const RobotDescription& d = model.description();
  const int nl = model.num_links(), nj = model.num_joints(), nr = model.num_rotors(), nc = model.num_feet();
  placement.assign(nl, LinkPlacement());
  bodies.clear();
  bodies.emplace_back();  // the base: root link 0
  placement[0].body = 0;

  // Movable joints start a body; fixed joints merge the child into the parent's body.
  for (int l = 1; l < nl; ++l) {
    const int ji = d.links[l].parent_joint;
    const JointDescription& j = d.joints[ji];
    const LinkPlacement& parent = placement[j.parent_link];
    if (j.type == JointType::Fixed) {
      placement[l].body = parent.body;
      placement[l].X_RL = parent.X_RL * j.X_PJ;
      continue;
    }
    Body b;
    b.joint = ji;
    b.ref_link = l;
    b.role = j.role;
    b.effort = j.effort;
    b.velocity = j.velocity;
    b.lower = j.lower;
    b.upper = j.upper;
    switch (j.role) {
      case JointRole::Leg:
        b.index = model.q_index_of_joint(ji);
        b.gains = options.joint_gains;
        break;
      case JointRole::GimbalRoll:
        b.index = model.rotor_of_joint(ji);
        b.gains = options.gimbal_roll_gains;
        break;
      case JointRole::GimbalPitch:
        b.index = model.rotor_of_joint(ji);
        b.gains = options.gimbal_pitch_gains;
        break;
      case JointRole::Fixed: {
        std::ostringstream os;
        os << d.source << ": revolute joint '" << j.name
           << "' has no role (leg joint or gimbal); the simulation cannot actuate it";
        throw ModelError(os.str());
      }
    }
    if (b.index < 0) {
      std::ostringstream os;
      os << d.source << ": joint '" << j.name << "' is not mapped to q or a rotor";
      throw ModelError(os.str());
    }
    placement[l].body = static_cast<int>(bodies.size());
    placement[l].X_RL = Eigen::Isometry3d::Identity();
    bodies.push_back(b);
  }

  // The links' mass properties (the URDF's, or perturbed by the model error).
  const std::vector<Inertial>& inertials = options.inertials;

  // Mass properties of each body in its reference frame: masses and first moments add,
  // inertias add after rotation into R and the parallel-axis shift to the merged COM.
  const int nb = static_cast<int>(bodies.size());
  std::vector<double> mass(nb, 0.0);
  std::vector<Eigen::Vector3d> moment(nb, Eigen::Vector3d::Zero());
  for (int l = 0; l < nl; ++l) {
    const Inertial& in = inertials[l];
    const LinkPlacement& p = placement[l];
    mass[p.body] += in.mass;
    moment[p.body] += in.mass * (p.X_RL * in.com);
  }
  std::vector<Eigen::Vector3d> com(nb);
  std::vector<Eigen::Matrix3d> inertia(nb, Eigen::Matrix3d::Zero());
  for (int b = 0; b < nb; ++b)
    com[b] = mass[b] > 0.0 ? Eigen::Vector3d(moment[b] / mass[b]) : Eigen::Vector3d::Zero();
  for (int l = 0; l < nl; ++l) {
    const Inertial& in = inertials[l];
    const LinkPlacement& p = placement[l];
    const Eigen::Matrix3d R = p.X_RL.linear();
    const Eigen::Vector3d r = p.X_RL * in.com - com[p.body];
    inertia[p.body] += R * in.inertia * R.transpose() +
                       in.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }

  // Principal axes: Bullet wants a diagonal inertia in the body frame.
  for (int b = 0; b < nb; ++b) {
    Body& body = bodies[b];
    body.mass = std::max(mass[b], kMinMass);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (inertia[b] + inertia[b].transpose()));
    Eigen::Matrix3d V = eig.eigenvectors();
    if (V.determinant() < 0.0) V.col(2) = -V.col(2);
    body.X_RI.linear() = V;
    body.X_RI.translation() = com[b];
    body.inertia = eig.eigenvalues().cwiseMax(kMinInertia);
  }
  for (int l = 0; l < nl; ++l) {
    LinkPlacement& p = placement[l];
    p.X_IL = to_bt(bodies[p.body].X_RI.inverse() * p.X_RL);
  }

  // Lookup tables from q / rotor indices to bodies.
  body_of_q.assign(nj, -1);
  body_of_roll.assign(nr, -1);
  body_of_pitch.assign(nr, -1);
  for (int b = 1; b < nb; ++b) {
    const Body& body = bodies[b];
    if (body.role == JointRole::Leg) body_of_q[body.index] = b;
    if (body.role == JointRole::GimbalRoll) body_of_roll[body.index] = b;
    if (body.role == JointRole::GimbalPitch) body_of_pitch[body.index] = b;
  }
  for (int k = 0; k < nj; ++k)
    if (body_of_q[k] < 0) throw ModelError(d.source + ": a leg joint is not revolute");
  for (int r = 0; r < nr; ++r)
    if (body_of_roll[r] < 0 || body_of_pitch[r] < 0)
      throw ModelError(d.source + ": a gimbal joint is not revolute");
  for (int c = 0; c < nc; ++c) bodies[placement[d.feet[c].link].body].feet.push_back(c);
  body_of_servo = body_of_q;
  body_of_servo.insert(body_of_servo.end(), body_of_roll.begin(), body_of_roll.end());
  body_of_servo.insert(body_of_servo.end(), body_of_pitch.begin(), body_of_pitch.end());
}

void Multibody::build_shapes() {
  const RobotDescription& d = model.description();
  shapes.clear();
  std::vector<std::vector<std::pair<btTransform, btCollisionShape*>>> parts(bodies.size());
  for (int l = 0; l < model.num_links(); ++l) {
    const LinkPlacement& p = placement[l];
    for (const CollisionShape& s : d.links[l].collisions) {
      std::unique_ptr<btCollisionShape> shape;
      switch (s.type) {
        case CollisionShape::Type::Sphere:
          shape = std::make_unique<btSphereShape>(s.radius);
          break;
        case CollisionShape::Type::Cylinder:  // URDF cylinders lie along their z
          shape = std::make_unique<btCylinderShapeZ>(btVector3(s.radius, s.radius, 0.5 * s.length));
          break;
        case CollisionShape::Type::Box:
          shape = std::make_unique<btBoxShape>(to_bt(Eigen::Vector3d(0.5 * s.size)));
          break;
      }
      parts[p.body].emplace_back(p.X_IL * to_bt(s.X_LS), shape.get());
      shapes.push_back(std::move(shape));
    }
  }
  // One shape at the body frame is used as is; anything else goes into a compound.
  for (size_t b = 0; b < bodies.size(); ++b) {
    const auto& list = parts[b];
    if (list.empty()) continue;
    const btTransform& X = list[0].first;
    const bool at_origin = list.size() == 1 && X.getOrigin().length2() < 1e-24 &&
                           std::abs(X.getRotation().getW()) > 1.0 - 1e-15;
    if (at_origin) {
      bodies[b].shape = list[0].second;
      continue;
    }
    auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(list.size()));
    for (const auto& part : list) compound->addChildShape(part.first, part.second);
    bodies[b].shape = compound.get();
    shapes.push_back(std::move(compound));
  }
  ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
}

void Multibody::destroy_world() {
  if (world) {
    for (auto& c : stops)
      if (c) world->removeMultiBodyConstraint(c.get());
    for (auto& c : colliders)
      if (c) world->removeCollisionObject(c.get());
    if (ground) world->removeCollisionObject(ground.get());
    if (terrain) terrain->remove_from(*world);
    if (mb) world->removeMultiBody(mb.get());
  }
  world.reset();
  solver.reset();
  broadphase.reset();
  dispatcher.reset();
  collision_config.reset();
  colliders.clear();
  stops.clear();
  ground.reset();
  mb.reset();
}

void Multibody::build_world(const RobotState& state, const PhysicsSettings& physics, const BuildOptions& options) {
  destroy_world();
  const RobotDescription& d = model.description();
  collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<btMultiBodyConstraintSolver>();
  world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                                     collision_config.get());
  world->setGravity(to_bt(gravity_W()));
  btContactSolverInfo& info = world->getSolverInfo();
  info.m_numIterations = physics.solver_iterations;
  info.m_leastSquaresResidualThreshold = physics.solver_residual_threshold;
  info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;  // 2-D (cone) friction at the feet

  // Ground: a static plane z = 0, then the terrain's static bodies.
  if (!terrain || terrain->map.geometry().plane) {
    ground = std::make_unique<btCollisionObject>();
    ground->setCollisionShape(ground_shape.get());
    ground->setFriction(physics.ground_friction);
    ground->setRestitution(0.0);
    world->addCollisionObject(ground.get(), btBroadphaseProxy::StaticFilter,
                              btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  }
  if (terrain) terrain->add_to(*world);

  // The multibody: floating base + one revolute link per movable joint.
  const int nlinks = static_cast<int>(bodies.size()) - 1;
  const Body& base = bodies[0];
  mb = std::make_unique<btMultiBody>(nlinks, base.mass, to_bt(base.inertia), false, false);
  for (int b = 1; b <= nlinks; ++b) {
    const Body& body = bodies[b];
    const JointDescription& j = d.joints[body.joint];
    const LinkPlacement& pp = placement[j.parent_link];
    const Body& parent = bodies[pp.body];
    // Joint frame in the parent's Bullet frame, this body's reference frame in its own.
    const Eigen::Isometry3d X_IpJ = parent.X_RI.inverse() * pp.X_RL * j.X_PJ;
    const Eigen::Isometry3d X_IR = body.X_RI.inverse();
    const Eigen::Quaterniond rot_parent_to_this(X_IR.linear() * X_IpJ.linear().transpose());
    mb->setupRevolute(b - 1, body.mass, to_bt(body.inertia), pp.body - 1, to_bt(rot_parent_to_this),
                      to_bt(Eigen::Vector3d(X_IR.linear() * j.axis)),
                      to_bt(Eigen::Vector3d(X_IpJ.translation())),
                      to_bt(Eigen::Vector3d(-X_IR.translation())), true);
    btMultibodyLink& link = mb->getLink(b - 1);
    link.m_flags |= BT_MULTIBODYLINKFLAGS_DISABLE_ALL_PARENT_COLLISION;
    link.m_jointDamping = 0.0;
    link.m_jointFriction = 0.0;
  }
  mb->finalizeMultiDof();
  mb->setLinearDamping(0.0);
  mb->setAngularDamping(0.0);
  mb->setHasSelfCollision(true);
  mb->setUseGyroTerm(true);
  mb->setCanSleep(false);

  // Initial configuration, zero velocities.
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = state.R_WB.normalized().toRotationMatrix();
  X_WB.translation() = state.p_WB;
  mb->setBaseWorldTransform(to_bt(X_WB * bodies[0].X_RI));
  mb->setBaseVel(btVector3(0, 0, 0));
  mb->setBaseOmega(btVector3(0, 0, 0));
  for (int b = 1; b <= nlinks; ++b) {
    const Body& body = bodies[b];
    double angle = 0.0;
    if (body.role == JointRole::Leg) angle = state.q[body.index];
    if (body.role == JointRole::GimbalRoll) angle = state.phi[body.index];
    if (body.role == JointRole::GimbalPitch) angle = state.theta[body.index];
    mb->setJointPos(b - 1, angle);
    mb->setJointVel(b - 1, 0.0);
  }
  world->addMultiBody(mb.get());

  // Joint stops: the URDF range of every movable joint that has one.
  stops.clear();
  if (physics.joint_stops) {
    for (int b = 1; b <= nlinks; ++b) {
      const Body& body = bodies[b];
      if (!(body.lower < body.upper)) continue;
      auto stop = std::make_unique<btMultiBodyJointLimitConstraint>(mb.get(), b - 1, body.lower, body.upper);
      world->addMultiBodyConstraint(stop.get());
      stops.push_back(std::move(stop));
    }
  }

  // Colliders: one per body with shapes, friction on every one.
  colliders.clear();
  for (int b = 0; b <= nlinks; ++b) {
    if (!bodies[b].shape) continue;
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), b - 1);
    col->setCollisionShape(bodies[b].shape);
    col->setFriction(physics.foot_friction);
    col->setRestitution(0.0);
    if (options.contact_stiffness > 0.0)
      col->setContactStiffnessAndDamping(options.contact_stiffness, options.contact_damping);
    if (b == 0)
      mb->setBaseCollider(col.get());
    else
      mb->getLink(b - 1).m_collider = col.get();
    world->addCollisionObject(col.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
    colliders.push_back(std::move(col));
  }
  mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  X_WI.assign(bodies.size(), btTransform::getIdentity());
  X_WF.assign(model.num_rotors(), btTransform::getIdentity());
  update_frames();
  // Articulated inertias of the initial pose (dt = 0: no velocity change), then the gains.
  mb->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r, scratch_v, scratch_mat, false, false,
                                                           false);
  kp_eff.resize(nlinks);
  kd_eff.resize(nlinks);
  q_at_gain_update.resize(nlinks);
  update_servo_gains(physics.dt);
}

// Bullet frame of every body in W, parents first (same recursion as Bullet's own).
void Multibody::update_frames() {
  btQuaternion base_rot = mb->getWorldToBaseRot().inverse();
  X_WI[0] = btTransform(base_rot, mb->getBasePos());
  for (int k = 0; k < mb->getNumLinks(); ++k) {
    const btTransform& parent = X_WI[mb->getParent(k) + 1];
    const btQuaternion R_W_k = parent.getRotation() * mb->getParentToLocalRot(k).inverse();
    X_WI[k + 1] = btTransform(R_W_k, parent.getOrigin() + quatRotate(R_W_k, mb->getRVector(k)));
  }
  const auto& rotors = model.description().rotors;
  for (size_t r = 0; r < rotors.size(); ++r) X_WF[r] = link_world(rotors[r].thrust_link);
}

// The PD torque is explicit (computed from the state at the start of the step), so it is
// stable only while dt M^-1 K_d (plus dt^2 M^-1 K_p / 2) stays well inside the unit circle,
// where M^-1 is the joint block of the floating-base inverse mass matrix. Column k of M^-1
// is the joint-acceleration response to a unit torque at joint k (Bullet's articulated-body
// algorithm, from the inertias of the last step); its absolute sum s_k bounds the spectrum
// (Gershgorin), and each joint's gains are capped so that dt s_k (kd + dt kp / 2) <= 1/2 of
// the limit 2. Heavy joints keep the configured gains; light ones (gimbals, a knee yaw whose
// link hangs along its axis) get the most damping that stays stable.
void Multibody::update_servo_gains(double dt) {
  const int n = mb->getNumLinks();
  for (int k = 0; k < n; ++k) q_at_gain_update[k] = mb->getJointPos(k);
  unit_force.assign(6 + n, 0.0);
  response.assign(6 + n, 0.0);
  for (int k = 0; k < n; ++k) {
    unit_force[6 + k] = 1.0;
    mb->calcAccelerationDeltasMultiDof(unit_force.data(), response.data(), scratch_r, scratch_v);
    unit_force[6 + k] = 0.0;
    double column = 0.0;
    for (int i = 0; i < n; ++i) column += std::abs(response[6 + i]);
    const double s_k = dt * column;  // 1 / s_k is a conservative "inertia over dt"
    const ServoGains& g = bodies[k + 1].gains;
    double kp = g.kp, kd = g.kd;
    if (s_k > 0.0 && std::isfinite(s_k)) {
      kp = std::min(kp, 0.5 / (dt * s_k));                      // dt s kp / 2 <= 1/4
      kd = std::min(kd, (1.0 - 0.5 * dt * s_k * kp) / s_k);
    }
    kp_eff[k] = kp;
    kd_eff[k] = std::max(0.0, kd);
  }
}

void Multibody::apply_force(int body, const btVector3& f_W, const btVector3& p_W, const btVector3& torque_W) {
  // Bullet applies link forces at the COM: move the force from p_W with its moment.
  const btVector3 tau = torque_W + (p_W - X_WI[body].getOrigin()).cross(f_W);
  if (body == 0) {
    mb->addBaseForce(f_W);
    mb->addBaseTorque(tau);
  } else {
    mb->addLinkForce(body - 1, f_W);
    mb->addLinkTorque(body - 1, tau);
  }
}

BaseSample Multibody::true_base(double time) const {
  BaseSample s;
  s.time = time;
  const btTransform X_WB = X_WI[0] * placement[0].X_IL;
  s.p_WB = to_eigen(X_WB.getOrigin());
  s.R_WB = to_eigen(X_WB.getRotation()).normalized();
  const btVector3 w_W = mb->getBaseOmega();
  const btVector3 v_com = mb->getBaseVel();
  s.v_WB = to_eigen(v_com + w_W.cross(X_WB.getOrigin() - X_WI[0].getOrigin()));
  s.w_B = s.R_WB.conjugate() * to_eigen(w_W);
  return s;
}

}  // namespace spidar
