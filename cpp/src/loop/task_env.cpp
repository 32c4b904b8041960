#include "spidar/loop/task_env.hpp"

#include <cmath>
#include <sstream>

#include "spidar/mission/hover.hpp"
#include "spidar/mission/land.hpp"
#include "spidar/mission/stand.hpp"
#include "spidar/mission/transform.hpp"
#include "spidar/mission/walk.hpp"

namespace spidar {
namespace {

constexpr double kFar = 1e3;  // m, the observation's bound on positions

// Portable draws from the 64-bit Mersenne Twister (its output is fixed by the standard; the
// library's distributions are not): uniform in [lo, hi).
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

Eigen::VectorXd concat(std::initializer_list<Eigen::VectorXd> parts) {
  Eigen::Index n = 0;
  for (const auto& p : parts) n += p.size();
  Eigen::VectorXd out(n);
  n = 0;
  for (const auto& p : parts) {
    out.segment(n, p.size()) = p;
    n += p.size();
  }
  return out;
}

Eigen::VectorXd constant(Eigen::Index n, double value) { return Eigen::VectorXd::Constant(n, value); }

constexpr double kRoughAmplitude = 0.03;  // m, of the drawn rough ground at difficulty 1

}  // namespace

TaskEnv::TaskEnv(const RobotModel& model, const Scenario& scenario, const EnvSettings& settings)
    : model_(model), scenario_(scenario), settings_(settings) {
  validate_fields(settings_);
  Scenario sc = scenario_;
  sc.duration = settings_.episode_time;
  sc.validate(model_);

  // The mission of the task, and Land's start: hovering in the standing pose.
  if (settings_.task == EnvTask::Land) {
    mission_ = {std::make_shared<Land>(), [] {
                  auto stand = std::make_shared<Stand>();
                  stand->duration = 1.0;
                  return stand;
                }()};
    RobotState s = model_.neutral_state();
    s.q = standing_pose(model_, sc);
    ModelData d(model_);
    update(model_, s, d);
    s.p_WB = Eigen::Vector3d(0.0, 0.0, sc.hover_height - d.p_WC.z());
    start_ = s;
  } else if (settings_.task == EnvTask::Walk) {  // from the loop's standing start on the ground
    auto stand = std::make_shared<Stand>();
    stand->duration = 0.5;
    auto walk = std::make_shared<Walk>();
    walk->cycles = 1;
    mission_ = {stand, walk};
    if (settings_.action == EnvAction::Gains)
      throw ModelError("EnvSettings.action = Gains: the Walk task's ground control has no flight gains; "
                       "use Wrench or Rotors");
  } else if (settings_.task == EnvTask::Transform) {
    auto settle = std::make_shared<Hover>(), hold = std::make_shared<Hover>();
    settle->duration = 0.5;
    hold->duration = settings_.episode_time;
    auto fold = std::make_shared<Transform>();
    fold->pose = "standing";
    fold->time = 8.0;
    mission_ = {settle, fold, hold};
  } else {
    auto hover = std::make_shared<Hover>();
    hover->duration = settings_.episode_time + 1.0;
    mission_ = {hover};
  }
  validate_mission(model_, mission_settings(model_, sc), mission_);

  // Action spaces: the wrench scale from the URDF's limits (the thrust margin over the weight,
  // the smallest rotor's thrust at the farthest rotor's lever), rotor commands within the
  // thrust and gimbal ranges, gains up to 4 x the paper's.
  const int nr = model_.num_rotors();
  const Eigen::VectorXd lam = model_.max_thrust();
  const double weight = model_.total_mass() * kGravity;
  ModelData data(model_);
  update(model_, model_.neutral_state(), data);
  const double reach = data.rotor_position.colwise().norm().maxCoeff();
  wrench_limit_ << constant(3, nr * lam.minCoeff() - weight), constant(3, lam.minCoeff() * reach);
  wrench_limit_ *= settings_.action_scale;
  const RobotDescription& d = model_.description();
  Eigen::VectorXd roll_lo(nr), roll_hi(nr), pitch_lo(nr), pitch_hi(nr);
  for (int i = 0; i < nr; ++i) {
    roll_lo[i] = d.joints[d.rotors[i].roll_joint].lower;
    roll_hi[i] = d.joints[d.rotors[i].roll_joint].upper;
    pitch_lo[i] = d.joints[d.rotors[i].pitch_joint].lower;
    pitch_hi[i] = d.joints[d.rotors[i].pitch_joint].upper;
  }
  const CentroidalGains paper;
  const Eigen::VectorXd paper_gains = concat({paper.kf_p, paper.kf_i, paper.kf_d, paper.kt_p, paper.kt_i, paper.kt_d});
  switch (settings_.action) {
    case EnvAction::Wrench:
      action_low_ = constant(6, -1.0);
      action_high_ = constant(6, 1.0);
      neutral_action_ = Eigen::VectorXd::Zero(6);
      break;
    case EnvAction::Rotors:
      action_low_ = concat({Eigen::VectorXd::Zero(nr), roll_lo, pitch_lo});
      action_high_ = concat({lam, roll_hi, pitch_hi});
      neutral_action_ = concat({constant(nr, weight / nr), Eigen::VectorXd::Zero(2 * nr)});
      break;
    case EnvAction::Gains:
      action_low_ = Eigen::VectorXd::Zero(18);
      action_high_ = 4.0 * paper_gains;
      neutral_action_ = paper_gains;
      break;
  }
  // Observation bounds: the simulation's divergence limits (it stops before them), the
  // quaternion's unit ball, the URDF's joint and gimbal ranges, the action space.
  const double v = sc.sim.max_base_speed, w = sc.sim.max_base_angular_speed;
  obs_low_ = concat({constant(3, -kFar), constant(4, -1.0), constant(3, -v), constant(3, -w), model_.joint_lower(),
                     roll_lo, pitch_lo, constant(3, -kFar), action_low_});
  obs_high_ = concat({constant(3, kFar), constant(4, 1.0), constant(3, v), constant(3, w), model_.joint_upper(),
                      roll_hi, pitch_hi, constant(3, kFar), action_high_});
  last_action_ = neutral_action_;
  seed(0);
}

void TaskEnv::seed(std::uint64_t seed) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
  rng_.seed(seq);
}

void TaskEnv::check_action(const Eigen::Ref<const Eigen::VectorXd>& action, const std::string& what) const {
  if (action.size() != action_size()) {
    std::ostringstream os;
    os << what << " has " << action.size() << " entries; this env's actions have " << action_size();
    throw ModelError(os.str());
  }
  for (Eigen::Index i = 0; i < action.size(); ++i)
    if (!std::isfinite(action[i])) {
      std::ostringstream os;
      os << what << "[" << i << "] = " << action[i] << " is not finite";
      throw ModelError(os.str());
    }
}

void TaskEnv::reset(Eigen::Ref<Eigen::VectorXd> obs, EnvStep& out, const EnvRandomization* options) {
  const EnvRandomization& r = options ? *options : settings_.randomize;
  validate_fields(r, "randomize.");
  // The episode's draws, in a fixed order: the simulation's seed, the push, the hover target.
  Scenario sc = scenario_;
  sc.duration = settings_.episode_time;
  sc.sim.seed = rng_() >> 33;
  if (r.mass > 0.0) sc.sim.mass_error_std = r.mass;
  if (r.com > 0.0) sc.sim.com_error_std = r.com;
  if (r.sensor_noise) {
    sc.sim.mocap_noise = sc.sim.encoder_noise = true;
    sc.sim.mocap_rate = 100.0;
  }
  if (r.rotor_noise) sc.sim.rotor_noise = sc.sim.rotor_lag = true;
  if (r.rotor_spread > 0.0) sc.sim.thrust_spread_std = r.rotor_spread;
  if (r.push > 0.0) {
    ExternalWrench push;
    push.link = model_.description().links.front().name;
    for (int k = 0; k < 3; ++k) push.force_W[k] = uniform(rng_, -1.0, 1.0) * r.push;
    push.start = uniform(rng_, 0.2, 0.8) * settings_.episode_time;
    push.stop = push.start + 0.2;
    sc.external_wrenches.push_back(push);
  }
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (settings_.task == EnvTask::Hover)
    for (int k = 0; k < 3; ++k) offset[k] = uniform(rng_, -1.0, 1.0) * settings_.target_range;
  if (r.terrain > 0.0) {  // drawn last: without it the draws before are as they always were
    TerrainRough rough;
    rough.length = rough.width = 4.0;
    rough.amplitude = kRoughAmplitude * r.terrain;
    rough.wavelength = 0.3;
    rough.border = 0.2;
    rough.seed = rng_() >> 33;
    sc.terrain = Terrain();
    sc.terrain.rough.push_back(rough);
  }

  // Checked before the last episode's loop is replaced: a refused setting leaves it in place.
  sc.validate(model_);
  validate_mission(model_, mission_settings(model_, sc), mission_);
  loop_.emplace(model_, sc, mission_);
  if (start_) loop_->reset(-1, &*start_);
  diverged_ = false;
  steps_ = 0;
  touched_down_ = false;
  start_cog_ = loop_->cog_target().p_WC;
  hover_target_ = start_cog_ + offset;
  last_action_ = neutral_action_;
  const Eigen::VectorXd target = target_now();
  if (target.size()) {
    CentroidalTarget t = loop_->cog_target();
    t.p_WC = target.head<3>();
    t.v_WC = target.tail<3>();
    loop_->set_cog_target(t);
  }
  observe(obs);
  out = EnvStep();
  out.cog = loop_->cog_position();
  out.target = loop_->cog_target().p_WC;
  out.position_error = (out.cog - out.target).norm();
}

Eigen::VectorXd TaskEnv::target_now() const {
  if (settings_.task == EnvTask::Track) {  // a circle of target_range at 0.1 Hz around the start
    const double w = 2.0 * M_PI * 0.1, t = loop_->time(), r = settings_.target_range;
    Eigen::VectorXd out(6);
    out << start_cog_ + r * Eigen::Vector3d(std::cos(w * t) - 1.0, std::sin(w * t), 0.0),
        r * w * Eigen::Vector3d(-std::sin(w * t), std::cos(w * t), 0.0);
    return out;
  }
  if (settings_.task == EnvTask::Hover) {
    Eigen::VectorXd out(6);
    out << hover_target_, Eigen::Vector3d::Zero();
    return out;
  }
  return Eigen::VectorXd();  // the mission's phases set the target
}

void TaskEnv::observe(Eigen::Ref<Eigen::VectorXd> obs) const {
  const SensorReadings s = loop_->sensors();
  if (obs.size() != observation_size()) throw ModelError("TaskEnv: the observation buffer has the wrong size");
  obs << s.p_WB, s.R_WB.x(), s.R_WB.y(), s.R_WB.z(), s.R_WB.w(), s.v_WB, s.w_B, s.q, s.phi, s.theta,
      (walking() ? loop_->base_target() : loop_->cog_target().p_WC) - s.p_WB, last_action_;
  // Encoders may read a hair beyond a range (noise): the observation stays in its space.
  obs = obs.cwiseMax(obs_low_).cwiseMin(obs_high_);
}

void TaskEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> obs, EnvStep& out) {
  if (!loop_) throw ModelError("TaskEnv.step before the first reset");
  if (diverged_) throw ModelError("TaskEnv.step after the simulation diverged: reset first");
  check_action(action, "action");
  out = EnvStep();
  last_action_ = action.cwiseMax(action_low_).cwiseMin(action_high_);
  const int nr = model_.num_rotors();
  ClosedLoop& l = *loop_;
  const Eigen::VectorXd target = target_now();
  if (target.size()) {
    CentroidalTarget t = l.cog_target();
    t.p_WC = target.head<3>();
    t.v_WC = target.tail<3>();
    l.set_cog_target(t);
  }
  switch (settings_.action) {
    case EnvAction::Wrench:
      l.set_wrench_residual(last_action_.cwiseProduct(wrench_limit_));
      break;
    case EnvAction::Rotors:
      l.set_rotor_commands(last_action_.head(nr), last_action_.segment(nr, nr), last_action_.tail(nr));
      break;
    case EnvAction::Gains: {
      CentroidalGains g = l.gains();
      Eigen::Vector3d* parts[] = {&g.kf_p, &g.kf_i, &g.kf_d, &g.kt_p, &g.kt_i, &g.kt_d};
      for (int k = 0; k < 6; ++k) *parts[k] = last_action_.segment<3>(3 * k);
      l.set_gains(g);
      break;
    }
  }
  ++steps_;
  try {
    l.step(settings_.ticks_per_step);
  } catch (const SimulationError& e) {
    // The zero state stands for the diverged one; the episode ends.
    diverged_ = true;
    obs.setZero();
    obs.tail(action_size()) = last_action_;
    obs = obs.cwiseMax(obs_low_).cwiseMin(obs_high_);
    out.reward = -10.0;
    out.terminated = true;
    out.error = e.what();
    return;
  }
  observe(obs);

  // The truth beside the observation: rewards and the end of the episode.
  const SimulationState truth = l.simulation().state();
  const FootContacts feet = l.simulation().foot_contacts();
  const Eigen::Matrix3d R = truth.R_WB.toRotationMatrix();
  const double roll = std::atan2(R(2, 1), R(2, 2)), pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double ground = feet.normal.sum() + feet.other_force_W.z(), speed = truth.v_WB.norm();
  out.cog = l.cog_position();
  // Walk: the CoG where the torso's plan puts it (the gait plans the torso, not the CoG).
  out.target = walking() ? Eigen::Vector3d(out.cog + l.base_target() - truth.p_WB) : l.cog_target().p_WC;
  out.position_error = (out.cog - out.target).norm();
  out.tilt_deg = std::max(std::abs(roll), std::abs(pitch)) * (180.0 / M_PI);
  const double effort = settings_.action == EnvAction::Wrench ? last_action_.squaredNorm() : 0.0;
  out.reward = std::exp(-out.position_error / 0.05) - 0.01 * effort;
  const bool flying = settings_.task != EnvTask::Land && settings_.task != EnvTask::Walk;
  const bool fell = out.tilt_deg > 60.0 || truth.p_WB.z() < 0.15 || (flying && ground > 1.0);
  out.terminated = fell;
  if (settings_.task == EnvTask::Land) {
    if (!touched_down_ && ground > 1.0) {
      touched_down_ = true;
      out.reward -= 10.0 * speed;
    }
    if (l.done()) {
      const bool steady = l.phase_index() >= 2 && speed < 0.02 && out.tilt_deg < 5.0;
      if (steady) out.reward += 10.0;
      out.terminated = true;
      out.landed = steady ? 1 : 0;
    }
  } else if (l.done()) {
    out.truncated = true;
  }
  if (fell) out.reward = -10.0;
  if (settings_.max_episode_steps > 0 && steps_ >= settings_.max_episode_steps) out.truncated = true;
}

}  // namespace spidar
