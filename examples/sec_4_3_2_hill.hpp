#pragma once
/// \file
/// The section 4.3.2 steep-hill scene (our reading, see examples/06_sec_4_3_2_steep_hill.cpp):
/// six spheres of radius 5 m on the line x = 12 m forming a ridge, start (-4, 17, -18) at
/// rest, goal (19, 7, -14). Shared by example 06 (one-shot plans) and 12 (closed loop).
/// Not part of the library: example code only.
#include <cmath>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>
#include <string>
#include <vector>

namespace sbmpc::examples {

struct Scene {
  std::string key;  ///< --expect key, e.g. "lower"
  std::string name;
  double z_top = -12.0;  ///< hill tops [m]; NaN: no hill
  double mirror = 1.0;   ///< -1: every z negated (a hill rising from the seabed in NED)
  bool aim = true;       ///< start heading at the goal (else the 4.2.1 pose's 0 deg)
  Vec<3> start = Vec<3>(-4.0, 17.0, -18.0);
  Vec<3> goal = Vec<3>(19.0, 7.0, -14.0);
  double goal_radius = 2.0;
  double radius = 5.0;    ///< sphere radius [m]
  double ridge_x = 12.0;  ///< x of the ridge line [m]

  [[nodiscard]] std::vector<Vec<4>> spheres() const {
    std::vector<Vec<4>> out;
    if (std::isnan(z_top)) return out;
    for (int i = 0; i < 6; ++i) out.emplace_back(ridge_x, -2.5 + 6.0 * i, mirror * (z_top - radius), radius);
    return out;
  }
  [[nodiscard]] Vec<3> start_pos() const { return Vec<3>(start[0], start[1], mirror * start[2]); }
  [[nodiscard]] Vec<3> goal_pos() const { return Vec<3>(goal[0], goal[1], mirror * goal[2]); }
  [[nodiscard]] Vec<12> start_state() const {
    Vec<12> x = Vec<12>::Zero();  // at rest
    x.segment<3>(6) = start_pos();
    if (aim) x[11] = std::atan2(goal[1] - start[1], goal[0] - start[0]);
    return x;
  }
  [[nodiscard]] Bounds<12> state_bounds() const {
    auto b = models::NpsAuv2Full::table_4_6_state_bounds();
    b.min[6] = b.min[7] = -5.0;  // Table 4.5's scene box in x, y
    b.max[6] = b.max[7] = 30.0;
    if (mirror < 0) {  // z in [-20, 5] mirrored
      b.min[8] = -5.0;
      b.max[8] = 20.0;
    }
    return b;
  }
  /// The scene for `model` with settings `s` (the model's input bounds; it samples what it chooses).
  template <class M>
  [[nodiscard]] io::Scenario scenario(const M& model, const Settings<12>& s) const {
    io::TypedScenario<M> t;
    t.info.name = name;
    for (const auto& b : spheres()) t.info.obstacles.emplace_back(collision::Sphere{Eigen::Vector3d(b[0], b[1], b[2]), b[3]});
    t.model = model;
    t.problem = {start_state(), {goal_pos(), goal_radius}, state_bounds(), model.default_input_bounds()};
    t.settings = s;
    return io::make_scenario(std::move(t));
  }
};

}  // namespace sbmpc::examples
