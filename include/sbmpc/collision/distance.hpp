#pragma once
/// \file
/// Closed-form distance kernels of the World fast path's narrow phase
/// (sec. 3.3 of the dissertation: the vehicle sphere swept along the
/// segment between two consecutive integration states). Eigen only, no FCL,
/// no allocation. Squared distances are returned as `..._dist2`; the
/// `..._within` predicates answer "distance <= sqrt(r2)" ("<=": touching
/// counts as collision), which lets them stop early and avoid square roots.
///
/// Polygons are passed as (pointer, count) to a ring of vertices, either
/// winding, no repeated closing vertex; prisms are such a polygon times
/// [z0, z1]. Exactness arguments are given per kernel; "exact" means exact up
/// to floating-point rounding, with no sampling and no conservative bound.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sbmpc/base/types.hpp>
#include <utility>

namespace sbmpc::collision::distance {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

/// z-component of the cross product a x b of two planar vectors.
inline double cross2(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Twice the signed area of the triangle a b c (> 0 counter-clockwise).
inline double orient(const V2& a, const V2& b, const V2& c) { return cross2(b - a, c - a); }

/// Squared distance from p to the segment a-b (the projection parameter
/// clamped to [0, 1]; a degenerate segment is the point a).
template <int D>
inline double point_segment_dist2(const Vec<D>& p, const Vec<D>& a, const Vec<D>& b) {
  const Vec<D> d = b - a;
  const Vec<D> ap = p - a;
  const double dd = d.squaredNorm();
  double t = dd > 0.0 ? ap.dot(d) / dd : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (ap - t * d).squaredNorm();
}

/// Squared distance from q to the origin-centred box [-h, h] (h >= 0).
template <int D>
inline double point_aabb_dist2(const Vec<D>& q, const Vec<D>& h) {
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
inline bool segment_aabb_within(const Vec<D>& a, const Vec<D>& b, const Vec<D>& h, double r2) {
  if (point_aabb_dist2<D>(a, h) <= r2 || point_aabb_dist2<D>(b, h) <= r2) return true;
  const Vec<D> d = b - a;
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
    if (point_aabb_dist2<D>(Vec<D>(a + t * d), h) <= r2) return true;
  }
  return false;
}

/// Squared distance between the planar segments p0-p1 and q0-q1: 0 when they
/// cross properly, else the least endpoint-segment distance (exact: two
/// non-crossing segments attain their distance at an endpoint of one).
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

/// Squared distance between the 3D segments p1-q1 and p2-q2 (closest points
/// by clamped parameters; parallel segments handled by the clamping order).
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

/// Is p inside the polygon? Crossing number of a ray towards +x (either
/// winding; points on the boundary may go either way).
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

/// Is p within sqrt(r2) of the polygon region (inside, or near an edge)?
inline bool polygon_point_within(const V2* v, std::uint32_t n, const V2& p, double r2) {
  if (point_in_polygon(v, n, p)) return true;
  for (std::uint32_t i = 0, j = n - 1; i < n; j = i++)
    if (point_segment_dist2<2>(p, v[j], v[i]) <= r2) return true;
  return false;
}

/// Is the segment a-b within sqrt(r2) of the polygon region? Exact: a
/// segment that starts outside and comes within sqrt(r2) of no edge stays
/// outside (entering needs crossing an edge).
inline bool polygon_segment_within(const V2* v, std::uint32_t n, const V2& a, const V2& b, double r2) {
  if (point_in_polygon(v, n, a)) return true;
  for (std::uint32_t i = 0, j = n - 1; i < n; j = i++)
    if (segment_segment_dist2_2d(a, b, v[j], v[i]) <= r2) return true;
  return false;
}

/// Is p within sqrt(r2) of the prism polygon x [z0, z1]? Exact: for a product
/// set the squared distance is d_xy^2 + d_z^2.
inline bool prism_point_within(const V2* v, std::uint32_t n, double z0, double z1, const V3& p, double r2) {
  const double dz = std::max({z0 - p.z(), p.z() - z1, 0.0});
  const double rest = r2 - dz * dz;
  if (rest < 0.0) return false;
  return polygon_point_within(v, n, p.head<2>(), rest);
}

/// Squared distance from p to the prism polygon x [z0, z1] (d_xy^2 + d_z^2).
inline double prism_point_dist2(const V2* v, std::uint32_t n, double z0, double z1, const V3& p) {
  const double dz = std::max({z0 - p.z(), p.z() - z1, 0.0});
  if (point_in_polygon(v, n, p.head<2>())) return dz * dz;
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0, j = n - 1; i < n; j = i++)
    best = std::min(best, point_segment_dist2<2>(V2(p.head<2>()), v[j], v[i]));
  return best + dz * dz;
}

/// Is the segment a-b within r (r2 = r^2) of the prism polygon x [z0, z1]?
/// Exact. Zero distance iff the part of the segment inside the z slab meets
/// the polygon in x-y; otherwise the minimum distance is attained at a
/// segment end (point-prism distance) or against a prism edge (bottom and top
/// polygon edges, vertical edges at the vertices: 3D segment-segment
/// distance), because a segment's distance to a planar face is affine in its
/// parameter away from the face's boundary.
inline bool prism_segment_within(const V2* v, std::uint32_t n, double z0, double z1, const V3& a, const V3& b,
                                 double r, double r2) {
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

/// Squared distance from p to the triangle (t0, t1, t2) by its Voronoi
/// regions (Ericson, Real-Time Collision Detection, 5.1.5); a degenerate
/// triangle is treated as its edges.
inline double point_triangle_dist2(const V3& p, const V3& t0, const V3& t1, const V3& t2) {
  const V3 ab = t1 - t0;
  const V3 ac = t2 - t0;
  if (ab.cross(ac).squaredNorm() == 0.0)
    return std::min(
        {point_segment_dist2<3>(p, t0, t1), point_segment_dist2<3>(p, t1, t2), point_segment_dist2<3>(p, t2, t0)});
  const V3 ap = p - t0;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return ap.squaredNorm();
  const V3 bp = p - t1;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (ap - (d1 / (d1 - d3)) * ab).squaredNorm();
  const V3 cp = p - t2;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (ap - (d2 / (d2 - d6)) * ac).squaredNorm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return (bp - ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * V3(t2 - t1)).squaredNorm();
  const double denom = 1.0 / (va + vb + vc);
  return (ap - (vb * denom) * ab - (vc * denom) * ac).squaredNorm();
}

/// Is the segment a-b within sqrt(r2) of the triangle (t0, t1, t2)? Exact:
/// either the segment crosses the triangle, or the distance is attained at
/// an end of the segment or between the segment and a triangle edge.
inline bool segment_triangle_within(const V3& a, const V3& b, const V3& t0, const V3& t1, const V3& t2, double r2) {
  const V3 n = (t1 - t0).cross(t2 - t0);
  if (n.squaredNorm() > 0.0) {
    const double da = n.dot(a - t0);
    const double db = n.dot(b - t0);
    if (((da <= 0.0 && db >= 0.0) || (da >= 0.0 && db <= 0.0)) && da != db) {
      const V3 q = a + (da / (da - db)) * (b - a);
      if ((t1 - t0).cross(q - t0).dot(n) >= 0.0 && (t2 - t1).cross(q - t1).dot(n) >= 0.0 &&
          (t0 - t2).cross(q - t2).dot(n) >= 0.0)
        return true;
    }
  }
  if (r2 <= 0.0) {
    // Coplanar or touching cases at zero distance.
    if (point_triangle_dist2(a, t0, t1, t2) <= 0.0 || point_triangle_dist2(b, t0, t1, t2) <= 0.0) return true;
    return segment_segment_dist2_3d(a, b, t0, t1) <= 0.0 || segment_segment_dist2_3d(a, b, t1, t2) <= 0.0 ||
           segment_segment_dist2_3d(a, b, t2, t0) <= 0.0;
  }
  return point_triangle_dist2(a, t0, t1, t2) <= r2 || point_triangle_dist2(b, t0, t1, t2) <= r2 ||
         segment_segment_dist2_3d(a, b, t0, t1) <= r2 || segment_segment_dist2_3d(a, b, t1, t2) <= r2 ||
         segment_segment_dist2_3d(a, b, t2, t0) <= r2;
}

/// Does the segment a-b meet the column {(x, y) in the projection of the
/// counter-clockwise (in x-y) triangle q0 q1 q2, base <= z <= its plane}
/// (one half of a heightmap cell's solid)? Exact: every condition is affine
/// in the segment parameter t, so the set of t meeting it is an interval.
inline bool segment_column_hit(const V3& a, const V3& b, const V3& q0, const V3& q1, const V3& q2, double base) {
  double t0 = 0.0;
  double t1 = 1.0;
  // Keep the t in [t0, t1] where (1 - t) fa + t fb >= 0.
  auto keep_nonneg = [&](double fa, double fb) {
    if (fa >= 0.0 && fb >= 0.0) return true;
    if (fa < 0.0 && fb < 0.0) return false;
    const double t = fa / (fa - fb);
    if (fa < 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    return t0 <= t1;
  };
  const V2 a2 = a.head<2>();
  const V2 b2 = b.head<2>();
  const V2 p0 = q0.head<2>();
  const V2 p1 = q1.head<2>();
  const V2 p2 = q2.head<2>();
  if (!keep_nonneg(orient(p0, p1, a2), orient(p0, p1, b2))) return false;
  if (!keep_nonneg(orient(p1, p2, a2), orient(p1, p2, b2))) return false;
  if (!keep_nonneg(orient(p2, p0, a2), orient(p2, p0, b2))) return false;
  const V3 n = (q1 - q0).cross(q2 - q0);                           // n.z() > 0: points up
  if (!keep_nonneg(-n.dot(a - q0), -n.dot(b - q0))) return false;  // below the plane
  return keep_nonneg(a.z() - base, b.z() - base);                  // above the base
}

}  // namespace sbmpc::collision::distance
