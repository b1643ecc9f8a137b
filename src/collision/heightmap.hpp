#pragma once
/// \file
/// Heightmap terrain (3D worlds): validation, the fast path's per-cell
/// column test and the closed boundary mesh the FCL reference path wraps in
/// a BVH (built only when the reference path is first queried). Private to
/// src/collision; no FCL here.
///
/// Fast path: one broad-phase item per heightmap cell, standing for the
/// column P between `base` and the cell's two surface triangles. The segment
/// meets P iff, on the part of it whose x-y projection lies in one
/// triangle's projection (an interval of t, clipped against the three edge
/// lines: orient() is affine in t), both "z(t) below the triangle's plane"
/// and "z(t) >= base" hold somewhere (both affine in t):
/// distance::segment_column_hit, exact, with no sampling along the segment.
/// With a vehicle radius r > 0 and no intersection, the distance to the
/// terrain solid K is the distance to its boundary, which is covered by the
/// cells' top triangles, the outer side faces (skirts) of the footprint's
/// border cells and the cells' bottom squares; each is tested with the exact
/// segment-triangle distance or the exact segment-AABB distance (bottom).
/// Interior vertical faces between cells lie inside K and are not needed.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sbmpc/collision/distance.hpp>
#include <sbmpc/collision/world.hpp>
#include <vector>

namespace sbmpc::collision::detail {

/// Rows, columns and depth range of a validated heightmap.
struct TerrainShape {
  std::size_t rows = 0;
  std::size_t cols = 0;
  double z_min = std::numeric_limits<double>::infinity();
  double z_max = -std::numeric_limits<double>::infinity();
};

/// Validates `t` for World::add. \throws std::invalid_argument naming the
/// field ("depths", "depths[i]", "depths[i][j]", "cell", "origin[k]", "base").
TerrainShape check_heightmap(const Heightmap& t);

/// The closed boundary of a heightmap's solid as a triangle mesh, outward
/// faces counter-clockwise: the top surface (two triangles per cell, diagonal
/// (i, j)-(i+1, j+1)), the four skirts down to the base and the bottom.
struct TerrainMesh {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 3>> triangles;
};
TerrainMesh terrain_mesh(const Heightmap& t, double base);

/// The fast path's terrain data: every heightmap's depths and its cells.
struct TerrainCells {
  /// A heightmap: heights[first + i * cols + j] at (x0 + j cell, y0 + i cell).
  struct Terrain {
    double x0, y0, cell, base;
    std::uint32_t rows, cols, first;
  };
  /// One heightmap cell (i, j): the column between the base and its two triangles.
  struct Cell {
    std::uint32_t terrain, i, j;
    std::uint32_t outer;       ///< footprint sides on this cell: 1 y-min, 2 x-max, 4 y-max, 8 x-min
    Eigen::Vector3d lo, hi;    ///< inflated AABB
  };

  std::vector<Terrain> terrains;
  std::vector<Cell> cells;
  std::vector<double> heights;

  void clear() {
    terrains.clear();
    cells.clear();
    heights.clear();
  }

  /// Adds the cells of `hm` (with resolved base `base`). For each cell,
  /// add_item(index, lo, hi) registers the AABB cell square x [base, highest
  /// corner] with the broad phase and returns it inflated.
  template <class AddItem>
  void add(const Heightmap& hm, double base, AddItem&& add_item) {
    Terrain t{hm.origin.x(),
              hm.origin.y(),
              hm.cell,
              base,
              static_cast<std::uint32_t>(hm.depths.size()),
              static_cast<std::uint32_t>(hm.depths[0].size()),
              static_cast<std::uint32_t>(heights.size())};
    for (const auto& row : hm.depths) heights.insert(heights.end(), row.begin(), row.end());
    const auto ti = static_cast<std::uint32_t>(terrains.size());
    terrains.push_back(t);
    for (std::uint32_t i = 0; i + 1 < t.rows; ++i) {
      for (std::uint32_t j = 0; j + 1 < t.cols; ++j) {
        const double* h = &heights[t.first + i * t.cols + j];
        const double top = std::max({h[0], h[1], h[t.cols], h[t.cols + 1]});
        const Eigen::Vector3d lo(t.x0 + static_cast<double>(j) * t.cell, t.y0 + static_cast<double>(i) * t.cell, base);
        const Eigen::Vector3d hi(t.x0 + static_cast<double>(j + 1) * t.cell, t.y0 + static_cast<double>(i + 1) * t.cell,
                                 top);
        std::uint32_t outer = 0;
        if (i == 0) outer |= 1u;
        if (j + 2 == t.cols) outer |= 2u;
        if (i + 2 == t.rows) outer |= 4u;
        if (j == 0) outer |= 8u;
        const auto idx = static_cast<std::uint32_t>(cells.size());
        const Eigen::AlignedBox3d box = add_item(idx, lo, hi);
        cells.push_back({ti, i, j, outer, box.min(), box.max()});
      }
    }
  }

  /// Is the segment a-b (a point when a == b) within sqrt(r2) of cell k's
  /// column (see the file comment)? Exact.
  [[nodiscard]] bool hit(std::uint32_t k, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r2) const {
    using V3 = Eigen::Vector3d;
    const Cell& c = cells[k];
    for (int i = 0; i < 3; ++i)
      if (std::max(a[i], b[i]) < c.lo[i] || std::min(a[i], b[i]) > c.hi[i]) return false;
    const Terrain& t = terrains[c.terrain];
    const double* h = &heights[t.first + c.i * t.cols + c.j];
    const double x0 = t.x0 + static_cast<double>(c.j) * t.cell;
    const double y0 = t.y0 + static_cast<double>(c.i) * t.cell;
    const double x1 = t.x0 + static_cast<double>(c.j + 1) * t.cell;
    const double y1 = t.y0 + static_cast<double>(c.i + 1) * t.cell;
    const V3 p00(x0, y0, h[0]);
    const V3 p10(x1, y0, h[1]);
    const V3 p01(x0, y1, h[t.cols]);
    const V3 p11(x1, y1, h[t.cols + 1]);
    if (distance::segment_column_hit(a, b, p00, p10, p11, t.base) ||
        distance::segment_column_hit(a, b, p00, p11, p01, t.base))
      return true;
    if (r2 <= 0.0) return false;
    if (distance::segment_triangle_within(a, b, p00, p10, p11, r2) ||
        distance::segment_triangle_within(a, b, p00, p11, p01, r2))
      return true;
    // Bottom square at the base (a flat box) and the footprint's outer skirts.
    const V3 bottom(0.5 * (x0 + x1), 0.5 * (y0 + y1), t.base);
    const V3 half(0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.0);
    if (distance::segment_aabb_within<3>(V3(a - bottom), V3(b - bottom), half, r2)) return true;
    auto skirt = [&](const V3& e0, const V3& e1) {
      const V3 f0(e0.x(), e0.y(), t.base);
      const V3 f1(e1.x(), e1.y(), t.base);
      return distance::segment_triangle_within(a, b, e0, e1, f1, r2) ||
             distance::segment_triangle_within(a, b, e0, f1, f0, r2);
    };
    if ((c.outer & 1u) && skirt(p00, p10)) return true;
    if ((c.outer & 2u) && skirt(p10, p11)) return true;
    if ((c.outer & 4u) && skirt(p11, p01)) return true;
    if ((c.outer & 8u) && skirt(p01, p00)) return true;
    return false;
  }
};

}  // namespace sbmpc::collision::detail
