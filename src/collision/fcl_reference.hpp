#pragma once
/// \file
/// The FCL reference path (World::*_fcl): FCL geometry for every obstacle in
/// an FCL DynamicAABBTree broad-phase manager, queried with a sphere (point)
/// or capsule (segment). Models the same sets as the fast path:
/// fcl::Sphered / fcl::Boxd (3D), fcl::Cylinderd / tall fcl::Boxd (2D
/// prisms, +-tall_half in z, queries at z = 0), polygons as the union of
/// convex triangular prisms (fcl::Convexd) from an ear-clipping
/// triangulation, so points deep inside a polygon are detected (a surface
/// mesh would miss them). A heightmap is one fcl::BVHModel<OBBRSS> of its
/// closed boundary mesh; FCL's mesh test reports contact with triangles
/// only, so a query that touches no triangle is then classified by a probe:
/// a thin FCL capsule from its first point straight up past the highest
/// depth hits the mesh iff that point is inside (the surface is a graph over
/// the footprint).
///
/// World builds this lazily, on the first *_fcl query after an add() or
/// remove() (under its lock). This header does not include FCL (pimpl).
/// Private to src/collision.
#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <sbmpc/collision/world.hpp>
#include <vector>

namespace sbmpc::collision::detail {

class FclReference {
 public:
  /// \param dimension 2 or 3; \param vehicle_radius as World's.
  FclReference(int dimension, double vehicle_radius);
  ~FclReference();
  FclReference(const FclReference&) = delete;
  FclReference& operator=(const FclReference&) = delete;

  /// Builds and registers the FCL objects of obstacle `id` (`ring`: a
  /// polygon's cleaned counter-clockwise vertices; `terrain_base` /
  /// `terrain_top`: a heightmap's resolved base and highest depth) and
  /// returns how many FCL collision objects that made.
  /// \throws std::runtime_error if a polygon cannot be triangulated.
  std::size_t add(std::size_t id, const Obstacle& shape, const std::vector<Eigen::Vector2d>& ring,
                  double terrain_base, double terrain_top);
  /// True if add(id, ...) was called and remove(id) was not.
  [[nodiscard]] bool has(std::size_t id) const;
  /// Unregisters and frees the objects of `id` (no-op if there are none).
  void remove(std::size_t id);
  /// Prepares the manager for queries after add() / remove().
  void setup();
  /// Is the vehicle sphere free at a (a == b) / along a -> b? Thread-safe
  /// between setup() calls.
  [[nodiscard]] bool free(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sbmpc::collision::detail
