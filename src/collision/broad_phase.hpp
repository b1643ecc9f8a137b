#pragma once
/// \file
/// The fast path's broad phase: a uniform grid over the obstacles' inflated
/// AABBs. Cell c lists, in items[start[c], mid[c]), the items whose inflated
/// AABB meets the cell ("core", enough for points), followed in
/// [mid[c], start[c+1]) by those that meet only the cell grown by `reach` on
/// every side. A segment whose Chebyshev half-length is <= reach lies in the
/// grown cell of its midpoint, so it needs that one list and no
/// de-duplication; a longer one is split into such pieces, each checked
/// exactly. Queries take the narrow phase as a callable and are forced
/// inline into World's query methods (no virtual or extra calls, as when
/// grid and narrow phase were one class); they do not allocate. Private to src/collision.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sbmpc/base/types.hpp>
#include <utility>
#include <vector>

namespace sbmpc::collision::detail {

template <int D>
struct UniformGrid {
  using Box = Eigen::AlignedBox<double, D>;
  /// A narrow-phase item id (the caller's encoding) and its inflated AABB.
  using Item = std::pair<std::uint32_t, Box>;

  static constexpr int max_cells_per_axis = D == 2 ? 256 : 64;
  /// World::add rejects an obstacle whose inflated AABB reaches beyond +-max_coordinate, so
  /// that sizes, cells and reaches are finite.
  static constexpr double max_coordinate = 1e300;

  bool empty = true;
  Vec<D> lo = Vec<D>::Zero();
  double inv_cell = 0.0;
  double reach = 0.0;
  std::array<int, D> n{};
  std::vector<std::uint32_t> start;
  std::vector<std::uint32_t> mid;
  std::vector<std::uint32_t> items;

  /// Appends `item` with the AABB [lo_, hi_] grown by the vehicle radius r
  /// plus a small margin (so touching is never lost to rounding).
  static void push_inflated(std::vector<Item>& out, std::uint32_t item, Vec<D> lo_, Vec<D> hi_, double r) {
    for (int i = 0; i < D; ++i) {
      const double margin = r + 1e-9 + 1e-12 * std::max(std::abs(lo_[i]), std::abs(hi_[i]));
      lo_[i] -= margin;
      hi_[i] += margin;
    }
    out.emplace_back(item, Box(lo_, hi_));
  }

  /// Rebuilds the grid over `aabbs` (allocates).
  void build(const std::vector<Item>& aabbs);

  [[nodiscard]] std::size_t cell_index(const std::array<int, D>& c) const {
    std::size_t idx = static_cast<std::size_t>(c[D - 1]);
    for (int i = D - 2; i >= 0; --i) idx = idx * static_cast<std::size_t>(n[i]) + static_cast<std::size_t>(c[i]);
    return idx;
  }

  /// Cell coordinate along axis i, unclamped (may be < 0 or >= n[i]).
  [[nodiscard]] double cell_coord(const Vec<D>& p, int i) const { return (p[i] - lo[i]) * inv_cell; }

  /// True if hit(item, p) is false for every core item of p's cell.
  template <class Hit>
  [[nodiscard, gnu::always_inline]] bool point_free(const Vec<D>& p, const Hit& hit) const {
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
      if (hit(items[k], p)) return false;
    return true;
  }

  /// A segment no longer than 2 * reach along any axis: one grown-cell list.
  template <class Hit>
  [[nodiscard, gnu::always_inline]] bool short_segment_free(const Vec<D>& a, const Vec<D>& b, const Hit& hit) const {
    const Vec<D> m = 0.5 * (a + b);
    std::array<int, D> c{};
    for (int i = 0; i < D; ++i) {
      const double f = cell_coord(m, i);
      if (!(f >= 0.0 && f < static_cast<double>(n[i]))) return true;  // beyond every grown AABB
      c[i] = std::min(static_cast<int>(f), n[i] - 1);
    }
    const std::size_t cell = cell_index(c);
    for (std::uint32_t k = start[cell], end = start[cell + 1]; k < end; ++k)
      if (hit(items[k], a, b)) return false;
    return true;
  }

  /// True if hit(item, pa, pb) is false for every piece pa-pb of a-b and
  /// every item listed for that piece.
  template <class Hit>
  [[nodiscard, gnu::always_inline]] bool segment_free(const Vec<D>& a, const Vec<D>& b, const Hit& hit) const {
    if (empty) return true;
    if (!a.allFinite() || !b.allFinite()) return false;
    const Vec<D> d = b - a;
    if (d.cwiseAbs().maxCoeff() <= 2.0 * reach) return short_segment_free(a, b, hit);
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
    Vec<D> pa = t0 == 0.0 ? a : Vec<D>(a + t0 * d);
    for (int k = 1; k <= pieces; ++k) {
      const Vec<D> pb = (k == pieces && t1 == 1.0) ? b : Vec<D>(a + (t0 + k * step) * d);
      if (!short_segment_free(pa, pb, hit)) return false;
      pa = pb;
    }
    return true;
  }
};

// build() is defined in broad_phase.cpp, instantiated there for D = 2 and 3.
// (No `extern template` here: GCC would then stop inlining cell_index /
// cell_coord into the query loops.)

}  // namespace sbmpc::collision::detail
