#pragma once
/// \file
/// One obstacle of World's registry (World::Impl::entries) with what add()
/// derived from it, and the small vocabulary src/collision/ shares (vector
/// aliases, the overload set for std::visit). Private to src/collision.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <sbmpc/collision/world.hpp>
#include <type_traits>
#include <variant>
#include <vector>

namespace sbmpc::collision::detail {

template <int D>
using V = Eigen::Matrix<double, D, 1>;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

constexpr double inf = std::numeric_limits<double>::infinity();

template <class... F>
struct overloaded : F... {
  using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;

/// One obstacle in the registry, with everything derived from it at add().
struct Entry {
  Obstacle shape;             ///< as added (a Heightmap alternative for terrain)
  double terrain_base = 0.0;  ///< heightmaps: the resolved base
  double terrain_top = 0.0;   ///< heightmaps: the highest depth
  bool alive = false;
  Eigen::AlignedBox3d bounds;  ///< inflated by the vehicle radius
  std::vector<V2> ring;        ///< polygons: cleaned counter-clockwise vertices

  /// The terrain, or nullptr if this entry is another kind of obstacle.
  [[nodiscard]] const Heightmap* terrain() const { return std::get_if<Heightmap>(&shape); }

  // Eigen's fixed-size members do not declare their moves noexcept; they cannot throw.
  Entry() = default;
  Entry(const Entry&) = default;
  Entry& operator=(const Entry&) = default;
  Entry(Entry&&) noexcept = default;
  Entry& operator=(Entry&&) noexcept = default;
  ~Entry() = default;
};
// World::add appends to a vector of these: moved, not copied, when it grows
// (a copy per entry per growth was a tenth of loading 200 000 spheres).
static_assert(std::is_nothrow_move_constructible_v<Entry>);

}  // namespace sbmpc::collision::detail
