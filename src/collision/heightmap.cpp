/// \file
/// Heightmap validation, the surface formula, and the boundary mesh.
#include "heightmap.hpp"

#include <cmath>
#include <string>

#include "field_error.hpp"

namespace sbmpc::collision {

namespace detail {

TerrainShape check_heightmap(const Heightmap& t) {
  TerrainShape g;
  const std::string shape = "at least 2 x 2 depths (rows of numbers)";
  g.rows = t.depths.size();
  if (g.rows < 2) fail("depths", shape + ", got " + std::to_string(g.rows) + " row(s)");
  g.cols = t.depths[0].size();
  if (g.cols < 2) fail("depths", shape + ", got " + std::to_string(g.cols) + " depth(s) in depths[0]");
  if (g.rows * g.cols > Heightmap::max_depths)
    fail("depths", "more than " + std::to_string(Heightmap::max_depths) + " depths (" + std::to_string(g.rows) +
                       " x " + std::to_string(g.cols) + ")");
  for (std::size_t i = 0; i < g.rows; ++i) {
    const auto& row = t.depths[i];
    const std::string field = index_field("depths", i);
    if (row.size() != g.cols)
      fail(field, "rows must all have the same length: expected " + std::to_string(g.cols) +
                      " numbers as in depths[0], got " + std::to_string(row.size()));
    for (std::size_t j = 0; j < g.cols; ++j) {
      const double z = row[j];
      if (!std::isfinite(z)) fail(index_field(field, j), "not a finite number, got " + num_text(z));
      g.z_min = std::min(g.z_min, z);
      g.z_max = std::max(g.z_max, z);
    }
  }
  require_finite(t.cell, "cell");
  if (!(t.cell > 0.0)) fail("cell", "must be > 0, got " + num_text(t.cell));
  require_finite_entries(t.origin, "origin");
  if (t.base) {
    require_finite(*t.base, "base");
    if (*t.base > g.z_min)
      fail("base", "above the lowest depth (" + num_text(*t.base) + " > " + num_text(g.z_min) +
                       "); the solid lies between base and the surface");
  }
  return g;
}

TerrainMesh terrain_mesh(const Heightmap& t, double base) {
  const std::size_t rows = t.depths.size();
  const std::size_t cols = t.depths[0].size();
  TerrainMesh m;
  m.points.reserve(2 * rows * cols);
  for (const bool bottom : {false, true})  // the surface vertices, then the same (x, y) at the base
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t j = 0; j < cols; ++j)
        m.points.emplace_back(t.origin.x() + static_cast<double>(j) * t.cell,
                              t.origin.y() + static_cast<double>(i) * t.cell, bottom ? base : t.depths[i][j]);
  auto top = [cols](std::size_t i, std::size_t j) { return static_cast<int>(i * cols + j); };
  const int below = static_cast<int>(rows * cols);
  auto& tris = m.triangles;
  for (std::size_t i = 0; i + 1 < rows; ++i) {
    for (std::size_t j = 0; j + 1 < cols; ++j) {
      const int v00 = top(i, j), v10 = top(i, j + 1), v01 = top(i + 1, j), v11 = top(i + 1, j + 1);
      tris.push_back({v00, v10, v11});
      tris.push_back({v00, v11, v01});
      tris.push_back({v00 + below, v11 + below, v10 + below});
      tris.push_back({v00 + below, v01 + below, v11 + below});
    }
  }
  auto skirt = [&](int v, int w) {
    tris.push_back({v, w, w + below});
    tris.push_back({v, w + below, v + below});
  };
  for (std::size_t j = 0; j + 1 < cols; ++j) {
    skirt(top(0, j), top(0, j + 1));
    skirt(top(rows - 1, j + 1), top(rows - 1, j));
  }
  for (std::size_t i = 0; i + 1 < rows; ++i) {
    skirt(top(i + 1, 0), top(i, 0));
    skirt(top(i, cols - 1), top(i + 1, cols - 1));
  }
  return m;
}

}  // namespace detail

double Heightmap::height(double x, double y) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (depths.size() < 2 || depths[0].size() < 2 || !(cell > 0.0)) return nan;
  const std::size_t rows = depths.size();
  const std::size_t cols = depths[0].size();
  const double fx = (x - origin.x()) / cell;
  const double fy = (y - origin.y()) / cell;
  if (!(fx >= 0.0 && fx <= static_cast<double>(cols - 1) && fy >= 0.0 && fy <= static_cast<double>(rows - 1)))
    return nan;
  const std::size_t j = std::min(static_cast<std::size_t>(fx), cols - 2);
  const std::size_t i = std::min(static_cast<std::size_t>(fy), rows - 2);
  if (depths[i].size() != cols || depths[i + 1].size() != cols) return nan;
  const double u = fx - static_cast<double>(j);
  const double v = fy - static_cast<double>(i);
  const double h00 = depths[i][j], h10 = depths[i][j + 1], h01 = depths[i + 1][j], h11 = depths[i + 1][j + 1];
  if (u >= v) return h00 + u * (h10 - h00) + v * (h11 - h10);  // triangle (i,j) (i,j+1) (i+1,j+1)
  return h00 + u * (h11 - h01) + v * (h01 - h00);              // triangle (i,j) (i+1,j+1) (i+1,j)
}

double Heightmap::resolved_base() const {
  if (base) return *base;
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& row : depths)
    for (const double z : row) lowest = std::min(lowest, z);
  return std::isfinite(lowest) ? lowest - 1.0 : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace sbmpc::collision
