// Heightmap terrain obstacles (seafloor as a triangulated grid of depths; the
// solid between its base and the surface counts as inside): validation, the
// surface formula, analytic cases (a sweep through a ridge between two
// integration states, touching, the base and the skirts), exact equivalence
// of a flat heightmap with a box, and seeded random agreement of the fast
// path with the FCL reference (BVH mesh + inside probe), also deep inside.
#include "world_errors.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <limits>
#include <random>
#include <sbmpc/collision/world.hpp>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace sbmpc_test {
long allocation_count();  // tests/alloc_counter.cpp
}

using sbmpc::collision::Box;
using sbmpc::collision::Heightmap;
using sbmpc::collision::Sphere;
using sbmpc::collision::World;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

namespace {

/// rows x cols depths from f(x, y).
template <class F>
Heightmap make_terrain(V2 origin, double cell, int rows, int cols, F f) {
  Heightmap t;
  t.origin = origin;
  t.cell = cell;
  for (int i = 0; i < rows; ++i) {
    t.depths.emplace_back();
    for (int j = 0; j < cols; ++j) t.depths.back().push_back(f(origin.x() + j * cell, origin.y() + i * cell));
  }
  return t;
}

/// A bumpy seafloor around z = -15 with a hill and a cliff-like step.
Heightmap bumpy(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> noise(-0.6, 0.6);
  return make_terrain(V2(-1.0, 0.5), 1.3, 12, 15, [&](double x, double y) {
    const double hill = 6.0 * std::exp(-((x - 6) * (x - 6) + (y - 7) * (y - 7)) / 8.0);
    const double step = x > 13 ? 4.0 : 0.0;
    return -15.0 + hill + step + noise(rng);
  });
}

template <class A, class B>
void check_segment(const World& w, const A& a, const B& b, bool expected) {
  INFO("segment " << a.transpose() << " -> " << b.transpose());
  CHECK(w.segment_free(a, b) == expected);
  CHECK(w.segment_free_fcl(a, b) == expected);
}
void check_point(const World& w, const V3& p, bool expected) {
  INFO("point " << p.transpose());
  CHECK(w.point_free(p) == expected);
  CHECK(w.point_free_fcl(p) == expected);
}

std::size_t env_count(const char* name, std::size_t fallback) {
  if (const char* v = std::getenv(name)) return static_cast<std::size_t>(std::strtoull(v, nullptr, 10));
  return fallback;
}

}  // namespace

TEST_CASE("heightmap: invalid terrain is rejected", "[collision][heightmap]") {
  World w(3);
  const Heightmap ok = make_terrain(V2(0, 0), 1.0, 3, 4, [](double, double) { return -10.0; });
  CHECK_NOTHROW(w.add(ok));
  World planar(2);
  CHECK_THROWS_AS(planar.add(ok), std::invalid_argument);
  auto bad = ok;
  bad.depths.resize(1);
  CHECK_THROWS_AS(w.add(bad), std::invalid_argument);  // one row
  bad = make_terrain(V2(0, 0), 1.0, 3, 1, [](double, double) { return -10.0; });
  CHECK_THROWS_AS(w.add(bad), std::invalid_argument);  // one column
  bad = ok;
  bad.depths[1].pop_back();
  CHECK_THROWS_AS(w.add(bad), std::invalid_argument);  // ragged
  bad = ok;
  bad.depths[2][1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(w.add(bad), std::invalid_argument);
  bad = ok;
  bad.cell = 0.0;
  CHECK_THROWS_AS(w.add(bad), std::invalid_argument);
  bad.cell = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(w.add(bad), std::invalid_argument);
  bad = ok;
  bad.origin.x() = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(w.add(bad), std::invalid_argument);
  bad = ok;
  bad.base = -9.0;  // above the lowest depth
  CHECK_THROWS_AS(w.add(bad), std::invalid_argument);
  bad.base = -10.0;  // equal is allowed
  CHECK_NOTHROW(w.add(bad));
  CHECK(w.size() == 2);
}

using world_errors::add_error;
using world_errors::field_of;

TEST_CASE("heightmap: add errors name the scenario field", "[collision][heightmap]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  World w(3);
  const Heightmap ok = make_terrain(V2(0, 0), 1.0, 3, 4, [](double, double) { return -10.0; });
  auto field = [&](const Heightmap& t) { return field_of(add_error(w, t)); };
  World planar(2);
  CHECK(add_error(planar, ok) == "type: heightmap needs a 3-D world");
  auto bad = ok;
  bad.depths.resize(1);
  CHECK(add_error(w, bad) == "depths: at least 2 x 2 depths (rows of numbers), got 1 row(s)");
  bad.depths.clear();
  CHECK(field(bad) == "depths");
  bad = make_terrain(V2(0, 0), 1.0, 3, 1, [](double, double) { return -10.0; });
  CHECK(field(bad) == "depths");
  bad = ok;
  bad.depths[1].pop_back();
  CHECK(add_error(w, bad) == "depths[1]: rows must all have the same length: expected 4 numbers as in depths[0], got 3");
  bad = ok;
  bad.depths[2][3] = nan;
  CHECK(add_error(w, bad) == "depths[2][3]: not a finite number, got nan");
  bad.depths[2][3] = -inf;
  CHECK(field(bad) == "depths[2][3]");
  bad = ok;
  bad.cell = 0.0;
  CHECK(add_error(w, bad) == "cell: must be > 0, got 0");
  bad.cell = -1.5;
  CHECK(field(bad) == "cell");
  bad.cell = inf;
  CHECK(field(bad) == "cell");
  bad.cell = nan;
  CHECK(field(bad) == "cell");
  bad = ok;
  bad.origin.y() = inf;
  CHECK(add_error(w, bad) == "origin[1]: not a finite number, got inf");
  bad = ok;
  bad.base = nan;
  CHECK(field(bad) == "base");
  bad.base = -9.0;
  CHECK(add_error(w, bad) == "base: above the lowest depth (-9 > -10); the solid lies between base and the surface");
  // More than Heightmap::max_depths depths: 2^12 rows of (as depths[0] says) 2^12 + 1; the count
  // is checked before the other rows are read, so they may stay empty here.
  bad = ok;
  bad.depths.assign(std::size_t{1} << 12, {});
  bad.depths[0].assign((std::size_t{1} << 12) + 1, -10.0);
  CHECK(field(bad) == "depths");
  CHECK(add_error(w, bad).find("more than 16777216 depths (4096 x 4097)") != std::string::npos);
  CHECK(w.size() == 0);
  CHECK(add_error(w, ok).empty());
}

TEST_CASE("heightmap: surface formula, accessors and bounds", "[collision][heightmap]") {
  // z = 1 + 2x - y on a 3 x 4 grid is reproduced exactly by both triangles of every cell.
  const Heightmap plane = make_terrain(V2(1, 2), 0.5, 3, 4, [](double x, double y) { return 1 + 2 * x - y; });
  for (const auto& p : {V2(1, 2), V2(1.2, 2.1), V2(1.4, 2.45), V2(2.5, 3), V2(2.0, 2.9)})
    CHECK(plane.height(p.x(), p.y()) == Approx(1 + 2 * p.x() - p.y()).margin(1e-12));
  CHECK(std::isnan(plane.height(0.99, 2.5)));
  CHECK(std::isnan(plane.height(1.5, 3.01)));
  CHECK(plane.resolved_base() == Approx(1 + 2 * 1 - 3 - 1.0));
  // The diagonal runs from (i, j) to (i+1, j+1): a saddle cell shows which.
  Heightmap saddle;
  saddle.cell = 1.0;
  saddle.depths = {{0.0, 1.0}, {1.0, 0.0}};       // (0,0)=0, (1,0)=1, (0,1)=1, (1,1)=0
  CHECK(saddle.height(0.5, 0.5) == Approx(0.0));  // on the diagonal (0,0)-(1,1)
  CHECK(saddle.height(0.75, 0.25) == Approx(0.5));
  CHECK(saddle.height(0.25, 0.75) == Approx(0.5));

  World w(3, 0.25);
  const std::size_t s = w.add(Sphere{V3(0, 0, 0), 1.0});
  const std::size_t t = w.add(plane);
  CHECK(w.heightmap(s) == nullptr);
  REQUIRE(w.heightmap(t) != nullptr);
  CHECK(w.heightmap(t)->depths == plane.depths);
  // Heightmap is an alternative of Obstacle: obstacle() returns it too, and
  // add(const Obstacle&) forwards it to add(const Heightmap&).
  REQUIRE(std::holds_alternative<Heightmap>(w.obstacle(t)));
  CHECK(&std::get<Heightmap>(w.obstacle(t)) == w.heightmap(t));
  CHECK_NOTHROW(w.obstacle(s));
  {
    World v(3, 0.25);
    const sbmpc::collision::Obstacle as_obstacle = plane;
    const std::size_t u = v.add(as_obstacle);
    REQUIRE(v.heightmap(u) != nullptr);
    CHECK(v.bounds(u).isApprox(w.bounds(t)));
    CHECK(v.point_free(V3(2, 2.5, 0)) == w.point_free(V3(2, 2.5, 0)));
    CHECK_FALSE(v.point_free(V3(2, 2.5, plane.resolved_base() + 0.1)));
    World planar(2);
    CHECK_THROWS_AS(planar.add(as_obstacle), std::invalid_argument);
  }
  const auto b = w.bounds(t);
  CHECK(b.min().isApprox(V3(1 - 0.25, 2 - 0.25, plane.resolved_base() - 0.25)));
  CHECK(b.max().isApprox(V3(2.5 + 0.25, 3 + 0.25, 1 + 2 * 2.5 - 2 + 0.25)));
  w.remove(t);
  CHECK_THROWS_AS(w.heightmap(t), std::out_of_range);
  CHECK(w.point_free(V3(2, 2.5, 0)));
}

TEST_CASE("heightmap: below the surface is inside, down to the base; touching counts", "[collision][heightmap]") {
  // A ridge along y: z = -10 on the sides, -4 on the crest line x = 2.
  Heightmap ridge;
  ridge.origin = V2(0, 0);
  ridge.cell = 1.0;
  ridge.base = -12.0;
  ridge.depths.assign(5, {-10.0, -10.0, -4.0, -10.0, -10.0});
  World w(3);
  w.add(ridge);
  check_point(w, V3(2, 2, -4.5), false);    // under the crest
  check_point(w, V3(2, 2, -3.5), true);     // above it
  check_point(w, V3(1.5, 2, -7.2), false);  // under the slope (surface at -7)
  check_point(w, V3(1.5, 2, -6.8), true);
  check_point(w, V3(0.5, 3.5, -11.9), false);  // deep inside, just above the base
  check_point(w, V3(0.5, 3.5, -12.1), true);   // under the base
  check_point(w, V3(-0.1, 2, -11), true);      // outside the footprint
  check_point(w, V3(4.1, 2, -11), true);
  CHECK_FALSE(w.point_free(V3(2, 2, -4)));  // on the crest: touching is a collision
  CHECK_FALSE(w.point_free(V3(3, 1, -10)));

  // The sweep between two free integration states crosses the ridge.
  check_segment(w, V3(0.5, 2, -6), V3(3.5, 2, -6), false);
  check_segment(w, V3(0.5, 2, -3.9), V3(3.5, 2.5, -3.9), true);
  check_segment(w, V3(0.5, 2, -9.0), V3(0.5, 2, -5.0), true);   // vertical, above the surface at -10
  check_segment(w, V3(1.5, 2, -9.0), V3(1.5, 2, -5.0), false);  // vertical, through the slope at -7
}

TEST_CASE("heightmap: a flat heightmap is exactly a box", "[collision][heightmap]") {
  // Footprint [2, 8] x [-1, 3], surface z = -5, base -9: the box center (5, 1, -7), size (6, 4, 4).
  Heightmap flat = make_terrain(V2(2, -1), 0.5, 9, 13, [](double, double) { return -5.0; });
  flat.base = -9.0;
  const std::uint64_t seed = env_count("SBMPC_HEIGHTMAP_SEED", 4242);
  for (const double radius : {0.0, 0.4}) {
    World hm(3, radius);
    World box(3, radius);
    hm.add(flat);
    box.add(Box{V3(5, 1, -7), V3(6, 4, 4), 0.0});
    std::mt19937_64 rng(seed + (radius > 0 ? 1 : 0));
    std::uniform_real_distribution<double> x(0.5, 9.5), y(-2.5, 4.5), z(-10.5, -3.5), len(0.0, 3.0), unit(-1, 1);
    std::size_t n_free = 0, n = 0;
    for (int q = 0; q < 20000; ++q) {
      const V3 a(x(rng), y(rng), z(rng));
      V3 d(unit(rng), unit(rng), unit(rng));
      d = d.normalized() * ((q % 4 == 0) ? 0.0 : len(rng));
      const bool f = box.segment_free(a, V3(a + d));
      ++n;
      n_free += f ? 1 : 0;
      if (hm.segment_free(a, V3(a + d)) != f || hm.point_free(a) != box.point_free(a))
        FAIL_CHECK("radius " << radius << std::setprecision(17) << " a " << a.transpose() << " d " << d.transpose());
    }
    CHECK(n_free > n / 5);
    CHECK(n_free < n - n / 5);
  }
}

TEST_CASE("heightmap: vehicle radius reaches the surface, the skirts and the base", "[collision][heightmap]") {
  Heightmap flat = make_terrain(V2(0, 0), 1.0, 4, 4, [](double, double) { return -5.0; });
  flat.base = -8.0;
  World w(3, 0.5);
  w.add(flat);
  check_point(w, V3(1.5, 1.5, -4.6), false);  // 0.4 above the surface
  check_point(w, V3(1.5, 1.5, -4.4), true);
  check_point(w, V3(-0.4, 1.5, -6), false);  // 0.4 from the x-min skirt
  check_point(w, V3(-0.6, 1.5, -6), true);
  check_point(w, V3(3.4, 1.5, -6), false);  // 0.4 from the x-max skirt
  check_point(w, V3(3.6, 1.5, -6), true);
  check_point(w, V3(1.5, -0.4, -6), false);
  check_point(w, V3(1.5, 3.6, -6), true);
  check_point(w, V3(1.5, 1.5, -8.4), false);  // 0.4 under the base
  check_point(w, V3(1.5, 1.5, -8.6), true);
  check_point(w, V3(-0.25, -0.25, -4.75), false);  // 0.43 from the corner (0, 0, -5)
  check_point(w, V3(-0.3, -0.3, -4.7), true);      // 0.52 from it
  check_segment(w, V3(-2, 1.5, -4.6), V3(5, 1.5, -4.6), false);
  check_segment(w, V3(-2, 1.5, -4.4), V3(5, 1.5, -4.4), true);
  check_segment(w, V3(-0.6, -1, -7), V3(-0.6, 4, -6), true);  // along the skirt, 0.6 away
  check_segment(w, V3(-0.4, -1, -7), V3(-0.4, 4, -6), false);
}

TEST_CASE("heightmap: fast path agrees with FCL on seeded random queries", "[collision][heightmap][fcl]") {
  // SBMPC_HEIGHTMAP_QUERIES for a long run, SBMPC_HEIGHTMAP_SEED to replay.
  const std::size_t queries = env_count("SBMPC_HEIGHTMAP_QUERIES", 3000);
  const std::uint64_t seed = env_count("SBMPC_HEIGHTMAP_SEED", 4242);
  const double band = 1e-6;  // FCL's GJK tolerance and the 1e-7 probe
  for (const double radius : {0.0, 0.25}) {
    const Heightmap t = bumpy(seed);
    World w(3, radius), lo(3, std::max(0.0, radius - band)), hi(3, radius + band);
    for (World* x : {&w, &lo, &hi}) {
      x->add(t);
      x->add(Sphere{V3(4, 4, -8), 1.0});  // mixed with another obstacle kind
    }
    std::mt19937_64 rng(seed + (radius > 0 ? 7 : 0));
    const double base = t.resolved_base();
    std::uniform_real_distribution<double> x(-3.0, 19.0), y(-1.5, 16.0), z(base - 1.5, -3.0), len(0.0, 3.0),
        unit(-1, 1);
    std::size_t n = 0, n_free = 0, n_disagree = 0, n_band = 0, n_deep = 0, n_near = 0;
    auto compare = [&](const V3& a, const V3& b, bool segment) {
      ++n;
      const bool f = segment ? w.segment_free(a, b) : w.point_free(a);
      const bool r = segment ? w.segment_free_fcl(a, b) : w.point_free_fcl(a);
      n_free += f ? 1 : 0;
      if (f == r) return;
      ++n_disagree;
      const bool lo_ok = radius < band || (segment ? lo.segment_free(a, b) && lo.segment_free_fcl(a, b)
                                                   : lo.point_free(a) && lo.point_free_fcl(a));
      const bool hi_hit =
          segment ? !hi.segment_free(a, b) && !hi.segment_free_fcl(a, b) : !hi.point_free(a) && !hi.point_free_fcl(a);
      if (lo_ok && hi_hit) {
        ++n_band;
        return;
      }
      FAIL_CHECK("fast " << f << " vs FCL " << r << (segment ? " segment" : " point") << " radius " << radius
                         << " seed " << seed << std::setprecision(17) << " a " << a.transpose() << " b "
                         << b.transpose());
    };
    for (std::size_t q = 0; q < queries; ++q) {
      const V3 a(x(rng), y(rng), z(rng));
      V3 d(unit(rng), unit(rng), unit(rng));
      d = d.normalized() * ((q % 3 == 0) ? 0.2 : len(rng));
      compare(a, a, false);
      compare(a, V3(a + d), true);
      // Near contact: slide the segment along u to where the fast answer flips
      // (bisection), then probe just around that place.
      V3 u(unit(rng), unit(rng), unit(rng));
      u.normalize();
      const bool f0 = w.segment_free(a, V3(a + d));
      double s_other = 0.0;
      for (double s = 0.5; s <= 4.0 && s_other == 0.0; s += 0.5)
        if (w.segment_free(V3(a + s * u), V3(a + d + s * u)) != f0) s_other = s;
      if (s_other > 0.0) {
        double s_same = 0.0;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (s_same + s_other);
          (w.segment_free(V3(a + mid * u), V3(a + d + mid * u)) == f0 ? s_same : s_other) = mid;
        }
        for (const double off : {-1e-4, -1e-7, 0.0, 1e-7, 1e-4}) {
          const V3 shift = (s_same + off) * u;
          compare(V3(a + shift), V3(a + d + shift), true);
          ++n_near;
        }
      }
      // Just below / above the surface, and wholly inside (short segments deep down).
      const double h = t.height(a.x(), a.y());
      if (std::isfinite(h)) {
        for (const double off : {-1e-3, 1e-3, -0.3, 0.3})
          compare(V3(a.x(), a.y(), h + off), V3(a.x(), a.y(), h + off), false);
        if (h - base > 1.0) {
          const V3 deep(a.x(), a.y(), 0.5 * (h + base));
          compare(deep, V3(deep + 0.05 * d), true);
          ++n_deep;
        }
      }
    }
    std::cout << "[heightmap agreement] seed " << seed << " radius " << radius << ": " << n << " queries, " << n_free
              << " free, " << n_near << " near contact, " << n_deep << " deep inside, " << n_disagree
              << " disagreements (" << n_band << " within " << band << " m of contact)\n";
    CHECK(n_disagree == n_band);
    CHECK(n_free > n / 10);
    CHECK(n_free < n - n / 10);
    CHECK(n_near > n / 10);
  }
}

TEST_CASE("heightmap: warm fast-path queries do not allocate", "[collision][heightmap]") {
  World w(3, 0.2);
  w.add(bumpy(3));
  w.add(Sphere{V3(4, 4, -8), 1.0});
  (void)w.point_free(V3(0, 0, 0));  // builds the grid
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> x(-2.0, 18.0), z(-16.0, -5.0);
  std::vector<V3> pts(500);
  for (auto& p : pts) p = V3(x(rng), x(rng), z(rng));
  std::size_t free_count = 0;
  const long before = sbmpc_test::allocation_count();
  for (std::size_t i = 1; i < pts.size(); ++i) {
    free_count += w.point_free(pts[i]) ? 1 : 0;
    free_count += w.segment_free(pts[i - 1], pts[i]) ? 1 : 0;
  }
  CHECK(sbmpc_test::allocation_count() == before);
  CHECK(free_count > 0);
}
