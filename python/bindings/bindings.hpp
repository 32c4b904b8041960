// One bind_* function per core layer; module.cpp calls them in dependency order.
// Binding rules: arguments named as in C++, every binding has a docstring stating
// sizes and frames, inputs are validated (with the GIL held) before any C++ work.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>

namespace spidar::python {

/// A Python object held by C++ copies (hooks, phase callbacks) that the loop copies, calls and
/// drops without the GIL: the last copy's release takes the GIL (callers take it for calls).
inline std::shared_ptr<pybind11::object> gil_safe(const pybind11::object& o) {
  return std::shared_ptr<pybind11::object>(new pybind11::object(o), [](pybind11::object* p) {
    pybind11::gil_scoped_acquire gil;
    delete p;
  });
}

void bind_model(pybind11::module_& m);
void bind_terrain(pybind11::module_& m);  // before sim: its constructor takes a Terrain
void bind_sim(pybind11::module_& m);
void bind_allocation(pybind11::module_& m);
void bind_scenario(pybind11::module_& m);     // before the phases: their signatures name Scenario
void bind_phases(pybind11::module_& m);       // before the closed loop: its missions
void bind_closed_loop(pybind11::module_& m);  // after sim and allocation: uses their types
void bind_batch(pybind11::module_& m);        // after the closed loop: task environments and their batch

}  // namespace spidar::python
