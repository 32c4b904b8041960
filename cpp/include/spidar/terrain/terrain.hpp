// The ground the robot stands, walks and lands on: the plane z = 0 and static elements on it
// (boxes for steps, platforms and walls; slopes; stairs; stepping stones; random rough ground;
// heightfields). One description serves the simulation (sim/ builds its static bodies from
// it) and the planners (TerrainMap: the height and normal at a point), so that both see the
// same surface.
//
// Contract
// - World frame W, z up, SI units; every element has a position, a yaw about +z and its own
//   Coulomb friction (the plane's is sim.ground_friction).
// - A Terrain is data with fields() (keys "terrain.boxes[0].size"); validate(prefix) checks
//   every range, then the relations (a heightfield's size, a rough patch's sample count), and
//   throws ModelError naming the key and the value.
// - build_geometry() turns the description into primitives (solid boxes, wedges, height grids):
//   the one surface both the Bullet world and TerrainMap use. It is deterministic: a rough
//   patch is drawn from its own seed with a generator of fixed algorithm.
// - The default Terrain is the plane alone (flat()): the simulation is then exactly the plane
//   world it always was.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "spidar/common/fields.hpp"

namespace spidar {

/// A box standing on its bottom face: a step, a platform, a wall.
struct TerrainBox {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();         ///< centre of the bottom face, W
  Eigen::Vector3d size = Eigen::Vector3d(0.5, 0.5, 0.05);      ///< length (x), width (y), height (z)
  double yaw = 0.0;
  double friction = 1.0;

  template <class V>
  static void fields(V&& v) {
    using S = TerrainBox;
    v(&S::position, {"position", "m", "finite", "centre of the bottom face in W"});
    v(&S::size, {"size", "m", "> 0", "length along its x, width along its y, height"});
    v(&S::yaw, {"yaw", "rad", "finite", "rotation about +z"});
    v(&S::friction, {"friction", "", ">= 0", "Coulomb friction"});
  }
};

/// A ramp (a wedge): rises at `angle` along the direction `yaw` from its lower edge, over the
/// horizontal run `length`; its far end is a vertical face.
struct TerrainSlope {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< middle of the lower edge, W
  double angle = 0.17453292519943295;               ///< rad (10 degrees)
  double yaw = 0.0;                                 ///< direction of the rise, rad
  double length = 1.0;                              ///< horizontal run, m
  double width = 1.0;                               ///< m
  double friction = 1.0;

  template <class V>
  static void fields(V&& v) {
    using S = TerrainSlope;
    v(&S::start, {"start", "m", "finite", "middle of the lower edge in W"});
    v(&S::angle, {"angle", "rad", "(0, 1.4]", "inclination"});
    v(&S::yaw, {"yaw", "rad", "finite", "direction of the rise, about +z"});
    v(&S::length, {"length", "m", "> 0", "horizontal run"});
    v(&S::width, {"width", "m", "> 0", "across the rise"});
    v(&S::friction, {"friction", "", ">= 0", "Coulomb friction"});
  }
};

/// A flight of `steps` steps rising along `yaw` from the front edge of the first step.
struct TerrainStairs {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< middle of the first step's front edge, at its foot, W
  double yaw = 0.0;                                 ///< direction of the rise, rad
  int steps = 3;
  double rise = 0.05;                               ///< height of each step, m
  double run = 0.3;                                 ///< depth of each tread, m
  double width = 1.0;                               ///< m
  double friction = 1.0;

  template <class V>
  static void fields(V&& v) {
    using S = TerrainStairs;
    v(&S::start, {"start", "m", "finite", "middle of the first step's front edge, at its foot, in W"});
    v(&S::yaw, {"yaw", "rad", "finite", "direction of the rise, about +z"});
    v(&S::steps, {"steps", "", "[1, 1000]", "number of steps"});
    v(&S::rise, {"rise", "m", "> 0", "height of each step"});
    v(&S::run, {"run", "m", "> 0", "depth of each tread"});
    v(&S::width, {"width", "m", "> 0", "across the rise"});
    v(&S::friction, {"friction", "", ">= 0", "Coulomb friction"});
  }
};

/// Square stones on a grid with gaps between them (the gaps go down to what is below: the
/// plane, or nothing).
struct TerrainSteppingStones {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< centre of the field at the stones' foot, W
  double yaw = 0.0;
  double length = 2.0;   ///< extent of the field along its x, m
  double width = 2.0;    ///< along its y, m
  double stone = 0.2;    ///< side of each stone, m
  double gap = 0.1;      ///< between neighbouring stones, m
  double height = 0.1;   ///< of each stone, m
  double friction = 1.0;

  template <class V>
  static void fields(V&& v) {
    using S = TerrainSteppingStones;
    v(&S::position, {"position", "m", "finite", "centre of the field at the stones' foot in W"});
    v(&S::yaw, {"yaw", "rad", "finite", "rotation about +z"});
    v(&S::length, {"length", "m", "> 0", "extent of the field along its x"});
    v(&S::width, {"width", "m", "> 0", "extent along its y"});
    v(&S::stone, {"stone", "m", "> 0", "side of each square stone"});
    v(&S::gap, {"gap", "m", ">= 0", "between neighbouring stones"});
    v(&S::height, {"height", "m", "> 0", "of each stone"});
    v(&S::friction, {"friction", "", ">= 0", "Coulomb friction"});
  }
  void check_relations(const std::string& prefix) const;
};

/// Random rough ground: smooth value noise of the given wavelength, scaled so that its largest
/// deviation from the mean level position.z + amplitude is exactly `amplitude` (the lowest
/// point then lies near position.z); within `border` of the patch's edge it blends down to
/// position.z. Sampled every `resolution` metres into a height grid.
struct TerrainRough {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< centre of the patch at its base level, W
  double yaw = 0.0;
  double length = 2.0;       ///< along its x, m
  double width = 2.0;        ///< along its y, m
  double amplitude = 0.02;   ///< m
  double wavelength = 0.3;   ///< spacing of the noise lattice, m
  std::uint64_t seed = 0;
  double resolution = 0.02;  ///< grid spacing, m
  double border = 0.0;       ///< blend to the base level at the edges, m
  double friction = 1.0;

  template <class V>
  static void fields(V&& v) {
    using S = TerrainRough;
    v(&S::position, {"position", "m", "finite", "centre of the patch at its base level in W"});
    v(&S::yaw, {"yaw", "rad", "finite", "rotation about +z"});
    v(&S::length, {"length", "m", "> 0", "extent along its x"});
    v(&S::width, {"width", "m", "> 0", "extent along its y"});
    v(&S::amplitude, {"amplitude", "m", "> 0", "largest deviation from the mean level"});
    v(&S::wavelength, {"wavelength", "m", "> 0", "spacing of the noise lattice"});
    v(&S::seed, {"seed", "", ">= 0", "seed of the noise"});
    v(&S::resolution, {"resolution", "m", "> 0", "spacing of the height grid"});
    v(&S::border, {"border", "m", ">= 0", "width of the blend to the base level at the edges"});
    v(&S::friction, {"friction", "", ">= 0", "Coulomb friction"});
  }
  void check_relations(const std::string& prefix) const;
};

/// A height grid of rows x cols samples `spacing` apart, centred on `position`: sample (i, j)
/// (row i along the grid's y, column j along its x) stands at height position.z + scale *
/// heights[i * cols + j]. Between samples the surface is two triangles per cell, split along
/// the diagonal from (i, j + 1) to (i + 1, j).
struct TerrainHeightfield {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< centre of the grid at its zero level, W
  double yaw = 0.0;
  int rows = 2, cols = 2;
  double spacing = 0.05;  ///< m
  double scale = 1.0;     ///< m per unit of `heights`
  Eigen::VectorXd heights = Eigen::VectorXd::Zero(4);  ///< rows * cols, row-major
  double friction = 1.0;

  template <class V>
  static void fields(V&& v) {
    using S = TerrainHeightfield;
    v(&S::position, {"position", "m", "finite", "centre of the grid at its zero level in W"});
    v(&S::yaw, {"yaw", "rad", "finite", "rotation about +z"});
    v(&S::rows, {"rows", "", ">= 2", "samples along the grid's y"});
    v(&S::cols, {"cols", "", ">= 2", "samples along the grid's x"});
    v(&S::spacing, {"spacing", "m", "> 0", "between neighbouring samples"});
    v(&S::scale, {"scale", "m", "> 0", "metres per unit of heights"});
    v(&S::heights, {"heights", "", "finite", "rows * cols samples, row-major (row i along y)"});
    v(&S::friction, {"friction", "", ">= 0", "Coulomb friction"});
  }
  void check_relations(const std::string& prefix) const;
};

struct Terrain {
  bool plane = true;  ///< the plane z = 0 (friction sim.ground_friction)
  std::vector<TerrainBox> boxes;
  std::vector<TerrainSlope> slopes;
  std::vector<TerrainStairs> stairs;
  std::vector<TerrainSteppingStones> stepping_stones;
  std::vector<TerrainRough> rough;
  std::vector<TerrainHeightfield> heightfields;

  template <class V>
  static void fields(V&& v) {
    using S = Terrain;
    v(&S::plane, {"plane", "", "any", "the plane z = 0 (friction: sim.ground_friction)"});
    v(&S::boxes, {"boxes", "", "any", "steps, platforms, walls (TerrainBox list)"});
    v(&S::slopes, {"slopes", "", "any", "ramps (TerrainSlope list)"});
    v(&S::stairs, {"stairs", "", "any", "flights of steps (TerrainStairs list)"});
    v(&S::stepping_stones, {"stepping_stones", "", "any", "stones with gaps (TerrainSteppingStones list)"});
    v(&S::rough, {"rough", "", "any", "random rough patches (TerrainRough list)"});
    v(&S::heightfields, {"heightfields", "", "any", "height grids (TerrainHeightfield list)"});
  }
  /// The plane alone (the default world).
  bool flat() const;
  /// Throws ModelError naming prefix + the first field out of range or relation broken.
  void validate(const std::string& prefix = "terrain.") const;
};

// ---- The surface as primitives (what the simulation builds and the map reads) ----

/// A solid standing on the frame's z = 0 plane: a box of size (x, y, z) centred on the frame's
/// z axis, or a wedge of run size.x, width size.y and rise size.z, its top rising along +x
/// from the lower edge at x = -size.x / 2 to the vertical face at x = +size.x / 2.
struct TerrainSolid {
  enum class Shape { Box, Wedge };
  Shape shape = Shape::Box;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< frame in W (a yaw and a translation)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double friction = 1.0;
  int element = -1;  ///< index into TerrainGeometry::names
};

/// A height grid (see TerrainHeightfield), heights in metres above the frame's z = 0.
struct TerrainGrid {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< grid centre in W (a yaw and a translation)
  int rows = 0, cols = 0;
  double spacing = 0.0;
  std::vector<double> heights;  ///< rows * cols, row-major, m
  double lowest = 0.0, highest = 0.0;
  double friction = 1.0;
  int element = -1;
};

struct TerrainGeometry {
  bool plane = true;
  std::vector<TerrainSolid> solids;
  std::vector<TerrainGrid> grids;
  std::vector<std::string> names;  ///< per element: "boxes[0]", "rough[1]", ...
};

/// The primitives of a validated terrain (validates it first; throws ModelError).
TerrainGeometry build_geometry(const Terrain& terrain);

}  // namespace spidar
