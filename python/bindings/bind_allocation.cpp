// Bindings of allocation/: AllocationConfig, Allocator and its result, the vectoring
// conversion (eqs 22-24) and the torso-altitude helper (eq 26).
// Python conventions: per-item vectors as rows, e.g. rotor forces have shape (N_r, 3);
// wrenches are (6,) [force; torque] in CoG-frame axes.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sstream>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "conversions.hpp"
#include "fields.hpp"
#include "spidar/allocation/allocator.hpp"
#include "spidar/control/ground_control.hpp"

namespace py = pybind11;

namespace spidar::python {
namespace {



Vector6d wrench6(const Eigen::VectorXd& v, const char* field) {
  if (v.size() != 6) {
    std::ostringstream os;
    os << field << " must have 6 elements [force; torque], got " << v.size();
    throw ModelError(os.str());
  }
  return v;
}

std::vector<std::string> constraint_names(unsigned flags) {
  std::vector<std::string> names;
  if (flags & kThrustBound) names.emplace_back("thrust_bound");
  if (flags & kTorqueBound) names.emplace_back("torque_bound");
  if (flags & kWrenchEquality) names.emplace_back("wrench_equality");
  return names;
}

py::dict qp_dict(const BallQP& q) {
  py::dict d;
  d["H"] = q.H;
  d["g"] = q.g;
  d["A"] = q.A;
  d["b"] = q.b;
  d["C"] = q.C;
  d["l"] = q.l;
  d["u"] = q.u;
  d["ball_radius"] = q.ball_radius;
  d["constant"] = q.constant;
  return d;
}

}  // namespace

void bind_allocation(py::module_& m) {
  py::enum_<AllocationSolver>(m, "AllocationSolver", "QP backend of the allocator.")
      .value("PROXQP", AllocationSolver::ProxQP, "dense ProxQP, warm-started (default, control rate)")
      .value("NLOPT_SLSQP", AllocationSolver::NloptSlsqp, "NLopt LD_SLSQP, exact constraints (reference)");
  py::enum_<AllocationMode>(m, "AllocationMode", "Aerial (no contacts) or terrestrial (a contact set).")
      .value("AERIAL", AllocationMode::Aerial)
      .value("TERRESTRIAL", AllocationMode::Terrestrial);
  py::enum_<AllocationStatus>(m, "AllocationStatus", "Outcome of one allocation.")
      .value("OPTIMAL", AllocationStatus::Optimal, "solved to tolerance, every constraint holds")
      .value("MAX_ITERATIONS", AllocationStatus::MaxIterations, "solver stopped early: best iterate")
      .value("INFEASIBLE", AllocationStatus::Infeasible, "best bounded solution; see gave_way");
  py::enum_<ActiveSetReuse>(m, "ActiveSetReuse", "When the ProxQP backend may re-solve on the last active set.")
      .value("NEVER", ActiveSetReuse::Never)
      .value("REFINEMENT", ActiveSetReuse::Refinement)
      .value("ALWAYS", ActiveSetReuse::Always);
  py::enum_<AngleHold>(m, "AngleHold", "Vectoring angles held by a conversion (undefined from the force).")
      .value("NONE", AngleHold::None)
      .value("ROLL", AngleHold::Roll, "phi held: force along the roll axis")
      .value("BOTH", AngleHold::Both, "phi and theta held: |f'| below min_thrust");

  auto vectoring = settings_class<VectoringTolerance>(
      m, "VectoringTolerance", "Thresholds below which vectoring angles are held.", py::dynamic_attr());

  auto config = settings_class<AllocationConfig>(
      m, "AllocationConfig",
      "Weights, limits and solver settings of the wrench allocation (eqs 16-21).", py::dynamic_attr());
  config.def("check", [](const AllocationConfig& c) { c.check("AllocationConfig."); },
             "Raise ModelError naming the first invalid field.");

  py::class_<AllocationResult>(m, "AllocationResult",
                               "One allocation. Sizes: N_r rotors, N_c feet, N_J joints. Arrays are copies.")
      .def_property_readonly("lambda_", [](const AllocationResult& r) { return r.lambda; },
                             "(N_r,) thrust commands [N] (eq 22)")
      .def_property_readonly("thrust", [](const AllocationResult& r) { return r.lambda; }, "alias of lambda_")
      .def_readonly("phi", &AllocationResult::phi, "(N_r,) vectoring roll commands [rad] (eq 23)")
      .def_readonly("theta", &AllocationResult::theta, "(N_r,) vectoring pitch commands [rad] (eq 24)")
      .def_property_readonly("angle_hold", [](const AllocationResult& r) { return r.angle_hold; },
                             "(N_r,) AngleHold value of each conversion (0 none, 1 roll, 2 both)")
      .def_property_readonly("rotor_force", [](const AllocationResult& r) { return rows(r.rotor_force); },
                             "(N_r, 3) f'_i in each link frame L_i [N] (altitude term included)")
      .def_property_readonly("contact_force", [](const AllocationResult& r) { return rows(r.contact_force); },
                             "(N_c, 3) contact forces on the robot, WORLD axes [N]; zero for swing feet")
      .def_readonly("joint_torque", &AllocationResult::joint_torque,
                    "(N_J,) tau_q of eq 18 at the commanded angles [N m]")
      .def_property_readonly("residual", [](const AllocationResult& r) { return Eigen::VectorXd(r.residual); },
                             "(6,) eps = w^d + dw - Q(phi, theta) lambda - sum G_c f_c, CoG axes")
      .def_property_readonly("altitude_wrench", [](const AllocationResult& r) { return Eigen::VectorXd(r.altitude_wrench); },
                             "(6,) wrench added by eqs 27-28 (CoG axes)")
      .def_readonly("altitude_scale", &AllocationResult::altitude_scale, "share of the altitude request applied")
      .def_readonly("status", &AllocationResult::status, "AllocationStatus")
      .def_readonly("gave_way", &AllocationResult::gave_way, "bit flags of the relaxed constraints")
      .def_property_readonly("gave_way_names", [](const AllocationResult& r) { return constraint_names(r.gave_way); },
                             "relaxed constraints: 'thrust_bound', 'torque_bound', 'wrench_equality'")
      .def_readonly("saturated", &AllocationResult::saturated, "bit flags of the bounds at their limit")
      .def_property_readonly("saturated_names", [](const AllocationResult& r) { return constraint_names(r.saturated); },
                             "bounds at their limit in the result")
      .def_readonly("objective", &AllocationResult::objective, "w1 sum|f'|^2 + w2|tau_q|^2 + w_c sum|f_c|^2")
      .def_readonly("thrust_violation", &AllocationResult::thrust_violation, "max lambda_i - lambda_bar_i [N]")
      .def_readonly("torque_violation", &AllocationResult::torque_violation, "max |tau_j| - tau_bar_j [N m]")
      .def_readonly("solver_iterations", &AllocationResult::solver_iterations, "inner solver iterations")
      .def_readonly("qp_solves", &AllocationResult::qp_solves, "QPs solved by ProxQP / SLSQP")
      .def_readonly("polish_solves", &AllocationResult::polish_solves, "QPs settled by the active-set re-solve")
      .def_readonly("refinement_iterations", &AllocationResult::refinement_iterations,
                    "re-allocations after the first")
      .def_readonly("refinement_converged", &AllocationResult::refinement_converged,
                    "rotor positions moved less than the tolerance")
      .def_readonly("solve_time_us", &AllocationResult::solve_time_us, "wall time of the call [us]")
      .def("__repr__", [](const AllocationResult& r) {
        std::ostringstream os;
        os << "AllocationResult(status=" << to_string(r.status) << ", |residual|=" << r.residual.norm()
           << ", solve_time_us=" << r.solve_time_us << ")";
        return os.str();
      });

  // The allocator keeps a reference to the model: keep_alive<1, 2> ties the model's
  // lifetime to the allocator's.
  py::class_<Allocator>(m, "Allocator",
                        "Wrench allocation with the vectoring conversion and the offset refinement.\n\n"
                        "Owns its QP workspaces and warm starts (one per contact set). Starts in aerial mode.")
      .def(py::init([](const RobotModel& model, const AllocationConfig& config) { return Allocator(model, config); }),
           py::arg("model"), py::arg("config") = AllocationConfig{}, py::keep_alive<1, 2>(),
           "Raises ModelError on an invalid config.")
      .def_property("config", [](const Allocator& a) { return AllocationConfig(a.config()); },
                    &Allocator::set_config, "AllocationConfig (a copy; assigning one resets the warm starts)")
      .def("set_config", &Allocator::set_config, py::arg("config"), "Replace the config; forgets warm starts.")
      .def("set_aerial", &Allocator::set_aerial, "Aerial mode: no contact forces.")
      .def("set_terrestrial", &Allocator::set_terrestrial, py::arg("stance"),
           "Terrestrial mode; stance: N_c bools in the model's foot order.")
      .def("set_contact_normal_limit", &Allocator::set_contact_normal_limit, py::arg("max_normal"),
           "Upper bounds (N_c,) of the stance feet's normal forces [N]; inf: none (the default).")
      .def("set_contact_normals", &Allocator::set_contact_normals, py::arg("normals"),
           "The ground's normal under each foot, (3, N_c) in W (any length, z > 0; default +z, the\n"
           "floor): the unilateral contact (eq 21) and the friction pyramid act along and about it.")
      .def("contact_axes", &Allocator::contact_axes, py::arg("foot"),
           "(3, 3) foot `foot`'s ground axes in W as rows: tangents t1, t2, normal n.")
      .def("set_joint_motion_torque", &Allocator::set_joint_motion_torque, py::arg("tau"),
           "Joint torques (N_J,) the planned joint motion needs beyond eq 18 (e.g.\n"
           "model.joint_inertia_matrix(data) @ qdd); added to tau_q inside its bounds. Default 0.")
      .def_property_readonly("mode", &Allocator::mode, "AllocationMode")
      .def_property_readonly("stance", &Allocator::stance, "N_c bools (all False in aerial mode)")
      .def("allocate",
           [](Allocator& a, const RobotState& state, const ModelData& data, const Eigen::VectorXd& desired_wrench,
              double altitude_force) {
             const Vector6d w = wrench6(desired_wrench, "desired_wrench");
             py::gil_scoped_release release;
             return a.allocate(state, data, w, altitude_force);
           },
           py::arg("state"), py::arg("data"), py::arg("desired_wrench"), py::arg("altitude_force") = 0.0,
           "One allocation with data = model.compute(state). desired_wrench (6,) in CoG axes;\n"
           "altitude_force f_z >= 0 [N] along world z (terrestrial, eqs 26-28). Returns an AllocationResult.")
      .def("allocate",
           [](Allocator& a, const RobotState& state, const Eigen::VectorXd& desired_wrench, double altitude_force) {
             const Vector6d w = wrench6(desired_wrench, "desired_wrench");
             py::gil_scoped_release release;
             return a.allocate(state, w, altitude_force);
           },
           py::arg("state"), py::arg("desired_wrench"), py::arg("altitude_force") = 0.0,
           "The same, running the model update itself.")
      .def_property_readonly("result", [](const Allocator& a) { return AllocationResult(a.result()); },
                             "the last AllocationResult (a copy)")
      .def("reset", &Allocator::reset, "Forget the warm starts: the next call is cold.")
      .def("last_problem", [](const Allocator& a) { return qp_dict(a.last_problem()); },
           "The last QP: dict H, g, A, b, C, l, u, ball_radius, constant of\n"
           "min 1/2 x'Hx + g'x s.t. Ax = b, l <= Cx <= u, |x[3k:3k+3]| <= ball_radius[k];\n"
           "x = [f'_1..f'_Nr (link axes), f_c of the stance feet (world axes)] (+ slacks if infeasible).")
      .def("last_subproblem", [](const Allocator& a) { return qp_dict(a.last_subproblem()); },
           "ProxQP's last linearised QP (no balls; tangent planes and the cube as rows of C).")
      .def("last_solution",
           [](const Allocator& a) {
             const QpSolution& s = a.last_solution();
             py::dict d;
             d["x"] = s.x;
             d["y"] = s.y;
             d["z"] = s.z;
             d["ball_multiplier"] = s.ball_multiplier;
             d["status"] = std::string(to_string(s.status));
             return d;
           },
           "Primal and dual solution of last_problem(): x, y (equalities), z (rows of C), ball_multiplier.");

  m.def("vectoring_from_force",
        [](const Eigen::Vector3d& f_L, double phi_prev, double theta_prev, const VectoringTolerance& tolerance) {
          const VectoringCommand c = vectoring_from_force(f_L, phi_prev, theta_prev, tolerance);
          return py::make_tuple(c.lambda, c.phi, c.theta, c.held);
        },
        py::arg("f_L"), py::arg("phi_prev") = 0.0, py::arg("theta_prev") = 0.0,
        py::arg("tolerance") = VectoringTolerance{},
        "Eqs 22-24: (lambda, phi, theta, AngleHold) from the link-frame force f' (3,).\n"
        "Undefined angles keep phi_prev / theta_prev.");
  m.def("force_from_vectoring", &force_from_vectoring, py::arg("lambda_"), py::arg("phi"), py::arg("theta"),
        "f' = lambda [sin th, -sin ph cos th, cos ph cos th] (3,), link axes.");
  m.def("gravity_compensation_wrench", &gravity_compensation_wrench, py::arg("model"), py::arg("data"),
        "(6,) [-m_Sigma g; 0] in CoG axes: the terrestrial mode's desired wrench.");
  m.def("torso_altitude_force", &torso_altitude_force, py::arg("k_b"), py::arg("z_desired"), py::arg("z_base"),
        py::arg("max_force") = 20.0, "Eq 26: clamp(k_b (z_desired - z_base), 0, max_force) [N].");
}

}  // namespace spidar::python
