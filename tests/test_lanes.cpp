// Lanes (sbmpc/base/lanes.hpp) and what is built on them: every lane of every
// operation is the scalar operation bit for bit (the lane rollouts' exactness rests
// on it), sin_cos() of Lanes is the scalar sin_cos() lane by lane, the lane derivatives
// (and Kinematic3D's and NPS AUV II full's lane guards) are the scalar ones, and SBMPO with lockstep rollouts plans exactly as
// with one rollout at a time, four samples at a time (AVX2) as two. Built twice:
// with SSE2, Lanes<4> in AVX2 (test_models), and with SBMPC_NO_SIMD, the portable
// loops (test_lanes_portable).
#include "brute_force_balls.hpp"
#include "same_plan.hpp"
#include <sbmpc/base/lanes.hpp>
#include <sbmpc/base/sin_cos.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/kinematic2d.hpp>
#include <sbmpc/models/kinematic3d.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <type_traits>
#include <vector>

namespace {

using sbmpc::Lanes;
using sbmpc::Vec;

/// Equal bits, or both NaN (a NaN's payload is not specified by the scalar code either).
bool same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b) || (std::isnan(a) && std::isnan(b));
}

/// Values that exercise signs, zeros, the sin_cos reduction limits, infinities and NaN.
std::vector<double> probe_values() {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v{0.0,  -0.0,  1.0,     -1.0,    0x1p-27, -0x1p-27, 0x1.fffffffffffffp-28, 1e-300, -1e-300,
                        0x1p16, -0x1p16, 0x1.0000000000001p16, -0x1.0000000000001p16, 1e300, -1e300, inf, -inf,
                        std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::denorm_min()};
  const double pio4 = 0.78539816339744830962;
  for (int k = -12; k <= 12; ++k) {  // quadrant boundaries, and one ulp either side
    const double b = k * pio4;
    v.insert(v.end(), {b, std::nextafter(b, inf), std::nextafter(b, -inf)});
  }
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> small(-10.0, 10.0), wide(-70000.0, 70000.0);
  std::uniform_int_distribution<int> expo(-60, 20);
  for (int i = 0; i < 20000; ++i) {
    v.push_back(small(rng));
    v.push_back(wide(rng));
    v.push_back(std::ldexp(small(rng), expo(rng)));
  }
  return v;
}

template <int W>
Lanes<W> lanes_of(const std::vector<double>& v, std::size_t at) {
  double a[W];
  for (int l = 0; l < W; ++l) a[l] = v[(at + static_cast<std::size_t>(l) * 7919) % v.size()];
  return Lanes<W>::load(a);
}

template <int W>
void check_operations() {
  const std::vector<double> v = probe_values();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Lanes<W> a = lanes_of<W>(v, i), b = lanes_of<W>(v, i * 31 + 5);
    double x[W], y[W];
    a.store(x);
    b.store(y);
    double r[W];
    const auto expect = [&](const Lanes<W>& got, auto&& scalar, const char* what) {
      got.store(r);
      for (int l = 0; l < W; ++l) {
        INFO(what << " lane " << l << " of " << x[l] << ", " << y[l]);
        REQUIRE(same(r[l], scalar(x[l], y[l])));
      }
    };
    expect(a + b, [](double p, double q) { return p + q; }, "+");
    expect(a - b, [](double p, double q) { return p - q; }, "-");
    expect(a * b, [](double p, double q) { return p * q; }, "*");
    expect(a * 0.1, [](double p, double) { return p * 0.1; }, "* scalar");
    expect(1.5 - a, [](double p, double) { return 1.5 - p; }, "scalar -");
    expect(sqrt(a), [](double p, double) { return std::sqrt(p); }, "sqrt");
    expect(abs(a), [](double p, double) { return std::abs(p); }, "abs");
    expect(max(a, b), [](double p, double q) { return std::max(p, q); }, "max");
    const auto bits = [&](const sbmpc::LaneMask<W>& m, auto&& scalar, const char* what) {
      const unsigned got = m.bits();
      for (int l = 0; l < W; ++l) {
        INFO(what << " lane " << l << " of " << x[l] << ", " << y[l]);
        REQUIRE(((got >> l) & 1u) == (scalar(x[l], y[l]) ? 1u : 0u));
      }
    };
    bits(a < b, [](double p, double q) { return p < q; }, "<");
    bits(a <= b, [](double p, double q) { return p <= q; }, "<=");
    bits(a >= b, [](double p, double q) { return p >= q; }, ">=");
    bits(a > b, [](double p, double q) { return p > q; }, ">");
    bits((a <= b) & (a >= b), [](double p, double q) { return p <= q && p >= q; }, "&");
    bits((a < b) ^ (a > b), [](double p, double q) { return (p < q) != (p > q); }, "^");
    expect(select(a < b, a, b), [](double p, double q) { return p < q ? p : q; }, "select");
    expect(negate_where(a < b, a), [](double p, double q) { return p < q ? -p : p; }, "negate_where");
    // int_bit: bits of static_cast<int32_t>(k) for integral k, negative ones included.
    double k[W];
    for (int l = 0; l < W; ++l) k[l] = std::trunc(std::fmod(x[l], 1e6));
    for (int l = 0; l < W; ++l)
      if (!std::isfinite(k[l])) k[l] = -3.0;
    const Lanes<W> kl = Lanes<W>::load(k);
    for (int bit = 0; bit < 2; ++bit) {
      const unsigned got = sbmpc::int_bit(kl, bit).bits();
      for (int l = 0; l < W; ++l) {
        INFO("int_bit " << bit << " of " << k[l]);
        REQUIRE(((got >> l) & 1u) == ((static_cast<std::uint32_t>(static_cast<std::int32_t>(k[l])) >> bit) & 1u));
      }
    }
  }
}

template <int W>
void check_sin_cos() {
  const std::vector<double> v = probe_values();
  std::size_t fast = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Lanes<W> a = lanes_of<W>(v, i);
    double x[W], s[W], c[W];
    a.store(x);
    const auto sc = sbmpc::sin_cos(a);
    sc.sin.store(s);
    sc.cos.store(c);
    bool all_reduced = true;
    for (int l = 0; l < W; ++l) {
      const sbmpc::SinCos e = sbmpc::sin_cos(x[l]);
      INFO("lane " << l << " of x = " << x[l]);
      REQUIRE(same(s[l], e.sin));
      REQUIRE(same(c[l], e.cos));
      all_reduced = all_reduced && std::abs(x[l]) <= 0x1p16;
    }
    fast += all_reduced ? 1 : 0;
  }
  CHECK(fast * 2 > v.size());  // most groups take the lane polynomial, not the per-lane fallback
}

/// Lanes<4> is one AVX register (SBMPC_LANES_AVX2): its operations run only on a CPU with AVX2.
bool lanes4_run_here() {
#ifdef SBMPC_LANES_AVX2
  if (!sbmpc::cpu_has_avx2()) {
    WARN("this CPU has no AVX2: Lanes<4> not checked");
    return false;
  }
#endif
  return true;
}

}  // namespace

TEST_CASE("lanes: every operation is the scalar operation, lane by lane", "[lanes]") {
  check_operations<2>();
  if (lanes4_run_here()) check_operations<4>();
}

TEST_CASE("lanes: sin_cos of every lane is the scalar sin_cos bit for bit", "[lanes][sin_cos]") {
  check_sin_cos<2>();
  if (lanes4_run_here()) check_sin_cos<4>();
}

TEST_CASE("lanes: Kinematic2D's lane derivative is its derivative", "[lanes][kinematic2d]") {
  const sbmpc::models::Kinematic2D m;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-50.0, 50.0), ang(-20.0, 20.0), speed(0.0, 2.0), turn(-0.3, 0.3);
  for (int i = 0; i < 20000; ++i) {
    Vec<3> x[2];
    Vec<2> u[2];
    for (int l = 0; l < 2; ++l) {
      x[l] = Vec<3>(pos(rng), pos(rng), i % 50 == 0 ? 0.0 : ang(rng));
      u[l] = Vec<2>(speed(rng), turn(rng));
    }
    const auto d = m.derivative(sbmpc::gather<2, 3>(x), sbmpc::gather<2, 2>(u));
    for (int j = 0; j < 3; ++j) {
      double got[2];
      d[static_cast<std::size_t>(j)].store(got);
      for (int l = 0; l < 2; ++l) REQUIRE(same(got[l], m.derivative(x[l], u[l])[j]));
    }
  }
}

TEST_CASE("lanes: Kinematic3D's lane derivative and guard are its derivative and guard", "[lanes][kinematic3d]") {
  const sbmpc::models::Kinematic3D m;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-50.0, 50.0), ang(-1.6, 1.6), wide(-20.0, 20.0), in(-2.0, 2.0);
  std::size_t guarded = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec<6> x[2], u[2];
    for (int l = 0; l < 2; ++l) {
      x[l] << pos(rng), pos(rng), pos(rng), ang(rng), ang(rng), wide(rng);
      if (i % 40 == 0) x[l][4] = (l == 0 ? 1.0 : -1.0) * sbmpc::models::Kinematic3D::max_abs_pitch;  // the guard's edge
      for (int j = 0; j < 6; ++j) u[l][j] = in(rng);
    }
    const auto xl = sbmpc::gather<2, 6>(x);
    const auto d = m.derivative(xl, sbmpc::gather<2, 6>(u));
    for (int j = 0; j < 6; ++j) {
      double got[2];
      d[static_cast<std::size_t>(j)].store(got);
      for (int l = 0; l < 2; ++l) REQUIRE(same(got[l], m.derivative(x[l], u[l])[j]));
    }
    const unsigned valid = m.valid(xl).bits();
    for (int l = 0; l < 2; ++l) {
      REQUIRE(((valid >> l) & 1u) == (m.valid(x[l]) ? 1u : 0u));
      guarded += m.valid(x[l]) ? 0 : 1;
    }
  }
  CHECK(guarded > 1000);  // both answers exercised
}

TEMPLATE_TEST_CASE("lanes: the NPS AUV II lane derivatives (and the full model's guard) are the scalar ones",
                   "[lanes][nps]", sbmpc::models::NpsAuv2Decoupled, sbmpc::models::NpsAuv2Full) {
  const TestType m;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Vec<12> scale = (Vec<12>() << 2.5, 2.5, 2.5, 0.3, 0.3, 0.5, 150, 150, 30, 0.5, 1.6, 7.0).finished();
  std::size_t guarded = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec<12> x[2];
    Vec<5> u[2];
    for (int l = 0; l < 2; ++l) {
      for (int j = 0; j < 12; ++j) x[l][j] = scale[j] * unit(rng);
      for (int j = 0; j < 4; ++j) u[l][j] = 0.4 * unit(rng);
      u[l][4] = 1600.0 * unit(rng);
      switch ((i + 3 * l) % 12) {  // the model's special cases, in one lane or both
        case 1: x[l][0] = 0.0; break;                                       // u = 0: the propulsion limits
        case 2: x[l][0] = 0.0; u[l][4] = 0.0; break;                        // u = n = 0
        case 3: x[l][0] = -0.0; break;
        case 4: u[l][4] = 0.0; break;                                       // sgn(n) = 0
        case 5: x[l][1] = x[l][2] = x[l][4] = x[l][5] = 0.0; break;         // Ucf = 0 at every station
        case 6: {  // Ucf = 0 at station 6 only: a = v + x r = 0, b = w - x q = 0
          namespace c = sbmpc::models::nps_auv2;
          x[l][1] = x[l][5] = 0.0;
          x[l][2] = (-0.5 * c::L + 6 * c::cross_flow_dx) * x[l][4];
          break;
        }
        case 7: x[l][10] = (l == 0 ? 1.0 : -1.0) * sbmpc::models::NpsAuv2Full::max_abs_pitch; break;  // the guard's edge
        case 8: x[l][3] = nan; break;
        case 9: x[l][7] = inf; break;
        default: break;
      }
    }
    const auto xl = sbmpc::gather<2, 12>(x);
    const auto d = m.derivative(xl, sbmpc::gather<2, 5>(u));
    for (int l = 0; l < 2; ++l) {
      const Vec<12> want = m.derivative(x[l], u[l]);
      for (int j = 0; j < 12; ++j) {
        double got[2];
        d[static_cast<std::size_t>(j)].store(got);
        INFO("sample " << i << ", lane " << l << ", coordinate " << j);
        REQUIRE(same(got[l], want[j]));
      }
    }
    if constexpr (std::is_same_v<TestType, sbmpc::models::NpsAuv2Full>) {
      const unsigned valid = m.valid(xl).bits();
      for (int l = 0; l < 2; ++l) {
        REQUIRE(((valid >> l) & 1u) == (m.valid(x[l]) ? 1u : 0u));
        guarded += m.valid(x[l]) ? 0 : 1;
      }
    }
  }
  if constexpr (std::is_same_v<TestType, sbmpc::models::NpsAuv2Full>) CHECK(guarded > 5000);  // both answers exercised
}

namespace {

/// BruteForceBalls answering path_free() too: SBMPO then checks edges by path and,
/// for a lane model with Euler, integrates its samples in lockstep (lane rollouts).
template <int P>
struct PathBalls {
  const BruteForceBalls<P>* balls;
  [[nodiscard]] bool point_free(const Vec<P>& p) const { return balls->point_free(p); }
  [[nodiscard]] bool segment_free(const Vec<P>& a, const Vec<P>& b) const { return balls->segment_free(a, b); }
  [[nodiscard]] bool path_free(std::span<const Vec<P>> p) const {
    for (std::size_t i = 1; i < p.size(); ++i)
      if (!balls->segment_free(p[i - 1], p[i])) return false;
    return true;
  }
};

/// Plans with lane rollouts (four samples at a time where the CPU has AVX2, and two)
/// and with per-step scalar rollouts must be the same.
template <class M>
bool same_plans(const M& m, const BruteForceBalls<M::position_dim>& world, const sbmpc::Settings<M::state_dim>& s,
                const sbmpc::Problem<M>& pr) {
  using ByLanes = sbmpc::Sbmpo<M, PathBalls<M::position_dim>>;
  using OneByOne = sbmpc::Sbmpo<M, BruteForceBalls<M::position_dim>>;  // segment_free per step: the scalar rollout
  static_assert(ByLanes::lane_rollouts && !OneByOne::lane_rollouts);
  const PathBalls<M::position_dim> by_path{&world};
  ByLanes lanes(m, by_path, s);
  ByLanes pairs(m, by_path, s);
  OneByOne scalar(m, world, s);
#ifdef SBMPC_LANES_AVX2
  REQUIRE(lanes.wide_lanes() == sbmpc::cpu_has_avx2());  // on by default where it can run
#endif
  REQUIRE_FALSE(pairs.set_wide_lanes(false));
  REQUIRE_FALSE(scalar.wide_lanes());
  const auto a = lanes.plan(pr);
  const auto two = pairs.plan(pr);
  const auto b = scalar.plan(pr);
  require_same_plan(a, b);
  require_same_plan(two, b);
  // Every stored edge re-integrated by the scalar rollout: the same end, steps and cost.
  CHECK(lanes.check_invariants().empty());
  CHECK(pairs.check_invariants().empty());
  return a.status == sbmpc::PlanStatus::success;
}

}  // namespace

TEST_CASE("lanes: SBMPO with lockstep rollouts plans as with one rollout at a time", "[lanes][search]") {
  using K2 = sbmpc::models::Kinematic2D;
  const K2 m;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> c(1.0, 19.0), r(0.4, 1.4);
  std::size_t successes = 0;
  for (int scene = 0; scene < 40; ++scene) {
    BruteForceBalls<2> world;
    const Vec<2> goal(19.0, 18.0);
    while (world.balls.size() < 25) {
      const Vec<2> centre(c(rng), c(rng));
      const double radius = r(rng);
      if (centre.norm() < radius + 1.0 || (centre - goal).norm() < radius + 1.0) continue;
      world.balls.push_back({centre, radius});
    }
    if (scene % 3 == 2) world.balls.push_back({goal - Vec<2>(0.75, 0.25), 0.45});  // edges reaching the goal through it are blocked
    auto s = sbmpc::default_settings(m);
    s.time_limit = 0.0;
    s.max_expansions = 4000;
    s.branching = std::array{10, 7, 9, 1, 2, 3}[static_cast<std::size_t>(scene) % 6];  // lane groups, one left over
    if (scene % 5 == 4) s.integration_step = 0.01;                                       // 100 steps: chunks 4..64
    auto pr = sbmpc::default_problem(m, Vec<3>(0.0, 0.0, 0.6), {goal, 0.5});
    if (scene % 4 == 3) pr.state_bounds = {Vec<3>(-0.3, -0.3, -0.2), Vec<3>(20.0, 20.0, 1.4)};  // edges leave the bounds
    INFO("scene " << scene << ", branching " << s.branching << ", integration step " << s.integration_step);
    successes += same_plans(m, world, s, pr) ? 1 : 0;
  }
  CHECK(successes >= 20);
}

TEST_CASE("lanes: Kinematic3D plans with lockstep rollouts as with one at a time, its guard per lane",
          "[lanes][search][kinematic3d]") {
  using K3 = sbmpc::models::Kinematic3D;
  const K3 m;
  constexpr double deg = 3.14159265358979323846 / 180.0;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> c(1.0, 9.0), depth(-14.0, -6.0), r(0.4, 1.0);
  std::size_t successes = 0;
  for (int scene = 0; scene < 12; ++scene) {
    BruteForceBalls<3> world;
    const Vec<3> goal(9.0, 8.0, scene % 2 == 0 ? -11.0 : -16.0);
    while (world.balls.size() < 8) {
      const Vec<3> centre(c(rng), c(rng), depth(rng));
      const double radius = r(rng);
      if ((centre - Vec<3>(0, 0, -10)).norm() < radius + 1.0 || (centre - goal).norm() < radius + 1.0) continue;
      world.balls.push_back({centre, radius});
    }
    auto s = sbmpc::default_settings(m);
    s.time_limit = 0.0;
    s.max_expansions = 1500;
    s.grid_resolution = m.grid_resolution(0.5);
    s.branching = std::array{25, 9, 4}[static_cast<std::size_t>(scene) % 3];
    Vec<6> start;
    start << 0, 0, -10, 0, 0, std::atan2(8.0, 9.0);
    auto pr = sbmpc::default_problem(m, start, {goal, 0.5});
    if (scene % 2 == 1) {  // pitch rates of 30 deg/s and pitch bounds past the guard's 85 deg: the guard cuts edges
      pr.state_bounds.min[4] = -1.6;
      pr.state_bounds.max[4] = 1.6;
      pr.input_bounds.min[4] = -30.0 * deg;
      pr.input_bounds.max[4] = 30.0 * deg;
    }
    INFO("scene " << scene << ", branching " << s.branching);
    successes += same_plans(m, world, s, pr) ? 1 : 0;
  }
  CHECK(successes >= 4);
}

TEMPLATE_TEST_CASE("lanes: NPS AUV II plans with lockstep rollouts as with one at a time", "[lanes][search][nps]",
                   sbmpc::models::NpsAuv2Decoupled, sbmpc::models::NpsAuv2Full) {
  const TestType m;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> cx(8.0, 40.0), cy(-12.0, 12.0), depth(-14.0, -6.0), r(1.5, 4.0);
  std::size_t successes = 0;
  for (int scene = 0; scene < 8; ++scene) {
    BruteForceBalls<3> world;
    const Vec<3> goal(48.0, scene % 2 == 0 ? 0.0 : 10.0, -10.0);
    while (world.balls.size() < 6) {
      const Vec<3> centre(cx(rng), cy(rng), depth(rng));
      const double radius = r(rng);
      if ((centre - Vec<3>(0, 0, -10)).norm() < radius + 4.0 || (centre - goal).norm() < radius + 3.0) continue;
      world.balls.push_back({centre, radius});
    }
    auto s = sbmpc::default_settings(m);  // Table 4.7
    s.time_limit = 0.0;
    s.max_expansions = 1500;
    s.branching = std::array{20, 7, 5, 1}[static_cast<std::size_t>(scene) % 4];  // pairs, one left over, one alone
    Vec<12> start = Vec<12>::Zero();
    start[0] = 1.0;  // surge [m/s]
    start[8] = -10.0;
    auto pr = sbmpc::default_problem(m, start, {goal, 2.0});
    if (scene % 4 == 2) {  // a tight depth band: edges leave the bounds
      pr.state_bounds.min[8] = -11.0;
      pr.state_bounds.max[8] = -9.0;
    }
    INFO("scene " << scene << ", branching " << s.branching);
    successes += same_plans(m, world, s, pr) ? 1 : 0;
  }
  CHECK(successes >= 3);
}
