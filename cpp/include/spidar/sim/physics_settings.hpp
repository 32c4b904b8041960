// Settings of the ideal simulation itself: the physics step, contact friction, Bullet's
// solver, the ideal position servos, joint stops, the seed and the divergence thresholds.
// The effects and sensors add their own settings (effects/effects.hpp, sensors/sensors.hpp);
// SimulationConfig (simulation_config.hpp) is all of them, every field a flat key ("sim.dt").
//
// Contract
// - SI units; each field's name, unit, range and doc are listed once in fields().
// - The defaults are the ideal world's and valid.
#pragma once

#include <cstdint>

#include "spidar/common/fields.hpp"

namespace spidar {

/// Gains of a position servo: tau = kp (q_set - q) + kd (qdot_set - qdot) + tau_ff.
struct ServoGains {
  double kp = 0.0;  ///< N m / rad
  double kd = 0.0;  ///< N m s / rad

  template <class V>
  static void fields(V&& v) {
    v(&ServoGains::kp, {"kp", "N m/rad", ">= 0", "stiffness"});
    v(&ServoGains::kd, {"kd", "N m s/rad", ">= 0", "damping"});
  }
};

struct PhysicsSettings {
  double dt = 1e-3;                 ///< physics step, s (> 0)
  double ground_friction = 1.0;     ///< Coulomb friction of the ground plane
  double foot_friction = 1.0;       ///< friction of every link collider (the feet in practice)
  int solver_iterations = 50;       ///< Bullet constraint-solver iterations per step (at most)
  double solver_residual_threshold = 1e-7;  ///< stop iterating below this squared residual (as PyBullet)

  // Servo gains requested per joint class. The PD torque is explicit (from the state at the
  // start of the step), stable only while kd dt / I stays below ~1 for the joint's effective
  // inertia I, which for SPIDAR spans 4e-4 (gimbal pitch) to 0.2 kg m^2 (a hip with its leg)
  // and changes with the pose (a knee yaw whose link hangs along its axis: 1.3e-3). The
  // simulation therefore caps each joint's kp and kd from the floating-base inverse mass
  // matrix of the current pose (refreshed whenever a joint has moved 0.05 rad; see
  // Simulation::effective_kd_joints): heavy joints get these gains, light ones the most
  // damping that stays stable.
  ServoGains joint_gains{100.0, 4.0};
  ServoGains gimbal_roll_gains{20.0, 0.5};
  ServoGains gimbal_pitch_gains{10.0, 0.15};

  /// The URDF joint ranges as mechanical stops (Bullet joint-limit constraints).
  bool joint_stops = true;

  /// Seed of every noise stream and of what is drawn once per construction.
  std::uint64_t seed = 0;

  // Divergence: the state is reported as diverged beyond these (or when not finite).
  double max_base_speed = 100.0;          ///< m/s
  double max_base_angular_speed = 200.0;  ///< rad/s
  double max_joint_speed = 80.0;          ///< rad/s (Bullet clamps joint rates at 100 rad/s)

  template <class V>
  static void fields(V&& v) {
    using S = PhysicsSettings;
    v(&S::dt, {"dt", "s", "> 0", "physics step"});
    v(&S::ground_friction, {"ground_friction", "", ">= 0", "Coulomb friction of the ground"});
    v(&S::foot_friction, {"foot_friction", "", ">= 0", "friction of every link collider"});
    v(&S::solver_iterations, {"solver_iterations", "", ">= 1", "Bullet solver iterations (at most)"});
    v(&S::solver_residual_threshold,
      {"solver_residual_threshold", "", ">= 0", "stop iterating below this squared velocity residual"});
    v(&S::joint_gains, {"joint_gains", "", "any", "leg-joint servo gains"});
    v(&S::gimbal_roll_gains, {"gimbal_roll_gains", "", "any", "vectoring-roll servo gains"});
    v(&S::gimbal_pitch_gains, {"gimbal_pitch_gains", "", "any", "vectoring-pitch servo gains"});
    v(&S::joint_stops, {"joint_stops", "", "any", "the URDF joint ranges as mechanical stops"});
    v(&S::seed, {"seed", "", ">= 0", "seed of every noise stream (and of the model error)"});
    v(&S::max_base_speed, {"max_base_speed", "m/s", "> 0", "divergence threshold"});
    v(&S::max_base_angular_speed, {"max_base_angular_speed", "rad/s", "> 0", "divergence threshold"});
    v(&S::max_joint_speed, {"max_joint_speed", "rad/s", "> 0", "divergence threshold"});
  }
};

}  // namespace spidar
