// The closed loop's log: one table of signals, one row per control tick (or per log interval).
//
// Contract
// - SPIDAR_LOG_SIGNALS lists every per-row signal once: its name, its storage (a vector of
//   doubles or ints for one value per row, a matrix for several), how many values a row holds,
//   its SI unit ("1": a count, an index, a flag or an enum), the value of a row not yet written,
//   and what it is. The members of ClosedLoopLog, their sizing and growing, draining rows,
//   the Python log dict and the streamed file's columns and units all come from this table.
// - The loop writes each row's values (closed_loop.cpp); the rest of a log is per run: the
//   phase records, the first takeoff and leg-lift touchdown, the time spent.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <utility>
#include <vector>

namespace spidar {

/// How many values a row of a signal holds.
enum class LogWidth { One, Three, Joints, Rotors, Feet, FootForces };

// X(name, storage, width, unit, fill, doc)
#define SPIDAR_LOG_SIGNALS(X)                                                                                \
  X(time, Eigen::VectorXd, One, "s", 0, "mission time of the row's first tick")                              \
  X(mode, Eigen::VectorXi, One, "1", 0, "0 terrestrial, 1 aerial")                                           \
  X(phase, Eigen::VectorXi, One, "1", 0, "index of the mission phase (into phase_names)")                    \
  X(cog_position, Eigen::MatrixXd, Three, "m", 0, "true CoG, W")                                             \
  X(cog_target, Eigen::MatrixXd, Three, "m", 0, "CoG target of the flight controller, W")                     \
  X(base_position, Eigen::MatrixXd, Three, "m", 0, "true base origin, W")                                    \
  X(base_target, Eigen::MatrixXd, Three, "m", 0, "torso target of the terrestrial mode, W")                  \
  X(base_rpy, Eigen::MatrixXd, Three, "rad", 0, "true roll, pitch, yaw of the base (R = Rz Ry Rx)")           \
  X(base_velocity, Eigen::MatrixXd, Three, "m/s", 0, "true velocity of the base origin, W")                  \
  X(base_position_seen, Eigen::MatrixXd, Three, "m",                                                         \
    0, "base origin the controller read: the estimate (estimator.enabled), else the motion capture, W")      \
  X(base_rpy_seen, Eigen::MatrixXd, Three, "rad", 0, "roll, pitch, yaw of the base the controller read")     \
  X(position_error, Eigen::MatrixXd, Three, "m",                                                             \
    0, "target - actual of the controlled point (CoG in the air, base on the ground), W")                    \
  X(rotation_error, Eigen::MatrixXd, Three, "rad", 0, "roll, pitch, yaw of R_d^T R")                          \
  X(q, Eigen::MatrixXd, Joints, "rad", 0, "true joint angles (URDF order, joint_names)")                     \
  X(q_target, Eigen::MatrixXd, Joints, "rad", 0, "joint targets sent to the servos")                         \
  X(joint_torque, Eigen::MatrixXd, Joints, "N m", 0, "servo torques applied at the tick's end")              \
  X(joint_torque_peak, Eigen::MatrixXd, Joints, "N m", 0, "largest |applied torque| over the row's steps")   \
  X(joint_torque_command, Eigen::MatrixXd, Joints, "N m", 0, "the allocation's tau_q (eq 18)")               \
  X(thrust_command, Eigen::MatrixXd, Rotors, "N", 0, "commanded thrust lambda")                              \
  X(thrust, Eigen::MatrixXd, Rotors, "N", 0, "applied thrust (after lag, noise, effects)")                   \
  X(phi, Eigen::MatrixXd, Rotors, "rad", 0, "true vectoring roll")                                          \
  X(theta, Eigen::MatrixXd, Rotors, "rad", 0, "true vectoring pitch")                                        \
  X(phi_target, Eigen::MatrixXd, Rotors, "rad", 0, "vectoring roll target")                                  \
  X(theta_target, Eigen::MatrixXd, Rotors, "rad", 0, "vectoring pitch target")                               \
  X(stance, Eigen::MatrixXi, Feet, "1", 0, "allocation contact set (1: in stance)")                          \
  X(contact_normal, Eigen::MatrixXd, Feet, "N", 0, "simulated ground normal force per foot")                 \
  X(contact_normal_peak, Eigen::MatrixXd, Feet, "N", 0, "its largest value over the row's steps")            \
  X(contact_force, Eigen::MatrixXd, FootForces, "N", 0, "simulated ground force per foot (x, y, z), W")      \
  X(contact_force_command, Eigen::MatrixXd, FootForces, "N", 0, "the allocation's f_c per foot, W")          \
  X(gait_phase, Eigen::VectorXi, One, "1", -1, "GaitPhase (-1 outside a Walk)")                              \
  X(gait_cycle, Eigen::VectorXi, One, "1", 0, "gait cycles completed in the run")                            \
  X(allocation_status, Eigen::VectorXi, One, "1", 0, "0 optimal, 1 max_iterations, 2 infeasible")            \
  X(allocation_residual, Eigen::VectorXd, One, "N, N m", 0, "|eps| after the refinement")                    \
  X(allocation_iterations, Eigen::VectorXi, One, "1", 0, "refinement iterations")

/// A signal as the table gives it (for the bindings and the streamed file's schema).
struct LogSignal {
  const char* name;
  const char* unit;
  const char* doc;
  LogWidth width;
  bool integer;
};
/// The table, in its order.
const std::vector<LogSignal>& log_signals();
/// Values per row of a signal of width `w` for a robot with nj joints, nr rotors, nc feet.
int log_width(LogWidth w, int nj, int nr, int nc);

/// One phase of a run as it happened: its place in the mission, when it ran, and the
/// events it measured (a landing's touchdown speed, a leg lift's touchdown time, ...).
struct PhaseRecord {
  int index = 0;                 ///< in the mission
  std::string type, label;       ///< Phase::type(), Phase::label
  double start_time = 0.0;       ///< s, the phase's first tick
  double end_time = -1.0;        ///< s, the first tick of the next phase (-1: still running)
  int start_row = 0, end_row = -1;  ///< log rows [start_row, end_row) (-1: still running): the rows
                                    ///< whose first tick lies in the phase
  bool aerial = false;           ///< mode during the phase (at its end)
  std::vector<std::pair<std::string, double>> events;  ///< name, value (SI units)
};

/// The signals of the table, one row per control tick (or per log interval: the values of the
/// row's first tick, the peaks over its ticks), and the run's records.
struct ClosedLoopLog {
#define SPIDAR_LOG_MEMBER(name, storage, width, unit, fill, doc) storage name;
  SPIDAR_LOG_SIGNALS(SPIDAR_LOG_MEMBER)
#undef SPIDAR_LOG_MEMBER
  std::vector<PhaseRecord> phases;         ///< the phases that ran (the last may be running)
  double takeoff_time = -1.0;              ///< s, the first Takeoff (-1: never)
  double touchdown_time = -1.0;            ///< s, the first LegLift's touchdown (-1: never)
  double wall_time = 0.0;                  ///< s spent stepping the logged ticks (so far)
  double allocation_time = 0.0;            ///< s of it spent allocating
  int first_row = 0;                       ///< index of this log's first row since the reset
                                           ///< (rows taken before by take_log)
  int rows() const { return static_cast<int>(time.size()); }
};

/// Calls f(name, signal) for every signal of `log`, in the table's order.
template <class Log, class F>
void for_each_log_signal(Log& log, F&& f) {
#define SPIDAR_LOG_VISIT(name, storage, width, unit, fill, doc) f(#name, log.name);
  SPIDAR_LOG_SIGNALS(SPIDAR_LOG_VISIT)
#undef SPIDAR_LOG_VISIT
}

/// Room for n rows (new rows hold each signal's fill value; rows beyond n are dropped).
void resize_log(ClosedLoopLog& log, int n, int nj, int nr, int nc);
/// Moves the first n rows out of `log` (its per-run records copied), keeping the `rest` rows
/// after them at its start.
ClosedLoopLog take_log_rows(ClosedLoopLog& log, int n, int rest);
/// A copy of the first n rows and the per-run records.
ClosedLoopLog copy_log_rows(const ClosedLoopLog& log, int n);

}  // namespace spidar
