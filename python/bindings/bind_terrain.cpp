// Bindings of terrain/: the Terrain description (every element from its field list) and the
// TerrainMap the planners read.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "fields.hpp"
#include "spidar/terrain/terrain_map.hpp"

namespace py = pybind11;

namespace spidar::python {

void bind_terrain(py::module_& m) {
  py::class_<TerrainBox> box(m, "TerrainBox",
                             "A box standing on its bottom face (a step, a platform, a wall): position is the\n"
                             "centre of its bottom face in W, size its length (x), width (y) and height.");
  bind_settings(box, "TerrainBox");
  py::class_<TerrainSlope> slope(m, "TerrainSlope",
                                 "A ramp rising at `angle` along the direction `yaw` from its lower edge (start is\n"
                                 "its middle) over the horizontal run `length`; its far end is a vertical face.");
  bind_settings(slope, "TerrainSlope");
  py::class_<TerrainStairs> stairs(m, "TerrainStairs",
                                   "`steps` steps of `rise` and `run` rising along `yaw` from start (the middle of\n"
                                   "the first step's front edge, at its foot).");
  bind_settings(stairs, "TerrainStairs");
  py::class_<TerrainSteppingStones> stones(
      m, "TerrainSteppingStones",
      "Square stones of side `stone` on a grid with `gap` between them over a field of length x width\n"
      "centred on position; the gaps go down to what lies below (the plane, or nothing).");
  bind_settings(stones, "TerrainSteppingStones");
  py::class_<TerrainRough> rough(
      m, "TerrainRough",
      "Random rough ground: value noise of `wavelength`, its largest deviation from the mean level\n"
      "position.z + amplitude exactly `amplitude`, sampled every `resolution` metres; it blends down to\n"
      "position.z within `border` of its edges. The same seed gives the same ground.");
  bind_settings(rough, "TerrainRough");
  py::class_<TerrainHeightfield> hf(
      m, "TerrainHeightfield",
      "A height grid of rows x cols samples `spacing` apart centred on position: sample (i, j) (row i\n"
      "along the grid's y) at position.z + scale * heights[i * cols + j]; two triangles per cell.\n"
      "spidar.terrain.heightfield() builds one from a 2-D array or a grayscale image.");
  bind_settings(hf, "TerrainHeightfield");

  py::class_<Terrain> terrain(
      m, "Terrain",
      "The ground: the plane z = 0 (unless plane=False; its friction is sim.ground_friction) and\n"
      "lists of elements, each with its own friction. The default is the plane alone.\n"
      "Given to Simulation(terrain=...) or Scenario.terrain; a mission file's [terrain] tables.");
  bind_settings(terrain, "Terrain");
  terrain.def("validate", [](const Terrain& t) { t.validate(); },
              "Raises ModelError naming the first field out of range ('terrain.boxes[0].size').")
      .def("flat", &Terrain::flat, "True for the plane alone.");

  py::class_<TerrainSample>(m, "TerrainSample", "The top surface at a point (TerrainMap.sample).")
      .def(py::init<>(), "Nothing found (height -inf, normal +z).")
      .def_readonly("found", &TerrainSample::found, "False where nothing lies under the point")
      .def_readonly("height", &TerrainSample::height, "[m] in W (-inf where nothing is)")
      .def_property_readonly("normal", [](const TerrainSample& s) { return Eigen::Vector3d(s.normal); },
                             "(3,) unit normal in W (+z where nothing is)")
      .def_readonly("element", &TerrainSample::element, "index of the element (-1: the plane or nothing)")
      .def("__repr__", [](const TerrainSample& s) {
        return "TerrainSample(found=" + std::string(s.found ? "True" : "False") + ", height=" + std::to_string(s.height) +
               ")";
      });

  py::class_<TerrainMap>(m, "TerrainMap",
                         "The terrain as the planners know it: height and normal of the top surface at (x, y), from\n"
                         "the same primitives as the simulated world (a vertical ray meets the world there).")
      .def(py::init<const Terrain&>(), py::arg("terrain"), "Validates `terrain` (ModelError naming the key).")
      .def_property_readonly("terrain", &TerrainMap::terrain, "a copy of the description")
      .def_property_readonly("flat", &TerrainMap::flat, "the plane alone")
      .def_property_readonly("names", [](const TerrainMap& map) { return map.geometry().names; },
                             "the elements' names, in TerrainSample.element order")
      .def("sample", &TerrainMap::sample, py::arg("x"), py::arg("y"), "The top surface at (x, y) [m] (TerrainSample).")
      .def("height", &TerrainMap::height, py::arg("x"), py::arg("y"), "[m] top surface at (x, y); -inf where nothing is.")
      .def("normal", &TerrainMap::normal, py::arg("x"), py::arg("y"), "(3,) unit normal of the top surface at (x, y).")
      .def("element_at", &TerrainMap::element_at, py::arg("x"), py::arg("y"),
           "The name of the element under (x, y): 'boxes[0]', 'plane', or '' where nothing is.")
      .def(
          "heights",
          [](const TerrainMap& map, const py::array_t<double>& x, const py::array_t<double>& y) {
            if (x.ndim() != 1 || y.ndim() != 1 || x.shape(0) != y.shape(0))
              throw ModelError("TerrainMap.heights: x and y must be 1-D arrays of one length");
            auto xs = x.unchecked<1>();
            auto ys = y.unchecked<1>();
            py::array_t<double> out(x.shape(0));
            auto o = out.mutable_unchecked<1>();
            for (py::ssize_t k = 0; k < x.shape(0); ++k) o(k) = map.height(xs(k), ys(k));
            return out;
          },
          py::arg("x"), py::arg("y"), "(N,) heights [m] at the points (x[k], y[k]).");
}

}  // namespace spidar::python
