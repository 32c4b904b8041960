// A learning task on the closed loop (what spidar.envs wraps as a Gymnasium environment): an
// episode is a ClosedLoop of the task's mission, a step applies an action, runs the loop's
// ticks and gives the observation, the reward and whether the episode ended.
//
// Contract
// - Tasks: Hover (reach and hold a target drawn near the start), Track (a target moving on a
//   circle of target_range at 0.1 Hz), Land (from a hover in the standing pose into a stable
//   stance), Transform (fold the legs to the standing pose in flight), Walk (from standing on
//   the ground, one 0.2 m cycle of the creeping gait with the scenario's gait settings; the
//   target is where the gait's torso plan puts the CoG; the episode ends after the cycle).
// - Actions: Wrench (6, in [-1, 1]: a residual on the desired wrench of eq 15, scaled by
//   wrench_limit()), Rotors (3 N_r: thrusts [N], vectoring roll and pitch [rad] replacing the
//   allocation), Gains (18: the diagonal gains of eqs 11-12; not for Walk, whose ground
//   control has no such gains: ModelError). An action is clipped to
//   [action_low(), action_high()]; a non-finite entry throws ModelError naming it.
// - Observation (from the sensors): base position W (3), orientation xyzw (4), velocity W (3),
//   body rate B (3), q (N_J), phi, theta (N_r each), CoG target (Walk: the planned torso
//   position) minus base position W (3), the last action (as clipped); clipped to
//   [observation_low(), observation_high()].
// - Reward: exp(-|CoG - target| / 0.05) - 0.01 |a|^2 (the effort only for Wrench); a fall
//   (tilt > 60 deg, base below 0.15 m, ground contact in a flying task: not Land nor Walk)
//   or a diverged simulation gives -10 and ends the episode (terminated); Land: -10 per m/s of touchdown
//   speed, +10 for a steady stance at the end (terminated). Truncated at episode_time (the
//   loop's duration) or after max_episode_steps steps (0: no such limit).
// - Randomness: every episode draws, from the env's own stream (seed()), the simulation's seed,
//   the push (force and start), the hover target and the ground; the same seed gives the same
//   episodes, bit for bit, on any thread. Without seed() the stream starts from seed 0.
// - Terrain (randomize.terrain = d > 0): the episode's ground is random rough ground (the
//   terrain generators' "random rough" with a difficulty, as in Isaac Lab) of amplitude 3 d cm
//   and wavelength 0.3 m on a 4 m square under the start, its noise seed drawn, on the plane;
//   d = 0 keeps the scenario's terrain and draws nothing. The episode's: loop()->scenario().terrain.
// - Not thread-safe: one thread steps one env at a time (different envs may step in parallel;
//   they share only the const model).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <optional>
#include <random>
#include <string>

#include "spidar/common/fields.hpp"
#include "spidar/loop/closed_loop.hpp"

namespace spidar {

/// What each episode draws or switches on (reset options; the env's defaults otherwise).
struct EnvRandomization {
  double mass = 0.0;          ///< std of the per-link mass and inertia scale (0: the settings')
  double com = 0.0;           ///< m, std of the COM offsets (0: the settings')
  bool sensor_noise = false;  ///< motion capture (100 Hz) and encoder noise on
  bool rotor_noise = false;   ///< thrust noise and rotor lag on
  double rotor_spread = 0.0;  ///< std of each rotor's thrust coefficient (0: the settings')
  double push = 0.0;          ///< N, largest force of a 0.2 s push on the torso at a random time (0: none)
  double terrain = 0.0;       ///< difficulty of the ground drawn each episode, 0 to 1 (0: the scenario's)
  template <class V>
  static void fields(V&& v) {
    using R = EnvRandomization;
    v(&R::mass, {"mass", "", ">= 0", "std of the per-link mass and inertia scale (0: the settings')"});
    v(&R::com, {"com", "m", ">= 0", "std of the COM offsets (0: the settings')"});
    v(&R::sensor_noise, {"sensor_noise", "", "any", "motion capture (100 Hz) and encoder noise on"});
    v(&R::rotor_noise, {"rotor_noise", "", "any", "thrust noise and rotor lag on"});
    v(&R::rotor_spread, {"rotor_spread", "", ">= 0", "std of each rotor's thrust coefficient (0: the settings')"});
    v(&R::push, {"push", "N", ">= 0", "largest force of a 0.2 s push at a random time (0: none)"});
    v(&R::terrain, {"terrain", "", "[0, 1]", "difficulty of the ground drawn each episode (0: the scenario's)"});
  }
};

enum class EnvTask { Hover, Track, Land, Transform, Walk };
enum class EnvAction { Wrench, Rotors, Gains };

/// The task, its action and its episodes.
struct EnvSettings {
  EnvTask task = EnvTask::Hover;
  EnvAction action = EnvAction::Wrench;
  double episode_time = 5.0;     ///< s
  int ticks_per_step = 1;        ///< control ticks per step
  double action_scale = 0.1;     ///< share of the URDF's limits a wrench action of 1 stands for
  double target_range = 0.3;     ///< m, hover target offset (each axis) and track radius
  int max_episode_steps = 0;     ///< truncate after this many steps (0: at episode_time only)
  EnvRandomization randomize;    ///< every episode's (reset options replace it for one episode)
  template <class V>
  static void fields(V&& v) {
    using S = EnvSettings;
    v(&S::task, {"task", "", "any", "Hover, Track, Land, Transform or Walk"});
    v(&S::action, {"action", "", "any", "Wrench (residual of eq 15), Rotors (thrusts and angles) or Gains (eqs 11-12)"});
    v(&S::episode_time, {"episode_time", "s", "> 0", "an episode's length at most"});
    v(&S::ticks_per_step, {"ticks_per_step", "", ">= 1", "control ticks per step"});
    v(&S::action_scale, {"action_scale", "", "> 0", "share of the URDF's limits a wrench action of 1 stands for"});
    v(&S::target_range, {"target_range", "m", ">= 0", "hover target offset per axis, track radius"});
    v(&S::max_episode_steps, {"max_episode_steps", "", ">= 0; 0: none", "truncate after this many steps"});
    v(&S::randomize, {"randomize", "", "any", "what every episode draws"});
  }
};

/// What a step (or a reset) gives besides the observation.
struct EnvStep {
  double reward = 0.0;
  bool terminated = false, truncated = false;
  Eigen::Vector3d cog = Eigen::Vector3d::Zero();     ///< m, true CoG in W
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< m, CoG target in W (Walk: the CoG shifted by the torso's error to its plan)
  double position_error = 0.0;  ///< m, |cog - target|
  double tilt_deg = 0.0;        ///< largest of |roll|, |pitch|
  int landed = -1;              ///< Land's last step: 1 steady stance, 0 not; -1 otherwise
  std::string error;            ///< the simulation's message when it diverged
};

class TaskEnv {
 public:
  /// Keeps a reference to `model` (it must outlive the env); copies the scenario (the settings
  /// of every episode; its duration becomes episode_time). ModelError for bad settings.
  TaskEnv(const RobotModel& model, const Scenario& scenario, const EnvSettings& settings);

  int observation_size() const { return static_cast<int>(obs_low_.size()); }
  int action_size() const { return static_cast<int>(action_low_.size()); }
  const Eigen::VectorXd& observation_low() const { return obs_low_; }
  const Eigen::VectorXd& observation_high() const { return obs_high_; }
  const Eigen::VectorXd& action_low() const { return action_low_; }
  const Eigen::VectorXd& action_high() const { return action_high_; }
  /// The wrench action's scale (force N, torque N m, CoG axes).
  const Vector6d& wrench_limit() const { return wrench_limit_; }
  const EnvSettings& settings() const { return settings_; }
  /// s of simulated time per step (ticks_per_step control periods).
  double step_period() const { return settings_.ticks_per_step * scenario_.steps_per_tick() * scenario_.sim.dt; }
  const RobotModel& model() const { return model_; }

  /// Restarts the episodes' random stream.
  void seed(std::uint64_t seed);
  /// A new episode (`options`: this episode's randomisation instead of the settings'): the
  /// first observation into `obs` (observation_size()), cog and target into `out`.
  void reset(Eigen::Ref<Eigen::VectorXd> obs, EnvStep& out, const EnvRandomization* options = nullptr);
  /// One step. ModelError for a wrong size or a non-finite entry, or when no episode runs
  /// (before the first reset, after a diverged step).
  void step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> obs, EnvStep& out);
  /// Throws ModelError naming `what` (e.g. "action") if `action` has the wrong size or a
  /// non-finite entry.
  void check_action(const Eigen::Ref<const Eigen::VectorXd>& action, const std::string& what) const;

  bool running() const { return loop_.has_value() && !diverged_; }
  int episode_steps() const { return steps_; }
  /// The current episode's loop (nullptr before the first reset). A reset builds the next
  /// episode's loop in the same place, so the pointer stays valid for the env's life.
  ClosedLoop* loop() { return loop_ ? &*loop_ : nullptr; }
  const ClosedLoop* loop() const { return loop_ ? &*loop_ : nullptr; }

 private:
  bool walking() const { return settings_.task == EnvTask::Walk; }
  void observe(Eigen::Ref<Eigen::VectorXd> obs) const;
  Eigen::VectorXd target_now() const;  // (6,) position, velocity; empty when the phases set it

  const RobotModel& model_;
  const Scenario scenario_;
  const EnvSettings settings_;
  Mission mission_;
  std::optional<RobotState> start_;  // Land: hovering in the standing pose
  Vector6d wrench_limit_;
  Eigen::VectorXd action_low_, action_high_, obs_low_, obs_high_, neutral_action_;
  std::mt19937_64 rng_;

  std::optional<ClosedLoop> loop_;
  bool diverged_ = false;
  int steps_ = 0;
  Eigen::Vector3d start_cog_ = Eigen::Vector3d::Zero(), hover_target_ = Eigen::Vector3d::Zero();
  bool touched_down_ = false;
  Eigen::VectorXd last_action_;
};

}  // namespace spidar
