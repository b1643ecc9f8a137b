// sbmpc::sin_cos (the models' sin and cos) against an independent truth: the C
// library's long double sinl/cosl (64-bit or 113-bit significands), and known values.
#include <sbmpc/base/sin_cos.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

using sbmpc::sin_cos;

namespace {

/// |got - truth| in units of the spacing of doubles at truth (the ulp of the
/// double nearest truth, away from zero). Below 1 means got is one of the two
/// doubles around truth (faithful rounding); correct rounding gives <= 0.5.
double ulp_error(double got, long double truth) {
  const double nearest = static_cast<double>(truth);
  const double mag = std::abs(nearest);
  const double ulp = mag == 0.0 ? std::numeric_limits<double>::denorm_min()
                                : std::nextafter(mag, std::numeric_limits<double>::infinity()) - mag;
  return static_cast<double>(std::abs(static_cast<long double>(got) - truth) / ulp);
}

struct Worst {
  double sin = 0.0, cos = 0.0;
  void add(double x) {
    const sbmpc::SinCos sc = sin_cos(x);
    const auto lx = static_cast<long double>(x);
    sin = std::max(sin, ulp_error(sc.sin, std::sin(lx)));
    cos = std::max(cos, ulp_error(sc.cos, std::cos(lx)));
  }
};

}  // namespace

TEST_CASE("sin_cos is faithfully rounded (below 1 ulp) for |x| <= 2^16", "[sin_cos]") {
  REQUIRE(std::numeric_limits<long double>::digits > std::numeric_limits<double>::digits);
  std::mt19937_64 rng(20261221);
  // The models' angles live in [-2 pi, 2 pi]; wider ranges exercise the reduction.
  for (const double range : {1e-300, 1e-8, 0.1, std::numbers::pi / 4, 1.0, 2.0 * std::numbers::pi, 100.0, 1e4, 65536.0}) {
    std::uniform_real_distribution<double> draw(-range, range);
    Worst worst;
    for (int i = 0; i < 200000; ++i) worst.add(draw(rng));
    INFO("range " << range << ": worst sin " << worst.sin << " ulp, cos " << worst.cos << " ulp");
    CHECK(worst.sin < 1.0);
    CHECK(worst.cos < 1.0);
  }
  // Around the quadrant boundaries k pi/2 (where the reduced argument is tiny
  // and cancellation is worst) and the polynomial's edges k pi/2 +- pi/4.
  Worst edges;
  for (int k = -41720; k <= 41720; k += 7) {
    for (const double offset : {0.0, std::numbers::pi / 4, -std::numbers::pi / 4}) {
      double x = k * (std::numbers::pi / 2) + offset;
      for (int step = 0; step < 4; ++step) {
        edges.add(x);
        edges.add(-x);
        x = std::nextafter(x, std::numeric_limits<double>::infinity());
      }
    }
  }
  INFO("quadrant edges: worst sin " << edges.sin << " ulp, cos " << edges.cos << " ulp");
  CHECK(edges.sin < 1.0);
  CHECK(edges.cos < 1.0);
}

TEST_CASE("sin_cos gives the known values and symmetries", "[sin_cos]") {
  CHECK(sin_cos(0.0).sin == 0.0);
  CHECK(!std::signbit(sin_cos(0.0).sin));
  CHECK(std::signbit(sin_cos(-0.0).sin));  // sin(-0) = -0
  CHECK(sin_cos(0.0).cos == 1.0);
  CHECK(sin_cos(-0.0).cos == 1.0);
  const double tiny = std::numeric_limits<double>::denorm_min();
  CHECK(sin_cos(tiny).sin == tiny);
  CHECK(sin_cos(1e-200).sin == 1e-200);
  // pi/6, pi/3, pi/4 as doubles are within 1 ulp of the true angles, whose sin or cos is 0.5 or sqrt(2)/2.
  CHECK(sin_cos(std::numbers::pi / 6).sin == Approx(0.5).epsilon(3e-16));
  CHECK(sin_cos(std::numbers::pi / 3).cos == Approx(0.5).epsilon(3e-16));
  CHECK(sin_cos(std::numbers::pi / 4).sin == Approx(std::numbers::sqrt2 / 2).epsilon(3e-16));
  // sin(double(pi)) = pi - double(pi) = 1.2246467991473532e-16 (to 17 digits).
  CHECK(sin_cos(std::numbers::pi).sin == Approx(1.2246467991473532e-16).epsilon(1e-15));
  CHECK(sin_cos(std::numbers::pi).cos == -1.0);
  // sin is odd and cos even, bit for bit (the reduction and polynomials are symmetric).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> draw(-10.0, 10.0);
  for (int i = 0; i < 10000; ++i) {
    const double x = draw(rng);
    const sbmpc::SinCos p = sin_cos(x), m = sin_cos(-x);
    REQUIRE(m.sin == -p.sin);
    REQUIRE(m.cos == p.cos);
    REQUIRE(std::abs(p.sin * p.sin + p.cos * p.cos - 1.0) <= 4e-16);
  }
}

TEST_CASE("sin_cos falls back to the C library outside 2^16 and propagates NaN", "[sin_cos]") {
  for (const double x : {65536.5, -1e6, 1e300, -std::numeric_limits<double>::max()}) {
    CHECK(sin_cos(x).sin == std::sin(x));
    CHECK(sin_cos(x).cos == std::cos(x));
  }
  for (const double x : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity()}) {
    CHECK(std::isnan(sin_cos(x).sin));
    CHECK(std::isnan(sin_cos(x).cos));
  }
}
