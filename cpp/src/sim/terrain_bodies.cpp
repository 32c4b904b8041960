// The terrain's static bodies (terrain_bodies.hpp).
#include "terrain_bodies.hpp"

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>

#include "multibody.hpp"

namespace spidar {

TerrainBodies::TerrainBodies(const Terrain& terrain) : map(terrain) {
  const TerrainGeometry& g = map.geometry();
  for (const TerrainSolid& s : g.solids) {
    const btTransform X = to_bt(s.pose);
    const Eigen::Vector3d h = 0.5 * s.size;
    if (s.shape == TerrainSolid::Shape::Box) {
      // A hull of its corners, not a btBoxShape: Bullet's sphere-box contact of a resting foot
      // comes and goes from step to step (a foot standing on a box carried nothing one step in
      // thirty and twice its load the next); the hulls' contacts persist, as on the plane.
      auto hull = std::make_unique<btConvexHullShape>();
      for (double x : {-h.x(), h.x()})
        for (double y : {-h.y(), h.y()})
          for (double z : {0.0, s.size.z()}) hull->addPoint(btVector3(x, y, z), false);
      hull->recalcLocalAabb();
      hull->setMargin(0.0);  // sharp edges, faces exactly where the map puts them
      shapes.push_back(std::move(hull));
      poses.push_back(X);
    } else {
      // The wedge: lower edge at x = -run/2, vertical face at x = +run/2.
      auto hull = std::make_unique<btConvexHullShape>();
      for (double y : {-h.y(), h.y()}) {
        hull->addPoint(btVector3(-h.x(), y, 0.0), false);
        hull->addPoint(btVector3(h.x(), y, 0.0), false);
        hull->addPoint(btVector3(h.x(), y, s.size.z()), false);
      }
      hull->recalcLocalAabb();
      hull->setMargin(0.0);
      shapes.push_back(std::move(hull));
      poses.push_back(X);
    }
    friction.push_back(s.friction);
  }
  for (const TerrainGrid& grid : g.grids) {
    // Bullet centres the grid on the middle of its height range.
    auto field = std::make_unique<btHeightfieldTerrainShape>(grid.cols, grid.rows, grid.heights.data(), grid.lowest,
                                                             grid.highest, 2, false);
    field->setLocalScaling(btVector3(grid.spacing, grid.spacing, 1.0));
    shapes.push_back(std::move(field));
    poses.push_back(to_bt(grid.pose) *
                    btTransform(btQuaternion::getIdentity(), btVector3(0, 0, 0.5 * (grid.lowest + grid.highest))));
    friction.push_back(grid.friction);
  }
}

void TerrainBodies::add_to(btCollisionWorld& world) {
  objects.clear();
  for (size_t k = 0; k < shapes.size(); ++k) {
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shapes[k].get());
    obj->setWorldTransform(poses[k]);
    obj->setFriction(friction[k]);
    obj->setRestitution(0.0);
    world.addCollisionObject(obj.get(), btBroadphaseProxy::StaticFilter,
                             btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    objects.push_back(std::move(obj));
  }
}

void TerrainBodies::remove_from(btCollisionWorld& world) {
  for (auto& obj : objects) world.removeCollisionObject(obj.get());
  objects.clear();
}

}  // namespace spidar
