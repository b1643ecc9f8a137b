#pragma once
/// \file
/// W doubles operated on together: the search integrates W input samples from
/// one node in lockstep (Sbmpo's lane rollout, for models with a
/// LaneDerivativeModel). On x86-64 a Lanes<W> is W/2 SSE2 registers, except
/// Lanes<4> with GCC or Clang: one AVX register, its operations compiled for AVX2
/// (gnu::target), to be used only inside a function compiled for AVX2 too, on a
/// CPU that has it (cpu_has_avx2(); Sbmpo's wide rollout). Elsewhere, or with
/// SBMPC_NO_SIMD defined, plain loops (SBMPC_NO_AVX2: Lanes<4> as two SSE2
/// registers). Every operation is the IEEE operation of the scalar code lane by
/// lane (add, subtract, multiply, divide, sqrt, ordered compares, sign flips): no
/// fused multiply-add, no reordering, so each lane's results are bit for bit the
/// scalar code's (tests/test_lanes.cpp).
#include <array>
#include <cmath>
#include <cstdint>

#if defined(__SSE2__) && !defined(SBMPC_NO_SIMD)
#include <emmintrin.h>
#define SBMPC_LANES_SSE2 1
#endif
#if defined(SBMPC_LANES_SSE2) && defined(__GNUC__) && !defined(SBMPC_NO_AVX2)
#include <immintrin.h>
#define SBMPC_LANES_AVX2 1
#endif

namespace sbmpc {

template <int W>
struct LaneMask;

/// W doubles; W even.
template <int W>
struct Lanes {
  static_assert(W >= 2 && W % 2 == 0, "Lanes: an even number of lanes");
#ifdef SBMPC_LANES_SSE2
  __m128d h[W / 2];
#else
  double v[W];
#endif

  [[nodiscard, gnu::always_inline]] static Lanes broadcast(double c) {
    Lanes r;
#ifdef SBMPC_LANES_SSE2
    for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_set1_pd(c);
#else
    for (int i = 0; i < W; ++i) r.v[i] = c;
#endif
    return r;
  }
  /// Lanes p[0], ..., p[W-1].
  [[nodiscard, gnu::always_inline]] static Lanes load(const double* p) {
    Lanes r;
#ifdef SBMPC_LANES_SSE2
    for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_loadu_pd(p + 2 * i);
#else
    for (int i = 0; i < W; ++i) r.v[i] = p[i];
#endif
    return r;
  }
  [[gnu::always_inline]] void store(double* p) const {
#ifdef SBMPC_LANES_SSE2
    for (int i = 0; i < W / 2; ++i) _mm_storeu_pd(p + 2 * i, h[i]);
#else
    for (int i = 0; i < W; ++i) p[i] = v[i];
#endif
  }

#ifdef SBMPC_LANES_SSE2
#define SBMPC_LANES_OP(op, intrinsic)                                                      \
  [[nodiscard, gnu::always_inline]] friend Lanes operator op(const Lanes& a, const Lanes& b) { \
    Lanes r;                                                                               \
    for (int i = 0; i < W / 2; ++i) r.h[i] = intrinsic(a.h[i], b.h[i]);                    \
    return r;                                                                              \
  }
  SBMPC_LANES_OP(+, _mm_add_pd)
  SBMPC_LANES_OP(-, _mm_sub_pd)
  SBMPC_LANES_OP(*, _mm_mul_pd)
  SBMPC_LANES_OP(/, _mm_div_pd)
#else
#define SBMPC_LANES_OP(op, intrinsic)                                                      \
  [[nodiscard, gnu::always_inline]] friend Lanes operator op(const Lanes& a, const Lanes& b) { \
    Lanes r;                                                                               \
    for (int i = 0; i < W; ++i) r.v[i] = a.v[i] op b.v[i];                                 \
    return r;                                                                              \
  }
  SBMPC_LANES_OP(+, _)
  SBMPC_LANES_OP(-, _)
  SBMPC_LANES_OP(*, _)
  SBMPC_LANES_OP(/, _)
#endif
#undef SBMPC_LANES_OP
  [[nodiscard, gnu::always_inline]] friend Lanes operator+(const Lanes& a, double b) { return a + broadcast(b); }
  [[nodiscard, gnu::always_inline]] friend Lanes operator+(double a, const Lanes& b) { return broadcast(a) + b; }
  [[nodiscard, gnu::always_inline]] friend Lanes operator-(const Lanes& a, double b) { return a - broadcast(b); }
  [[nodiscard, gnu::always_inline]] friend Lanes operator-(double a, const Lanes& b) { return broadcast(a) - b; }
  [[nodiscard, gnu::always_inline]] friend Lanes operator*(const Lanes& a, double b) { return a * broadcast(b); }
  [[nodiscard, gnu::always_inline]] friend Lanes operator*(double a, const Lanes& b) { return broadcast(a) * b; }

  /// -a per lane (the sign bit flipped, as unary minus).
  [[nodiscard, gnu::always_inline]] friend Lanes operator-(const Lanes& a) {
    Lanes r;
#ifdef SBMPC_LANES_SSE2
    for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_xor_pd(a.h[i], _mm_set1_pd(-0.0));
#else
    for (int i = 0; i < W; ++i) r.v[i] = -a.v[i];
#endif
    return r;
  }
  /// Correctly rounded square root per lane (std::sqrt).
  [[nodiscard, gnu::always_inline]] friend Lanes sqrt(const Lanes& a) {
    Lanes r;
#ifdef SBMPC_LANES_SSE2
    for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_sqrt_pd(a.h[i]);
#else
    for (int i = 0; i < W; ++i) r.v[i] = std::sqrt(a.v[i]);
#endif
    return r;
  }
  /// std::max(a, b) per lane: (a < b) ? b : a, so a when either is NaN, as the scalar code.
  [[nodiscard, gnu::always_inline]] friend Lanes max(const Lanes& a, const Lanes& b) {
    Lanes r;
#ifdef SBMPC_LANES_SSE2
    // std::max(a, b) is (a < b) ? b : a; maxpd(x, y) is (x > y) ? x : y = (y < x) ? x : y: take x = b, y = a.
    for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_max_pd(b.h[i], a.h[i]);
#else
    for (int i = 0; i < W; ++i) r.v[i] = (a.v[i] < b.v[i]) ? b.v[i] : a.v[i];
#endif
    return r;
  }
  /// |a| per lane (the sign bit cleared, as std::abs).
  [[nodiscard, gnu::always_inline]] friend Lanes abs(const Lanes& a) {
    Lanes r;
#ifdef SBMPC_LANES_SSE2
    const __m128d m = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
    for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_and_pd(a.h[i], m);
#else
    for (int i = 0; i < W; ++i) r.v[i] = std::abs(a.v[i]);
#endif
    return r;
  }
};

/// Per-lane truth values of ordered comparisons (false for NaN, as the scalar compares).
template <int W>
struct LaneMask {
#ifdef SBMPC_LANES_SSE2
  __m128d h[W / 2];
#else
  std::uint64_t v[W];
#endif
  /// Bit i set when lane i is true.
  [[nodiscard, gnu::always_inline]] unsigned bits() const {
    unsigned b = 0;
#ifdef SBMPC_LANES_SSE2
    for (int i = 0; i < W / 2; ++i) b |= static_cast<unsigned>(_mm_movemask_pd(h[i])) << (2 * i);
#else
    for (int i = 0; i < W; ++i) b |= (v[i] ? 1u : 0u) << i;
#endif
    return b;
  }
  [[nodiscard, gnu::always_inline]] friend LaneMask operator&(const LaneMask& a, const LaneMask& b) {
    LaneMask r;
#ifdef SBMPC_LANES_SSE2
    for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_and_pd(a.h[i], b.h[i]);
#else
    for (int i = 0; i < W; ++i) r.v[i] = a.v[i] & b.v[i];
#endif
    return r;
  }
  [[nodiscard, gnu::always_inline]] friend LaneMask operator^(const LaneMask& a, const LaneMask& b) {
    LaneMask r;
#ifdef SBMPC_LANES_SSE2
    for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_xor_pd(a.h[i], b.h[i]);
#else
    for (int i = 0; i < W; ++i) r.v[i] = a.v[i] ^ b.v[i];
#endif
    return r;
  }
};

#ifdef SBMPC_LANES_SSE2
#define SBMPC_LANES_CMP(op, intrinsic)                                                               \
  template <int W>                                                                                   \
  [[nodiscard, gnu::always_inline]] inline LaneMask<W> operator op(const Lanes<W>& a, const Lanes<W>& b) { \
    LaneMask<W> r;                                                                                   \
    for (int i = 0; i < W / 2; ++i) r.h[i] = intrinsic(a.h[i], b.h[i]);                              \
    return r;                                                                                        \
  }
SBMPC_LANES_CMP(<, _mm_cmplt_pd)
SBMPC_LANES_CMP(<=, _mm_cmple_pd)
SBMPC_LANES_CMP(>=, _mm_cmpge_pd)
SBMPC_LANES_CMP(>, _mm_cmpgt_pd)
#else
#define SBMPC_LANES_CMP(op, intrinsic)                                                               \
  template <int W>                                                                                   \
  [[nodiscard, gnu::always_inline]] inline LaneMask<W> operator op(const Lanes<W>& a, const Lanes<W>& b) { \
    LaneMask<W> r;                                                                                   \
    for (int i = 0; i < W; ++i) r.v[i] = (a.v[i] op b.v[i]) ? ~std::uint64_t{0} : 0;                 \
    return r;                                                                                        \
  }
SBMPC_LANES_CMP(<, _)
SBMPC_LANES_CMP(<=, _)
SBMPC_LANES_CMP(>=, _)
SBMPC_LANES_CMP(>, _)
#endif
#undef SBMPC_LANES_CMP

/// a where m is true, else b (per lane, bits copied).
template <int W>
[[nodiscard, gnu::always_inline]] inline Lanes<W> select(const LaneMask<W>& m, const Lanes<W>& a, const Lanes<W>& b) {
  Lanes<W> r;
#ifdef SBMPC_LANES_SSE2
  for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_or_pd(_mm_and_pd(m.h[i], a.h[i]), _mm_andnot_pd(m.h[i], b.h[i]));
#else
  for (int i = 0; i < W; ++i) r.v[i] = m.v[i] ? a.v[i] : b.v[i];
#endif
  return r;
}

#ifdef SBMPC_LANES_AVX2
/// True when this CPU (and its operating system) runs AVX2: Lanes<4> may be used.
[[nodiscard]] inline bool cpu_has_avx2() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
}

// Lanes<4> as one AVX register. Its operations carry gnu::target("avx2") and are
// inlined into the AVX2 function that uses them (Sbmpo::rollout_wide_lanes(), with
// gnu::flatten), through the model code written once for double and for lanes,
// which is compiled for the baseline: they are not always_inline, which would ask
// GCC and Clang to inline them into that baseline code, an error. Copies too go
// through AVX2 functions: with trivial copies GCC moved a Lanes<4> inside the
// baseline code in two 16-byte halves, and the 32-byte load after it stalled
// (4.2.4 median 1.34 ms against 1.01 ms). A non-trivial copy also makes the ABI
// pass and return a Lanes<4> by reference in every function, whatever its target.
// The same IEEE operations as the SSE2 ones lane by lane, so the same bits.
#define SBMPC_AVX2_FN [[nodiscard, gnu::target("avx2")]] inline
template <>
struct Lanes<4> {
  __m256d v;
  Lanes() = default;
  [[gnu::target("avx2")]] Lanes(__m256d x) : v(x) {}
  [[gnu::target("avx2")]] Lanes(const Lanes& o) : v(o.v) {}
  [[gnu::target("avx2")]] Lanes& operator=(const Lanes& o) {
    v = o.v;
    return *this;
  }
  SBMPC_AVX2_FN static Lanes broadcast(double c) { return {_mm256_set1_pd(c)}; }
  SBMPC_AVX2_FN static Lanes load(const double* p) { return {_mm256_loadu_pd(p)}; }
  [[gnu::target("avx2")]] void store(double* p) const { _mm256_storeu_pd(p, v); }
  SBMPC_AVX2_FN friend Lanes operator+(const Lanes& a, const Lanes& b) { return {_mm256_add_pd(a.v, b.v)}; }
  SBMPC_AVX2_FN friend Lanes operator-(const Lanes& a, const Lanes& b) { return {_mm256_sub_pd(a.v, b.v)}; }
  SBMPC_AVX2_FN friend Lanes operator*(const Lanes& a, const Lanes& b) { return {_mm256_mul_pd(a.v, b.v)}; }
  SBMPC_AVX2_FN friend Lanes operator/(const Lanes& a, const Lanes& b) { return {_mm256_div_pd(a.v, b.v)}; }
  SBMPC_AVX2_FN friend Lanes operator+(const Lanes& a, double b) { return a + broadcast(b); }
  SBMPC_AVX2_FN friend Lanes operator+(double a, const Lanes& b) { return broadcast(a) + b; }
  SBMPC_AVX2_FN friend Lanes operator-(const Lanes& a, double b) { return a - broadcast(b); }
  SBMPC_AVX2_FN friend Lanes operator-(double a, const Lanes& b) { return broadcast(a) - b; }
  SBMPC_AVX2_FN friend Lanes operator*(const Lanes& a, double b) { return a * broadcast(b); }
  SBMPC_AVX2_FN friend Lanes operator*(double a, const Lanes& b) { return broadcast(a) * b; }
  SBMPC_AVX2_FN friend Lanes operator-(const Lanes& a) { return {_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0))}; }
  SBMPC_AVX2_FN friend Lanes sqrt(const Lanes& a) { return {_mm256_sqrt_pd(a.v)}; }
  /// std::max(a, b) = (a < b) ? b : a; maxpd(x, y) = (x > y) ? x : y: x = b, y = a (as the SSE2 max).
  SBMPC_AVX2_FN friend Lanes max(const Lanes& a, const Lanes& b) { return {_mm256_max_pd(b.v, a.v)}; }
  SBMPC_AVX2_FN friend Lanes abs(const Lanes& a) {
    return {_mm256_and_pd(a.v, _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL)))};
  }
};
template <>
struct LaneMask<4> {
  __m256d v;
  LaneMask() = default;
  [[gnu::target("avx2")]] LaneMask(__m256d x) : v(x) {}
  [[gnu::target("avx2")]] LaneMask(const LaneMask& o) : v(o.v) {}  // see Lanes<4>
  [[gnu::target("avx2")]] LaneMask& operator=(const LaneMask& o) {
    v = o.v;
    return *this;
  }
  SBMPC_AVX2_FN unsigned bits() const { return static_cast<unsigned>(_mm256_movemask_pd(v)); }
  SBMPC_AVX2_FN friend LaneMask operator&(const LaneMask& a, const LaneMask& b) { return {_mm256_and_pd(a.v, b.v)}; }
  SBMPC_AVX2_FN friend LaneMask operator^(const LaneMask& a, const LaneMask& b) { return {_mm256_xor_pd(a.v, b.v)}; }
};
// Ordered, non-signalling compares: false for NaN, as cmplt/cmple/cmpge/cmpgt_pd.
SBMPC_AVX2_FN LaneMask<4> operator<(const Lanes<4>& a, const Lanes<4>& b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
SBMPC_AVX2_FN LaneMask<4> operator<=(const Lanes<4>& a, const Lanes<4>& b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ)}; }
SBMPC_AVX2_FN LaneMask<4> operator>=(const Lanes<4>& a, const Lanes<4>& b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
SBMPC_AVX2_FN LaneMask<4> operator>(const Lanes<4>& a, const Lanes<4>& b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
SBMPC_AVX2_FN Lanes<4> select(const LaneMask<4>& m, const Lanes<4>& a, const Lanes<4>& b) {
  return {_mm256_blendv_pd(b.v, a.v, m.v)};  // a mask lane is all ones or all zeros
}
SBMPC_AVX2_FN Lanes<4> negate_where(const LaneMask<4>& m, const Lanes<4>& a) {
  return {_mm256_xor_pd(a.v, _mm256_and_pd(m.v, _mm256_set1_pd(-0.0)))};
}
SBMPC_AVX2_FN LaneMask<4> int_bit(const Lanes<4>& k, int bit) {
  const __m256i q = _mm256_cvtepi32_epi64(_mm256_cvttpd_epi32(k.v));  // int32, sign-extended to each 64-bit lane
  const __m256i b = _mm256_set1_epi64x(std::int64_t{1} << bit);
  return {_mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(q, b), b))};
}
#undef SBMPC_AVX2_FN
#endif

/// m ? a : b: select() for code written once for double and for Lanes.
[[nodiscard, gnu::always_inline]] inline double select(bool m, double a, double b) { return m ? a : b; }

/// True when m is true in every lane (for a bool, m).
[[nodiscard, gnu::always_inline]] inline bool all_of(bool m) { return m; }
template <int W>
[[nodiscard, gnu::always_inline]] inline bool all_of(const LaneMask<W>& m) { return m.bits() == (1u << W) - 1; }

/// The constant c as a T: c for T = double, every lane c for T = Lanes<W>.
template <class T>
[[nodiscard, gnu::always_inline]] inline T splat(double c) {
  if constexpr (requires { T::broadcast(c); })
    return T::broadcast(c);
  else
    return c;
}

/// -a where m is true (the sign bit flipped, as unary minus), else a.
template <int W>
[[nodiscard, gnu::always_inline]] inline Lanes<W> negate_where(const LaneMask<W>& m, const Lanes<W>& a) {
  Lanes<W> r;
#ifdef SBMPC_LANES_SSE2
  const __m128d sign = _mm_set1_pd(-0.0);
  for (int i = 0; i < W / 2; ++i) r.h[i] = _mm_xor_pd(a.h[i], _mm_and_pd(m.h[i], sign));
#else
  for (int i = 0; i < W; ++i) r.v[i] = m.v[i] ? -a.v[i] : a.v[i];
#endif
  return r;
}

/// Per lane: bit `bit` (0 or 1) of static_cast<std::int32_t>(k), for k integral with |k| < 2^31.
template <int W>
[[nodiscard, gnu::always_inline]] inline LaneMask<W> int_bit(const Lanes<W>& k, int bit) {
  LaneMask<W> r;
#ifdef SBMPC_LANES_SSE2
  const __m128i b = _mm_set1_epi32(1 << bit);
  for (int i = 0; i < W / 2; ++i) {
    const __m128i q = _mm_cvttpd_epi32(k.h[i]);                              // lanes 0, 1 as int32
    const __m128i q64 = _mm_shuffle_epi32(q, _MM_SHUFFLE(1, 1, 0, 0));       // each to both halves of a 64-bit lane
    r.h[i] = _mm_castsi128_pd(_mm_cmpeq_epi32(_mm_and_si128(q64, b), b));
  }
#else
  for (int i = 0; i < W; ++i) r.v[i] = (static_cast<std::int32_t>(k.v[i]) >> bit) & 1 ? ~std::uint64_t{0} : 0;
#endif
  return r;
}

/// Coordinate j of the N-vectors v[0], ..., v[W-1] in lane l of the result's element j:
/// W points (states, inputs) as N Lanes<W>, coordinate by coordinate.
template <int W, int N, class Vector>
[[nodiscard, gnu::always_inline]] inline std::array<Lanes<W>, N> gather(const Vector* v) {
  std::array<Lanes<W>, N> out;
  for (int j = 0; j < N; ++j) {
    double c[W];
    for (int l = 0; l < W; ++l) c[l] = v[l][j];
    out[static_cast<std::size_t>(j)] = Lanes<W>::load(c);
  }
  return out;
}

}  // namespace sbmpc
