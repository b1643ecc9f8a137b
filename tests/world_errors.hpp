#pragma once
// World::add's error messages, `<field>: <reason>` (shared by the collision tests).
#include <sbmpc/collision/world.hpp>

#include <stdexcept>
#include <string>

namespace world_errors {
/// what() of the std::invalid_argument World::add throws for `o`, or "" if none.
inline std::string add_error(sbmpc::collision::World& w, const sbmpc::collision::Obstacle& o) {
  try {
    (void)w.add(o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
/// The field part of "<field>: <reason>" ("" if not of that form).
inline std::string field_of(const std::string& what) {
  const auto colon = what.find(": ");
  return colon == std::string::npos ? "" : what.substr(0, colon);
}
}  // namespace world_errors
