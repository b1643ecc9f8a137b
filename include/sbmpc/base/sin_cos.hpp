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
#include <cmath>
#include <cstdint>

namespace sbmpc {

struct SinCos {
  double sin;
  double cos;
};

/// Inlined into the model's step (the search's rollout is too large for the
/// compiler's own inlining budget, and a call would serialise the steps), as
/// the collision kernels of src/collision/broad_phase.hpp are.
[[nodiscard, gnu::always_inline]] inline SinCos sin_cos(double x) {
  constexpr double reduced_limit = 0x1p16;
  if (!(std::abs(x) <= reduced_limit)) return {std::sin(x), std::cos(x)};
  // |x| < 2^-27: sin x = x and cos x = 1 after rounding (x^3/6, x^2/2 below half an ulp); keeps sin(-0) = -0.
  if (std::abs(x) < 0x1p-27) return {x, 1.0};
  constexpr double two_over_pi = 0x1.45f306dc9c883p-1;
  constexpr double pio2_hi = 0x1.921fb544p+0;             // first 33 bits of pi/2
  constexpr double pio2_mid = 0x1.0b4611a6p-34;           // next 33 bits
  constexpr double pio2_lo = 0x1.3198a2e037073p-69;       // next 53 bits
  constexpr double round_shift = 0x1.8p52;                // (v + 1.5 2^52) - 1.5 2^52 rounds v to an integer
  const double k = (x * two_over_pi + round_shift) - round_shift;
  const double t = x - k * pio2_hi;  // exact (Sterbenz; k pio2_hi has <= 53 bits)
  const double w = k * pio2_mid;     // exact
  const double r = t - w;
  const double e = ((t - r) - w) - k * pio2_lo;  // r + e = x - k pi/2

  // Taylor coefficients (-1)^n / (2n+1)! (sin) and (-1)^n / (2n)! (cos), n >= 2, Estrin's scheme in z = r^2.
  const double z = r * r, z2 = z * z, z4 = z2 * z2;
  const double s01 = 1.0 / 120.0 - z * (1.0 / 5040.0);
  const double s23 = 1.0 / 362880.0 - z * (1.0 / 39916800.0);
  const double s45 = 1.0 / 6227020800.0 - z * (1.0 / 1307674368000.0);
  const double s6 = 1.0 / 355687428096000.0;
  const double sin_tail = z * ((s01 + z2 * s23) + z4 * (s45 + z2 * s6));
  const double c01 = 1.0 / 24.0 - z * (1.0 / 720.0);
  const double c23 = 1.0 / 40320.0 - z * (1.0 / 3628800.0);
  const double c45 = 1.0 / 479001600.0 - z * (1.0 / 87178291200.0);
  const double c6 = 1.0 / 20922789888000.0;
  const double cos_tail = z2 * ((c01 + z2 * c23) + z4 * (c45 + z2 * c6));

  // sin(r + e) = r - r^3/6 + r^3 sin_tail + e (1 - r^2/2);  cos(r + e) = 1 - r^2/2 + cos_tail - e r.
  const double s = r + (r * z * (-1.0 / 6.0 + sin_tail) + e * (1.0 - 0.5 * z));
  const double half_z = 0.5 * z;
  const double one_minus = 1.0 - half_z;
  const double c = one_minus + (((1.0 - one_minus) - half_z) + (cos_tail - e * r));
  switch (static_cast<std::int32_t>(k) & 3) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

}  // namespace sbmpc
