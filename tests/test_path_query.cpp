// World::path_free, the one-query-per-edge collision check (issue 13), against
// its definition: the conjunction of segment_free over the polyline's
// segments (a second implementation: per-segment cell lists instead of one
// gathering per polyline; both share only the exact narrow-phase kernels,
// which test_collision checks against FCL). Then the planner: SBMPO with a
// World (edges checked by path) plans exactly what it plans with the same
// World seen only through point_free / segment_free (checked per step).
#include "same_plan.hpp"
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/kinematic2d.hpp>
#include <sbmpc/models/kinematic3d.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

using sbmpc::collision::Box;
using sbmpc::collision::Heightmap;
using sbmpc::collision::Obstacle;
using sbmpc::collision::Polygon;
using sbmpc::collision::Sphere;
using sbmpc::collision::World;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

namespace {

constexpr double pi = std::numbers::pi;

/// `count` random obstacles of every kind in [0, 20]^2 (z in [-10, 0]); in 3D
/// also a bumpy terrain (one grid item per heightmap cell: a large world).
World random_world(std::mt19937_64& rng, int dim, int count, double radius, bool terrain) {
  World w(dim, radius);
  std::uniform_real_distribution<double> xy(0.0, 20.0), zz(-10.0, 0.0), size(0.2, 2.5), yaw(-pi, pi), unit(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    const V3 c(xy(rng), xy(rng), dim == 3 ? zz(rng) : 0.0);
    switch (i % 4) {
      case 0:
      case 1:
        w.add(Sphere{c, 0.5 * size(rng)});
        break;
      case 2:
        w.add(Box{c, V3(size(rng), size(rng), size(rng)), yaw(rng)});
        break;
      default: {  // a star-shaped (simple, usually non-convex) polygon
        Polygon p;
        p.z_min = c.z() - size(rng);
        p.z_max = c.z() + size(rng);
        const int n = 3 + static_cast<int>(rng() % 6);
        const double start = yaw(rng);
        for (int k = 0; k < n; ++k) {
          const double a = start + 2 * pi * (k + 0.5 * unit(rng)) / n;
          const double r = 0.3 + 1.5 * unit(rng);
          p.vertices.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
        }
        w.add(p);
      }
    }
  }
  if (terrain) {
    Heightmap t;
    t.origin = V2(-1.0, -1.0);
    t.cell = 0.5;
    for (int i = 0; i < 45; ++i) {
      t.depths.emplace_back();
      for (int j = 0; j < 45; ++j) t.depths.back().push_back(-9.0 + 3.0 * std::sin(0.3 * i) * std::cos(0.25 * j) + unit(rng));
    }
    w.add(t);
  }
  return w;
}

template <int D>
bool per_segment(const World& w, const std::vector<Eigen::Matrix<double, D, 1>>& p) {
  for (std::size_t k = 1; k < p.size(); ++k)
    if (!w.segment_free(p[k - 1], p[k])) return false;
  return true;
}

/// Random polylines (random walks, 2 to 80 points, mostly short steps as an
/// edge's integration states, some long ones past the broad phase's cells),
/// each also slid to where its answer flips and probed around there.
template <int D>
void check_polylines(const World& w, std::mt19937_64& rng, int count) {
  using P = Eigen::Matrix<double, D, 1>;
  std::uniform_real_distribution<double> xy(-2.0, 22.0), zz(-11.0, 1.0), unit(-1.0, 1.0), step(0.01, 0.3);
  auto random_dir = [&] {
    P d;
    for (int i = 0; i < D; ++i) d[i] = unit(rng);
    return d.norm() > 1e-9 ? P(d.normalized()) : P(P::UnitX());
  };
  std::size_t n_free = 0, n_blocked = 0, n_near = 0;
  auto compare = [&](const std::vector<P>& p) {
    const bool by_path = w.path_free(std::span<const P>(p));
    const bool by_segment = per_segment<D>(w, p);
    (by_segment ? n_free : n_blocked) += 1;
    if (by_path != by_segment) {
      std::ostringstream os;
      os.precision(17);
      for (const auto& q : p) os << " (" << q.transpose() << ")";
      FAIL_CHECK("path_free " << by_path << " vs segment_free " << by_segment << " on" << os.str());
    }
  };
  for (int q = 0; q < count; ++q) {
    std::vector<P> p(2 + rng() % 79);
    for (int i = 0; i < D; ++i) p[0][i] = i < 2 ? xy(rng) : zz(rng);
    P dir = random_dir();
    for (std::size_t k = 1; k < p.size(); ++k) {
      const double len = (rng() % 10 == 0) ? 4.0 * step(rng) * 10.0 : step(rng);  // now and then a long step
      dir = (dir + 0.3 * random_dir()).normalized();
      p[k] = p[k - 1] + len * dir;
    }
    compare(p);
    // Slide the polyline along u to where the answer flips, then probe just around it.
    const P u = random_dir();
    auto shifted = [&](double s) {
      std::vector<P> r = p;
      for (auto& x : r) x += s * u;
      return r;
    };
    const bool f0 = per_segment<D>(w, p);
    double s_other = 0.0;
    for (double s = 0.5; s <= 4.0; s += 0.5)
      if (per_segment<D>(w, shifted(s)) != f0) {
        s_other = s;
        break;
      }
    if (s_other == 0.0) continue;
    double s_same = 0.0;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (s_same + s_other);
      (per_segment<D>(w, shifted(mid)) == f0 ? s_same : s_other) = mid;
    }
    for (const double off : {-1e-7, -1e-12, 0.0, 1e-12, 1e-7}) {
      ++n_near;
      compare(shifted(s_same + off));
    }
  }
  INFO("free " << n_free << ", blocked " << n_blocked << ", near contact " << n_near);
  CHECK(n_free > static_cast<std::size_t>(count) / 10);  // both answers are exercised, and the contact band
  CHECK(n_blocked > static_cast<std::size_t>(count) / 10);
  CHECK(n_near > static_cast<std::size_t>(count) / 2);
}

}  // namespace

static_assert(sbmpc::PathCollisionChecker<World, 2> && sbmpc::PathCollisionChecker<World, 3>);

TEST_CASE("path_free is segment_free over every segment of the polyline", "[collision][path]") {
  for (const int dim : {2, 3}) {
    for (const double radius : {0.0, 0.3}) {
      // 30 obstacles: every item's box is scanned; 300 (+ terrain in 3D): the cells the polyline covers.
      for (const int count : {30, 300}) {
        INFO("dim " << dim << " radius " << radius << " obstacles " << count);
        std::mt19937_64 rng(static_cast<std::uint64_t>(1000 * dim + count) + (radius > 0 ? 7 : 0));
        const World w = random_world(rng, dim, count, radius, dim == 3 && count > 100);
        if (dim == 2)
          check_polylines<2>(w, rng, 400);
        else
          check_polylines<3>(w, rng, 400);
      }
    }
  }
}

TEST_CASE("path_free: degenerate polylines", "[collision][path]") {
  World w(2, 0.1);
  w.add(Sphere{V3(0, 0, 0), 1.0});
  const std::vector<V2> none;
  CHECK(w.path_free(std::span<const V2>(none)));
  const std::vector<V2> inside{V2(0.5, 0)}, outside{V2(3, 0)};
  CHECK_FALSE(w.path_free(std::span<const V2>(inside)));  // one point: point_free
  CHECK(w.path_free(std::span<const V2>(outside)));
  const std::vector<V2> across{V2(-3, 0.5), V2(-3, 0.5), V2(3, 0.5)};  // a repeated point, then through the circle
  CHECK_FALSE(w.path_free(std::span<const V2>(across)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<V2> bad{V2(5, 5), V2(nan, 5), V2(6, 6)};
  CHECK_FALSE(w.path_free(std::span<const V2>(bad)));  // as segment_free: not free
  // Queries of the other dimension: a 2D polyline in a 3D world lies in the plane z = 0.
  World w3(3);
  w3.add(Sphere{V3(0, 0, 2), 1.0});
  const std::vector<V2> low{V2(-3, 0), V2(3, 0)};
  CHECK(w3.path_free(std::span<const V2>(low)));
  const std::vector<V3> high{V3(-3, 0, 2), V3(3, 0, 2)};
  CHECK_FALSE(w3.path_free(std::span<const V3>(high)));
  CHECK_FALSE(w.path_free(std::span<const V3>(std::vector<V3>{V3(-3, 0.5, 9), V3(3, 0.5, 9)})));  // 2D world: (x, y)
}

namespace {

/// The same World seen only through the CollisionChecker members: SBMPO then
/// checks every integration step with segment_free (no path_free).
template <int P>
struct PerStep {
  const World* world;
  [[nodiscard]] bool point_free(const sbmpc::Vec<P>& p) const { return world->point_free(p); }
  [[nodiscard]] bool segment_free(const sbmpc::Vec<P>& a, const sbmpc::Vec<P>& b) const {
    return world->segment_free(a, b);
  }
};
static_assert(sbmpc::CollisionChecker<PerStep<2>, 2> && !sbmpc::PathCollisionChecker<PerStep<2>, 2>);

template <class M>
void same_plans(const std::filesystem::path& dir, std::size_t files, double integration_step, std::size_t& successes) {
  std::vector<std::filesystem::path> paths;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".json") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  if (paths.size() > files) paths.resize(files);
  REQUIRE(!paths.empty());
  for (const auto& f : paths) {
    auto c = sbmpc::io::load_scenario(f).as<M>();
    INFO(f.filename().string() << " integration_step " << integration_step);
    c.settings.time_limit = 0.0;
    c.settings.max_expansions = M::position_dim == 2 ? 20000 : 5000;
    if (integration_step > 0) c.settings.integration_step = integration_step;  // > 64 steps per edge: chunked
    constexpr int P = M::position_dim;
    sbmpc::Sbmpo<M, World> by_path(c.model, *c.world, c.settings);
    const PerStep<P> stepwise{c.world.get()};
    sbmpc::Sbmpo<M, PerStep<P>> by_step(c.model, stepwise, c.settings);
    const auto a = by_path.plan(c.problem);
    const auto b = by_step.plan(c.problem);
    require_same_plan(a, b);
    successes += a.status == sbmpc::PlanStatus::success;
  }
}

}  // namespace

TEST_CASE("SBMPO plans the same with edges checked by path or per step", "[search][collision][path]") {
  const std::filesystem::path data = SBMPC_DATA_DIR "/scenarios";
  std::size_t successes = 0;
  same_plans<sbmpc::models::Kinematic2D>(data / "table-4.3", 25, -1.0, successes);  // 10 steps per edge: chunks 4 + 6
  same_plans<sbmpc::models::Kinematic2D>(data / "table-4.3", 5, 0.01, successes);   // 100: 4 + 8 + 16 + 32 + 40
  same_plans<sbmpc::models::Kinematic3D>(data / "sec-4.2.4", 10, -1.0, successes);
  same_plans<sbmpc::models::Kinematic3D>(data / "terrain", 2, -1.0, successes);
  CHECK(successes >= 30);
}
