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
#include "callbacks.hpp"
#include "fields.hpp"
#include "spidar/loop/closed_loop.hpp"
#include "spidar/mission/control.hpp"
#include "spidar/mission/fly_to.hpp"
#include "spidar/mission/hover.hpp"
#include "spidar/mission/land.hpp"
#include "spidar/mission/leg_lift.hpp"
#include "spidar/mission/stand.hpp"
#include "spidar/mission/takeoff.hpp"
#include "spidar/mission/transform.hpp"
#include "spidar/mission/walk.hpp"
#include "spidar/mission/yaw.hpp"

namespace py = pybind11;

namespace spidar::python {

namespace {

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

// One phase class from its field list: the properties, fields() and schema() (bind_fields),
// and a keyword constructor whose signature names every parameter with its type and default
// (for help() and the stubs). `extra`: parameters bound by hand on the class afterwards, with
// their annotations. The fields' names (and "label") are what spidar.missions' tables use.
template <class P>
py::class_<P, Phase, std::shared_ptr<P>> bind_phase(py::module_& m, const char* name, const char* doc,
                                                    std::vector<std::pair<std::string, std::string>> extra = {}) {
  py::class_<P, Phase, std::shared_ptr<P>> cls(m, name, doc, py::dynamic_attr());
  std::vector<std::string> extra_names;
  for (const auto& e : extra) extra_names.push_back(e.first);
  extra_names.push_back("label");
  bind_fields(cls, name, extra_names, false);  // Phase's repr: every parameter
  std::vector<std::pair<std::string, std::string>> params;
  P::fields([&](auto member, const Field& f) {
    using M = std::remove_reference_t<decltype(std::declval<P&>().*member)>;
    params.emplace_back(f.name, field_annotation<M>());
  });
  for (const auto& e : extra) params.push_back(e);
  params.emplace_back("label", "str");
  const P defaults;
  const py::object shown = py::cast(std::make_shared<P>(defaults));
  std::ostringstream sig;
  sig << "__init__(self: spidar._core." << name << ", *";
  for (const auto& [field, annotation] : params)
    sig << ", " << field << ": " << annotation << " = "
        << (field == "callback" ? std::string("None") : default_text(shown.attr(field.c_str())));
  sig << ") -> None\n\nKeyword arguments set the parameters of the same names; the others keep these defaults.";
  py::options options;
  options.disable_function_signatures();
  cls.def(py::init([type = std::string(name)](const py::kwargs& kwargs) {
            auto p = std::make_shared<P>();
            const py::object self = py::cast(p);
            set_keywords(self, kwargs, type, self.attr("fields")().cast<std::vector<std::string>>());
            return p;
          }),
          sig.str().c_str());
  return cls;
}

}  // namespace

void bind_phases(py::module_& m) {
  py::class_<Phase, std::shared_ptr<Phase>>(m, "Phase",
                                           "A mission phase; see spidar.missions. A mission is a list of phases.")
      .def_property_readonly("type", [](const Phase& p) { return std::string(p.type()); }, "the phase's kind")
      .def_property(
          "label", [](const Phase& p) { return p.label; },
          [](const py::object& self, const py::object& value) {
            if (const py::object mark = read_only_mark(self); !mark.is_none()) refuse_read_only(mark, "label", value);
            self.cast<Phase&>().label = cast_field<std::string>("Phase", "label", value);
          },
          "optional name in the log and the metrics")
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

  bind_phase<Stand>(m, "Stand", "Terrestrial: stand in the standing pose for `duration` s (inf: until the run's limit).");
  bind_phase<LegLift>(m, "LegLift",
                      "Terrestrial, the paper's leg lift (Sec. V-B): foot `leg`'s load ramped out over\n"
                      "load_transfer_time, its inner pitch raised to `pitch`, held `hold`, lowered to touchdown,\n"
                      "the load ramped back in. Ends when the foot carries its load again.");
  bind_phase<Walk>(m, "Walk",
                   "Terrestrial: `cycles` creeping-gait cycles (Sec. IV-E, scenario.gait settings), `stride` m\n"
                   "per cycle along `direction` (rad from the world x axis; the torso keeps its heading).");
  bind_phase<Takeoff>(m, "Takeoff",
                      "Ground -> air from the standing pose: flight gains ramp in over gain_ramp, the CoG\n"
                      "target climbs `climb` m over `time` s (cosine profile, fed forward).");
  bind_phase<Hover>(m, "Hover",
                    "Aerial: hold the CoG target, or step it to `target` (3,) in W, for `duration` s\n"
                    "(inf: until the run's limit).");
  bind_phase<Transform>(m, "Transform",
                        "Aerial: all joints to a pose along a cosine profile over `time` s while hovering\n"
                        "(Sec. V-A). pose: 'standing', 'extended', or 'q' with the angles (N_J,) in q.")
      .def(
          "target_pose",
          [](const Transform& t, const RobotModel& model, const Scenario& scenario) {
            return t.target_pose(model, mission_settings(model, scenario));
          },
          py::arg("model"), py::arg("scenario"), "(N_J,) the pose [rad]");
  bind_phase<FlyTo>(m, "FlyTo",
                    "Aerial: the CoG target through `waypoints` (list of (3,), W; offsets from the current\n"
                    "target if relative) on minimum-jerk segments with peak speed `speed`, then `hold` s.");
  bind_phase<Land>(m, "Land",
                   "Air -> ground: transform to the standing pose if needed, descend (minimum-jerk, peak\n"
                   "descent_speed) to `overshoot` below the standing CoG height, touchdown when every foot\n"
                   "is within contact_height of the floor, terrestrial mode with the feet's load ramped in\n"
                   "over load_time, end when steady (settle_speed, settle_rate for settle_hold) or\n"
                   "settle_timeout after touchdown. Raises SimulationError without touchdown in `timeout`.\n"
                   "`target` (x, y): first fly the CoG target over that point (peak approach_speed). On terrain the\n"
                   "legs are shaped to the ground under each foot there (ModelError naming the foot if they cannot).");
  bind_phase<Yaw>(m, "Yaw", "Aerial: turn the heading by `angle` rad about the world z axis over `time` s.");
  bind_phase<Control>(m, "Control",
                      "Either mode: each tick the built-in controller runs with the targets held, then\n"
                      "callback(tick: ControlTick) may replace the tick's commands; it returns True to end\n"
                      "the phase (else after `duration` s; inf: until the run's limit). Costs the GIL per tick.",
                      {{"callback", "collections.abc.Callable[[ControlTick], bool | None] | None"}})
      .def_property(
          "callback", [](py::object self) { return py::getattr(self, "_callable", py::none()); },
          [](py::object self, py::object fn) {
            if (!fn.is_none() && !PyCallable_Check(fn.ptr()))
              throw ModelError("Control.callback must be callable (taking the ControlTick) or None");
            if (const py::object mark = read_only_mark(self); !mark.is_none()) refuse_read_only(mark, "callback", fn);
            Control& p = self.cast<Control&>();
            self.attr("_callable") = fn;
            if (fn.is_none()) {
              p.callback = nullptr;
              return;
            }
            // The function object lives as long as any copy of the phase (see TickCallable).
            p.callback = [call = TickCallable(fn)](ControlTick& tick) { return call.ends_phase(tick); };
          },
          "callable(tick) -> bool | None");

  m.def(
      "validate_mission",
      [](const RobotModel& model, const Scenario& scenario, const std::vector<std::shared_ptr<Phase>>& phases) {
        Mission mission(phases.begin(), phases.end());
        validate_mission(model, mission_settings(model, scenario), mission);
      },
      py::arg("model"), py::arg("scenario"), py::arg("mission"),
      "Checks a mission before it runs (fields, order of modes, joint speeds, that it ends);\n"
      "raises ModelError naming the phase and the field.");
}

}  // namespace spidar::python
