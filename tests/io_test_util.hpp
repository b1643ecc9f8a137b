#pragma once
// Shared fixtures of the sbmpc::io tests (test_scenario_parse.cpp,
// test_scenario_write.cpp, test_result_io.cpp, test_run.cpp): base documents,
// the rejection table runner, and equality of typed scenarios value by value.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <sbmpc/io/result.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/models.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace io_test {

namespace fs = std::filesystem;
namespace io = sbmpc::io;
using json = nlohmann::json;
using Catch::StartsWith;

/// `s` with the first `from` replaced by `to` (which must occur).
inline std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  REQUIRE(p != std::string::npos);
  return s.replace(p, from.size(), to);
}

/// A valid 2-D scenario using every field of the format.
inline json base2d() {
  return json::parse(R"({
    "format": "sbmpc-scenario/1",
    "name": "unit/base2d",
    "model": "kinematic2d",
    "start": {"state": [0.0, 0.0, 0.0]},
    "goal": {"position": [10.0, 0.0], "radius": 0.5},
    "state_bounds": {"min": [-5, -5, -6.3], "max": [30, 30, 6.3]},
    "input_bounds": {"min": [0.0, -0.2618], "max": [2.0, 0.2618]},
    "vehicle": {"radius": 0.1},
    "obstacles": [
      {"type": "sphere", "center": [5.0, 5.0], "radius": 1.0},
      {"type": "box", "center": [10.0, 5.0], "size": [2.0, 1.0], "yaw": 0.3},
      {"type": "polygon", "vertices": [[1, -3], [3, -3], [2, -1]], "z_range": [-20, 0]},
      {"type": "sphere", "center": [20.0, 20.0], "radius": 1.0}
    ],
    "planner": {"branching": 10, "grid_resolution": 0.1, "integrator": "euler", "integration_step": 0.1,
                "control_period": 1.0, "g_weight": 0.8, "h_weight": 1.0, "max_expansions": 1000,
                "time_limit": 5.0}
  })");
}

/// A valid 3-D scenario (kinematic3d).
inline json base3d() {
  return json::parse(R"({
    "model": "kinematic3d",
    "start": {"state": [0, 0, -10, 0, 0, 0]},
    "goal": {"position": [10, 10, -10], "radius": 0.5},
    "obstacles": [
      {"type": "sphere", "center": [5, 5, -10], "radius": 1.0},
      {"type": "polygon", "vertices": [[1, 3], [3, 3], [2, 5]], "z_range": [-20, 0]}
    ]
  })");
}

/// A valid 3-D scenario with terrain: a sphere, a heightmap with a base and one without.
inline json terrain3d() {
  return json::parse(R"({
    "model": "kinematic3d",
    "start": {"state": [0, 0, -10, 0, 0, 0]},
    "goal": {"position": [10, 10, -10], "radius": 0.5},
    "obstacles": [
      {"type": "sphere", "center": [5, 5, -10], "radius": 1.0},
      {"type": "heightmap", "origin": [-5.0, -5.0], "cell": 1.0,
       "depths": [[-20.0, -20.0, -19.5], [-20.0, -18.0, -15.0], [-19.0, -16.0, -12.0]], "base": -21.0},
      {"type": "heightmap", "origin": [2.5, -4], "cell": 0.5,
       "depths": [[-20, -19.25, -18, -20.5], [-17.125, -15, -16, -19]]}
    ]
  })");
}

/// A valid NPS AUV II scenario of `model` (defaults for everything optional).
inline json nps(const char* model) {
  return json{{"model", model},
              {"start", {{"state", {1.5, 0, 0, 0, 0, 0, 0, 0, -10, 0, 0, 0}}}},
              {"goal", {{"position", {50, 50, -10}}, {"radius", 2.0}}}};
}

inline io::Scenario parse(const json& j) { return io::parse_scenario(j.dump()); }

inline fs::path scratch_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("sbmpc_test_io_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline bool same_obstacle(const sbmpc::collision::Obstacle& a, const sbmpc::collision::Obstacle& b) {
  if (a.index() != b.index()) return false;
  using namespace sbmpc::collision;
  if (const auto* s = std::get_if<Sphere>(&a)) {
    const auto& t = std::get<Sphere>(b);
    return s->center == t.center && s->radius == t.radius;
  }
  if (const auto* s = std::get_if<Box>(&a)) {
    const auto& t = std::get<Box>(b);
    return s->center == t.center && s->size == t.size && s->yaw == t.yaw;
  }
  if (const auto* s = std::get_if<Polygon>(&a)) {
    const auto& t = std::get<Polygon>(b);
    return s->vertices == t.vertices && s->z_min == t.z_min && s->z_max == t.z_max;
  }
  static_assert(std::variant_size_v<Obstacle> == 4, "same_obstacle: handle the new Obstacle alternative");
  const auto& s = std::get<Heightmap>(a);
  const auto& t = std::get<Heightmap>(b);
  return s.origin == t.origin && s.cell == t.cell && s.depths == t.depths && s.base == t.base;
}

/// The model parameters of the file format (section 2.8), compared exactly.
inline void check_same_model(const sbmpc::models::Kinematic2D&, const sbmpc::models::Kinematic2D&) {}
inline void check_same_model(const sbmpc::models::Kinematic3D&, const sbmpc::models::Kinematic3D&) {}
inline void check_same_sampling(const sbmpc::models::NpsInputSampling& a, const sbmpc::models::NpsInputSampling& b) {
  CHECK(a.sampled == b.sampled);
  CHECK(a.pin == b.pin);
}
inline void check_same_model(const sbmpc::models::NpsAuv2Full& a, const sbmpc::models::NpsAuv2Full& b) {
  check_same_sampling(a.input_sampling(), b.input_sampling());
  CHECK(a.inverse_mass() == b.inverse_mass());
}
inline void check_same_model(const sbmpc::models::NpsAuv2Decoupled& a, const sbmpc::models::NpsAuv2Decoupled& b) {
  check_same_sampling(a.input_sampling(), b.input_sampling());
  const auto &p = a.params(), &q = b.params();
  CHECK(p.cd == q.cd);
  CHECK(p.alpha == q.alpha);
  CHECK(p.n0 == q.n0);
  CHECK(p.u0 == q.u0);
  CHECK(p.m1 == q.m1);
  CHECK(p.m2 == q.m2);
  CHECK(p.m3 == q.m3);
  CHECK(p.m4 == q.m4);
  CHECK(p.y_v == q.y_v);
  CHECK(p.y_r == q.y_r);
  CHECK(p.y_dr == q.y_dr);
  CHECK(p.n_v == q.n_v);
  CHECK(p.n_r == q.n_r);
  CHECK(p.n_dr == q.n_dr);
  CHECK(p.a_qq == q.a_qq);
  CHECK(p.a_qtheta == q.a_qtheta);
  CHECK(p.b_q == q.b_q);
}

template <int S>
void check_same_settings(const sbmpc::Settings<S>& a, const sbmpc::Settings<S>& b) {
  CHECK(a.branching == b.branching);
  REQUIRE(a.grid_resolution.has_value() == b.grid_resolution.has_value());
  if (a.grid_resolution) CHECK(*a.grid_resolution == *b.grid_resolution);
  CHECK(a.integrator == b.integrator);
  CHECK(a.integration_step == b.integration_step);
  CHECK(a.control_period == b.control_period);
  CHECK(a.g_weight == b.g_weight);
  CHECK(a.h_weight == b.h_weight);
  CHECK(a.max_expansions == b.max_expansions);
  CHECK(a.time_limit == b.time_limit);
}

/// Every typed value of two scenarios is equal: info, model parameters, problem, settings.
inline void check_same(const io::Scenario& a, const io::Scenario& b) {
  REQUIRE(a.model() == b.model());
  CHECK(a.name() == b.name());
  CHECK(a.info().vehicle_radius == b.info().vehicle_radius);
  REQUIRE(a.info().obstacles.size() == b.info().obstacles.size());
  for (std::size_t i = 0; i < a.info().obstacles.size(); ++i) {
    INFO("obstacle " << i);
    CHECK(same_obstacle(a.info().obstacles[i], b.info().obstacles[i]));
  }
  a.visit([&](const auto& x) {
    using T = std::decay_t<decltype(x)>;
    const T& y = std::get<T>(b.variant());
    check_same_model(x.model, y.model);
    CHECK(x.problem.start == y.problem.start);
    CHECK(x.problem.goal.position == y.problem.goal.position);
    CHECK(x.problem.goal.radius == y.problem.goal.radius);
    CHECK(x.problem.state_bounds.min == y.problem.state_bounds.min);
    CHECK(x.problem.state_bounds.max == y.problem.state_bounds.max);
    CHECK(x.problem.input_bounds.min == y.problem.input_bounds.min);
    CHECK(x.problem.input_bounds.max == y.problem.input_bounds.max);
    check_same_settings(x.settings, y.settings);
    CHECK(x.world->size() == y.world->size());
  });
}

struct Reject {
  const char* what;
  std::function<void(json&)> edit;
  const char* expected_prefix;
};

inline void check_rejections(const json& base, const std::vector<Reject>& cases) {
  for (const Reject& c : cases) {
    json j = base;
    c.edit(j);
    INFO("case: " << c.what << "\n  document: " << j.dump());
    CHECK_THROWS_AS(parse(j), io::ScenarioError);
    CHECK_THROWS_WITH(parse(j), StartsWith(c.expected_prefix));
  }
}

/// 2-D straight-run scenario for the simulation tests: no obstacles, no vehicle radius.
inline json straight2d() {
  json j = base2d();
  j["obstacles"] = json::array();
  j["vehicle"]["radius"] = 0.0;
  return j;
}

inline json controls_doc(const std::vector<std::pair<double, std::vector<double>>>& segments,
                         const char* integrator = "euler", double dt = 0.1) {
  json j;
  j["integrator"] = integrator;
  j["integration_step"] = dt;
  j["controls"] = json::array();
  double t = 0.0;
  for (const auto& [duration, input] : segments) {
    j["controls"].push_back({{"t", t}, {"duration", duration}, {"input", input}});
    t += duration;
  }
  return j;
}

/// Two results agree field by field: with `whole_file` every field (a file's
/// round trip: timing, integrator, times and the simulation report too),
/// without it what two planner runs must share (controls, trajectory states,
/// cost, search statistics).
inline void check_same_result(const io::Result& a, const io::Result& b, bool whole_file) {
  CHECK(a.scenario == b.scenario);
  CHECK(a.model == b.model);
  CHECK(a.status == b.status);
  if (whole_file) {
    CHECK(a.integrator == b.integrator);
    CHECK(a.integration_step == b.integration_step);
  }
  CHECK(a.cost == b.cost);
  CHECK(a.path_length == b.path_length);
  if (whole_file) CHECK(a.planning_time_s == b.planning_time_s);
  CHECK(a.expansions == b.expansions);
  CHECK(a.nodes == b.nodes);
  REQUIRE(a.controls.size() == b.controls.size());
  for (std::size_t i = 0; i < a.controls.size(); ++i) {
    if (whole_file) CHECK(a.controls[i].t == b.controls[i].t);
    CHECK(a.controls[i].duration == b.controls[i].duration);
    CHECK(a.controls[i].input == b.controls[i].input);
  }
  REQUIRE(a.trajectory.size() == b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    if (whole_file) CHECK(a.trajectory[i].t == b.trajectory[i].t);
    CHECK(a.trajectory[i].state == b.trajectory[i].state);
  }
  if (!whole_file) return;
  REQUIRE(a.simulation.has_value() == b.simulation.has_value());
  if (a.simulation) {
    CHECK(a.simulation->goal_reached == b.simulation->goal_reached);
    REQUIRE(a.simulation->violation.has_value() == b.simulation->violation.has_value());
    if (a.simulation->violation) {
      CHECK(a.simulation->violation->t == b.simulation->violation->t);
      CHECK(a.simulation->violation->kind == b.simulation->violation->kind);
    }
  }
}

/// The public scenario families (tests/data/scenarios/*), every file.
inline std::vector<fs::path> public_scenario_files() {
  std::vector<fs::path> out;
  for (const auto& dir : fs::directory_iterator(fs::path(SBMPC_DATA_DIR) / "scenarios")) {
    if (!dir.is_directory()) continue;
    for (const auto& f : fs::directory_iterator(dir.path()))
      if (f.path().extension() == ".json") out.push_back(f.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace io_test
