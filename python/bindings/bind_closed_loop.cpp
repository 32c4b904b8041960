// Bindings of the closed loop: Scenario settings and run_scenario (GIL released).
#include <pybind11/eigen.h>
#include <sstream>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "spidar/sim/closed_loop.hpp"

namespace py = pybind11;

namespace spidar::python {

void bind_closed_loop(py::module_& m) {
  py::enum_<ScenarioKind>(m, "ScenarioKind")
      .value("Hover", ScenarioKind::Hover)
      .value("AerialTransformation", ScenarioKind::AerialTransformation)
      .value("LegLift", ScenarioKind::LegLift)
      .value("Walk", ScenarioKind::Walk)
      .value("Seamless", ScenarioKind::Seamless);

  py::class_<GaitConfig>(m, "GaitConfig", "Creeping gait settings (SPEC section 5).")
      .def(py::init<>())
      .def_readwrite("stride", &GaitConfig::stride, "torso displacement per cycle [m]")
      .def_readwrite("lift_angle", &GaitConfig::lift_angle, "inner-pitch raise, rear legs [rad]")
      .def_readwrite("front_lift_angle", &GaitConfig::front_lift_angle, "inner-pitch raise, front legs [rad]")
      .def_readwrite("touchdown_threshold", &GaitConfig::touchdown_threshold, "Delta q_c [rad]")
      .def_readwrite("touchdown_hold", &GaitConfig::touchdown_hold, "[s]")
      .def_readwrite("steady_rate", &GaitConfig::steady_rate, "[rad/s]")
      .def_readwrite("reach_tolerance", &GaitConfig::reach_tolerance, "[rad]")
      .def_readwrite("torso_speed", &GaitConfig::torso_speed, "[m/s]")
      .def_readwrite("load_transfer_time", &GaitConfig::load_transfer_time,
                     "[s] of each Unload / Load phase around a leg step (0: instant contact switch)")
      .def_readwrite("rolling_feet", &GaitConfig::rolling_feet,
                     "stance IK of the torso shift solves for the rolled contact points of the sphere feet")
      .def_readwrite("feedback_footholds", &GaitConfig::feedback_footholds,
                     "take each foot's measured contact point as its foothold at the start and at touchdown")
      .def_readwrite("cycles", &GaitConfig::cycles);

  py::class_<CentroidalGains>(m, "CentroidalGains",
                              "Diagonal gains of eqs 11-12, each (3,). Defaults: the paper's aerial gains.")
      .def(py::init<>())
      .def_readwrite("kf_p", &CentroidalGains::kf_p)
      .def_readwrite("kf_i", &CentroidalGains::kf_i)
      .def_readwrite("kf_d", &CentroidalGains::kf_d)
      .def_readwrite("kt_p", &CentroidalGains::kt_p)
      .def_readwrite("kt_i", &CentroidalGains::kt_i)
      .def_readwrite("kt_d", &CentroidalGains::kt_d)
      .def_readwrite("integral_limit", &CentroidalGains::integral_limit);

  py::class_<ExternalWrench>(m, "ExternalWrench",
                             "A wrench on a link during [start, stop) (W axes, at `point` in the link frame);\n"
                             "known=True: the controller counters it by feed-forward, else it is a disturbance.")
      .def(py::init([](std::string link, const Eigen::Vector3d& force, const Eigen::Vector3d& torque,
                       const Eigen::Vector3d& point, double start, double stop, bool known) {
             return ExternalWrench{std::move(link), force, torque, point, start, stop, known};
           }),
           py::arg("link"), py::arg("force") = Eigen::Vector3d::Zero(), py::arg("torque") = Eigen::Vector3d::Zero(),
           py::arg("point") = Eigen::Vector3d::Zero(), py::arg("start") = 0.0, py::arg("stop") = 1e300,
           py::arg("known") = false)
      .def_readwrite("link", &ExternalWrench::link)
      .def_readwrite("force", &ExternalWrench::force_W, "[N], W")
      .def_readwrite("torque", &ExternalWrench::torque_W, "[N m], W")
      .def_readwrite("point", &ExternalWrench::point_L, "[m], link frame")
      .def_readwrite("start", &ExternalWrench::start, "[s]")
      .def_readwrite("stop", &ExternalWrench::stop, "[s]")
      .def_readwrite("known", &ExternalWrench::known, "countered by feed-forward")
      .def("__repr__", [](const ExternalWrench& w) {
        std::ostringstream os;
        os << "ExternalWrench(link='" << w.link << "', force=[" << w.force_W.transpose() << "], start=" << w.start
           << ", stop=" << w.stop << ", known=" << (w.known ? "True" : "False") << ")";
        return os.str();
      });

  py::class_<Scenario>(m, "Scenario", "A closed-loop scenario; see spidar.experiments for the named ones.")
      .def(py::init<>())
      .def_readwrite("kind", &Scenario::kind)
      .def_readwrite("duration", &Scenario::duration, "simulated time [s]")
      .def_readwrite("control_rate", &Scenario::control_rate, "controller rate [Hz]")
      .def_readwrite("sim", &Scenario::sim, "SimulationConfig")
      .def_readwrite("gains", &Scenario::gains, "CentroidalGains")
      .def_readwrite("allocation", &Scenario::allocation, "AllocationConfig")
      .def_readwrite("hover_height", &Scenario::hover_height, "CoG target altitude [m]")
      .def_readwrite("inner_pitch", &Scenario::inner_pitch, "standing pose, first link of a leg [rad]")
      .def_readwrite("outer_pitch", &Scenario::outer_pitch, "standing pose, other links [rad]")
      .def_readwrite("transform_start", &Scenario::transform_start, "[s]")
      .def_readwrite("transform_time", &Scenario::transform_time, "each motion [s]")
      .def_readwrite("transform_hold", &Scenario::transform_hold, "standing hold [s]")
      .def_readwrite("terrestrial_allocation", &Scenario::terrestrial_allocation, "AllocationConfig on the ground")
      .def_readwrite("joint_feedforward", &Scenario::joint_feedforward,
                     "add the allocation's tau_q (eq 18) to the servos as feed-forward")
      .def_readwrite("joint_torque_reserve", &Scenario::joint_torque_reserve,
                     "N m of the terrestrial torque bound kept free for the joint PD (allocation bound minus it)")
      .def_readwrite("external_wrenches", &Scenario::external_wrenches,
                     "list of ExternalWrench applied by the simulation (assign a whole list)")
      .def_readwrite("preroll_time", &Scenario::preroll_time,
                     "ground starts: s of standing before t = 0, not logged (settled contacts) [s]")
      .def_readwrite("joint_motion_feedforward", &Scenario::joint_motion_feedforward,
                     "on the ground, add M(q) qdd of the planned joint profiles to eq 18 in the allocation")
      .def_readwrite("joint_filter_time", &Scenario::joint_filter_time,
                     "time constant of the filter on the joint angles the model uses [s] (0: off)")
      .def_readwrite("rate_filter_time", &Scenario::rate_filter_time,
                     "time constant of the filter on the body rate of the attitude D term [s] (0: off)")
      .def_readwrite("joint_profile_speed", &Scenario::joint_profile_speed,
                     "ground: peak rate of the joint-target profiles, fraction of the servo limit")
      .def_readwrite("altitude_gain", &Scenario::altitude_gain, "k_b of eq 26 [N/m]")
      .def_readwrite("altitude_max_force", &Scenario::altitude_max_force, "[N]")
      .def_readwrite("lift_leg", &Scenario::lift_leg, "foot index (0-based) of the leg lift")
      .def_readwrite("lift_pitch", &Scenario::lift_pitch, "inner pitch with the leg up [rad]")
      .def_readwrite("lift_start", &Scenario::lift_start, "[s]")
      .def_readwrite("lift_hold", &Scenario::lift_hold, "[s]")
      .def_readwrite("load_transfer_time", &Scenario::load_transfer_time,
                     "leg lift: ramp the foot's load out before / in after [s] (0: switch at once)")
      .def_readwrite("gait", &Scenario::gait, "GaitConfig")
      .def_readwrite("settle_time", &Scenario::settle_time, "standing before the gait [s]")
      .def_readwrite("takeoff_climb", &Scenario::takeoff_climb, "[m]")
      .def_readwrite("takeoff_time", &Scenario::takeoff_time, "[s]")
      .def_readwrite("takeoff_gain_ramp", &Scenario::takeoff_gain_ramp, "flight gains ramp in over this [s]")
      .def_readwrite("hover_time", &Scenario::hover_time, "hover after the climb [s]");

  m.def("terrestrial_torque_bound", &terrestrial_torque_bound, py::arg("model"), py::arg("scenario"),
        "The terrestrial joint torque bound [N m] (terrestrial_allocation.max_joint_torque or the URDF's).");
  m.def("terrestrial_allocation_config", &terrestrial_allocation_config, py::arg("model"), py::arg("scenario"),
        "The AllocationConfig used on the ground (joint_torque_reserve taken off the torque bound).");
  m.def("standing_pose", &standing_pose, py::arg("model"), py::arg("scenario"),
        "Standing joint angles (N_J,): scenario.inner_pitch on the first link of each leg, outer_pitch on the others.");
  m.def("transformation_joint_targets", &transformation_joint_targets, py::arg("model"), py::arg("scenario"),
        py::arg("t"), "Joint targets (N_J,) of the aerial transformation at time t.");

  py::class_<ControlTick>(m, "ControlTick",
                          "One control tick, as an `on_tick` hook of run_scenario sees it: the sensor\n"
                          "readings and the commands of the built-in controller and allocation. Assign\n"
                          "new arrays to the command fields to replace them for this tick (they are\n"
                          "computed again every tick). Valid only during the call.")
      .def_readonly("time", &ControlTick::time, "[s] (negative during the preroll of ground starts)")
      .def_readonly("aerial", &ControlTick::aerial, "aerial mode (else terrestrial)")
      .def_readonly("sensors", &ControlTick::sensors, "SensorReadings of this tick")
      .def_readwrite("thrust", &ControlTick::thrust, "(N_r,) thrust commands lambda [N]")
      .def_readwrite("phi", &ControlTick::phi, "(N_r,) vectoring roll targets [rad]")
      .def_readwrite("theta", &ControlTick::theta, "(N_r,) vectoring pitch targets [rad]")
      .def_readwrite("joint_targets", &ControlTick::joint_targets,
                     "(N_J,) joint targets [rad]; changed ones are held over the tick")
      .def_readwrite("joint_feedforward", &ControlTick::joint_feedforward, "(N_J,) servo feed-forward [N m]");

  m.def("run_scenario",
        [](const RobotModel& model, const Scenario& scenario, const py::object& on_tick) {
          scenario.validate(model);  // with the GIL: errors become Python exceptions at once
          TickHook hook;
          if (!on_tick.is_none()) {
            if (!PyCallable_Check(on_tick.ptr())) throw py::type_error("run_scenario: on_tick must be callable or None");
            // The per-tick path: the GIL is taken for each call (a custom controller's price).
            hook = [&on_tick](ControlTick& tick) {
              py::gil_scoped_acquire gil;
              on_tick(py::cast(&tick, py::return_value_policy::reference));
            };
          }
          ClosedLoopLog log;
          {
            py::gil_scoped_release release;
            log = run_scenario(model, scenario, hook);
          }
          py::dict out;
          out["time"] = log.time;
          out["mode"] = log.mode;
          out["base_target"] = log.base_target;
          out["stance"] = log.stance;
          out["contact_normal"] = log.contact_normal;
          out["contact_force"] = log.contact_force;
          out["contact_force_command"] = log.contact_force_command;
          out["gait_phase"] = log.gait_phase;
          out["gait_cycle"] = log.gait_cycle;
          out["takeoff_time"] = log.takeoff_time;
          out["touchdown_time"] = log.touchdown_time;
          out["cog_position"] = log.cog_position;
          out["cog_target"] = log.cog_target;
          out["position_error"] = log.position_error;
          out["rotation_error"] = log.rotation_error;
          out["rotation_error_deg"] = Eigen::MatrixXd(log.rotation_error * (180.0 / M_PI));
          out["base_position"] = log.base_position;
          out["base_rpy"] = log.base_rpy;
          out["q"] = log.q;
          out["q_target"] = log.q_target;
          out["joint_torque"] = log.joint_torque;
          out["joint_torque_peak"] = log.joint_torque_peak;
          out["joint_torque_command"] = log.joint_torque_command;
          out["thrust_command"] = log.thrust_command;
          out["thrust"] = log.thrust;
          out["phi"] = log.phi;
          out["theta"] = log.theta;
          out["phi_target"] = log.phi_target;
          out["theta_target"] = log.theta_target;
          out["allocation_status"] = log.allocation_status;
          out["allocation_residual"] = log.allocation_residual;
          out["allocation_iterations"] = log.allocation_iterations;
          out["wall_time_s"] = log.wall_time;
          out["allocation_time_s"] = log.allocation_time;
          return out;
        },
        py::arg("model"), py::arg("scenario"), py::arg("on_tick") = py::none(),
        "Run `scenario` to its end inside C++ (GIL released) and return its log: a dict of\n"
        "numpy arrays, one row per control tick (see spidar.experiments for the names).\n"
        "on_tick(tick: ControlTick), optional, is called every control tick with the GIL and\n"
        "may replace the tick's commands (a custom controller); an exception it raises ends\n"
        "the run and propagates; a wrong size or a NaN it leaves raises ModelError.");
}

}  // namespace spidar::python
