// Missions: an experiment as a sequence of phases (stand, lift a leg, walk, take off, hover,
// transform, fly, land, or hand each tick to a callable), run by the closed loop (loop/).
//
// Contract
// - A Phase is a small description whose public fields are its parameters (SI units, times
//   relative to the phase's start), listed once in its fields() (name, unit, range, doc): the
//   ranges are checked before the run, the bindings and the mission files' tables come from
//   the list. When the phase begins, the loop starts a run of it (PhaseRun) and updates it every
//   control tick, before the mode's controller, until the phase's end condition holds.
// - A phase sees a narrow context (PhaseContext): the run's settings it may read, the model at
//   the measured state and the sensors (const), the allocated foot forces of the last tick, the
//   targets it may set (PhaseTargets: the mode, joint targets, contact set and load bounds, torso
//   and CoG targets, and two requests to the loop: start the flight controller over, restart the
//   joint profiles), and an event sink for its record. Nothing of the loop's internals.
// - A tick at which a phase ends belongs to the next phase: it starts and updates in the
//   same tick (a phase of duration d has d / tick ticks). A phase that ends on time hands its
//   nominal end time to the next one, so a mission's schedule does not drift by a tick per
//   phase. The mission ends at the first tick the last phase does not want.
// - Modes (Sec. IV-D, IV-E): each phase needs the robot on the ground or in the air and
//   leaves it so (Takeoff: ground -> air; Land: air -> ground; Control keeps the mode).
//   On the ground the joints hold the standing pose between phases.
// - validate_mission checks before anything runs: each phase's fields, the order of the
//   modes (no Walk while airborne), the joint speeds of the poses, and that the mission ends
//   (a phase lasting forever needs a limit on the run) and that it lasts (not every phase
//   0 s long). ModelError names the phase
//   ("mission[2] Walk: ...") and the field with its value.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "spidar/common/fields.hpp"
#include "spidar/control/centroidal_control.hpp"
#include "spidar/gait/creeping_gait.hpp"
#include "spidar/model/robot_model.hpp"
#include "spidar/sim/simulation.hpp"  // SensorReadings

namespace spidar {

enum class Mode { Terrestrial, Aerial, Keep };
const char* to_string(Mode mode);

constexpr double kForever = std::numeric_limits<double>::infinity();

/// What phases may read of the run's settings (the loop derives it from its Scenario).
struct MissionSettings {
  Eigen::VectorXd standing_pose;  ///< N_J [rad]: where a standing robot's joints are
  GaitConfig gait;                ///< every Walk's gait settings (a Walk sets cycles, stride, direction)
  bool run_has_limit = false;     ///< the run ends at a duration limit (phases may last forever)
};

/// What validation tracks from phase to phase.
struct MissionState {
  bool aerial = false;
  Eigen::VectorXd pose;       ///< joint targets, N_J
  bool bounded = true;        ///< every phase so far ends by itself
  bool instant = false;       ///< set by a phase's check when it lasts 0 s (ends at its first tick)
};

/// One control tick as a hook or a Control phase sees it: the sensor readings and the commands
/// the built-in controller and allocation computed, which it may replace before they reach the
/// simulation (and the log). Sizes N_r for the rotor commands, N_J for the joints.
struct ControlTick {
  double time = 0.0;        ///< s (negative during the preroll of ground starts)
  bool aerial = false;      ///< aerial mode (else terrestrial)
  int phase = -1;           ///< index of the mission phase (-1 during the preroll)
  SensorReadings sensors;   ///< what the controller saw this tick
  Eigen::VectorXd thrust;             ///< lambda [N]
  Eigen::VectorXd phi, theta;         ///< vectoring angle targets [rad]
  Eigen::VectorXd joint_targets;      ///< [rad]; if changed they are held over the tick
  Eigen::VectorXd joint_feedforward;  ///< [N m]
};

/// The targets a phase may set. The loop owns them; they persist from tick to tick and from
/// phase to phase.
struct PhaseTargets {
  bool aerial = false;                ///< the mode (Takeoff and Land change it)
  Eigen::VectorXd q;                  ///< N_J joint targets [rad]
  std::vector<bool> stance;           ///< N_c allocation contact set (terrestrial)
  Eigen::VectorXd normal_limit;       ///< N_c bound on each foot's allocated force [N]
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  ///< torso target in W (terrestrial) [m]
  CentroidalTarget cog;               ///< CoG target (aerial)
  // Requests to the loop, carried out before this tick's controller runs.
  double take_off_gain_ramp = -1.0;   ///< >= 0: start the flight controller over, its gains ramped in over this [s]
  bool restart_joint_profiles = false;  ///< the joint profiles start again at rest at q
  // What the log shows of the phase this tick.
  int gait_phase = -1;                ///< GaitPhase (-1: no gait)
  int gait_cycles = 0;                ///< gait cycles completed in the run
};

/// Where a phase reports what it measured.
class EventSink {
 public:
  virtual ~EventSink() = default;
  /// An event of the current phase (into its record): a touchdown's time, a count, ...
  virtual void event(const std::string& name, double value) = 0;
  /// A time of the whole run kept at its first occurrence (the first takeoff, the first leg
  /// lift's touchdown): "takeoff_time", "touchdown_time".
  virtual void first(const std::string& name, double value) = 0;
};

/// What a phase run reads and sets each tick.
struct PhaseContext {
  const RobotModel& model;
  const MissionSettings& settings;
  double tick = 0.0;                      ///< s, control period
  double t = 0.0;                         ///< s, this tick
  double t0 = 0.0;                        ///< s, the phase's start (nominal)
  const SensorReadings* sensors = nullptr;
  const ModelData* data = nullptr;        ///< the model at the measured state
  const Eigen::VectorXd* last_normal = nullptr;  ///< N_c allocated normal force n.f_c of the last ground tick [N]
  PhaseTargets& targets;
  EventSink& events;
  const TerrainMap* terrain = nullptr;    ///< the known ground (null: the plane z = 0)
};

class PhaseRun {
 public:
  virtual ~PhaseRun() = default;
  /// Sets this tick's targets; returns true when the phase's end condition holds now.
  virtual bool update(PhaseContext& context) = 0;
  /// A phase that sees the tick's commands (Control) says so; the loop then calls
  /// after_commands once they are built: it may replace them; true ends the phase after this tick.
  virtual bool sees_commands() const { return false; }
  virtual bool after_commands(PhaseContext&, ControlTick&) { return false; }
  /// When update() returned true on time: its nominal end time (NaN: the tick's time).
  double nominal_end = std::numeric_limits<double>::quiet_NaN();
};

class Phase {
 public:
  virtual ~Phase() = default;
  /// The phase's kind, as written in a mission file ("Walk").
  virtual const char* type() const = 0;
  /// Mode the phase needs at its start (Keep: either) and the mode it leaves (Keep: the same).
  virtual Mode needs() const = 0;
  virtual Mode leaves() const { return Mode::Keep; }
  /// Checks the fields (their ranges, then against the model and the settings) for the state at
  /// the phase's start and advances the state to its end. Throws ModelError naming the field.
  virtual void check(const RobotModel& model, const MissionSettings& settings, MissionState& state) const = 0;
  virtual std::unique_ptr<PhaseRun> start(PhaseContext& context) const = 0;
  virtual std::shared_ptr<Phase> clone() const = 0;

  std::string label;  ///< optional name in the log and the metrics (default: the type)
  std::string name() const { return label.empty() ? type() : label; }
};

using Mission = std::vector<std::shared_ptr<const Phase>>;

/// What a phase type is: its name in mission files, the mode it needs and the one it leaves.
struct PhaseKind {
  const char* type;
  Mode needs;
  Mode leaves = Mode::Keep;
};

/// The boilerplate of a phase type P, from its `static constexpr PhaseKind kKind`: its type,
/// modes and copy. P adds its fields, check() and start().
template <class P>
class PhaseOf : public Phase {
 public:
  const char* type() const override { return P::kKind.type; }
  Mode needs() const override { return P::kKind.needs; }
  Mode leaves() const override { return P::kKind.leaves; }
  std::shared_ptr<Phase> clone() const override { return std::make_shared<P>(static_cast<const P&>(*this)); }
};

/// Mode the mission starts in: the first phase's need (Control alone: on the ground).
bool mission_starts_in_air(const Mission& mission);
/// Checks every phase in order from the mission's start (see the contract). Returns the
/// state at the end. `first_index` numbers the phases in messages (for extensions).
MissionState validate_mission(const RobotModel& model, const MissionSettings& settings, const Mission& mission,
                              const MissionState* start = nullptr, int first_index = 0);

// ---- Shared by the phases ----

/// A time `end` counts as reached at a tick within 1e-9 s of it: tick times are sums of dt and
/// carry rounding, so a phase of 2 s must not get one tick more at t = 1.9999999999999998.
bool time_reached(double t, double end);
/// True once `duration` has passed since the phase's nominal start, which it then hands on as
/// the nominal end (every phase that ends on time).
bool ended_after(const PhaseContext& c, double duration, PhaseRun& run);

/// Ends `duration` after the phase's nominal start.
class TimedRun : public PhaseRun {
 public:
  explicit TimedRun(double duration) : duration_(duration) {}
  bool update(PhaseContext& c) override { return ended_after(c, duration_, *this); }

 protected:
  double duration_;
};

/// The largest rate of a cosine profile over `time` between two poses, against the servos'
/// speed limit; throws ModelError naming `time`.
void check_joint_speed(const RobotModel& model, const Eigen::VectorXd& from, const Eigen::VectorXd& to, double time);
/// Time for a cosine profile between two poses at 80 % of the servos' speed limit (>= 1 s).
double transform_time_for(const RobotModel& model, const Eigen::VectorXd& from, const Eigen::VectorXd& to);

}  // namespace spidar
