/// \file
/// World: a uniform-grid broad phase with closed-form exact narrow phase
/// (fast path) and an FCL DynamicAABBTree reference path.
///
/// Fast path, per shape (all exact, comparing squared distances with r^2,
/// r = vehicle radius, "<=" so touching is a collision):
///  - sphere / circle: point-point and point-segment distance;
///  - yawed box / rectangle: the query is moved into the box frame, then
///    point-AABB distance, or the segment-AABB distance found by minimising
///    the convex piecewise-quadratic d^2(t) over its (<= 2D+1) pieces;
///  - polygon (2D): crossing-number point-in-polygon plus point-edge /
///    segment-edge distances (a segment that starts outside and comes
///    within r of no edge stays outside);
///  - polygon prism (3D): point distance = sqrt(d_xy^2 + d_z^2) (exact for
///    a product set); segment: exact too. Zero distance iff the part of the
///    segment inside the z slab meets the polygon in x-y; otherwise the
///    minimum distance to the prism surface is attained at a segment end
///    (point-prism distance) or against an edge of the prism (bottom and
///    top polygon edges, vertical edges at the vertices: 3D segment-segment
///    distance), because a segment's distance to a planar face is affine in
///    its parameter away from the face's boundary.
///
/// The FCL reference path models the same sets with fcl::Sphered /
/// fcl::Boxd (3D), fcl::Cylinderd / tall fcl::Boxd (2D prisms, +-tall_half
/// in z, queries at z = 0), and polygons as the union of convex triangular
/// prisms (fcl::Convexd) from an ear-clipping triangulation, so points deep
/// inside a polygon are detected (a surface mesh would miss them).
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <sbmpc/collision/world.hpp>
#include <stdexcept>
#include <string>
#include <utility>

namespace sbmpc::collision {

namespace {

template <int D>
using V = Eigen::Matrix<double, D, 1>;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

constexpr double inf = std::numeric_limits<double>::infinity();
/// Half height of the FCL prisms that stand for a 2D world's infinite ones.
constexpr double tall_half = 100.0;

template <class... F>
struct overloaded : F... {
  using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;

// ---------------------------------------------------------------- geometry

inline double cross2(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }
inline double orient(const V2& a, const V2& b, const V2& c) { return cross2(b - a, c - a); }

template <int D>
inline double point_segment_dist2(const V<D>& p, const V<D>& a, const V<D>& b) {
  const V<D> d = b - a;
  const V<D> ap = p - a;
  const double dd = d.squaredNorm();
  double t = dd > 0.0 ? ap.dot(d) / dd : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (ap - t * d).squaredNorm();
}

/// Squared distance from q to the box [-h, h].
template <int D>
inline double point_aabb_dist2(const V<D>& q, const V<D>& h) {
  double s = 0.0;
  for (int i = 0; i < D; ++i) {
    const double e = std::abs(q[i]) - h[i];
    if (e > 0.0) s += e * e;
  }
  return s;
}

/// Is the segment a-b within sqrt(r2) of the box [-h, h]? Exact: d^2(t) is
/// convex and quadratic between the parameters where a coordinate crosses
/// +-h_i, so its minimum is the least of the pieces' clamped vertices.
template <int D>
bool segment_aabb_within(const V<D>& a, const V<D>& b, const V<D>& h, double r2) {
  if (point_aabb_dist2<D>(a, h) <= r2 || point_aabb_dist2<D>(b, h) <= r2) return true;
  const V<D> d = b - a;
  std::array<double, 2 * D + 2> ts{};
  int n = 0;
  ts[n++] = 0.0;
  ts[n++] = 1.0;
  for (int i = 0; i < D; ++i) {
    if (d[i] == 0.0) continue;
    const double inv = 1.0 / d[i];
    const double t_lo = (-h[i] - a[i]) * inv;
    const double t_hi = (h[i] - a[i]) * inv;
    if (t_lo > 0.0 && t_lo < 1.0) ts[n++] = t_lo;
    if (t_hi > 0.0 && t_hi < 1.0) ts[n++] = t_hi;
  }
  for (int i = 1; i < n; ++i)  // insertion sort, n <= 8
    for (int j = i; j > 0 && ts[j - 1] > ts[j]; --j) std::swap(ts[j - 1], ts[j]);
  for (int k = 0; k + 1 < n; ++k) {
    const double t0 = ts[k];
    const double t1 = ts[k + 1];
    if (!(t1 > t0)) continue;
    const double tm = 0.5 * (t0 + t1);
    double qa = 0.0;  // d^2(t) = qa t^2 + 2 qb t + c on this piece
    double qb = 0.0;
    for (int i = 0; i < D; ++i) {
      const double q = a[i] + tm * d[i];
      double s;
      if (q > h[i])
        s = h[i];
      else if (q < -h[i])
        s = -h[i];
      else
        continue;
      qa += d[i] * d[i];
      qb += d[i] * (a[i] - s);
    }
    const double t = qa > 0.0 ? std::clamp(-qb / qa, t0, t1) : tm;  // constant piece: any t
    if (point_aabb_dist2<D>(V<D>(a + t * d), h) <= r2) return true;
  }
  return false;
}

/// 2D segment-segment squared distance (0 when they cross).
inline double segment_segment_dist2_2d(const V2& p0, const V2& p1, const V2& q0, const V2& q1) {
  const double o1 = orient(p0, p1, q0);
  const double o2 = orient(p0, p1, q1);
  const double o3 = orient(q0, q1, p0);
  const double o4 = orient(q0, q1, p1);
  if (((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)))
    return 0.0;
  return std::min(std::min(point_segment_dist2<2>(p0, q0, q1), point_segment_dist2<2>(p1, q0, q1)),
                  std::min(point_segment_dist2<2>(q0, p0, p1), point_segment_dist2<2>(q1, p0, p1)));
}

/// 3D segment-segment squared distance (closest points by clamped
/// parameters; parallel segments handled by the clamping order).
inline double segment_segment_dist2_3d(const V3& p1, const V3& q1, const V3& p2, const V3& q2) {
  const V3 d1 = q1 - p1;
  const V3 d2 = q2 - p2;
  const V3 r = p1 - p2;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  if (a <= 0.0 && e <= 0.0) return r.squaredNorm();
  double s = 0.0;
  double t = 0.0;
  if (a <= 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + s * d1) - (p2 + t * d2)).squaredNorm();
}

/// Crossing-number point-in-polygon (either winding, boundary ambiguous).
inline bool point_in_polygon(const V2* v, std::uint32_t n, const V2& p) {
  bool inside = false;
  for (std::uint32_t i = 0, j = n - 1; i < n; j = i++) {
    const V2& a = v[i];
    const V2& b = v[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

/// Is p within sqrt(r2) of the polygon region?
inline bool polygon_point_within(const V2* v, std::uint32_t n, const V2& p, double r2) {
  if (point_in_polygon(v, n, p)) return true;
  for (std::uint32_t i = 0, j = n - 1; i < n; j = i++)
    if (point_segment_dist2<2>(p, v[j], v[i]) <= r2) return true;
  return false;
}

/// Is the segment a-b within sqrt(r2) of the polygon region?
inline bool polygon_segment_within(const V2* v, std::uint32_t n, const V2& a, const V2& b, double r2) {
  if (point_in_polygon(v, n, a)) return true;
  for (std::uint32_t i = 0, j = n - 1; i < n; j = i++)
    if (segment_segment_dist2_2d(a, b, v[j], v[i]) <= r2) return true;
  return false;
}

/// Is p within sqrt(r2) of the prism polygon x [z0, z1]?
inline bool prism_point_within(const V2* v, std::uint32_t n, double z0, double z1, const V3& p, double r2) {
  const double dz = std::max({z0 - p.z(), p.z() - z1, 0.0});
  const double rest = r2 - dz * dz;
  if (rest < 0.0) return false;
  return polygon_point_within(v, n, p.head<2>(), rest);
}

inline double prism_point_dist2(const V2* v, std::uint32_t n, double z0, double z1, const V3& p) {
  const double dz = std::max({z0 - p.z(), p.z() - z1, 0.0});
  if (point_in_polygon(v, n, p.head<2>())) return dz * dz;
  double best = inf;
  for (std::uint32_t i = 0, j = n - 1; i < n; j = i++)
    best = std::min(best, point_segment_dist2<2>(V2(p.head<2>()), v[j], v[i]));
  return best + dz * dz;
}

/// Is the segment a-b within r (r2 = r^2) of the prism polygon x [z0, z1]? Exact.
bool prism_segment_within(const V2* v, std::uint32_t n, double z0, double z1, const V3& a, const V3& b, double r,
                          double r2) {
  if (std::min(a.z(), b.z()) - z1 > r || z0 - std::max(a.z(), b.z()) > r) return false;
  const V2 a2 = a.head<2>();
  const V2 b2 = b.head<2>();
  // The x-y projection is no farther than the 3D distance.
  if (!polygon_segment_within(v, n, a2, b2, r2)) return false;
  // Zero distance: the part of the segment inside the slab meets the polygon.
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
    if (polygon_segment_within(v, n, p0, p1, 0.0)) return true;
  }
  if (r2 <= 0.0) return false;
  // Positive distance: at an end of the segment or against a prism edge.
  if (prism_point_dist2(v, n, z0, z1, a) <= r2 || prism_point_dist2(v, n, z0, z1, b) <= r2) return true;
  for (std::uint32_t i = 0, j = n - 1; i < n; j = i++) {
    const V3 lo_j(v[j].x(), v[j].y(), z0);
    const V3 lo_i(v[i].x(), v[i].y(), z0);
    const V3 hi_j(v[j].x(), v[j].y(), z1);
    const V3 hi_i(v[i].x(), v[i].y(), z1);
    if (segment_segment_dist2_3d(a, b, lo_j, lo_i) <= r2) return true;
    if (segment_segment_dist2_3d(a, b, hi_j, hi_i) <= r2) return true;
    if (segment_segment_dist2_3d(a, b, lo_i, hi_i) <= r2) return true;
  }
  return false;
}

// ------------------------------------------------------ obstacle validation

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("sbmpc::collision::World::add: ") + what);
}

inline bool proper_or_touching(const V2& p0, const V2& p1, const V2& q0, const V2& q1) {
  auto on_segment = [](const V2& a, const V2& b, const V2& p) {
    return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
           p.y() <= std::max(a.y(), b.y());
  };
  const double o1 = orient(p0, p1, q0);
  const double o2 = orient(p0, p1, q1);
  const double o3 = orient(q0, q1, p0);
  const double o4 = orient(q0, q1, p1);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return true;
  return (o1 == 0 && on_segment(p0, p1, q0)) || (o2 == 0 && on_segment(p0, p1, q1)) ||
         (o3 == 0 && on_segment(q0, q1, p0)) || (o4 == 0 && on_segment(q0, q1, p1));
}

/// Validated polygon ring: counter-clockwise, no repeated or straight-through vertices.
std::vector<V2> clean_polygon(const Polygon& poly) {
  std::vector<V2> v;
  v.reserve(poly.vertices.size());
  for (const V2& p : poly.vertices) {
    require(p.allFinite(), "polygon vertex is not finite");
    if (v.empty() || p != v.back()) v.push_back(p);
  }
  while (v.size() > 1 && v.front() == v.back()) v.pop_back();
  // Drop vertices in the middle of a straight run (keeps the region).
  for (bool changed = true; changed && v.size() >= 3;) {
    changed = false;
    for (std::size_t i = 0; i < v.size() && v.size() >= 3; ++i) {
      const V2& prev = v[(i + v.size() - 1) % v.size()];
      const V2& next = v[(i + 1) % v.size()];
      if (orient(prev, v[i], next) == 0.0 && (v[i] - prev).dot(next - v[i]) > 0.0) {
        v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
      }
    }
  }
  require(v.size() >= 3, "polygon needs at least 3 distinct, non-collinear vertices");
  double area2 = 0.0;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) area2 += cross2(v[j], v[i]);
  require(area2 != 0.0 && std::isfinite(area2), "polygon has zero area");
  if (area2 < 0.0) std::reverse(v.begin(), v.end());
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    const V2& a0 = v[i];
    const V2& a1 = v[(i + 1) % n];
    const V2& a2 = v[(i + 2) % n];
    require(!(orient(a0, a1, a2) == 0.0 && (a1 - a0).dot(a2 - a1) < 0.0),
            "polygon doubles back on itself (not simple)");
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      require(!proper_or_touching(a0, a1, v[j], v[(j + 1) % n]), "polygon edges intersect (not simple)");
    }
  }
  return v;
}

/// Ear-clipping triangulation of a validated counter-clockwise simple polygon.
std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<V2>& v) {
  std::vector<std::uint32_t> ring(v.size());
  for (std::uint32_t i = 0; i < ring.size(); ++i) ring[i] = i;
  std::vector<std::array<std::uint32_t, 3>> tris;
  while (ring.size() > 3) {
    bool clipped = false;
    const std::size_t m = ring.size();
    for (std::size_t k = 0; k < m && !clipped; ++k) {
      const std::uint32_t i = ring[(k + m - 1) % m];
      const std::uint32_t j = ring[k];
      const std::uint32_t l = ring[(k + 1) % m];
      const double turn = orient(v[i], v[j], v[l]);
      if (turn == 0.0) {  // degenerate ear: drop the vertex, no triangle
        ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
        clipped = true;
        break;
      }
      if (turn < 0.0) continue;  // reflex
      bool empty = true;
      for (const std::uint32_t q : ring) {
        if (q == i || q == j || q == l) continue;
        if (orient(v[i], v[j], v[q]) >= 0.0 && orient(v[j], v[l], v[q]) >= 0.0 && orient(v[l], v[i], v[q]) >= 0.0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      tris.push_back({i, j, l});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    require(clipped, "polygon could not be triangulated (degenerate geometry)");
  }
  if (orient(v[ring[0]], v[ring[1]], v[ring[2]]) > 0.0) tris.push_back({ring[0], ring[1], ring[2]});
  return tris;
}

// ------------------------------------------------------------------- FCL

using FclObject = fcl::CollisionObjectd;

std::unique_ptr<FclObject> make_fcl_object(std::shared_ptr<fcl::CollisionGeometryd> geom, const Eigen::Matrix3d& rot,
                                           const V3& pos) {
  geom->computeLocalAABB();
  auto obj = std::make_unique<FclObject>(std::move(geom));
  obj->setTransform(rot, pos);
  obj->computeAABB();
  return obj;
}

/// Convex triangular prism (a, b, c counter-clockwise) over [z0, z1].
std::shared_ptr<fcl::Convexd> make_prism(const V2& a, const V2& b, const V2& c, double z0, double z1) {
  auto verts = std::make_shared<std::vector<V3>>(std::vector<V3>{V3(a.x(), a.y(), z0), V3(b.x(), b.y(), z0),
                                                                 V3(c.x(), c.y(), z0), V3(a.x(), a.y(), z1),
                                                                 V3(b.x(), b.y(), z1), V3(c.x(), c.y(), z1)});
  // Faces counter-clockwise seen from outside: top, bottom, three sides.
  auto faces = std::make_shared<std::vector<int>>(std::vector<int>{
      3, 3, 4, 5,     // top (+z)
      3, 0, 2, 1,     // bottom (-z)
      4, 0, 1, 4, 3,  // side a-b
      4, 1, 2, 5, 4,  // side b-c
      4, 2, 0, 3, 5,  // side c-a
  });
  return std::make_shared<fcl::Convexd>(verts, 5, faces);
}

/// Per-thread FCL query objects, reused by every query of that thread.
struct FclScratch {
  std::shared_ptr<fcl::Sphered> sphere = std::make_shared<fcl::Sphered>(1.0);
  std::shared_ptr<fcl::Capsuled> capsule = std::make_shared<fcl::Capsuled>(1.0, 1.0);
  FclObject sphere_obj{sphere};
  FclObject capsule_obj{capsule};
  fcl::CollisionRequestd request{};
  fcl::CollisionResultd result{};
  bool hit = false;
};

FclScratch& fcl_scratch() {
  thread_local FclScratch scratch;
  return scratch;
}

bool fcl_stop_at_first_contact(FclObject* o1, FclObject* o2, void* data) {
  auto& s = *static_cast<FclScratch*>(data);
  s.result.clear();
  fcl::collide(o1, o2, s.request, s.result);
  if (s.result.isCollision()) s.hit = true;
  return s.hit;  // true stops the broad-phase traversal
}

// ------------------------------------------------------------ fast scene

/// One obstacle in the registry, with everything derived from it at add().
struct Entry {
  Obstacle shape;
  bool alive = false;
  Eigen::AlignedBox3d bounds;  ///< inflated by the vehicle radius
  std::vector<V2> ring;        ///< polygons: cleaned counter-clockwise vertices
  std::vector<std::unique_ptr<FclObject>> fcl_objects;

  Entry() = default;
  Entry(Entry&&) noexcept = default;
  Entry& operator=(Entry&&) noexcept = default;
  Entry(const Entry&) = delete;
  Entry& operator=(const Entry&) = delete;
  ~Entry() = default;
};

constexpr std::uint32_t kind_shift = 30;
constexpr std::uint32_t index_mask = (1u << kind_shift) - 1u;
enum Kind : std::uint32_t { kind_circle = 0, kind_box = 1, kind_polygon = 2 /* 3: reserved */ };

/// The compiled obstacle set of dimension D plus its uniform grid.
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
  };

  std::vector<Circle> circles;
  std::vector<Rect> boxes;
  std::vector<Poly> polys;
  std::vector<V2> verts;
  double r = 0.0;
  double r2 = 0.0;

  // Grid: cells of edge 1/inv_cell from `lo`, n[i] per axis. Cell c lists,
  // in items[start[c], mid[c]), the obstacles whose inflated AABB meets the
  // cell ("core", enough for points), followed in [mid[c], start[c+1]) by
  // those that meet only the cell grown by `reach` on every side. A
  // segment whose Chebyshev half-length is <= reach lies in the grown cell
  // of its midpoint, so it needs that one list and no de-duplication; a
  // longer one is split into such pieces, each checked exactly.
  bool empty = true;
  V<D> lo = V<D>::Zero();
  double inv_cell = 0.0;
  double reach = 0.0;
  std::array<int, D> n{};
  std::vector<std::uint32_t> start;
  std::vector<std::uint32_t> mid;
  std::vector<std::uint32_t> items;

  static constexpr int max_cells_per_axis = D == 2 ? 256 : 64;

  [[nodiscard]] V<D> to_box(const Rect& b, const V<D>& p) const {
    V<D> q = p - b.c;
    const double x = b.cs * q[0] + b.sn * q[1];
    const double y = -b.sn * q[0] + b.cs * q[1];
    q[0] = x;
    q[1] = y;
    return q;
  }

  [[nodiscard]] bool hit_point(std::uint32_t item, const V<D>& p) const {
    const std::uint32_t k = item & index_mask;
    switch (item >> kind_shift) {
      case kind_circle:
        return (p - circles[k].c).squaredNorm() <= circles[k].rr;
      case kind_box:
        return point_aabb_dist2<D>(to_box(boxes[k], p), boxes[k].h) <= r2;
      case kind_polygon: {
        const Poly& g = polys[k];
        for (int i = 0; i < D; ++i)
          if (p[i] < g.lo[i] || p[i] > g.hi[i]) return false;
        if constexpr (D == 2)
          return polygon_point_within(&verts[g.first], g.count, p, r2);
        else
          return prism_point_within(&verts[g.first], g.count, g.z0, g.z1, p, r2);
      }
      default:
        return true;
    }
  }

  [[nodiscard]] bool hit_segment(std::uint32_t item, const V<D>& a, const V<D>& b) const {
    const std::uint32_t k = item & index_mask;
    switch (item >> kind_shift) {
      case kind_circle:
        return point_segment_dist2<D>(circles[k].c, a, b) <= circles[k].rr;
      case kind_box: {
        const Rect& g = boxes[k];
        return segment_aabb_within<D>(to_box(g, a), to_box(g, b), g.h, r2);
      }
      case kind_polygon: {
        const Poly& g = polys[k];
        for (int i = 0; i < D; ++i)
          if (std::max(a[i], b[i]) < g.lo[i] || std::min(a[i], b[i]) > g.hi[i]) return false;
        if constexpr (D == 2)
          return polygon_segment_within(&verts[g.first], g.count, a, b, r2);
        else
          return prism_segment_within(&verts[g.first], g.count, g.z0, g.z1, a, b, r, r2);
      }
      default:
        return true;
    }
  }

  [[nodiscard]] std::size_t cell_index(const std::array<int, D>& c) const {
    std::size_t idx = static_cast<std::size_t>(c[D - 1]);
    for (int i = D - 2; i >= 0; --i) idx = idx * static_cast<std::size_t>(n[i]) + static_cast<std::size_t>(c[i]);
    return idx;
  }

  /// Cell coordinate along axis i, unclamped (may be < 0 or >= n[i]).
  [[nodiscard]] double cell_coord(const V<D>& p, int i) const { return (p[i] - lo[i]) * inv_cell; }

  [[nodiscard]] bool point_free(const V<D>& p) const {
    if (empty) return true;
    std::array<int, D> c{};
    for (int i = 0; i < D; ++i) {
      const double f = cell_coord(p, i);
      if (f >= 0.0 && f < static_cast<double>(n[i]))
        c[i] = std::min(static_cast<int>(f), n[i] - 1);
      else if (f < 0.0 || f >= static_cast<double>(n[i]))
        return true;  // outside every AABB
      else
        return false;  // NaN
    }
    const std::size_t cell = cell_index(c);
    for (std::uint32_t k = start[cell], end = mid[cell]; k < end; ++k)
      if (hit_point(items[k], p)) return false;
    return true;
  }

  /// A segment no longer than 2 * reach along any axis: one grown-cell list.
  [[nodiscard]] bool short_segment_free(const V<D>& a, const V<D>& b) const {
    const V<D> m = 0.5 * (a + b);
    std::array<int, D> c{};
    for (int i = 0; i < D; ++i) {
      const double f = cell_coord(m, i);
      if (!(f >= 0.0 && f < static_cast<double>(n[i]))) return true;  // beyond every grown AABB
      c[i] = std::min(static_cast<int>(f), n[i] - 1);
    }
    const std::size_t cell = cell_index(c);
    for (std::uint32_t k = start[cell], end = start[cell + 1]; k < end; ++k)
      if (hit_segment(items[k], a, b)) return false;
    return true;
  }

  [[nodiscard]] bool segment_free(const V<D>& a, const V<D>& b) const {
    if (empty) return true;
    if (!a.allFinite() || !b.allFinite()) return false;
    const V<D> d = b - a;
    if (d.cwiseAbs().maxCoeff() <= 2.0 * reach) return short_segment_free(a, b);
    // Long segment: clip it to the grid box (outside it everything is free),
    // then check pieces of at most 2 * reach per axis exactly, one list each.
    double t0 = 0.0;
    double t1 = 1.0;
    for (int i = 0; i < D; ++i) {
      const double box_lo = lo[i];
      const double box_hi = lo[i] + static_cast<double>(n[i]) / inv_cell;
      if (d[i] == 0.0) {
        if (a[i] < box_lo || a[i] > box_hi) return true;
        continue;
      }
      double ta = (box_lo - a[i]) / d[i];
      double tb = (box_hi - a[i]) / d[i];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (!(t0 <= t1)) return true;
    const double span = (t1 - t0) * d.cwiseAbs().maxCoeff();
    const int pieces = std::max(1, static_cast<int>(std::ceil(span / (2.0 * reach))));
    const double step = (t1 - t0) / pieces;
    V<D> pa = t0 == 0.0 ? a : V<D>(a + t0 * d);
    for (int k = 1; k <= pieces; ++k) {
      const V<D> pb = (k == pieces && t1 == 1.0) ? b : V<D>(a + (t0 + k * step) * d);
      if (!short_segment_free(pa, pb)) return false;
      pa = pb;
    }
    return true;
  }

  void add_item_aabb(std::vector<std::pair<std::uint32_t, Eigen::AlignedBox<double, D>>>& out, std::uint32_t item,
                     V<D> lo_, V<D> hi_) const {
    for (int i = 0; i < D; ++i) {
      const double margin = r + 1e-9 + 1e-12 * std::max(std::abs(lo_[i]), std::abs(hi_[i]));
      lo_[i] -= margin;
      hi_[i] += margin;
    }
    out.emplace_back(item, Eigen::AlignedBox<double, D>(lo_, hi_));
  }

  void build(const std::vector<Entry>& entries, double vehicle_radius) {
    circles.clear();
    boxes.clear();
    polys.clear();
    verts.clear();
    start.clear();
    mid.clear();
    items.clear();
    r = vehicle_radius;
    r2 = r * r;
    std::vector<std::pair<std::uint32_t, Eigen::AlignedBox<double, D>>> aabbs;
    for (const Entry& e : entries) {
      if (!e.alive) continue;
      std::visit(overloaded{
                     [&](const Sphere& s) {
                       const V<D> c = s.center.template head<D>();
                       const auto idx = static_cast<std::uint32_t>(circles.size());
                       circles.push_back({c, (s.radius + r) * (s.radius + r)});
                       add_item_aabb(aabbs, (kind_circle << kind_shift) | idx, (c.array() - s.radius).matrix(),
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
                       add_item_aabb(aabbs, (kind_box << kind_shift) | idx, c - ext, c + ext);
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
                       add_item_aabb(aabbs, (kind_polygon << kind_shift) | idx, lo_, hi_);
                       g.lo = aabbs.back().second.min();
                       g.hi = aabbs.back().second.max();
                       polys.push_back(g);
                     },
                 },
                 e.shape);
    }
    empty = aabbs.empty();
    if (empty) return;
    Eigen::AlignedBox<double, D> world;
    std::vector<double> edges;
    edges.reserve(aabbs.size());
    for (const auto& [item, box] : aabbs) {
      world.extend(box);
      edges.push_back(box.sizes().maxCoeff());
    }
    std::nth_element(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(edges.size() / 2), edges.end());
    // About a third of the median obstacle size (the best of 0.3 / 0.5 / 0.7 /
    // 1.0 in bench_collision): a cell holds few candidates. Segments up to
    // one cell long (Chebyshev) take the single-list path.
    double cell = 0.3 * edges[edges.size() / 2];
    cell = std::max(cell, world.sizes().maxCoeff() / (max_cells_per_axis - 1));
    reach = 0.5 * cell;
    const V<D> grown_lo = world.min().array() - reach;
    const V<D> grown_size = world.sizes().array() + 2.0 * reach;
    lo = grown_lo;
    inv_cell = 1.0 / cell;
    std::size_t total = 1;
    for (int i = 0; i < D; ++i) {
      n[i] = std::clamp(static_cast<int>(std::ceil(grown_size[i] * inv_cell)), 1, max_cells_per_axis);
      total *= static_cast<std::size_t>(n[i]);
    }
    auto cell_range = [&](const V<D>& bmin, const V<D>& bmax, std::array<int, D>& c0, std::array<int, D>& c1) {
      for (int i = 0; i < D; ++i) {
        c0[i] = std::clamp(static_cast<int>(std::floor(cell_coord(bmin, i))), 0, n[i] - 1);
        c1[i] = std::clamp(static_cast<int>(std::floor(cell_coord(bmax, i))), 0, n[i] - 1);
      }
    };
    // fn(cell, core) for every cell of the grown range of `box`.
    auto for_cells = [&](const Eigen::AlignedBox<double, D>& box, auto&& fn) {
      std::array<int, D> k0{};
      std::array<int, D> k1{};
      std::array<int, D> g0{};
      std::array<int, D> g1{};
      cell_range(box.min(), box.max(), k0, k1);
      cell_range(V<D>(box.min().array() - reach), V<D>(box.max().array() + reach), g0, g1);
      std::array<int, D> c = g0;
      while (true) {
        bool core = true;
        for (int i = 0; i < D; ++i) core = core && c[i] >= k0[i] && c[i] <= k1[i];
        fn(cell_index(c), core);
        int i = 0;
        for (; i < D; ++i) {
          if (++c[i] <= g1[i]) break;
          c[i] = g0[i];
        }
        if (i == D) break;
      }
    };
    std::vector<std::uint32_t> n_core(total, 0);
    std::vector<std::uint32_t> n_all(total, 0);
    for (const auto& [item, box] : aabbs)
      for_cells(box, [&](std::size_t c, bool core) {
        ++n_all[c];
        if (core) ++n_core[c];
      });
    start.assign(total + 1, 0);
    mid.assign(total, 0);
    for (std::size_t c = 0; c < total; ++c) {
      mid[c] = start[c] + n_core[c];
      start[c + 1] = start[c] + n_all[c];
    }
    items.resize(start[total]);
    std::vector<std::uint32_t> core_fill(start.begin(), start.end() - 1);
    std::vector<std::uint32_t> rim_fill(mid);
    for (const auto& [item, box] : aabbs)
      for_cells(box, [&, it = item](std::size_t c, bool core) { items[core ? core_fill[c]++ : rim_fill[c]++] = it; });
  }
};

}  // namespace

// ------------------------------------------------------------------ World

struct World::Impl {
  int dim = 3;
  double r = 0.0;
  std::vector<Entry> entries;
  std::size_t live = 0;
  mutable fcl::DynamicAABBTreeCollisionManagerd manager;

  mutable std::mutex rebuild_mutex;
  mutable std::atomic<bool> dirty{true};
  mutable Scene<2> scene2;
  mutable Scene<3> scene3;

  void ensure_built() const {
    if (dirty.load(std::memory_order_acquire)) [[unlikely]] {
      const std::lock_guard<std::mutex> lock(rebuild_mutex);
      if (!dirty.load(std::memory_order_relaxed)) return;
      if (dim == 2)
        scene2.build(entries, r);
      else
        scene3.build(entries, r);
      manager.setup();
      dirty.store(false, std::memory_order_release);
    }
  }

  [[nodiscard]] const Entry& entry(std::size_t id) const {
    if (id >= entries.size() || !entries[id].alive)
      throw std::out_of_range("sbmpc::collision::World: no obstacle with id " + std::to_string(id));
    return entries[id];
  }

  [[nodiscard]] V3 to_world(const V3& p) const { return dim == 2 ? V3(p.x(), p.y(), 0.0) : p; }

  [[nodiscard]] bool fcl_free(const V3& a, const V3& b) const {
    ensure_built();
    FclScratch& s = fcl_scratch();
    const double rq = std::max(r, thin_radius);
    const V3 d = b - a;
    const double len = d.norm();
    FclObject* query = nullptr;
    if (len > 0.0) {
      s.capsule->radius = rq;
      s.capsule->lz = len;
      s.capsule->computeLocalAABB();
      const Eigen::Matrix3d rot = Eigen::Quaterniond::FromTwoVectors(V3::UnitZ(), d / len).toRotationMatrix();
      s.capsule_obj.setTransform(rot, V3(0.5 * (a + b)));
      s.capsule_obj.computeAABB();
      query = &s.capsule_obj;
    } else {
      s.sphere->radius = rq;
      s.sphere->computeLocalAABB();
      s.sphere_obj.setTransform(Eigen::Matrix3d::Identity(), a);
      s.sphere_obj.computeAABB();
      query = &s.sphere_obj;
    }
    s.hit = false;
    manager.collide(query, &s, &fcl_stop_at_first_contact);
    return !s.hit;
  }

  std::vector<std::unique_ptr<FclObject>> make_fcl(const Entry& e) const {
    std::vector<std::unique_ptr<FclObject>> out;
    const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
    std::visit(overloaded{
                   [&](const Sphere& s) {
                     if (dim == 3)
                       out.push_back(make_fcl_object(std::make_shared<fcl::Sphered>(s.radius), id, s.center));
                     else
                       out.push_back(make_fcl_object(std::make_shared<fcl::Cylinderd>(s.radius, 2 * tall_half), id,
                                                     V3(s.center.x(), s.center.y(), 0.0)));
                   },
                   [&](const Box& b) {
                     const Eigen::Matrix3d rot = Eigen::AngleAxisd(b.yaw, V3::UnitZ()).toRotationMatrix();
                     const double sz = dim == 3 ? b.size.z() : 2 * tall_half;
                     const V3 c = dim == 3 ? b.center : V3(b.center.x(), b.center.y(), 0.0);
                     out.push_back(make_fcl_object(std::make_shared<fcl::Boxd>(b.size.x(), b.size.y(), sz), rot, c));
                   },
                   [&](const Polygon& p) {
                     const double z0 = dim == 3 ? p.z_min : -tall_half;
                     const double z1 = dim == 3 ? p.z_max : tall_half;
                     for (const auto& t : triangulate(e.ring))
                       out.push_back(make_fcl_object(make_prism(e.ring[t[0]], e.ring[t[1]], e.ring[t[2]], z0, z1), id,
                                                     V3::Zero()));
                   },
               },
               e.shape);
    return out;
  }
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

std::size_t World::add(const Obstacle& obstacle) {
  Impl& m = *impl_;
  Entry e;
  e.shape = obstacle;
  const double r = m.r;
  const double zinf = inf;
  std::visit(overloaded{
                 [&](const Sphere& s) {
                   require(s.center.allFinite(), "sphere center is not finite");
                   require(std::isfinite(s.radius) && s.radius >= 0.0, "sphere radius must be finite and >= 0");
                   const V3 ext = V3::Constant(s.radius + r);
                   e.bounds = Eigen::AlignedBox3d(s.center - ext, s.center + ext);
                 },
                 [&](const Box& b) {
                   require(b.center.allFinite(), "box center is not finite");
                   require(b.size.allFinite() && (b.size.array() >= 0.0).all(), "box size must be finite and >= 0");
                   require(std::isfinite(b.yaw), "box yaw is not finite");
                   const V3 h = 0.5 * b.size;
                   const double cs = std::abs(std::cos(b.yaw));
                   const double sn = std::abs(std::sin(b.yaw));
                   const V3 ext(cs * h.x() + sn * h.y() + r, sn * h.x() + cs * h.y() + r, h.z() + r);
                   e.bounds = Eigen::AlignedBox3d(b.center - ext, b.center + ext);
                 },
                 [&](const Polygon& p) {
                   e.ring = clean_polygon(p);
                   if (m.dim == 3) {
                     require(std::isfinite(p.z_min) && std::isfinite(p.z_max), "polygon z range is not finite");
                     require(p.z_min <= p.z_max, "polygon z_min > z_max");
                   }
                   V3 lo(inf, inf, p.z_min);
                   V3 hi(-inf, -inf, p.z_max);
                   for (const V2& q : e.ring) {
                     lo.head<2>() = lo.head<2>().cwiseMin(q);
                     hi.head<2>() = hi.head<2>().cwiseMax(q);
                   }
                   e.bounds = Eigen::AlignedBox3d((lo.array() - r).matrix(), (hi.array() + r).matrix());
                 },
             },
             obstacle);
  if (m.dim == 2) {
    e.bounds.min().z() = -zinf;
    e.bounds.max().z() = zinf;
  }
  e.fcl_objects = m.make_fcl(e);
  e.alive = true;
  for (const auto& obj : e.fcl_objects) m.manager.registerObject(obj.get());
  m.entries.push_back(std::move(e));
  ++m.live;
  m.dirty.store(true, std::memory_order_release);
  return m.entries.size() - 1;
}

void World::remove(std::size_t id) {
  Impl& m = *impl_;
  (void)m.entry(id);  // throws if absent
  Entry& e = m.entries[id];
  for (const auto& obj : e.fcl_objects) m.manager.unregisterObject(obj.get());
  e.fcl_objects.clear();
  e.ring.clear();
  e.alive = false;
  --m.live;
  m.dirty.store(true, std::memory_order_release);
}

std::size_t World::size() const { return impl_->live; }
bool World::contains(std::size_t id) const { return id < impl_->entries.size() && impl_->entries[id].alive; }
const Obstacle& World::obstacle(std::size_t id) const { return impl_->entry(id).shape; }
Eigen::AlignedBox3d World::bounds(std::size_t id) const { return impl_->entry(id).bounds; }
int World::dimension() const { return impl_->dim; }
double World::vehicle_radius() const { return impl_->r; }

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
