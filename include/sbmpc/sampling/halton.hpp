#pragma once
/// \file
/// Halton quasi-random sequence (sec. 3.3.1.1): the radical inverse of the
/// sample index in the i-th prime base for input dimension i. Deterministic
/// and incremental: the first n points of a longer run are the n points of a
/// shorter one, so samples can be added while keeping the set uniform.
#include <sbmpc/base/types.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>

namespace sbmpc {

/// Radical inverse of `index` in `base`: digits of index mirrored about the point.
[[nodiscard]] constexpr double radical_inverse(std::uint64_t index, std::uint32_t base) {
  double inv_base = 1.0 / static_cast<double>(base);
  double factor = inv_base;
  double value = 0.0;
  while (index > 0) {
    value += static_cast<double>(index % base) * factor;
    index /= base;
    factor *= inv_base;
  }
  return value;
}

/// The first 16 primes: bases for up to 16 input dimensions.
inline constexpr std::array<std::uint32_t, 16> halton_primes = {2,  3,  5,  7,  11, 13, 17, 19,
                                                                23, 29, 31, 37, 41, 43, 47, 53};

/// Halton sampler over a D-dimensional input box.
/// Index 0 (the all-zero corner) is skipped by default, as it maps every input
/// to its lower bound (e.g. zero speed).
template <int D>
class HaltonSampler {
  static_assert(D >= 1 && D <= static_cast<int>(halton_primes.size()));

 public:
  explicit HaltonSampler(std::uint64_t first_index = 1) : next_(first_index) {}

  /// The unit-cube point with the given Halton index.
  [[nodiscard]] static Vec<D> unit_point(std::uint64_t index) {
    Vec<D> p;
    for (int i = 0; i < D; ++i) p[i] = radical_inverse(index, halton_primes[static_cast<std::size_t>(i)]);
    return p;
  }

  /// Next unit-cube point (advances the sequence).
  [[nodiscard]] Vec<D> next_unit() { return unit_point(next_++); }

  /// Next point scaled into `bounds` (which must be finite).
  [[nodiscard]] Vec<D> next(const Bounds<D>& bounds) {
    return bounds.min + next_unit().cwiseProduct(bounds.max - bounds.min);
  }

  /// Fill caller storage with the next out.size() scaled points.
  void generate(const Bounds<D>& bounds, std::span<Vec<D>> out) {
    if (!bounds.finite()) throw std::invalid_argument("input_bounds: Halton sampling needs finite input bounds");
    for (auto& p : out) p = next(bounds);
  }

  [[nodiscard]] std::uint64_t next_index() const { return next_; }

 private:
  std::uint64_t next_;
};

}  // namespace sbmpc
