#pragma once
/// \file
/// Polygon obstacles: validation and cleaning into the ring the fast path
/// uses, and the ear-clipping triangulation the FCL reference path builds
/// its convex prisms from (only when the reference path is first queried).
/// Private to src/collision.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <sbmpc/collision/world.hpp>
#include <vector>

namespace sbmpc::collision::detail {

/// The validated ring of `poly`: counter-clockwise, no repeated vertices and
/// no vertices in the middle of a straight run (the region is unchanged).
/// \throws std::invalid_argument "vertices: ..." / "vertices[k]: ..." for
///         fewer than 3 (distinct, non-collinear) vertices, a non-finite
///         vertex, a self-intersecting boundary or zero area.
std::vector<Eigen::Vector2d> clean_polygon(const Polygon& poly);

/// Ear-clipping triangulation of a ring from clean_polygon(): triangles as
/// counter-clockwise vertex index triples covering the polygon; empty if
/// floating-point degeneracy left no clippable ear.
std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<Eigen::Vector2d>& ring);

}  // namespace sbmpc::collision::detail
