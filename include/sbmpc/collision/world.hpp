#pragma once
/// \file
/// The obstacle world: spheres, yawed boxes, extruded polygons and (3D)
/// heightmap terrain, checked
/// against the vehicle sphere at a point or swept along a straight segment
/// (two consecutive integration states, sec. 3.3 of the dissertation).
///
/// Two query paths answer the same question:
///  - the fast path (`point_free`, `segment_free`): a uniform grid over the
///    obstacles' inflated bounding boxes as broad phase, closed-form exact
///    distances as narrow phase (the kernels are public, in
///    <sbmpc/collision/distance.hpp>); allocation-free, no virtual calls;
///  - the reference path (`point_free_fcl`, `segment_free_fcl`): FCL shapes
///    (fcl::Sphered, fcl::Boxd; in 2D fcl::Cylinderd and tall boxes; polygons
///    as a union of convex triangular prisms from an ear-clipping
///    triangulation) held in an FCL DynamicAABBTree broad-phase manager,
///    queried with a sphere or capsule. Slower (100-300 ns per query), used
///    to validate the fast path (tests/test_collision.cpp) and as the place
///    where mesh geometry would go. Built lazily: no FCL geometry, manager,
///    triangulation or terrain BVH exists until the first `*_fcl` query
///    (see fcl_objects_built()), so a World used only through the fast path
///    never pays for FCL.
///
/// All fast-path narrow phases are exact, including the swept segment
/// against yawed boxes and against non-convex polygon prisms in 3D (no
/// conservative slab approximation at the prism rims).
///
/// This header does not include FCL (pimpl); the templated core can use a
/// World through the CollisionChecker concept without seeing FCL.
///
/// Seafloor terrain (`Heightmap`, 3D worlds only): a grid of depths turned
/// into a triangle mesh, the solid below it counting as inside. Fast path:
/// one grid item per heightmap cell, exact segment-vs-column test (see
/// src/collision/heightmap.hpp); reference path: an fcl::BVHModel<OBBRSS> of
/// the closed boundary mesh plus an FCL probe for queries wholly inside the
/// solid. Heightmap is the fourth alternative of `Obstacle` (so scenario
/// files can hold it); add(const Obstacle&) forwards it to
/// add(const Heightmap&), and obstacle() / heightmap() read it back.
///
/// Layout of the implementation (src/collision/): world.cpp holds the
/// registry, validates obstacles and answers the fast path (world_impl.hpp
/// is World's state, entry.hpp one obstacle of the registry, scene.hpp the
/// compiled obstacle set and its narrow phase); world_fcl.cpp answers the
/// *_fcl queries, in an object file of its own so that a program that never
/// calls them links no FCL code; broad_phase.* is the uniform grid;
/// polygon.* cleans, validates and triangulates polygons; heightmap.* holds
/// terrain validation, the per-cell fast path and the boundary mesh;
/// fcl_reference.* is the only place that includes FCL.
///
/// Extending the obstacle set further: add the aggregate below and append it
/// to the `Obstacle` variant, then give it a bounding box and validation in
/// world.cpp, an exact (or conservative) narrow-phase routine with its own
/// kind tag in world.cpp's Scene (kernels in distance.hpp), and an FCL
/// geometry in fcl_reference.cpp (a BVHModel for a mesh); every std::visit
/// over Obstacle (world.cpp, fcl_reference.cpp, src/io/scenario.cpp) is
/// exhaustive and must get a branch. No World member signature changes.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <sbmpc/base/collision.hpp>
#include <sbmpc/base/types.hpp>
#include <type_traits>
#include <variant>
#include <vector>

namespace sbmpc::collision {

/// A sphere (a circle of `radius` around (x, y) in a 2D world, z ignored).
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// A box with full edge lengths `size`, rotated by `yaw` [rad] about z
/// around its center (a rectangle in a 2D world, z ignored).
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< full edge lengths
  double yaw = 0.0;
};

/// A simple polygon (convex or not, either winding, no repeated closing
/// vertex needed) in the x-y plane, extruded over z in [z_min, z_max] in a
/// 3D world; the z range is ignored in a 2D world.
struct Polygon {
  std::vector<Eigen::Vector2d> vertices;
  double z_min = 0.0;
  double z_max = 0.0;
};

/// Seafloor terrain from a grid of depths (3D worlds only).
///
/// `depths[i][j]` is the height z of the terrain surface at
/// (x, y) = (origin.x() + j * cell, origin.y() + i * cell): row i runs along x
/// at y = origin.y() + i * cell (rows >= 2, all of the same length cols >= 2).
/// Each grid cell is split into two triangles along its diagonal from
/// (i, j) to (i + 1, j + 1), giving a continuous piecewise-linear surface
/// z = h(x, y) over the footprint [x0, x0 + (cols-1) cell] x [y0, y0 + (rows-1) cell].
///
/// The obstacle is the solid between the flat bottom `base` and the surface:
/// a point is inside when its (x, y) lies in the footprint and
/// base <= z <= h(x, y) ("below the terrain surface is inside"); outside
/// the footprint there is nothing. The default base is 1 m below the lowest
/// depth; choose one below anything the vehicle can reach (e.g. the
/// state bounds' z minimum) so nothing passes underneath.
struct Heightmap {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< (x, y) of depths[0][0]
  double cell = 1.0;                                 ///< grid spacing in x and y [m], > 0
  std::vector<std::vector<double>> depths;           ///< rows (along y) of heights z [m]
  std::optional<double> base;                        ///< bottom of the solid (default: min depth - 1 m)
  /// World::add rejects a heightmap with more depths than this.
  static constexpr std::size_t max_depths = std::size_t{1} << 24;

  /// The surface height h(x, y) on the triangulated surface, or NaN outside
  /// the footprint (and for an ill-formed grid).
  [[nodiscard]] double height(double x, double y) const;
  /// base, or its default.
  [[nodiscard]] double resolved_base() const;
};

/// Any obstacle. New alternatives may be appended in later versions (a
/// Heightmap is valid in 3D worlds only).
using Obstacle = std::variant<Sphere, Box, Polygon, Heightmap>;

namespace detail {
template <class D>
void matrix_base_probe(const Eigen::MatrixBase<D>&);
}  // namespace detail

/// A fixed-size Eigen column-vector expression of size 2 or 3.
template <class T>
concept PositionExpression = requires(const T& t) {
  detail::matrix_base_probe(t);
}
&&T::ColsAtCompileTime == 1 && (T::RowsAtCompileTime == 2 || T::RowsAtCompileTime == 3);

/// The obstacle set of a scenario plus the vehicle radius, answering
/// "is the vehicle sphere free here / along this segment" queries.
///
/// Semantics: a query is *not free* when the distance from the point (or
/// from the segment a -> b) to some obstacle is <= vehicle_radius
/// (touching counts as collision). In a 2D world (dimension 2) obstacles
/// are infinite prisms along z; 3D queries on a 2D world use only (x, y).
/// In a 3D world a 2D query is evaluated in the plane z = 0.
///
/// Thread safety: the const queries may be called concurrently from any
/// number of threads. add() and remove() must not run concurrently with
/// anything else on the same World. The first query after add()/remove()
/// rebuilds the broad phase (under an internal lock, allocates); later
/// fast-path queries do not allocate. The first *_fcl query after
/// add()/remove() likewise brings the FCL reference path up to date; the
/// fast path never builds FCL objects. A moved-from World may only be
/// destroyed or assigned to.
class World {
 public:
  /// \param dimension 2 (planar world, obstacles extruded infinitely in z) or 3.
  /// \param vehicle_radius radius of the vehicle sphere [m], >= 0.
  /// \throws std::invalid_argument on a bad dimension or radius.
  explicit World(int dimension, double vehicle_radius = 0.0);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Adds an obstacle and returns its id (ids are never reused). A
  /// Heightmap alternative is forwarded to add(const Heightmap&).
  /// \throws std::invalid_argument on a negative or non-finite radius or
  ///         size, a non-finite center or yaw, a polygon with < 3 (distinct,
  ///         non-collinear) vertices, a non-finite vertex, zero area or
  ///         self-intersections, (3D world) a non-finite z range or
  ///         z_min > z_max, an extent (AABB grown by the vehicle radius)
  ///         reaching beyond +-1e300 ("radius", "size" or "vertices"), or an
  ///         invalid heightmap (see below). what() is
  ///         "<field>: <reason>", <field> being the obstacle's scenario-file
  ///         key relative to the obstacle ("radius", "center[1]", "size[0]",
  ///         "yaw", "vertices", "vertices[3]", "z_range", "z_range[0]", ...),
  ///         e.g. "radius: must be >= 0, got -1". The world is unchanged.
  std::size_t add(const Obstacle& obstacle);
  /// Adds a terrain obstacle and returns its id (shared id space with the
  /// other obstacles). \throws std::invalid_argument ("<field>: <reason>"
  /// as above) in a 2D world ("type"), for fewer than 2 x 2 depths or more
  /// than max_depths ("depths"), ragged rows ("depths[i]"), non-finite
  /// depths ("depths[i][j]"), a non-finite or non-positive cell ("cell"), a
  /// non-finite origin ("origin[k]"), a non-finite base or one above the
  /// lowest depth ("base"), an extent beyond +-1e300 ("cell").
  std::size_t add(const Heightmap& terrain);
  /// Removes obstacle `id`. \throws std::out_of_range if there is none.
  void remove(std::size_t id);
  /// Number of obstacles currently in the world.
  [[nodiscard]] std::size_t size() const;
  /// True if `id` names an obstacle currently in the world.
  [[nodiscard]] bool contains(std::size_t id) const;
  /// The obstacle `id` as it was added, a Heightmap alternative for terrain
  /// (the reference is valid until the next add() or remove()).
  /// \throws std::out_of_range.
  [[nodiscard]] const Obstacle& obstacle(std::size_t id) const;
  /// The terrain `id` as it was added, or nullptr if `id` is another kind of
  /// obstacle (valid until the next add() or remove()); the same as
  /// std::get_if<Heightmap>(&obstacle(id)). \throws std::out_of_range.
  [[nodiscard]] const Heightmap* heightmap(std::size_t id) const;
  /// Axis-aligned bounds of obstacle `id`, inflated by the vehicle radius.
  /// In a 2D world the z extent is (-inf, +inf). \throws std::out_of_range.
  [[nodiscard]] Eigen::AlignedBox3d bounds(std::size_t id) const;

  [[nodiscard]] int dimension() const;
  [[nodiscard]] double vehicle_radius() const;

  /// \return true if the vehicle sphere at `p` touches no obstacle (fast path).
  [[nodiscard]] bool point_free(const Eigen::Vector2d& p) const;
  [[nodiscard]] bool point_free(const Eigen::Vector3d& p) const;
  /// \return true if the vehicle sphere swept along the straight segment
  ///         a -> b touches no obstacle (fast path, exact).
  [[nodiscard]] bool segment_free(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  [[nodiscard]] bool segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  /// \return true if the vehicle sphere swept along the polyline
  ///         points[0] -> points[1] -> ... touches no obstacle: exactly the
  ///         conjunction of segment_free over its segments (point_free for one
  ///         point, true for none), answered with one broad-phase gathering
  ///         for the whole polyline (SBMPO checks an edge's integration
  ///         states with one call). Fast path, exact, allocation-free.
  [[nodiscard]] bool path_free(std::span<const Eigen::Vector2d> points) const;
  [[nodiscard]] bool path_free(std::span<const Eigen::Vector3d> points) const;

  /// Reference answers computed by FCL (fcl::collide through the broad-phase
  /// manager). The query shape is a sphere (point) or a capsule (segment)
  /// of radius max(vehicle_radius, thin_radius): for a point vehicle the
  /// capsule is 1e-7 m thick, so FCL may report contact up to that much
  /// early. FCL's GJK tolerance (1e-6) bounds the rest of the difference.
  /// Thread-safe; the first call after add()/remove() builds the FCL
  /// objects (see fcl_objects_built()); per-thread query objects are reused, never re-created,
  /// but fcl::collide itself allocates (about 8-20 times per query).
  [[nodiscard]] bool point_free_fcl(const Eigen::Vector2d& p) const;
  [[nodiscard]] bool point_free_fcl(const Eigen::Vector3d& p) const;
  [[nodiscard]] bool segment_free_fcl(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  [[nodiscard]] bool segment_free_fcl(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  /// Number of FCL collision objects built so far for the reference path
  /// (one per sphere / box / heightmap, one per triangle of a polygon;
  /// cumulative, never decreasing). 0 until the first *_fcl query: the
  /// FCL objects, the FCL manager, the polygons' triangulation and the
  /// terrain BVHs are built by the first *_fcl query after add() / remove()
  /// (under an internal lock, so concurrent const queries stay safe).
  [[nodiscard]] std::size_t fcl_objects_built() const;

  /// Radius of the FCL query shape used for a point vehicle (see above).
  static constexpr double thin_radius = 1e-7;

  /// Any fixed-size 2- or 3-vector expression (e.g. `x.head<2>()`, `a + b`),
  /// evaluated into a Vec<N> and passed to the overloads above.
  template <PositionExpression P>
  [[nodiscard]] bool point_free(const P& p) const {
    return point_free(Vec<P::RowsAtCompileTime>(p));
  }
  template <PositionExpression A, PositionExpression B>
  requires(A::RowsAtCompileTime == B::RowsAtCompileTime) [[nodiscard]] bool segment_free(const A& a, const B& b) const {
    return segment_free(Vec<A::RowsAtCompileTime>(a), Vec<A::RowsAtCompileTime>(b));
  }
  template <PositionExpression P>
  [[nodiscard]] bool point_free_fcl(const P& p) const {
    return point_free_fcl(Vec<P::RowsAtCompileTime>(p));
  }
  template <PositionExpression A, PositionExpression B>
  requires(A::RowsAtCompileTime == B::RowsAtCompileTime)
      [[nodiscard]] bool segment_free_fcl(const A& a, const B& b) const {
    return segment_free_fcl(Vec<A::RowsAtCompileTime>(a), Vec<A::RowsAtCompileTime>(b));
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// sbmpc::Vec<2> / Vec<3> are these very types, so the overloads above serve both.
static_assert(std::is_same_v<Vec<2>, Eigen::Vector2d> && std::is_same_v<Vec<3>, Eigen::Vector3d>);
static_assert(CollisionChecker<World, 2> && CollisionChecker<World, 3>);
static_assert(PathCollisionChecker<World, 2> && PathCollisionChecker<World, 3>);

}  // namespace sbmpc::collision
