/// \file
/// Polygon validation (simple, non-degenerate rings) and ear clipping.
#include "polygon.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sbmpc/collision/distance.hpp>
#include <string>

#include "field_error.hpp"

namespace sbmpc::collision::detail {

namespace {

using V2 = Eigen::Vector2d;
using distance::cross2;
using distance::orient;

/// How two non-adjacent edges meet: not at all, crossing, or touching.
enum class Contact { none, cross, touch };

Contact edge_contact(const V2& p0, const V2& p1, const V2& q0, const V2& q1) {
  auto on_segment = [](const V2& a, const V2& b, const V2& p) {
    return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
           p.y() <= std::max(a.y(), b.y());
  };
  const double o1 = orient(p0, p1, q0);
  const double o2 = orient(p0, p1, q1);
  const double o3 = orient(q0, q1, p0);
  const double o4 = orient(q0, q1, p1);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return Contact::cross;
  if ((o1 == 0 && on_segment(p0, p1, q0)) || (o2 == 0 && on_segment(p0, p1, q1)) ||
      (o3 == 0 && on_segment(q0, q1, p0)) || (o4 == 0 && on_segment(q0, q1, p1)))
    return Contact::touch;
  return Contact::none;
}

}  // namespace

std::vector<V2> clean_polygon(const Polygon& poly) {
  const std::vector<V2>& in = poly.vertices;
  if (in.size() < 3) fail("vertices", "expected at least 3 vertices, got " + std::to_string(in.size()));
  // The ring, and for each of its vertices the index of the input vertex it came from.
  std::vector<V2> v;
  std::vector<std::size_t> from;
  v.reserve(in.size());
  from.reserve(in.size());
  for (std::size_t k = 0; k < in.size(); ++k) {
    const V2& p = in[k];
    if (!p.allFinite())
      fail(index_field("vertices", k), "not a finite point (" + num_text(p.x()) + ", " + num_text(p.y()) + ")");
    if (v.empty() || p != v.back()) {
      v.push_back(p);
      from.push_back(k);
    }
  }
  while (v.size() > 1 && v.front() == v.back()) {
    v.pop_back();
    from.pop_back();
  }
  // Drop vertices in the middle of a straight run (keeps the region).
  for (bool changed = true; changed && v.size() >= 3;) {
    changed = false;
    for (std::size_t i = 0; i < v.size() && v.size() >= 3; ++i) {
      const V2& prev = v[(i + v.size() - 1) % v.size()];
      const V2& next = v[(i + 1) % v.size()];
      if (orient(prev, v[i], next) == 0.0 && (v[i] - prev).dot(next - v[i]) > 0.0) {
        v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
        from.erase(from.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
      }
    }
  }
  if (v.size() < 3)
    fail("vertices", "needs at least 3 distinct, non-collinear vertices, got " + std::to_string(v.size()) +
                         " after dropping repeated and collinear ones");
  // Simple: no vertex where the boundary turns straight back, no two
  // non-adjacent edges that cross or touch (edges named by input indices).
  const std::size_t n = v.size();
  auto edge = [&](std::size_t i) { return std::to_string(from[i]) + "-" + std::to_string(from[(i + 1) % n]); };
  for (std::size_t i = 0; i < n; ++i) {
    const V2& a0 = v[i];
    const V2& a1 = v[(i + 1) % n];
    const V2& a2 = v[(i + 2) % n];
    if (orient(a0, a1, a2) == 0.0 && (a1 - a0).dot(a2 - a1) < 0.0)
      fail("vertices", "self-intersecting (the boundary doubles back at vertices[" + std::to_string(from[(i + 1) % n]) +
                           "])");
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      const Contact c = edge_contact(a0, a1, v[j], v[(j + 1) % n]);
      if (c != Contact::none)
        fail("vertices", "self-intersecting (edge " + edge(i) + (c == Contact::cross ? " crosses" : " touches") +
                             " edge " + edge(j) + ")");
    }
  }
  double area2 = 0.0;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) area2 += cross2(v[j], v[i]);
  if (!(area2 != 0.0 && std::isfinite(area2)))
    fail("vertices", area2 == 0.0 ? "zero area" : "area is not finite (coordinates too large)");
  if (area2 < 0.0) std::reverse(v.begin(), v.end());
  return v;
}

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
    if (!clipped) return {};
  }
  if (orient(v[ring[0]], v[ring[1]], v[ring[2]]) > 0.0) tris.push_back({ring[0], ring[1], ring[2]});
  return tris;
}

}  // namespace sbmpc::collision::detail
