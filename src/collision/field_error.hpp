#pragma once
/// \file
/// World::add's rejections: std::invalid_argument with what() = "<field>: <reason>",
/// <field> being the obstacle's scenario-file key (relative to the obstacle
/// object, e.g. "radius", "vertices[3]", "depths[2][5]") so the scenario
/// parser can prefix "obstacles[i].". Private to src/collision.
#include <Eigen/Core>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace sbmpc::collision::detail {

/// Shortest text that reads back as v ("-1", "0.25", "inf", "nan").
inline std::string num_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return {buf, r.ptr};
}

/// "field[i]".
inline std::string index_field(const std::string& field, std::size_t i) {
  return field + "[" + std::to_string(i) + "]";
}

/// Throws std::invalid_argument("<field>: <reason>").
[[noreturn]] inline void fail(const std::string& field, const std::string& reason) {
  throw std::invalid_argument(field + ": " + reason);
}

/// Rejects a non-finite value of `field`.
inline void require_finite(double v, const std::string& field) {
  if (!std::isfinite(v)) fail(field, "not a finite number, got " + num_text(v));
}

/// Rejects a non-finite entry of a fixed-size vector `field` as "field[i]".
template <class V>
void require_finite_entries(const V& v, const std::string& field) {
  for (Eigen::Index i = 0; i < v.size(); ++i) require_finite(v[i], index_field(field, static_cast<std::size_t>(i)));
}

}  // namespace sbmpc::collision::detail
