// The terrain as a planner knows it: the height and normal of the top surface at a point.
//
// Contract
// - Built from a Terrain (validated; ModelError otherwise) through the same primitives the
//   simulation builds its static bodies from (build_geometry), so a vertical ray at (x, y) in
//   the simulated world first meets the surface at height(x, y) with normal normal(x, y).
// - The top surface is the highest of the plane (z = 0, when present) and every element whose
//   footprint holds (x, y): a box's top face, a wedge's slope, a grid's triangle (the split of
//   TerrainHeightfield). On a footprint's edge the higher side wins.
// - Where nothing lies under (x, y) (no plane, outside every element) the sample is not
//   found: height -inf and normal +z.
// - Queries are const and allocation-free; the cost grows with the number of elements.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>

#include "spidar/terrain/terrain.hpp"

namespace spidar {

struct TerrainSample {
  bool found = false;
  double height = -std::numeric_limits<double>::infinity();  ///< m, W
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();         ///< unit, W
  int element = -1;  ///< TerrainGeometry::names index (-1: the plane or nothing)
};

class TerrainMap {
 public:
  TerrainMap() : TerrainMap(Terrain()) {}
  explicit TerrainMap(const Terrain& terrain);

  const Terrain& terrain() const { return terrain_; }
  const TerrainGeometry& geometry() const { return geometry_; }
  /// The plane alone.
  bool flat() const { return flat_; }

  TerrainSample sample(double x, double y) const;
  double height(double x, double y) const { return sample(x, y).height; }
  Eigen::Vector3d normal(double x, double y) const { return sample(x, y).normal; }
  /// The height of the lowest point of a sphere of `radius` resting on the surface at (x, y):
  /// its centre radius / n_z above the surface plane under it, its lowest point radius below
  /// the centre (-inf where nothing is).
  double resting_height(double x, double y, double radius) const {
    const TerrainSample s = sample(x, y);
    return s.height + radius / s.normal.z() - radius;
  }
  /// The element's name at (x, y) ("boxes[0]", "plane", "" where nothing is).
  std::string element_at(double x, double y) const;

 private:
  Terrain terrain_;
  TerrainGeometry geometry_;
  bool flat_ = true;
};

}  // namespace spidar
