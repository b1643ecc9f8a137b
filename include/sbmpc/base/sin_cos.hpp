#pragma once
/// \file
/// sin and cos of one angle together, for the models' integration steps
/// (eqs. 2.7, 2.9, 4.1 evaluate them at every Euler step). Written out here so
/// that the shipped models' steps do not depend on the C library's libm (its
/// version or vendor), and so that the compiler can schedule it inline with
/// the step (a 2-D Euler step 19 -> 9 ns, `bench_models`).
///
/// Method. x = k pi/2 + r with k the nearest integer to x 2/pi and
/// |r| <= pi/4 (+ 1 ulp); pi/2 is split into 33 + 33 + 53 bits (Cody-Waite),
/// so k * hi and k * mid are exact (|k| < 2^16 here), and r is kept as r + e
/// (the rounding error of the subtraction, about 2^-100 x). sin and cos of
/// r + e are the Taylor polynomials to r^17 and r^16 (truncation below
/// 2^-60 relative on |r| <= pi/4), evaluated by Estrin's scheme, plus the
/// first-order terms in e; 1 - r^2/2 keeps its own rounding error. The
/// quadrant k mod 4 swaps and negates the pair.
///
/// Accuracy (tests/test_sin_cos.cpp, against the x87 long double sinl/cosl):
/// below 1 ulp for |x| <= 2^16 (measured max 0.83 ulp); sin(-0) = -0.
/// Outside 2^16 (and for inf, NaN) it returns std::sin, std::cos.
#include <sbmpc/base/lanes.hpp>

#include <cmath>
#include <cstdint>

namespace sbmpc {

struct SinCos {
  double sin;
  double cos;
};

/// sin and cos of x - k pi/2 and k (an integer), for |x| <= 2^16: the
/// reduction and polynomials above, written once for a double and for Lanes
/// (the same operations in the same order, so each lane is the scalar result).
template <class T>
struct ReducedSinCos {
  T sin, cos, k;
};
template <class T>
[[nodiscard, gnu::always_inline]] inline ReducedSinCos<T> sin_cos_reduced(const T& x) {
  constexpr double two_over_pi = 0x1.45f306dc9c883p-1;
  constexpr double pio2_hi = 0x1.921fb544p+0;             // first 33 bits of pi/2
  constexpr double pio2_mid = 0x1.0b4611a6p-34;           // next 33 bits
  constexpr double pio2_lo = 0x1.3198a2e037073p-69;       // next 53 bits
  constexpr double round_shift = 0x1.8p52;                // (v + 1.5 2^52) - 1.5 2^52 rounds v to an integer
  const T k = (x * two_over_pi + round_shift) - round_shift;
  const T t = x - k * pio2_hi;  // exact (Sterbenz; k pio2_hi has <= 53 bits)
  const T w = k * pio2_mid;     // exact
  const T r = t - w;
  const T e = ((t - r) - w) - k * pio2_lo;  // r + e = x - k pi/2

  // Taylor coefficients (-1)^n / (2n+1)! (sin) and (-1)^n / (2n)! (cos), n >= 2, Estrin's scheme in z = r^2.
  const T z = r * r, z2 = z * z, z4 = z2 * z2;
  const T s01 = 1.0 / 120.0 - z * (1.0 / 5040.0);
  const T s23 = 1.0 / 362880.0 - z * (1.0 / 39916800.0);
  const T s45 = 1.0 / 6227020800.0 - z * (1.0 / 1307674368000.0);
  constexpr double s6 = 1.0 / 355687428096000.0;
  const T sin_tail = z * ((s01 + z2 * s23) + z4 * (s45 + z2 * s6));
  const T c01 = 1.0 / 24.0 - z * (1.0 / 720.0);
  const T c23 = 1.0 / 40320.0 - z * (1.0 / 3628800.0);
  const T c45 = 1.0 / 479001600.0 - z * (1.0 / 87178291200.0);
  constexpr double c6 = 1.0 / 20922789888000.0;
  const T cos_tail = z2 * ((c01 + z2 * c23) + z4 * (c45 + z2 * c6));

  // sin(r + e) = r - r^3/6 + r^3 sin_tail + e (1 - r^2/2);  cos(r + e) = 1 - r^2/2 + cos_tail - e r.
  const T s = r + (r * z * (-1.0 / 6.0 + sin_tail) + e * (1.0 - 0.5 * z));
  const T half_z = 0.5 * z;
  const T one_minus = 1.0 - half_z;
  const T c = one_minus + (((1.0 - one_minus) - half_z) + (cos_tail - e * r));
  return {s, c, k};
}

/// Inlined into the model's step (the search's rollout is too large for the
/// compiler's own inlining budget, and a call would serialise the steps), as
/// the collision kernels of src/collision/broad_phase.hpp are.
[[nodiscard, gnu::always_inline]] inline SinCos sin_cos(double x) {
  constexpr double reduced_limit = 0x1p16;
  if (!(std::abs(x) <= reduced_limit)) return {std::sin(x), std::cos(x)};
  // |x| < 2^-27: sin x = x and cos x = 1 after rounding (x^3/6, x^2/2 below half an ulp); keeps sin(-0) = -0.
  if (std::abs(x) < 0x1p-27) return {x, 1.0};
  const ReducedSinCos<double> q = sin_cos_reduced(x);
  const double s = q.sin, c = q.cos;
  switch (static_cast<std::int32_t>(q.k) & 3) {  // the quadrant swaps and negates the pair
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

/// sin_cos() of every lane, bit for bit (tests/test_lanes.cpp).
template <int W>
struct SinCosLanes {
  Lanes<W> sin, cos;
};
template <int W>
[[nodiscard, gnu::always_inline]] inline SinCosLanes<W> sin_cos(const Lanes<W>& x) {
  const Lanes<W> ax = abs(x);
  if ((ax <= Lanes<W>::broadcast(0x1p16)).bits() != (1u << W) - 1) {  // rare: some lane outside (or NaN)
    double v[W], s[W], c[W];
    x.store(v);
    for (int i = 0; i < W; ++i) {
      const SinCos sc = sin_cos(v[i]);
      s[i] = sc.sin;
      c[i] = sc.cos;
    }
    return {Lanes<W>::load(s), Lanes<W>::load(c)};
  }
  const ReducedSinCos<Lanes<W>> q = sin_cos_reduced(x);
  const LaneMask<W> odd = int_bit(q.k, 0), high = int_bit(q.k, 1);
  Lanes<W> s = negate_where(high, select(odd, q.cos, q.sin));        // quadrants 1, 3 swap; 2, 3 negate sin
  Lanes<W> c = negate_where(odd ^ high, select(odd, q.sin, q.cos));  // 1, 2 negate cos
  const LaneMask<W> tiny = ax < Lanes<W>::broadcast(0x1p-27);         // sin x = x, cos x = 1 (as the scalar)
  if (tiny.bits() != 0) {
    s = select(tiny, x, s);
    c = select(tiny, Lanes<W>::broadcast(1.0), c);
  }
  return {s, c};
}

}  // namespace sbmpc
