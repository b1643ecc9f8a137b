// Collision world tests in FCL's style: small described scenarios with
// analytically known answers, then seeded random agreement between the
// fast path and the FCL reference path, allocation and thread checks.
#include "world_errors.hpp"
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <new>
#include <numbers>
#include <random>
#include <stdexcept>
#include <sbmpc/collision/world.hpp>
#include <string>
#include <thread>
#include <type_traits>
#include <variant>
#include <vector>

// ----------------------------------------------- allocation counting hook
// Replacing the global operator new/delete with malloc/free is valid; GCC's
// -Wmismatched-new-delete misfires on the replacement functions themselves.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using sbmpc::collision::Box;
using sbmpc::collision::Obstacle;
using sbmpc::collision::Polygon;
using sbmpc::collision::Sphere;
using sbmpc::collision::World;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

namespace {

constexpr double pi = std::numbers::pi;

/// Both paths must give `expected` (cases chosen away from FCL's tolerance).
template <class P>
void check_point(const World& w, const P& p, bool expected) {
  INFO("point " << p.transpose());
  CHECK(w.point_free(p) == expected);
  CHECK(w.point_free_fcl(p) == expected);
}
template <class A, class B>
void check_segment(const World& w, const A& a, const B& b, bool expected) {
  INFO("segment " << a.transpose() << " -> " << b.transpose());
  CHECK(w.segment_free(a, b) == expected);
  CHECK(w.segment_free_fcl(a, b) == expected);
}

/// World coordinates of a point given in the frame of a yawed box.
V2 box_to_world(const V2& center, double yaw, const V2& local) { return center + Eigen::Rotation2Dd(yaw) * local; }

/// A U-shaped polygon: base [0,3]x[0,1], arms [0,1]x[1,3] and [2,3]x[1,3];
/// the notch (1,2)x(1,3] is free.
Polygon u_shape(double z_min = 0.0, double z_max = 0.0, bool clockwise = false) {
  Polygon p{{V2(0, 0), V2(3, 0), V2(3, 3), V2(2, 3), V2(2, 1), V2(1, 1), V2(1, 3), V2(0, 3)}, z_min, z_max};
  if (clockwise) std::reverse(p.vertices.begin(), p.vertices.end());
  return p;
}

}  // namespace

static_assert(sbmpc::CollisionChecker<World, 2> && sbmpc::CollisionChecker<World, 3>);
static_assert(std::is_nothrow_move_constructible_v<World> && std::is_nothrow_move_assignable_v<World>);
static_assert(!std::is_copy_constructible_v<World> && !std::is_copy_assignable_v<World>);

TEST_CASE("world: construction is validated", "[collision]") {
  CHECK_THROWS_AS(World(1), std::invalid_argument);
  CHECK_THROWS_AS(World(4), std::invalid_argument);
  CHECK_THROWS_AS(World(2, -0.1), std::invalid_argument);
  CHECK_THROWS_AS(World(3, std::nan("")), std::invalid_argument);
  const World w(3, 0.5);
  CHECK(w.dimension() == 3);
  CHECK(w.vehicle_radius() == 0.5);
  CHECK(w.size() == 0);
  // An empty world is free everywhere.
  CHECK(w.point_free(V3(1, 2, 3)));
  CHECK(w.segment_free(V3(1, 2, 3), V3(-4, 5, 6)));
  CHECK(w.point_free_fcl(V3(1, 2, 3)));
  CHECK(w.segment_free_fcl(V3(1, 2, 3), V3(-4, 5, 6)));
}

TEST_CASE("world: invalid obstacles are rejected", "[collision]") {
  World w(3);
  CHECK_THROWS_AS(w.add(Sphere{V3::Zero(), -1.0}), std::invalid_argument);
  CHECK_THROWS_AS(w.add(Sphere{V3(0, std::nan(""), 0), 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(w.add(Box{V3::Zero(), V3(1, -1, 1), 0.0}), std::invalid_argument);
  CHECK_THROWS_AS(w.add(Polygon{{V2(0, 0), V2(1, 0)}, 0, 1}), std::invalid_argument);
  CHECK_THROWS_AS(w.add(Polygon{{V2(0, 0), V2(1, 0), V2(2, 0)}, 0, 1}), std::invalid_argument);
  // A bow tie crosses itself.
  CHECK_THROWS_AS(w.add(Polygon{{V2(0, 0), V2(1, 1), V2(1, 0), V2(0, 1)}, 0, 1}), std::invalid_argument);
  CHECK_THROWS_AS(w.add(Polygon{{V2(0, 0), V2(1, 0), V2(0, 1)}, 1, 0}), std::invalid_argument);
  CHECK(w.size() == 0);
  // A repeated closing vertex and a collinear vertex are accepted.
  CHECK_NOTHROW(w.add(Polygon{{V2(0, 0), V2(0.5, 0), V2(1, 0), V2(0, 1), V2(0, 0)}, 0, 1}));
  CHECK(w.size() == 1);
  // In 2D the z range is ignored, even when inverted.
  World w2(2);
  CHECK_NOTHROW(w2.add(Polygon{{V2(0, 0), V2(1, 0), V2(0, 1)}, 1, 0}));
}

using world_errors::add_error;
using world_errors::field_of;

TEST_CASE("world: add errors name the scenario field", "[collision]") {
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  World w(3);
  auto field = [&](const Obstacle& o) { return field_of(add_error(w, o)); };
  // Sphere.
  CHECK(add_error(w, Sphere{V3::Zero(), -1.0}) == "radius: must be >= 0, got -1");
  CHECK(field(Sphere{V3::Zero(), nan}) == "radius");
  CHECK(field(Sphere{V3::Zero(), inf}) == "radius");
  CHECK(add_error(w, Sphere{V3(0, nan, 0), 1.0}) == "center[1]: not a finite number, got nan");
  CHECK(field(Sphere{V3(0, 0, -inf), 1.0}) == "center[2]");
  // Box.
  CHECK(add_error(w, Box{V3::Zero(), V3(-1, 1, 1), 0.0}) == "size[0]: must be >= 0, got -1");
  CHECK(field(Box{V3::Zero(), V3(1, 1, inf), 0.0}) == "size[2]");
  CHECK(field(Box{V3(inf, 0, 0), V3(1, 1, 1), 0.0}) == "center[0]");
  CHECK(field(Box{V3::Zero(), V3(1, 1, 1), nan}) == "yaw");
  // Polygon.
  CHECK(add_error(w, Polygon{{V2(0, 0), V2(1, 0)}, 0, 1}) == "vertices: expected at least 3 vertices, got 2");
  CHECK(field(Polygon{{V2(0, 0), V2(1, 0), V2(2, 0)}, 0, 1}) == "vertices");  // collinear
  CHECK(field(Polygon{{V2(0, 0), V2(1, 0), V2(1, 0), V2(0, 0)}, 0, 1}) == "vertices");  // repeated
  CHECK(field(Polygon{{V2(0, 0), V2(1, 0), V2(1, 1), V2(nan, 1)}, 0, 1}) == "vertices[3]");
  CHECK(add_error(w, Polygon{{V2(0, 0), V2(1, 1), V2(1, 0), V2(0, 1)}, 0, 1}) ==
        "vertices: self-intersecting (edge 0-1 crosses edge 2-3)");
  // Edges are named by the input's indices, also after a dropped repeated vertex.
  CHECK(add_error(w, Polygon{{V2(0, 0), V2(0, 0), V2(1, 1), V2(1, 0), V2(0, 1)}, 0, 1}) ==
        "vertices: self-intersecting (edge 0-2 crosses edge 3-4)");
  CHECK(field(Polygon{{V2(0, 0), V2(2, 0), V2(2, 2), V2(1, 0), V2(0, 2)}, 0, 1}) == "vertices");  // touching
  CHECK(field(Polygon{{V2(0, 0), V2(1, 0), V2(0, 1)}, 1, 0}) == "z_range");
  CHECK(field(Polygon{{V2(0, 0), V2(1, 0), V2(0, 1)}, nan, 0}) == "z_range[0]");
  CHECK(field(Polygon{{V2(0, 0), V2(1, 0), V2(0, 1)}, 0, inf}) == "z_range[1]");
  CHECK(w.size() == 0);  // nothing was added
  // In a 2D world the z range is not checked.
  World w2(2);
  CHECK(add_error(w2, Polygon{{V2(0, 0), V2(1, 0), V2(0, 1)}, 1, 0}).empty());
  CHECK(add_error(w2, Polygon{{V2(0, 0), V2(1, 0), V2(0, 1)}, -inf, inf}).empty());
  // A heightmap in a 2D world (the other heightmap fields: test_heightmap.cpp).
  sbmpc::collision::Heightmap t;
  t.depths = {{0.0, 0.0}, {0.0, 0.0}};
  CHECK(add_error(w2, t) == "type: heightmap needs a 3-D world");
}

TEST_CASE("world 2D: a circle, touching counts as collision", "[collision]") {
  // Circle of radius 1 at (2, 3); z of the center is ignored in 2D.
  World w(2);
  w.add(Sphere{V3(2, 3, 99), 1.0});
  check_point(w, V2(2, 3), false);
  check_point(w, V2(2.5, 3.5), false);
  check_point(w, V2(3.01, 3), true);
  check_point(w, V2(2.72, 3.72), true);  // |(0.72, 0.72)| = 1.018
  CHECK_FALSE(w.point_free(V2(3, 3)));   // exactly on the circle
  CHECK(w.point_free(V2(3 + 1e-9, 3)));
  // Segment through the circle with both ends outside it.
  check_segment(w, V2(0, 3), V2(4, 3), false);
  // Tangent line y = 4 touches; y = 4.001 misses.
  CHECK_FALSE(w.segment_free(V2(0, 4), V2(4, 4)));
  check_segment(w, V2(0, 4.001), V2(4, 4.001), true);
  // Long segments (clipped to the grid, checked piecewise).
  check_segment(w, V2(-1000, 3), V2(1000, 3), false);
  check_segment(w, V2(-1000, 4.5), V2(1000, 4.5), true);
  check_segment(w, V2(2, -1000), V2(2, 3), false);
  check_segment(w, V2(-1000, -1001), V2(1000, 999), true);   // y = x - 1 passes 1.414 from the center
  check_segment(w, V2(-1000, -999), V2(1000, 1001), false);  // y = x + 1 passes through the center
  // Segment ending short of the circle.
  check_segment(w, V2(-3, 3), V2(0.99, 3), true);
  // Eigen expressions bind to the right overload.
  CHECK_FALSE(w.point_free(V2(1, 1) + V2(1, 2)));
  CHECK(w.segment_free(V3(0, 0, 1).head<2>(), V2(0, 1)));
  // Degenerate segment = point.
  CHECK(w.segment_free(V2(5, 5), V2(5, 5)) == w.point_free(V2(5, 5)));
  CHECK_FALSE(w.segment_free(V2(2, 3), V2(2, 3)));
  // 3D queries on a 2D world: obstacles are infinite prisms, z is ignored.
  check_point(w, V3(2, 3, -1000), false);
  check_segment(w, V3(0, 3, 5), V3(4, 3, -5), false);
  check_segment(w, V3(0, 4.5, 5), V3(4, 4.5, -5), true);
}

TEST_CASE("world 3D: a sphere", "[collision]") {
  // Sphere of radius 2 at (0, 0, -5).
  World w(3);
  w.add(Sphere{V3(0, 0, -5), 2.0});
  check_point(w, V3(0, 0, -5), false);
  check_point(w, V3(1.1, 1.1, -6.1), false);  // |.| = 1.905
  check_point(w, V3(1.2, 1.2, -6.2), true);   // |.| = 2.078
  check_point(w, V3(0, 0, -2.9), true);
  CHECK_FALSE(w.point_free(V3(0, 0, -3)));  // on the surface
  check_segment(w, V3(-5, 0, -5), V3(5, 0, -5), false);
  check_segment(w, V3(-5, 0, -2.9), V3(5, 0, -2.9), true);
  check_segment(w, V3(-5, 0, -3.1), V3(5, 0, -3.1), false);
  // 2D queries on a 3D world are taken at z = 0: the sphere is below.
  check_point(w, V2(0, 0), true);
  check_segment(w, V2(-5, 0), V2(5, 0), true);
}

TEST_CASE("world 2D: a yawed rectangle", "[collision]") {
  // 2 x 1 rectangle at (1, -1), yawed by 45 degrees.
  const V2 c(1, -1);
  const double yaw = pi / 4;
  World w(2);
  w.add(Box{V3(c.x(), c.y(), 0), V3(2, 1, 0.001), yaw});  // z size irrelevant in 2D
  // (0.9, 0) local lies inside; the same offset along world x lies outside
  // (it would be inside the unrotated box).
  check_point(w, box_to_world(c, yaw, V2(0.9, 0)), false);
  check_point(w, box_to_world(c, yaw, V2(0.9, 0.45)), false);
  check_point(w, c + V2(0.9, 0), true);
  check_point(w, box_to_world(c, yaw, V2(0, 0.55)), true);
  check_point(w, box_to_world(c, yaw, V2(1.05, 0)), true);
  // A segment across the rectangle along its short axis, ends outside.
  check_segment(w, box_to_world(c, yaw, V2(0.5, -2)), box_to_world(c, yaw, V2(0.5, 2)), false);
  // Parallel to the long side, 0.05 outside.
  check_segment(w, box_to_world(c, yaw, V2(-3, 0.55)), box_to_world(c, yaw, V2(3, 0.55)), true);
  // A segment passing 0.05 outside the corner (1, 0.5) diagonally.
  const V2 corner_dir = V2(1, 1).normalized();
  const V2 near = V2(1, 0.5) + 0.05 * corner_dir;
  const V2 along(-corner_dir.y(), corner_dir.x());
  check_segment(w, box_to_world(c, yaw, V2(near - 2 * along)), box_to_world(c, yaw, V2(near + 2 * along)), true);
  const V2 into = V2(1, 0.5) - 0.05 * corner_dir;
  check_segment(w, box_to_world(c, yaw, V2(into - 2 * along)), box_to_world(c, yaw, V2(into + 2 * along)), false);
}

TEST_CASE("world 3D: a yawed box with its z extent", "[collision]") {
  // 4 x 2 x 2 box at (0, 0, -5), yawed 90 degrees: covers x in [-1, 1], y in [-2, 2], z in [-6, -4].
  World w(3);
  w.add(Box{V3(0, 0, -5), V3(4, 2, 2), pi / 2});
  check_point(w, V3(0, 1.9, -5), false);
  check_point(w, V3(1.1, 0, -5), true);  // would be inside without the yaw
  check_point(w, V3(0, 0, -3.9), true);
  check_point(w, V3(0.9, 1.9, -5.9), false);
  check_segment(w, V3(0, 0, -10), V3(0, 0, 0), false);  // vertical, through
  check_segment(w, V3(0, -5, -3.9), V3(0, 5, -3.9), true);
  check_segment(w, V3(-3, -3, -5), V3(3, 3, -5), false);
  // Slanted segments that stay 0.2 above the top face / 0.2 beside the side face.
  check_segment(w, V3(1.2, 0, -3), V3(0, 0, -3.8), true);
  check_segment(w, V3(1.2, 0, -4.2), V3(2, 0, -3), true);
  // ... and one that dips through the top edge (x = 1, z = -4).
  check_segment(w, V3(1.5, 0, -3.5), V3(0.5, 0, -4.5), false);
}

TEST_CASE("world: a thin wall between two integration states", "[collision]") {
  // A 0.01 m thick wall at x = 5; consecutive states 0.2 m apart on either side.
  for (const int dim : {2, 3}) {
    for (const double yaw : {0.0, 0.3}) {
      World w(dim);
      w.add(Box{V3(5, 0, -2), V3(0.01, 10, 4), yaw});
      INFO("dimension " << dim << ", yaw " << yaw);
      if (dim == 2) {
        const V2 a(4.9, 0.1);
        const V2 b(5.1, 0.1);
        CHECK(w.point_free(a));
        CHECK(w.point_free(b));
        CHECK_FALSE(w.segment_free(a, b));
        CHECK_FALSE(w.segment_free_fcl(a, b));
        CHECK_FALSE(w.segment_free(b, a));
      } else {
        const V3 a(4.9, 0.1, -2.1);
        const V3 b(5.1, -0.1, -1.9);
        CHECK(w.point_free(a));
        CHECK(w.point_free(b));
        CHECK_FALSE(w.segment_free(a, b));
        CHECK_FALSE(w.segment_free_fcl(a, b));
        CHECK_FALSE(w.segment_free(b, a));
        // The wall spans z in [-4, 0]; passing at z = 0.1 is free.
        CHECK(w.segment_free(V3(4.9, 0, 0.1), V3(5.1, 0, 0.1)));
      }
    }
  }
}

TEST_CASE("world 2D: a non-convex U polygon keeps its notch free", "[collision]") {
  for (const bool clockwise : {false, true}) {
    INFO((clockwise ? "clockwise" : "counter-clockwise"));
    World w(2);
    w.add(u_shape(5, -5, clockwise));  // z range ignored in 2D
    check_point(w, V2(1.5, 2), true);  // in the notch
    check_point(w, V2(0.5, 2), false);
    check_point(w, V2(2.5, 2.9), false);
    check_point(w, V2(1.5, 0.5), false);
    check_point(w, V2(1.5, 1.1), true);
    check_point(w, V2(3.1, 1.5), true);
    // Down into the notch from above and back out: free.
    check_segment(w, V2(1.5, 4), V2(1.5, 1.2), true);
    // Across the notch: hits both arms.
    check_segment(w, V2(-1, 2), V2(4, 2), false);
    // Above the polygon: free.
    check_segment(w, V2(-1, 3.1), V2(4, 3.1), true);
    // From one arm tip across the notch: the segment starts inside.
    check_segment(w, V2(0.5, 2.5), V2(1.5, 2.5), false);
    // Entirely inside the base: no edge is crossed, the start is inside.
    check_segment(w, V2(0.2, 0.2), V2(2.8, 0.8), false);
  }
  // The notch is 1 m wide: a vehicle of radius 0.5 touches both arms at its center line.
  World touching(2, 0.5);
  touching.add(u_shape());
  CHECK_FALSE(touching.point_free(V2(1.5, 2)));
  World fits(2, 0.49);
  fits.add(u_shape());
  check_point(fits, V2(1.5, 2), true);
  check_segment(fits, V2(1.5, 4), V2(1.5, 1.6), true);
  check_segment(fits, V2(1.5, 4), V2(1.5, 1.4), false);  // reaches within 0.49 of the base
}

TEST_CASE("world 3D: a U prism, exact at the rims", "[collision]") {
  // U polygon extruded over z in [-4, -2].
  World w(3);
  w.add(u_shape(-4, -2));
  check_point(w, V3(0.5, 2, -3), false);
  check_point(w, V3(1.5, 2, -3), true);    // notch
  check_point(w, V3(0.5, 2, -1.9), true);  // above
  check_point(w, V3(0.5, 2, -4.1), true);  // below
  check_segment(w, V3(-1, 2, -3), V3(4, 2, -3), false);
  check_segment(w, V3(-1, 2, -1.9), V3(4, 2, -1.9), true);
  check_segment(w, V3(0.5, 2, -1), V3(0.5, 2, -5), false);  // vertical through an arm
  check_segment(w, V3(1.5, 2, -1), V3(1.5, 2, -5), true);   // vertical through the notch
  check_segment(w, V3(1.5, 0.5, -1), V3(1.5, 0.5, -5), false);
  // Slanted: enters the slab only above the notch.
  check_segment(w, V3(1.2, 2.5, -1), V3(1.8, 1.5, -5), true);

  // Vehicle radius 0.5 at the top rim of the left arm (edge x = 0, z = -2):
  // distance = |(0.3, 0.4)| = 0.5 touches; |(0.31, 0.41)| = 0.514 is free,
  // although inside the slab-and-offset bound a conservative test would use.
  World r(3, 0.5);
  r.add(u_shape(-4, -2));
  CHECK_FALSE(r.point_free(V3(-0.3, 2, -1.6)));
  check_point(r, V3(-0.31, 2, -1.59), true);
  check_segment(r, V3(-0.31, 0.5, -1.59), V3(-0.31, 2.5, -1.59), true);
  check_segment(r, V3(-0.29, 0.5, -1.61), V3(-0.29, 2.5, -1.61), false);
  // A segment that passes the rim diagonally: closest approach at its middle.
  check_segment(r, V3(-0.71, 2, -1.99), V3(0.09, 2, -1.19), true);  // passes 0.509 from the rim
  check_segment(r, V3(-0.69, 2, -2.01), V3(0.11, 2, -1.21), false);
  // In the notch the vehicle of radius 0.5 is exactly 0.5 from both arms: touching.
  CHECK_FALSE(r.point_free(V3(1.5, 2, -3)));
  check_point(r, V3(1.5, 2, -1.4), true);  // 0.6 above the arm tops
}

TEST_CASE("world: vehicle radius inflation", "[collision]") {
  World w(2, 0.25);
  w.add(Sphere{V3(0, 0, 0), 1.0});
  w.add(Box{V3(5, 0, 0), V3(1, 1, 1), 0.0});
  check_point(w, V2(1.2, 0), false);
  check_point(w, V2(1.3, 0), true);
  CHECK_FALSE(w.point_free(V2(1.25, 0)));
  check_point(w, V2(4.2, 0), true);
  check_point(w, V2(4.3, 0), false);
  // Box corner (5.5, 0.5): exact rounded corner, not the inflated square.
  check_point(w, V2(5.5 + 0.18, 0.5 + 0.18), true);   // |(0.18,0.18)| = 0.255
  check_point(w, V2(5.5 + 0.17, 0.5 + 0.17), false);  // 0.240
  check_segment(w, V2(-2, 1.3), V2(2, 1.3), true);
  check_segment(w, V2(-2, 1.2), V2(2, 1.2), false);
}

TEST_CASE("world: add and remove change the answers; ids are stable", "[collision]") {
  World w(2);
  const auto a = w.add(Sphere{V3(0, 0, 0), 1.0});
  const auto b = w.add(Box{V3(3, 0, 0), V3(1, 1, 1), 0.0});
  CHECK(a != b);
  CHECK(w.size() == 2);
  check_point(w, V2(0, 0), false);
  check_segment(w, V2(-2, -2), V2(-2, 2), true);
  w.remove(a);
  CHECK(w.size() == 1);
  CHECK_FALSE(w.contains(a));
  CHECK(w.contains(b));
  check_point(w, V2(0, 0), true);
  check_point(w, V2(3, 0), false);
  CHECK_THROWS_AS(w.remove(a), std::out_of_range);
  CHECK_THROWS_AS(w.bounds(a), std::out_of_range);
  CHECK_THROWS_AS(w.remove(12345), std::out_of_range);
  const auto c = w.add(Sphere{V3(-2, 0, 0), 0.5});
  CHECK(c != a);
  check_segment(w, V2(-2, -2), V2(-2, 2), false);
  w.remove(b);
  w.remove(c);
  CHECK(w.size() == 0);
  check_point(w, V2(3, 0), true);
  check_segment(w, V2(-2, -2), V2(-2, 2), true);
  // Moving keeps the obstacles and answers.
  const auto d = w.add(Sphere{V3(7, 7, 0), 1.0});
  World moved = std::move(w);
  check_point(moved, V2(7, 7), false);
  CHECK(moved.contains(d));
  CHECK(std::holds_alternative<Sphere>(moved.obstacle(d)));
}

TEST_CASE("world: bounds are inflated AABBs", "[collision]") {
  World w(3, 0.5);
  const auto s = w.add(Sphere{V3(1, 2, 3), 1.0});
  const auto b = w.add(Box{V3(0, 0, 0), V3(4, 2, 1), pi / 2});
  const auto p = w.add(u_shape(-4, -2));
  auto near = [](const Eigen::AlignedBox3d& box, const V3& lo, const V3& hi) {
    return box.min().isApprox(lo, 1e-12) && box.max().isApprox(hi, 1e-12);
  };
  CHECK(near(w.bounds(s), V3(-0.5, 0.5, 1.5), V3(2.5, 3.5, 4.5)));
  CHECK(near(w.bounds(b), V3(-1.5, -2.5, -1.0), V3(1.5, 2.5, 1.0)));
  CHECK(near(w.bounds(p), V3(-0.5, -0.5, -4.5), V3(3.5, 3.5, -1.5)));
  // Yaw 45 degrees: half extents (|c| hx + |s| hy, |s| hx + |c| hy).
  const auto y = w.add(Box{V3(0, 0, 0), V3(2, 2, 2), pi / 4});
  const double e = std::sqrt(2.0) + 0.5;
  CHECK(near(w.bounds(y), V3(-e, -e, -1.5), V3(e, e, 1.5)));
  // 2D: prisms are unbounded in z.
  World w2(2, 0.5);
  const auto c = w2.add(Sphere{V3(1, 2, 3), 1.0});
  CHECK(w2.bounds(c).min().head<2>().isApprox(V2(-0.5, 0.5)));
  CHECK(w2.bounds(c).max().head<2>().isApprox(V2(2.5, 3.5)));
  CHECK(std::isinf(w2.bounds(c).min().z()));
  CHECK(std::isinf(w2.bounds(c).max().z()));
}

TEST_CASE("world: non-finite queries are not free", "[collision]") {
  World w(3);
  w.add(Sphere{V3(0, 0, 0), 1.0});
  const double nan = std::nan("");
  CHECK_FALSE(w.point_free(V3(nan, 0, 0)));
  CHECK_FALSE(w.segment_free(V3(nan, 0, 0), V3(1, 1, 1)));
  CHECK_FALSE(w.segment_free(V3(5, 5, 5), V3(5, std::numeric_limits<double>::infinity(), 5)));
}

// -------------------------------------------------------- random oracle

namespace {

struct RandomScene {
  std::vector<Obstacle> obstacles;
};

/// A star-shaped (hence simple), usually non-convex polygon around c.
Polygon random_star(std::mt19937_64& rng, const V2& c, double z0, double z1) {
  std::uniform_int_distribution<int> count(3, 9);
  std::uniform_real_distribution<double> rad(0.4, 2.0);
  const int n = count(rng);
  // Jittered, evenly spread angles: every gap < pi, so the ring is simple.
  std::vector<double> angles(static_cast<std::size_t>(n));
  std::uniform_real_distribution<double> jitter(0.0, 0.5);
  std::uniform_real_distribution<double> phase(0.0, 2 * pi);
  const double start = phase(rng);
  for (int k = 0; k < n; ++k) angles[static_cast<std::size_t>(k)] = start + 2 * pi * (k + jitter(rng)) / n;
  Polygon p;
  p.z_min = z0;
  p.z_max = z1;
  for (const double a : angles) {
    const double r = rad(rng);
    p.vertices.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  if (rng() % 2) std::reverse(p.vertices.begin(), p.vertices.end());
  return p;
}

RandomScene random_scene(std::mt19937_64& rng, int dim) {
  std::uniform_real_distribution<double> xy(0.0, 20.0);
  std::uniform_real_distribution<double> zz(-10.0, 0.0);
  std::uniform_real_distribution<double> size(0.2, 3.0);
  std::uniform_real_distribution<double> yaw(-pi, pi);
  RandomScene s;
  const int k = dim == 2 ? 1 : 3;  // 3D is emptier: more obstacles
  for (int i = 0; i < 14 * k; ++i) s.obstacles.emplace_back(Sphere{V3(xy(rng), xy(rng), zz(rng)), 0.5 * k * size(rng)});
  for (int i = 0; i < 8 * k; ++i)
    s.obstacles.emplace_back(Box{V3(xy(rng), xy(rng), zz(rng)), k * V3(size(rng), size(rng), size(rng)), yaw(rng)});
  for (int i = 0; i < 5 * k; ++i) {
    const double z0 = zz(rng);
    s.obstacles.emplace_back(random_star(rng, V2(xy(rng), xy(rng)), z0, z0 + k * size(rng)));
  }
  Polygon u = u_shape(-6, -3);
  const V2 offset(xy(rng), xy(rng));
  for (auto& v : u.vertices) v += offset;
  s.obstacles.emplace_back(u);
  // A thin wall, for swept checks.
  s.obstacles.emplace_back(Box{V3(xy(rng), xy(rng), -5), V3(0.01, 6, 6), yaw(rng)});
  return s;
}

std::size_t env_count(const char* name, std::size_t fallback) {
  if (const char* v = std::getenv(name)) return static_cast<std::size_t>(std::strtoull(v, nullptr, 10));
  return fallback;
}

}  // namespace

TEST_CASE("world: fast path agrees with FCL on seeded random queries", "[collision][fcl]") {
  // Set SBMPC_COLLISION_QUERIES for a long run (CI) and SBMPC_COLLISION_SEED to replay.
  const std::size_t queries = env_count("SBMPC_COLLISION_QUERIES", 4000);
  const std::uint64_t seed = env_count("SBMPC_COLLISION_SEED", 20110405);
  // Allowed: contact distance within `band` of the vehicle radius (SBMPC_COLLISION_BAND_NM overrides, in nm):
  // FCL's GJK tolerance (1e-6) plus its thin query capsule (World::thin_radius, 1e-7). With exactly 1e-6,
  // one bisected near-contact query of the clang build fell 1e-7 outside.
  const double band = 1e-9 * static_cast<double>(env_count("SBMPC_COLLISION_BAND_NM", 1100));

  for (const int dim : {2, 3}) {
    for (const double radius : {0.0, 0.25}) {
      std::mt19937_64 rng(seed + static_cast<std::uint64_t>(dim * 10) + (radius > 0 ? 1 : 0));
      const RandomScene scene = random_scene(rng, dim);
      World w(dim, radius);
      World lo(dim, std::max(0.0, radius - band));
      World hi(dim, radius + band);
      for (const auto& o : scene.obstacles) {
        w.add(o);
        lo.add(o);
        hi.add(o);
      }
      auto fast = [dim](const World& x, const V3& a, const V3& b, bool segment) {
        if (dim == 2) return segment ? x.segment_free(a.head<2>(), b.head<2>()) : x.point_free(a.head<2>());
        return segment ? x.segment_free(a, b) : x.point_free(a);
      };
      auto ref = [dim](const World& x, const V3& a, const V3& b, bool segment) {
        if (dim == 2) return segment ? x.segment_free_fcl(a.head<2>(), b.head<2>()) : x.point_free_fcl(a.head<2>());
        return segment ? x.segment_free_fcl(a, b) : x.point_free_fcl(a);
      };
      std::size_t n_checked = 0;
      std::size_t n_free = 0;
      std::size_t n_near = 0;
      std::size_t n_disagree = 0;
      std::size_t n_in_band = 0;
      std::size_t n_disagree_uniform = 0;  // among the uniformly drawn queries
      auto compare = [&](const V3& a, const V3& b, bool segment, std::size_t q, bool near) {
        ++n_checked;
        const bool f = fast(w, a, b, segment);
        const bool r = ref(w, a, b, segment);
        n_free += f ? 1 : 0;
        if (f == r) return;
        ++n_disagree;
        if (!near) ++n_disagree_uniform;
        // Tolerated only if both paths place the contact distance within
        // [radius - band, radius + band]: free at the smaller, hit at the larger radius.
        const bool lo_ok = radius < band || (fast(lo, a, b, segment) && ref(lo, a, b, segment));
        if (lo_ok && !fast(hi, a, b, segment) && !ref(hi, a, b, segment)) {
          ++n_in_band;
          return;
        }
        FAIL_CHECK("fast " << f << " vs FCL " << r << " (" << (segment ? "segment" : "point") << ") dim " << dim
                           << " radius " << radius << " seed " << seed << " query " << q << std::setprecision(17)
                           << " a " << a.transpose() << " b " << b.transpose());
      };

      std::uniform_real_distribution<double> xy(-2.0, 22.0);
      std::uniform_real_distribution<double> zz(-11.0, 1.0);
      std::uniform_real_distribution<double> unit(-1.0, 1.0);
      std::uniform_real_distribution<double> length(0.0, 3.0);
      auto random_dir = [&] {
        V3 d(unit(rng), unit(rng), dim == 3 ? unit(rng) : 0.0);
        return d.norm() > 1e-9 ? V3(d.normalized()) : V3(V3::UnitX());
      };
      for (std::size_t q = 0; q < queries; ++q) {
        const V3 a(xy(rng), xy(rng), dim == 3 ? zz(rng) : 0.0);
        const V3 d = random_dir() * ((q % 3 == 0) ? 0.2 : length(rng));
        for (const bool segment : {false, true}) {
          compare(a, a + d, segment, q, false);
          // Near contact: slide the query along u to where the fast answer flips
          // (bisection), then probe just around that place.
          const V3 u = random_dir();
          const bool f0 = fast(w, a, a + d, segment);
          double s_other = 0.0;
          for (double s = 0.5; s <= 4.0; s += 0.5) {
            if (fast(w, a + s * u, a + d + s * u, segment) != f0) {
              s_other = s;
              break;
            }
          }
          if (s_other == 0.0) continue;
          double s_same = 0.0;
          for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (s_same + s_other);
            (fast(w, a + mid * u, a + d + mid * u, segment) == f0 ? s_same : s_other) = mid;
          }
          for (const double off : {-1e-4, -1e-7, 0.0, 1e-7, 1e-4}) {
            const V3 shift = (s_same + off) * u;
            ++n_near;
            compare(a + shift, a + d + shift, segment, q, true);
          }
        }
      }
      std::cout << "[collision agreement] seed " << seed << " dim " << dim << " radius " << radius << ": " << n_checked
                << " queries (" << n_near << " near contact), " << n_free << " free, " << n_disagree
                << " disagreements (" << n_disagree_uniform << " among uniform queries), " << n_in_band
                << " of them within " << band << " m of contact\n";
      CHECK(n_disagree == n_in_band);
      // The scene really exercises both answers and the contact band.
      CHECK(n_free > n_checked / 10);
      CHECK(n_free < n_checked - n_checked / 10);
      CHECK(n_near > n_checked / 4);
    }
  }
}

TEST_CASE("world: contact-band queries agree up to the band", "[collision][fcl]") {
  // Points placed at distance radius +- 1e-3 from random sphere / box surfaces.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const double radius : {0.0, 0.3}) {
    World w(3, radius);
    w.add(Sphere{V3(0, 0, 0), 1.0});
    w.add(Box{V3(5, 0, 0), V3(2, 1, 0.5), 0.7});
    for (int i = 0; i < 500; ++i) {
      V3 dir(unit(rng), unit(rng), unit(rng));
      dir.normalize();
      for (const double off : {-1e-3, 1e-3}) {
        const V3 p = dir * (1.0 + radius + off);
        CHECK(w.point_free(p) == (off > 0));
        CHECK(w.point_free_fcl(p) == (off > 0));
      }
    }
  }
}

TEST_CASE("world: warm fast-path queries do not allocate", "[collision]") {
  std::mt19937_64 rng(11);
  for (const int dim : {2, 3}) {
    World w(dim, 0.2);
    for (const auto& o : random_scene(rng, dim).obstacles) w.add(o);
    (void)w.point_free(V3(1, 1, 1));  // first query builds the grid
    std::uniform_real_distribution<double> xy(-2.0, 22.0);
    std::vector<V3> pts(400);
    for (auto& p : pts) p = V3(xy(rng), xy(rng), -5 + 0.2 * xy(rng));
    std::size_t free_count = 0;
    const std::size_t before = g_allocations.load();
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      free_count += w.point_free(pts[i]) ? 1 : 0;
      free_count += w.segment_free(pts[i], pts[i + 1]) ? 1 : 0;
      free_count += w.point_free(V2(pts[i].head<2>())) ? 1 : 0;
      free_count += w.segment_free(V2(pts[i].head<2>()), V2(pts[i + 1].head<2>())) ? 1 : 0;
    }
    const std::size_t after = g_allocations.load();
    // The counter does see allocations (the hook is live).
    const auto probe = std::make_unique<int>(1);
    const std::size_t after_probe = g_allocations.load();
    // For information: the FCL reference path after its per-thread warm-up.
    (void)w.segment_free_fcl(pts[0], pts[1]);
    const std::size_t fcl_before = g_allocations.load();
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) free_count += w.segment_free_fcl(pts[i], pts[i + 1]) ? 1 : 0;
    const std::size_t fcl_allocs = g_allocations.load() - fcl_before;
    std::cout << "[collision allocations] dim " << dim << ": fast path 0 expected, " << (after - before)
              << " seen; FCL path " << fcl_allocs << " over " << pts.size() - 1 << " segment queries\n";
    INFO("dimension " << dim << ", " << free_count << " free answers");
    CHECK(after == before);
    CHECK(after_probe == after + 1);
  }
}

TEST_CASE("world: concurrent queries give the single-threaded answers", "[collision]") {
  std::mt19937_64 rng(13);
  const RandomScene scene = random_scene(rng, 3);
  std::uniform_real_distribution<double> xy(-2.0, 22.0);
  std::uniform_real_distribution<double> zz(-12.0, 2.0);
  std::vector<V3> pts(2000);
  for (auto& p : pts) p = V3(xy(rng), xy(rng), zz(rng));
  auto answers_of = [&](const World& w) {
    std::vector<char> out;
    out.reserve(pts.size() * 3);
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      out.push_back(static_cast<char>(w.point_free(pts[i])));
      out.push_back(static_cast<char>(w.segment_free(pts[i], pts[i + 1])));
      if (i % 8 == 0) out.push_back(static_cast<char>(w.segment_free_fcl(pts[i], pts[i + 1])));
    }
    return out;
  };
  // The single-threaded answers, on a world of its own.
  World reference(3, 0.1);
  for (const auto& o : scene.obstacles) reference.add(o);
  const std::vector<char> expected = answers_of(reference);
  // A fresh world, no warm-up: the threads race on both lazy builds.
  World w(3, 0.1);
  for (const auto& o : scene.obstacles) w.add(o);
  REQUIRE(w.fcl_objects_built() == 0);
  std::vector<std::vector<char>> answers(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < answers.size(); ++t) threads.emplace_back([&, t] { answers[t] = answers_of(w); });
  for (auto& th : threads) th.join();
  CHECK(w.fcl_objects_built() == reference.fcl_objects_built());
  for (std::size_t t = 0; t < answers.size(); ++t) {
    INFO("thread " << t);
    REQUIRE(answers[t].size() == expected.size());
    std::size_t mismatches = 0;
    for (std::size_t k = 0; k < expected.size(); ++k) mismatches += answers[t][k] != expected[k] ? 1 : 0;
    CHECK(mismatches == 0);
  }
}

TEST_CASE("world: FCL geometry is built only by the first *_fcl query", "[collision][fcl]") {
  for (const int dim : {2, 3}) {
    INFO("dimension " << dim);
    World w(dim, 0.2);
    w.add(Sphere{V3(0, 0, -5), 1.0});
    w.add(Sphere{V3(6, 0, -5), 0.5});
    w.add(Box{V3(3, 3, -5), V3(1, 2, 1), 0.3});
    w.add(u_shape(-6, -3));
    if (dim == 3) {
      sbmpc::collision::Heightmap floor;
      floor.origin = V2(-2, -2);
      floor.cell = 1.0;
      floor.depths.assign(5, std::vector<double>(6, -20.0));
      floor.depths[2][3] = -18.0;
      w.add(floor);
    }
    const std::size_t allocs_before = g_allocations.load();
    std::size_t n_free = 0;
    for (int i = 0; i < 200; ++i) {
      const V3 a(-3 + 0.05 * i, 0.02 * i, -4.5 - 0.08 * i);
      const V3 b = a + V3(0.3, 0.1, -0.2);
      n_free += w.point_free(a) ? 1 : 0;
      n_free += w.segment_free(a, b) ? 1 : 0;
      n_free += w.point_free(V2(a.head<2>())) ? 1 : 0;
      n_free += w.segment_free(V2(a.head<2>()), V2(b.head<2>())) ? 1 : 0;
    }
    const std::size_t fast_allocs = g_allocations.load() - allocs_before;
    INFO(n_free << " free answers, " << fast_allocs << " allocations (the first query builds the grid)");
    CHECK(n_free > 0);
    CHECK(w.fcl_objects_built() == 0);
    // The grid build allocates a few dozen times; FCL objects (one BVH of
    // 200 triangles, 6+ convex prisms) would add far more.
    CHECK(fast_allocs < 200);
    // The first reference query builds everything: 2 spheres, 1 box, the U's
    // 6 triangles (8 vertices), and the terrain's BVH.
    CHECK_FALSE(w.segment_free_fcl(V3(-3, 0, -5), V3(3, 0, -5)));
    const std::size_t built = w.fcl_objects_built();
    CHECK(built == std::size_t(2 + 1 + 6 + (dim == 3 ? 1 : 0)));
    CHECK(w.point_free_fcl(V3(20, 20, 0)));
    CHECK(w.fcl_objects_built() == built);  // not rebuilt
    // add / remove: only the new obstacle is built.
    const auto id = w.add(Sphere{V3(10, 10, -5), 1.0});
    CHECK(w.point_free(V3(10, 10, -5)) == false);
    CHECK(w.fcl_objects_built() == built);
    CHECK_FALSE(w.point_free_fcl(V3(10, 10, -5)));
    CHECK(w.fcl_objects_built() == built + 1);
    w.remove(id);
    CHECK(w.point_free_fcl(V3(10, 10, -5)));
    CHECK(w.fcl_objects_built() == built + 1);
  }
}
