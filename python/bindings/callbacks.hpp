// Python callables that the loop calls every tick (a tick hook, a Control phase's callback),
// and the ControlTick they are handed.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "bindings.hpp"
#include "spidar/mission/phase.hpp"

namespace spidar::python {

namespace py = pybind11;

/// Lends Python a ControlTick for one call: a copy of the loop's (the same object from call to
/// call, so a call allocates nothing once the sizes are set), whose commands are copied back
/// after the call. The loop's own tick never reaches Python, so a tick kept past the call
/// stays a valid snapshot of its tick (the next call then gets a new one).
class TickLender {
 public:
  /// fn(tick), the GIL held by the caller; what fn returned.
  py::object call(const py::object& fn, ControlTick& tick) {
    const bool own = !lent_;  // a call nested in another (or another thread's, same phase) gets a tick of its own
    std::shared_ptr<ControlTick> lent = own ? spare_ : std::make_shared<ControlTick>();
    *lent = tick;
    py::object handle = py::cast(lent);
    lent_ = lent_ || own;
    struct Return {
      TickLender& lender;
      const bool own;
      const py::object& handle;
      ~Return() {
        if (!own) return;
        lender.lent_ = false;
        if (handle.ref_count() > 1) lender.spare_ = std::make_shared<ControlTick>();  // kept by Python
      }
    } give_back{*this, own, handle};
    py::object result = fn(handle);
    tick.thrust = lent->thrust;
    tick.phi = lent->phi;
    tick.theta = lent->theta;
    tick.joint_targets = lent->joint_targets;
    tick.joint_feedforward = lent->joint_feedforward;
    return result;
  }

 private:
  std::shared_ptr<ControlTick> spare_ = std::make_shared<ControlTick>();
  bool lent_ = false;
};

/// The type of a callback's result as messages name it ("a str").
inline std::string type_name(const py::handle& value) {
  return std::string("a ") + py::cast<std::string>(py::type::handle_of(value).attr("__name__"));
}

/// A Python callable the loop calls with ControlTicks: kept alive by every copy of the C++
/// callback (the GIL taken when the last one lets go, see gil_safe), called with the GIL taken
/// here (the loop runs without it). Its result must be what its role allows.
class TickCallable {
 public:
  explicit TickCallable(const py::object& fn) : fn_(gil_safe(fn)), lender_(std::make_shared<TickLender>()) {}
  /// A tick hook: changes the tick in place and returns None.
  void hook(ControlTick& tick) const {
    py::gil_scoped_acquire gil;
    const py::object result = lender_->call(*fn_, tick);
    if (!result.is_none())
      throw py::type_error("on_tick returned " + std::string(py::repr(result)) + " (" + type_name(result) +
                           "); a tick hook returns None: it changes the tick's commands in place (a Control "
                           "phase's callback returns True to end its phase)");
  }
  /// A Control phase's callback: True ends the phase, False or None goes on.
  bool ends_phase(ControlTick& tick) const {
    py::gil_scoped_acquire gil;
    const py::object result = lender_->call(*fn_, tick);
    if (result.is_none()) return false;
    if (!PyBool_Check(result.ptr()) && !py::isinstance(result, py::module_::import("numpy").attr("bool_")))
      throw py::type_error("Control.callback returned " + std::string(py::repr(result)) + " (" +
                           type_name(result) + "); it must return a bool (True ends the phase) or None");
    return PyObject_IsTrue(result.ptr()) == 1;
  }

 private:
  std::shared_ptr<py::object> fn_;
  std::shared_ptr<TickLender> lender_;  // shared by the copies; used under the GIL only
};

/// An argument checked by the binding itself (any object reaches it, so the message can name the
/// value), annotated as an index in the signature and the stubs.
struct IndexArg {
  py::object value;
};

}  // namespace spidar::python

namespace pybind11::detail {
template <>
struct type_caster<spidar::python::IndexArg> {
  PYBIND11_TYPE_CASTER(spidar::python::IndexArg, const_name("typing.SupportsIndex"));
  bool load(handle src, bool) {
    value.value = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const spidar::python::IndexArg& v, return_value_policy, handle) { return v.value.inc_ref(); }
};
}  // namespace pybind11::detail
