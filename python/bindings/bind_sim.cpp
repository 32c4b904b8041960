// Bindings of sim/: SimulationConfig, Simulation and its readouts.
// Python conventions: quaternions [x, y, z, w]; per-item vectors as rows, e.g. foot forces
// have shape (N_c, 3); poses are (4, 4) homogeneous matrices.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <type_traits>

#include "bindings.hpp"
#include "conversions.hpp"
#include "spidar/sim/simulation.hpp"

namespace py = pybind11;

namespace spidar::python {
namespace {

// A simulation and, when built from a URDF path, the model it owns. The model is declared
// first so that it is built before and destroyed after the simulation.
struct PySimulation {
  std::shared_ptr<const RobotModel> owned;
  Simulation sim;
  PySimulation(const RobotModel& model, const SimulationConfig& config) : sim(model, config) {}
  PySimulation(std::shared_ptr<const RobotModel> model, const SimulationConfig& config)
      : owned(std::move(model)), sim(*owned, config) {}
};

// A field by its declaration (fields()): the fields of a new effect or sensor, which have no
// hand-written line here. False if `name` is not a field.
bool set_declared_field(SimulationConfig& c, const std::string& name, const py::handle& value) {
  bool found = false;
  SimulationConfig::fields([&](auto member, const Field& f) {
    if (found || name != f.name) return;
    c.*member = value.cast<std::remove_reference_t<decltype(c.*member)>>();
    found = true;
  });
  return found;
}

// The docstring of a declared field: "doc [unit], range".
std::string field_doc(const Field& f) {
  std::ostringstream os;
  os << f.doc;
  if (*f.unit) os << " [" << f.unit << "]";
  if (f.range.checked) os << ", " << f.range.describe();
  return os.str();
}

// SimulationConfig fields by name, for the keyword constructor.
void set_config_field(SimulationConfig& c, const std::string& name, const py::handle& value) {
  static const std::map<std::string, double SimulationConfig::*> doubles = {
      {"dt", &SimulationConfig::dt},
      {"ground_friction", &SimulationConfig::ground_friction},
      {"foot_friction", &SimulationConfig::foot_friction},
      {"mass_error_std", &SimulationConfig::mass_error_std},
      {"com_error_std", &SimulationConfig::com_error_std},
      {"solver_residual_threshold", &SimulationConfig::solver_residual_threshold},
      {"mocap_rate", &SimulationConfig::mocap_rate},
      {"mocap_latency", &SimulationConfig::mocap_latency},
      {"mocap_position_noise_std", &SimulationConfig::mocap_position_noise_std},
      {"mocap_rotation_noise_std", &SimulationConfig::mocap_rotation_noise_std},
      {"mocap_linear_velocity_noise_std", &SimulationConfig::mocap_linear_velocity_noise_std},
      {"mocap_angular_velocity_noise_std", &SimulationConfig::mocap_angular_velocity_noise_std},
      {"encoder_noise_std", &SimulationConfig::encoder_noise_std},
      {"encoder_velocity_noise_std", &SimulationConfig::encoder_velocity_noise_std},
      {"max_base_speed", &SimulationConfig::max_base_speed},
      {"max_base_angular_speed", &SimulationConfig::max_base_angular_speed},
      {"max_joint_speed", &SimulationConfig::max_joint_speed},
      {"joint_command_rate", &SimulationConfig::joint_command_rate},
      {"joint_command_latency", &SimulationConfig::joint_command_latency},
      {"rotor_radius", &SimulationConfig::rotor_radius},
      {"battery_voltage", &SimulationConfig::battery_voltage},
      {"battery_full_voltage", &SimulationConfig::battery_full_voltage},
      {"battery_drain_rate", &SimulationConfig::battery_drain_rate},
      {"battery_max_thrust", &SimulationConfig::battery_max_thrust},
      {"thrust_spread_std", &SimulationConfig::thrust_spread_std},
      {"imu_gyro_noise_density", &SimulationConfig::imu_gyro_noise_density},
      {"imu_gyro_bias_std", &SimulationConfig::imu_gyro_bias_std},
      {"imu_gyro_bandwidth", &SimulationConfig::imu_gyro_bandwidth},
      {"contact_stiffness", &SimulationConfig::contact_stiffness},
      {"contact_damping", &SimulationConfig::contact_damping},
      {"body_drag_area", &SimulationConfig::body_drag_area},
      {"air_density", &SimulationConfig::air_density},
      {"downwash_drag_coefficient", &SimulationConfig::downwash_drag_coefficient},
      {"downwash_spread", &SimulationConfig::downwash_spread},
      {"downwash_length", &SimulationConfig::downwash_length},
  };
  static const std::map<std::string, bool SimulationConfig::*> bools = {
      {"rotor_lag", &SimulationConfig::rotor_lag},
      {"rotor_noise", &SimulationConfig::rotor_noise},
      {"mocap_noise", &SimulationConfig::mocap_noise},
      {"encoder_noise", &SimulationConfig::encoder_noise},
      {"joint_stops", &SimulationConfig::joint_stops},
      {"servo_model", &SimulationConfig::servo_model},
      {"ground_effect", &SimulationConfig::ground_effect},
      {"battery_sag", &SimulationConfig::battery_sag},
      {"motor_model", &SimulationConfig::motor_model},
      {"imu_gyro", &SimulationConfig::imu_gyro},
      {"downwash", &SimulationConfig::downwash},
  };
  static const std::map<std::string, DynamixelServo SimulationConfig::*> servos = {
      {"joint_servo", &SimulationConfig::joint_servo},
      {"gimbal_roll_servo", &SimulationConfig::gimbal_roll_servo},
      {"gimbal_pitch_servo", &SimulationConfig::gimbal_pitch_servo},
  };
  static const std::map<std::string, ServoGains SimulationConfig::*> gains = {
      {"joint_gains", &SimulationConfig::joint_gains},
      {"gimbal_roll_gains", &SimulationConfig::gimbal_roll_gains},
      {"gimbal_pitch_gains", &SimulationConfig::gimbal_pitch_gains},
  };
  if (auto it = doubles.find(name); it != doubles.end()) {
    c.*(it->second) = value.cast<double>();
  } else if (auto ib = bools.find(name); ib != bools.end()) {
    c.*(ib->second) = value.cast<bool>();
  } else if (auto ig = gains.find(name); ig != gains.end()) {
    c.*(ig->second) = value.cast<ServoGains>();
  } else if (auto is = servos.find(name); is != servos.end()) {
    c.*(is->second) = value.cast<DynamixelServo>();
  } else if (name == "rotor_motor") {
    c.rotor_motor = value.cast<RotorMotor>();
  } else if (name == "solver_iterations") {
    c.solver_iterations = value.cast<int>();
  } else if (name == "downwash_interval") {
    c.downwash_interval = value.cast<int>();
  } else if (name == "seed") {
    c.seed = value.cast<std::uint64_t>();
  } else if (!set_declared_field(c, name, value)) {
    throw ModelError("SimulationConfig has no field '" + name + "'");
  }
}

}  // namespace

void bind_sim(py::module_& m) {
  // Divergence -> spidar.SimulationError (a RuntimeError).
  py::register_exception<SimulationError>(m, "SimulationError", PyExc_RuntimeError);

  py::class_<ServoGains>(m, "ServoGains",
                         "Position-servo gains: tau = kp (q_set - q) + kd (qdot_set - qdot) + tau_ff.")
      .def(py::init<>())
      .def(py::init([](double kp, double kd) { return ServoGains{kp, kd}; }), py::arg("kp"), py::arg("kd"))
      .def_readwrite("kp", &ServoGains::kp, "[N m / rad]")
      .def_readwrite("kd", &ServoGains::kd, "[N m s / rad]")
      .def("__repr__", [](const ServoGains& g) {
        std::ostringstream os;
        os << "ServoGains(kp=" << g.kp << ", kd=" << g.kd << ")";
        return os.str();
      });

  py::class_<DynamixelServo>(
      m, "DynamixelServo",
      "A Dynamixel servo behind a pulley (SimulationConfig.servo_model): datasheet values and\n"
      "control-table registers. Angles and torques 'at the joint' are after the pulley, 'at the\n"
      "horn' before it. Defaults: the leg joints' XH430-V350-R behind 1:2.")
      .def(py::init<>())
      .def_static("xl430_gimbal_roll", &DynamixelServo::xl430_gimbal_roll, "the vectoring-roll servo's values")
      .def_static("xl430_gimbal_pitch", &DynamixelServo::xl430_gimbal_pitch, "the vectoring-pitch servo's values")
      .def_readwrite("stall_torque", &DynamixelServo::stall_torque, "[N m] at the horn, at the supply voltage")
      .def_readwrite("no_load_speed", &DynamixelServo::no_load_speed, "[rad/s] at the horn")
      .def_readwrite("pulley_ratio", &DynamixelServo::pulley_ratio, "horn turns per joint turn")
      .def_readwrite("p_gain", &DynamixelServo::p_gain, "Position P Gain register (KPP = P / 128)")
      .def_readwrite("i_gain", &DynamixelServo::i_gain, "Position I Gain register (KPI = I / 65536)")
      .def_readwrite("d_gain", &DynamixelServo::d_gain, "Position D Gain register (KPD = D / 16)")
      .def_readwrite("profile_velocity", &DynamixelServo::profile_velocity,
                     "Profile Velocity register [0.229 rev/min at the horn]; 0 = no profile")
      .def_readwrite("pwm_limit", &DynamixelServo::pwm_limit, "PWM Limit register (885 = full voltage)")
      .def_readwrite("pulses_per_rev", &DynamixelServo::pulses_per_rev, "encoder pulses per horn turn")
      .def_readwrite("velocity_unit", &DynamixelServo::velocity_unit, "[rev/min] per unit of Present Velocity")
      .def_readwrite("backlash", &DynamixelServo::backlash, "total gear play at the horn [rad]")
      .def_readwrite("pulley_stiffness", &DynamixelServo::pulley_stiffness, "[N m / rad] at the joint; 0 = rigid")
      .def_readwrite("sample_time", &DynamixelServo::sample_time, "[s] time base of the D and I registers")
      .def_property_readonly("stiffness", &DynamixelServo::stiffness, "P loop at the joint [N m / rad]")
      .def_property_readonly("series_stiffness", &DynamixelServo::series_stiffness,
                             "P loop in series with the pulley [N m / rad]")
      .def_property_readonly("d_damping", &DynamixelServo::d_damping, "D loop at the joint [N m s / rad]")
      .def_property_readonly("emf_damping", &DynamixelServo::emf_damping,
                             "slope of the torque-speed line at the joint [N m s / rad]")
      .def_property_readonly("profile_speed", &DynamixelServo::profile_speed, "profile speed at the joint [rad/s]")
      .def_property_readonly("angle_resolution", &DynamixelServo::angle_resolution, "encoder [rad] at the joint")
      .def("__repr__", [](const DynamixelServo& s) {
        std::ostringstream os;
        os << "DynamixelServo(stall_torque=" << s.stall_torque << ", pulley_ratio=" << s.pulley_ratio
           << ", p_gain=" << s.p_gain << ", i_gain=" << s.i_gain << ", d_gain=" << s.d_gain << ")";
        return os.str();
      });

  py::class_<RotorMotor>(m, "RotorMotor",
                         "Brushless motor and propeller of one rotor (SimulationConfig.motor_model):\n"
                         "J w' = Kt i - k_Q w^2, i = (d V - w / Kv) / R, thrust k_T w^2.")
      .def(py::init<>())
      .def_readwrite("kv", &RotorMotor::kv, "[rev/min / V]")
      .def_readwrite("resistance", &RotorMotor::resistance, "winding resistance [ohm]")
      .def_readwrite("inertia", &RotorMotor::inertia, "rotor and propeller [kg m^2]")
      .def_readwrite("thrust_coefficient", &RotorMotor::thrust_coefficient, "k_T per rotor [N / (rad/s)^2]")
      .def_readwrite("torque_coefficient", &RotorMotor::torque_coefficient, "k_Q per rotor [N m / (rad/s)^2]")
      .def("time_constant", &RotorMotor::time_constant, py::arg("speed"),
           "linearised speed time constant at `speed` [rad/s], s")
      .def("speed_for_thrust", &RotorMotor::speed_for_thrust, py::arg("rotor_thrust"), "[rad/s]")
      .def("__repr__", [](const RotorMotor& r) {
        std::ostringstream os;
        os << "RotorMotor(kv=" << r.kv << ", resistance=" << r.resistance << ", inertia=" << r.inertia
           << ", thrust_coefficient=" << r.thrust_coefficient << ", torque_coefficient=" << r.torque_coefficient << ")";
        return os.str();
      });

  auto config_class = py::class_<SimulationConfig>(
      m, "SimulationConfig",
      "Settings of a Simulation. Defaults are ideal (no lag, no noise, sensors every step);\n"
      "SimulationConfig.realistic() gives the reference sensing and actuation of the authors' model.\n"
      "Any field can be given as a keyword: SimulationConfig(dt=2e-3, rotor_lag=True).")
      .def(py::init([](const py::kwargs& kwargs) {
             SimulationConfig c;
             for (const auto& item : kwargs) set_config_field(c, item.first.cast<std::string>(), item.second);
             return c;
           }),
           "Default (ideal) settings, overridden by keywords.")
      .def_static("realistic", &SimulationConfig::realistic,
                  "Rotor lag and noise on, motion capture at 100 Hz with 1 mm / 1 mrad noise, encoder noise on.")
      .def("validate", [](const SimulationConfig& c) { c.validate(); }, "Raises ModelError naming the first field out of range.")
      .def_readwrite("dt", &SimulationConfig::dt, "physics step [s], > 0")
      .def_readwrite("ground_friction", &SimulationConfig::ground_friction, "Coulomb friction of the ground")
      .def_readwrite("foot_friction", &SimulationConfig::foot_friction, "friction of every link collider")
      .def_readwrite("solver_iterations", &SimulationConfig::solver_iterations, "Bullet solver iterations (at most)")
      .def_readwrite("solver_residual_threshold", &SimulationConfig::solver_residual_threshold,
                     "stop iterating below this squared velocity residual (PyBullet's default 1e-7)")
      .def_readwrite("joint_gains", &SimulationConfig::joint_gains, "leg-joint servo gains")
      .def_readwrite("gimbal_roll_gains", &SimulationConfig::gimbal_roll_gains, "vectoring-roll servo gains")
      .def_readwrite("gimbal_pitch_gains", &SimulationConfig::gimbal_pitch_gains, "vectoring-pitch servo gains")
      .def_readwrite("joint_stops", &SimulationConfig::joint_stops,
                     "the URDF joint ranges as mechanical stops (Bullet joint-limit constraints)")
      .def_readwrite("servo_model", &SimulationConfig::servo_model,
                     "Dynamixel servos (joint_servo, gimbal_*_servo) instead of the PD servos; encoders read the\n"
                     "servo horn, quantised")
      .def_readwrite("joint_servo", &SimulationConfig::joint_servo, "leg-joint servo (servo_model)")
      .def_readwrite("gimbal_roll_servo", &SimulationConfig::gimbal_roll_servo, "vectoring-roll servo (servo_model)")
      .def_readwrite("gimbal_pitch_servo", &SimulationConfig::gimbal_pitch_servo, "vectoring-pitch servo (servo_model)")
      .def_readwrite("joint_command_rate", &SimulationConfig::joint_command_rate,
                     "[Hz] leg-joint targets reach the servos at this rate (0 = every step)")
      .def_readwrite("joint_command_latency", &SimulationConfig::joint_command_latency,
                     "[s] delay of the leg-joint commands, rounded to whole steps")
      .def_readwrite("ground_effect", &SimulationConfig::ground_effect, "Cheeseman-Bennett ground effect")
      .def_readwrite("rotor_radius", &SimulationConfig::rotor_radius, "[m] for the ground effect")
      .def_readwrite("battery_sag", &SimulationConfig::battery_sag,
                     "largest thrust follows the pack voltage (battery_max_thrust (v / v_full)^2)")
      .def_readwrite("battery_voltage", &SimulationConfig::battery_voltage, "[V] at t = 0")
      .def_readwrite("battery_full_voltage", &SimulationConfig::battery_full_voltage, "[V]")
      .def_readwrite("battery_drain_rate", &SimulationConfig::battery_drain_rate, "[V/s]")
      .def_readwrite("battery_max_thrust", &SimulationConfig::battery_max_thrust, "[N] per module at full voltage")
      .def_readwrite("rotor_lag", &SimulationConfig::rotor_lag, "first-order lag (URDF time_constant)")
      .def_readwrite("motor_model", &SimulationConfig::motor_model,
                     "rotor speed dynamics (rotor_motor) instead of the lag; time constant from J, R and speed")
      .def_readwrite("rotor_motor", &SimulationConfig::rotor_motor, "motor and propeller of every rotor (motor_model)")
      .def_readwrite("thrust_spread_std", &SimulationConfig::thrust_spread_std,
                     "relative std of each rotor's thrust against its command, drawn once from seed (unknown to the controller)")
      .def_readwrite("rotor_noise", &SimulationConfig::rotor_noise, "Gaussian thrust noise (URDF thrust_noise_std)")
      .def_readwrite("mocap_rate", &SimulationConfig::mocap_rate, "[Hz], 0 = every physics step")
      .def_readwrite("mocap_latency", &SimulationConfig::mocap_latency, "[s], rounded to whole steps")
      .def_readwrite("mocap_noise", &SimulationConfig::mocap_noise)
      .def_readwrite("mocap_position_noise_std", &SimulationConfig::mocap_position_noise_std, "[m]")
      .def_readwrite("mocap_rotation_noise_std", &SimulationConfig::mocap_rotation_noise_std, "[rad] per axis")
      .def_readwrite("mocap_linear_velocity_noise_std", &SimulationConfig::mocap_linear_velocity_noise_std, "[m/s]")
      .def_readwrite("mocap_angular_velocity_noise_std", &SimulationConfig::mocap_angular_velocity_noise_std,
                     "[rad/s]")
      .def_readwrite("imu_gyro", &SimulationConfig::imu_gyro,
                     "the base angular rate from the flight board's gyro (noise, bias, low-pass) instead of the\n"
                     "motion capture")
      .def_readwrite("imu_gyro_noise_density", &SimulationConfig::imu_gyro_noise_density, "[rad/s/sqrt(Hz)]")
      .def_readwrite("imu_gyro_bias_std", &SimulationConfig::imu_gyro_bias_std,
                     "[rad/s] per axis, drawn once from seed")
      .def_readwrite("imu_gyro_bandwidth", &SimulationConfig::imu_gyro_bandwidth,
                     "[Hz] 3 dB of the gyro's first-order low-pass (0 = none)")
      .def_readwrite("contact_stiffness", &SimulationConfig::contact_stiffness,
                     "[N/m] compliant contact of the robot's colliders (0 = rigid)")
      .def_readwrite("contact_damping", &SimulationConfig::contact_damping, "[N s/m] (with contact_stiffness)")
      .def_readwrite("body_drag_area", &SimulationConfig::body_drag_area,
                     "[m^2] C_d A of the body's quadratic drag at the base (0 = none)")
      .def_readwrite("air_density", &SimulationConfig::air_density, "[kg/m^3]")
      .def_readwrite("downwash", &SimulationConfig::downwash,
                     "each module's jet pushes the other links' <visual> primitives it meets")
      .def_readwrite("downwash_drag_coefficient", &SimulationConfig::downwash_drag_coefficient,
                     "C_d of the obstacles in the jet")
      .def_readwrite("downwash_spread", &SimulationConfig::downwash_spread, "dr/ds of the jet's half-width")
      .def_readwrite("downwash_length", &SimulationConfig::downwash_length, "[m] rays end here (or at the floor)")
      .def_readwrite("downwash_interval", &SimulationConfig::downwash_interval, "physics steps between ray casts")
      .def_readwrite("encoder_noise", &SimulationConfig::encoder_noise)
      .def_readwrite("encoder_noise_std", &SimulationConfig::encoder_noise_std, "[rad]")
      .def_readwrite("encoder_velocity_noise_std", &SimulationConfig::encoder_velocity_noise_std, "[rad/s]")
      .def_readwrite("seed", &SimulationConfig::seed, "seed of every noise stream (and of the model error)")
      .def_readwrite("mass_error_std", &SimulationConfig::mass_error_std,
                     "relative std of each link's mass (and inertia) in the simulated robot")
      .def_readwrite("com_error_std", &SimulationConfig::com_error_std,
                     "std of each link's COM offset per axis in the simulated robot [m]")
      .def_readwrite("max_base_speed", &SimulationConfig::max_base_speed, "divergence threshold [m/s]")
      .def_readwrite("max_base_angular_speed", &SimulationConfig::max_base_angular_speed,
                     "divergence threshold [rad/s]")
      .def_readwrite("max_joint_speed", &SimulationConfig::max_joint_speed, "divergence threshold [rad/s]")
      .def("__repr__", [](const SimulationConfig& c) {
        std::ostringstream os;
        os << "SimulationConfig(dt=" << c.dt << ", rotor_lag=" << c.rotor_lag << ", rotor_noise=" << c.rotor_noise
           << ", mocap_rate=" << c.mocap_rate << ", mocap_noise=" << c.mocap_noise
           << ", encoder_noise=" << c.encoder_noise << ", seed=" << c.seed << ")";
        return os.str();
      });

  // Fields bound by no line above (a new effect's or sensor's settings) from their declaration.
  SimulationConfig::fields([&](auto member, const Field& f) {
    if (!py::hasattr(config_class, f.name)) config_class.def_readwrite(f.name, member, field_doc(f).c_str());
  });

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
      .def("robot_state", &SimulationState::robot_state, "The configuration as a RobotState (for RobotModel.compute).");

  auto readings_class = py::class_<SensorReadings>(m, "SensorReadings",
                             "What the sensors report: motion capture of the base (held between samples)\n"
                             "and joint/gimbal encoders. Same sizes and frames as SimulationState.")
      .def_readonly("mocap_time", &SensorReadings::mocap_time,
                    "true time of the pose shown (sample instant minus latency) [s]")
      .def_property_readonly("base_position", [](const SensorReadings& s) { return Eigen::Vector3d(s.p_WB); },
                             "(3,) in W [m]")
      .def_property_readonly("base_orientation", [](const SensorReadings& s) { return to_xyzw(s.R_WB); },
                             "(4,) quaternion [x, y, z, w] of B in W")
      .def_property_readonly("base_velocity", [](const SensorReadings& s) { return Eigen::Vector3d(s.v_WB); },
                             "(3,) W [m/s]")
      .def_property_readonly("base_angular_velocity", [](const SensorReadings& s) { return Eigen::Vector3d(s.w_B); },
                             "(3,) B axes [rad/s]")
      .def_readonly("q", &SensorReadings::q, "(N_J,) [rad]")
      .def_readonly("q_dot", &SensorReadings::q_dot, "(N_J,) [rad/s]")
      .def_readonly("phi", &SensorReadings::phi, "(N_r,) [rad]")
      .def_readonly("phi_dot", &SensorReadings::phi_dot, "(N_r,) [rad/s]")
      .def_readonly("theta", &SensorReadings::theta, "(N_r,) [rad]")
      .def_readonly("theta_dot", &SensorReadings::theta_dot, "(N_r,) [rad/s]")
      .def("__repr__", [](const SensorReadings& s) {
        std::ostringstream os;
        os.precision(4);
        os << "SensorReadings(mocap_time=" << s.mocap_time << ", base_position=[" << s.p_WB.transpose()
           << "], N_J=" << s.q.size() << ", N_r=" << s.phi.size() << ")";
        return os.str();
      });

  // Readings bound by no line above (a new sensor's) under their Python names.
  SensorReadings::fields([&](auto member, const Field& f) {
    if (!py::hasattr(readings_class, f.name)) readings_class.def_readonly(f.name, member, field_doc(f).c_str());
  });

  py::class_<FootContacts>(m, "FootContacts", "Ground reaction on each foot after the last step (on the robot, W).")
      .def_property_readonly("force", [](const FootContacts& f) { return rows(f.force_W); },
                             "(N_c, 3) total ground force on each foot, W [N]")
      .def_readonly("normal", &FootContacts::normal, "(N_c,) component along the ground normal +z [N]")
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

  py::class_<PySimulation>(
      m, "Simulation",
      "Bullet multibody simulation of the robot: floating base, one Bullet link per\n"
      "revolute joint (fixed children merged), ground plane z = 0, position servos with the URDF\n"
      "torque and speed limits, rotor thrust along +z of thrust{i}. Frames: W world (z up), B base.\n"
      "Not thread-safe: do not use one Simulation from two threads (step() releases the GIL).")
      // Lifetime: the simulation keeps a reference to the model, so the model is kept alive.
      .def(py::init([](const RobotModel& model, const SimulationConfig* config) {
             return std::make_unique<PySimulation>(model, config ? *config : SimulationConfig());
           }),
           py::arg("model"), py::arg("config") = py::none(), py::keep_alive<1, 2>(),
           "Build from a RobotModel (kept alive by the simulation) and a SimulationConfig\n"
           "(default: ideal). Starts at rest in the neutral pose, feet on the ground.")
      .def(py::init([](const py::object& urdf_path, const SimulationConfig* config) {
             // str or os.PathLike (TypeError otherwise).
             const std::string path = py::module_::import("os").attr("fspath")(urdf_path).cast<std::string>();
             auto model = std::make_shared<const RobotModel>(RobotModel::from_urdf_file(path));
             return std::make_unique<PySimulation>(std::move(model), config ? *config : SimulationConfig());
           }),
           py::arg("urdf_path"), py::arg("config") = py::none(),
           "Build from a URDF file (the simulation owns its model) and a SimulationConfig.")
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
            py::gil_scoped_release release;
            s.sim.step(n);
          },
          py::arg("n") = 1,
          "Advance n physics steps (the GIL is released meanwhile). Raises SimulationError if the\n"
          "state diverges, naming the time and the body.")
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
