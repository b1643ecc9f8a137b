// Collision query cost: the World fast path (uniform grid + closed forms)
// against its FCL reference path (DynamicAABBTree + fcl::collide), for the
// dissertation's obstacle fields: 30 circles in 2D (Table 4.3) and 40
// spheres in 3D (sec. 4.2.4). Time per iteration = time per query.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <numbers>
#include <random>
#include <sbmpc/collision/world.hpp>
#include <vector>

namespace {

using sbmpc::collision::Box;
using sbmpc::collision::Polygon;
using sbmpc::collision::Sphere;
using sbmpc::collision::World;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

constexpr std::size_t n_queries = 4096;  // power of two, cycled through

struct Field2D {
  World world{2};
  std::vector<V2> a, b;  // points, and 0.2 m segments a -> b
  Field2D() {
    std::mt19937_64 rng(43);
    std::uniform_real_distribution<double> xy(0.0, 20.0);
    std::uniform_real_distribution<double> rad(0.5, 1.3);
    std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
    for (int i = 0; i < 30; ++i) world.add(Sphere{V3(xy(rng), xy(rng), 0.0), rad(rng)});
    for (std::size_t i = 0; i < n_queries; ++i) {
      const V2 p(xy(rng), xy(rng));
      const double h = heading(rng);
      a.push_back(p);
      b.push_back(p + 0.2 * V2(std::cos(h), std::sin(h)));
    }
  }
};

struct Field3D {
  World world{3};
  std::vector<V3> a, b;
  explicit Field3D(bool mixed = false) {
    std::mt19937_64 rng(44);
    std::uniform_real_distribution<double> xy(0.0, 25.0);
    std::uniform_real_distribution<double> zz(-20.0, 0.0);
    std::uniform_real_distribution<double> rad(0.5, 1.5);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int i = 0; i < 40; ++i) world.add(Sphere{V3(xy(rng), xy(rng), zz(rng)), rad(rng)});
    if (mixed) {
      for (int i = 0; i < 10; ++i)
        world.add(Box{V3(xy(rng), xy(rng), zz(rng)), V3(2 * rad(rng), 2 * rad(rng), 2 * rad(rng)), unit(rng)});
      for (int i = 0; i < 5; ++i) {
        const V2 c(xy(rng), xy(rng));
        const double z0 = zz(rng);
        world.add(Polygon{{c + V2(0, 0), c + V2(3, 0), c + V2(3, 3), c + V2(2, 3), c + V2(2, 1), c + V2(1, 1),
                           c + V2(1, 3), c + V2(0, 3)},
                          z0,
                          z0 + 2.0});
      }
    }
    for (std::size_t i = 0; i < n_queries; ++i) {
      const V3 p(xy(rng), xy(rng), zz(rng));
      V3 d(unit(rng), unit(rng), unit(rng));
      a.push_back(p);
      b.push_back(p + 0.2 * d.normalized());
    }
  }
};

const Field2D& field2d() {
  static const Field2D f;
  return f;
}
const Field3D& field3d() {
  static const Field3D f;
  return f;
}
const Field3D& field3d_mixed() {
  static const Field3D f(true);
  return f;
}

template <class Field, class Query>
void run(benchmark::State& state, const Field& f, Query query) {
  std::size_t i = 0;
  std::size_t free_count = 0;
  for (auto _ : state) {
    const bool ok = query(f.world, f.a[i], f.b[i]);
    benchmark::DoNotOptimize(ok);
    free_count += ok ? 1 : 0;
    i = (i + 1) & (n_queries - 1);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["free_frac"] =
      static_cast<double>(free_count) / static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
}

constexpr auto point_fast = [](const World& w, const auto& a, const auto&) { return w.point_free(a); };
constexpr auto point_fcl = [](const World& w, const auto& a, const auto&) { return w.point_free_fcl(a); };
constexpr auto segment_fast = [](const World& w, const auto& a, const auto& b) { return w.segment_free(a, b); };
constexpr auto segment_fcl = [](const World& w, const auto& a, const auto& b) { return w.segment_free_fcl(a, b); };

void BM_point_2d_30circles_fast(benchmark::State& s) { run(s, field2d(), point_fast); }
void BM_point_2d_30circles_fcl(benchmark::State& s) { run(s, field2d(), point_fcl); }
void BM_segment_2d_30circles_fast(benchmark::State& s) { run(s, field2d(), segment_fast); }
void BM_segment_2d_30circles_fcl(benchmark::State& s) { run(s, field2d(), segment_fcl); }
void BM_point_3d_40spheres_fast(benchmark::State& s) { run(s, field3d(), point_fast); }
void BM_point_3d_40spheres_fcl(benchmark::State& s) { run(s, field3d(), point_fcl); }
void BM_segment_3d_40spheres_fast(benchmark::State& s) { run(s, field3d(), segment_fast); }
void BM_segment_3d_40spheres_fcl(benchmark::State& s) { run(s, field3d(), segment_fcl); }
// 40 spheres + 10 yawed boxes + 5 U prisms.
void BM_segment_3d_mixed_fast(benchmark::State& s) { run(s, field3d_mixed(), segment_fast); }
void BM_segment_3d_mixed_fcl(benchmark::State& s) { run(s, field3d_mixed(), segment_fcl); }
// 2 m segments (longer than a grid cell: the multi-cell path).
void BM_long_segment_2d_30circles_fast(benchmark::State& s) {
  run(s, field2d(), [](const World& w, const V2& a, const V2& b) { return w.segment_free(a, a + 10.0 * (b - a)); });
}
void BM_long_segment_2d_30circles_fcl(benchmark::State& s) {
  run(s, field2d(), [](const World& w, const V2& a, const V2& b) { return w.segment_free_fcl(a, a + 10.0 * (b - a)); });
}

}  // namespace

BENCHMARK(BM_point_2d_30circles_fast);
BENCHMARK(BM_point_2d_30circles_fcl);
BENCHMARK(BM_segment_2d_30circles_fast);
BENCHMARK(BM_segment_2d_30circles_fcl);
BENCHMARK(BM_point_3d_40spheres_fast);
BENCHMARK(BM_point_3d_40spheres_fcl);
BENCHMARK(BM_segment_3d_40spheres_fast);
BENCHMARK(BM_segment_3d_40spheres_fcl);
BENCHMARK(BM_segment_3d_mixed_fast);
BENCHMARK(BM_segment_3d_mixed_fcl);
BENCHMARK(BM_long_segment_2d_30circles_fast);
BENCHMARK(BM_long_segment_2d_30circles_fcl);
