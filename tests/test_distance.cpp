// The fast path's distance kernels (<sbmpc/collision/distance.hpp>), each
// against an independent truth: hand-computed values, and on seeded random
// inputs numerical minimisation (golden-section search over the segment
// parameter / the shape's parameters, exact for the convex cases) or dense
// sampling of the segment with a Lipschitz bound (non-convex polygons).
// The test never uses one kernel to check another.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <sbmpc/collision/distance.hpp>
#include <vector>

namespace dist = sbmpc::collision::distance;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

namespace {

constexpr double pi = std::numbers::pi;

// ------------------------------------------------------- independent truths

/// min of a unimodal f over [lo, hi] by golden-section search (plus the ends).
double golden_min(const std::function<double(double)>& f, double lo, double hi, int iters = 80) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < iters; ++i) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = f(d);
    }
  }
  return std::min({fc, fd, f(lo), f(hi)});
}

template <int D>
using Vd = Eigen::Matrix<double, D, 1>;

/// Point-segment squared distance: minimise over the segment parameter.
template <int D>
double bf_point_segment(const Vd<D>& p, const Vd<D>& a, const Vd<D>& b) {
  return golden_min([&](double t) { return (a + t * (b - a) - p).squaredNorm(); }, 0.0, 1.0);
}

/// Point to box [-h, h]: minimise each (separable) coordinate over [-h_i, h_i].
template <int D>
double bf_point_box(const Vd<D>& q, const Vd<D>& h) {
  double s = 0.0;
  for (int i = 0; i < D; ++i)
    s += golden_min([&](double x) { return (q[i] - x) * (q[i] - x); }, -h[i], h[i], 60);
  return s;
}

/// Segment-segment squared distance: nested minimisation over both parameters
/// (jointly convex, so the inner minimum is convex in the outer parameter).
template <int D>
double bf_segment_segment(const Vd<D>& p0, const Vd<D>& p1, const Vd<D>& q0, const Vd<D>& q1) {
  return golden_min(
      [&](double s) {
        const Vd<D> p = p0 + s * (p1 - p0);
        return golden_min([&](double t) { return (q0 + t * (q1 - q0) - p).squaredNorm(); }, 0.0, 1.0, 60);
      },
      0.0, 1.0, 60);
}

/// Point-triangle squared distance: nested minimisation over the barycentric
/// parameters (u, v), u in [0, 1], v in [0, 1 - u].
double bf_point_triangle(const V3& p, const V3& t0, const V3& t1, const V3& t2, int iters = 60) {
  return golden_min(
      [&](double u) {
        return golden_min([&](double v) { return (t0 + u * (t1 - t0) + v * (t2 - t0) - p).squaredNorm(); }, 0.0,
                          1.0 - u, iters);
      },
      0.0, 1.0, iters);
}

/// Inside by winding number (sum of the signed angles the edges subtend).
bool winding_inside(const std::vector<V2>& poly, const V2& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const V2 u = poly[i] - p;
    const V2 w = poly[(i + 1) % poly.size()] - p;
    sum += std::atan2(u.x() * w.y() - u.y() * w.x(), u.dot(w));
  }
  return std::abs(sum) > pi;
}

/// Distance from p to the polygon's boundary (golden search per edge).
double bf_boundary_dist(const std::vector<V2>& poly, const V2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, bf_point_segment<2>(p, poly[i], poly[(i + 1) % poly.size()]));
  return std::sqrt(best);
}

/// Distance from p to the polygon region (0 inside).
double bf_polygon_dist(const std::vector<V2>& poly, const V2& p) {
  return winding_inside(poly, p) ? 0.0 : bf_boundary_dist(poly, p);
}

/// Distance from p to the prism poly x [z0, z1]: minimise over the height z'.
double bf_prism_dist(const std::vector<V2>& poly, double z0, double z1, const V3& p) {
  const double dxy = bf_polygon_dist(poly, p.head<2>());
  return std::sqrt(golden_min([&](double z) { return dxy * dxy + (p.z() - z) * (p.z() - z); }, z0, z1, 60));
}

/// Verdict of a "within r" predicate from sampled distances along a segment of
/// length len: the sampled minimum m is an upper bound of the true minimum and
/// m - len * h / 2 a lower bound (the distance is 1-Lipschitz, h the step).
enum class Truth { within, beyond, unsure };
Truth sampled_truth(double m, double len, int samples, double r) {
  const double slack = 0.5 * len / samples + 1e-9;
  if (m <= std::max(0.0, r - 1e-9)) return Truth::within;  // m == 0: a sample lies inside
  if (m - slack > r) return Truth::beyond;
  return Truth::unsure;
}

template <class F>
double sampled_min(F&& f, int samples) {
  double m = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= samples; ++k) m = std::min(m, f(static_cast<double>(k) / samples));
  return m;
}

/// A star-shaped (hence simple), usually non-convex polygon around c.
std::vector<V2> random_star(std::mt19937_64& rng, const V2& c) {
  std::uniform_int_distribution<int> count(3, 9);
  std::uniform_real_distribution<double> rad(0.4, 2.0), jitter(0.0, 0.5), phase(0.0, 2 * pi);
  const int n = count(rng);
  const double start = phase(rng);
  std::vector<V2> p;
  for (int k = 0; k < n; ++k) {
    const double a = start + 2 * pi * (k + jitter(rng)) / n;
    const double r = rad(rng);
    p.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  if (rng() % 2) std::reverse(p.begin(), p.end());
  return p;
}

/// The U polygon: base [0,3]x[0,1], arms [0,1]x[1,3] and [2,3]x[1,3].
const std::vector<V2> u_shape{V2(0, 0), V2(3, 0), V2(3, 3), V2(2, 3), V2(2, 1), V2(1, 1), V2(1, 3), V2(0, 3)};

auto n_of(const std::vector<V2>& p) { return static_cast<std::uint32_t>(p.size()); }

}  // namespace

TEST_CASE("distance: orient and cross2 by hand", "[distance]") {
  CHECK(dist::cross2(V2(1, 0), V2(0, 1)) == 1.0);
  CHECK(dist::cross2(V2(2, 3), V2(4, 5)) == 2 * 5 - 3 * 4);
  CHECK(dist::orient(V2(0, 0), V2(2, 0), V2(0, 3)) == 6.0);   // twice the area, counter-clockwise
  CHECK(dist::orient(V2(0, 0), V2(0, 3), V2(2, 0)) == -6.0);  // clockwise
  CHECK(dist::orient(V2(0, 0), V2(1, 1), V2(2, 2)) == 0.0);
}

TEST_CASE("distance: point-segment, by hand and by minimisation", "[distance]") {
  // Interior projection, both clamped ends, a degenerate segment.
  CHECK(dist::point_segment_dist2<2>(V2(1, 2), V2(0, 0), V2(4, 0)) == Approx(4.0));
  CHECK(dist::point_segment_dist2<2>(V2(-3, 4), V2(0, 0), V2(4, 0)) == Approx(25.0));
  CHECK(dist::point_segment_dist2<2>(V2(7, -4), V2(0, 0), V2(4, 0)) == Approx(25.0));
  CHECK(dist::point_segment_dist2<3>(V3(1, 1, 1), V3(0, 0, 0), V3(0, 0, 0)) == Approx(3.0));
  CHECK(dist::point_segment_dist2<3>(V3(1, 1, 0), V3(0, 0, -5), V3(0, 0, 5)) == Approx(2.0));
  std::mt19937_64 rng(101);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 500; ++i) {
    const V3 p(u(rng), u(rng), u(rng)), a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    CHECK(dist::point_segment_dist2<3>(p, a, b) == Approx(bf_point_segment<3>(p, a, b)).margin(1e-10));
    const V2 p2 = p.head<2>(), a2 = a.head<2>(), b2 = b.head<2>();
    CHECK(dist::point_segment_dist2<2>(p2, a2, b2) == Approx(bf_point_segment<2>(p2, a2, b2)).margin(1e-10));
  }
}

TEST_CASE("distance: point-AABB, by hand and by minimisation", "[distance]") {
  const V3 h(1, 2, 3);
  CHECK(dist::point_aabb_dist2<3>(V3(0.5, -1, 2), h) == 0.0);  // inside
  CHECK(dist::point_aabb_dist2<3>(V3(2, 0, 0), h) == Approx(1.0));
  CHECK(dist::point_aabb_dist2<3>(V3(-4, -6, 7), h) == Approx(9 + 16 + 16));  // corner region
  CHECK(dist::point_aabb_dist2<2>(V2(1, 2), V2(1, 2)) == 0.0);                // on the corner
  std::mt19937_64 rng(102);
  std::uniform_real_distribution<double> u(-5, 5), s(0, 3);
  for (int i = 0; i < 500; ++i) {
    const V3 q(u(rng), u(rng), u(rng)), hh(s(rng), s(rng), s(rng));
    CHECK(dist::point_aabb_dist2<3>(q, hh) == Approx(bf_point_box<3>(q, hh)).margin(1e-10));
  }
}

TEST_CASE("distance: segment-AABB within, by hand and by minimisation", "[distance]") {
  const V2 h(1, 1);
  // Passes the corner (1, 1) diagonally at distance sqrt(2) - ... : the line x + y = 3 is sqrt(2)/2 from it.
  CHECK(dist::segment_aabb_within<2>(V2(3, 0), V2(0, 3), h, 0.5 + 1e-12));
  CHECK_FALSE(dist::segment_aabb_within<2>(V2(3, 0), V2(0, 3), h, 0.5 - 1e-9));
  // Both ends outside on opposite sides: crosses the box.
  CHECK(dist::segment_aabb_within<2>(V2(-5, 0), V2(5, 0), h, 0.0));
  // Closest approach in the middle of a piece, not at a breakpoint or an end.
  CHECK_FALSE(dist::segment_aabb_within<3>(V3(-3, 2, 0), V3(3, 2.2, 0), V3(1, 1, 1), 1.0 - 1e-6));
  CHECK(dist::segment_aabb_within<3>(V3(-3, 2, 0), V3(3, 2, 0), V3(1, 1, 1), 1.0));
  std::mt19937_64 rng(103);
  std::uniform_real_distribution<double> u(-4, 4), s(0, 2), rr(0, 1.5);
  int decided = 0;
  for (int i = 0; i < 400; ++i) {
    const V3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), hh(s(rng), s(rng), s(rng));
    const double r = rr(rng);
    // The distance to a convex set is convex along a segment.
    const double d2 = golden_min([&](double t) { return bf_point_box<3>(V3(a + t * (b - a)), hh); }, 0.0, 1.0, 60);
    const double d = std::sqrt(d2);
    if (std::abs(d - r) < 1e-7) continue;
    ++decided;
    INFO("a " << a.transpose() << " b " << b.transpose() << " h " << hh.transpose() << " r " << r << " d " << d);
    CHECK(dist::segment_aabb_within<3>(a, b, hh, r * r) == (d <= r));
    const V2 a2 = a.head<2>(), b2 = b.head<2>(), h2 = hh.head<2>();
    const double e =
        std::sqrt(golden_min([&](double t) { return bf_point_box<2>(V2(a2 + t * (b2 - a2)), h2); }, 0.0, 1.0, 60));
    if (std::abs(e - r) > 1e-7) CHECK(dist::segment_aabb_within<2>(a2, b2, h2, r * r) == (e <= r));
  }
  CHECK(decided > 390);
}

TEST_CASE("distance: segment-segment 2-D and 3-D, by hand and by minimisation", "[distance]") {
  CHECK(dist::segment_segment_dist2_2d(V2(0, 0), V2(2, 2), V2(0, 2), V2(2, 0)) == 0.0);  // crossing
  CHECK(dist::segment_segment_dist2_2d(V2(0, 0), V2(1, 0), V2(0, 1), V2(1, 1)) == Approx(1.0));
  CHECK(dist::segment_segment_dist2_2d(V2(0, 0), V2(1, 0), V2(3, 1), V2(3, -1)) == Approx(4.0));  // T, not touching
  // Skew lines: x-axis segment and a segment along y at z = 2 crossing above it.
  CHECK(dist::segment_segment_dist2_3d(V3(-1, 0, 0), V3(1, 0, 0), V3(0, -1, 2), V3(0, 1, 2)) == Approx(4.0));
  // Parallel, overlapping, 3 apart.
  CHECK(dist::segment_segment_dist2_3d(V3(0, 0, 0), V3(2, 0, 0), V3(1, 3, 0), V3(5, 3, 0)) == Approx(9.0));
  // Parallel, disjoint along their line: end to end.
  CHECK(dist::segment_segment_dist2_3d(V3(0, 0, 0), V3(1, 0, 0), V3(4, 4, 0), V3(6, 4, 0)) == Approx(9 + 16));
  // Degenerate segments (points).
  CHECK(dist::segment_segment_dist2_3d(V3(0, 0, 0), V3(0, 0, 0), V3(1, -1, 1), V3(1, 1, 1)) == Approx(2.0));
  CHECK(dist::segment_segment_dist2_3d(V3(1, 2, 3), V3(1, 2, 3), V3(1, 2, 5), V3(1, 2, 5)) == Approx(4.0));
  std::mt19937_64 rng(104);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 300; ++i) {
    const V3 p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng)), q0(u(rng), u(rng), u(rng));
    V3 q1(u(rng), u(rng), u(rng));
    if (i % 10 == 0) q1 = q0 + 0.7 * (p1 - p0);  // parallel
    INFO("p " << p0.transpose() << " -> " << p1.transpose() << ", q " << q0.transpose() << " -> " << q1.transpose());
    CHECK(dist::segment_segment_dist2_3d(p0, p1, q0, q1) == Approx(bf_segment_segment<3>(p0, p1, q0, q1)).margin(1e-9));
    const V2 a0 = p0.head<2>(), a1 = p1.head<2>(), b0 = q0.head<2>(), b1 = q1.head<2>();
    CHECK(dist::segment_segment_dist2_2d(a0, a1, b0, b1) == Approx(bf_segment_segment<2>(a0, a1, b0, b1)).margin(1e-9));
  }
}

TEST_CASE("distance: point in polygon and polygon point within", "[distance]") {
  const auto& u = u_shape;
  CHECK(dist::point_in_polygon(u.data(), n_of(u), V2(0.5, 2)));
  CHECK_FALSE(dist::point_in_polygon(u.data(), n_of(u), V2(1.5, 2)));  // the notch
  CHECK(dist::point_in_polygon(u.data(), n_of(u), V2(1.5, 0.5)));
  CHECK_FALSE(dist::point_in_polygon(u.data(), n_of(u), V2(-0.1, 0.5)));
  // The notch centre is 0.5 from both arms.
  CHECK(dist::polygon_point_within(u.data(), n_of(u), V2(1.5, 2), 0.25));
  CHECK_FALSE(dist::polygon_point_within(u.data(), n_of(u), V2(1.5, 2), 0.2499));
  std::mt19937_64 rng(105);
  std::uniform_real_distribution<double> xy(-3, 3), rr(0, 1);
  for (int k = 0; k < 60; ++k) {
    const std::vector<V2> poly = k == 0 ? u_shape : random_star(rng, V2(0, 0));
    for (int i = 0; i < 40; ++i) {
      const V2 p(xy(rng), xy(rng));
      const double boundary = bf_boundary_dist(poly, p);
      if (boundary < 1e-7) continue;
      const bool inside = winding_inside(poly, p);
      CHECK(dist::point_in_polygon(poly.data(), n_of(poly), p) == inside);
      const double r = rr(rng);
      const double d = inside ? 0.0 : boundary;
      if (std::abs(d - r) > 1e-7) CHECK(dist::polygon_point_within(poly.data(), n_of(poly), p, r * r) == (d <= r));
    }
  }
}

TEST_CASE("distance: polygon segment within, by dense sampling", "[distance]") {
  const auto& u = u_shape;
  CHECK_FALSE(dist::polygon_segment_within(u.data(), n_of(u), V2(1.5, 4), V2(1.5, 1.2), 0.0));  // into the notch
  CHECK(dist::polygon_segment_within(u.data(), n_of(u), V2(-1, 2), V2(4, 2), 0.0));               // across the arms
  CHECK(dist::polygon_segment_within(u.data(), n_of(u), V2(0.2, 0.2), V2(2.8, 0.8), 0.0));        // wholly inside
  // Down the middle of the notch, stopping 0.6 above the base: 0.5 from both arms.
  CHECK(dist::polygon_segment_within(u.data(), n_of(u), V2(1.5, 4), V2(1.5, 1.6), 0.2501));
  CHECK_FALSE(dist::polygon_segment_within(u.data(), n_of(u), V2(1.5, 4), V2(1.5, 1.6), 0.2499));
  // Stopping above the arms' tops (y = 3): 0.2 above the notch, sqrt(0.25 + 0.04) from the arm corners.
  CHECK(dist::polygon_segment_within(u.data(), n_of(u), V2(1.5, 4), V2(1.5, 3.2), 0.2901));
  CHECK_FALSE(dist::polygon_segment_within(u.data(), n_of(u), V2(1.5, 4), V2(1.5, 3.2), 0.2899));
  std::mt19937_64 rng(106);
  std::uniform_real_distribution<double> xy(-3, 3), rr(0, 0.8);
  const int samples = 400;
  int decided = 0, total = 0;
  for (int k = 0; k < 40; ++k) {
    const std::vector<V2> poly = k == 0 ? u_shape : random_star(rng, V2(0, 0));
    for (int i = 0; i < 8; ++i) {
      const V2 a(xy(rng), xy(rng)), b(xy(rng), xy(rng));
      const double r = k % 2 ? 0.0 : rr(rng);
      const double m = sampled_min([&](double t) { return bf_polygon_dist(poly, V2(a + t * (b - a))); }, samples);
      const Truth truth = sampled_truth(m, (b - a).norm(), samples, r);
      ++total;
      if (truth == Truth::unsure) continue;
      ++decided;
      INFO("a " << a.transpose() << " b " << b.transpose() << " r " << r << " sampled " << m);
      CHECK(dist::polygon_segment_within(poly.data(), n_of(poly), a, b, r * r) == (truth == Truth::within));
    }
  }
  CHECK(decided > total * 8 / 10);
}

TEST_CASE("distance: prism point and segment, by minimisation and sampling", "[distance]") {
  const auto& u = u_shape;
  // Over the rim x = 0, z = -2 of the U prism z in [-4, -2]: |(0.3, 0.4)| = 0.5.
  CHECK(dist::prism_point_dist2(u.data(), n_of(u), -4, -2, V3(-0.3, 2, -1.6)) == Approx(0.25));
  CHECK(dist::prism_point_dist2(u.data(), n_of(u), -4, -2, V3(0.5, 2, -3)) == 0.0);
  CHECK(dist::prism_point_dist2(u.data(), n_of(u), -4, -2, V3(0.5, 2, -5)) == Approx(1.0));
  CHECK(dist::prism_point_within(u.data(), n_of(u), -4, -2, V3(-0.3, 2, -1.6), 0.25));
  CHECK_FALSE(dist::prism_point_within(u.data(), n_of(u), -4, -2, V3(-0.31, 2, -1.59), 0.25));
  // A segment passing the rim diagonally, closest at its middle (0.509 away).
  CHECK_FALSE(dist::prism_segment_within(u.data(), n_of(u), -4, -2, V3(-0.71, 2, -1.99), V3(0.09, 2, -1.19), 0.5, 0.25));
  CHECK(dist::prism_segment_within(u.data(), n_of(u), -4, -2, V3(-0.69, 2, -2.01), V3(0.11, 2, -1.21), 0.5, 0.25));
  // Vertical through the notch: free; through an arm: not.
  CHECK_FALSE(dist::prism_segment_within(u.data(), n_of(u), -4, -2, V3(1.5, 2, -1), V3(1.5, 2, -5), 0.0, 0.0));
  CHECK(dist::prism_segment_within(u.data(), n_of(u), -4, -2, V3(0.5, 2, -1), V3(0.5, 2, -5), 0.0, 0.0));

  std::mt19937_64 rng(107);
  std::uniform_real_distribution<double> xy(-3, 3), zz(-3, 3), rr(0, 0.8), zr(0.2, 2);
  const int samples = 300;
  int decided = 0, total = 0;
  for (int k = 0; k < 40; ++k) {
    const std::vector<V2> poly = k == 0 ? u_shape : random_star(rng, V2(0, 0));
    const double z0 = zz(rng) * 0.3, z1 = z0 + zr(rng);
    for (int i = 0; i < 8; ++i) {
      const V3 p(xy(rng), xy(rng), zz(rng));
      const double d = bf_prism_dist(poly, z0, z1, p);
      if (bf_boundary_dist(poly, p.head<2>()) > 1e-7)
        CHECK(dist::prism_point_dist2(poly.data(), n_of(poly), z0, z1, p) == Approx(d * d).margin(1e-9));
      const double r = k % 2 ? 0.0 : rr(rng);
      if (std::abs(d - r) > 1e-7 && bf_boundary_dist(poly, p.head<2>()) > 1e-7)
        CHECK(dist::prism_point_within(poly.data(), n_of(poly), z0, z1, p, r * r) == (d <= r));
      const V3 a = p, b(xy(rng), xy(rng), zz(rng));
      const double m = sampled_min([&](double t) { return bf_prism_dist(poly, z0, z1, V3(a + t * (b - a))); }, samples);
      const Truth truth = sampled_truth(m, (b - a).norm(), samples, r);
      ++total;
      if (truth == Truth::unsure) continue;
      ++decided;
      INFO("a " << a.transpose() << " b " << b.transpose() << " z " << z0 << ".." << z1 << " r " << r << " sampled "
                << m);
      CHECK(dist::prism_segment_within(poly.data(), n_of(poly), z0, z1, a, b, r, r * r) == (truth == Truth::within));
    }
  }
  CHECK(decided > total * 8 / 10);
}

TEST_CASE("distance: point-triangle and segment-triangle, by minimisation", "[distance]") {
  const V3 t0(0, 0, 0), t1(2, 0, 0), t2(0, 2, 0);
  CHECK(dist::point_triangle_dist2(V3(0.5, 0.5, 3), t0, t1, t2) == Approx(9.0));    // above the face
  CHECK(dist::point_triangle_dist2(V3(-1, -1, 0), t0, t1, t2) == Approx(2.0));      // vertex region
  CHECK(dist::point_triangle_dist2(V3(1, -2, 0), t0, t1, t2) == Approx(4.0));       // edge region
  CHECK(dist::point_triangle_dist2(V3(2, 2, 0), t0, t1, t2) == Approx(2.0));        // hypotenuse region
  CHECK(dist::point_triangle_dist2(V3(5, 0, 1), t0, t1, V3(4, 0, 0)) == Approx(2.0));  // degenerate: a segment
  CHECK(dist::segment_triangle_within(V3(0.5, 0.5, -1), V3(0.5, 0.5, 1), t0, t1, t2, 0.0));  // crosses the face
  CHECK_FALSE(dist::segment_triangle_within(V3(3, 3, -1), V3(3, 3, 1), t0, t1, t2, 0.0));
  // Line x = y = 1.5 passes sqrt(2)/2 from the hypotenuse x + y = 2.
  CHECK(dist::segment_triangle_within(V3(1.5, 1.5, -1), V3(1.5, 1.5, 1), t0, t1, t2, 0.5 + 1e-12));
  CHECK_FALSE(dist::segment_triangle_within(V3(1.5, 1.5, -1), V3(1.5, 1.5, 1), t0, t1, t2, 0.5 - 1e-9));
  std::mt19937_64 rng(108);
  std::uniform_real_distribution<double> u(-2, 2), rr(0, 1);
  int decided = 0;
  for (int i = 0; i < 150; ++i) {
    const V3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    const V3 q0(u(rng), u(rng), u(rng)), q1(u(rng), u(rng), u(rng)), q2(u(rng), u(rng), u(rng));
    CHECK(dist::point_triangle_dist2(a, q0, q1, q2) == Approx(bf_point_triangle(a, q0, q1, q2, 80)).margin(1e-9));
    const double r = i % 3 == 0 ? 0.0 : rr(rng);
    // The distance to a triangle (convex) is convex along the segment.
    const double d =
        std::sqrt(golden_min([&](double t) { return bf_point_triangle(V3(a + t * (b - a)), q0, q1, q2, 50); }, 0, 1, 50));
    if (std::abs(d - r) < 1e-6) continue;
    ++decided;
    INFO("a " << a.transpose() << " b " << b.transpose() << " r " << r << " d " << d);
    CHECK(dist::segment_triangle_within(a, b, q0, q1, q2, r * r) == (d <= r));
  }
  CHECK(decided > 100);
}

TEST_CASE("distance: segment meets a terrain column, by concave maximisation", "[distance]") {
  // Column over the triangle (0,0) (2,0) (2,2) in x-y, between base -3 and the plane z = x - 1.
  const V3 q0(0, 0, -1), q1(2, 0, 1), q2(2, 2, 1);
  CHECK(dist::segment_column_hit(V3(1.5, 0.5, 5), V3(1.5, 0.5, -5), q0, q1, q2, -3));  // vertical through
  CHECK(dist::segment_column_hit(V3(1.5, 0.5, 0), V3(1.5, 0.5, 0), q0, q1, q2, -3));   // a point inside
  CHECK_FALSE(dist::segment_column_hit(V3(1.5, 0.5, 0.6), V3(1.5, 0.5, 0.6), q0, q1, q2, -3));  // above the plane
  CHECK_FALSE(dist::segment_column_hit(V3(1.5, 0.5, -3.1), V3(1.5, 0.5, -3.1), q0, q1, q2, -3));  // below the base
  CHECK_FALSE(dist::segment_column_hit(V3(0.5, 1.5, -2), V3(0.5, 1.5, -2), q0, q1, q2, -3));  // other half of the cell
  // Horizontal at z = 0 from x = -1 to x = 0.9: under the plane only for x >= 1.
  CHECK_FALSE(dist::segment_column_hit(V3(-1, 0.5, 0), V3(0.9, 0.5, 0), q0, q1, q2, -3));
  CHECK(dist::segment_column_hit(V3(-1, 0.5, 0), V3(1.1, 0.5, 0), q0, q1, q2, -3));

  // Inside iff psi(x) = min of the signed distances to the three edge lines,
  // to the plane (below positive) and to the base (above positive) is >= 0;
  // psi is concave (a minimum of affine functions), so along a segment its
  // maximum is found by golden-section search.
  std::mt19937_64 rng(109);
  std::uniform_real_distribution<double> u(-3, 3);
  int decided = 0, hits = 0;
  for (int i = 0; i < 2000; ++i) {
    V3 p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng)), p2(u(rng), u(rng), u(rng));
    const V2 e1 = (p1 - p0).head<2>(), e2 = (p2 - p0).head<2>();
    const double turn = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(turn) < 0.5) continue;
    if (turn < 0) std::swap(p1, p2);  // counter-clockwise in x-y
    const double base = std::min({p0.z(), p1.z(), p2.z()}) - 1.0 - std::abs(u(rng));
    const V3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    auto edge_dist = [](const V3& s, const V3& e, const V3& x) {
      const V2 d = (e - s).head<2>();
      const V2 w = (x - s).head<2>();
      return (d.x() * w.y() - d.y() * w.x()) / d.norm();  // > 0 on the left (inside)
    };
    const V3 n = (p1 - p0).cross(p2 - p0);
    auto psi = [&](double t) {
      const V3 x = a + t * (b - a);
      return std::min({edge_dist(p0, p1, x), edge_dist(p1, p2, x), edge_dist(p2, p0, x), -n.dot(x - p0) / n.norm(),
                       x.z() - base});
    };
    const double best = -golden_min([&](double t) { return -psi(t); }, 0.0, 1.0, 100);
    if (std::abs(best) < 1e-9) continue;
    ++decided;
    hits += best > 0 ? 1 : 0;
    INFO("a " << a.transpose() << " b " << b.transpose() << " max psi " << best);
    CHECK(dist::segment_column_hit(a, b, p0, p1, p2, base) == (best > 0));
  }
  CHECK(decided > 1000);
  CHECK(hits > decided / 20);
}
