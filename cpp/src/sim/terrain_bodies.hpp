// The terrain's static Bullet bodies (private to src/sim/): one shape per primitive of
// build_geometry (boxes and wedges as convex hulls without collision margin, so their faces
// are where the map puts them; grids as btHeightfieldTerrainShape over the geometry's own
// height array), made once per Simulation, and the collision objects added to every fresh world.
#pragma once

#include <btBulletDynamicsCommon.h>

#include <memory>
#include <vector>

#include "spidar/terrain/terrain_map.hpp"

namespace spidar {

struct TerrainBodies {
  explicit TerrainBodies(const Terrain& terrain);
  TerrainBodies(const TerrainBodies&) = delete;
  TerrainBodies& operator=(const TerrainBodies&) = delete;

  TerrainMap map;  // owns the geometry the heightfield shapes read
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<btTransform> poses;
  std::vector<double> friction;
  std::vector<std::unique_ptr<btCollisionObject>> objects;  // of the current world

  /// Static objects of every primitive, added to `world` (after the plane, before the robot).
  void add_to(btCollisionWorld& world);
  void remove_from(btCollisionWorld& world);
};

}  // namespace spidar
