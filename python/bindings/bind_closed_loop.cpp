// Bindings of the closed loop: Scenario settings, the steppable ClosedLoop and run_scenario
// (both step with the GIL released).
// Every call into a ClosedLoop holds it (ClosedLoop::Use, taken with the GIL): a second Python
// thread gets LoopBusyError instead of a race, and so does a hook that steps its own loop.
// Python's signal handlers (Ctrl-C) run between ticks, every kSignalPeriod of wall time.
#include <pybind11/eigen.h>
#include <sstream>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <limits>

#include "bindings.hpp"
#include "callbacks.hpp"
#include "fields.hpp"
#include "spidar/loop/closed_loop.hpp"

namespace py = pybind11;

namespace spidar::python {

namespace {

constexpr double kSignalPeriod = 0.05;  // s of wall time between two checks for Ctrl-C

// A Python per-tick hook (see TickCallable: the GIL for each call, a tick of its own).
TickHook python_hook(const py::object& on_tick) {
  if (on_tick.is_none()) return {};
  if (!PyCallable_Check(on_tick.ptr()))
    throw py::type_error("on_tick must be callable (taking the ControlTick) or None, got " +
                         std::string(py::repr(on_tick)) + " (" + type_name(on_tick) + ")");
  return [fn = TickCallable(on_tick)](ControlTick& tick) { fn.hook(tick); };
}

// Ctrl-C and Python's other signal handlers act between two ticks of a long call: the handler's
// exception (KeyboardInterrupt) ends the step there.
void watch_signals(ClosedLoop& loop) {
  loop.set_interrupt_check(
      [] {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      },
      kSignalPeriod);
}

// An integer argument, strictly: no bool, no float, within [lo, hi]; ModelError names it.
template <class T>
T integer(const char* call, const char* name, const py::handle& value, T lo, T hi) {
  bool ok = !is_python_bool(value) && PyIndex_Check(value.ptr());
  if (ok) {
    const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr()));
    ok = !(i < py::int_(lo)) && !(i > py::int_(hi));
    if (ok) return py::cast<T>(i);
  }
  std::ostringstream os;
  os << call << ": " << name << " = " << std::string(py::repr(value)) << " must be an int in [" << lo << ", " << hi
     << "]";
  throw ModelError(os.str());
}

// A loop's gains or CoG target as a live view: each field reads the loop's value now, and
// setting one sets the loop's through its checked setter (lp.gains.kf_p = ... works); the
// arrays it hands out are copies and not writeable (an item set would be lost).
template <class T>
struct LoopView : T {
  ClosedLoop* loop = nullptr;
};

template <class T, class Get, class Set, class Member>
void bind_view_field(py::class_<LoopView<T>, T>& cls, const char* path, const char* name, Member member, Get get,
                     Set set, const char* doc) {
  using M = std::remove_reference_t<decltype(std::declval<T&>().*member)>;
  cls.def_property(
      name,
      [member, get](LoopView<T>& v) {
        const ClosedLoop::Use use(*v.loop, "view", true);
        static_cast<T&>(v) = get(*v.loop);
        return read_only_value(py::cast(M(v.*member)));
      },
      [member, get, set, path, name](LoopView<T>& v, const py::object& value) {
        T now = get(*v.loop);
        now.*member = cast_field<M>(path, name, value);
        set(*v.loop, now);
        static_cast<T&>(v) = now;
      },
      doc);
}

py::list phase_records(const std::vector<PhaseRecord>& records) {
  py::list out;
  for (const PhaseRecord& r : records) {
    py::dict d, events;
    d["index"] = r.index;
    d["type"] = r.type;
    d["label"] = r.label;
    d["start_time"] = r.start_time;
    d["end_time"] = r.end_time;
    d["start_row"] = r.start_row;
    d["end_row"] = r.end_row;
    d["aerial"] = r.aerial;
    for (const auto& [name, value] : r.events) events[py::str(name)] = value;
    d["events"] = events;
    out.append(d);
  }
  return out;
}

// `chunk`: a part of the log drained by take_log, with the index of its first row. The signals
// come from the log's table (loop/log.hpp); rotation_error_deg is derived for plotting.
py::dict log_dict(const ClosedLoopLog& log, bool chunk = false) {
  py::dict out;
  if (chunk) out["first_row"] = log.first_row;
  for_each_log_signal(log, [&](const char* name, const auto& signal) { out[name] = signal; });
  out["rotation_error_deg"] = Eigen::MatrixXd(log.rotation_error * (180.0 / M_PI));
  out["takeoff_time"] = log.takeoff_time;
  out["touchdown_time"] = log.touchdown_time;
  out["wall_time_s"] = log.wall_time;
  out["allocation_time_s"] = log.allocation_time;
  out["phases"] = phase_records(log.phases);
  return out;
}

}  // namespace

void bind_scenario(py::module_& m) {
  auto gait = settings_class<GaitConfig>(
      m, "GaitConfig",
      "Creeping gait settings (Sec. IV-E); every Walk phase sets its own cycles, stride and "
      "direction.",
      py::dynamic_attr());

  auto estimator = settings_class<EstimatorConfig>(
      m, "EstimatorConfig",
      "The robot's base estimate (motion capture + IMU, Kalman filter) the controller "
      "reads when enabled.");

  auto gains = settings_class<CentroidalGains>(
      m, "CentroidalGains",
      "Diagonal gains of eqs 11-12, each (3,). Defaults: the paper's aerial gains.",
      py::dynamic_attr());

  py::class_<ExternalWrench> wrench(m, "ExternalWrench",
                                    "A wrench on a link during [start, stop) (W axes, at `point` in the link frame);\n"
                                    "known=True: the controller counters it by feed-forward, else it is a disturbance.");
  wrench.def(py::init([](std::string link, const Eigen::Vector3d& force, const Eigen::Vector3d& torque,
                         const Eigen::Vector3d& point, double start, double stop, bool known) {
               return ExternalWrench{std::move(link), force, torque, point, start, stop, known};
             }),
             py::arg("link"), py::arg("force") = Eigen::Vector3d::Zero(), py::arg("torque") = Eigen::Vector3d::Zero(),
             py::arg("point") = Eigen::Vector3d::Zero(), py::arg("start") = 0.0, py::arg("stop") = 1e300,
             py::arg("known") = false);
  bind_fields(wrench, "ExternalWrench");

  py::class_<CentroidalTarget>(m, "CentroidalTarget", "Desired CoG motion (W) and attitude of the CoG frame.")
      .def(py::init<>())
      .def_readwrite("position", &CentroidalTarget::p_WC, "(3,) CoG in W [m]")
      .def_readwrite("velocity", &CentroidalTarget::v_WC, "(3,) W [m/s]")
      .def_readwrite("acceleration", &CentroidalTarget::a_WC, "(3,) feed-forward, W [m/s^2]")
      .def_readwrite("rotation", &CentroidalTarget::R_WC, "(3, 3) R_WC")
      .def_readwrite("angular_velocity", &CentroidalTarget::omega_C, "(3,) desired body rate, C axes [rad/s]")
      .def("__repr__", [](const CentroidalTarget& t) {
        std::ostringstream os;
        os << "CentroidalTarget(position=[" << t.p_WC.transpose() << "], velocity=[" << t.v_WC.transpose() << "])";
        return os.str();
      });

  auto scenario = settings_class<Scenario>(
      m, "Scenario",
      "The settings of a run (controller, allocation, simulation, gait); a mission's phases\n"
      "carry their own parameters. spidar.presets holds the paper's experiments.",
      py::dynamic_attr());
  scenario.def_property(
      "terrain", [](Scenario& sc) -> Terrain& { return sc.terrain; },
      [](Scenario& sc, const Terrain& t) { sc.terrain = t; }, py::return_value_policy::reference_internal,
      "the ground (Terrain; default: the plane alone), not one of the flat keys: a mission file's\n"
      "[terrain] tables set it");
  scenario.def(
      "validate", [](const Scenario& sc, const RobotModel& model) { sc.validate(model); }, py::arg("model"),
      "Raises ModelError naming the first setting out of range (its key, its value, what is allowed).");

  m.def("terrestrial_torque_bound", &terrestrial_torque_bound, py::arg("model"), py::arg("scenario"),
        "The terrestrial joint torque bound [N m] (terrestrial_allocation.max_joint_torque or the URDF's).");
  m.def("terrestrial_allocation_config", &terrestrial_allocation_config, py::arg("model"), py::arg("scenario"),
        "The AllocationConfig used on the ground (joint_torque_reserve taken off the torque bound).");
  m.def("standing_pose", &standing_pose, py::arg("model"), py::arg("scenario"),
        "Standing joint angles (N_J,): scenario.inner_pitch on the first link of each leg, outer_pitch on the others.");
  m.def(
      "log_signals",
      [] {
        static const char* widths[] = {"1", "3", "N_J", "N_r", "N_c", "3 N_c"};
        py::list out;
        for (const LogSignal& sig : spidar::log_signals()) {
          py::dict d;
          d["name"] = sig.name;
          d["unit"] = sig.unit;
          d["doc"] = sig.doc;
          d["width"] = widths[static_cast<int>(sig.width)];
          d["integer"] = sig.integer;
          out.append(d);
        }
        return out;
      },
      "The log's per-row signals, in order: name, unit (SI; '1' for counts, indices, flags), doc, width\n"
      "(values per row: '1', '3', 'N_J', 'N_r', 'N_c', '3 N_c') and whether they are integers.");
}

void bind_closed_loop(py::module_& m) {
  py::class_<ControlTick, std::shared_ptr<ControlTick>>(
      m, "ControlTick",
      "One control tick, as an `on_tick` hook of run_scenario sees it: the sensor\n"
      "readings and the commands of the built-in controller and allocation. Assign\n"
      "new arrays to the command fields to replace them for this tick (they are\n"
      "computed again every tick). A copy of the loop's: kept past the call, it is a\n"
      "snapshot of its tick, and setting its commands then changes nothing.")
      .def_readonly("time", &ControlTick::time, "[s] (negative during the preroll of ground starts)")
      .def_readonly("aerial", &ControlTick::aerial, "aerial mode (else terrestrial)")
      .def_readonly("phase", &ControlTick::phase, "index of the mission phase (-1 during the preroll)")
      .def_readonly("sensors", &ControlTick::sensors, "SensorReadings of this tick")
      .def_readwrite("thrust", &ControlTick::thrust, "(N_r,) thrust commands lambda [N]")
      .def_readwrite("phi", &ControlTick::phi, "(N_r,) vectoring roll targets [rad]")
      .def_readwrite("theta", &ControlTick::theta, "(N_r,) vectoring pitch targets [rad]")
      .def_readwrite("joint_targets", &ControlTick::joint_targets,
                     "(N_J,) joint targets [rad]; changed ones are held over the tick")
      .def_readwrite("joint_feedforward", &ControlTick::joint_feedforward, "(N_J,) servo feed-forward [N m]")
      .def("__repr__", [](const ControlTick& t) {
        std::ostringstream os;
        os.precision(4);
        os << "ControlTick(time=" << t.time << ", phase=" << t.phase << ", " << (t.aerial ? "aerial" : "terrestrial")
           << ", thrust sum=" << t.thrust.sum() << " N)";
        return os.str();
      });

  // The loop's gains and CoG target as live views (see LoopView).
  py::class_<LoopView<CentroidalGains>, CentroidalGains> gains_view(
      m, "ClosedLoopGains",
      "ClosedLoop.gains: the loop's CentroidalGains, live. Each field reads the loop's value now;\n"
      "setting one sets the loop's (checked), so lp.gains.kf_p = [...] works. Its arrays are\n"
      "copies and not writeable: set a whole field.");
  const auto get_gains = [](const ClosedLoop& l) { return l.gains(); };
  const auto set_gains = [](ClosedLoop& l, const CentroidalGains& g) { l.set_gains(g); };
  CentroidalGains::fields([&](auto member, const Field& f) {
    bind_view_field(gains_view, "ClosedLoop.gains", f.name, member, get_gains, set_gains, f.doc);
  });
  py::class_<LoopView<CentroidalTarget>, CentroidalTarget> target_view(
      m, "ClosedLoopTarget",
      "ClosedLoop.cog_target: the loop's CentroidalTarget, live. Each field reads the loop's value\n"
      "now; setting one sets the loop's (checked, held by Hover and Control phases), so\n"
      "lp.cog_target.position = [...] works. Its arrays are copies and not writeable.");
  const auto get_target = [](const ClosedLoop& l) { return l.cog_target(); };
  const auto set_target = [](ClosedLoop& l, const CentroidalTarget& t) { l.set_cog_target(t); };
  bind_view_field(target_view, "ClosedLoop.cog_target", "position", &CentroidalTarget::p_WC, get_target, set_target,
                  "(3,) CoG in W [m]");
  bind_view_field(target_view, "ClosedLoop.cog_target", "velocity", &CentroidalTarget::v_WC, get_target, set_target,
                  "(3,) W [m/s]");
  bind_view_field(target_view, "ClosedLoop.cog_target", "acceleration", &CentroidalTarget::a_WC, get_target,
                  set_target, "(3,) feed-forward, W [m/s^2]");
  bind_view_field(target_view, "ClosedLoop.cog_target", "rotation", &CentroidalTarget::R_WC, get_target, set_target,
                  "(3, 3) R_WC");
  bind_view_field(target_view, "ClosedLoop.cog_target", "angular_velocity", &CentroidalTarget::omega_C, get_target,
                  set_target, "(3,) desired body rate, C axes [rad/s]");

  // A read-only copy of one of the loop's phases (it runs its own copies).
  const auto phase_copy = [](const Phase& p, size_t index) {
    py::object out = py::cast(std::const_pointer_cast<Phase>(p.clone()));
    read_only(out, "ClosedLoop.mission[" + std::to_string(index) + "]",
              "the loop's phases are fixed when it is built; build a new loop with the changed phase, or "
              "append phases with extend()");
    return out;
  };

  py::class_<ClosedLoop>(m, "ClosedLoop", py::dynamic_attr(),
                         "The steppable closed loop of a mission (a list of phases, spidar.missions):\n"
                         "reset, step, look at the state, sensors, commands, phase and log, change the\n"
                         "CoG target or the gains between steps. Stepping in chunks of any size gives the\n"
                         "same log as one call. Keeps `model` alive. One thread at a time: a call while\n"
                         "another thread is in the loop, or a hook's call that steps, resets, drains or\n"
                         "changes the loop, raises LoopBusyError. Ctrl-C stops a step between two ticks.")
      .def(py::init([](const RobotModel& model, const Scenario& scenario,
                       const std::vector<std::shared_ptr<Phase>>& mission, const py::object& on_tick) {
             Mission own(mission.begin(), mission.end());
             auto loop = std::make_unique<ClosedLoop>(model, scenario, own, python_hook(on_tick));
             watch_signals(*loop);
             return loop;
           }),
           py::arg("model"), py::arg("scenario"), py::arg("mission"), py::arg("on_tick") = py::none(),
           py::keep_alive<1, 2>(),
           "Validates the scenario and the mission (ModelError naming the phase and field) and resets.\n"
           "on_tick(tick: ControlTick) -> None, optional, is called every tick and may replace the commands.")
      .def(
          "reset",
          [](ClosedLoop& loop, const py::object& seed, const py::object& state) {
            const ClosedLoop::Use use(loop, "reset");
            const long long s = seed.is_none() ? -1
                                               : integer<long long>("ClosedLoop.reset", "seed", seed, 0,
                                                                    std::numeric_limits<long long>::max());
            if (state.is_none()) {
              py::gil_scoped_release release;
              loop.reset(s, nullptr);
            } else {
              if (!py::isinstance<RobotState>(state))
                throw ModelError("ClosedLoop.reset: state = " + std::string(py::repr(state)) + " (" + type_name(state) +
                                 ") must be a RobotState (spidar.RobotState) or None");
              const RobotState st = state.cast<RobotState>();
              py::gil_scoped_release release;
              loop.reset(s, &st);
            }
          },
          py::arg("seed") = py::none(), py::arg("state") = py::none(),
          "Back to the mission's start with an empty log: the simulation rebuilt with `seed`\n"
          "(default scenario.sim.seed), the robot at `state` (RobotState) or the default start.")
      .def(
          "step",
          [](ClosedLoop& loop, const IndexArg& ticks) {
            const ClosedLoop::Use use(loop, "step");
            const int n = integer<int>("ClosedLoop.step", "ticks", ticks.value, 0, std::numeric_limits<int>::max());
            py::gil_scoped_release release;
            return loop.step(n);
          },
          py::arg("ticks") = 1, "Runs up to `ticks` control ticks (GIL released); returns how many ran.")
      .def(
          "step_for",
          [](ClosedLoop& loop, const py::object& seconds) {
            const ClosedLoop::Use use(loop, "step_for");
            const double t = cast_field<double>("ClosedLoop.step_for", "seconds", seconds);
            py::gil_scoped_release release;
            return loop.step_for(t);
          },
          py::arg("seconds"), "Runs the ticks that start within the next `seconds` of simulated time.")
      .def(
          "run",
          [](ClosedLoop& loop) {
            const ClosedLoop::Use use(loop, "run");
            py::gil_scoped_release release;
            loop.run();
          },
          "Runs to the end of the mission (or scenario.duration).")
      .def_property_readonly("done", [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "done", true); return l.done(); })
      .def_property_readonly("time", [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "time", true); return l.time(); },
                             "mission time of the next tick [s]")
      .def_property_readonly("ticks", [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "ticks", true); return l.ticks(); },
                             "logged ticks so far")
      .def_property_readonly("tick_period", &ClosedLoop::tick_period, "control period [s]")
      .def_property_readonly("aerial", [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "aerial", true); return l.aerial(); },
                             "current mode")
      .def_property_readonly("phase_index",
                             [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "phase_index", true); return l.phase_index(); },
                             "current phase (len(mission) once done)")
      .def_property_readonly(
          "phase",
          [phase_copy](const ClosedLoop& l) -> py::object {
            const ClosedLoop::Use use(l, "phase", true);
            const size_t i = static_cast<size_t>(l.phase_index());
            if (i >= l.mission().size()) return py::none();
            return phase_copy(*l.mission()[i], i);
          },
          "a read-only copy of the current Phase (None once done)")
      .def_property_readonly(
          "mission",
          [phase_copy](const ClosedLoop& l) {
            const ClosedLoop::Use use(l, "mission", true);
            py::list out;
            for (size_t i = 0; i < l.mission().size(); ++i) out.append(phase_copy(*l.mission()[i], i));
            return out;
          },
          "read-only copies of the loop's phases")
      .def_property_readonly("state", [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "state", true); return l.simulation().state(); },
                             "SimulationState, the true state now")
      .def_property_readonly("sensors", [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "sensors", true); return l.sensors(); },
                             "SensorReadings now")
      .def_property_readonly("cog_position",
                             [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "cog_position", true); return l.cog_position(); },
                             "(3,) true CoG in W after the last tick [m]")
      .def_property_readonly("command",
                             [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "command", true); return ControlTick(l.last_command()); },
                             "ControlTick of the last tick (a copy)")
      .def_property_readonly("model", &ClosedLoop::model, py::return_value_policy::reference_internal,
                             "the RobotModel (kept alive by the loop)")
      .def_property_readonly(
          "scenario",
          [](const ClosedLoop& l) {
            py::object out = py::cast(Scenario(l.scenario()));
            read_only(out, "ClosedLoop.scenario",
                      "the loop's settings are fixed when it is built; change a Scenario and build a new "
                      "ClosedLoop with it (the gains and the CoG target can change between steps: lp.gains, "
                      "lp.cog_target)");
            return out;
          },
          "a read-only copy of the loop's settings")
      .def_property_readonly("phases",
                             [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "phases", true); return phase_records(l.log().phases); },
                             "list of dicts: the phases that ran (index, type, label, start/end time and row, events)")
      .def("log", [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "log", true); return log_dict(l.log()); },
           "The log so far: a dict of numpy arrays, one row per tick or per log interval (see\n"
           "spidar.experiments); after take_log, the rows not yet taken.")
      .def("take_log", [](ClosedLoop& l) { return log_dict(l.take_log(), true); },
           "Moves the finished log rows out of the loop (all once done) and returns them as log() does,\n"
           "with 'first_row', the index of the chunk's first row since the reset: the loop's memory\n"
           "stays bounded however long it runs (spidar.logstream writes the chunks to Parquet).")
      .def_property_readonly("rows", [](const ClosedLoop& l) { const ClosedLoop::Use use(l, "rows", true); return l.rows(); },
                             "log rows written since the reset (taken or not)")
      .def_property_readonly("base_target", [](const ClosedLoop& l) {
                               const ClosedLoop::Use use(l, "base_target", true);
                               return Eigen::Vector3d(l.base_target());
                             },
                             "(3,) m, W: the torso position the phase plans on the ground (the gait's torso path)")
      .def_property(
          "cog_target",
          py::cpp_function(
              [](ClosedLoop& l) {
                const ClosedLoop::Use use(l, "cog_target", true);
                LoopView<CentroidalTarget> view;
                static_cast<CentroidalTarget&>(view) = l.cog_target();
                view.loop = &l;
                return view;
              },
              py::keep_alive<0, 1>()),
          &ClosedLoop::set_cog_target,
          "the CentroidalTarget of the flight controller, live (held by Hover and Control phases)")
      .def_property(
          "gains",
          py::cpp_function(
              [](ClosedLoop& l) {
                const ClosedLoop::Use use(l, "gains", true);
                LoopView<CentroidalGains> view;
                static_cast<CentroidalGains&>(view) = l.gains();
                view.loop = &l;
                return view;
              },
              py::keep_alive<0, 1>()),
          &ClosedLoop::set_gains, "the CentroidalGains of the flight controller, live")
      .def(
          "set_wrench_residual",
          [](ClosedLoop& l, const Eigen::VectorXd& w) {
            if (w.size() != 6) throw ModelError("set_wrench_residual: residual must have 6 entries (force, torque)");
            l.set_wrench_residual(w);
          },
          py::arg("residual"), "(6,) added to the desired wrench of eq 15 in the air (CoG axes: N, N m).")
      .def("set_rotor_commands", &ClosedLoop::set_rotor_commands, py::arg("thrust"), py::arg("phi"), py::arg("theta"),
           "(N_r,) each: thrust [N] and vectoring angles [rad] that replace the allocation's until cleared.")
      .def("clear_rotor_commands", &ClosedLoop::clear_rotor_commands)
      .def(
          "step_env",
          [](ClosedLoop& l, const std::string& kind, const Eigen::VectorXd& action, const IndexArg& tick_count,
             const std::optional<Eigen::VectorXd>& target) {
            // One crossing per environment step: the target, the action, the ticks, the observation.
            const ClosedLoop::Use use(l, "step_env");
            const int ticks = integer<int>("ClosedLoop.step_env", "ticks", tick_count.value, 0, std::numeric_limits<int>::max());
            const int nr = l.model().num_rotors();
            if (target) {
              if (target->size() != 6) throw ModelError("step_env: target has 6 entries (CoG position, velocity)");
              CentroidalTarget t = l.cog_target();
              t.p_WC = target->head<3>();
              t.v_WC = target->tail<3>();
              l.set_cog_target(t);
            }
            if (kind == "wrench") {
              if (action.size() != 6) throw ModelError("step_env: a wrench action has 6 entries");
              l.set_wrench_residual(action);
            } else if (kind == "rotors") {
              if (action.size() != 3 * nr) throw ModelError("step_env: a rotors action has 3 N_r entries");
              l.set_rotor_commands(action.head(nr), action.segment(nr, nr), action.tail(nr));
            } else if (kind == "gains") {
              if (action.size() != 18) throw ModelError("step_env: a gains action has 18 entries");
              CentroidalGains g = l.gains();
              for (int k = 0; k < 6; ++k) {
                Eigen::Vector3d* v[] = {&g.kf_p, &g.kf_i, &g.kf_d, &g.kt_p, &g.kt_i, &g.kt_d};
                *v[k] = action.segment<3>(3 * k);
              }
              l.set_gains(g);
            } else if (kind != "none") {
              throw ModelError("step_env: kind must be 'wrench', 'rotors', 'gains' or 'none', got '" + kind + "'");
            }
            int ran = 0;
            {
              py::gil_scoped_release release;
              ran = l.step(ticks);
            }
            // Observation from the sensors; the truth beside it for rewards and termination.
            const SensorReadings s = l.sensors();
            const RobotModel& model = l.model();
            const int nj = model.num_joints();
            Eigen::VectorXd obs(16 + nj + 2 * nr);
            obs << s.p_WB, s.R_WB.x(), s.R_WB.y(), s.R_WB.z(), s.R_WB.w(), s.v_WB, s.w_B, s.q, s.phi, s.theta,
                l.cog_target().p_WC - s.p_WB;
            const SimulationState truth = l.simulation().state();
            const FootContacts feet = l.simulation().foot_contacts();
            const Eigen::Matrix3d R = truth.R_WB.toRotationMatrix();
            Eigen::VectorXd priv(13);
            priv << l.cog_position(), l.cog_target().p_WC,
                std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0)),
                truth.p_WB.z(), feet.normal.sum() + feet.other_force_W.z(), truth.v_WB.norm(), truth.w_B.norm();
            return py::make_tuple(obs, priv, ran);
          },
          py::arg("kind"), py::arg("action"), py::arg("ticks") = 1, py::arg("target") = py::none(),
          "One environment step in one call: set the CoG target if given ((6,): position, velocity, W),\n"
          "apply the action (kind 'wrench': (6,) residual of eq 15;\n"
          "'rotors': (3 N_r,) thrusts, phi, theta; 'gains': (18,) kf_p, kf_i, kf_d, kt_p, kt_i, kt_d;\n"
          "'none'), run `ticks`, return (observation, truth, ticks run). observation (from the sensors):\n"
          "base position W (3), orientation xyzw (4), velocity W (3), body rate B (3), q (N_J), phi,\n"
          "theta (N_r each), CoG target minus base position W (3). truth: CoG W (3), CoG target (3),\n"
          "roll pitch yaw (3), base height, ground normal force [N], base speed, body rate norm.")
      .def(
          "extend",
          [](ClosedLoop& loop, const std::vector<std::shared_ptr<Phase>>& phases) {
            const ClosedLoop::Use use(loop, "extend");
            loop.extend(Mission(phases.begin(), phases.end()));
          },
          py::arg("phases"), "Appends phases (validated against the mission so far); a finished loop goes on.")
      .def(
          "set_hook",
          [](ClosedLoop& loop, const py::object& on_tick) {
            const ClosedLoop::Use use(loop, "set_hook");
            loop.set_hook(python_hook(on_tick));
          },
          py::arg("on_tick"), "Replaces the per-tick hook (None: none).")
      .def("__repr__", [](const ClosedLoop& l) {
        const ClosedLoop::Use use(l, "__repr__", true);
        std::ostringstream os;
        os << "ClosedLoop(t=" << l.time() << " s, ticks=" << l.ticks() << ", phase " << l.phase_index() << "/"
           << l.mission().size() << ", " << (l.aerial() ? "aerial" : "terrestrial") << (l.done() ? ", done" : "")
           << ")";
        return os.str();
      });

  m.def(
      "run_scenario",
      [](const RobotModel& model, const Scenario& scenario, const std::vector<std::shared_ptr<Phase>>& mission,
         const py::object& on_tick) {
        // Checks with the GIL (errors become Python exceptions at once), runs without it.
        Mission own(mission.begin(), mission.end());
        ClosedLoop loop(model, scenario, own, python_hook(on_tick));
        watch_signals(loop);
        {
          py::gil_scoped_release release;
          loop.run();
        }
        return log_dict(loop.log());
      },
      py::arg("model"), py::arg("scenario"), py::arg("mission"), py::arg("on_tick") = py::none(),
      "Run `mission` (a list of phases) to its end or scenario.duration inside C++ (GIL released)\n"
      "and return its log: a dict of numpy arrays, one row per control tick (see\n"
      "spidar.experiments), with the phases under 'phases'. on_tick(tick: ControlTick), optional,\n"
      "is called every control tick with the GIL and may replace the tick's commands; an\n"
      "exception it raises ends the run and propagates; a wrong size or a NaN it leaves raises\n"
      "ModelError.");
}

}  // namespace spidar::python
