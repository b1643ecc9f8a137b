/// \file
/// World: the obstacle registry, validated at add(), and the fast path (the
/// uniform grid of broad_phase.hpp with the closed-form kernels of
/// <sbmpc/collision/distance.hpp> and the terrain cells of heightmap.hpp as
/// narrow phase, composed in scene.hpp). The FCL reference path
/// (fcl_reference.hpp) is answered in world_fcl.cpp.
///
/// Fast path, per shape (all exact, comparing squared distances with r^2,
/// r = vehicle radius, "<=" so touching is a collision; sec. 3.3 of the
/// dissertation: the vehicle sphere swept between two integration states):
///  - sphere / circle: point-point and point-segment distance;
///  - yawed box / rectangle: the query is moved into the box frame, then
///    point-AABB distance, or the segment-AABB distance found by minimising
///    the convex piecewise-quadratic d^2(t) over its (<= 2D+1) pieces;
///  - polygon (2D): crossing-number point-in-polygon plus point-edge /
///    segment-edge distances (a segment that starts outside and comes
///    within r of no edge stays outside);
///  - polygon prism (3D): point distance = sqrt(d_xy^2 + d_z^2) (exact for
///    a product set); segment: exact too, by the slab clip plus segment ends
///    and prism edges (distance::prism_segment_within);
///  - heightmap (3D): one grid item per heightmap cell, the exact
///    segment-vs-column test plus, for r > 0, the distances to the cell's
///    top triangles, outer skirts and bottom square (heightmap.hpp).
///
/// Laziness: the grid is rebuilt by the first query after add()/remove();
/// the FCL objects (including the polygon triangulation and the terrain BVH)
/// and the FCL manager are built (and removed obstacles' objects dropped)
/// only by the first *_fcl query after a change. Both happen under their own lock with double-checked flags, so
/// concurrent const queries are safe. Fast-path queries never touch FCL.
#include <sbmpc/collision/world.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <sbmpc/collision/distance.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "field_error.hpp"
#include "polygon.hpp"
#include "world_impl.hpp"
namespace sbmpc::collision {

using detail::inf;
using detail::overloaded;
using detail::V2;
using detail::V3;

World::World(int dimension, double vehicle_radius) : impl_(std::make_unique<Impl>()) {
  if (dimension != 2 && dimension != 3)
    throw std::invalid_argument("sbmpc::collision::World: dimension must be 2 or 3");
  if (!(vehicle_radius >= 0.0) || !std::isfinite(vehicle_radius))
    throw std::invalid_argument("sbmpc::collision::World: vehicle_radius must be finite and >= 0");
  impl_->dim = dimension;
  impl_->r = vehicle_radius;
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

namespace {
/// The first `dim` coordinates of an obstacle's inflated AABB lie within +-max_coordinate.
void require_extent(const Eigen::AlignedBox3d& b, int dim, const char* field) {
  constexpr double limit = detail::UniformGrid<3>::max_coordinate;
  for (int i = 0; i < dim; ++i)
    if (!(b.min()[i] >= -limit && b.max()[i] <= limit))
      detail::fail(field, "the obstacle's extent (with the vehicle radius) reaches beyond +-" +
                              detail::num_text(limit) + " (coordinates too large)");
}
}  // namespace

std::size_t World::add(const Obstacle& obstacle) {
  using detail::fail;
  using detail::num_text;
  using detail::require_finite;
  using detail::require_finite_entries;
  if (const auto* terrain = std::get_if<Heightmap>(&obstacle)) return add(*terrain);
  Impl& m = *impl_;
  detail::Entry e;
  e.shape = obstacle;
  const double r = m.r;
  std::visit(overloaded{
                 [&](const Sphere& s) {
                   require_finite_entries(s.center, "center");
                   require_finite(s.radius, "radius");
                   if (s.radius < 0.0) fail("radius", "must be >= 0, got " + num_text(s.radius));
                   const V3 ext = V3::Constant(s.radius + r);
                   e.bounds = Eigen::AlignedBox3d(s.center - ext, s.center + ext);
                 },
                 [&](const Box& b) {
                   require_finite_entries(b.center, "center");
                   for (int i = 0; i < 3; ++i) {
                     const std::string field = detail::index_field("size", static_cast<std::size_t>(i));
                     require_finite(b.size[i], field);
                     if (b.size[i] < 0.0) fail(field, "must be >= 0, got " + num_text(b.size[i]));
                   }
                   require_finite(b.yaw, "yaw");
                   const V3 h = 0.5 * b.size;
                   const double cs = std::abs(std::cos(b.yaw));
                   const double sn = std::abs(std::sin(b.yaw));
                   const V3 ext(cs * h.x() + sn * h.y() + r, sn * h.x() + cs * h.y() + r, h.z() + r);
                   e.bounds = Eigen::AlignedBox3d(b.center - ext, b.center + ext);
                 },
                 [&](const Polygon& p) {
                   e.ring = detail::clean_polygon(p);
                   if (m.dim == 3) {  // a 2D world ignores the z range
                     require_finite(p.z_min, "z_range[0]");
                     require_finite(p.z_max, "z_range[1]");
                     if (p.z_min > p.z_max)
                       fail("z_range", "min greater than max (" + num_text(p.z_min) + " > " + num_text(p.z_max) + ")");
                   }
                   V3 lo(inf, inf, p.z_min);
                   V3 hi(-inf, -inf, p.z_max);
                   for (const V2& q : e.ring) {
                     lo.head<2>() = lo.head<2>().cwiseMin(q);
                     hi.head<2>() = hi.head<2>().cwiseMax(q);
                   }
                   e.bounds = Eigen::AlignedBox3d((lo.array() - r).matrix(), (hi.array() + r).matrix());
                 },
                 [](const Heightmap&) {},  // forwarded to add(const Heightmap&) above
             },
             obstacle);
  // Finite numbers whose extent is not, or nearly not (a radius of 1e308 around 1e308): the
  // broad phase's arithmetic would overflow (UBSan in fuzz_scenario: tests/data/fuzz/scenario/*_extent_*).
  const char* extent_field = std::holds_alternative<Sphere>(obstacle) ? "radius"
                             : std::holds_alternative<Box>(obstacle)  ? "size"
                                                                      : "vertices";
  require_extent(e.bounds, m.dim, extent_field);
  if (m.dim == 2) {
    e.bounds.min().z() = -inf;
    e.bounds.max().z() = inf;
  }
  return m.add_entry(std::move(e));
}

std::size_t World::add(const Heightmap& terrain) {
  Impl& m = *impl_;
  if (m.dim != 3) detail::fail("type", "heightmap needs a 3-D world");
  const detail::TerrainShape g = detail::check_heightmap(terrain);
  detail::Entry e;
  e.shape = terrain;
  e.terrain_base = terrain.base.value_or(g.z_min - 1.0);
  e.terrain_top = g.z_max;
  const double r = m.r;
  const V3 lo(terrain.origin.x() - r, terrain.origin.y() - r, e.terrain_base - r);
  const V3 hi(terrain.origin.x() + static_cast<double>(g.cols - 1) * terrain.cell + r,
              terrain.origin.y() + static_cast<double>(g.rows - 1) * terrain.cell + r, g.z_max + r);
  e.bounds = Eigen::AlignedBox3d(lo, hi);
  require_extent(e.bounds, 3, "cell");
  return m.add_entry(std::move(e));
}

void World::remove(std::size_t id) {
  Impl& m = *impl_;
  (void)m.entry(id);  // throws if absent
  detail::Entry& e = m.entries[id];  // its FCL objects go at the next *_fcl query (world_fcl.cpp)
  e.ring.clear();
  e.shape = Sphere{};  // frees a polygon's vertices or a heightmap's depths
  e.alive = false;
  --m.live;
  m.dirty.store(true, std::memory_order_release);
  m.fcl_dirty.store(true, std::memory_order_release);
}

std::size_t World::size() const { return impl_->live; }
bool World::contains(std::size_t id) const { return id < impl_->entries.size() && impl_->entries[id].alive; }
const Obstacle& World::obstacle(std::size_t id) const { return impl_->entry(id).shape; }
const Heightmap* World::heightmap(std::size_t id) const { return impl_->entry(id).terrain(); }
Eigen::AlignedBox3d World::bounds(std::size_t id) const { return impl_->entry(id).bounds; }
int World::dimension() const { return impl_->dim; }
double World::vehicle_radius() const { return impl_->r; }
std::size_t World::fcl_objects_built() const { return impl_->fcl_built.load(std::memory_order_relaxed); }

bool World::point_free(const Eigen::Vector2d& p) const {
  const Impl& m = *impl_;
  m.ensure_built();
  if (m.dim == 2) return m.scene2.point_free(p);
  return m.scene3.point_free(V3(p.x(), p.y(), 0.0));
}

bool World::point_free(const Eigen::Vector3d& p) const {
  const Impl& m = *impl_;
  m.ensure_built();
  if (m.dim == 2) return m.scene2.point_free(p.head<2>());
  return m.scene3.point_free(p);
}

bool World::segment_free(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const Impl& m = *impl_;
  m.ensure_built();
  if (m.dim == 2) return m.scene2.segment_free(a, b);
  return m.scene3.segment_free(V3(a.x(), a.y(), 0.0), V3(b.x(), b.y(), 0.0));
}

bool World::segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const Impl& m = *impl_;
  m.ensure_built();
  if (m.dim == 2) return m.scene2.segment_free(a.head<2>(), b.head<2>());
  return m.scene3.segment_free(a, b);
}

bool World::path_free(std::span<const Eigen::Vector2d> points) const {
  if (points.size() == 1) return point_free(points[0]);
  const Impl& m = *impl_;
  m.ensure_built();
  if (m.dim == 2) return m.scene2.path_free(points.data(), points.size());
  for (std::size_t k = 1; k < points.size(); ++k)  // a 2D query in a 3D world: the plane z = 0
    if (!segment_free(points[k - 1], points[k])) return false;
  return true;
}

bool World::path_free(std::span<const Eigen::Vector3d> points) const {
  if (points.size() == 1) return point_free(points[0]);
  const Impl& m = *impl_;
  m.ensure_built();
  if (m.dim == 3) return m.scene3.path_free(points.data(), points.size());
  for (std::size_t k = 1; k < points.size(); ++k)  // a 3D query in a 2D world: (x, y) only
    if (!segment_free(points[k - 1], points[k])) return false;
  return true;
}

}  // namespace sbmpc::collision
