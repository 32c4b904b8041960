// The closed loop: Bullet physics, sensors, model update, control, wrench allocation and
// servo commands, stepped inside C++ through a mission (a list of phases, mission/).
//
// Contract
// - ClosedLoop(model, scenario, mission) validates the scenario and the mission up front
//   (ModelError naming the phase and field), then resets: the robot starts hovering in the
//   extended pose when the first phase needs the air, else standing on the floor, where
//   preroll_time of standing is simulated before t = 0 and not logged (settled contacts).
// - step(n) runs n control ticks (fewer if the mission ends): the physics at scenario.sim.dt,
//   the controller every round(1 / (control_rate dt)) steps (zero-order hold in between).
//   Each tick: sensors -> model -> the current phase sets the targets (and may hand over to
//   the next phase in the same tick) -> the mode's controller and allocation -> commands
//   (an optional TickHook may replace them) -> physics. Stepping in chunks of any size gives
//   the same log as one call. The loop ends when the last phase ends or at scenario.duration
//   (an upper bound; 0: none). Nothing is allocated per tick except when the log grows.
// - The log (log.hpp) has a rate of its own (scenario.log_rate; 0: every control tick): a row
//   is written at every log_interval-th tick and stands for the interval of ticks up to the
//   next row. It holds that first tick's values, except joint_torque_peak and
//   contact_normal_peak, which are the peaks over the whole interval's physics steps.
// - take_log() drains the finished rows between steps (a long run streams them to disk and
//   keeps bounded memory); log() copies the rows not yet taken. Row indices (the phases'
//   start_row / end_row, first_row) count every row since the reset, taken or not.
// - Aerial mode (Sec. IV-D): position PID + SO(3) attitude -> wrench -> allocation.
//   Terrestrial mode (Sec. IV-E): gravity-only wrench with the stance feet as allocation
//   variables, torso altitude P control on the inner-link rotors, joint PD servos. The
//   phase decides the mode (Takeoff goes to the air, Land to the ground).
// - The controller sees only sensor readings (motion capture, encoders); the log holds the
//   true state and the phases' boundaries and events.
// - One thread at a time: a call into a loop that another thread is inside of throws
//   LoopBusyError, and so does a call from the loop's own tick hook or Control callback that
//   steps or changes what a tick uses (step, step_for, run, reset, take_log, extend, set_hook);
//   reads and the between-steps setters are allowed there (they act from the next tick).
// - An interrupt check (set_interrupt_check) is called between control ticks, at most every
//   `period` of wall time; an exception it throws stops the step between two ticks.
// - Throws ModelError for a bad scenario or mission, SimulationError if the physics diverges.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <stdexcept>

#include "spidar/loop/log.hpp"
#include "spidar/loop/scenario.hpp"
#include "spidar/mission/phase.hpp"

namespace spidar {

/// Called once per control tick (custom controllers, disturbances, logging); a hook that
/// leaves a wrong size or a non-finite value makes the step throw ModelError naming it.
using TickHook = std::function<void(ControlTick&)>;

struct LoopInternals;  // the controllers, planners and workspaces (closed_loop.cpp)

/// A loop called while another thread is inside it, or re-entered from its own tick hook or
/// Control callback by a call that steps or changes what a tick uses.
class LoopBusyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The steppable closed loop. Not copyable; one thread at a time (see the contract).
class ClosedLoop {
 public:
  /// Holds the loop for one call (RAII): taken by the first call of a thread, passed through by
  /// the calls it makes (a hook's, a method's own); another thread's call throws LoopBusyError,
  /// and so does a call that is not `allowed_in_tick` made from a hook during a tick. The
  /// bindings hold one around every call, reads included; `call` names it in the message.
  class Use {
   public:
    Use(const ClosedLoop& loop, const char* call, bool allowed_in_tick = false);
    ~Use();
    Use(const Use&) = delete;
    Use& operator=(const Use&) = delete;

   private:
    const LoopInternals* taken_ = nullptr;  // set by the outermost Use only
  };

  /// Keeps a reference to `model`, which must outlive the loop; copies the scenario and the
  /// mission's phases (later changes to them do not reach this loop). Validates both
  /// (ModelError) and resets.
  ClosedLoop(const RobotModel& model, const Scenario& scenario, const Mission& mission, TickHook hook = {});
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  /// Back to the start of the mission with an empty log (the scenario's gains, no wrench
  /// residual, no rotor commands): the simulation rebuilt (seed: scenario.sim.seed, or `seed`
  /// if >= 0), the robot at `initial` if given (hovering with spinning rotors when the first
  /// phase is aerial, else standing: give a pose on the floor), else at the default start;
  /// then the preroll of ground starts.
  void reset(long long seed = -1, const RobotState* initial = nullptr);
  /// Runs up to `ticks` control ticks; returns how many ran (fewer once the mission is done).
  int step(int ticks = 1);
  /// Runs the ticks that start within the next `seconds` of simulated time.
  int step_for(double seconds);
  /// Runs to the end of the mission (or scenario.duration).
  void run();
  bool done() const;

  double time() const;             ///< s, mission time of the next tick
  int ticks() const;               ///< logged ticks so far
  double tick_period() const;      ///< s, steps_per_tick * sim.dt
  bool aerial() const;             ///< current mode
  int phase_index() const;         ///< current phase (mission size once done)
  const Mission& mission() const;
  const Scenario& scenario() const;
  const MissionSettings& mission_settings() const;
  const RobotModel& model() const;
  const Simulation& simulation() const;
  /// Sensor readings of the last tick (before the first step: of the reset state).
  SensorReadings sensors() const;
  /// True CoG position in W after the last tick (of the reset state before the first).
  Eigen::Vector3d cog_position() const;
  /// Commands of the last tick, as sent to the simulation.
  const ControlTick& last_command() const;
  /// The rows not yet taken (a copy; all of them unless take_log was called), the phases so far.
  ClosedLoopLog log() const;
  /// Moves the finished rows out of the loop (all of them once done; a decimated row whose
  /// interval is still running stays) with the phases so far; the loop's memory for the log
  /// stays bounded by the largest chunk. Concatenating the chunks gives the log of one run.
  ClosedLoopLog take_log();
  int rows() const;                ///< log rows written since the reset (taken or not)

  // Between steps: the aerial CoG target (held by Hover and Control phases; a moving phase
  // writes its own every tick) and the flight gains.
  const CentroidalTarget& cog_target() const;
  void set_cog_target(const CentroidalTarget& target);
  /// The torso position the phase plans on the ground (W; the creeping gait's torso path),
  /// against which the log's position_error is measured in terrestrial mode.
  const Eigen::Vector3d& base_target() const;
  const CentroidalGains& gains() const;
  void set_gains(const CentroidalGains& gains);
  /// Added to the desired wrench (CoG axes: force [N], torque [N m]) before the allocation,
  /// held until changed (a learned residual; zero by default): eq 15's in aerial mode, the
  /// ground allocation's (gravity compensation and planned motion) in terrestrial mode.
  void set_wrench_residual(const Vector6d& residual);
  const Vector6d& wrench_residual() const;
  /// Rotor commands (N_r each: thrust [N], vectoring roll and pitch [rad]) that replace the
  /// allocation's on every tick until cleared (per-rotor control); the simulation clamps them
  /// to [0, max_thrust] and the URDF ranges.
  void set_rotor_commands(const Eigen::VectorXd& thrust, const Eigen::VectorXd& phi, const Eigen::VectorXd& theta);
  void clear_rotor_commands();
  /// Phases appended to the mission (validated against the mode and pose at its end); a
  /// finished loop goes on with them.
  void extend(const Mission& phases);
  void set_hook(TickHook hook);
  /// Called between control ticks while the loop steps, at most every `period` s of wall time
  /// (e.g. a check for Ctrl-C); an exception it throws ends the step after the tick in progress
  /// and propagates: the loop stays between two ticks and can step on. Empty: none.
  void set_interrupt_check(std::function<void()> check, double period = 0.05);

 private:
  std::unique_ptr<LoopInternals> in_;
};

/// Runs `mission` to its end (or scenario.duration) and returns the log.
ClosedLoopLog run_scenario(const RobotModel& model, const Scenario& scenario, const Mission& mission,
                           const TickHook& hook = {});

}  // namespace spidar
