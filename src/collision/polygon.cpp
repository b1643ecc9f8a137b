/// \file
/// Polygon validation (simple, non-degenerate rings) and ear clipping.
#include "polygon.hpp"

#include <algorithm>
#include <array>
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
  // Drop vertices in the middle of a straight run (keeps the region), in one
  // pass with a stack, then across the closing edge (linear time).
  auto middle = [](const V2& prev, const V2& p, const V2& next) {
    return orient(prev, p, next) == 0.0 && (p - prev).dot(next - p) > 0.0;
  };
  {
    std::vector<V2> kept;
    std::vector<std::size_t> kept_from;
    kept.reserve(v.size());
    kept_from.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      while (kept.size() >= 2 && middle(kept[kept.size() - 2], kept.back(), v[i])) {
        kept.pop_back();
        kept_from.pop_back();
      }
      kept.push_back(v[i]);
      kept_from.push_back(from[i]);
    }
    std::size_t head = 0;  // vertices dropped at the front
    for (bool changed = true; changed && kept.size() - head >= 3;) {
      changed = false;
      if (middle(kept[kept.size() - 2], kept.back(), kept[head])) {
        kept.pop_back();
        kept_from.pop_back();
        changed = true;
      } else if (middle(kept.back(), kept[head], kept[head + 1])) {
        ++head;
        changed = true;
      }
    }
    v.assign(kept.begin() + static_cast<std::ptrdiff_t>(head), kept.end());
    from.assign(kept_from.begin() + static_cast<std::ptrdiff_t>(head), kept_from.end());
  }
  if (v.size() < 3)
    fail("vertices", "needs at least 3 distinct, non-collinear vertices, got " + std::to_string(v.size()) +
                         " after dropping repeated and collinear ones");
  // Simple: no vertex where the boundary turns straight back, no two
  // non-adjacent edges that cross or touch (edges named by input indices).
  // The first failure in the order (i, then its pairs (i, j > i + 1)) is
  // reported. Pairs are found through a uniform grid of about n cells over the
  // polygon's bounding box: two edges that meet share a point, which lies in a
  // cell that both edges' box ranges cover, so testing the pairs listed
  // together in some cell finds every contact (near-linear for ordinary
  // polygons instead of n^2 / 2 pair tests).
  const std::size_t n = v.size();
  auto edge = [&](std::size_t i) { return std::to_string(from[i]) + "-" + std::to_string(from[(i + 1) % n]); };
  std::size_t back_at = n;  // first i whose boundary doubles back at vertex i + 1
  for (std::size_t i = 0; i < n && back_at == n; ++i) {
    const V2& a0 = v[i];
    const V2& a1 = v[(i + 1) % n];
    const V2& a2 = v[(i + 2) % n];
    if (orient(a0, a1, a2) == 0.0 && (a1 - a0).dot(a2 - a1) < 0.0) back_at = i;
  }
  std::size_t best_i = n, best_j = n;
  Contact best_c = Contact::none;
  {
    V2 lo = v[0], hi = v[0];
    for (const V2& p : v) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const auto side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
    std::array<std::size_t, 2> cells{};
    std::array<double, 2> inv{};
    for (int k = 0; k < 2; ++k) {
      const double w = hi[k] - lo[k];
      cells[static_cast<std::size_t>(k)] = w > 0.0 && std::isfinite(w) ? side : 1;
      inv[static_cast<std::size_t>(k)] = w > 0.0 && std::isfinite(w) ? static_cast<double>(side) / w : 0.0;
    }
    auto cell_of = [&](double x, int k) {
      const auto kk = static_cast<std::size_t>(k);
      const double f = std::floor((x - lo[k]) * inv[kk]);
      return static_cast<std::size_t>(std::clamp(f, 0.0, static_cast<double>(cells[kk] - 1)));
    };
    auto for_cells = [&](std::size_t i, auto&& fn) {
      const V2& p = v[i];
      const V2& q = v[(i + 1) % n];
      const std::size_t x0 = cell_of(std::min(p.x(), q.x()), 0), x1 = cell_of(std::max(p.x(), q.x()), 0);
      const std::size_t y0 = cell_of(std::min(p.y(), q.y()), 1), y1 = cell_of(std::max(p.y(), q.y()), 1);
      for (std::size_t y = y0; y <= y1; ++y)
        for (std::size_t x = x0; x <= x1; ++x) fn(y * cells[0] + x);
    };
    const std::size_t total = cells[0] * cells[1];
    std::vector<std::size_t> start(total + 1, 0);
    for (std::size_t i = 0; i < n; ++i) for_cells(i, [&](std::size_t c) { ++start[c + 1]; });
    for (std::size_t c = 0; c < total; ++c) start[c + 1] += start[c];
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    std::vector<std::size_t> items(start[total]);
    for (std::size_t i = 0; i < n; ++i) for_cells(i, [&](std::size_t c) { items[fill[c]++] = i; });
    for (std::size_t c = 0; c < total; ++c) {
      for (std::size_t a = start[c]; a < start[c + 1]; ++a) {
        for (std::size_t b = a + 1; b < start[c + 1]; ++b) {
          std::size_t i = items[a], j = items[b];
          if (i > j) std::swap(i, j);
          if (j < i + 2 || (i == 0 && j == n - 1)) continue;  // adjacent (also through the closing edge)
          if (i > best_i || (i == best_i && j >= best_j)) continue;
          const Contact ct = edge_contact(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]);
          if (ct == Contact::none) continue;
          best_i = i;
          best_j = j;
          best_c = ct;
        }
      }
    }
  }
  if (back_at < n && back_at <= best_i)
    fail("vertices", "self-intersecting (the boundary doubles back at vertices[" +
                         std::to_string(from[(back_at + 1) % n]) + "])");
  if (best_i < n)
    fail("vertices", "self-intersecting (edge " + edge(best_i) + (best_c == Contact::cross ? " crosses" : " touches") +
                         " edge " + edge(best_j) + ")");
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
