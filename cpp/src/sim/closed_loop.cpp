#include "spidar/sim/closed_loop.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

namespace spidar {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Vector3d rpy(const Eigen::Matrix3d& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
          std::atan2(R(1, 0), R(0, 0))};
}

// Smooth 0 -> 1 over [0, 1] with zero end velocities.
double cosine_profile(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return 0.5 * (1.0 - std::cos(M_PI * s));
}

// Turns the planners' step changes of the joint targets into minimum-jerk segments whose
// peak rate is `speed`, so the servos start and stop without overshoot and the planned
// acceleration (allocated with joint_motion_feedforward) has no steps; slow continuous
// changes (the torso shift) pass through.
class JointSmoother {
 public:
  JointSmoother(const Eigen::VectorXd& q, double speed) : from_(q), to_(q), cmd_(q), speed_(speed) {}
  const Eigen::VectorXd& update(double t, const Eigen::VectorXd& raw) {
    constexpr double kStep = 1e-3;  // rad: larger jumps start a segment
    const bool moving = t < t0_ + duration_;
    if ((raw - (moving ? to_ : cmd_)).cwiseAbs().maxCoeff() > kStep) {
      from_ = cmd_;
      to_ = raw;
      t0_ = t;
      duration_ = 1.875 * (to_ - from_).cwiseAbs().maxCoeff() / speed_;
    } else if (!moving) {
      cmd_ = raw;
      return cmd_;
    }
    cmd_ = from_ + min_jerk_profile((t - t0_) / duration_) * (to_ - from_);
    return cmd_;
  }
  /// Rate of the current segment at time t (zero outside it), rad/s.
  void velocity(double t, Eigen::VectorXd& v) const {
    const double u = duration_ > 0.0 ? (t - t0_) / duration_ : 1.0;
    v = (min_jerk_rate(u) / std::max(duration_, 1e-12)) * (to_ - from_);
  }

 private:
  Eigen::VectorXd from_, to_, cmd_;
  double speed_, t0_ = 0.0, duration_ = 0.0;
};

bool is_aerial(ScenarioKind k) { return k == ScenarioKind::Hover || k == ScenarioKind::AerialTransformation; }

// Preallocated log rows; truncated to the ticks actually run at the end.
void size_log(ClosedLoopLog& log, int n, int nj, int nr, int nc) {
  log.time.setZero(n);
  log.mode.setZero(n);
  for (Eigen::MatrixXd* m : {&log.cog_position, &log.cog_target, &log.base_position, &log.base_target,
                             &log.base_rpy, &log.position_error, &log.rotation_error})
    m->setZero(n, 3);
  for (Eigen::MatrixXd* m : {&log.q, &log.q_target, &log.joint_torque, &log.joint_torque_peak,
                             &log.joint_torque_command})
    m->setZero(n, nj);
  for (Eigen::MatrixXd* m : {&log.thrust_command, &log.thrust, &log.phi, &log.theta, &log.phi_target,
                             &log.theta_target})
    m->setZero(n, nr);
  log.stance.setZero(n, nc);
  log.contact_normal.setZero(n, nc);
  log.contact_force.setZero(n, 3 * nc);
  log.contact_force_command.setZero(n, 3 * nc);
  log.gait_phase.setConstant(n, -1);
  log.gait_cycle.setZero(n);
  log.allocation_status.setZero(n);
  log.allocation_residual.setZero(n);
  log.allocation_iterations.setZero(n);
}

void truncate_log(ClosedLoopLog& log, int n) {
  for (Eigen::VectorXd* v : {&log.time, &log.allocation_residual}) v->conservativeResize(n);
  for (Eigen::VectorXi* v : {&log.mode, &log.gait_phase, &log.gait_cycle, &log.allocation_status,
                             &log.allocation_iterations})
    v->conservativeResize(n);
  for (Eigen::MatrixXd* m : {&log.cog_position, &log.cog_target, &log.base_position, &log.base_target,
                             &log.base_rpy, &log.position_error, &log.rotation_error, &log.q, &log.q_target,
                             &log.joint_torque, &log.joint_torque_peak, &log.joint_torque_command, &log.thrust_command, &log.thrust, &log.phi, &log.theta,
                             &log.phi_target, &log.theta_target, &log.contact_normal, &log.contact_force,
                             &log.contact_force_command})
    m->conservativeResize(n, Eigen::NoChange);
  log.stance.conservativeResize(n, Eigen::NoChange);
}

}  // namespace

bool Scenario::starts_on_ground() const { return !is_aerial(kind); }

void Scenario::validate(const RobotModel& model) const {
  auto positive = [](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << "scenario." << field << " must be positive and finite, got " << v;
      throw ModelError(os.str());
    }
  };
  positive(duration, "duration");
  positive(control_rate, "control_rate");
  positive(transform_time, "transform_time");
  positive(takeoff_time, "takeoff_time");
  positive(takeoff_gain_ramp, "takeoff_gain_ramp");
  if (!(joint_torque_reserve >= 0.0) || joint_torque_reserve >= terrestrial_torque_bound(model, *this)) {
    std::ostringstream os;
    os << "scenario.joint_torque_reserve " << joint_torque_reserve << " N m must be >= 0 and below the terrestrial "
       << "joint torque bound " << terrestrial_torque_bound(model, *this) << " N m";
    throw ModelError(os.str());
  }
  for (size_t i = 0; i < external_wrenches.size(); ++i) {
    const ExternalWrench& w = external_wrenches[i];
    std::ostringstream where;
    where << "scenario.external_wrenches[" << i << "]";
    if (model.description().link_index(w.link) < 0)
      throw ModelError(where.str() + ".link '" + w.link + "' is not a link of " + model.description().source);
    if (!w.force_W.allFinite() || !w.torque_W.allFinite() || !w.point_L.allFinite() || !std::isfinite(w.start) ||
        std::isnan(w.stop) || !(w.stop > w.start))
      throw ModelError(where.str() + ": force, torque and point must be finite and start < stop");
    for (size_t j = 0; j < i; ++j)
      if (external_wrenches[j].link == w.link)
        throw ModelError(where.str() + ".link '" + w.link + "' already has a wrench (one per link)");
  }
  if (!(preroll_time >= 0.0) || !std::isfinite(preroll_time))
    throw ModelError("scenario.preroll_time must be >= 0 and finite");
  if (!(load_transfer_time >= 0.0) || !std::isfinite(load_transfer_time))
    throw ModelError("scenario.load_transfer_time must be >= 0 and finite");
  if (!(joint_profile_speed > 0.0 && joint_profile_speed <= 1.0))
    throw ModelError("scenario.joint_profile_speed must be in (0, 1]");
  if (!(joint_filter_time >= 0.0) || !std::isfinite(joint_filter_time))
    throw ModelError("scenario.joint_filter_time must be >= 0 and finite");
  if (!(rate_filter_time >= 0.0) || !std::isfinite(rate_filter_time))
    throw ModelError("scenario.rate_filter_time must be >= 0 and finite");
  sim.validate();
  allocation.check();
  terrestrial_allocation.check();
  gait.validate();
  if (control_rate * sim.dt > 1.0 + 1e-9) {
    std::ostringstream os;
    os << "scenario.control_rate " << control_rate << " Hz is faster than the physics (dt " << sim.dt << " s)";
    throw ModelError(os.str());
  }
  for (double v : {hover_height, inner_pitch, outer_pitch, transform_start, transform_hold, altitude_gain,
                   altitude_max_force, lift_pitch, lift_start, lift_hold, settle_time, takeoff_climb, hover_time})
    if (!std::isfinite(v)) throw ModelError("scenario: every setting must be finite");
  if (lift_leg < 0 || lift_leg >= model.num_feet()) {
    std::ostringstream os;
    os << "scenario.lift_leg " << lift_leg << " is not a foot index (0.." << model.num_feet() - 1 << ")";
    throw ModelError(os.str());
  }
  // The cosine profile's peak rate pi/2 * amplitude / T must respect the servo speed limit.
  const double peak = 0.5 * M_PI * std::max(std::abs(inner_pitch), std::abs(outer_pitch)) / transform_time;
  if (kind == ScenarioKind::AerialTransformation && peak > model.joint_max_velocity().minCoeff()) {
    std::ostringstream os;
    os << "scenario.transform_time " << transform_time << " s asks the joints for " << peak
       << " rad/s, above their limit of " << model.joint_max_velocity().minCoeff() << " rad/s";
    throw ModelError(os.str());
  }
}

double terrestrial_torque_bound(const RobotModel& model, const Scenario& sc) {
  const double tau_bar = sc.terrestrial_allocation.max_joint_torque;
  return tau_bar > 0.0 ? tau_bar : model.joint_max_torque().minCoeff();
}

AllocationConfig terrestrial_allocation_config(const RobotModel& model, const Scenario& sc) {
  AllocationConfig c = sc.terrestrial_allocation;
  if (sc.joint_torque_reserve > 0.0) c.max_joint_torque = terrestrial_torque_bound(model, sc) - sc.joint_torque_reserve;
  return c;
}

Eigen::VectorXd standing_pose(const RobotModel& model, const Scenario& sc) {
  return standing_joint_angles(model, sc.inner_pitch, sc.outer_pitch);
}

Eigen::VectorXd transformation_joint_targets(const RobotModel& model, const Scenario& sc, double t) {
  // Extended -> standing over [t0, t0 + T], hold, standing -> extended.
  const double t0 = sc.transform_start, T = sc.transform_time;
  const double s = cosine_profile((t - t0) / T) - cosine_profile((t - t0 - T - sc.transform_hold) / T);
  return s * standing_pose(model, sc);
}

namespace {
void check_hook_output(const char* field, const Eigen::VectorXd& v, Eigen::Index size) {
  if (v.size() != size) {
    std::ostringstream os;
    os << "tick hook: " << field << " has size " << v.size() << ", expected " << size;
    throw ModelError(os.str());
  }
  for (Eigen::Index i = 0; i < size; ++i)
    if (!std::isfinite(v[i])) {
      std::ostringstream os;
      os << "tick hook: " << field << "[" << i << "] is not finite (" << v[i] << ")";
      throw ModelError(os.str());
    }
}
// The leg-lift schedule: the foot's load ramped out over load_transfer_time before
// lift_start (so the contact-set switch does not jump the thrusts and the joint torques),
// the inner pitch raised and held, lowered back, touchdown by the joint-error threshold,
// the load ramped back in.
class LegLiftPlan {
 public:
  LegLiftPlan(const RobotModel& model, const Scenario& sc, const Eigen::VectorXd& q_stand)
      : sc_(sc), leg_(sc.lift_leg), joint_(LegKinematics(model).joints(sc.lift_leg).hip_pitch),
        q_down_(q_stand[joint_]) {}

  /// Contact set, joint targets and the foot's force limit at time t.
  void update(double t, const SensorReadings& s, std::vector<bool>& stance, Eigen::VectorXd& q_target,
              Eigen::VectorXd& normal_limit) {
    const double T = sc_.load_transfer_time, t_off = sc_.lift_start, t_down = sc_.lift_start + sc_.lift_hold;
    if (T > 0.0 && t >= t_off - T && t < t_off) {
      if (unload_from_ < 0.0) unload_from_ = std::max(last_normal_, 1.0);
      normal_limit[leg_] = unload_from_ * (1.0 - min_jerk_profile((t - (t_off - T)) / T));
    } else if (t >= t_off && t < t_down) {
      stance[leg_] = false;
      q_target[joint_] = sc_.lift_pitch;
    } else if (t >= t_down) {
      q_target[joint_] = q_down_;
      const bool touching = q_target[joint_] - s.q[joint_] < sc_.gait.touchdown_threshold &&
                            std::abs(s.q_dot[joint_]) < sc_.gait.steady_rate;
      if (!stance[leg_]) {
        if (!touching) touchdown_since_ = -1.0;
        else if (touchdown_since_ < 0.0) touchdown_since_ = t;
        else if (t - touchdown_since_ >= sc_.gait.touchdown_hold) {
          stance[leg_] = true;
          touchdown_time_ = t;
        }
      }
      if (touchdown_time_ >= 0.0) {
        const double u = T > 0.0 ? (t - touchdown_time_) / T : 1.0;
        normal_limit[leg_] = u < 1.0 ? min_jerk_profile(u) * std::max(unload_from_, 1.0) : kInfinity;
      }
    }
  }
  /// The allocation's normal force on the foot this tick (the load the unloading starts from).
  void allocated(const AllocationResult& a) { last_normal_ = a.contact_force(2, leg_); }
  double touchdown_time() const { return touchdown_time_; }

 private:
  const Scenario& sc_;
  int leg_, joint_;
  double q_down_;
  double unload_from_ = -1.0, last_normal_ = 0.0, touchdown_since_ = -1.0, touchdown_time_ = -1.0;
};

// The creeping gait's load fractions as force limits: a foot's allocated force is bounded by
// its load fraction times the normal force it carried when its unloading began.
class GaitLoadLimits {
 public:
  explicit GaitLoadLimits(int nc) : reference_(Eigen::VectorXd::Constant(nc, -1.0)), last_(Eigen::VectorXd::Zero(nc)) {}
  void update(const GaitCommand& g, Eigen::VectorXd& normal_limit) {
    for (int c = 0; c < reference_.size(); ++c) {
      if (g.load[c] < 1.0) {
        if (reference_[c] < 0.0) reference_[c] = std::max(last_[c], 1.0);
        normal_limit[c] = g.load[c] * reference_[c];
      } else {
        normal_limit[c] = kInfinity;
        if (g.stance[c]) reference_[c] = -1.0;  // fully loaded again
      }
    }
  }
  void allocated(const AllocationResult& a) { last_ = a.contact_force.row(2).transpose(); }

 private:
  Eigen::VectorXd reference_, last_;  // N at the start of each foot's unloading; last allocated f_c,z
};

// Scenario::external_wrenches: set on the simulation each tick, and the feed-forward of the
// known ones: their wrench about the CoG and their term of eq 18 (C axes).
class ExternalWrenches {
 public:
  ExternalWrenches(const RobotModel& model, const std::vector<ExternalWrench>& wrenches)
      : model_(model), wrenches_(wrenches), torque_(Eigen::VectorXd::Zero(model.num_joints())),
        J_(3, model.num_joints()) {
    for (const ExternalWrench& w : wrenches) {
      link_.push_back(model.description().link_index(w.link));
      any_known_ |= w.known;
    }
  }
  void update(double t, const ModelData& data, Simulation& sim) {
    wrench_.setZero();
    torque_.setZero();
    for (size_t i = 0; i < wrenches_.size(); ++i) {
      const ExternalWrench& w = wrenches_[i];
      const bool on = t >= w.start && t < w.stop;
      sim.set_external_wrench(w.link, on ? w.force_W : Eigen::Vector3d::Zero(),
                              on ? w.torque_W : Eigen::Vector3d::Zero(), w.point_L);
      if (!on || !w.known) continue;
      const Eigen::Matrix3d R_CW = data.R_WB.transpose();
      const Eigen::Vector3d f_C = R_CW * w.force_W;
      const Eigen::Vector3d p_C = data.X_BL[link_[i]] * w.point_L - data.p_BC;
      wrench_.head<3>() += f_C;
      wrench_.tail<3>() += p_C.cross(f_C) + R_CW * w.torque_W;
      link_point_jacobian(model_, data, link_[i], w.point_L, J_);
      torque_.noalias() -= J_.transpose() * f_C;
    }
  }
  bool any_known() const { return any_known_; }
  const Vector6d& known_wrench() const { return wrench_; }
  const Eigen::VectorXd& known_torque() const { return torque_; }

 private:
  const RobotModel& model_;
  const std::vector<ExternalWrench>& wrenches_;
  std::vector<int> link_;
  bool any_known_ = false;
  Vector6d wrench_ = Vector6d::Zero();
  Eigen::VectorXd torque_;
  Eigen::MatrixXd J_;
};

// The planned joint acceleration of the ground profiles over one tick, as the joint torque
// M(q) qdd and the momentum rate A_G qdd it asks for (Scenario::joint_motion_feedforward).
class PlannedMotion {
 public:
  explicit PlannedMotion(int nj)
      : v0_(nj), v1_(nj), qdd_(Eigen::VectorXd::Zero(nj)), torque_(Eigen::VectorXd::Zero(nj)), M_(nj, nj), A_(6, nj) {}
  void update(const RobotModel& model, const ModelData& data, const JointSmoother& smoother, double t, double tick) {
    smoother.velocity(t, v0_);
    smoother.velocity(t + tick, v1_);
    qdd_ = (v1_ - v0_) / tick;  // the profiles' mean acceleration over this tick
    if ((qdd_.array() == 0.0).all()) {  // nothing moves: no model work on this tick
      torque_.setZero();
      momentum_rate_.setZero();
      return;
    }
    joint_inertia_matrix(model, data, M_);
    torque_.noalias() = M_ * qdd_;
    centroidal_momentum_matrix(model, data, A_);
    momentum_rate_.noalias() = A_ * qdd_;
  }
  const Eigen::VectorXd& torque() const { return torque_; }
  const Vector6d& momentum_rate() const { return momentum_rate_; }

 private:
  Eigen::VectorXd v0_, v1_, qdd_, torque_;
  Eigen::MatrixXd M_, A_;
  Vector6d momentum_rate_ = Vector6d::Zero();
};

// Aerial mode: the CoG target (held, or the climb after a takeoff), the feedback from the
// sensors, and the wrench of eqs 11-14.
class FlightControl {
 public:
  FlightControl(const RobotModel& model, const Scenario& sc, double tick, const Eigen::Vector3d& p_WC)
      : sc_(sc), tick_(tick), rate_alpha_(tick / (sc.rate_filter_time + tick)), controller_(model.total_mass(), sc.gains) {
    target_.p_WC = p_WC;
  }

  /// Take off from the standing pose at time t: hold the CoG and the heading, then climb.
  void take_off(double t, const ModelData& data) {
    takeoff_time_ = t;
    target_.p_WC = data.p_WC;
    takeoff_z_ = data.p_WC.z();
    const Eigen::Vector3d angles = rpy(data.R_WB);
    target_.R_WC = Eigen::AngleAxisd(angles.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    controller_.reset();
  }

  Vector6d update(double t, const ModelData& data, const SensorReadings& s) {
    if (takeoff_time_ >= 0.0) {
      // Climb from the takeoff CoG along the cosine profile (its velocity as the target
      // velocity, so the D term does not brake the climb, and its acceleration fed forward,
      // so the integral does not wind up behind it), then hold.
      const double u = std::clamp((t - takeoff_time_) / sc_.takeoff_time, 0.0, 1.0);
      target_.p_WC.z() = takeoff_z_ + sc_.takeoff_climb * cosine_profile(u);
      target_.v_WC.z() = u < 1.0 ? sc_.takeoff_climb * 0.5 * M_PI / sc_.takeoff_time * std::sin(M_PI * u) : 0.0;
      target_.a_WC.z() =
          u < 1.0 ? sc_.takeoff_climb * 0.5 * M_PI * M_PI / (sc_.takeoff_time * sc_.takeoff_time) * std::cos(M_PI * u) : 0.0;
    }
    feedback_.p_WC = data.p_WC;
    feedback_.v_WC = cog_velocity(data, s.p_WB, s.v_WB, s.w_B, s.q_dot);
    feedback_.R_WC = data.R_WB;
    // Body rate through a first-order filter (a gyro's low-pass): the D term of eq 12 on the
    // raw torso rate excites the legs' yaw compliance at the control rate.
    omega_ = started_ ? Eigen::Vector3d(omega_ + rate_alpha_ * (s.w_B - omega_)) : s.w_B;
    started_ = true;
    feedback_.omega_C = omega_;
    // After a takeoff the feedback gains ramp in: while the feet still touch the floor the
    // torso alone answers the rotors' yaw torque through the hip servos, and full gains
    // excite that fast mode.
    const double scale =
        takeoff_time_ >= 0.0 ? std::clamp((t - takeoff_time_) / sc_.takeoff_gain_ramp, 0.0, 1.0) : 1.0;
    return controller_.update(data, feedback_, target_, tick_, scale);
  }

  const CentroidalTarget& target() const { return target_; }
  double takeoff_time() const { return takeoff_time_; }

 private:
  const Scenario& sc_;
  double tick_, rate_alpha_;
  CentroidalController controller_;
  CentroidalTarget target_;
  CentroidalFeedback feedback_;
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero();  // filtered body rate
  bool started_ = false;
  double takeoff_time_ = -1.0, takeoff_z_ = 0.0;
};

}  // namespace

ClosedLoopLog run_scenario(const RobotModel& model, const Scenario& sc, const TickHook& hook) {
  sc.validate(model);
  const int nj = model.num_joints(), nr = model.num_rotors(), nc = model.num_feet();
  const int steps_per_tick = std::max(1, static_cast<int>(std::lround(1.0 / (sc.control_rate * sc.sim.dt))));
  const double tick = steps_per_tick * sc.sim.dt;
  const int max_ticks = static_cast<int>(std::floor(sc.duration / tick + 1e-9));
  const bool aerial_start = is_aerial(sc.kind);

  // Initial state: hovering at the target in the extended pose (rotors spinning), or
  // standing on the floor in the standing pose (rotors off).
  Simulation sim(model, sc.sim);
  ModelData data(model);
  RobotState state = model.neutral_state();
  const Eigen::VectorXd q_stand = standing_pose(model, sc);
  if (aerial_start) {
    state.q = transformation_joint_targets(model, sc, 0.0);
    update(model, state, data);
    state.p_WB.z() = sc.hover_height - data.p_WC.z();
    sim.reset(state, Eigen::VectorXd::Constant(nr, model.total_mass() * kGravity / nr));
  } else {
    state.q = q_stand;
    state.p_WB.z() = base_height_on_ground(model, state);
    sim.reset(state);
  }
  update(model, state, data);

  FlightControl flight(model, sc, tick, data.p_WC);
  Allocator aerial(model, sc.allocation);
  Allocator ground(model, terrestrial_allocation_config(model, sc));
  std::vector<bool> stance(nc, true);
  ground.set_terrestrial(stance);

  // Terrestrial planners.
  std::unique_ptr<LegLiftPlan> lift;
  std::unique_ptr<CreepingGait> gait;
  if (sc.kind == ScenarioKind::LegLift) lift = std::make_unique<LegLiftPlan>(model, sc, q_stand);
  if (sc.kind == ScenarioKind::Walk || sc.kind == ScenarioKind::Seamless)
    gait = std::make_unique<CreepingGait>(model, sc.gait, q_stand, state.p_WB.z());
  GaitLoadLimits gait_limits(nc);
  const Eigen::Vector3d walk_origin(state.p_WB.x(), state.p_WB.y(), 0.0);
  Eigen::Matrix3Xd contacts_walk(3, nc);

  Eigen::Vector3d base_target = state.p_WB;
  Eigen::VectorXd q_target = state.q;
  bool aerial_mode = aerial_start;
  Eigen::VectorXd normal_limit = Eigen::VectorXd::Constant(nc, kInfinity);
  const Eigen::VectorXd zero_torque = Eigen::VectorXd::Zero(nj);
  JointSmoother smoother(q_target, sc.joint_profile_speed * model.joint_max_velocity().minCoeff());
  Eigen::VectorXd q_command = q_target;
  PlannedMotion motion(nj);
  Eigen::VectorXd joint_motion(nj);  // its torque plus the known external wrenches' (eq 18)
  ExternalWrenches external(model, sc.external_wrenches);
  const double joint_alpha = tick / (sc.joint_filter_time + tick);

  ClosedLoopLog log;
  size_log(log, max_ticks, nj, nr, nc);
  ControlTick command;
  RobotState measured = state;
  // On the ground the run starts from a settled stance: the simulation places the feet just
  // touching the floor with no contact force, and the first preroll_time seconds (the
  // controller running, targets held) let the contacts take their load; they are not logged
  // and the log's t = 0 is their end.
  const int preroll_ticks = aerial_start ? 0 : static_cast<int>(std::lround(sc.preroll_time / tick));
  const double t_origin = preroll_ticks * tick;
  int k = 0;
  auto t_start = Clock::now();
  for (int tick_index = -preroll_ticks; k < max_ticks; ++tick_index) {
    const double t = sim.time() - t_origin;
    if (tick_index == 0) {  // the logged run starts: its clocks too
      t_start = Clock::now();
      log.allocation_time = 0.0;
    }
    // Sensors -> model: the controller sees the motion-capture pose and the encoders.
    const SensorReadings s = sim.sensors();
    measured.p_WB = s.p_WB;
    measured.R_WB = s.R_WB;
    // Joint angles for the model, optionally through a first-order filter (off by default).
    measured.q = k == 0 ? s.q : Eigen::VectorXd(measured.q + joint_alpha * (s.q - measured.q));
    measured.phi = s.phi;
    measured.theta = s.theta;
    update(model, measured, data);

    // External wrenches on (simulation) and, for the known ones, their feed-forward.
    external.update(t, data, sim);

    const AllocationResult* a = nullptr;
    const auto t_alloc = Clock::now();
    if (!aerial_mode) {
      // Terrestrial: the planner sets joint targets and the contact set.
      if (lift) {
        lift->update(t, s, stance, q_target, normal_limit);
        log.touchdown_time = lift->touchdown_time();
        ground.set_contact_normal_limit(normal_limit);
      } else if (gait && t >= sc.settle_time) {
        contacts_walk = data.contact_position_W.colwise() - walk_origin;  // measured (sensors)
        const GaitCommand& g = gait->update(t - sc.settle_time, s.q, s.q_dot, &contacts_walk);
        q_target = g.q_target;
        stance = g.stance;
        gait_limits.update(g, normal_limit);  // load transfer (gait.load_transfer_time)
        ground.set_contact_normal_limit(normal_limit);
        base_target = walk_origin + g.torso_target_W;
        log.gait_phase[k] = static_cast<int>(g.phase);
        log.gait_cycle[k] = g.cycle;
      }
      if (stance != ground.stance()) ground.set_terrestrial(stance);
      q_command = smoother.update(t, q_target);
      if (sc.joint_motion_feedforward) motion.update(model, data, smoother, t, tick);
      // Gravity-only wrench, torso altitude on the inner rotors (eqs 26-28); the planned
      // motion and the known external wrenches on top.
      const double f_z = torso_altitude_force(sc.altitude_gain, base_target.z(), s.p_WB.z(), sc.altitude_max_force);
      if (sc.joint_motion_feedforward || external.any_known()) {
        joint_motion.noalias() = motion.torque() + external.known_torque();
        ground.set_joint_motion_torque(joint_motion);
      }
      a = &ground.allocate(measured, data,
                           gravity_compensation_wrench(model, data) + motion.momentum_rate() - external.known_wrench(), f_z);
      if (lift) lift->allocated(*a);
      gait_limits.allocated(*a);

      // Seamless: once the gait is done, take off straight from the standing pose.
      if (sc.kind == ScenarioKind::Seamless && gait->done()) {
        aerial_mode = true;
        flight.take_off(t, data);
        log.takeoff_time = t;
      }
    }
    if (aerial_mode) {
      if (sc.kind == ScenarioKind::AerialTransformation) q_target = transformation_joint_targets(model, sc, t);
      const Vector6d w = flight.update(t, data, s);
      if (external.any_known()) aerial.set_joint_motion_torque(external.known_torque());
      a = &aerial.allocate(measured, data, w - external.known_wrench());
    }
    log.allocation_time += seconds_since(t_alloc);

    // The commands of this tick (a hook may replace them).
    if (aerial_mode) q_command = q_target;
    command.time = t;
    command.aerial = aerial_mode;
    command.thrust = a->lambda;
    command.phi = a->phi;
    command.theta = a->theta;
    command.joint_targets = q_command;
    // Optional thrust-assisted joint control: the allocation's quasi-static torques (eq 18)
    // as feed-forward, so that the servos, not their position error, carry the load.
    command.joint_feedforward = sc.joint_feedforward && !aerial_mode ? a->joint_torque : zero_torque;
    bool hold_joint_targets = false;
    if (hook) {
      command.sensors = s;
      hook(command);
      check_hook_output("thrust", command.thrust, nr);
      check_hook_output("phi", command.phi, nr);
      check_hook_output("theta", command.theta, nr);
      check_hook_output("joint_targets", command.joint_targets, nj);
      check_hook_output("joint_feedforward", command.joint_feedforward, nj);
      hold_joint_targets = command.joint_targets != q_command;
      q_command = command.joint_targets;
    }
    sim.set_thrusts(command.thrust);
    sim.set_gimbal_targets(command.phi, command.theta);
    sim.set_joint_targets(q_command);
    sim.set_joint_feedforward(command.joint_feedforward);

    // Log what the paper plots (true state, not the sensors).
    const SimulationState truth = sim.state();
    const Eigen::Matrix3d R_true = truth.R_WB.toRotationMatrix();
    update(model, truth.robot_state(), data);  // the controller is done with the workspace
    log.time[k] = t;
    log.mode[k] = aerial_mode ? 1 : 0;
    log.cog_position.row(k) = data.p_WC;
    log.cog_target.row(k) = flight.target().p_WC;
    log.base_position.row(k) = truth.p_WB;
    log.base_target.row(k) = base_target;
    log.base_rpy.row(k) = rpy(R_true);
    log.position_error.row(k) = aerial_mode ? Eigen::Vector3d(flight.target().p_WC - data.p_WC)
                                            : Eigen::Vector3d(base_target - truth.p_WB);
    log.rotation_error.row(k) = rpy((aerial_mode ? flight.target().R_WC : Eigen::Matrix3d::Identity()).transpose() * R_true);
    log.q.row(k) = truth.q;
    log.q_target.row(k) = q_command;
    log.phi.row(k) = truth.phi;
    log.theta.row(k) = truth.theta;
    log.phi_target.row(k) = command.phi;
    log.theta_target.row(k) = command.theta;
    log.thrust_command.row(k) = command.thrust;
    log.joint_torque_command.row(k) = a->joint_torque;
    if (!aerial_mode)
      log.contact_force_command.row(k) = Eigen::Map<const Eigen::RowVectorXd>(a->contact_force.data(), 3 * nc);
    for (int c = 0; c < nc; ++c) log.stance(k, c) = aerial_mode ? 0 : (stance[c] ? 1 : 0);
    log.allocation_status[k] = static_cast<int>(a->status);
    log.allocation_residual[k] = a->residual.norm();
    log.allocation_iterations[k] = a->refinement_iterations;

    // On the ground the joint profiles are sampled at the physics rate: held for a whole tick,
    // each target step would make the servos' rate-limited setpoints start and stop every tick.
    auto peak = log.joint_torque_peak.row(k);
    peak.setZero();  // a preroll tick wrote this row before
    for (int i = 0; i < steps_per_tick; ++i) {
      if (i > 0 && !aerial_mode && !hold_joint_targets) sim.set_joint_targets(smoother.update(t + i * sc.sim.dt, q_target));
      sim.step(1);
      peak = peak.cwiseMax(sim.applied_joint_torques().cwiseAbs().transpose());
    }
    log.joint_torque.row(k) = sim.applied_joint_torques();
    log.thrust.row(k) = sim.applied_thrusts();
    const FootContacts contacts = sim.foot_contacts();
    log.contact_normal.row(k) = contacts.normal;
    log.contact_force.row(k) = Eigen::Map<const Eigen::RowVectorXd>(contacts.force_W.data(), 3 * nc);

    if (tick_index < 0) continue;  // preroll: row k is written again by the next tick
    ++k;
    if (log.takeoff_time >= 0.0 && t >= log.takeoff_time + sc.takeoff_time + sc.hover_time) break;
  }
  log.wall_time = seconds_since(t_start);
  truncate_log(log, k);
  return log;
}

}  // namespace spidar
