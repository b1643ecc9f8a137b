// Result files (sbmpc-result/1) and control sequence files: exact round trips,
// atomic writes, and rejections naming the field.
#include <cmath>
#include <numbers>

#include "io_test_util.hpp"

using namespace io_test;

namespace {


io::Result sample_result() {
  io::Result r;
  r.scenario = "unit/result";
  r.model = "kinematic2d";
  r.status = io::ResultStatus::success;
  r.integrator = sbmpc::Integrator::rk4;
  r.integration_step = 0.1;
  r.cost = 1.0 / 3.0;
  r.path_length = std::numbers::pi;
  r.planning_time_s = 1e-7;
  r.expansions = 123456789012ULL;
  r.nodes = 42;
  r.controls = {{0.0, 1.0, Eigen::Vector2d(1.7999999999999998, -0.1)},
                {1.0, 0.30000000000000004, Eigen::Vector2d(2.0, 1e-300)}};
  for (int k = 0; k < 14; ++k)
    r.trajectory.push_back({k * 0.1, Eigen::Vector3d(std::sin(k * 1.1), std::exp(k * 0.7), -0.0 + k / 7.0)});
  return r;
}


}  // namespace

TEST_CASE("result: JSON has exactly the format's fields, in order", "[io][result]") {
  const json j = json::parse(io::result_to_json(sample_result()));
  std::vector<std::string> keys;
  const auto ordered = nlohmann::ordered_json::parse(io::result_to_json(sample_result()));
  for (const auto& [k, v] : ordered.items()) keys.push_back(k);
  CHECK(keys == std::vector<std::string>{"format", "scenario", "model", "status", "integrator", "integration_step",
                                         "cost", "path_length", "planning_time_s", "expansions", "nodes", "refinements",
                                         "controls", "trajectory"});
  CHECK(j["format"] == "sbmpc-result/1");
  CHECK(j["status"] == "success");
  CHECK(j["integrator"] == "rk4");
  CHECK(j["controls"][1]["input"][1].get<double>() == 1e-300);
  CHECK(j["controls"][0].size() == 3);
  CHECK(j["trajectory"][3]["state"].size() == 3);
  CHECK(j["expansions"].is_number_unsigned());
}

TEST_CASE("result: exact round trip (strings and files)", "[io][result]") {
  io::Result r = sample_result();
  check_same_result(r, io::parse_result(io::result_to_json(r)), true);

  r.status = io::ResultStatus::simulated;
  r.simulation = io::SimulationReport{io::Violation{0.30000000000000004, io::ViolationKind::state_bounds}, true};
  check_same_result(r, io::parse_result(io::result_to_json(r)), true);
  r.simulation = io::SimulationReport{std::nullopt, false};
  const json j = json::parse(io::result_to_json(r));
  CHECK(j["violation"].is_null());
  CHECK(j["goal_reached"] == false);
  check_same_result(r, io::parse_result(io::result_to_json(r)), true);

  const fs::path dir = scratch_dir("result_rt");
  io::write_result(r, dir / "r.json");
  check_same_result(r, io::load_result(dir / "r.json"), true);
  // A result file is a valid control file.
  const io::ControlSequence cs = io::load_controls(dir / "r.json", 2);
  CHECK(cs.integrator == sbmpc::Integrator::rk4);
  REQUIRE(cs.controls.size() == 2);
  CHECK(cs.controls[1].input == r.controls[1].input);
  fs::remove_all(dir);
}

TEST_CASE("result: write_result is atomic and leaves no temp files", "[io][result]") {
  const fs::path dir = scratch_dir("atomic");
  const fs::path out = dir / "out.json";
  io::Result r = sample_result();
  io::write_result(r, out);
  r.scenario = "second";
  io::write_result(r, out);  // replaces the old file
  CHECK(io::load_result(out).scenario == "second");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().filename());
  CHECK(files == std::vector<fs::path>{"out.json"});
  // Unwritable destination: an error naming the path, nothing created.
  CHECK_THROWS_WITH(io::write_result(r, dir / "no-such-dir" / "out.json"), Catch::Contains("no-such-dir/out.json"));
  CHECK_FALSE(fs::exists(dir / "no-such-dir"));
  // Writing in the current directory (a path without a parent) works too.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  io::write_result(r, "plain.json");
  fs::current_path(cwd);
  CHECK(fs::exists(dir / "plain.json"));
  fs::remove_all(dir);
}

TEST_CASE("result: rejected result documents name the field", "[io][result][reject]") {
  const json good = json::parse(io::result_to_json(sample_result()));
  const auto reject = [&](const std::function<void(json&)>& edit, const char* prefix) {
    json j = good;
    edit(j);
    INFO(j.dump());
    CHECK_THROWS_WITH(io::parse_result(j.dump()), StartsWith(prefix));
  };
  reject([](json& j) { j.erase("trajectory"); }, "trajectory: required field missing");
  reject([](json& j) { j["trajectory"][1]["state"] = {1, 2}; }, "trajectory[1].state: expected an array of 3");
  reject([](json& j) { j["status"] = "great"; }, "status: unknown status 'great'");
  reject([](json& j) { j["model"] = "glider"; }, "model: unknown model");
  reject([](json& j) { j["format"] = "sbmpc-result/9"; }, "format: unsupported format");
  reject([](json& j) { j["expansions"] = -1; }, "expansions: must be >= 0");
  reject([](json& j) { j["status"] = "simulated"; }, "violation: required field missing");
  reject(
      [](json& j) {
        j["status"] = "simulated";
        j["violation"] = {{"t", 1.0}, {"kind", "reef"}};
        j["goal_reached"] = true;
      },
      "violation.kind: unknown kind 'reef'");
}

TEST_CASE("controls: control files are validated field by field", "[io][controls][reject]") {
  const json good = controls_doc({{1.0, {1.0, 0.0}}, {0.5, {1.0, 0.1}}, {1.0, {0.5, -0.1}}});
  CHECK(io::parse_controls(good.dump(), 2).controls.size() == 3);
  const auto reject = [&](const std::function<void(json&)>& edit, const char* prefix) {
    json j = good;
    edit(j);
    INFO(j.dump());
    CHECK_THROWS_AS(io::parse_controls(j.dump(), 2), io::ScenarioError);
    CHECK_THROWS_WITH(io::parse_controls(j.dump(), 2), StartsWith(prefix));
  };
  reject([](json& j) { j["controls"][2]["input"] = {1, 2, 3}; }, "controls[2].input: expected an array of 2 numbers");
  reject([](json& j) { j["controls"][1]["input"] = "fast"; }, "controls[1].input: expected an array of 2 numbers");
  reject([](json& j) { j["controls"][0].erase("input"); }, "controls[0].input: required field missing");
  reject([](json& j) { j["controls"][0].erase("duration"); }, "controls[0].duration: required field missing");
  reject([](json& j) { j["controls"][0]["duration"] = -1.0; }, "controls[0].duration: must be >= 0");
  reject([](json& j) { j["controls"][1]["duration"] = 0.55; }, "controls[1].duration: must be a whole multiple");
  reject([](json& j) { j["controls"][1]["t"] = "later"; }, "controls[1].t: expected a number");
  reject([](json& j) { j["controls"][2]["duration"] = 1e7; },
         "controls[2].duration: more than 10000000 integration steps");
  reject([](json& j) { j["controls"] = 3; }, "controls: expected an array");
  reject([](json& j) { j["controls"][0] = {1, 2}; }, "controls[0]: expected an object");
  reject([](json& j) { j.erase("controls"); }, "controls: required field missing");
  reject([](json& j) { j.erase("integrator"); }, "integrator: required field missing");
  reject([](json& j) { j["integrator"] = "leapfrog"; }, "integrator: unknown integrator 'leapfrog'");
  reject([](json& j) { j.erase("integration_step"); }, "integration_step: required field missing");
  reject([](json& j) { j["integration_step"] = 0; }, "integration_step: must be > 0");
  CHECK_THROWS_WITH(io::parse_controls("{\"controls\": [", 2), StartsWith("controls[0]: invalid JSON"));
  CHECK_THROWS_WITH(io::load_controls("/nonexistent/controls.json", 2), StartsWith("cannot open file"));
}

// ---------------------------------------------------------------------------
// Model dispatch, simulation and planning
// ---------------------------------------------------------------------------
