#include "spidar/loop/closed_loop.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "spidar/control/flight_control.hpp"
#include "spidar/control/ground_control.hpp"
#include "spidar/control/state_estimator.hpp"
#include "spidar/loop/takeoff_hold.hpp"

namespace spidar {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Vector3d rpy(const Eigen::Matrix3d& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0))};
}

EstimatorInput estimator_input(const SensorReadings& s) { return {s.mocap_time, s.p_WB, s.R_WB, s.v_WB, s.w_B, s.f_B}; }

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

}  // namespace

// Everything a loop owns: the simulation, the controllers, the planners' targets, the log.
struct LoopInternals : EventSink {
  LoopInternals(const RobotModel& m, const Scenario& s, Mission mission, TickHook h)
      : model(m), sc(s), settings(spidar::mission_settings(m, s)), phases(std::move(mission)), hook(std::move(h)),
        nj(m.num_joints()), nr(m.num_rotors()), nc(m.num_feet()), steps_per_tick(s.steps_per_tick()),
        tick(steps_per_tick * s.sim.dt),
        max_ticks(s.duration > 0.0 ? static_cast<long long>(std::floor(s.duration / tick + 1e-9)) : -1),
        log_every(s.log_interval()), data(m), zero_torque(Eigen::VectorXd::Zero(m.num_joints())),
        joint_motion(m.num_joints()), known(m, s.external_wrenches), motion(m.num_joints()),
        joint_alpha(tick / (s.joint_filter_time + tick)), gimbal_hold(s.takeoff_gimbal_hold),
        stretch(Eigen::VectorXd::Zero(m.num_joints())), q_step(m.num_joints()), hold_phi(m.num_rotors()),
        hold_theta(m.num_rotors()) {}

  const RobotModel& model;
  const Scenario sc;  // a copy: the loop's settings do not change under it
  const MissionSettings settings;
  Mission phases;     // cloned phases (the loop's own)
  TickHook hook;
  const int nj, nr, nc, steps_per_tick;
  const double tick;
  const long long max_ticks;  // -1: no limit
  const int log_every;        // control ticks per log row

  std::unique_ptr<Simulation> sim;
  ModelData data;
  RobotState measured;
  std::unique_ptr<FlightControl> flight;
  std::unique_ptr<StateEstimator> estimator;  // null: the controller reads the motion capture
  std::unique_ptr<Allocator> aerial_alloc, ground_alloc;
  std::unique_ptr<JointSmoother> smoother;
  PhaseTargets targets;
  Eigen::VectorXd last_normal;  // N_c allocated normal force n.f_c of the last ground tick
  Eigen::Matrix3Xd foot_normals;  // 3 x N_c the ground's normal under each foot (terrain only)
  const Eigen::VectorXd zero_torque;
  Eigen::VectorXd q_command, joint_motion;
  KnownWrenches known;
  PlannedMotion motion;
  const double joint_alpha;
  // The authors' controller (Scenario: joint_stretch_bias, takeoff_gimbal_hold): the joint
  // targets' pulley-stretch bias of this tick, the takeoff's gimbal hold and its angles.
  TakeoffGimbalHold gimbal_hold;
  Eigen::VectorXd stretch, q_step, hold_phi, hold_theta;

  // Mission progress.
  size_t phase = 0;
  std::unique_ptr<PhaseRun> run;
  bool end_after_tick = false;  // a phase that sees the commands ended itself: the next tick starts the next phase
  bool finished = false;
  double t_origin = 0.0;        // sim time of the mission's t = 0
  int preroll_ticks = 0;

  Vector6d wrench_residual = Vector6d::Zero();
  bool rotor_override = false;
  Eigen::VectorXd override_thrust, override_phi, override_theta;

  // One thread at a time (ClosedLoop::Use): the thread inside the loop, and whether a tick
  // (and so a hook) may be running in it.
  mutable std::atomic<std::thread::id> user{};
  bool in_tick = false;
  std::function<void()> interrupt;  // polled between ticks (set_interrupt_check)
  Clock::duration interrupt_period{};
  Clock::time_point next_interrupt{};
  void poll_interrupt() {
    const Clock::time_point now = Clock::now();
    if (now < next_interrupt) return;
    next_interrupt = now + interrupt_period;
    interrupt();
  }

  ClosedLoopLog log;
  int rows = 0;            // logged control ticks since the reset
  int log_rows = 0;        // rows in `log` (not yet taken)
  int rows_taken = 0;      // rows moved out by take_log
  bool row_open = false;   // log's last row still gathers the peaks of its interval
  Eigen::Vector3d last_cog = Eigen::Vector3d::Zero();  // true CoG of the last tick
  ControlTick command;
  SensorReadings last_sensors;
  // Per-tick readouts, filled in place: a tick allocates nothing once they have their sizes.
  SensorReadings readings;
  SimulationState truth;
  RobotState truth_state;
  FootContacts contacts;

  // EventSink: into the current phase's record, and the run's first times.
  void event(const std::string& name, double value) override { log.phases.back().events.emplace_back(name, value); }
  void first(const std::string& name, double value) override {
    double* slot = name == "takeoff_time" ? &log.takeoff_time : name == "touchdown_time" ? &log.touchdown_time : nullptr;
    if (!slot) throw std::logic_error("EventSink::first: no run-level time '" + name + "'");
    if (*slot < 0.0) *slot = value;
  }

  // What the current phase sees at time t (its sensors pointer set by the caller).
  PhaseContext context(double t) {
    return {model, settings, tick, t, phase_t0, nullptr, &data, &last_normal, targets, *this, &sim->terrain()};
  }
  double phase_t0 = 0.0;  // nominal start of the current phase

  void reset(long long seed, const RobotState* initial);
  void start_phase(double t0, const SensorReadings& s);
  void advance(double t, const SensorReadings& s);
  void close_phase(double t);
  void carry_out_requests(double t);
  void tick_once(bool logged);
  void write_row(int k, bool logged, double t, const SimulationState& truth, const AllocationResult& a);
  void grow_log();
};

void LoopInternals::reset(long long seed, const RobotState* initial) {
  SimulationConfig cfg = sc.sim;
  if (seed >= 0) cfg.seed = static_cast<std::uint64_t>(seed);
  sim = std::make_unique<Simulation>(model, cfg, sc.terrain);
  const bool air = mission_starts_in_air(phases);

  // Initial state: hovering at hover_height in the extended pose (rotors spinning), or
  // standing on the floor in the standing pose (rotors off).
  RobotState state = model.neutral_state();
  if (initial) {
    state = *initial;
  } else if (air) {
    update(model, state, data);
    state.p_WB.z() = sc.hover_height - data.p_WC.z();
  } else {
    state.q = settings.standing_pose;
    state.p_WB.z() = sc.terrain.flat() ? base_height_on_ground(model, state)
                                       : base_height_on_terrain(model, state, sim->terrain());
  }
  if (air) sim->reset(state, Eigen::VectorXd::Constant(nr, model.total_mass() * kGravity / nr));
  else sim->reset(state);
  update(model, state, data);

  flight = std::make_unique<FlightControl>(model.total_mass(), sc.gains, sc.rate_filter_time, tick);
  gimbal_hold = TakeoffGimbalHold(sc.takeoff_gimbal_hold);
  aerial_alloc = std::make_unique<Allocator>(model, sc.allocation);
  ground_alloc = std::make_unique<Allocator>(model, terrestrial_allocation_config(model, sc));
  ground_alloc->set_terrestrial(std::vector<bool>(nc, true));
  smoother = std::make_unique<JointSmoother>(state.q, sc.joint_profile_speed * model.joint_max_velocity().minCoeff());
  targets = PhaseTargets();
  targets.aerial = air;
  targets.q = state.q;
  targets.stance.assign(nc, true);
  targets.normal_limit = Eigen::VectorXd::Constant(nc, std::numeric_limits<double>::infinity());
  targets.base = state.p_WB;
  targets.cog.p_WC = data.p_WC;
  last_normal = Eigen::VectorXd::Zero(nc);
  foot_normals = Eigen::Matrix3Xd::Zero(3, nc);
  q_command = state.q;
  measured = state;
  motion.clear();
  wrench_residual.setZero();
  rotor_override = false;

  log = ClosedLoopLog();
  rows = log_rows = rows_taken = 0;
  row_open = false;
  phase = 0;
  phase_t0 = 0.0;
  run.reset();
  end_after_tick = finished = false;
  command = ControlTick();
  last_sensors = sim->sensors();
  estimator.reset(sc.estimator.enabled ? new StateEstimator(sc.estimator, tick) : nullptr);
  if (estimator) estimator->reset(sim->time(), estimator_input(last_sensors));

  // On the ground the run starts from a settled stance: the simulation places the feet just
  // touching the floor with no contact force, and the first preroll_time seconds (the
  // controller running, targets held, no phase yet) let the contacts take their load; they
  // are not logged and the log's t = 0 is their end.
  preroll_ticks = air ? 0 : static_cast<int>(std::lround(sc.preroll_time / tick));
  t_origin = preroll_ticks * tick;
  grow_log();
  for (int i = 0; i < preroll_ticks; ++i) tick_once(false);
  log.allocation_time = 0.0;
}

void LoopInternals::grow_log() {
  const int capacity = static_cast<int>(log.time.size());
  if (log_rows < capacity) return;
  int n = std::max(2 * capacity, 1024);
  if (max_ticks >= 0) {
    const long long max_rows = (max_ticks + log_every - 1) / log_every - rows_taken;
    n = static_cast<int>(std::min<long long>(n, std::max<long long>(max_rows, 1)));
  }
  resize_log(log, n, nj, nr, nc);
}

void LoopInternals::start_phase(double t0, const SensorReadings& s) {
  PhaseRecord rec;
  rec.index = static_cast<int>(phase);
  rec.type = phases[phase]->type();
  rec.label = phases[phase]->name();
  rec.start_time = t0;
  rec.start_row = rows_taken + log_rows;
  log.phases.push_back(rec);
  phase_t0 = t0;
  PhaseContext c = context(t0);
  c.t = sim->time() - t_origin;
  c.sensors = &s;
  run = phases[phase]->start(c);
}

// Ends the current phase at time t (its first tick not its own) and starts the next, if any.
void LoopInternals::advance(double t, const SensorReadings& s) {
  close_phase(t);
  run.reset();
  ++phase;
  if (phase >= phases.size()) {
    finished = true;
    return;
  }
  start_phase(t, s);
}

// The current phase's record ends at time t, before the row being written.
void LoopInternals::close_phase(double t) {
  PhaseRecord& rec = log.phases.back();
  rec.end_time = t;
  rec.end_row = rows_taken + log_rows;
  rec.aerial = targets.aerial;
}

// What a phase asked of the loop this tick.
void LoopInternals::carry_out_requests(double t) {
  if (targets.take_off_gain_ramp >= 0.0) {
    flight->take_off(t, targets.take_off_gain_ramp, sc.takeoff_integral_gravity);
    gimbal_hold.start(measured.p_WB.z());
    targets.take_off_gain_ramp = -1.0;
  }
  if (targets.restart_joint_profiles) {
    smoother->reset(targets.q);
    targets.restart_joint_profiles = false;
  }
}

void LoopInternals::tick_once(bool logged) {
  const double t = sim->time() - t_origin;
  // Sensors -> model: the controller sees the motion-capture pose and the encoders.
  sim->sensors(readings);
  // The robot's estimate of its base in place of the motion capture (estimator.enabled).
  if (estimator) {
    const BaseEstimate& e = estimator->update(sim->time(), estimator_input(readings));
    readings.p_WB = e.p_WB;
    readings.R_WB = e.R_WB;
    readings.v_WB = e.v_WB;
  }
  const SensorReadings& s = readings;
  measured.p_WB = s.p_WB;
  measured.R_WB = s.R_WB;
  // Joint angles for the model, optionally through a first-order filter (off by default).
  if (rows == 0) measured.q = s.q;
  else measured.q += joint_alpha * (s.q - measured.q);
  measured.phi = s.phi;
  measured.theta = s.theta;
  update(model, measured, data);

  // External wrenches on (simulation) and, for the known ones, their feed-forward.
  const auto& wrenches = known.wrenches();
  for (size_t i = 0; i < wrenches.size(); ++i) {
    const bool on = known.active(i, t);
    sim->set_external_wrench(wrenches[i].link, on ? wrenches[i].force_W : Eigen::Vector3d::Zero(),
                             on ? wrenches[i].torque_W : Eigen::Vector3d::Zero(), wrenches[i].point_L);
  }
  known.update(t, data);

  // The mission: the current phase sets this tick's targets; a phase whose end condition
  // holds hands the tick to the next one.
  targets.gait_phase = -1;
  if (logged) {
    if (!run && !finished) start_phase(rows == 0 ? 0.0 : t, s);  // the mission starts at t = 0
    else if (end_after_tick) advance(t, s);
    end_after_tick = false;
    while (run) {
      PhaseContext c = context(t);
      c.sensors = &s;
      if (!run->update(c)) break;
      advance(std::isnan(run->nominal_end) ? t : run->nominal_end, s);
    }
    if (finished) return;  // the last phase ended: this tick is not the mission's
    carry_out_requests(t);
  }

  const AllocationResult* a = nullptr;
  const auto t_alloc = Clock::now();
  if (!targets.aerial) {
    // Terrestrial: the phase's joint targets through the profiles, its contact set and load
    // limits; gravity-only wrench, torso altitude on the inner rotors (eqs 26-28); the
    // planned motion and the known external wrenches on top.
    ground_alloc->set_contact_normal_limit(targets.normal_limit);
    if (targets.stance != ground_alloc->stance()) ground_alloc->set_terrestrial(targets.stance);
    if (!sc.terrain.flat()) {  // the contacts along the known ground's normal under each foot
      for (int c = 0; c < nc; ++c)
        foot_normals.col(c) = sim->terrain().normal(data.contact_position_W(0, c), data.contact_position_W(1, c));
      ground_alloc->set_contact_normals(foot_normals);
    }
    q_command = smoother->update(t, targets.q);
    if (sc.joint_motion_feedforward) motion.update(model, data, *smoother, t, tick);
    const double f_z = torso_altitude_force(sc.altitude_gain, targets.base.z(), s.p_WB.z(), sc.altitude_max_force);
    if (sc.joint_motion_feedforward || known.any_known()) {
      joint_motion.noalias() = motion.torque() + known.torque();
      ground_alloc->set_joint_motion_torque(joint_motion);
    }
    Vector6d wd = gravity_compensation_wrench(model, data) + motion.momentum_rate() - known.wrench();
    if ((wrench_residual.array() != 0.0).any()) wd += wrench_residual;  // none: the sum as it always was
    a = &ground_alloc->allocate(measured, data, wd, f_z);
    if (sc.terrain.flat()) {
      last_normal = a->contact_force.row(2).transpose();
    } else {
      for (int c = 0; c < nc; ++c) last_normal[c] = ground_alloc->contact_axes(c).row(2).dot(a->contact_force.col(c));
    }
    // The authors' pulley-stretch bias: each target moved by the stretch its static torque causes.
    if (sc.joint_stretch_bias > 0.0) {
      stretch.noalias() = sc.joint_stretch_bias * a->joint_torque;
      q_command += stretch;
    }
  } else {
    const Vector6d w = flight->update(t, data, targets.cog, s.p_WB, s.v_WB, s.w_B, s.q_dot);
    if (known.any_known()) aerial_alloc->set_joint_motion_torque(known.torque());
    a = &aerial_alloc->allocate(measured, data, w + wrench_residual - known.wrench());
    q_command = targets.q;
  }
  const double alloc_seconds = seconds_since(t_alloc);
  if (logged) log.allocation_time += alloc_seconds;

  // The commands of this tick (the phase and a hook may replace them).
  command.time = t;
  command.aerial = targets.aerial;
  command.phase = logged ? static_cast<int>(phase) : -1;
  command.thrust = rotor_override ? override_thrust : a->lambda;
  command.phi = rotor_override ? override_phi : a->phi;
  command.theta = rotor_override ? override_theta : a->theta;
  // The authors' takeoff: nominal vectoring angles until the commanded vertical acceleration is high enough.
  if (targets.aerial && !rotor_override && gimbal_hold.holding() &&
      gimbal_hold.update(flight->commanded_vertical_acceleration(), s.p_WB.z())) {
    hold_phi = command.phi;
    hold_theta = command.theta;
    gimbal_hold.nominal_angles(data, hold_phi, hold_theta);
    command.phi = hold_phi;
    command.theta = hold_theta;
  }
  command.joint_targets = q_command;
  // Optional thrust-assisted joint control: the allocation's quasi-static torques (eq 18)
  // as feed-forward, so that the servos, not their position error, carry the load.
  command.joint_feedforward = sc.joint_feedforward && !targets.aerial ? a->joint_torque : zero_torque;
  bool hold_joint_targets = false;
  const bool custom = logged && run && run->sees_commands();
  if (hook || custom) {
    command.sensors = s;
    if (custom) {
      PhaseContext c = context(t);
      c.sensors = &s;
      if (run->after_commands(c, command)) end_after_tick = true;
    }
    if (hook) hook(command);
    check_hook_output("thrust", command.thrust, nr);
    check_hook_output("phi", command.phi, nr);
    check_hook_output("theta", command.theta, nr);
    check_hook_output("joint_targets", command.joint_targets, nj);
    check_hook_output("joint_feedforward", command.joint_feedforward, nj);
    hold_joint_targets = command.joint_targets != q_command;
    q_command = command.joint_targets;
  }
  sim->set_thrusts(command.thrust);
  sim->set_gimbal_targets(command.phi, command.theta);
  sim->set_joint_targets(q_command);
  sim->set_joint_feedforward(command.joint_feedforward);

  // Log what the paper plots (true state, not the sensors): a new row at the first tick of
  // each log interval (a preroll tick writes the next row, which the first tick writes again);
  // the other ticks of the interval add their peaks to it.
  const bool new_row = !logged || rows % log_every == 0 || !row_open;
  if (new_row) grow_log();
  const int k = new_row ? log_rows : log_rows - 1;
  sim->state(truth);
  truth.robot_state(truth_state);
  update_cog(model, truth_state, data);  // the controller is done with the workspace; the log needs the true CoG
  last_cog = data.p_WC;
  if (new_row) write_row(k, logged, t, truth, *a);

  // On the ground the joint profiles are sampled at the physics rate: held for a whole tick,
  // each target step would make the servos' rate-limited setpoints start and stop every tick.
  auto peak = log.joint_torque_peak.row(k);
  auto normal_peak = log.contact_normal_peak.row(k);
  if (new_row) {
    peak.setZero();  // a preroll tick wrote this row before
    normal_peak.setZero();
  }
  for (int i = 0; i < steps_per_tick; ++i) {
    if (i > 0 && !targets.aerial && !hold_joint_targets) {
      if (sc.joint_stretch_bias > 0.0) {
        q_step.noalias() = smoother->update(t + i * sc.sim.dt, targets.q) + stretch;
        sim->set_joint_targets(q_step);
      } else {
        sim->set_joint_targets(smoother->update(t + i * sc.sim.dt, targets.q));
      }
    }
    sim->step(1);
    peak = peak.cwiseMax(sim->applied_joint_torques().cwiseAbs().transpose());
    if (!targets.aerial || i == steps_per_tick - 1) {
      sim->foot_contacts(contacts);
      normal_peak = normal_peak.cwiseMax(contacts.normal.transpose());
    }
  }
  if (new_row) {
    log.joint_torque.row(k) = sim->applied_joint_torques();
    log.thrust.row(k) = sim->applied_thrusts();
    sim->foot_contacts(contacts);
    log.contact_normal.row(k) = contacts.normal;
    log.contact_force.row(k) = Eigen::Map<const Eigen::RowVectorXd>(contacts.force_W.data(), 3 * nc);
  }
  last_sensors = s;

  if (!logged) return;  // preroll: row k is written again by the next tick
  if (new_row) {
    ++log_rows;
    row_open = true;
  }
  ++rows;
  if (max_ticks >= 0 && rows >= max_ticks) {  // the run's limit ends the phase in progress
    finished = true;
    if (run) close_phase(sim->time() - t_origin);
  }
}

// Row k of the log: the true state at the tick's start and its commands.
void LoopInternals::write_row(int k, bool logged, double t, const SimulationState& truth, const AllocationResult& a) {
  const Eigen::Matrix3d R_true = truth.R_WB.toRotationMatrix();
  const CentroidalTarget& target = targets.cog;
  const bool aerial = targets.aerial;
  log.time[k] = t;
  log.mode[k] = aerial ? 1 : 0;
  log.phase[k] = logged ? static_cast<int>(phase) : -1;
  log.cog_position.row(k) = data.p_WC;
  log.cog_target.row(k) = target.p_WC;
  log.base_position.row(k) = truth.p_WB;
  log.base_target.row(k) = targets.base;
  log.base_rpy.row(k) = rpy(R_true);
  log.base_velocity.row(k) = truth.v_WB;
  log.base_position_seen.row(k) = measured.p_WB;
  log.base_rpy_seen.row(k) = rpy(measured.R_WB.toRotationMatrix());
  log.position_error.row(k) =
      aerial ? Eigen::Vector3d(target.p_WC - data.p_WC) : Eigen::Vector3d(targets.base - truth.p_WB);
  log.rotation_error.row(k) = rpy((aerial ? target.R_WC : Eigen::Matrix3d::Identity()).transpose() * R_true);
  log.q.row(k) = truth.q;
  log.q_target.row(k) = q_command;
  log.phi.row(k) = truth.phi;
  log.theta.row(k) = truth.theta;
  log.phi_target.row(k) = command.phi;
  log.theta_target.row(k) = command.theta;
  log.thrust_command.row(k) = command.thrust;
  log.joint_torque_command.row(k) = a.joint_torque;
  if (!aerial)
    log.contact_force_command.row(k) = Eigen::Map<const Eigen::RowVectorXd>(a.contact_force.data(), 3 * nc);
  else
    log.contact_force_command.row(k).setZero();
  for (int f = 0; f < nc; ++f) log.stance(k, f) = aerial ? 0 : (targets.stance[f] ? 1 : 0);
  log.gait_phase[k] = targets.gait_phase;
  log.gait_cycle[k] = targets.gait_cycles;
  log.allocation_status[k] = static_cast<int>(a.status);
  log.allocation_residual[k] = a.residual.norm();
  log.allocation_iterations[k] = a.refinement_iterations;
}

namespace {

// Sets a flag for a scope, back to what it was after (exceptions too).
class FlagScope {
 public:
  explicit FlagScope(bool& flag) : flag_(flag), before_(flag) { flag_ = true; }
  ~FlagScope() { flag_ = before_; }
  FlagScope(const FlagScope&) = delete;
  FlagScope& operator=(const FlagScope&) = delete;

 private:
  bool& flag_;
  const bool before_;
};

}  // namespace

ClosedLoop::Use::Use(const ClosedLoop& loop, const char* call, bool allowed_in_tick) {
  const LoopInternals& in = *loop.in_;
  const std::thread::id me = std::this_thread::get_id();
  std::thread::id holder{};
  if (in.user.compare_exchange_strong(holder, me, std::memory_order_acquire)) {
    taken_ = &in;
    return;
  }
  if (holder != me)
    throw LoopBusyError(std::string("ClosedLoop.") + call +
                        ": the loop is in use by another thread; a loop serves one thread at a time "
                        "(give each thread a loop of its own)");
  if (in.in_tick && !allowed_in_tick)
    throw LoopBusyError(std::string("ClosedLoop.") + call +
                        ": called from the loop's own tick hook or Control callback during a tick (a re-entrant "
                        "call); a callback may read the loop and set its targets, gains and rotor commands, but "
                        "step, step_for, run, reset, take_log, extend and set_hook must wait until the step returns");
}

ClosedLoop::Use::~Use() {
  if (taken_) taken_->user.store(std::thread::id{}, std::memory_order_release);
}

ClosedLoop::ClosedLoop(const RobotModel& model, const Scenario& scenario, const Mission& mission, TickHook hook) {
  scenario.validate(model);
  validate_mission(model, spidar::mission_settings(model, scenario), mission);
  Mission own;
  for (const auto& p : mission) own.push_back(p->clone());
  in_ = std::make_unique<LoopInternals>(model, scenario, std::move(own), std::move(hook));
  in_->reset(-1, nullptr);
}
ClosedLoop::~ClosedLoop() = default;

void ClosedLoop::reset(long long seed, const RobotState* initial) {
  const Use use(*this, "reset");
  const FlagScope ticking(in_->in_tick);  // the preroll's ticks call the hook
  in_->reset(seed, initial);
}

int ClosedLoop::step(int ticks) {
  const Use use(*this, "step");
  if (ticks < 0) throw ModelError("ClosedLoop.step: ticks must be >= 0");
  LoopInternals& in = *in_;
  const FlagScope ticking(in.in_tick);
  // The wall time counts an interrupted step too.
  struct WallTime {
    LoopInternals& in;
    Clock::time_point t0;
    ~WallTime() { in.log.wall_time += seconds_since(t0); }
  } wall{in, Clock::now()};
  int n = 0;
  while (n < ticks && !in.finished) {
    in.tick_once(true);
    ++n;
    if (in.interrupt) in.poll_interrupt();
  }
  return n;
}

int ClosedLoop::step_for(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) {
    std::ostringstream os;
    os << "ClosedLoop.step: duration = " << seconds << " s must be >= 0 and finite";
    throw ModelError(os.str());
  }
  // The ticks whose start times fall in [now, now + seconds).
  const long long ticks = static_cast<long long>(std::ceil(seconds / in_->tick - 1e-9));
  return step(static_cast<int>(std::min<long long>(ticks, std::numeric_limits<int>::max())));
}

void ClosedLoop::run() {
  const Use use(*this, "run");
  while (!in_->finished) step(1 << 20);
}

bool ClosedLoop::done() const { return in_->finished; }
double ClosedLoop::time() const { return in_->sim->time() - in_->t_origin; }
int ClosedLoop::ticks() const { return in_->rows; }
double ClosedLoop::tick_period() const { return in_->tick; }
bool ClosedLoop::aerial() const { return in_->targets.aerial; }
int ClosedLoop::phase_index() const { return static_cast<int>(in_->phase); }
const Mission& ClosedLoop::mission() const { return in_->phases; }
const Scenario& ClosedLoop::scenario() const { return in_->sc; }
const MissionSettings& ClosedLoop::mission_settings() const { return in_->settings; }
const RobotModel& ClosedLoop::model() const { return in_->model; }
const Simulation& ClosedLoop::simulation() const { return *in_->sim; }
SensorReadings ClosedLoop::sensors() const { return in_->sim->sensors(); }
const ControlTick& ClosedLoop::last_command() const { return in_->command; }
Eigen::Vector3d ClosedLoop::cog_position() const {
  // The CoG the last tick logged; before it, the model of the state.
  if (in_->rows > 0) return in_->last_cog;
  ModelData d(in_->model);
  update(in_->model, in_->sim->state().robot_state(), d);
  return d.p_WC;
}

ClosedLoopLog ClosedLoop::log() const {
  ClosedLoopLog out = copy_log_rows(in_->log, in_->log_rows);
  out.first_row = in_->rows_taken;
  return out;
}

ClosedLoopLog ClosedLoop::take_log() {
  const Use use(*this, "take_log");
  LoopInternals& in = *in_;
  // A decimated row whose interval goes on stays to gather the rest of its peaks.
  const bool last_open = in.row_open && !in.finished && in.rows % in.log_every != 0;
  const int n = last_open ? in.log_rows - 1 : in.log_rows;
  const int rest = in.log_rows - n;
  ClosedLoopLog out = take_log_rows(in.log, n, rest);
  out.first_row = in.rows_taken;
  in.rows_taken += n;
  in.log_rows = rest;
  in.row_open = in.row_open && rest > 0;
  return out;
}

int ClosedLoop::rows() const { return in_->rows_taken + in_->log_rows; }

const CentroidalTarget& ClosedLoop::cog_target() const { return in_->targets.cog; }
const Eigen::Vector3d& ClosedLoop::base_target() const { return in_->targets.base; }
void ClosedLoop::set_cog_target(const CentroidalTarget& target) {
  const Use use(*this, "cog_target", true);
  if (!target.p_WC.allFinite() || !target.v_WC.allFinite() || !target.a_WC.allFinite() || !target.R_WC.allFinite() ||
      !target.omega_C.allFinite())
    throw ModelError("ClosedLoop.set_cog_target: every field must be finite");
  in_->targets.cog = target;
}
const CentroidalGains& ClosedLoop::gains() const { return in_->flight->controller().gains(); }
void ClosedLoop::set_gains(const CentroidalGains& gains) {
  const Use use(*this, "gains", true);
  validate_fields(gains, "ClosedLoop.gains.");
  in_->flight->controller().set_gains(gains);
}

void ClosedLoop::set_wrench_residual(const Vector6d& residual) {
  const Use use(*this, "set_wrench_residual", true);
  if (!residual.allFinite()) throw ModelError("ClosedLoop.set_wrench_residual: every component must be finite");
  in_->wrench_residual = residual;
}
const Vector6d& ClosedLoop::wrench_residual() const { return in_->wrench_residual; }

void ClosedLoop::set_rotor_commands(const Eigen::VectorXd& thrust, const Eigen::VectorXd& phi,
                                    const Eigen::VectorXd& theta) {
  const Use use(*this, "set_rotor_commands", true);
  const Eigen::Index nr = in_->nr;
  for (const auto& [name, v] : {std::pair<const char*, const Eigen::VectorXd*>{"thrust", &thrust}, {"phi", &phi},
                                {"theta", &theta}}) {
    if (v->size() != nr || !v->allFinite()) {
      std::ostringstream os;
      os << "ClosedLoop.set_rotor_commands: " << name << " must have " << nr << " finite entries, got " << v->size();
      throw ModelError(os.str());
    }
  }
  in_->override_thrust = thrust;
  in_->override_phi = phi;
  in_->override_theta = theta;
  in_->rotor_override = true;
}
void ClosedLoop::clear_rotor_commands() {
  const Use use(*this, "clear_rotor_commands", true);
  in_->rotor_override = false;
}

void ClosedLoop::extend(const Mission& more) {
  const Use use(*this, "extend");
  // The state at the end of the mission so far: validate the whole mission again.
  Mission all = in_->phases;
  for (const auto& p : more) all.push_back(p);
  validate_mission(in_->model, in_->settings, all);
  for (const auto& p : more) in_->phases.push_back(p->clone());
  if (in_->finished && (in_->max_ticks < 0 || in_->rows < in_->max_ticks)) {
    in_->finished = false;
    in_->start_phase(time(), in_->last_sensors);
  }
}

void ClosedLoop::set_hook(TickHook hook) {
  const Use use(*this, "set_hook");
  in_->hook = std::move(hook);
}

void ClosedLoop::set_interrupt_check(std::function<void()> check, double period) {
  const Use use(*this, "set_interrupt_check");
  if (!(period >= 0.0) || !std::isfinite(period)) {
    std::ostringstream os;
    os << "ClosedLoop.set_interrupt_check: period = " << period << " s must be >= 0 and finite";
    throw ModelError(os.str());
  }
  in_->interrupt = std::move(check);
  in_->interrupt_period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period));
  in_->next_interrupt = Clock::now() + in_->interrupt_period;
}

ClosedLoopLog run_scenario(const RobotModel& model, const Scenario& scenario, const Mission& mission,
                           const TickHook& hook) {
  ClosedLoop loop(model, scenario, mission, hook);
  loop.run();
  return loop.log();
}

}  // namespace spidar
