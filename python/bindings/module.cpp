// spidar._core: the compiled core. The public Python API is re-exported by spidar/__init__.py.
#include "bindings.hpp"

#include "spidar/loop/closed_loop.hpp"
#include "spidar/model/robot_description.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "SPIDAR testbed core: model, allocation, control, gait and Bullet simulation (C++).";

  // ModelError -> spidar.ModelError (a ValueError); a missing file -> FileNotFoundError.
  // Translators run last-registered first, so the FileNotFound one goes second.
  py::register_exception<spidar::ModelError>(m, "ModelError", PyExc_ValueError);
  // A loop used by a second thread, or stepped from its own hook: a RuntimeError.
  py::register_exception<spidar::LoopBusyError>(m, "LoopBusyError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const spidar::FileNotFound& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    }
  });

  spidar::python::bind_model(m);
  spidar::python::bind_terrain(m);
  spidar::python::bind_sim(m);
  spidar::python::bind_allocation(m);
  spidar::python::bind_scenario(m);
  spidar::python::bind_phases(m);
  spidar::python::bind_closed_loop(m);
  spidar::python::bind_batch(m);
}
