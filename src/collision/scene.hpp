#pragma once
/// \file
/// The fast path of World's queries: the obstacle set compiled for dimension
/// D (circles, yawed boxes, polygons and their prisms, terrain cells), its
/// exact narrow phase (the kernels of <sbmpc/collision/distance.hpp>, the
/// chunked kernels of large polygons, heightmap.hpp's cells) and the uniform
/// grid of broad_phase.hpp over it. See world.cpp's file comment for the
/// per-shape tests. Private to src/collision.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sbmpc/collision/distance.hpp>
#include <utility>
#include <vector>

#include "broad_phase.hpp"
#include "entry.hpp"
#include "heightmap.hpp"

namespace sbmpc::collision::detail {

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

  [[nodiscard]] bool path_free(const V<D>* p, std::size_t count) const {
    return grid.path_free(
        p, count, [this](std::uint32_t item, const V<D>& a, const V<D>& b) { return hit_segment(item, a, b); });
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

}  // namespace sbmpc::collision::detail
