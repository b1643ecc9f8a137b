/// \file
/// World: composes the fast path (the uniform grid of broad_phase.hpp with
/// the closed-form kernels of <sbmpc/collision/distance.hpp> and the terrain
/// cells of heightmap.hpp as narrow phase) and the FCL reference path
/// (fcl_reference.hpp), and validates obstacles at add().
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
/// and the FCL manager are built only by the first *_fcl query after a
/// change. Both happen under their own lock with double-checked flags, so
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

#include "broad_phase.hpp"
#include "fcl_reference.hpp"
#include "field_error.hpp"
#include "heightmap.hpp"
#include "polygon.hpp"

namespace sbmpc::collision {

namespace {

template <int D>
using V = Eigen::Matrix<double, D, 1>;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

constexpr double inf = std::numeric_limits<double>::infinity();

template <class... F>
struct overloaded : F... {
  using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;

/// One obstacle in the registry, with everything derived from it at add().
struct Entry {
  Obstacle shape;             ///< as added (a Heightmap alternative for terrain)
  double terrain_base = 0.0;  ///< heightmaps: the resolved base
  double terrain_top = 0.0;   ///< heightmaps: the highest depth
  bool alive = false;
  Eigen::AlignedBox3d bounds;  ///< inflated by the vehicle radius
  std::vector<V2> ring;        ///< polygons: cleaned counter-clockwise vertices

  /// The terrain, or nullptr if this entry is another kind of obstacle.
  [[nodiscard]] const Heightmap* terrain() const { return std::get_if<Heightmap>(&shape); }

  // Eigen's fixed-size members do not declare their moves noexcept; they cannot throw.
  Entry() = default;
  Entry(const Entry&) = default;
  Entry& operator=(const Entry&) = default;
  Entry(Entry&&) noexcept = default;
  Entry& operator=(Entry&&) noexcept = default;
  ~Entry() = default;
};
// World::add appends to a vector of these: moved, not copied, when it grows
// (a copy per entry per growth was a tenth of loading 200 000 spheres).
static_assert(std::is_nothrow_move_constructible_v<Entry>);

constexpr std::uint32_t kind_shift = 30;
constexpr std::uint32_t index_mask = (1u << kind_shift) - 1u;
enum Kind : std::uint32_t { kind_circle = 0, kind_box = 1, kind_polygon = 2, kind_terrain = 3 };

/// The compiled obstacle set of dimension D, its narrow phase and its grid.
template <int D>
struct Scene {
  struct Circle {
    V<D> c;
    double rr;  ///< (radius + vehicle radius)^2
  };
  struct Rect {
    V<D> c;
    V<D> h;  ///< half extents
    double cs, sn;
  };
  struct Poly {
    std::uint32_t first, count;
    double z0, z1;
    V<D> lo, hi;  ///< inflated AABB
    std::uint32_t chunk_first = 0, chunk_count = 0;  ///< large polygons: boxes of chunk_edges edges
  };
  /// The x-y box of a run of chunk_edges consecutive edges (edge i joins
  /// vertices i - 1 and i, as in distance.hpp's loops), grown by a margin far
  /// above rounding, so that skipping a chunk whose box is beyond reach never
  /// skips an edge the exact kernel would count: large polygons' queries test
  /// n / chunk_edges boxes and the edges of the chunks near the query instead
  /// of all n edges, with the same answers as the kernels of distance.hpp.
  struct Chunk {
    double x0, y0, x1, y1;
  };
  static constexpr std::uint32_t chunk_edges = 32;
  static constexpr std::uint32_t chunked_from = 128;  ///< polygons with more vertices are chunked

  std::vector<Circle> circles;
  std::vector<Rect> boxes;
  std::vector<Poly> polys;
  std::vector<V2> verts;
  std::vector<Chunk> chunks;
  detail::TerrainCells terrain;  ///< 3D only
  double r = 0.0;
  double r2 = 0.0;
  detail::UniformGrid<D> grid;

  [[nodiscard]] V<D> to_box(const Rect& b, const V<D>& p) const {
    V<D> q = p - b.c;
    const double x = b.cs * q[0] + b.sn * q[1];
    const double y = -b.sn * q[0] + b.cs * q[1];
    q[0] = x;
    q[1] = y;
    return q;
  }

  // ---- chunked polygon kernels (same answers as distance.hpp's, see Chunk) ----
  [[nodiscard]] std::pair<std::uint32_t, std::uint32_t> chunk_edges_of(const Poly& g, std::uint32_t c) const {
    return {c * chunk_edges, std::min(g.count, (c + 1) * chunk_edges)};
  }
  [[nodiscard]] static double box_gap2(const Chunk& b, double x0, double y0, double x1, double y1) {
    const double dx = std::max({b.x0 - x1, x0 - b.x1, 0.0});
    const double dy = std::max({b.y0 - y1, y0 - b.y1, 0.0});
    return dx * dx + dy * dy;
  }
  /// distance::point_in_polygon over the chunks whose edges can cross p's +x ray.
  [[nodiscard]] bool chunked_inside(const Poly& g, const V2& p) const {
    const V2* v = &verts[g.first];
    bool inside = false;
    for (std::uint32_t c = 0; c < g.chunk_count; ++c) {
      const Chunk& b = chunks[g.chunk_first + c];
      if (p.y() < b.y0 || p.y() >= b.y1 || b.x1 < p.x()) continue;
      const auto [i0, i1] = chunk_edges_of(g, c);
      for (std::uint32_t i = i0; i < i1; ++i) {
        const V2& a = v[i];
        const V2& e = v[i == 0 ? g.count - 1 : i - 1];
        if ((a.y() > p.y()) != (e.y() > p.y()) && p.x() < (e.x() - a.x()) * (p.y() - a.y()) / (e.y() - a.y()) + a.x())
          inside = !inside;
      }
    }
    return inside;
  }
  /// distance::polygon_point_within.
  [[nodiscard]] bool chunked_point_within(const Poly& g, const V2& p, double rr) const {
    if (chunked_inside(g, p)) return true;
    const V2* v = &verts[g.first];
    for (std::uint32_t c = 0; c < g.chunk_count; ++c) {
      if (box_gap2(chunks[g.chunk_first + c], p.x(), p.y(), p.x(), p.y()) > rr) continue;
      const auto [i0, i1] = chunk_edges_of(g, c);
      for (std::uint32_t i = i0; i < i1; ++i)
        if (distance::point_segment_dist2<2>(p, v[i == 0 ? g.count - 1 : i - 1], v[i]) <= rr) return true;
    }
    return false;
  }
  /// distance::polygon_segment_within.
  [[nodiscard]] bool chunked_segment_within(const Poly& g, const V2& a, const V2& b, double rr) const {
    if (chunked_inside(g, a)) return true;
    const V2* v = &verts[g.first];
    const double x0 = std::min(a.x(), b.x()), x1 = std::max(a.x(), b.x());
    const double y0 = std::min(a.y(), b.y()), y1 = std::max(a.y(), b.y());
    for (std::uint32_t c = 0; c < g.chunk_count; ++c) {
      if (box_gap2(chunks[g.chunk_first + c], x0, y0, x1, y1) > rr) continue;
      const auto [i0, i1] = chunk_edges_of(g, c);
      for (std::uint32_t i = i0; i < i1; ++i)
        if (distance::segment_segment_dist2_2d(a, b, v[i == 0 ? g.count - 1 : i - 1], v[i]) <= rr) return true;
    }
    return false;
  }
  /// distance::prism_point_dist2 <= rr.
  [[nodiscard]] bool chunked_prism_point_within_dist(const Poly& g, const V3& p, double rr) const {
    const double dz = std::max({g.z0 - p.z(), p.z() - g.z1, 0.0});
    if (chunked_inside(g, p.head<2>())) return dz * dz <= rr;
    const V2* v = &verts[g.first];
    const V2 q = p.head<2>();
    double best = std::numeric_limits<double>::infinity();
    for (std::uint32_t c = 0; c < g.chunk_count; ++c) {
      if (box_gap2(chunks[g.chunk_first + c], q.x(), q.y(), q.x(), q.y()) > best) continue;
      const auto [i0, i1] = chunk_edges_of(g, c);
      for (std::uint32_t i = i0; i < i1; ++i)
        best = std::min(best, distance::point_segment_dist2<2>(q, v[i == 0 ? g.count - 1 : i - 1], v[i]));
    }
    return best + dz * dz <= rr;
  }
  /// distance::prism_point_within.
  [[nodiscard]] bool chunked_prism_point(const Poly& g, const V3& p) const {
    const double dz = std::max({g.z0 - p.z(), p.z() - g.z1, 0.0});
    const double rest = r2 - dz * dz;
    if (rest < 0.0) return false;
    return chunked_point_within(g, p.head<2>(), rest);
  }
  /// distance::prism_segment_within.
  [[nodiscard]] bool chunked_prism_segment(const Poly& g, const V3& a, const V3& b) const {
    namespace dist = distance;
    const double z0 = g.z0, z1 = g.z1;
    if (std::min(a.z(), b.z()) - z1 > r || z0 - std::max(a.z(), b.z()) > r) return false;
    const V2 a2 = a.head<2>();
    const V2 b2 = b.head<2>();
    if (!chunked_segment_within(g, a2, b2, r2)) return false;
    const V3 d = b - a;
    double t0 = 0.0;
    double t1 = 1.0;
    if (d.z() == 0.0) {
      if (a.z() < z0 || a.z() > z1) t0 = 2.0;  // empty
    } else {
      double ta = (z0 - a.z()) / d.z();
      double tb = (z1 - a.z()) / d.z();
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (t0 <= t1) {
      const V2 p0 = a2 + t0 * d.head<2>();
      const V2 p1 = a2 + t1 * d.head<2>();
      if (chunked_segment_within(g, p0, p1, 0.0)) return true;
    }
    if (r2 <= 0.0) return false;
    if (chunked_prism_point_within_dist(g, a, r2) || chunked_prism_point_within_dist(g, b, r2)) return true;
    const V2* v = &verts[g.first];
    const double x0 = std::min(a.x(), b.x()), x1 = std::max(a.x(), b.x());
    const double y0 = std::min(a.y(), b.y()), y1 = std::max(a.y(), b.y());
    const double gz = std::max({z0 - std::max(a.z(), b.z()), std::min(a.z(), b.z()) - z1, 0.0});
    for (std::uint32_t c = 0; c < g.chunk_count; ++c) {
      if (box_gap2(chunks[g.chunk_first + c], x0, y0, x1, y1) + gz * gz > r2) continue;
      const auto [i0, i1] = chunk_edges_of(g, c);
      for (std::uint32_t i = i0; i < i1; ++i) {
        const V2& vj = v[i == 0 ? g.count - 1 : i - 1];
        const V3 lo_j(vj.x(), vj.y(), z0);
        const V3 lo_i(v[i].x(), v[i].y(), z0);
        const V3 hi_j(vj.x(), vj.y(), z1);
        const V3 hi_i(v[i].x(), v[i].y(), z1);
        if (dist::segment_segment_dist2_3d(a, b, lo_j, lo_i) <= r2) return true;
        if (dist::segment_segment_dist2_3d(a, b, hi_j, hi_i) <= r2) return true;
        if (dist::segment_segment_dist2_3d(a, b, lo_i, hi_i) <= r2) return true;
      }
    }
    return false;
  }

  [[nodiscard]] bool hit_point(std::uint32_t item, const V<D>& p) const {
    namespace dist = distance;
    const std::uint32_t k = item & index_mask;
    switch (item >> kind_shift) {
      case kind_circle:
        return (p - circles[k].c).squaredNorm() <= circles[k].rr;
      case kind_box:
        return dist::point_aabb_dist2<D>(to_box(boxes[k], p), boxes[k].h) <= r2;
      case kind_polygon: {
        const Poly& g = polys[k];
        for (int i = 0; i < D; ++i)
          if (p[i] < g.lo[i] || p[i] > g.hi[i]) return false;
        if (g.chunk_count != 0) {
          if constexpr (D == 2)
            return chunked_point_within(g, p, r2);
          else
            return chunked_prism_point(g, p);
        }
        if constexpr (D == 2)
          return dist::polygon_point_within(&verts[g.first], g.count, p, r2);
        else
          return dist::prism_point_within(&verts[g.first], g.count, g.z0, g.z1, p, r2);
      }
      case kind_terrain:
        if constexpr (D == 3) return terrain.hit(k, p, p, r2);
        return true;
      default:
        return true;
    }
  }

  [[nodiscard]] bool hit_segment(std::uint32_t item, const V<D>& a, const V<D>& b) const {
    namespace dist = distance;
    const std::uint32_t k = item & index_mask;
    switch (item >> kind_shift) {
      case kind_circle:
        return dist::point_segment_dist2<D>(circles[k].c, a, b) <= circles[k].rr;
      case kind_box: {
        const Rect& g = boxes[k];
        return dist::segment_aabb_within<D>(to_box(g, a), to_box(g, b), g.h, r2);
      }
      case kind_polygon: {
        const Poly& g = polys[k];
        for (int i = 0; i < D; ++i)
          if (std::max(a[i], b[i]) < g.lo[i] || std::min(a[i], b[i]) > g.hi[i]) return false;
        if (g.chunk_count != 0) {
          if constexpr (D == 2)
            return chunked_segment_within(g, a, b, r2);
          else
            return chunked_prism_segment(g, a, b);
        }
        if constexpr (D == 2)
          return dist::polygon_segment_within(&verts[g.first], g.count, a, b, r2);
        else
          return dist::prism_segment_within(&verts[g.first], g.count, g.z0, g.z1, a, b, r, r2);
      }
      case kind_terrain:
        if constexpr (D == 3) return terrain.hit(k, a, b, r2);
        return true;
      default:
        return true;
    }
  }

  [[nodiscard]] bool point_free(const V<D>& p) const {
    return grid.point_free(p, [this](std::uint32_t item, const V<D>& q) { return hit_point(item, q); });
  }

  [[nodiscard]] bool segment_free(const V<D>& a, const V<D>& b) const {
    return grid.segment_free(
        a, b, [this](std::uint32_t item, const V<D>& p, const V<D>& q) { return hit_segment(item, p, q); });
  }

  void build(const std::vector<Entry>& entries, double vehicle_radius) {
    using Grid = detail::UniformGrid<D>;
    circles.clear();
    boxes.clear();
    polys.clear();
    verts.clear();
    chunks.clear();
    terrain.clear();
    r = vehicle_radius;
    r2 = r * r;
    std::vector<typename Grid::Item> aabbs;
    auto add_item = [&](std::uint32_t item, const V<D>& lo, const V<D>& hi) -> const Eigen::AlignedBox<double, D>& {
      Grid::push_inflated(aabbs, item, lo, hi, r);
      return aabbs.back().second;
    };
    for (const Entry& e : entries) {
      if (!e.alive) continue;
      std::visit(overloaded{
                     [&](const Sphere& s) {
                       const V<D> c = s.center.template head<D>();
                       const auto idx = static_cast<std::uint32_t>(circles.size());
                       circles.push_back({c, (s.radius + r) * (s.radius + r)});
                       add_item((kind_circle << kind_shift) | idx, (c.array() - s.radius).matrix(),
                                (c.array() + s.radius).matrix());
                     },
                     [&](const Box& b) {
                       const V<D> c = b.center.template head<D>();
                       const V<D> h = (0.5 * b.size).template head<D>();
                       const double cs = std::cos(b.yaw);
                       const double sn = std::sin(b.yaw);
                       const auto idx = static_cast<std::uint32_t>(boxes.size());
                       boxes.push_back({c, h, cs, sn});
                       V<D> ext = h;
                       ext[0] = std::abs(cs) * h[0] + std::abs(sn) * h[1];
                       ext[1] = std::abs(sn) * h[0] + std::abs(cs) * h[1];
                       add_item((kind_box << kind_shift) | idx, c - ext, c + ext);
                     },
                     [&](const Polygon& p) {
                       const auto idx = static_cast<std::uint32_t>(polys.size());
                       Poly g{static_cast<std::uint32_t>(verts.size()),
                              static_cast<std::uint32_t>(e.ring.size()),
                              p.z_min,
                              p.z_max,
                              V<D>::Zero(),
                              V<D>::Zero()};
                       V2 plo = V2::Constant(inf);
                       V2 phi = V2::Constant(-inf);
                       for (const V2& q : e.ring) {
                         verts.push_back(q);
                         plo = plo.cwiseMin(q);
                         phi = phi.cwiseMax(q);
                       }
                       V<D> lo_;
                       V<D> hi_;
                       lo_.template head<2>() = plo;
                       hi_.template head<2>() = phi;
                       if constexpr (D == 3) {
                         lo_[2] = p.z_min;
                         hi_[2] = p.z_max;
                       }
                       const auto& box = add_item((kind_polygon << kind_shift) | idx, lo_, hi_);
                       g.lo = box.min();
                       g.hi = box.max();
                       if (g.count > chunked_from) {
                         g.chunk_first = static_cast<std::uint32_t>(chunks.size());
                         g.chunk_count = (g.count + chunk_edges - 1) / chunk_edges;
                         const V2* v = &verts[g.first];
                         for (std::uint32_t c = 0; c < g.chunk_count; ++c) {
                           V2 clo = V2::Constant(inf), chi = V2::Constant(-inf);
                           for (std::uint32_t i = c * chunk_edges; i < std::min(g.count, (c + 1) * chunk_edges); ++i) {
                             for (const V2& q : {v[i], v[i == 0 ? g.count - 1 : i - 1]}) {
                               clo = clo.cwiseMin(q);
                               chi = chi.cwiseMax(q);
                             }
                           }
                           const double m = 1e-9 + 1e-12 * std::max(clo.cwiseAbs().maxCoeff(), chi.cwiseAbs().maxCoeff());
                           chunks.push_back({clo.x() - m, clo.y() - m, chi.x() + m, chi.y() + m});
                         }
                       }
                       polys.push_back(g);
                     },
                     [&](const Heightmap& t) {
                       if constexpr (D == 3)  // 2D worlds reject terrain
                         terrain.add(t, e.terrain_base, [&](std::uint32_t idx, const V3& lo, const V3& hi) {
                           return add_item((kind_terrain << kind_shift) | idx, lo, hi);
                         });
                     },
                 },
                 e.shape);
    }
    grid.build(aabbs);
  }
};

}  // namespace

// ------------------------------------------------------------------ World

struct World::Impl {
  int dim = 3;
  double r = 0.0;
  std::vector<Entry> entries;
  std::size_t live = 0;

  // Fast path: rebuilt by the first query after a change.
  mutable std::mutex rebuild_mutex;
  mutable std::atomic<bool> dirty{true};
  mutable Scene<2> scene2;
  mutable Scene<3> scene3;

  // Reference path: created / brought up to date by the first *_fcl query after a change.
  mutable std::mutex fcl_mutex;
  mutable std::atomic<bool> fcl_dirty{true};
  mutable std::unique_ptr<detail::FclReference> fcl;
  mutable std::atomic<std::size_t> fcl_built{0};

  void ensure_built() const {
    if (dirty.load(std::memory_order_acquire)) [[unlikely]] {
      const std::lock_guard<std::mutex> lock(rebuild_mutex);
      if (!dirty.load(std::memory_order_relaxed)) return;
      if (dim == 2)
        scene2.build(entries, r);
      else
        scene3.build(entries, r);
      dirty.store(false, std::memory_order_release);
    }
  }

  const detail::FclReference& ensure_fcl() const {
    if (fcl_dirty.load(std::memory_order_acquire)) [[unlikely]] {
      const std::lock_guard<std::mutex> lock(fcl_mutex);
      if (fcl_dirty.load(std::memory_order_relaxed)) {
        if (!fcl) fcl = std::make_unique<detail::FclReference>(dim, r);
        for (std::size_t id = 0; id < entries.size(); ++id) {
          const Entry& e = entries[id];
          if (e.alive && !fcl->has(id))
            fcl_built.fetch_add(fcl->add(id, e.shape, e.ring, e.terrain_base, e.terrain_top),
                                std::memory_order_relaxed);
        }
        fcl->setup();
        fcl_dirty.store(false, std::memory_order_release);
      }
    }
    return *fcl;
  }

  std::size_t add_entry(Entry&& e) {
    e.alive = true;
    entries.push_back(std::move(e));
    ++live;
    dirty.store(true, std::memory_order_release);
    fcl_dirty.store(true, std::memory_order_release);
    return entries.size() - 1;
  }

  [[nodiscard]] const Entry& entry(std::size_t id) const {
    if (id >= entries.size() || !entries[id].alive)
      throw std::out_of_range("sbmpc::collision::World: no obstacle with id " + std::to_string(id));
    return entries[id];
  }

  [[nodiscard]] V3 to_world(const V3& p) const { return dim == 2 ? V3(p.x(), p.y(), 0.0) : p; }

  [[nodiscard]] bool fcl_free(const V3& a, const V3& b) const { return ensure_fcl().free(a, b); }
};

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
  Entry e;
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
  Entry e;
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
  Entry& e = m.entries[id];
  if (m.fcl) m.fcl->remove(id);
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

bool World::point_free_fcl(const Eigen::Vector2d& p) const {
  const V3 q(p.x(), p.y(), 0.0);
  return impl_->fcl_free(q, q);
}

bool World::point_free_fcl(const Eigen::Vector3d& p) const {
  const V3 q = impl_->to_world(p);
  return impl_->fcl_free(q, q);
}

bool World::segment_free_fcl(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  return impl_->fcl_free(V3(a.x(), a.y(), 0.0), V3(b.x(), b.y(), 0.0));
}

bool World::segment_free_fcl(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return impl_->fcl_free(impl_->to_world(a), impl_->to_world(b));
}

}  // namespace sbmpc::collision
