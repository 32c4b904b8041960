// The Bullet simulation of SPIDAR, built from the same description as the model.
//
// Contract
// - A Simulation is built from a `const RobotModel&` and keeps a reference to it: the model
//   must outlive the simulation (many simulations may share one model). Bullet stays behind
//   this header (pimpl); nothing here includes a Bullet header.
// - The multibody: the root link is the floating base, every revolute joint is one Bullet
//   link, and every fixed-joint child is merged into its movable parent (mass, COM and
//   inertia combined exactly, collision shapes moved into the parent). For SPIDAR: a base
//   and 32 revolute links. Self-collision is on, but a link never collides with any of its
//   ancestors (Bullet filters only the direct parent by default).
// - The ground: the plane z = 0 by default, or a Terrain (terrain/terrain.hpp) given at
//   construction: its static bodies are built from the same primitives as terrain(), the map
//   the planners read, so that a vertical ray meets the world's surface at the map's height
//   (cast_terrain_ray). With the default Terrain the world is the plane alone, as before.
// - Frames as in the model: W world (z up, ground plane z = 0), B baselink, L link frames,
//   F_i = `thrust{i}` (+z is the thrust direction). Quaternions are Eigen's (w, x, y, z) and
//   continuous in time (not sign-normalised: q and -q are the same rotation).
// - Actuators, applied every physics step:
//   * leg joints and gimbals are position servos. The setpoint moves toward the user's
//     target no faster than the URDF velocity limit and stays inside the URDF range; the
//     torque kp (setpoint - angle) + kd (setpoint rate - rate) + feed-forward is saturated
//     at the URDF effort. kp and kd are capped per joint for numerical stability.
//   * rotor i: commanded thrust lambda_i clamped to [0, max_thrust], applied as a force
//     lambda_i * z_F at the origin of F_i.
//   * optional external wrenches on any link of the description (by name).
//   * joint stops: every joint with a URDF range is held inside it by a Bullet joint-limit
//     constraint (joint_stops, on by default), so a saturated servo cannot fold a joint past
//     its range.
// - Hardware effects (effects/effects.hpp: Dynamixel servos, the leg-joint command path,
//   rotor lag or motor model, rotor noise, thrust spread, ground effect, battery sag,
//   downwash, body drag, model error, compliant contact) and sensors (sensors/sensors.hpp:
//   motion capture, encoders, gyro) are components run in the order those files give, each
//   behind its own setting, off by default (then it is not run at all). Every noise source
//   draws from its own seeded stream, so a run is reproducible bit for bit from
//   `SimulationConfig::seed`.
// - Errors: bad input (NaN command, wrong size, unknown link, bad config) throws
//   ModelError naming the field; a diverging simulation throws SimulationError naming the
//   time and the body, after which step() refuses to run until reset().
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "spidar/model/robot_model.hpp"
#include "spidar/sim/sensors/sensors.hpp"
#include "spidar/sim/simulation_config.hpp"
#include "spidar/terrain/terrain_map.hpp"

namespace spidar {

/// The simulation diverged (non-finite or exploding state). The message says when and where.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The true state, same sizes and orders as RobotState (leg joints in URDF order, rotors by number).
struct SimulationState {
  double time = 0.0;                                           ///< s
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();              ///< base origin in W
  Eigen::Quaterniond R_WB = Eigen::Quaterniond::Identity();    ///< base orientation
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();              ///< velocity of the base origin, W
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();               ///< base angular velocity, B axes
  Eigen::VectorXd q, q_dot;          ///< N_J
  Eigen::VectorXd phi, phi_dot;      ///< N_r
  Eigen::VectorXd theta, theta_dot;  ///< N_r

  /// The configuration part, for spidar::update.
  RobotState robot_state() const;
  void robot_state(RobotState& out) const;  ///< the same into `out`, reusing its storage
};

/// Ground reaction on each foot after the last step (forces on the robot, W frame).
struct FootContacts {
  Eigen::Matrix3Xd force_W;        ///< 3 x N_c, total force of the ground on foot c
  Eigen::VectorXd normal;          ///< N_c, component along the ground normal (normal_W), N
  Eigen::Matrix3Xd normal_W;       ///< 3 x N_c, unit ground normal at the contact (+z on the plane or without contact)
  Eigen::Matrix3Xd tangential_W;   ///< 3 x N_c, friction part (force minus normal part)
  Eigen::Matrix3Xd point_W;        ///< 3 x N_c, force-weighted contact point (zero if none)
  std::vector<bool> in_contact;    ///< N_c
  Eigen::Vector3d other_force_W = Eigen::Vector3d::Zero();  ///< ground force on non-foot parts
};

/// Base height p_WB.z that puts the lowest foot-sphere bottom of `state` on z = 0
/// (the state's orientation and angles are used; its p_WB is ignored).
double base_height_on_ground(const RobotModel& model, const RobotState& state);
/// Base height p_WB.z that sets the lowest foot sphere of `state` (at its p_WB.x, y) on the
/// terrain of `map`: every sphere clear of the surface under its centre (taken as a plane of the
/// map's normal there), the closest touching. Throws ModelError when no surface lies under a foot.
double base_height_on_terrain(const RobotModel& model, const RobotState& state, const TerrainMap& map);

/// Where a ray first meets the terrain (only the static ground bodies, not the robot).
struct TerrainHit {
  bool hit = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< W
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); ///< unit, W
};

class Simulation {
 public:
  /// Builds the multibody and the world and resets to the neutral state standing on the
  /// ground. Keeps a reference to `model`, which must outlive the simulation.
  /// Throws ModelError on a bad config or a description it cannot simulate.
  /// `terrain` (default: the plane alone) is validated (ModelError naming "terrain.<key>");
  /// on terrain other than the plane the neutral state stands on it (base_height_on_terrain).
  explicit Simulation(const RobotModel& model, const SimulationConfig& config = SimulationConfig(),
                      const Terrain& terrain = Terrain());
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  const RobotModel& model() const { return *model_; }
  const SimulationConfig& config() const;
  /// The terrain's map (height and normal at a point), built from the same primitives as the world.
  const TerrainMap& terrain() const;
  /// The first terrain surface on the segment from -> to (W), by Bullet's ray test.
  TerrainHit cast_terrain_ray(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W) const;

  /// Puts the robot at `state` (base pose, q, phi, theta) with zero velocities, at time 0.
  /// Servo targets become the state's angles, thrust commands and feed-forward torques zero,
  /// external wrenches are removed, the rotors' lag state zero, the contact cache empty.
  /// Sensors read the reset state without noise until the first step. The noise streams
  /// continue (call set_seed to restart them): a re-seeded reset repeats a fresh simulation
  /// bit for bit. The caller picks the height (see base_height_on_ground).
  /// Throws ModelError on a bad state or an angle out of range.
  void reset(const RobotState& state);
  /// The same, with the rotors already running: commanded and actual thrust `thrust` (N_r, N,
  /// clamped to [0, max_thrust]), so that a run can start hovering without the lag's spin-up.
  void reset(const RobotState& state, const Eigen::VectorXd& thrust);
  /// Restarts every noise stream from `seed`.
  void set_seed(std::uint64_t seed);

  /// Advances n physics steps (n >= 0). Throws SimulationError if the state diverges.
  void step(int n = 1);
  double time() const;
  double dt() const;
  long long step_count() const;

  // Commands, held until changed. Throw ModelError on a wrong size or a non-finite value.
  /// Leg-joint targets, size N_J, URDF order, rad (clamped to the URDF range).
  void set_joint_targets(const Eigen::VectorXd& q);
  /// Gimbal targets, size N_r each, rad (clamped to the URDF range).
  void set_gimbal_targets(const Eigen::VectorXd& phi, const Eigen::VectorXd& theta);
  /// Commanded thrust lambda_i, size N_r, N (clamped to [0, max_thrust]).
  void set_thrusts(const Eigen::VectorXd& thrust);
  /// Feed-forward torque added to each leg servo's PD, size N_J, N m (e.g. eq 18's tau_q).
  void set_joint_feedforward(const Eigen::VectorXd& tau);
  /// A constant wrench on link `link` (any link of the description), applied at the point
  /// p_LoP_L fixed on the link (default its frame origin); force and torque in W.
  /// Replaces any earlier wrench on that link. Throws ModelError for an unknown link.
  void set_external_wrench(const std::string& link, const Eigen::Vector3d& force_W,
                           const Eigen::Vector3d& torque_W,
                           const Eigen::Vector3d& p_LoP_L = Eigen::Vector3d::Zero());
  void clear_external_wrenches();

  // Readouts.
  SimulationState state() const;
  SensorReadings sensors() const;
  /// The same into `out`, reusing its storage (no heap allocation once it has the sizes).
  void state(SimulationState& out) const;
  void sensors(SensorReadings& out) const;
  /// Poses of every link of the description in W (description order).
  std::vector<Eigen::Isometry3d> link_poses() const;
  /// Pose of one link by name; throws ModelError for an unknown link.
  Eigen::Isometry3d link_pose(const std::string& link) const;
  FootContacts foot_contacts() const;
  void foot_contacts(FootContacts& out) const;  ///< into `out`, reusing its storage
  /// Torques the servos applied in the last step (after saturation): N_J, N_r, N_r, N m.
  const Eigen::VectorXd& applied_joint_torques() const;
  const Eigen::VectorXd& applied_gimbal_roll_torques() const;
  const Eigen::VectorXd& applied_gimbal_pitch_torques() const;
  /// Thrusts applied in the last step (after lag, noise and clamping), N_r, N.
  const Eigen::VectorXd& applied_thrusts() const;
  /// The rate-limited servo setpoints now: N_J, N_r, N_r, rad.
  const Eigen::VectorXd& joint_setpoints() const;
  const Eigen::VectorXd& gimbal_roll_setpoints() const;
  const Eigen::VectorXd& gimbal_pitch_setpoints() const;
  /// Servo gains in use after the stability caps (see SimulationConfig::joint_gains), for
  /// the leg joints (N_J) and the gimbals (N_r each): kp in N m / rad, kd in N m s / rad.
  Eigen::VectorXd effective_kp_joints() const;
  Eigen::VectorXd effective_kd_joints() const;
  Eigen::VectorXd effective_kd_gimbal_roll() const;
  Eigen::VectorXd effective_kd_gimbal_pitch() const;
  /// Total mass of the multibody (equals the model's), kg.
  double total_mass() const;
  /// Linear momentum of the whole robot (sum of each body's mass times its COM velocity), W.
  Eigen::Vector3d linear_momentum() const;
  /// downwash: per rotor, the share of its jet's rays that met another link at the last cast
  /// (0 without downwash).
  Eigen::VectorXd downwash_blocked_fraction() const;
  /// Number of Bullet links (movable joints) of the multibody: 32 for SPIDAR.
  int num_bullet_links() const;

 private:
  struct Impl;
  const RobotModel* model_;  // not owned; must outlive the simulation
  std::unique_ptr<Impl> impl_;
};

}  // namespace spidar
