// Wrench allocation of Sec. IV-B/IV-D/IV-E: the paper's QP (eqs 16-21), the vectoring
// conversion (eqs 22-24), the offset refinement, and the torso-altitude allocation of
// the terrestrial mode (eqs 26-28).
//
// The problem (variables x = [f'_1 .. f'_Nr, f_c1 .. f_cNs]):
//   min  w1 sum |f'_i|^2 + w2 |tau_q|^2 + w_c sum |f_ci|^2
//   s.t. sum Q_i f'_i + sum G_ci f_ci = w^d                        (eq 17 with eqs 11-12's
//                                                                  contact terms moved left)
//        tau_q = -sum J_ci^T R_CW f_ci - sum J_ri^T R_CL_i f'_i - sum J_si^T m_si g  (eq 18)
//                + tau_m   (optional, set_joint_motion_torque; 0 in the paper)
//        |f'_i| <= lambda_bar_i,  |tau_q,j| <= tau_bar_j,  n_i.f_ci >= 0     (eqs 19-21)
//        optional: |t1_i.f_ci|, |t2_i.f_ci| <= mu/sqrt(2) n_i.f_ci (pyramid inside the friction
//        cone); n_i the ground's normal under foot i (world z on the floor, set_contact_normals
//        on terrain), t1_i, t2_i tangents (contact_axes)
// - f'_i: rotor force in its link frame L_i; f_ci: contact force on the robot at foot i
//   in WORLD axes, G_ci = [R_CW; [p_ci x] R_CW]; w^d and tau_q in CoG-frame axes (C = B).
// - w^d is the wrench that thrust and contacts together must apply about the CoG (eqs
//   11-12 without their -sum f_c terms); in the terrestrial mode of the paper it is
//   gravity_compensation_wrench(). Aerial mode has no contact variables.
// - The thrust bound is the exact second-order cone (not a polyhedron), handled by
//   ProxqpBallSolver's linearisation rounds (see ball_qp.hpp); the result satisfies it to
//   1e-9 relative, and a solver stopped early is clamped onto it (reported in gave_way).
// - Infeasible requests (thrust demand beyond N_r lambda_bar, torque bounds that cannot
//   hold): a second QP relaxes the wrench equality and the torque bounds with slacks of
//   weight slack_weight; the thrust, contact and friction bounds stay hard. The result is
//   that best bounded solution, status Infeasible, `gave_way` names what was relaxed and
//   `saturated` the bounds at their limit (kThrustBound: the rotors are the reason).
// - Refinement: phi moves p_i (the pitch axis is below the roll axis), so after the
//   conversion the model is updated at the new angles and the QP solved again, until the
//   rotor positions move less than refinement_tolerance or refinement_iterations re-solves.
//   Outputs (tau_q, residual) are at the commanded angles: the bounds hold there up to
//   the last move (1e-4 m moves an active joint torque by ~1e-5 N m).
// - ProxQP (warm-started) finds the active set; with active_set_reuse a QP whose data moved
//   a little (refinement, next tick) is first re-solved on the last active set by one KKT
//   solve, kept only if it verifies as the exact optimum (ProxqpBallSolver::polish), else
//   ProxQP runs. The result's qp_solves / polish_solves say which happened.
// - Torso altitude (eqs 27-28): Delta f' = pinv(Q~) [R_CW e_z f_z; 0] on the inner-link
//   rotors, added to the QP's f' before the conversion, scaled down (reported) so that
//   |f'_i| <= lambda_bar_i still holds.
// - The Allocator keeps one QP per contact set with its warm start; after the first call
//   for a contact set, allocate() does not allocate heap memory (ProxQP backend).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "spidar/allocation/ball_qp.hpp"
#include "spidar/common/fields.hpp"
#include "spidar/allocation/vectoring.hpp"
#include "spidar/model/robot_model.hpp"

namespace spidar {

using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class AllocationSolver {
  ProxQP,      ///< dense ProxQP, warm-started linearisation rounds (default, control rate)
  NloptSlsqp,  ///< NLopt LD_SLSQP, exact constraints (reference, ~1-2 ms)
};

enum class AllocationMode { Aerial, Terrestrial };

/// When the ProxQP backend may skip ProxQP by re-solving on the last active set.
enum class ActiveSetReuse {
  Never,       ///< ProxQP (warm-started) for every QP
  Refinement,  ///< only for the refinement re-solves within a call (geometry moved ~mm)
  Always,      ///< also for the first QP of a call (the previous call's active set)
};

enum class AllocationStatus {
  Optimal,        ///< the QP solved to tolerance, every constraint holds
  MaxIterations,  ///< the solver stopped at its iteration limit: best iterate, bounds clamped
  Infeasible,     ///< the request cannot be met: best bounded solution, see gave_way
};
const char* to_string(AllocationStatus status);

/// Constraint groups, as bit flags in AllocationResult::gave_way and ::saturated.
enum AllocationConstraint : unsigned {
  kNoConstraint = 0u,
  kThrustBound = 1u,     ///< |f'_i| <= lambda_bar (eq 19)
  kTorqueBound = 2u,     ///< |tau_q| <= tau_bar (eq 20)
  kWrenchEquality = 4u,  ///< sum Q_i f'_i + sum G_ci f_ci = w^d (eq 17)
};

struct AllocationConfig {
  double w1 = 1.0;                ///< [N^-2] weight of sum |f'_i|^2, > 0
  double w2 = 1.0;                ///< [(N m)^-2] weight of |tau_q|^2, >= 0 (paper's flight: 0)
  double contact_weight = 1e-6;   ///< [N^-2] weight of sum |f_ci|^2: unique contact forces if w2 = 0
  double max_joint_torque = 0.0;  ///< tau_bar [N m] for every joint; <= 0: the URDF efforts
  double max_thrust = 0.0;        ///< lambda_bar [N] for every rotor; <= 0: the URDF's
  bool friction_cone = false;     ///< add the friction pyramid (off in the paper)
  double friction_coefficient = 1.0;  ///< mu of the cone (the pyramid is inscribed)
  int refinement_iterations = 5;      ///< re-allocations after the first (paper: 5)
  double refinement_tolerance = 1e-4; ///< [m] stop when rotor positions move less
  /// Before running ProxQP, re-solve on the last active set (ProxqpBallSolver::polish:
  /// one KKT solve, kept only if it verifies as the exact optimum; ProxQP otherwise).
  ActiveSetReuse active_set_reuse = ActiveSetReuse::Always;
  AllocationSolver solver = AllocationSolver::ProxQP;
  double solver_tolerance = 1e-9;     ///< ProxQP eps_abs; SLSQP constraint tolerance
  int solver_max_iterations = 200;    ///< per QP (ProxQP) / evaluations (SLSQP)
  int thrust_rounds = 12;             ///< ProxQP linearisation rounds of the thrust cone
  double slack_weight = 1e4;          ///< weight of the relaxed equality/torque (infeasible case;
                                      ///< that QP's objective is divided by it)
  VectoringTolerance vectoring;       ///< when vectoring angles are held

  template <class V>
  static void fields(V&& v) {
    using C = AllocationConfig;
    v(&C::w1, {"w1", "1/N^2", "> 0", "weight of sum |f'_i|^2 (eq 16)"});
    v(&C::w2, {"w2", "1/(N m)^2", ">= 0", "weight of |tau_q|^2 (eq 16; the paper's flight: 0)"});
    v(&C::contact_weight, {"contact_weight", "1/N^2", ">= 0", "weight of sum |f_ci|^2 (unique forces if w2 = 0)"});
    v(&C::max_joint_torque, {"max_joint_torque", "N m", "finite; <= 0: the URDF's", "tau_bar of eq 20"});
    v(&C::max_thrust, {"max_thrust", "N", "finite; <= 0: the URDF's", "lambda_bar of eq 19"});
    v(&C::friction_cone, {"friction_cone", "", "any", "add the friction pyramid (off in the paper)"});
    v(&C::friction_coefficient, {"friction_coefficient", "", "> 0", "mu of the cone (the pyramid is inscribed)"});
    v(&C::refinement_iterations, {"refinement_iterations", "", ">= 0", "re-allocations after the first (paper: 5)"});
    v(&C::refinement_tolerance, {"refinement_tolerance", "m", "> 0", "stop when the rotor positions move less"});
    v(&C::active_set_reuse, {"active_set_reuse", "", "any", "re-solve on the last active set before ProxQP"});
    v(&C::solver, {"solver", "", "any", "PROXQP (default) or NLOPT_SLSQP (reference)"});
    v(&C::solver_tolerance, {"solver_tolerance", "", "> 0", "ProxQP eps_abs; SLSQP constraint tolerance"});
    v(&C::solver_max_iterations, {"solver_max_iterations", "", ">= 1", "per QP (ProxQP) / evaluations (SLSQP)"});
    v(&C::thrust_rounds, {"thrust_rounds", "", ">= 1", "ProxQP linearisation rounds of the thrust cone"});
    v(&C::slack_weight, {"slack_weight", "", "> 0", "weight of the relaxed equality and torque bounds (infeasible)"});
    v(&C::vectoring, {"vectoring", "", "any", "when vectoring angles are held"});
  }
  /// Throws ModelError naming the first invalid field (prefix: how the caller names this config).
  void check(const std::string& prefix = "") const;
};

/// Everything one allocation returns. Sizes: N_r rotors, N_c feet, N_J joints.
struct AllocationResult {
  Eigen::VectorXd lambda;          ///< N_r thrust commands [N] (eq 22)
  Eigen::VectorXd phi;             ///< N_r vectoring roll commands [rad] (eq 23)
  Eigen::VectorXd theta;           ///< N_r vectoring pitch commands [rad] (eq 24)
  Eigen::VectorXi angle_hold;      ///< N_r, AngleHold of each conversion (0 none, 1 roll, 2 both)
  Eigen::Matrix3Xd rotor_force;    ///< 3 x N_r f'_i in L_i axes [N] (altitude term included)
  Eigen::Matrix3Xd contact_force;  ///< 3 x N_c f_ci in WORLD axes [N]; zero for swing feet
  Eigen::VectorXd joint_torque;    ///< N_J tau_q of eq 18 at the commanded angles [N m]
  Vector6d residual;               ///< eps = w^d + dw - Q(phi, theta) lambda - sum G_ci f_ci, C axes
  Vector6d altitude_wrench;        ///< dw actually added by eqs 27-28 (C axes)
  double altitude_scale = 1.0;     ///< dw = altitude_scale * requested (< 1: thrust bound)
  AllocationStatus status = AllocationStatus::Optimal;
  unsigned gave_way = kNoConstraint;   ///< constraints relaxed (status Infeasible or clamped)
  unsigned saturated = kNoConstraint;  ///< hard bounds at their limit in the result
  double objective = 0.0;          ///< w1 sum|f'|^2 + w2|tau_q|^2 + w_c sum|f_c|^2 of the result (QP part)
  double thrust_violation = 0.0;   ///< max_i lambda_i - lambda_bar_i (<= 0 when it holds)
  double torque_violation = 0.0;   ///< max_j |tau_q,j| - tau_bar_j
  int solver_iterations = 0;       ///< inner solver iterations, all QPs of this call
  int qp_solves = 0;               ///< QPs solved (linearisation rounds, slack problem, refinement)
  int polish_solves = 0;           ///< QPs settled by the active-set re-solve (no ProxQP)
  int refinement_iterations = 0;   ///< re-allocations after the first
  bool refinement_converged = false;  ///< rotor positions moved less than the tolerance
  double solve_time_us = 0.0;      ///< wall time of allocate() [us]
};

/// The ground's axes at a contact of normal `normal` (W, any length) as rows t1, t2, n: n the
/// unit normal, t1 W's x projected onto the ground (W's y where the ground faces along x),
/// t2 = n x t1. Exactly the identity for +z (the floor).
Eigen::Matrix3d contact_axes(const Eigen::Vector3d& normal);

/// Desired wrench of the paper's terrestrial mode: [-m_Sigma g; 0] in C axes.
Vector6d gravity_compensation_wrench(const RobotModel& model, const ModelData& data);

class Allocator {
 public:
  /// `model` must outlive the allocator. Starts in aerial mode.
  explicit Allocator(const RobotModel& model, AllocationConfig config = {});
  ~Allocator();
  Allocator(Allocator&&) noexcept;
  Allocator& operator=(Allocator&&) noexcept;

  const RobotModel& model() const;
  const AllocationConfig& config() const;
  /// Replaces the configuration (checked) and forgets every warm start.
  void set_config(const AllocationConfig& config);

  /// Aerial mode: no contacts (eq 21 and the contact term of eq 18 dropped).
  void set_aerial();
  /// Terrestrial mode with the feet in stance (size N_c, foot order of the model).
  void set_terrestrial(const std::vector<bool>& stance);
  AllocationMode mode() const;
  const std::vector<bool>& stance() const;   ///< size N_c, all false in aerial mode
  /// Upper bounds L_c of the stance feet's forces [N], size N_c (+inf: none, the default):
  /// 0 <= n.f_c <= L_c and |t.f_c| <= L_c along the ground's axes. Used to move a foot's load
  /// out before lifting it (at L_c = 0 the foot carries nothing, as after the contact set
  /// drops it), and back in after touchdown.
  void set_contact_normal_limit(const Eigen::VectorXd& max_normal);
  /// The ground's normal under each foot (3 x N_c, W, any length, z > 0; default +z, the
  /// floor): the unilateral contact (eq 21) and the friction pyramid act along and about it.
  /// Kept until set again.
  void set_contact_normals(const Eigen::Matrix3Xd& normals);
  /// Foot `foot`'s ground axes in W as rows: tangents t1, t2, normal n (contact_axes()).
  const Eigen::Matrix3d& contact_axes(int foot) const;
  /// Joint torques tau_m (size N_J) that the planned joint motion needs beyond the quasi-
  /// static eq 18, typically joint_inertia_matrix() * qdd_planned: added to tau_q in the
  /// equality and so inside the bounds |tau_q| <= tau_bar, the thrust takes the share that
  /// does not fit. Zero by default (the paper's quasi-static allocation); kept until set again.
  void set_joint_motion_torque(const Eigen::VectorXd& tau);

  /// One allocation. `data` must be update(model, state); w^d (C axes, [force; torque]);
  /// altitude_force f_z^d >= 0 [N] along world z (terrestrial mode only, 0 to skip).
  /// Throws ModelError (naming the field) on wrong sizes or non-finite input.
  const AllocationResult& allocate(const RobotState& state, const ModelData& data,
                                   const Vector6d& desired_wrench, double altitude_force = 0.0);
  /// The same, running the model update itself.
  const AllocationResult& allocate(const RobotState& state, const Vector6d& desired_wrench,
                                   double altitude_force = 0.0);
  const AllocationResult& result() const;

  /// Forget the warm starts: the next call is a cold start.
  void reset();

  /// The QP (ball form) of the last solve, and ProxQP's last linearised subproblem (no
  /// balls; its solution is the result's x). Variables as in the header comment.
  const BallQP& last_problem() const;
  BallQP last_subproblem() const;
  /// The last solve's primal/dual solution (x, multipliers) of last_problem().
  const QpSolution& last_solution() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spidar
