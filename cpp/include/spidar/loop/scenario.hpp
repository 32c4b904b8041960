// The settings of a run: the controller, the allocation, the simulation and the gait. A
// mission's phases carry their own parameters (mission/); the paper's experiments are missions
// with settings, shipped as data by the Python package.
//
// Contract
// - Every field is listed once in fields() (key, unit, range, doc): validate() checks those
//   ranges, then the relations between fields and against the model; ModelError names the key
//   as a user writes it ("sim.dt", "gains.kf_p", "external_wrenches[0].link").
// - A Scenario is copied into each loop that runs it.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "spidar/allocation/allocator.hpp"
#include "spidar/common/fields.hpp"
#include "spidar/control/centroidal_control.hpp"
#include "spidar/control/external_wrenches.hpp"
#include "spidar/control/state_estimator.hpp"
#include "spidar/gait/creeping_gait.hpp"
#include "spidar/mission/phase.hpp"
#include "spidar/sim/simulation.hpp"
#include "spidar/terrain/terrain.hpp"

namespace spidar {

struct Scenario {
  double duration = 10.0;        ///< s of simulated time at most (the mission may end first; 0: no limit)
  double control_rate = 100.0;   ///< Hz (the hardware ran at 40)
  /// Hz of the log's rows (0: one row per control tick); must divide control_rate.
  double log_rate = 0.0;
  SimulationConfig sim;
  CentroidalGains gains;         ///< defaults: the paper's aerial-transformation gains
  AllocationConfig allocation;   ///< aerial mode (paper's flight: w2 = 0)
  AllocationConfig terrestrial_allocation;  ///< terrestrial mode (paper's leg lift: w1 = w2 = 1)
  /// N m of the terrestrial joint torque bound kept free for the joint servos' PD: the
  /// allocation bounds tau_q by terrestrial_allocation.max_joint_torque - reserve, so that
  /// tau_q plus the PD's share stays within the bound during contact changes (0: the paper's
  /// allocation, whose bound the PD share comes on top of).
  double joint_torque_reserve = 0.0;
  double hover_height = 1.0;     ///< CoG altitude of a run that starts in the air, m
  /// Add the allocation's joint torques tau_q (eq 18) to the servos as feed-forward
  /// (beyond the paper, which uses the PD of eq 25 alone).
  bool joint_feedforward = false;
  /// On the ground, allocate for the planned joint acceleration qdd of the profiles too:
  /// M(q) qdd joins eq 18 and the momentum rate A_G qdd the desired wrench, so the rotors and
  /// the stance feet take a moving leg's inertial load within the torque bounds. Beyond the
  /// paper, whose allocation is quasi-static.
  bool joint_motion_feedforward = false;
  /// On the ground, each leg-joint target moved by this times the allocation's quasi-static
  /// torque tau_q (eq 18), rad per N m: the authors' pulley-stretch bias, (tau / 4 N m) x 0.02
  /// rad = 0.005 rad/(N m) (0: off, ours: the torque is fed forward instead).
  double joint_stretch_bias = 0.0;
  /// Takeoff: the vectoring angles held at their nominal values (thrust along the CoG frame's z)
  /// until the commanded vertical acceleration reaches this, m/s^2 (0: off; the authors: 8).
  double takeoff_gimbal_hold = 0.0;
  /// Takeoff: the gravity compensation of eq 11 carried by a z integrator that starts from zero
  /// (the authors' flight controller has no gravity feed-forward) instead of all at once.
  bool takeoff_integral_gravity = false;
  /// Time constant of the first-order filter on the encoder angles the model uses, s (0: off).
  double joint_filter_time = 0.0;
  /// Time constant of the first-order filter on the body rate of the attitude D term, s (0: off;
  /// the default stands for the gyro's low-pass, see README).
  double rate_filter_time = 0.04;
  /// On the ground, step changes of the planners' joint targets become minimum-jerk profiles whose
  /// peak rate is this fraction of the servo speed limit (so the servos do not overshoot).
  double joint_profile_speed = 0.8;
  // Standing pose: inner pitch on the first link of every leg, outer pitch on the others, yaw 0.
  double inner_pitch = -0.3;     ///< rad
  double outer_pitch = 1.5;      ///< rad
  // Terrestrial mode: torso altitude control (eq 26, clamped to [0, altitude_max_force]).
  double altitude_gain = 200.0;      ///< k_b, N/m
  double altitude_max_force = 20.0;  ///< N
  /// Ground-start runs: s of standing simulated before t = 0 and not logged, so the run
  /// starts from settled contacts (the simulation places the feet with zero contact force).
  double preroll_time = 1.0;
  std::vector<ExternalWrench> external_wrenches;  ///< applied by the simulation (none by default)
  GaitConfig gait;               ///< every Walk phase's gait settings
  /// The robot's estimate of its base (motion capture + IMU) read by the controller; off: the
  /// motion capture's reading itself.
  EstimatorConfig estimator;
  /// The ground (default: the plane alone). Not one of the flat keys below: a mission file's
  /// [terrain] tables (keys "terrain.boxes[0].size"); validate() checks it with that prefix.
  Terrain terrain;

  template <class V>
  static void fields(V&& v) {
    using S = Scenario;
    v(&S::duration, {"duration", "s", ">= 0; 0: no limit", "simulated time at most"});
    v(&S::control_rate, {"control_rate", "Hz", "> 0", "controller rate (the hardware ran at 40)"});
    v(&S::log_rate, {"log_rate", "Hz", ">= 0; 0: a row every control tick",
                     "log rows per second; divides control_rate. A row holds its first tick's values and the "
                     "peaks (joint_torque_peak, contact_normal_peak) of its interval"});
    v(&S::sim, {"sim", "", "any", "the simulation (SimulationConfig)"});
    v(&S::gains, {"gains", "", "any", "the flight controller's gains (CentroidalGains)"});
    v(&S::allocation, {"allocation", "", "any", "the aerial allocation (AllocationConfig)"});
    v(&S::terrestrial_allocation, {"terrestrial_allocation", "", "any", "the allocation on the ground"});
    v(&S::joint_torque_reserve, {"joint_torque_reserve", "N m", ">= 0",
                                 "of the terrestrial torque bound kept free for the joint PD"});
    v(&S::hover_height, {"hover_height", "m", "> 0", "CoG altitude of a run that starts in the air"});
    v(&S::joint_feedforward, {"joint_feedforward", "", "any", "the allocation's tau_q (eq 18) to the servos"});
    v(&S::joint_motion_feedforward, {"joint_motion_feedforward", "", "any",
                                     "on the ground, M(q) qdd of the planned joint profiles in eq 18"});
    v(&S::joint_stretch_bias, {"joint_stretch_bias", "rad/(N m)", "[0, 0.1]; 0: off",
                               "ground: joint targets moved by this x the allocation's tau_q (the authors' pulley bias)"});
    v(&S::takeoff_gimbal_hold, {"takeoff_gimbal_hold", "m/s^2", "[0, 20]; 0: off",
                                "takeoff: nominal gimbal angles until the commanded vertical acceleration reaches this"});
    v(&S::takeoff_integral_gravity, {"takeoff_integral_gravity", "", "any",
                                     "takeoff: gravity carried by a z integrator from zero (the authors')"});
    v(&S::joint_filter_time, {"joint_filter_time", "s", ">= 0; 0: off",
                              "filter on the joint angles the model uses"});
    v(&S::rate_filter_time, {"rate_filter_time", "s", ">= 0; 0: off",
                             "filter on the body rate of the attitude D term"});
    v(&S::joint_profile_speed, {"joint_profile_speed", "", "(0, 1]",
                                "ground: peak rate of the joint-target profiles, a fraction of the servo limit"});
    v(&S::inner_pitch, {"inner_pitch", "rad", "finite", "standing pose: the first link of each leg"});
    v(&S::outer_pitch, {"outer_pitch", "rad", "finite", "standing pose: the other links"});
    v(&S::altitude_gain, {"altitude_gain", "N/m", ">= 0", "k_b of eq 26"});
    v(&S::altitude_max_force, {"altitude_max_force", "N", ">= 0", "eq 26's force at most"});
    v(&S::preroll_time, {"preroll_time", "s", ">= 0", "ground starts: standing before t = 0, not logged"});
    v(&S::external_wrenches, {"external_wrenches", "", "any", "ExternalWrench list, applied by the simulation"});
    v(&S::gait, {"gait", "", "any", "the creeping gait's settings (GaitConfig)"});
    v(&S::estimator, {"estimator", "", "any", "the base estimate the controller reads (EstimatorConfig)"});
  }
  /// The ranges, then the relations (rates, bounds, links of the model). Throws ModelError.
  void validate(const RobotModel& model) const;
  void check_relations(const std::string& prefix) const;
  /// Physics steps per control tick: round(1 / (control_rate sim.dt)), at least 1.
  int steps_per_tick() const;
  /// Control ticks per log row: round(control_rate / log_rate), 1 when log_rate is 0.
  int log_interval() const;
};

/// The terrestrial joint torque bound: terrestrial_allocation.max_joint_torque, or the
/// smallest URDF effort if that is <= 0.
double terrestrial_torque_bound(const RobotModel& model, const Scenario& scenario);
/// The allocation configuration used on the ground: joint_torque_reserve taken off the bound.
AllocationConfig terrestrial_allocation_config(const RobotModel& model, const Scenario& scenario);
/// The standing pose (scenario.inner_pitch / outer_pitch), size N_J.
Eigen::VectorXd standing_pose(const RobotModel& model, const Scenario& scenario);
/// What the phases may read of the scenario.
MissionSettings mission_settings(const RobotModel& model, const Scenario& scenario);

}  // namespace spidar
