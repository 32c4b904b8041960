// Bindings of sim/: SimulationConfig, Simulation and its readouts.
// Python conventions: quaternions [x, y, z, w]; per-item vectors as rows, e.g. foot forces
// have shape (N_c, 3); poses are (4, 4) homogeneous matrices.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <type_traits>

#include "bindings.hpp"
#include "conversions.hpp"
#include "fields.hpp"
#include "spidar/sim/simulation.hpp"

namespace py = pybind11;

namespace spidar::python {
namespace {

// A simulation and, when built from a URDF path, the model it owns. The model is declared
// first so that it is built before and destroyed after the simulation.
struct PySimulation {
  std::shared_ptr<const RobotModel> owned;
  Simulation sim;
  PySimulation(const RobotModel& model, const SimulationConfig& config, const Terrain& terrain)
      : sim(model, config, terrain) {}
  PySimulation(std::shared_ptr<const RobotModel> model, const SimulationConfig& config, const Terrain& terrain)
      : owned(std::move(model)), sim(*owned, config, terrain) {}
};

}  // namespace

void bind_sim(py::module_& m) {
  // Divergence -> spidar.SimulationError (a RuntimeError).
  py::register_exception<SimulationError>(m, "SimulationError", PyExc_RuntimeError);

  // The settings: every field from its declaration (fields.hpp).
  py::class_<ServoGains> gains(m, "ServoGains",
                               "Position-servo gains: tau = kp (q_set - q) + kd (qdot_set - qdot) + tau_ff.", py::dynamic_attr());
  gains.def(py::init<>()).def(py::init([](double kp, double kd) { return ServoGains{kp, kd}; }), py::arg("kp"),
                              py::arg("kd"));
  bind_fields(gains, "ServoGains");

  auto servo = settings_class<DynamixelServo>(
      m, "DynamixelServo",
      "A Dynamixel servo behind a pulley (SimulationConfig.servo_model): datasheet values and\n"
      "control-table registers. Angles and torques 'at the joint' are after the pulley, 'at the\n"
      "horn' before it. Defaults: the leg joints' XH430-V350-R behind 1:2.", py::dynamic_attr());
  servo.def_static("xl430_gimbal_roll", &DynamixelServo::xl430_gimbal_roll, "the vectoring-roll servo's values")
      .def_static("xl430_gimbal_pitch", &DynamixelServo::xl430_gimbal_pitch, "the vectoring-pitch servo's values")
      .def_property_readonly("stiffness", &DynamixelServo::stiffness, "P loop at the joint [N m / rad]")
      .def_property_readonly("series_stiffness", &DynamixelServo::series_stiffness,
                             "P loop in series with the pulley [N m / rad]")
      .def_property_readonly("d_damping", &DynamixelServo::d_damping, "D loop at the joint [N m s / rad]")
      .def_property_readonly("emf_damping", &DynamixelServo::emf_damping,
                             "slope of the torque-speed line at the joint [N m s / rad]")
      .def_property_readonly("profile_speed", &DynamixelServo::profile_speed, "profile speed at the joint [rad/s]")
      .def_property_readonly("angle_resolution", &DynamixelServo::angle_resolution, "encoder [rad] at the joint");

  auto motor = settings_class<RotorMotor>(
      m, "RotorMotor",
      "Brushless motor and propeller of one rotor (SimulationConfig.motor_model):\n"
      "J w' = Kt i - k_Q w^2, i = (d V - w / Kv) / R, thrust k_T w^2.", py::dynamic_attr());
  motor.def("time_constant", &RotorMotor::time_constant, py::arg("speed"),
            "linearised speed time constant at `speed` [rad/s], s")
      .def("speed_for_thrust", &RotorMotor::speed_for_thrust, py::arg("rotor_thrust"), "[rad/s]");

  auto config = settings_class<SimulationConfig>(
      m, "SimulationConfig",
      "Settings of a Simulation: the physics, every hardware effect (sim/effects) and sensor\n"
      "(sim/sensors). Defaults are ideal (no lag, no noise, sensors every step);\n"
      "SimulationConfig.realistic() gives the reference sensing and actuation of the authors' model.\n"
      "Any field can be given as a keyword: SimulationConfig(dt=2e-3, rotor_lag=True).",
      py::dynamic_attr());
  config.def_static("realistic", &SimulationConfig::realistic,
                    "Rotor lag and noise on, motion capture at 100 Hz with 1 mm / 1 mrad noise, encoder noise on.")
      .def("validate", [](const SimulationConfig& c) { c.validate(); },
           "Raises ModelError naming the first field out of range.");

  m.def("ground_effect_ratio", &ground_effect_ratio, py::arg("height"), py::arg("radius"),
        "Cheeseman-Bennett thrust ratio in / out of ground effect at rotor height [m] and radius [m].");

  py::class_<SimulationState>(m, "SimulationState",
                              "True state. Sizes: q, q_dot (N_J,) in URDF order; phi, theta and rates (N_r,).")
      .def_readonly("time", &SimulationState::time, "[s]")
      .def_property_readonly("base_position", [](const SimulationState& s) { return Eigen::Vector3d(s.p_WB); },
                             "(3,) base origin in W [m]")
      .def_property_readonly("base_orientation", [](const SimulationState& s) { return to_xyzw(s.R_WB); },
                             "(4,) quaternion [x, y, z, w] of B in W")
      .def_property_readonly("base_velocity", [](const SimulationState& s) { return Eigen::Vector3d(s.v_WB); },
                             "(3,) velocity of the base origin, W [m/s]")
      .def_property_readonly("base_angular_velocity",
                             [](const SimulationState& s) { return Eigen::Vector3d(s.w_B); },
                             "(3,) base angular velocity in B axes (the paper's omega) [rad/s]")
      .def_readonly("q", &SimulationState::q, "(N_J,) [rad]")
      .def_readonly("q_dot", &SimulationState::q_dot, "(N_J,) [rad/s]")
      .def_readonly("phi", &SimulationState::phi, "(N_r,) vectoring roll [rad]")
      .def_readonly("phi_dot", &SimulationState::phi_dot, "(N_r,) [rad/s]")
      .def_readonly("theta", &SimulationState::theta, "(N_r,) vectoring pitch [rad]")
      .def_readonly("theta_dot", &SimulationState::theta_dot, "(N_r,) [rad/s]")
      .def("robot_state", py::overload_cast<>(&SimulationState::robot_state, py::const_), "The configuration as a RobotState (for RobotModel.compute).");

  py::class_<SensorReadings> readings(m, "SensorReadings",
                                      "What the sensors report (each sensor's readings, sim/sensors): motion capture\n"
                                      "of the base (held between samples), joint and gimbal encoders. Same sizes and\n"
                                      "frames as SimulationState.");
  bind_readings(readings);
  readings.def("__repr__", [](const SensorReadings& s) {
    std::ostringstream os;
    os.precision(4);
    os << "SensorReadings(mocap_time=" << s.mocap_time << ", base_position=[" << s.p_WB.transpose()
       << "], N_J=" << s.q.size() << ", N_r=" << s.phi.size() << ")";
    return os.str();
  });

  py::class_<FootContacts>(m, "FootContacts", "Ground reaction on each foot after the last step (on the robot, W).")
      .def_property_readonly("force", [](const FootContacts& f) { return rows(f.force_W); },
                             "(N_c, 3) total ground force on each foot, W [N]")
      .def_readonly("normal", &FootContacts::normal, "(N_c,) component along the ground normal [N]")
      .def_property_readonly("normal_direction", [](const FootContacts& f) { return rows(f.normal_W); },
                             "(N_c, 3) unit ground normal at each contact, W (+z on the plane or without contact)")
      .def_property_readonly("tangential", [](const FootContacts& f) { return rows(f.tangential_W); },
                             "(N_c, 3) friction part, W [N]")
      .def_property_readonly("point", [](const FootContacts& f) { return rows(f.point_W); },
                             "(N_c, 3) force-weighted contact point, W [m] (zero without contact)")
      .def_property_readonly("in_contact",
                             [](const FootContacts& f) {
                               py::array_t<bool> a(static_cast<py::ssize_t>(f.in_contact.size()));
                               auto r = a.mutable_unchecked<1>();
                               for (size_t i = 0; i < f.in_contact.size(); ++i) r(i) = f.in_contact[i];
                               return a;
                             },
                             "(N_c,) bool")
      .def_property_readonly("other_force", [](const FootContacts& f) { return Eigen::Vector3d(f.other_force_W); },
                             "(3,) ground force on parts other than the feet, W [N]");

  m.def("base_height_on_ground", &base_height_on_ground, py::arg("model"), py::arg("state"),
        "Base height p_WB.z [m] that puts the lowest foot-sphere bottom of `state` on z = 0\n"
        "(the state's orientation and angles are used, its base position ignored).");

  m.def("base_height_on_terrain", &base_height_on_terrain, py::arg("model"), py::arg("state"), py::arg("terrain"),
        "Base height p_WB.z [m] that sets the lowest foot sphere of `state` (at its base x, y) on the\n"
        "TerrainMap `terrain`, every sphere clear of the surface under its centre, the closest touching.");

  py::class_<PySimulation>(
      m, "Simulation",
      "Bullet multibody simulation of the robot: floating base, one Bullet link per\n"
      "revolute joint (fixed children merged), ground plane z = 0, position servos with the URDF\n"
      "torque and speed limits, rotor thrust along +z of thrust{i}. Frames: W world (z up), B base.\n"
      "Not thread-safe: do not use one Simulation from two threads (step() releases the GIL).")
      // Lifetime: the simulation keeps a reference to the model, so the model is kept alive.
      .def(py::init([](const RobotModel& model, const std::optional<SimulationConfig>& config,
                       const std::optional<Terrain>& terrain) {
             return std::make_unique<PySimulation>(model, config ? *config : SimulationConfig(),
                                                   terrain ? *terrain : Terrain());
           }),
           py::arg("model"), py::arg("config") = py::none(), py::arg("terrain") = py::none(), py::keep_alive<1, 2>(),
           "Build from a RobotModel (kept alive by the simulation), a SimulationConfig (default: ideal)\n"
           "and a Terrain (default: the plane alone). Starts at rest in the neutral pose, feet on the ground.")
      .def(py::init([](const py::object& urdf_path, const std::optional<SimulationConfig>& config,
                       const std::optional<Terrain>& terrain) {
             // str or os.PathLike (TypeError otherwise).
             const std::string path = py::module_::import("os").attr("fspath")(urdf_path).cast<std::string>();
             auto model = std::make_shared<const RobotModel>(RobotModel::from_urdf_file(path));
             return std::make_unique<PySimulation>(std::move(model), config ? *config : SimulationConfig(),
                                                   terrain ? *terrain : Terrain());
           }),
           py::arg("urdf_path"), py::arg("config") = py::none(), py::arg("terrain") = py::none(),
           "Build from a URDF file (the simulation owns its model), a SimulationConfig and a Terrain.")
      .def_property_readonly(
          "terrain", [](const PySimulation& s) -> const TerrainMap& { return s.sim.terrain(); },
          py::return_value_policy::reference_internal, "the TerrainMap of the world (height and normal at a point)")
      .def(
          "cast_terrain_ray",
          [](const PySimulation& s, const Eigen::VectorXd& from_W, const Eigen::VectorXd& to_W) -> py::object {
            const TerrainHit hit = s.sim.cast_terrain_ray(vector3(from_W, "from_W"), vector3(to_W, "to_W"));
            if (!hit.hit) return py::none();
            return py::make_tuple(Eigen::Vector3d(hit.point), Eigen::Vector3d(hit.normal));
          },
          py::arg("from_W"), py::arg("to_W"),
          "(point (3,), normal (3,)) where the segment from_W -> to_W [m, W] first meets the terrain's\n"
          "bodies in the Bullet world (the robot ignored), or None.")
      .def("__repr__", [](const PySimulation& s) {
        std::ostringstream os;
        os.precision(4);
        os << "Simulation('" << s.sim.model().description().name << "', time=" << s.sim.time() << " s, dt=" << s.sim.dt()
           << " s, " << s.sim.step_count() << " steps, base_position=[" << s.sim.state().p_WB.transpose() << "])";
        return os.str();
      })
      .def_property_readonly(
          "model", [](const PySimulation& s) -> const RobotModel& { return s.sim.model(); },
          py::return_value_policy::reference_internal, "the RobotModel this simulation was built from")
      .def_property_readonly("config", [](const PySimulation& s) { return s.sim.config(); }, "a copy of the config")
      .def_property_readonly("time", [](const PySimulation& s) { return s.sim.time(); }, "simulated time [s]")
      .def_property_readonly("dt", [](const PySimulation& s) { return s.sim.dt(); }, "physics step [s]")
      .def_property_readonly("step_count", [](const PySimulation& s) { return s.sim.step_count(); })
      .def_property_readonly("num_bullet_links", [](const PySimulation& s) { return s.sim.num_bullet_links(); },
                             "movable joints of the multibody (32 for SPIDAR)")
      .def_property_readonly("total_mass", [](const PySimulation& s) { return s.sim.total_mass(); }, "[kg]")
      .def_property_readonly("downwash_blocked_fraction",
                             [](const PySimulation& s) { return s.sim.downwash_blocked_fraction(); },
                             "(N_r,) share of each rotor's jet rays that met another link at the last cast")
      .def(
          "reset",
          [](PySimulation& s, const RobotState& state, const std::optional<Eigen::VectorXd>& thrust) {
            if (thrust)
              s.sim.reset(state, *thrust);
            else
              s.sim.reset(state);
          },
          py::arg("state"), py::arg("thrust") = py::none(),
          "Put the robot at `state` (base pose, q, phi, theta) at rest, time 0. Servo targets become\n"
          "the state's angles; feed-forward torques and external wrenches are cleared; the rotors are\n"
          "stopped, or already running at `thrust` (N_r,) [N] (command and lagged state) if given.\n"
          "The caller picks the height (see base_height_on_ground).")
      .def("set_seed", [](PySimulation& s, std::uint64_t seed) { s.sim.set_seed(seed); }, py::arg("seed"),
           "Restart every noise stream from `seed`.")
      .def(
          "step",
          [](PySimulation& s, int n) {
            if (n < 0) throw ModelError("step: n must be non-negative, got " + std::to_string(n));
            // In slices, Python's signal handlers between them: Ctrl-C stops a long call at once.
            constexpr int kSlice = 500;
            for (int done = 0; done < n;) {
              const int k = std::min(kSlice, n - done);
              {
                py::gil_scoped_release release;
                s.sim.step(k);
              }
              done += k;
              if (done < n && PyErr_CheckSignals() != 0) throw py::error_already_set();
            }
          },
          py::arg("n") = 1,
          "Advance n physics steps (the GIL is released meanwhile; Ctrl-C stops between two). Raises\n"
          "SimulationError if the state diverges, naming the time and the body.")
      .def("set_joint_targets", [](PySimulation& s, const Eigen::VectorXd& q) { s.sim.set_joint_targets(q); },
           py::arg("q"), "Leg-joint targets (N_J,) in URDF order [rad], clamped to the URDF range.")
      .def("set_gimbal_targets",
           [](PySimulation& s, const Eigen::VectorXd& phi, const Eigen::VectorXd& theta) {
             s.sim.set_gimbal_targets(phi, theta);
           },
           py::arg("phi"), py::arg("theta"), "Vectoring roll and pitch targets, (N_r,) each [rad].")
      .def("set_thrusts", [](PySimulation& s, const Eigen::VectorXd& thrust) { s.sim.set_thrusts(thrust); },
           py::arg("thrust"), "Commanded thrust lambda (N_r,) [N], clamped to [0, max_thrust].")
      .def("set_joint_feedforward", [](PySimulation& s, const Eigen::VectorXd& tau) { s.sim.set_joint_feedforward(tau); },
           py::arg("tau"), "Feed-forward torque added to each leg servo (N_J,) [N m], e.g. eq 18's tau_q.")
      .def("set_external_wrench",
           [](PySimulation& s, const std::string& link, const Eigen::VectorXd& force_W, const Eigen::VectorXd& torque_W,
              const Eigen::VectorXd& p_LoP_L) {
             s.sim.set_external_wrench(link, vector3(force_W, "force_W"), vector3(torque_W, "torque_W"),
                                       vector3(p_LoP_L, "p_LoP_L"));
           },
           py::arg("link"), py::arg("force_W"), py::arg("torque_W") = Eigen::Vector3d::Zero().eval(),
           py::arg("p_LoP_L") = Eigen::Vector3d::Zero().eval(),
           "Constant wrench on link `link` (any link name of the URDF): force_W (3,) [N] and torque_W (3,)\n"
           "[N m] in W, applied at p_LoP_L (3,), a point fixed on the link in its frame (default origin).\n"
           "Replaces any earlier wrench on that link.")
      .def("clear_external_wrenches", [](PySimulation& s) { s.sim.clear_external_wrenches(); })
      .def("state", [](const PySimulation& s) { return s.sim.state(); }, "The true state (SimulationState).")
      .def("sensors", [](const PySimulation& s) { return s.sim.sensors(); }, "The sensor readings (SensorReadings).")
      .def("foot_contacts", [](const PySimulation& s) { return s.sim.foot_contacts(); },
           "Ground reaction per foot after the last step (FootContacts).")
      .def("link_pose", [](const PySimulation& s, const std::string& link) { return s.sim.link_pose(link).matrix(); },
           py::arg("link"), "(4, 4) pose of link `link` in W.")
      .def("link_poses",
           [](const PySimulation& s) {
             const auto poses = s.sim.link_poses();
             py::array_t<double> a({static_cast<py::ssize_t>(poses.size()), py::ssize_t(4), py::ssize_t(4)});
             auto r = a.mutable_unchecked<3>();
             for (size_t l = 0; l < poses.size(); ++l)
               for (int i = 0; i < 4; ++i)
                 for (int j = 0; j < 4; ++j) r(l, i, j) = poses[l].matrix()(i, j);
             return a;
           },
           "(N_links, 4, 4) pose of every link in W, in RobotModel.link_names order.")
      .def_property_readonly("applied_joint_torques", [](const PySimulation& s) { return s.sim.applied_joint_torques(); },
                             "(N_J,) leg-servo torques of the last step, after saturation [N m]")
      .def_property_readonly("applied_gimbal_roll_torques",
                             [](const PySimulation& s) { return s.sim.applied_gimbal_roll_torques(); }, "(N_r,) [N m]")
      .def_property_readonly("applied_gimbal_pitch_torques",
                             [](const PySimulation& s) { return s.sim.applied_gimbal_pitch_torques(); }, "(N_r,) [N m]")
      .def_property_readonly("applied_thrusts", [](const PySimulation& s) { return s.sim.applied_thrusts(); },
                             "(N_r,) thrusts of the last step, after lag, noise and clamping [N]")
      .def_property_readonly("effective_kp_joints", [](const PySimulation& s) { return s.sim.effective_kp_joints(); },
                             "(N_J,) leg-servo kp in use after the stability caps [N m / rad]")
      .def_property_readonly("effective_kd_joints", [](const PySimulation& s) { return s.sim.effective_kd_joints(); },
                             "(N_J,) leg-servo kd in use after the stability caps [N m s / rad]")
      .def_property_readonly("effective_kd_gimbal_roll",
                             [](const PySimulation& s) { return s.sim.effective_kd_gimbal_roll(); }, "(N_r,)")
      .def_property_readonly("effective_kd_gimbal_pitch",
                             [](const PySimulation& s) { return s.sim.effective_kd_gimbal_pitch(); }, "(N_r,)")
      .def_property_readonly("joint_setpoints", [](const PySimulation& s) { return s.sim.joint_setpoints(); },
                             "(N_J,) rate-limited leg-servo setpoints [rad]")
      .def_property_readonly("gimbal_roll_setpoints", [](const PySimulation& s) { return s.sim.gimbal_roll_setpoints(); },
                             "(N_r,) [rad]")
      .def_property_readonly("gimbal_pitch_setpoints",
                             [](const PySimulation& s) { return s.sim.gimbal_pitch_setpoints(); }, "(N_r,) [rad]");
}

}  // namespace spidar::python
