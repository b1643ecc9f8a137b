#pragma once
/// \file
/// The fast path's broad phase: a uniform grid over the obstacles' inflated
/// AABBs. Cell c lists, in items[start[c], mid[c]), the items whose inflated
/// AABB meets the cell ("core", enough for points), followed in
/// [mid[c], start[c+1]) by those that meet only the cell grown by `reach` on
/// every side. A segment whose Chebyshev half-length is <= reach lies in the
/// grown cell of its midpoint, so it needs that one list and no
/// de-duplication; a longer one is split into such pieces, each checked
/// exactly. A polyline (path_free: the integration states of a whole edge)
/// first gathers the items whose inflated AABB meets the polyline's AABB
/// from the core lists of the cells that AABB covers (in small worlds too:
/// testing every item's box instead made Table 4.4's mean plan 1.06-1.8x
/// and Table 4.3's median 1.06-1.18x slower); with none it is free without a
/// narrow-phase call, otherwise each segment tests only the gathered items
/// whose box meets the segment's AABB. Cells list items by their index in
/// build()'s input; `ids` maps it to the caller's encoding and `boxes` holds
/// its inflated AABB.
/// Queries take the narrow phase as a callable and are forced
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
  std::vector<std::uint32_t> items;  ///< indices into ids / boxes
  std::vector<std::uint32_t> ids;    ///< the caller's item id, by index
  std::vector<Box> boxes;            ///< the inflated AABB, by index

  /// path_free() gathers at most this many items; beyond it, it checks the
  /// polyline segment by segment (the same answers).
  static constexpr std::size_t max_gathered = 64;
  /// path_free() reads the core lists of at most this many cells.
  static constexpr std::size_t max_path_cells = 256;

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
      if (hit(ids[items[k]], p)) return false;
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
      if (hit(ids[items[k]], a, b)) return false;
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

  /// `box` meets the box [lo_, hi_] (both closed).
  [[nodiscard, gnu::always_inline]] static bool overlap(const Box& box, const Vec<D>& lo_, const Vec<D>& hi_) {
    for (int i = 0; i < D; ++i)
      if (box.min()[i] > hi_[i] || box.max()[i] < lo_[i]) return false;
    return true;
  }

  /// True if segment_free(p[i-1], p[i], hit) holds for every segment of the
  /// polyline p (n >= 2 points; the same answers, see the file comment: a
  /// narrow-phase hit lies inside the item's inflated AABB, which then meets
  /// the polyline's AABB and the segment's).
  template <class Hit>
  [[nodiscard, gnu::always_inline]] bool path_free(const Vec<D>* p, std::size_t count, const Hit& hit) const {
    if (empty || count < 2) return true;
    Vec<D> plo = p[0], phi = p[0];
    bool finite = p[0].allFinite();
    for (std::size_t k = 1; k < count; ++k) {
      plo = plo.cwiseMin(p[k]);
      phi = phi.cwiseMax(p[k]);
      finite = finite && p[k].allFinite();
    }
    if (!finite) return false;  // as segment_free
    std::array<std::uint32_t, max_gathered> found;  // [0, n_found) is written before it is read
    std::size_t n_found = 0;
    auto per_segment = [&] {
      for (std::size_t k = 1; k < count; ++k)
        if (!segment_free(p[k - 1], p[k], hit)) return false;
      return true;
    };
    std::array<int, D> c0{}, c1{};
    std::size_t cells = 1;
    for (int i = 0; i < D; ++i) {
      const double f0 = cell_coord(plo, i), f1 = cell_coord(phi, i);
      if (f1 < 0.0 || f0 >= static_cast<double>(n[i])) return true;  // beyond every AABB
      c0[i] = f0 <= 0.0 ? 0 : static_cast<int>(f0);
      c1[i] = f1 >= static_cast<double>(n[i] - 1) ? n[i] - 1 : static_cast<int>(f1);
      cells *= static_cast<std::size_t>(c1[i] - c0[i] + 1);
    }
    if (cells > max_path_cells) return per_segment();
    std::array<int, D> c = c0;
    for (;;) {
      const std::size_t cell = cell_index(c);
      for (std::uint32_t k = start[cell], end = mid[cell]; k < end; ++k) {
        const std::uint32_t j = items[k];
        if (!overlap(boxes[j], plo, phi)) continue;
        bool seen = false;
        for (std::size_t q = 0; q < n_found && !seen; ++q) seen = found[q] == j;
        if (seen) continue;
        if (n_found == max_gathered) return per_segment();
        found[n_found++] = j;
      }
      int i = 0;
      for (; i < D; ++i) {
        if (++c[i] <= c1[i]) break;
        c[i] = c0[i];
      }
      if (i == D) break;
    }
    if (n_found == 0) return true;
    for (std::size_t k = 1; k < count; ++k) {
      const Vec<D>& a = p[k - 1];
      const Vec<D>& b = p[k];
      if ((b - a).cwiseAbs().maxCoeff() > 2.0 * reach) {  // long: exactly segment_free's pieces
        if (!segment_free(a, b, hit)) return false;
        continue;
      }
      const Vec<D> slo = a.cwiseMin(b), shi = a.cwiseMax(b);
      for (std::size_t q = 0; q < n_found; ++q)
        if (overlap(boxes[found[q]], slo, shi) && hit(ids[found[q]], a, b)) return false;
    }
    return true;
  }
};

// build() is defined in broad_phase.cpp, instantiated there for D = 2 and 3.
// (No `extern template` here: GCC would then stop inlining cell_index /
// cell_coord into the query loops.)

}  // namespace sbmpc::collision::detail
