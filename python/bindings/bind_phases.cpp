// Bindings of the mission phases (sim/phases.hpp): one class per phase, its parameters as
// attributes, keyword constructors; a mission is a Python list of them.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "spidar/sim/closed_loop.hpp"

namespace py = pybind11;

namespace spidar::python {

namespace {

// Sets the keyword arguments as attributes (each must be one of the phase's fields), so that
// every phase takes its parameters by name and a misspelt one is refused with them listed.
void set_fields(py::object self, const py::kwargs& kwargs, const char* type) {
  const auto fields = self.attr("fields")().cast<std::vector<std::string>>();
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    if (std::find(fields.begin(), fields.end(), key) == fields.end()) {
      std::ostringstream os;
      os << type << " has no parameter '" << key << "'; its parameters:";
      for (const std::string& f : fields) os << " " << f;
      throw ModelError(os.str());
    }
    try {
      self.attr(key.c_str()) = item.second;
    } catch (py::error_already_set& e) {
      if (!e.matches(PyExc_TypeError)) throw;
      std::ostringstream os;
      // The type asked for, by the current value's (a float, an int, a list, ...).
      const py::object now = self.attr(key.c_str());
      std::string kind = std::string(py::str(py::type::of(now).attr("__name__")));
      if (kind == "ndarray") kind = "array of numbers";
      os << type << "." << key << " = " << std::string(py::repr(item.second)) << " must be a value of type " << kind
         << " (like the default " << std::string(py::str(py::repr(now))) << ")";
      throw ModelError(os.str());
    }
  }
}

// The annotation of a property's value, from the signature pybind11 wrote for its setter
// "(self: T, arg0: ANNOTATION) -> None".
std::string setter_annotation(const py::object& cls, const std::string& name) {
  const std::string doc = py::str(cls.attr(name.c_str()).attr("fset").attr("__doc__"));
  const std::string key = "arg0: ", end = ") -> None";
  const auto from = doc.find(key), to = doc.rfind(end);
  if (from == std::string::npos || to == std::string::npos || to < from) return "typing.Any";
  return doc.substr(from + key.size(), to - from - key.size());
}

// A default as the stubs can show it: its repr when that is a Python literal, else "...".
std::string default_text(const py::object& value) {
  const std::string repr = py::repr(value);
  try {
    py::module_::import("ast").attr("literal_eval")(repr);
    return repr;
  } catch (py::error_already_set&) {
    return "...";  // inf, nan, arrays
  }
}

// One phase class: its keyword constructor, its parameters (each named once: bound and listed
// in the static `fields()` that the constructor, the repr and spidar.missions' tables use).
template <class P>
class PhaseClass {
 public:
  PhaseClass(py::module_& m, const char* name, const char* doc)
      : c_(m, name, doc, py::dynamic_attr()), name_(name) {}
  template <class T>
  PhaseClass& field(const char* name, T P::*member, const char* doc = "") {
    c_.def_readwrite(name, member, doc);
    fields_.emplace_back(name, "");
    return *this;
  }
  /// A parameter bound by hand (a property) on cls(), its value's annotation given.
  PhaseClass& listed(const char* name, const char* annotation) {
    fields_.emplace_back(name, annotation);
    return *this;
  }
  py::class_<P, Phase, std::shared_ptr<P>>& cls() { return c_; }
  // The list is complete when the binding statement ends: bind it then, with the keyword
  // constructor, whose signature (written here: it takes **kwargs) names every parameter with
  // its type and default, for help() and the type stubs.
  ~PhaseClass() noexcept(false) {
    std::vector<std::pair<std::string, std::string>> fields = fields_;
    fields.emplace_back("label", "");
    std::vector<std::string> names;
    for (const auto& f : fields) names.push_back(f.first);
    c_.def_static("fields", [names] { return names; }, "the phase's parameters, in order");

    const py::object defaults = py::cast(std::make_shared<P>());
    std::ostringstream sig;
    sig << "__init__(self: spidar._core." << name_ << ", *";
    for (const auto& [field, annotation] : fields)
      sig << ", " << field << ": " << (annotation.empty() ? setter_annotation(c_, field) : annotation) << " = "
          << default_text(defaults.attr(field.c_str()));
    sig << ") -> None\n\nKeyword arguments set the parameters of the same names; the others keep these defaults.";
    py::options options;
    options.disable_function_signatures();
    c_.def(py::init([type = name_](const py::kwargs& kwargs) {
             auto p = std::make_shared<P>();
             set_fields(py::cast(p), kwargs, type);
             return p;
           }),
           sig.str().c_str());
  }

 private:
  py::class_<P, Phase, std::shared_ptr<P>> c_;
  const char* name_;
  std::vector<std::pair<std::string, std::string>> fields_;
};

}  // namespace

void bind_phases(py::module_& m) {
  py::class_<Phase, std::shared_ptr<Phase>>(m, "Phase",
                                           "A mission phase; see spidar.missions. A mission is a list of phases.")
      .def_property_readonly("type", [](const Phase& p) { return std::string(p.type()); }, "the phase's kind")
      .def_readwrite("label", &Phase::label, "optional name in the log and the metrics")
      .def_property_readonly("name", &Phase::name, "label, or the type")
      .def_property_readonly("needs", [](const Phase& p) { return std::string(to_string(p.needs())); },
                             "where the robot must be at the start: 'on the ground', 'in the air' or 'either'")
      .def("__repr__", [](py::object self) {
        const Phase& p = self.cast<const Phase&>();
        std::ostringstream os;
        os << p.type() << "(";
        bool first = true;
        for (const std::string& f : self.attr("fields")().cast<std::vector<std::string>>()) {
          os << (first ? "" : ", ") << f << "=" << std::string(py::repr(self.attr(f.c_str())));
          first = false;
        }
        os << ")";
        return os.str();
      });

  PhaseClass<Stand>(m, "Stand", "Terrestrial: stand in the standing pose for `duration` s (inf: until the run's limit).")
      .field("duration", &Stand::duration, "[s]");

  PhaseClass<LegLift>(m, "LegLift",
                       "Terrestrial, the paper's leg lift (Sec. V-B): foot `leg`'s load ramped out over\n"
                       "load_transfer_time, its inner pitch raised to `pitch`, held `hold`, lowered to touchdown,\n"
                       "the load ramped back in. Ends when the foot carries its load again.")
      .field("leg", &LegLift::leg, "foot index, 0-based")
      .field("pitch", &LegLift::pitch, "inner pitch with the leg up [rad]")
      .field("hold", &LegLift::hold, "[s]")
      .field("load_transfer_time", &LegLift::load_transfer_time, "[s] (0: instant contact switch)")
      .field("timeout", &LegLift::timeout, "from the lowering to touchdown at most [s]");

  PhaseClass<Walk>(m, "Walk",
                    "Terrestrial: `cycles` creeping-gait cycles (Sec. IV-E, scenario.gait settings), `stride` m\n"
                    "per cycle along `direction` (rad from the world x axis; the torso keeps its heading).")
      .field("cycles", &Walk::cycles)
      .field("stride", &Walk::stride, "[m]")
      .field("direction", &Walk::direction, "[rad]");

  PhaseClass<Takeoff>(m, "Takeoff",
                       "Ground -> air from the standing pose: flight gains ramp in over gain_ramp, the CoG\n"
                       "target climbs `climb` m over `time` s (cosine profile, fed forward).")
      .field("climb", &Takeoff::climb, "[m]")
      .field("time", &Takeoff::time, "[s]")
      .field("gain_ramp", &Takeoff::gain_ramp, "[s]");

  PhaseClass<Hover>(m, "Hover",
                     "Aerial: hold the CoG target, or step it to `target` (3,) in W, for `duration` s\n"
                     "(inf: until the run's limit).")
      .field("duration", &Hover::duration, "[s]")
      .field("target", &Hover::target, "(3,) CoG target in W [m], or None: hold the current one");

  PhaseClass<Transform>(m, "Transform",
                         "Aerial: all joints to a pose along a cosine profile over `time` s while hovering\n"
                         "(Sec. V-A). pose: 'standing', 'extended', or 'q' with the angles (N_J,) in q.")
      .field("pose", &Transform::pose)
      .field("q", &Transform::q, "(N_J,) [rad] for pose='q'")
      .field("time", &Transform::time, "[s]")
      .cls()
      .def("target_pose", &Transform::target_pose, py::arg("model"), py::arg("scenario"), "(N_J,) the pose [rad]");

  PhaseClass<FlyTo>(m, "FlyTo",
                     "Aerial: the CoG target through `waypoints` (list of (3,), W; offsets from the current\n"
                     "target if relative) on minimum-jerk segments with peak speed `speed`, then `hold` s.")
      .field("waypoints", &FlyTo::waypoints, "list of (3,) [m]")
      .field("relative", &FlyTo::relative)
      .field("speed", &FlyTo::speed, "peak speed [m/s]")
      .field("hold", &FlyTo::hold, "[s]");

  PhaseClass<Land>(m, "Land",
                    "Air -> ground: transform to the standing pose if needed, descend (minimum-jerk, peak\n"
                    "descent_speed) to `overshoot` below the standing CoG height, touchdown when every foot\n"
                    "is within contact_height of the floor, terrestrial mode with the feet's load ramped in\n"
                    "over load_time, end when steady (settle_speed, settle_rate for settle_hold) or\n"
                    "settle_timeout after touchdown. Raises SimulationError without touchdown in `timeout`.")
      .field("descent_speed", &Land::descent_speed, "[m/s]")
      .field("overshoot", &Land::overshoot, "[m]")
      .field("contact_height", &Land::contact_height, "[m]")
      .field("load_time", &Land::load_time, "[s]")
      .field("settle_speed", &Land::settle_speed, "[m/s]")
      .field("settle_rate", &Land::settle_rate, "[rad/s]")
      .field("settle_hold", &Land::settle_hold, "[s]")
      .field("settle_timeout", &Land::settle_timeout, "[s]")
      .field("timeout", &Land::timeout, "[s]");

  PhaseClass<Control>(m, "Control",
                       "Either mode: each tick the built-in controller runs with the targets held, then\n"
                       "callback(tick: ControlTick) may replace the tick's commands; it returns True to end\n"
                       "the phase (else after `duration` s; inf: until the run's limit). Costs the GIL per tick.")
      .field("duration", &Control::duration, "[s]")
      .listed("callback", "collections.abc.Callable[[ControlTick], bool | None] | None")
      .cls()
      .def_property(
          "callback", [](py::object self) { return py::getattr(self, "_callable", py::none()); },
          [](py::object self, py::object fn) {
            if (!fn.is_none() && !PyCallable_Check(fn.ptr()))
              throw ModelError("Control.callback must be callable (taking the ControlTick) or None");
            Control& p = self.cast<Control&>();
            self.attr("_callable") = fn;
            if (fn.is_none()) {
              p.callback = nullptr;
              return;
            }
            // The function object lives as long as any copy of the phase (see gil_safe).
            p.callback = [holder = gil_safe(fn)](ControlTick& tick) {
              py::gil_scoped_acquire gil;
              py::object result = (*holder)(py::cast(&tick, py::return_value_policy::reference));
              return !result.is_none() && py::bool_(result);
            };
          },
          "callable(tick) -> bool | None");

  m.def(
      "preset_mission",
      [](const std::string& name, const Scenario& scenario) {
        std::vector<std::shared_ptr<Phase>> out;
        for (const auto& p : preset_mission(name, scenario)) out.push_back(std::const_pointer_cast<Phase>(p));
        return out;
      },
      py::arg("name"), py::arg("scenario"),
        "The built-in experiments as missions (lists of phases) made from the scenario's parameters:\n"
        "hover, aerial_transformation, leg_lift, walk, seamless.");
  m.def("preset_names", &preset_names, "Names accepted by preset_mission.");
  m.def(
      "validate_mission",
      [](const RobotModel& model, const Scenario& scenario, const std::vector<std::shared_ptr<Phase>>& phases) {
        Mission mission(phases.begin(), phases.end());
        validate_mission(model, scenario, mission);
      },
      py::arg("model"), py::arg("scenario"), py::arg("mission"),
      "Checks a mission before it runs (fields, order of modes, joint speeds, that it ends);\n"
      "raises ModelError naming the phase and the field.");
}

}  // namespace spidar::python
