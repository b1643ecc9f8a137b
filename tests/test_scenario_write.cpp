// Scenario files, writing (sbmpc::io::scenario_to_json / write_scenario): what the
// writer emits (bounds always; planner and model_parameters only where they differ
// from the model's defaults) and that reading the text back gives identical typed
// values, for hand-made documents, scenarios built in C++ and every public file.
#include <cmath>
#include <sbmpc/models/models.hpp>

#include "io_test_util.hpp"

using namespace io_test;
using sbmpc::models::Kinematic2D;
using sbmpc::models::Kinematic3D;
using sbmpc::models::NpsAuv2Decoupled;
using sbmpc::models::NpsAuv2Full;

TEST_CASE("scenario: round trip through scenario_to_json and files", "[io][scenario][write]") {
  for (const json& doc : {base2d(), base3d()}) {
    json j = doc;
    j["planner"]["grid_resolution"] = json::array();
    const int n = j["model"] == "kinematic2d" ? 3 : 6;
    for (int i = 0; i < n; ++i) j["planner"]["grid_resolution"].push_back(0.1 * (i + 1) / 3.0);
    const io::Scenario a = parse(j);
    const io::Scenario b = io::parse_scenario(io::scenario_to_json(a));
    check_same(a, b);
  }
  const fs::path dir = scratch_dir("scenario_rt");
  const io::Scenario a = parse(base2d());
  io::write_scenario(a, dir / "s.json");
  check_same(a, io::load_scenario(dir / "s.json"));
  fs::remove_all(dir);
}

TEST_CASE("scenario: every public scenario file survives parse -> write -> parse", "[io][scenario][write]") {
  std::size_t count = 0;
  for (const fs::path& f : public_scenario_files()) {
    INFO(f.string());
    const io::Scenario a = io::load_scenario(f);
    const std::string text = io::scenario_to_json(a);
    const io::Scenario b = io::parse_scenario(text);
    check_same(a, b);
    CHECK(io::scenario_to_json(b) == text);  // the writer is a fixed point after one pass
    ++count;
  }
  CHECK(count >= 500);
}

TEST_CASE("scenario: the writer emits bounds always, planner and model_parameters as differences",
          "[io][scenario][write]") {
  // A minimal document: nothing but the required fields.
  const io::Scenario m = io::parse_scenario(
      R"({"model":"kinematic2d","start":{"state":[0,0,0]},"goal":{"position":[5,5],"radius":0.5}})");
  json w = json::parse(io::scenario_to_json(m));
  CHECK(w["format"] == "sbmpc-scenario/1");
  CHECK_FALSE(w.contains("name"));
  CHECK(w["planner"] == json::object());
  CHECK_FALSE(w.contains("model_parameters"));
  const auto db = Kinematic2D{}.default_state_bounds();
  CHECK(w["state_bounds"]["min"][0] == db.min[0]);
  CHECK(w["input_bounds"]["max"][1] == Kinematic2D{}.default_input_bounds().max[1]);
  // Only what differs from default_settings(): max_expansions and time_limit in base2d.
  w = json::parse(io::scenario_to_json(parse(base2d())));
  CHECK(w["planner"] == json{{"max_expansions", 1000}, {"time_limit", 5.0}});
  // A grid that is the model's mapping of one number is written as that number.
  json j = base2d();
  j["planner"]["grid_resolution"] = 0.25;
  CHECK(json::parse(io::scenario_to_json(parse(j)))["planner"]["grid_resolution"] == 0.25);
  // Unbounded entries are written as null.
  j["state_bounds"]["max"][2] = nullptr;
  CHECK(json::parse(io::scenario_to_json(parse(j)))["state_bounds"]["max"][2].is_null());
  // Defaults given explicitly are not repeated.
  json n = nps("nps_auv2_decoupled");
  n["model_parameters"] = {{"a_qq", -0.7}, {"sampled_inputs", {true, true, false, false, true}}};
  CHECK_FALSE(json::parse(io::scenario_to_json(parse(n))).contains("model_parameters"));
}

TEST_CASE("scenario: model_parameters are written back and re-read equal", "[io][scenario][write][model_parameters]") {
  json d = nps("nps_auv2_decoupled");
  d["model_parameters"] = {{"a_qq", -1.5},
                           {"u0", 1.0 / 3.0},
                           {"n_dr", -967.0000000000001},
                           {"sampled_inputs", {true, false, true, false, true}},
                           {"pinned_inputs", {0.0, 0.1, 0.0, -0.2, 0.0}}};
  const io::Scenario a = parse(d);
  const std::string text = io::scenario_to_json(a);
  const json w = json::parse(text);
  CHECK(w["model_parameters"]["a_qq"] == -1.5);
  CHECK(w["model_parameters"]["u0"] == 1.0 / 3.0);
  CHECK(w["model_parameters"].size() == 5);
  check_same(a, io::parse_scenario(text));

  json f = nps("nps_auv2_full");
  f["model_parameters"] = {{"inverse_mass", "mss_rounded"}, {"pinned_inputs", {0.0, 0.0, 0.05, 0.05, 0.0}}};
  f["model_parameters"]["sampled_inputs"] = {true, true, false, false, true};
  const io::Scenario b = parse(f);
  const json wf = json::parse(io::scenario_to_json(b));
  CHECK(wf["model_parameters"]["inverse_mass"] == "mss_rounded");
  const io::Scenario b2 = io::parse_scenario(io::scenario_to_json(b));
  check_same(b, b2);
  CHECK(b2.as<NpsAuv2Full>().model.inverse_mass() == NpsAuv2Full::mss_rounded_inverse_mass());
}

TEST_CASE("scenario: a TypedScenario built in C++ becomes a Scenario and a file", "[io][scenario][write]") {
  io::TypedScenario<Kinematic3D> t;
  t.info.name = "unit/by-hand";
  t.info.vehicle_radius = 0.25;
  t.info.obstacles.push_back(sbmpc::collision::Sphere{Eigen::Vector3d(5, 5, -10), 1.0});
  t.info.obstacles.push_back(sbmpc::collision::Box{Eigen::Vector3d(8, 2, -10), Eigen::Vector3d(1, 2, 3), 0.5});
  t.problem = sbmpc::default_problem(t.model, sbmpc::Vec<6>(0, 0, -10, 0, 0, 0),
                                     sbmpc::Goal<3>{Eigen::Vector3d(10, 10, -10), 0.5});
  t.settings = sbmpc::default_settings(t.model);
  t.settings.grid_resolution.reset();  // resolved by make_scenario
  t.settings.branching = 7;
  const io::Scenario a = io::make_scenario(t);
  REQUIRE(a.as<Kinematic3D>().settings.grid_resolution.has_value());
  CHECK(*a.as<Kinematic3D>().settings.grid_resolution == sbmpc::default_grid_resolution(Kinematic3D{}, 0.1));
  CHECK(a.world().size() == 2);
  CHECK(a.world().vehicle_radius() == 0.25);
  const fs::path dir = scratch_dir("by_hand");
  io::write_scenario(a, dir / "h.json");
  const io::Scenario b = io::load_scenario(dir / "h.json");
  check_same(a, b);
  CHECK(b.name() == "unit/by-hand");
  fs::remove_all(dir);
  // make_scenario validates and names the field.
  t.problem.start[0] = -6.0;
  CHECK_THROWS_WITH(io::make_scenario(t), StartsWith("start.state[0]: -6 is outside state_bounds"));
  t.problem.start[0] = 5.0;
  t.problem.start[1] = 5.0;
  CHECK_THROWS_WITH(io::make_scenario(t), StartsWith("start.state: start position is inside obstacles[0] (sphere)"));
  t.problem.start[1] = 0.0;
  t.info.obstacles[0] = sbmpc::collision::Sphere{Eigen::Vector3d(5, 5, -10), -1.0};
  CHECK_THROWS_WITH(io::make_scenario(t), StartsWith("obstacles[0].radius: must be >= 0"));
  t.info.obstacles[0] = sbmpc::collision::Sphere{Eigen::Vector3d(5, 5, -10), 1.0};
  t.settings.grid_resolution = sbmpc::Vec<6>::Zero();
  CHECK_THROWS_WITH(io::make_scenario(t), StartsWith("planner.grid_resolution: no coordinate is gridded"));
  t.settings.grid_resolution.reset();
  t.info.vehicle_radius = -0.5;
  CHECK_THROWS_WITH(io::make_scenario(t), StartsWith("vehicle.radius: "));
}

TEST_CASE("scenario: heightmap round trip through scenario_to_json and files", "[io][scenario][heightmap]") {
  using sbmpc::collision::Heightmap;
  json j = terrain3d();
  j["name"] = "unit/terrain3d";
  // Values that need all 17 digits, and a tiny cell, survive exactly.
  j["obstacles"][1]["origin"] = {-5.000000000000001, 1.0 / 3.0};
  j["obstacles"][1]["depths"][1][1] = -18.123456789012345;
  j["obstacles"][2]["cell"] = 0.1;
  const io::Scenario a = parse(j);
  const std::string text = io::scenario_to_json(a);
  const io::Scenario b = io::parse_scenario(text);
  check_same(a, b);
  // The written shape: type, origin, cell, depths, and base only when given.
  const json written = json::parse(text);
  CHECK(written["obstacles"][1]["type"] == "heightmap");
  CHECK(written["obstacles"][1]["base"] == -21.0);
  CHECK(written["obstacles"][1]["depths"].size() == 3);
  CHECK_FALSE(written["obstacles"][2].contains("base"));
  CHECK(!std::get<Heightmap>(b.info().obstacles[2]).base.has_value());
  const fs::path dir = scratch_dir("heightmap_rt");
  io::write_scenario(a, dir / "t.json");
  check_same(a, io::load_scenario(dir / "t.json"));
  fs::remove_all(dir);
  // The shipped terrain files too.
  for (const char* name : {"steep_hill_terrain", "cliff_terrain"}) {
    INFO(name);
    const io::Scenario c =
        io::load_scenario(fs::path(SBMPC_DATA_DIR) / "scenarios" / "terrain" / (std::string(name) + ".json"));
    REQUIRE(c.info().obstacles.size() == 1);
    const auto& t = std::get<Heightmap>(c.info().obstacles[0]);
    CHECK(t.depths.size() == 36);
    CHECK(t.depths[0].size() == 36);
    check_same(c, io::parse_scenario(io::scenario_to_json(c)));
  }
}

