// The Bullet simulation of SPIDAR: ideal servos, thrust, contact readout and external
// wrenches, and the effects and sensors run in the order of their lists. See
// spidar/sim/simulation.hpp for the contract; the multibody itself is multibody.cpp.
#include "spidar/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "multibody.hpp"

namespace spidar {
namespace {

void check_finite(const Eigen::VectorXd& v, const char* where, const char* field) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream os;
      os << where << ": " << field << "[" << i << "] is " << v[i] << " (must be finite)";
      throw ModelError(os.str());
    }
  }
}

void check_size(const Eigen::VectorXd& v, Eigen::Index n, const char* where, const char* field) {
  if (v.size() != n) {
    std::ostringstream os;
    os << where << ": " << field << " must have size " << n << ", got " << v.size();
    throw ModelError(os.str());
  }
}

void check_vector(const Eigen::VectorXd& v, Eigen::Index n, const char* where, const char* field) {
  check_size(v, n, where, field);
  check_finite(v, where, field);
}

// Servo-gain caps are refreshed when some joint has moved this far since the last refresh
// (they depend on the joint angles only, not on the base pose).
constexpr double kGainUpdateAngle = 0.05;  // rad

}  // namespace

RobotState SimulationState::robot_state() const {
  RobotState s;
  robot_state(s);
  return s;
}

void SimulationState::robot_state(RobotState& out) const {
  out.p_WB = p_WB;
  out.R_WB = R_WB;
  out.q = q;
  out.phi = phi;
  out.theta = theta;
}

double base_height_on_ground(const RobotModel& model, const RobotState& state) {
  if (model.num_feet() == 0) throw ModelError("base_height_on_ground: the robot has no feet");
  RobotState s = state;
  s.p_WB.setZero();
  ModelData data(model);
  update(model, s, data);
  return -data.contact_position_W.row(2).minCoeff();
}

double base_height_on_terrain(const RobotModel& model, const RobotState& state, const TerrainMap& map) {
  if (model.num_feet() == 0) throw ModelError("base_height_on_terrain: the robot has no feet");
  RobotState s = state;
  s.p_WB.z() = 0.0;
  ModelData data(model);
  update(model, s, data);
  const auto& feet = model.description().feet;
  double z = -std::numeric_limits<double>::infinity();
  for (int c = 0; c < model.num_feet(); ++c) {
    // The sphere's centre above its lowest point; clear of the surface plane under the centre.
    const double r = feet[c].radius;
    const Eigen::Vector3d centre = data.contact_position_W.col(c) + Eigen::Vector3d(0.0, 0.0, r);
    const TerrainSample ground = map.sample(centre.x(), centre.y());
    if (!ground.found) {
      std::ostringstream os;
      os << "base_height_on_terrain: no ground under foot " << c << " at (" << centre.x() << ", " << centre.y() << ")";
      throw ModelError(os.str());
    }
    z = std::max(z, ground.height + r / ground.normal.z() - centre.z());
  }
  return z;
}

// ---------------------------------------------------------------------------------------
// Implementation: the physics, the commands and the components; View is what the components see.

struct Simulation::Impl {
  const RobotModel& model;
  const SimulationConfig cfg;
  int nj = 0, nr = 0, nc = 0;
  std::unique_ptr<TerrainBodies> terrain;  // null for the plane alone; outlives the multibody's world
  TerrainMap plane_map;                    // the map of the plane alone
  Multibody multibody;
  BuildOptions options;            // what the multibody is built from (after the effects' configure)
  ComponentSet effects, sensors;   // those that are on, in their lists' order

  // Commands and actuator states.
  Eigen::VectorXd q_sent;          // the last leg-joint targets given
  Eigen::VectorXd q_target, phi_target, theta_target, thrust_cmd, tau_ff;
  Eigen::VectorXd q_set, phi_set, theta_set;   // rate-limited setpoints
  Eigen::VectorXd thrust_applied;
  Eigen::VectorXd tau_q, tau_phi, tau_theta;   // applied servo torques
  RotorThrust rotors;              // the thrust pipeline's workspace
  struct Wrench {
    int link;
    Eigen::Vector3d force_W, torque_W, p_LoP_L;
  };
  std::vector<Wrench> wrenches;

  long long steps = 0;
  bool diverged = false;
  std::string divergence;
  mutable Eigen::Matrix3Xd contact_weighted;  // foot_contacts' workspaces
  mutable Eigen::VectorXd contact_weight;
  mutable Eigen::Matrix3Xd contact_normals;

  Impl(const RobotModel& m, const SimulationConfig& c) : model(m), cfg(c), multibody(m) {}

  void reset_to(const RobotState& state, const Eigen::VectorXd& thrust);
  void apply_servos();
  void apply_rotors();
  void apply_wrenches();
  void check_divergence();

  // What the components see of the simulation.
  struct View final : SimView {
    Impl& s;
    explicit View(Impl& impl) : s(impl) {}
    const RobotModel& model() const override { return s.model; }
    double dt() const override { return s.cfg.dt; }
    long long steps() const override { return s.steps; }
    BaseSample base() const override { return s.multibody.true_base(static_cast<double>(s.steps) * s.cfg.dt); }
    Eigen::Vector3d base_com_velocity() const override { return to_eigen(s.multibody.mb->getBaseVel()); }
    double joint_angle(int servo) const override { return s.multibody.mb->getJointPos(s.multibody.body_of_servo[servo] - 1); }
    double joint_rate(int servo) const override { return s.multibody.mb->getJointVel(s.multibody.body_of_servo[servo] - 1); }
    void servo_encoder(int servo, double& angle, double& rate) const override {
      if (s.effects.servo_law) {
        s.effects.servo_law->servo_encoder(servo, joint_rate(servo), angle, rate);
      } else {
        angle = joint_angle(servo);
        rate = joint_rate(servo);
      }
    }
    Eigen::Isometry3d rotor_pose(int rotor) const override { return to_eigen(s.multibody.X_WF[rotor]); }
    double ground_height(double x, double y) const override {
      return s.terrain ? s.terrain->map.height(x, y) : 0.0;
    }
    int body_of_link(int link) const override { return s.multibody.placement[link].body; }
    Eigen::Isometry3d link_in_body(int link) const override { return to_eigen(s.multibody.placement[link].X_IL); }
    Eigen::Isometry3d body_pose(int body) const override { return to_eigen(s.multibody.X_WI[body]); }
    Eigen::Vector3d point_in_body(int body, const Eigen::Vector3d& p_W) const override {
      return to_eigen(s.multibody.X_WI[body].inverse() * to_bt(p_W));
    }
    Eigen::Vector3d direction_in_body(int body, const Eigen::Vector3d& d_W) const override {
      return to_eigen(s.multibody.X_WI[body].inverse().getBasis() * to_bt(d_W));
    }
    void add_base_force(const Eigen::Vector3d& f_W) override { s.multibody.mb->addBaseForce(to_bt(f_W)); }
    void add_body_force(int body, const Eigen::Vector3d& d_I, double magnitude, const Eigen::Vector3d& p_I) override {
      const btTransform& X = s.multibody.X_WI[body];
      s.multibody.apply_force(body, X.getBasis() * to_bt(d_I) * magnitude, X * to_bt(p_I), btVector3(0, 0, 0));
    }
  };
  View view{*this};
};

// Every servo: the ideal PD below, or the servo law of an effect (DynamixelServos).
void Simulation::Impl::apply_servos() {
  btMultiBody& mb = *multibody.mb;
  Component* law = effects.servo_law;
  const double dt = cfg.dt;
  auto servo = [&](int s, double target, double& setpoint, double ff) {
    const int b = multibody.body_of_servo[s];
    const Body& body = multibody.bodies[b];
    const double q = mb.getJointPos(b - 1), qd = mb.getJointVel(b - 1);
    const double kp = multibody.kp_eff[b - 1], kd = multibody.kd_eff[b - 1];
    double tau;
    if (law) {
      tau = law->servo_torque({s, target, q, qd, ff, kp, kd, body.gains.kp, body.gains.kd, dt}, setpoint);
    } else {
      // The setpoint moves toward the target no faster than the speed limit.
      const double step_max = body.velocity > 0.0 ? body.velocity * dt : std::numeric_limits<double>::infinity();
      const double delta = std::clamp(target - setpoint, -step_max, step_max);
      setpoint += delta;
      tau = kp * (setpoint - q) + kd * (delta / dt - qd) + ff;
      if (body.effort > 0.0) tau = std::clamp(tau, -body.effort, body.effort);
    }
    mb.addJointTorque(b - 1, tau);
    return tau;
  };
  for (int k = 0; k < nj; ++k) tau_q[k] = servo(k, q_target[k], q_set[k], tau_ff[k]);
  for (int r = 0; r < nr; ++r) {
    tau_phi[r] = servo(nj + r, phi_target[r], phi_set[r], 0.0);
    tau_theta[r] = servo(nj + nr + r, theta_target[r], theta_set[r], 0.0);
  }
}

// The thrust pipeline (its order: effects/effects.hpp), then the force along +z of thrust{i}
// at its frame origin.
void Simulation::Impl::apply_rotors() {
  const auto& desc = model.description().rotors;
  for (int r = 0; r < nr; ++r) rotors.max_thrust[r] = desc[r].max_thrust;
  for (Component* c : effects.limit_thrust) c->limit_thrust(rotors, view);
  for (int r = 0; r < nr; ++r) rotors.thrust[r] = std::clamp(thrust_cmd[r], 0.0, rotors.max_thrust[r]);
  for (Component* c : effects.rotor_response) c->rotor_response(rotors, view);
  for (int r = 0; r < nr; ++r) rotors.thrust[r] = std::clamp(rotors.thrust[r], 0.0, rotors.max_thrust[r]);
  for (Component* c : effects.scale_thrust) c->scale_thrust(rotors, view);
  for (int r = 0; r < nr; ++r) {
    const double lambda = rotors.thrust[r];
    thrust_applied[r] = lambda;
    if (lambda == 0.0) continue;
    for (Component* c : effects.rotor_push) c->rotor_push(r, lambda, view);
    const btTransform& X_WF = multibody.X_WF[r];
    multibody.apply_force(multibody.placement[desc[r].thrust_link].body, X_WF.getBasis().getColumn(2) * lambda,
                          X_WF.getOrigin(), btVector3(0, 0, 0));
  }
}

void Simulation::Impl::apply_wrenches() {
  for (Component* c : effects.body_wrench) c->body_wrench(view);
  for (const Wrench& w : wrenches) {
    const btTransform X_WL = multibody.link_world(w.link);
    multibody.apply_force(multibody.placement[w.link].body, to_bt(w.force_W), X_WL * to_bt(w.p_LoP_L),
                          to_bt(w.torque_W));
  }
}

void Simulation::Impl::check_divergence() {
  const RobotDescription& d = model.description();
  const btMultiBody& mb = *multibody.mb;
  const double t = static_cast<double>(steps) * cfg.dt;
  auto fail = [&](const std::string& body, const std::string& what) {
    std::ostringstream os;
    os << "simulation diverged at t = " << t << " s (step " << steps << "): " << body << ": " << what
       << "; reset() to continue";
    diverged = true;
    divergence = os.str();
    throw SimulationError(divergence);
  };
  const btVector3 p = mb.getBasePos(), v = mb.getBaseVel(), w = mb.getBaseOmega();
  const btQuaternion R = mb.getWorldToBaseRot();
  const std::string base = "base '" + d.links[0].name + "'";
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(p[i]) || !std::isfinite(v[i]) || !std::isfinite(w[i]))
      fail(base, "position or velocity is not finite");
  if (!std::isfinite(R.x()) || !std::isfinite(R.y()) || !std::isfinite(R.z()) || !std::isfinite(R.w()))
    fail(base, "orientation is not finite");
  if (v.length() > cfg.max_base_speed) {
    std::ostringstream os;
    os << "speed " << v.length() << " m/s exceeds max_base_speed " << cfg.max_base_speed;
    fail(base, os.str());
  }
  if (w.length() > cfg.max_base_angular_speed) {
    std::ostringstream os;
    os << "angular speed " << w.length() << " rad/s exceeds max_base_angular_speed "
       << cfg.max_base_angular_speed;
    fail(base, os.str());
  }
  for (int k = 0; k < mb.getNumLinks(); ++k) {
    const double q = mb.getJointPos(k), qd = mb.getJointVel(k);
    if (std::isfinite(q) && std::isfinite(qd) && std::abs(qd) <= cfg.max_joint_speed) continue;
    const Body& body = multibody.bodies[k + 1];
    const std::string name = "joint '" + d.joints[body.joint].name + "' (link '" +
                             d.links[body.ref_link].name + "')";
    std::ostringstream os;
    if (!std::isfinite(q) || !std::isfinite(qd))
      os << "angle or rate is not finite";
    else
      os << "rate " << qd << " rad/s exceeds max_joint_speed " << cfg.max_joint_speed
         << " (servo gains too stiff for this dt?)";
    fail(name, os.str());
  }
}

// ---------------------------------------------------------------------------------------
// Simulation

Simulation::Simulation(const RobotModel& model, const SimulationConfig& config, const Terrain& terrain)
    : model_(&model), impl_() {
  config.validate();
  terrain.validate();
  impl_ = std::make_unique<Impl>(*model_, config);
  Impl& s = *impl_;
  if (!terrain.flat()) {
    s.terrain = std::make_unique<TerrainBodies>(terrain);
    s.multibody.terrain = s.terrain.get();
  }
  const SimulationConfig& cfg = s.cfg;
  s.nj = model.num_joints();
  s.nr = model.num_rotors();
  s.nc = model.num_feet();
  s.effects = Effects::build(cfg, model);
  s.sensors = Sensors::build(cfg, model);

  // What the multibody is built from: the URDF and the ideal servo gains, as the effects change them.
  const RobotDescription& d = model.description();
  for (const LinkDescription& link : d.links) s.options.inertials.push_back(link.inertial);
  s.options.joint_gains = cfg.joint_gains;
  s.options.gimbal_roll_gains = cfg.gimbal_roll_gains;
  s.options.gimbal_pitch_gains = cfg.gimbal_pitch_gains;
  for (ComponentSet* set : {&s.effects, &s.sensors})
    for (Component* c : set->configure) c->configure(s.options);
  s.multibody.build_bodies(s.options);
  s.multibody.build_shapes();
  for (ComponentSet* set : {&s.effects, &s.sensors})
    for (Component* c : set->attach) c->attach(s.view);

  s.rotors.max_thrust.resize(s.nr);
  s.rotors.thrust.resize(s.nr);
  set_seed(cfg.seed);
  RobotState neutral = model.neutral_state();
  if (s.nc > 0)
    neutral.p_WB.z() = s.terrain ? base_height_on_terrain(model, neutral, s.terrain->map)
                                 : base_height_on_ground(model, neutral);
  reset(neutral);
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::reset(const RobotState& state) { impl_->reset_to(state, Eigen::VectorXd::Zero(impl_->nr)); }

void Simulation::reset(const RobotState& state, const Eigen::VectorXd& thrust) {
  check_vector(thrust, impl_->nr, "reset", "thrust");
  const auto& rotors = model_->description().rotors;
  Eigen::VectorXd running(impl_->nr);
  for (int r = 0; r < impl_->nr; ++r) running[r] = std::clamp(thrust[r], 0.0, rotors[r].max_thrust);
  impl_->reset_to(state, running);
  impl_->thrust_cmd = running;
  impl_->thrust_applied = running;
}

void Simulation::Impl::reset_to(const RobotState& state, const Eigen::VectorXd& thrust) {
  model.check_state(state);
  if (!(std::abs(state.R_WB.norm() - 1.0) < 1e-6)) {
    std::ostringstream os;
    os << "reset: R_WB must be a unit quaternion, its norm is " << state.R_WB.norm();
    throw ModelError(os.str());
  }
  // Angles must lie inside the URDF range.
  const RobotDescription& d = model.description();
  for (size_t b = 1; b < multibody.bodies.size(); ++b) {
    const Body& body = multibody.bodies[b];
    const double angle = body.role == JointRole::Leg          ? state.q[body.index]
                         : body.role == JointRole::GimbalRoll ? state.phi[body.index]
                                                              : state.theta[body.index];
    if (body.lower < body.upper && (angle < body.lower - 1e-12 || angle > body.upper + 1e-12)) {
      std::ostringstream os;
      os << "reset: joint '" << d.joints[body.joint].name << "' angle " << angle
         << " rad is outside its range [" << body.lower << ", " << body.upper << "]";
      throw ModelError(os.str());
    }
  }

  multibody.build_world(state, cfg, options);
  steps = 0;
  diverged = false;
  divergence.clear();
  q_sent = state.q;
  q_target = state.q;
  phi_target = state.phi;
  theta_target = state.theta;
  q_set = state.q;
  phi_set = state.phi;
  theta_set = state.theta;
  thrust_cmd.setZero(nr);
  thrust_applied.setZero(nr);
  tau_ff.setZero(nj);
  tau_q.setZero(nj);
  tau_phi.setZero(nr);
  tau_theta.setZero(nr);
  wrenches.clear();
  // The components, sensors included: they read the reset state without noise (no draw: a
  // reset does not move the streams).
  const ResetState reset{state, thrust};
  for (ComponentSet* set : {&effects, &sensors})
    for (Component* c : set->reset) c->reset(reset, view);
}

void Simulation::set_seed(std::uint64_t seed) {
  for (ComponentSet* set : {&impl_->effects, &impl_->sensors})
    for (Component* c : set->restart) c->restart(seed);
}

void Simulation::step(int n) {
  Impl& s = *impl_;
  if (n < 0) throw ModelError("step: n must be non-negative, got " + std::to_string(n));
  if (s.diverged) throw SimulationError(s.divergence);
  btMultiBody& mb = *s.multibody.mb;
  for (int i = 0; i < n; ++i) {
    // Actuators from the state at the start of the step, then one Bullet step.
    mb.clearForcesAndTorques();
    s.q_target = s.q_sent;
    JointCommands commands{s.q_sent, s.q_target};
    for (Component* c : s.effects.command) c->command(commands, s.view);
    s.apply_servos();
    for (Component* c : s.effects.prepare) c->prepare(s.view);
    s.apply_rotors();
    s.apply_wrenches();
    s.multibody.world->stepSimulation(s.cfg.dt, 0, s.cfg.dt);
    ++s.steps;
    s.check_divergence();
    s.multibody.update_frames();
    for (int k = 0; k < mb.getNumLinks(); ++k) {
      if (std::abs(mb.getJointPos(k) - s.multibody.q_at_gain_update[k]) > kGainUpdateAngle) {
        s.multibody.update_servo_gains(s.cfg.dt);
        break;
      }
    }
    // Sensing, from the state at the step's end.
    for (ComponentSet* set : {&s.effects, &s.sensors})
      for (Component* c : set->sample) c->sample(s.view);
  }
}

const SimulationConfig& Simulation::config() const { return impl_->cfg; }
const TerrainMap& Simulation::terrain() const { return impl_->terrain ? impl_->terrain->map : impl_->plane_map; }

TerrainHit Simulation::cast_terrain_ray(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W) const {
  check_vector(from_W, 3, "cast_terrain_ray", "from_W");
  check_vector(to_W, 3, "cast_terrain_ray", "to_W");
  const btVector3 from = to_bt(from_W), to = to_bt(to_W);
  btCollisionWorld::ClosestRayResultCallback ray(from, to);
  ray.m_collisionFilterGroup = btBroadphaseProxy::DefaultFilter;
  ray.m_collisionFilterMask = btBroadphaseProxy::StaticFilter;  // the ground bodies only
  impl_->multibody.world->rayTest(from, to, ray);
  TerrainHit out;
  if (!ray.hasHit()) return out;
  out.hit = true;
  out.point = to_eigen(ray.m_hitPointWorld);
  out.normal = to_eigen(ray.m_hitNormalWorld).normalized();
  return out;
}
double Simulation::dt() const { return impl_->cfg.dt; }
double Simulation::time() const { return static_cast<double>(impl_->steps) * impl_->cfg.dt; }
long long Simulation::step_count() const { return impl_->steps; }

void Simulation::set_joint_targets(const Eigen::VectorXd& q) {
  Impl& s = *impl_;
  check_vector(q, s.nj, "set_joint_targets", "q");
  for (int k = 0; k < s.nj; ++k) {
    const Body& b = s.multibody.bodies[s.multibody.body_of_q[k]];
    s.q_sent[k] = b.lower < b.upper ? std::clamp(q[k], b.lower, b.upper) : q[k];
  }
}

void Simulation::set_gimbal_targets(const Eigen::VectorXd& phi, const Eigen::VectorXd& theta) {
  Impl& s = *impl_;
  check_vector(phi, s.nr, "set_gimbal_targets", "phi");
  check_vector(theta, s.nr, "set_gimbal_targets", "theta");
  for (int r = 0; r < s.nr; ++r) {
    const Body& br = s.multibody.bodies[s.multibody.body_of_roll[r]];
    const Body& bp = s.multibody.bodies[s.multibody.body_of_pitch[r]];
    s.phi_target[r] = br.lower < br.upper ? std::clamp(phi[r], br.lower, br.upper) : phi[r];
    s.theta_target[r] = bp.lower < bp.upper ? std::clamp(theta[r], bp.lower, bp.upper) : theta[r];
  }
}

void Simulation::set_thrusts(const Eigen::VectorXd& thrust) {
  check_vector(thrust, impl_->nr, "set_thrusts", "thrust");
  impl_->thrust_cmd = thrust;
}

void Simulation::set_joint_feedforward(const Eigen::VectorXd& tau) {
  check_vector(tau, impl_->nj, "set_joint_feedforward", "tau");
  impl_->tau_ff = tau;
}

void Simulation::set_external_wrench(const std::string& link, const Eigen::Vector3d& force_W,
                                     const Eigen::Vector3d& torque_W, const Eigen::Vector3d& p_LoP_L) {
  const int l = model_->description().link_index(link);
  if (l < 0) throw ModelError("set_external_wrench: unknown link '" + link + "'");
  check_vector(force_W, 3, "set_external_wrench", "force_W");
  check_vector(torque_W, 3, "set_external_wrench", "torque_W");
  check_vector(p_LoP_L, 3, "set_external_wrench", "p_LoP_L");
  Impl& s = *impl_;
  for (auto& w : s.wrenches) {
    if (w.link == l) {
      w = {l, force_W, torque_W, p_LoP_L};
      return;
    }
  }
  s.wrenches.push_back({l, force_W, torque_W, p_LoP_L});
}

void Simulation::clear_external_wrenches() { impl_->wrenches.clear(); }

SimulationState Simulation::state() const {
  SimulationState out;
  state(out);
  return out;
}

void Simulation::state(SimulationState& out) const {
  const Impl& s = *impl_;
  const BaseSample b = s.view.base();
  out.time = b.time;
  out.p_WB = b.p_WB;
  out.R_WB = b.R_WB;
  out.v_WB = b.v_WB;
  out.w_B = b.w_B;
  out.q.resize(s.nj);
  out.q_dot.resize(s.nj);
  out.phi.resize(s.nr);
  out.phi_dot.resize(s.nr);
  out.theta.resize(s.nr);
  out.theta_dot.resize(s.nr);
  for (int k = 0; k < s.nj; ++k) {
    out.q[k] = s.multibody.mb->getJointPos(s.multibody.body_of_q[k] - 1);
    out.q_dot[k] = s.multibody.mb->getJointVel(s.multibody.body_of_q[k] - 1);
  }
  for (int r = 0; r < s.nr; ++r) {
    out.phi[r] = s.multibody.mb->getJointPos(s.multibody.body_of_roll[r] - 1);
    out.phi_dot[r] = s.multibody.mb->getJointVel(s.multibody.body_of_roll[r] - 1);
    out.theta[r] = s.multibody.mb->getJointPos(s.multibody.body_of_pitch[r] - 1);
    out.theta_dot[r] = s.multibody.mb->getJointVel(s.multibody.body_of_pitch[r] - 1);
  }
}

SensorReadings Simulation::sensors() const {
  SensorReadings out;
  sensors(out);
  return out;
}

void Simulation::sensors(SensorReadings& out) const { Sensors::read(impl_->sensors, impl_->view, out); }

std::vector<Eigen::Isometry3d> Simulation::link_poses() const {
  std::vector<Eigen::Isometry3d> out(model_->num_links());
  for (int l = 0; l < model_->num_links(); ++l) out[l] = to_eigen(impl_->multibody.link_world(l));
  return out;
}

Eigen::Isometry3d Simulation::link_pose(const std::string& link) const {
  const int l = model_->description().link_index(link);
  if (l < 0) throw ModelError("link_pose: unknown link '" + link + "'");
  return to_eigen(impl_->multibody.link_world(l));
}

FootContacts Simulation::foot_contacts() const {
  FootContacts out;
  foot_contacts(out);
  return out;
}

void Simulation::foot_contacts(FootContacts& out) const {
  const Impl& s = *impl_;
  const RobotDescription& d = model_->description();
  out.force_W.setZero(3, s.nc);
  out.normal.setZero(s.nc);
  out.normal_W.setZero(3, s.nc);
  out.normal_W.row(2).setOnes();
  out.tangential_W.setZero(3, s.nc);
  out.point_W.setZero(3, s.nc);
  out.in_contact.assign(s.nc, false);
  out.other_force_W.setZero();
  Eigen::Matrix3Xd& weighted = s.contact_weighted;  // workspaces: the force-weighted points
  Eigen::VectorXd& weight = s.contact_weight;
  weighted.setZero(3, s.nc);
  weight.setZero(s.nc);
  Eigen::Matrix3Xd& normals = s.contact_normals;
  normals.setZero(3, s.nc);
  if (s.steps == 0) return;  // no solve yet

  const double inv_dt = 1.0 / s.cfg.dt;
  const int nm = s.multibody.dispatcher->getNumManifolds();
  for (int i = 0; i < nm; ++i) {
    const btPersistentManifold* m = s.multibody.dispatcher->getManifoldByIndexInternal(i);
    // The ground is every static body that is not the robot's (the plane and the terrain).
    const bool ground0 = !btMultiBodyLinkCollider::upcast(m->getBody0());
    const bool ground1 = !btMultiBodyLinkCollider::upcast(m->getBody1());
    if (ground0 == ground1) continue;  // self-collision (or nothing to do with the ground)
    const auto* col = btMultiBodyLinkCollider::upcast(ground0 ? m->getBody1() : m->getBody0());
    if (!col) continue;
    const Body& body = s.multibody.bodies[col->m_link + 1];
    // Impulses act on body 0 along the normal on B and the friction directions.
    const double sign = ground0 ? -1.0 : 1.0;
    for (int j = 0; j < m->getNumContacts(); ++j) {
      const btManifoldPoint& pt = m->getContactPoint(j);
      const btVector3 f = sign * inv_dt *
                          (pt.m_normalWorldOnB * pt.m_appliedImpulse +
                           pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                           pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2);
      const btVector3 p = ground0 ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA();
      // The foot whose sphere holds the point, if any.
      int foot = -1;
      for (int c : body.feet) {
        const FootDescription& fd = d.feet[c];
        const btVector3 centre = s.multibody.link_world(fd.link) * to_bt(fd.center);
        if ((p - centre).length() <= fd.radius + 1e-3) foot = c;
      }
      const Eigen::Vector3d fe = to_eigen(f);
      if (foot < 0) {
        out.other_force_W += fe;
        continue;
      }
      out.force_W.col(foot) += fe;
      out.in_contact[foot] = true;
      const double w = std::max(fe.z(), 0.0) + 1e-12;
      weighted.col(foot) += w * to_eigen(p);
      weight[foot] += w;
      if (s.terrain) normals.col(foot) += (w * sign) * to_eigen(pt.m_normalWorldOnB);
    }
  }
  for (int c = 0; c < s.nc; ++c) {
    if (s.terrain && normals.col(c).squaredNorm() > 0.0) out.normal_W.col(c) = normals.col(c).normalized();
    // On the plane the normal is +z exactly: its component is f_z, as it always was.
    out.normal[c] = s.terrain ? out.force_W.col(c).dot(out.normal_W.col(c)) : out.force_W(2, c);
    out.tangential_W.col(c) = out.force_W.col(c) - out.normal[c] * out.normal_W.col(c);
    if (weight[c] > 0.0) out.point_W.col(c) = weighted.col(c) / weight[c];
  }
}

const Eigen::VectorXd& Simulation::applied_joint_torques() const { return impl_->tau_q; }
const Eigen::VectorXd& Simulation::applied_gimbal_roll_torques() const { return impl_->tau_phi; }
const Eigen::VectorXd& Simulation::applied_gimbal_pitch_torques() const { return impl_->tau_theta; }
const Eigen::VectorXd& Simulation::applied_thrusts() const { return impl_->thrust_applied; }
const Eigen::VectorXd& Simulation::joint_setpoints() const { return impl_->q_set; }
const Eigen::VectorXd& Simulation::gimbal_roll_setpoints() const { return impl_->phi_set; }
const Eigen::VectorXd& Simulation::gimbal_pitch_setpoints() const { return impl_->theta_set; }

Eigen::VectorXd Simulation::effective_kp_joints() const {
  Eigen::VectorXd k(impl_->nj);
  for (int j = 0; j < impl_->nj; ++j) k[j] = impl_->multibody.kp_eff[impl_->multibody.body_of_q[j] - 1];
  return k;
}

Eigen::VectorXd Simulation::effective_kd_joints() const {
  Eigen::VectorXd k(impl_->nj);
  for (int j = 0; j < impl_->nj; ++j) k[j] = impl_->multibody.kd_eff[impl_->multibody.body_of_q[j] - 1];
  return k;
}

Eigen::VectorXd Simulation::effective_kd_gimbal_roll() const {
  Eigen::VectorXd k(impl_->nr);
  for (int r = 0; r < impl_->nr; ++r) k[r] = impl_->multibody.kd_eff[impl_->multibody.body_of_roll[r] - 1];
  return k;
}

Eigen::VectorXd Simulation::effective_kd_gimbal_pitch() const {
  Eigen::VectorXd k(impl_->nr);
  for (int r = 0; r < impl_->nr; ++r) k[r] = impl_->multibody.kd_eff[impl_->multibody.body_of_pitch[r] - 1];
  return k;
}

double Simulation::total_mass() const {
  double m = 0.0;
  for (const Body& b : impl_->multibody.bodies) m += b.mass;
  return m;
}

Eigen::Vector3d Simulation::linear_momentum() const {
  const Impl& s = *impl_;
  const int n = s.multibody.mb->getNumLinks();
  // Bullet's body frames sit at the COMs; the tree velocities are in each body's own axes.
  std::vector<btVector3> omega(n + 1), vel(n + 1);
  s.multibody.mb->compTreeLinkVelocities(omega.data(), vel.data());
  btVector3 p = s.multibody.mb->getBaseMass() * s.multibody.mb->getBaseVel();
  for (int k = 0; k < n; ++k) p += s.multibody.mb->getLinkMass(k) * (s.multibody.X_WI[k + 1].getBasis() * vel[k + 1]);
  return to_eigen(p);
}

Eigen::VectorXd Simulation::downwash_blocked_fraction() const {
  if (const Downwash* d = impl_->effects.find<Downwash>()) return d->blocked_fraction();
  return Eigen::VectorXd::Zero(impl_->nr);
}

int Simulation::num_bullet_links() const { return static_cast<int>(impl_->multibody.bodies.size()) - 1; }

}  // namespace spidar
