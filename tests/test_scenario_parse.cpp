// Scenario files, reading (sbmpc::io::parse_scenario / load_scenario): the typed
// values of valid documents (model defaults, null bounds, grid forms, terrain,
// model_parameters), and every rejection, whose message must *start* with the
// path of the offending field.
#include <cmath>
#include <fstream>
#include <limits>
#include <sbmpc/models/models.hpp>

#include "io_test_util.hpp"

using namespace io_test;
using sbmpc::models::Kinematic2D;
using sbmpc::models::Kinematic3D;
using sbmpc::models::NpsAuv2Decoupled;
using sbmpc::models::NpsAuv2Full;

// ---------------------------------------------------------------------------
// Scenario: valid documents
// ---------------------------------------------------------------------------

TEST_CASE("scenario: every shipped scenario file parses", "[io][scenario]") {
  std::size_t count = 0;
  const auto names = io::model_names();
  for (const fs::path& f : public_scenario_files()) {
    INFO(f.string());
    std::optional<io::Scenario> s;
    REQUIRE_NOTHROW(s.emplace(io::load_scenario(f)));
    CHECK(std::find(names.begin(), names.end(), s->model()) != names.end());
    CHECK(!s->name().empty());
    CHECK(!s->info().obstacles.empty());
    CHECK(s->world().size() == s->info().obstacles.size());  // the world is built once, every obstacle in it
    ++count;
  }
  CHECK(count >= 500);
}

TEST_CASE("scenario: fields of a full 2-D document", "[io][scenario]") {
  const io::Scenario sc = parse(base2d());
  CHECK(sc.name() == "unit/base2d");
  CHECK(sc.model() == "kinematic2d");
  CHECK(sc.position_dim() == 2);
  const auto& s = sc.as<Kinematic2D>();
  CHECK_THROWS_AS(sc.as<Kinematic3D>(), std::bad_variant_access);
  CHECK(s.problem.start == Eigen::Vector3d(0, 0, 0));
  CHECK(s.problem.goal.position == Eigen::Vector2d(10, 0));
  CHECK(s.problem.goal.radius == 0.5);
  CHECK(s.problem.state_bounds.min == Eigen::Vector3d(-5, -5, -6.3));  // as given, not the defaults
  CHECK(s.problem.input_bounds.max[0] == 2.0);
  CHECK(s.info.vehicle_radius == 0.1);
  REQUIRE(s.info.obstacles.size() == 4);
  const auto& box = std::get<sbmpc::collision::Box>(s.info.obstacles[1]);
  CHECK(box.center == Eigen::Vector3d(10, 5, 0));
  CHECK(box.size == Eigen::Vector3d(2, 1, 0));
  CHECK(box.yaw == 0.3);
  const auto& poly = std::get<sbmpc::collision::Polygon>(s.info.obstacles[2]);
  CHECK(poly.vertices.size() == 3);
  CHECK(std::isinf(poly.z_min));  // z ignored in 2-D
  CHECK(s.settings.branching == 10);
  CHECK(s.settings.max_expansions == std::size_t{1000});
  CHECK(s.settings.time_limit == 5.0);
  REQUIRE(s.settings.grid_resolution.has_value());                      // always resolved
  CHECK(*s.settings.grid_resolution == Eigen::Vector3d(0.1, 0.1, 0.0));  // Kinematic2D grids x, y only
  CHECK(s.model.position(s.problem.start) == Eigen::Vector2d(0, 0));
  REQUIRE(s.world != nullptr);
  CHECK(s.world->size() == 4);
  CHECK(&sc.world() == s.world.get());
}

TEST_CASE("scenario: 3-D document, polygon z_range kept", "[io][scenario]") {
  const io::Scenario sc = parse(base3d());
  CHECK(sc.position_dim() == 3);
  const auto& s = sc.as<Kinematic3D>();
  const auto& poly = std::get<sbmpc::collision::Polygon>(s.info.obstacles[1]);
  CHECK(poly.z_min == -20.0);
  CHECK(poly.z_max == 0.0);
  CHECK(std::get<sbmpc::collision::Sphere>(s.info.obstacles[0]).center == Eigen::Vector3d(5, 5, -10));
}

TEST_CASE("scenario: model defaults (Tables 4.2, 4.5-4.7) apply to absent fields", "[io][scenario]") {
  SECTION("kinematic2d: Table 4.2") {
    const io::Scenario sc = io::parse_scenario(
        R"({"model":"kinematic2d","start":{"state":[0,0,0]},"goal":{"position":[5,5],"radius":0.5}})");
    const auto& s = sc.as<Kinematic2D>();
    CHECK(sc.name().empty());
    CHECK(s.info.vehicle_radius == 0.0);
    CHECK(s.info.obstacles.empty());
    CHECK(s.settings.branching == 10);
    CHECK(s.settings.grid_resolution == sbmpc::default_grid_resolution(Kinematic2D{}, 0.1));
    CHECK(s.settings.integration_step == 0.1);
    CHECK(s.settings.control_period == 1.0);
    CHECK(s.settings.g_weight == 0.8);
    CHECK(s.settings.h_weight == 1.0);
    CHECK(s.settings.integrator == sbmpc::Integrator::euler);
    check_same_settings(s.settings, sbmpc::default_settings(Kinematic2D{}));
    const auto b = Kinematic2D{}.default_state_bounds();
    CHECK(s.problem.state_bounds.min == b.min);
    CHECK(s.problem.state_bounds.max == b.max);
    CHECK(s.problem.input_bounds.max == Kinematic2D{}.default_input_bounds().max);
  }
  SECTION("kinematic3d") {
    const io::Scenario sc = io::parse_scenario(
        R"({"model":"kinematic3d","start":{"state":[0,0,-5,0,0,0]},"goal":{"position":[5,5,-5],"radius":0.5}})");
    const auto& s = sc.as<Kinematic3D>();
    CHECK(s.settings.branching == 25);
    CHECK(s.settings.g_weight == 0.8);  // Table 4.2 weights, see docs/kinematic3d.md
    CHECK(s.settings.grid_resolution == sbmpc::default_grid_resolution(Kinematic3D{}, 0.1));
    CHECK(s.problem.input_bounds.max == Kinematic3D{}.default_input_bounds().max);
    CHECK(s.problem.state_bounds.max[2] == 0.0);
  }
  SECTION("NPS AUV II models: Table 4.7") {
    const auto check = [](const auto& s) {
      CHECK(s.settings.integration_step == 0.5);
      CHECK(s.settings.control_period == 10.0);
      CHECK(s.settings.branching == 20);
      CHECK(s.settings.grid_resolution == sbmpc::default_grid_resolution(NpsAuv2Full{}, 0.5));
      CHECK(s.settings.g_weight == 1.0);
      CHECK(s.settings.h_weight == 1.2);
      CHECK(s.problem.input_bounds.max[4] == 1500.0);
      CHECK(s.model.position(s.problem.start) == Eigen::Vector3d(0, 0, -10));
    };
    check(parse(nps("nps_auv2_decoupled")).as<NpsAuv2Decoupled>());
    check(parse(nps("nps_auv2_full")).as<NpsAuv2Full>());
    // Absent model_parameters: the models' defaults.
    CHECK(parse(nps("nps_auv2_decoupled")).as<NpsAuv2Decoupled>().model.input_sampling().sampled ==
          NpsAuv2Decoupled{}.input_sampling().sampled);
    CHECK(parse(nps("nps_auv2_full")).as<NpsAuv2Full>().model.inverse_mass() == NpsAuv2Full{}.inverse_mass());
  }
}

TEST_CASE("scenario: null bounds mean unbounded", "[io][scenario]") {
  json j = base2d();
  j["state_bounds"]["min"][2] = nullptr;
  j["state_bounds"]["max"] = {nullptr, 30, nullptr};
  const auto& b = parse(j).as<Kinematic2D>().problem.state_bounds;
  CHECK(b.min[2] == -std::numeric_limits<double>::infinity());
  CHECK(b.max[0] == std::numeric_limits<double>::infinity());
  CHECK(b.max[1] == 30.0);
  CHECK(b.max[2] == std::numeric_limits<double>::infinity());
}

TEST_CASE("scenario: grid_resolution is one number or one per state coordinate", "[io][scenario]") {
  json j = base2d();
  j["planner"]["grid_resolution"] = {0.1, 0.2, 0.0};
  CHECK(parse(j).as<Kinematic2D>().settings.grid_resolution == Eigen::Vector3d(0.1, 0.2, 0.0));
  j["planner"]["grid_resolution"] = {0.25};  // one number: the model's mapping
  CHECK(parse(j).as<Kinematic2D>().settings.grid_resolution == Eigen::Vector3d(0.25, 0.25, 0.0));
  j["planner"]["grid_resolution"] = 0.25;
  CHECK(parse(j).as<Kinematic2D>().settings.grid_resolution == Eigen::Vector3d(0.25, 0.25, 0.0));
  json n = nps("nps_auv2_full");
  n["planner"]["grid_resolution"] = 2.0;
  CHECK(parse(n).as<NpsAuv2Full>().settings.grid_resolution == NpsAuv2Full{}.grid_resolution(2.0));
}

TEST_CASE("scenario: unknown extra fields are allowed", "[io][scenario]") {
  json j = base2d();
  j["comment"] = {{"anything", {1, 2, 3}}};
  j["obstacles"][0]["color"] = "red";
  j["planner"]["seed"] = 7;
  j["goal"]["tolerance_note"] = nullptr;
  CHECK_NOTHROW(parse(j));
  j.erase("format");  // format is optional
  CHECK_NOTHROW(parse(j));
}

TEST_CASE("scenario: load_scenario names a nameless scenario after the file", "[io][scenario]") {
  const fs::path dir = scratch_dir("stem");
  json j = base2d();
  j.erase("name");
  std::ofstream(dir / "my-run.json") << j.dump();
  CHECK(io::load_scenario(dir / "my-run.json").name() == "my-run");
  CHECK_THROWS_WITH(io::load_scenario(dir / "missing.json"), StartsWith("cannot open file"));
  CHECK_THROWS_AS(io::load_scenario(dir), io::ScenarioError);
  fs::remove_all(dir);
}


// ---------------------------------------------------------------------------
// Scenario: rejections
// ---------------------------------------------------------------------------

TEST_CASE("scenario: invalid JSON is rejected", "[io][scenario][reject]") {
  CHECK_THROWS_WITH(io::parse_scenario("{"), StartsWith("invalid JSON"));
  CHECK_THROWS_WITH(io::parse_scenario(""), StartsWith("invalid JSON"));
  CHECK_THROWS_WITH(io::parse_scenario(R"({"model": "kinematic2d",})"), Catch::Contains("invalid JSON"));
  CHECK_THROWS_WITH(io::parse_scenario(R"({"model": NaN})"), StartsWith("model: invalid JSON"));
  CHECK_THROWS_WITH(io::parse_scenario(R"({"start": {"state": [0, Infinity, 0]}})"),
                    StartsWith("start.state[1]: invalid JSON"));
  CHECK_THROWS_WITH(io::parse_scenario("[1, 2]"), StartsWith("expected an object"));
  CHECK_THROWS_WITH(io::parse_scenario(base2d().dump() + " trailing"), StartsWith("invalid JSON"));
}

TEST_CASE("scenario: non-finite numbers are rejected anywhere", "[io][scenario][reject]") {
  // JSON has no NaN/infinity literals; an overflowing number is the only way to write one.
  std::string text = base2d().dump();
  CHECK_THROWS_WITH(io::parse_scenario(replace(text, "\"radius\":0.5", "\"radius\":1e999")),
                    StartsWith("goal.radius: not a finite number"));
  CHECK_THROWS_WITH(io::parse_scenario(replace(text, "[0.0,0.0,0.0]", "[0.0,-1e400,0.0]")),
                    StartsWith("start.state[1]: not a finite number"));
  CHECK_THROWS_WITH(io::parse_scenario(replace(text, "{\"format\"", "{\"extra\":{\"x\":[1,1e999]},\"format\"")),
                    StartsWith("extra.x[1]: not a finite number"));
  CHECK_THROWS_WITH(io::parse_scenario(replace(text, "\"time_limit\":5.0", "\"time_limit\":2e308")),
                    StartsWith("planner.time_limit: not a finite number"));
}

TEST_CASE("scenario: missing required fields", "[io][scenario][reject]") {
  check_rejections(
      base2d(),
      {
          {"model", [](json& j) { j.erase("model"); }, "model: required field missing"},
          {"start", [](json& j) { j.erase("start"); }, "start: required field missing"},
          {"start.state", [](json& j) { j["start"].erase("state"); }, "start.state: required field missing"},
          {"goal", [](json& j) { j.erase("goal"); }, "goal: required field missing"},
          {"goal.position", [](json& j) { j["goal"].erase("position"); }, "goal.position: required field missing"},
          {"goal.radius", [](json& j) { j["goal"].erase("radius"); }, "goal.radius: required field missing"},
          {"bounds max", [](json& j) { j["state_bounds"].erase("max"); }, "state_bounds.max: required field missing"},
          {"input min", [](json& j) { j["input_bounds"].erase("min"); }, "input_bounds.min: required field missing"},
          {"obstacle type", [](json& j) { j["obstacles"][1].erase("type"); },
           "obstacles[1].type: required field missing"},
          {"sphere center", [](json& j) { j["obstacles"][0].erase("center"); },
           "obstacles[0].center: required field missing"},
          {"sphere radius", [](json& j) { j["obstacles"][3].erase("radius"); },
           "obstacles[3].radius: required field missing"},
          {"box size", [](json& j) { j["obstacles"][1].erase("size"); }, "obstacles[1].size: required field missing"},
          {"polygon vertices", [](json& j) { j["obstacles"][2].erase("vertices"); },
           "obstacles[2].vertices: required field missing"},
      });
  check_rejections(base3d(), {
                                 {"3-D polygon z_range", [](json& j) { j["obstacles"][1].erase("z_range"); },
                                  "obstacles[1].z_range: required field missing"},
                             });
}

TEST_CASE("scenario: wrong types", "[io][scenario][reject]") {
  check_rejections(
      base2d(),
      {
          {"model number", [](json& j) { j["model"] = 3; }, "model: expected a string"},
          {"name number", [](json& j) { j["name"] = 3; }, "name: expected a string"},
          {"format number", [](json& j) { j["format"] = 1; }, "format: expected a string"},
          {"start array",
           [](json& j) {
             j["start"] = {1, 2, 3};
           },
           "start: expected an object"},
          {"state string", [](json& j) { j["start"]["state"] = "0,0,0"; }, "start.state: expected an array of 3"},
          {"state element", [](json& j) { j["start"]["state"][2] = "north"; }, "start.state[2]: expected a number"},
          {"state null", [](json& j) { j["start"]["state"][0] = nullptr; }, "start.state[0]: expected a number"},
          {"goal radius", [](json& j) { j["goal"]["radius"] = "big"; }, "goal.radius: expected a number"},
          {"bounds", [](json& j) { j["state_bounds"] = 5; }, "state_bounds: expected an object"},
          {"bound element", [](json& j) { j["input_bounds"]["max"][1] = true; },
           "input_bounds.max[1]: expected a number"},
          {"vehicle", [](json& j) { j["vehicle"] = 0.3; }, "vehicle: expected an object"},
          {"vehicle radius", [](json& j) { j["vehicle"]["radius"] = true; }, "vehicle.radius: expected a number"},
          {"obstacles", [](json& j) { j["obstacles"] = json::object(); }, "obstacles: expected an array"},
          {"obstacle", [](json& j) { j["obstacles"][2] = 7; }, "obstacles[2]: expected an object"},
          {"obstacle type", [](json& j) { j["obstacles"][0]["type"] = 1; }, "obstacles[0].type: expected a string"},
          {"yaw", [](json& j) { j["obstacles"][1]["yaw"] = "30deg"; }, "obstacles[1].yaw: expected a number"},
          {"vertex",
           [](json& j) {
             j["obstacles"][2]["vertices"][1] = {1, 2, 3};
           },
           "obstacles[2].vertices[1]: expected an array of 2 numbers"},
          {"planner", [](json& j) { j["planner"] = json::array(); }, "planner: expected an object"},
          {"branching", [](json& j) { j["planner"]["branching"] = "ten"; }, "planner.branching: expected an integer"},
          {"integrator", [](json& j) { j["planner"]["integrator"] = 4; }, "planner.integrator: expected a string"},
          {"grid", [](json& j) { j["planner"]["grid_resolution"] = "fine"; },
           "planner.grid_resolution: expected a number or an array of 3 numbers"},
          {"max_expansions", [](json& j) { j["planner"]["max_expansions"] = 10.5; },
           "planner.max_expansions: expected an integer"},
      });
}

TEST_CASE("scenario: wrong vector lengths for the model", "[io][scenario][reject]") {
  check_rejections(base2d(), {
                                 {"start 2",
                                  [](json& j) {
                                    j["start"]["state"] = {0, 0};
                                  },
                                  "start.state: expected an array of 3 numbers, got 2"},
                                 {"start 6", [](json& j) { j["start"]["state"] = {0, 0, 0, 0, 0, 0}; },
                                  "start.state: expected an array of 3 numbers, got 6"},
                                 {"goal 3",
                                  [](json& j) {
                                    j["goal"]["position"] = {1, 2, 3};
                                  },
                                  "goal.position: expected an array of 2 numbers, got 3"},
                                 {"state bounds",
                                  [](json& j) {
                                    j["state_bounds"]["min"] = {0, 0};
                                  },
                                  "state_bounds.min: expected an array of 3 numbers or nulls, got 2"},
                                 {"input bounds",
                                  [](json& j) {
                                    j["input_bounds"]["max"] = {1, 1, 1};
                                  },
                                  "input_bounds.max: expected an array of 2 numbers or nulls, got 3"},
                                 {"center 3 in 2-D",
                                  [](json& j) {
                                    j["obstacles"][0]["center"] = {1, 2, 3};
                                  },
                                  "obstacles[0].center: expected an array of 2 numbers, got 3"},
                                 {"box size", [](json& j) { j["obstacles"][1]["size"] = {1}; },
                                  "obstacles[1].size: expected an array of 2 numbers, got 1"},
                                 {"polygon 2 vertices",
                                  [](json& j) {
                                    j["obstacles"][2]["vertices"] = {{0, 0}, {1, 1}};
                                  },
                                  "obstacles[2].vertices: expected at least 3 vertices"},
                                 {"z_range", [](json& j) { j["obstacles"][2]["z_range"] = {1}; },
                                  "obstacles[2].z_range: expected an array of 2 numbers"},
                                 {"grid 2",
                                  [](json& j) {
                                    j["planner"]["grid_resolution"] = {0.1, 0.1};
                                  },
                                  "planner.grid_resolution: expected a number or an array of 3 numbers, got 2"},
                             });
  check_rejections(base3d(), {
                                 {"3-D goal 2",
                                  [](json& j) {
                                    j["goal"]["position"] = {1, 2};
                                  },
                                  "goal.position: expected an array of 3 numbers, got 2"},
                                 {"3-D start 3",
                                  [](json& j) {
                                    j["start"]["state"] = {0, 0, 0};
                                  },
                                  "start.state: expected an array of 6 numbers, got 3"},
                                 {"3-D center 2",
                                  [](json& j) {
                                    j["obstacles"][0]["center"] = {1, 2};
                                  },
                                  "obstacles[0].center: expected an array of 3 numbers, got 2"},
                             });
}

TEST_CASE("scenario: out-of-range values", "[io][scenario][reject]") {
  check_rejections(
      base2d(),
      {
          {"obstacle radius", [](json& j) { j["obstacles"][3]["radius"] = -1.0; }, "obstacles[3].radius: must be >= 0"},
          {"goal radius", [](json& j) { j["goal"]["radius"] = -0.5; }, "goal.radius: must be >= 0"},
          {"vehicle radius", [](json& j) { j["vehicle"]["radius"] = -0.1; }, "vehicle.radius: must be >= 0"},
          {"box size", [](json& j) { j["obstacles"][1]["size"][1] = -1.0; }, "obstacles[1].size[1]: must be >= 0"},
          {"state min > max", [](json& j) { j["state_bounds"]["min"][1] = 40; },
           "state_bounds.min[1]: greater than state_bounds.max[1]"},
          {"input min > max", [](json& j) { j["input_bounds"]["min"][0] = 3; },
           "input_bounds.min[0]: greater than input_bounds.max[0]"},
          {"z_range reversed",
           [](json& j) {
             j["obstacles"][2]["z_range"] = {0, -20};
           },
           "obstacles[2].z_range: min greater than max"},
          {"self-intersecting polygon",
           [](json& j) {
             j["obstacles"][2]["vertices"] = {{0, -4}, {2, -2}, {2, -4}, {0, -2}};
           },
           "obstacles[2].vertices: self-intersecting"},
          {"branching 0", [](json& j) { j["planner"]["branching"] = 0; }, "planner.branching: must be >= 1"},
          {"branching -3", [](json& j) { j["planner"]["branching"] = -3; }, "planner.branching: must be >= 1"},
          {"branching 2.5", [](json& j) { j["planner"]["branching"] = 2.5; }, "planner.branching: expected an integer"},
          {"step 0", [](json& j) { j["planner"]["integration_step"] = 0.0; }, "planner.integration_step: must be > 0"},
          {"step < 0", [](json& j) { j["planner"]["integration_step"] = -0.1; },
           "planner.integration_step: must be > 0"},
          {"period 0", [](json& j) { j["planner"]["control_period"] = 0; }, "planner.control_period: must be > 0"},
          {"period not multiple", [](json& j) { j["planner"]["control_period"] = 0.25; },
           "planner.control_period: must be a whole multiple of integration_step"},
          {"period < step", [](json& j) { j["planner"]["control_period"] = 0.05; },
           "planner.control_period: must be finite and >= integration_step"},
          {"step not dividing default period",
           [](json& j) {
             j["planner"].erase("control_period");
             j["planner"]["integration_step"] = 0.3;
           },
           "planner.control_period: must be a whole multiple of integration_step (1 / 0.29999999999999999"},
          {"absurd step count",
           [](json& j) {
             j["planner"]["integration_step"] = 1e-300;
             j["planner"]["control_period"] = 1.0;
           },
           "planner.control_period: more than 1000000 integration steps per control period"},
          {"grid negative", [](json& j) { j["planner"]["grid_resolution"] = -0.1; },
           "planner.grid_resolution: must be > 0"},
          {"grid element negative",
           [](json& j) {
             j["planner"]["grid_resolution"] = {0.1, -1, 0.1};
           },
           "planner.grid_resolution[1]: must be >= 0"},
          {"g_weight", [](json& j) { j["planner"]["g_weight"] = -1; }, "planner.g_weight: must be >= 0"},
          {"h_weight", [](json& j) { j["planner"]["h_weight"] = -0.5; }, "planner.h_weight: must be >= 0"},
          {"max_expansions", [](json& j) { j["planner"]["max_expansions"] = 0; },
           "planner.max_expansions: must be >= 1"},
      });
}

TEST_CASE("scenario: unknown names", "[io][scenario][reject]") {
  check_rejections(base2d(),
                   {
                       {"model", [](json& j) { j["model"] = "torpedo"; }, "model: unknown model 'torpedo'"},
                       {"obstacle type", [](json& j) { j["obstacles"][1]["type"] = "cone"; },
                        "obstacles[1].type: unknown obstacle type 'cone'"},
                       {"integrator", [](json& j) { j["planner"]["integrator"] = "rk45"; },
                        "planner.integrator: unknown integrator 'rk45'"},
                       {"format", [](json& j) { j["format"] = "sbmpc-scenario/2"; }, "format: unsupported format"},
                   });
}

TEST_CASE("scenario: inadmissible start", "[io][scenario][reject]") {
  check_rejections(
      base2d(),
      {
          {"outside x", [](json& j) { j["start"]["state"][0] = -6.0; }, "start.state[0]: -6 is outside state_bounds"},
          {"outside psi", [](json& j) { j["start"]["state"][2] = 7.0; }, "start.state[2]: 7 is outside state_bounds"},
          {"in sphere",
           [](json& j) {
             j["obstacles"][3]["center"] = {0.5, 0.0};
           },
           "start.state: start position is inside obstacles[3] (sphere)"},
          {"touching via vehicle radius",
           [](json& j) {
             j["obstacles"][3]["center"] = {1.05, 0.0};
           },
           "start.state: start position is inside obstacles[3]"},
          {"in box",
           [](json& j) {
             j["obstacles"][1]["center"] = {0.2, 0.2};
           },
           "start.state: start position is inside obstacles[1] (box)"},
          {"in polygon",
           [](json& j) {
             j["obstacles"][2]["vertices"] = {{-1, -1}, {1, -1}, {0, 1}};
           },
           "start.state: start position is inside obstacles[2] (polygon)"},
      });
  // Default bounds apply too.
  json j = base2d();
  j.erase("state_bounds");
  j["start"]["state"][1] = 31.0;
  CHECK_THROWS_WITH(parse(j), StartsWith("start.state[1]: 31 is outside state_bounds"));
  // Without the vehicle radius the sphere at 1.05 m is clear.
  j = base2d();
  j["obstacles"][3]["center"] = {1.05, 0.0};
  j["vehicle"]["radius"] = 0.0;
  CHECK_NOTHROW(parse(j));
  // 3-D: a sphere around the start.
  check_rejections(base3d(), {
                                 {"3-D sphere",
                                  [](json& jj) {
                                    jj["obstacles"][0]["center"] = {0, 0, -10.5};
                                  },
                                  "start.state: start position is inside obstacles[0]"},
                             });
}

// ---------------------------------------------------------------------------
// Scenario: heightmap terrain (3-D models)
// ---------------------------------------------------------------------------
// ---------------------------------------------------------------------------
// Scenario: heightmap terrain (3-D models)
// ---------------------------------------------------------------------------

TEST_CASE("scenario: heightmap obstacles parse (kinematic3d)", "[io][scenario][heightmap]") {
  using sbmpc::collision::Heightmap;
  const io::Scenario sc = parse(terrain3d());
  const auto& obstacles = sc.info().obstacles;
  REQUIRE(obstacles.size() == 3);
  const auto& a = std::get<Heightmap>(obstacles[1]);
  CHECK(a.origin == Eigen::Vector2d(-5, -5));
  CHECK(a.cell == 1.0);
  CHECK(a.depths == std::vector<std::vector<double>>{{-20, -20, -19.5}, {-20, -18, -15}, {-19, -16, -12}});
  REQUIRE(a.base.has_value());
  CHECK(*a.base == -21.0);
  const auto& b = std::get<Heightmap>(obstacles[2]);
  CHECK(b.origin == Eigen::Vector2d(2.5, -4));
  CHECK(b.cell == 0.5);
  CHECK(b.depths == std::vector<std::vector<double>>{{-20, -19.25, -18, -20.5}, {-17.125, -15, -16, -19}});
  CHECK_FALSE(b.base.has_value());  // absent: the default, 1 m below the lowest depth
  CHECK(b.resolved_base() == -21.5);
  // The world holds them as Heightmap alternatives, ids in order.
  const auto& world = sc.world();
  REQUIRE(world.size() == 3);
  CHECK(world.heightmap(0) == nullptr);
  REQUIRE(world.heightmap(1) != nullptr);
  CHECK(world.heightmap(1)->depths == a.depths);
  CHECK(std::holds_alternative<Heightmap>(world.obstacle(2)));
  CHECK_FALSE(world.point_free(Eigen::Vector3d(-3.0, -3.0, -12.5)));  // under the (-3, -3) peak at -12
  CHECK(world.point_free(Eigen::Vector3d(-3.0, -3.0, -11.5)));
  CHECK_FALSE(world.point_free(Eigen::Vector3d(-4.0, -4.0, -20.5)));  // down to the base
  CHECK(world.point_free(Eigen::Vector3d(-4.0, -4.0, -21.5)));
  CHECK_FALSE(world.point_free(Eigen::Vector3d(3.0, -3.5, -21.0)));  // default base -21.5
  CHECK(world.point_free(Eigen::Vector3d(3.0, -3.5, -21.6)));
  // The base may equal the lowest depth; other 3-D models take terrain too.
  json j = terrain3d();
  j["obstacles"][1]["base"] = -20.0;
  CHECK_NOTHROW(parse(j));
  j = terrain3d();
  j["model"] = "nps_auv2_decoupled";
  j["start"]["state"] = {1.5, 0, 0, 0, 0, 0, 0, 0, -10, 0, 0, 0};
  CHECK_NOTHROW(parse(j));
}

TEST_CASE("scenario: malformed heightmap fields are rejected by path", "[io][scenario][heightmap][reject]") {
  check_rejections(
      terrain3d(),
      {
          {"origin missing", [](json& j) { j["obstacles"][1].erase("origin"); },
           "obstacles[1].origin: required field missing"},
          {"cell missing", [](json& j) { j["obstacles"][1].erase("cell"); }, "obstacles[1].cell: required field missing"},
          {"depths missing", [](json& j) { j["obstacles"][2].erase("depths"); },
           "obstacles[2].depths: required field missing"},
          {"origin length",
           [](json& j) {
             j["obstacles"][1]["origin"] = {1, 2, 3};
           },
           "obstacles[1].origin: expected an array of 2 numbers, got 3"},
          {"origin element", [](json& j) { j["obstacles"][1]["origin"][1] = "south"; },
           "obstacles[1].origin[1]: expected a number"},
          {"cell zero", [](json& j) { j["obstacles"][1]["cell"] = 0.0; }, "obstacles[1].cell: must be > 0, got 0"},
          {"cell negative", [](json& j) { j["obstacles"][2]["cell"] = -0.5; }, "obstacles[2].cell: must be > 0"},
          {"cell string", [](json& j) { j["obstacles"][1]["cell"] = "1 m"; }, "obstacles[1].cell: expected a number"},
          {"depths object", [](json& j) { j["obstacles"][1]["depths"] = json::object(); },
           "obstacles[1].depths: expected an array of rows"},
          {"depths empty", [](json& j) { j["obstacles"][1]["depths"] = json::array(); },
           "obstacles[1].depths: at least 2 x 2 depths"},
          {"depths one row",
           [](json& j) {
             j["obstacles"][1]["depths"] = {{-20, -19, -18}};
           },
           "obstacles[1].depths: at least 2 x 2 depths"},
          {"depths one column",
           [](json& j) {
             j["obstacles"][1]["depths"] = {{-20}, {-19}, {-18}};
           },
           "obstacles[1].depths: at least 2 x 2 depths"},
          {"ragged short", [](json& j) { j["obstacles"][1]["depths"][1].erase(2); },
           "obstacles[1].depths[1]: rows must all have the same length: expected 3 numbers as in depths[0], got 2"},
          {"ragged long", [](json& j) { j["obstacles"][2]["depths"][1].push_back(-3.0); },
           "obstacles[2].depths[1]: rows must all have the same length: expected 4 numbers as in depths[0], got 5"},
          {"row not an array", [](json& j) { j["obstacles"][1]["depths"][2] = -12.0; },
           "obstacles[1].depths[2]: expected an array of numbers, got a number"},
          {"first row not an array", [](json& j) { j["obstacles"][1]["depths"][0] = "flat"; },
           "obstacles[1].depths[0]: expected an array of numbers, got a string"},
          {"depth null", [](json& j) { j["obstacles"][1]["depths"][0][1] = nullptr; },
           "obstacles[1].depths[0][1]: expected a number, got null"},
          {"depth string", [](json& j) { j["obstacles"][2]["depths"][1][3] = "deep"; },
           "obstacles[2].depths[1][3]: expected a number, got a string"},
          {"base above the lowest depth", [](json& j) { j["obstacles"][1]["base"] = -19.5; },
           "obstacles[1].base: above the lowest depth (-19.5 > -20)"},
          {"base string", [](json& j) { j["obstacles"][1]["base"] = "floor"; }, "obstacles[1].base: expected a number"},
          {"base null", [](json& j) { j["obstacles"][1]["base"] = nullptr; }, "obstacles[1].base: expected a number"},
          {"start on the terrain", [](json& j) { j["start"]["state"] = {-3, -3, -12.5, 0, 0, 0}; },
           "start.state: start position is inside obstacles[1] (heightmap)"},
          {"start above the default base",
           [](json& j) {
             j["start"]["state"] = {3, -3.5, -20.75, 0, 0, 0};
             j["state_bounds"] = {{"min", {-5, -5, -30, -0.26, -0.26, -6.3}}, {"max", {30, 30, 0, 0.26, 0.26, 6.3}}};
           },
           "start.state: start position is inside obstacles[2] (heightmap)"},
      });
  // Non-finite numbers (JSON overflow) name the nested field.
  const std::string text = terrain3d().dump();
  CHECK_THROWS_WITH(io::parse_scenario(replace(text, "-15.0", "-1e999")),
                    StartsWith("obstacles[1].depths[1][2]: not a finite number"));
  CHECK_THROWS_WITH(io::parse_scenario(replace(text, "\"cell\":1.0", "\"cell\":1e999")),
                    StartsWith("obstacles[1].cell: not a finite number"));
  CHECK_THROWS_WITH(io::parse_scenario(replace(text, "\"base\":-21.0", "\"base\":-1e999")),
                    StartsWith("obstacles[1].base: not a finite number"));
  CHECK_THROWS_WITH(io::parse_scenario(replace(text, "\"origin\":[-5.0", "\"origin\":[-5e999")),
                    StartsWith("obstacles[1].origin[0]: not a finite number"));
}

TEST_CASE("scenario: a heightmap needs a 3-D model", "[io][scenario][heightmap][reject]") {
  json j = base2d();
  j["obstacles"].push_back(json::parse(R"({"type": "heightmap", "origin": [0, 0], "cell": 1,
                                           "depths": [[-20, -20], [-20, -20]]})"));
  CHECK_THROWS_AS(parse(j), io::ScenarioError);
  CHECK_THROWS_WITH(parse(j), "obstacles[4].type: heightmap needs a 3-D model");
  // Checked before the fields: a malformed heightmap in 2-D names the model mismatch.
  j["obstacles"][4].erase("depths");
  CHECK_THROWS_WITH(parse(j), "obstacles[4].type: heightmap needs a 3-D model");
  // The list of known types names it.
  j = base2d();
  j["obstacles"][0]["type"] = "terrain";
  CHECK_THROWS_WITH(parse(j),
                    "obstacles[0].type: unknown obstacle type 'terrain' (expected sphere, box, polygon or heightmap)");
}


// ---------------------------------------------------------------------------
// Scenario: problem checks delegated to sbmpc::validate_problem
// ---------------------------------------------------------------------------

TEST_CASE("scenario: degenerate grids and unreachable goals are rejected by path", "[io][scenario][reject]") {
  check_rejections(
      base2d(),
      {
          {"grid 0", [](json& j) { j["planner"]["grid_resolution"] = 0; }, "planner.grid_resolution: must be > 0"},
          {"grid [0]",
           [](json& j) {
             j["planner"]["grid_resolution"] = {0};
           },
           "planner.grid_resolution: must be > 0"},
          {"grid all zero",
           [](json& j) {
             j["planner"]["grid_resolution"] = {0, 0, 0};
           },
           "planner.grid_resolution: no coordinate is gridded"},
          {"grid NaN-free but too fine",
           [](json& j) {
             j["planner"]["grid_resolution"] = {1e-14, 0.1, 0};
           },
           "planner.grid_resolution[0]: too fine for the state bounds"},
          {"goal far outside",
           [](json& j) {
             j["goal"]["position"] = {1e308, 0};
           },
           "goal.position: the goal region lies outside the state bounds"},
          {"goal just outside",
           [](json& j) {
             j["goal"]["position"] = {31.0, 0};
             j["goal"]["radius"] = 0.5;
           },
           "goal.position: the goal region lies outside the state bounds (1 m"},
      });
  // A goal ball that reaches into the box is fine.
  json j = base2d();
  j["goal"]["position"] = {30.4, 0};
  CHECK_NOTHROW(parse(j));
  // An infinite grid entry excludes the coordinate like 0 does.
  j = base2d();
  j["planner"]["grid_resolution"] = {0.1, 0, 0};
  CHECK_NOTHROW(parse(j));
}

// ---------------------------------------------------------------------------
// Scenario: model_parameters (section 2.8)
// ---------------------------------------------------------------------------

TEST_CASE("scenario: model_parameters change the NPS decoupled equations", "[io][scenario][model_parameters]") {
  json j = nps("nps_auv2_decoupled");
  j["model_parameters"] = {{"a_qq", -1.5}, {"b_q", -0.25}, {"alpha", 0.01}, {"n0", 500.0}};
  const auto& s = parse(j).as<NpsAuv2Decoupled>();
  CHECK(s.model.params().a_qq == -1.5);
  CHECK(s.model.params().b_q == -0.25);
  CHECK(s.model.params().alpha == 0.01);
  CHECK(s.model.params().n0 == 500.0);
  CHECK(s.model.params().m1 == NpsAuv2Decoupled{}.params().m1);  // the others keep their defaults
  CHECK(s.model.params().u0 == NpsAuv2Decoupled{}.params().u0);  // derived defaults are not recomputed
  // Eq. 2.29 by hand: dq/dt = a_qq q + a_qtheta theta + b_q delta_s.
  sbmpc::Vec<12> x = sbmpc::Vec<12>::Zero();
  x[0] = 1.0;    // u
  x[4] = 0.2;    // q
  x[10] = 0.1;   // theta
  sbmpc::Vec<5> u = sbmpc::Vec<5>::Zero();
  u[1] = 0.3;    // delta_s
  u[4] = 800.0;  // n
  const auto d = s.model.derivative(x, u);
  CHECK(d[4] == Approx(-1.5 * 0.2 + -0.035 * 0.1 + -0.25 * 0.3).epsilon(1e-15));
  // Eq. 2.27 by hand: du/dt = -alpha u|u| + alpha beta n|n|, beta = u0^2 / n0^2.
  const double beta = NpsAuv2Decoupled{}.params().u0 * NpsAuv2Decoupled{}.params().u0 / (500.0 * 500.0);
  CHECK(d[0] == Approx(-0.01 * 1.0 + 0.01 * beta * 800.0 * 800.0).epsilon(1e-14));
  // The defaults differ: the parameters took effect.
  CHECK(NpsAuv2Decoupled{}.derivative(x, u)[4] != Approx(d[4]));
}

TEST_CASE("scenario: model_parameters choose the sampled and pinned NPS inputs", "[io][scenario][model_parameters]") {
  const auto table = NpsAuv2Full::table_4_6_input_bounds();
  for (const char* model : {"nps_auv2_decoupled", "nps_auv2_full"}) {
    INFO(model);
    json j = nps(model);
    j["model_parameters"] = {{"sampled_inputs", {true, false, true, false, true}},
                             {"pinned_inputs", {0.0, 0.0872664626, 0.0, -0.1, 0.0}}};
    parse(j).visit([&](const auto& s) {
      if constexpr (std::decay_t<decltype(s)>::Model::input_dim == 5) {
        CHECK(s.model.input_sampling().sampled == std::array<bool, 5>{true, false, true, false, true});
        const auto b = sbmpc::sampling_bounds(s.model, s.problem.input_bounds);
        for (int i : {0, 2, 4}) {
          CHECK(b.min[i] == table.min[i]);
          CHECK(b.max[i] == table.max[i]);
        }
        CHECK(b.min[1] == 0.0872664626);
        CHECK(b.max[1] == 0.0872664626);
        CHECK(b.min[3] == -0.1);
        CHECK(b.max[3] == -0.1);
      }
    });
  }
  // Full: inverse_mass selects the MSS inverse.
  json j = nps("nps_auv2_full");
  j["model_parameters"] = {{"inverse_mass", "mss_rounded"}};
  CHECK(parse(j).as<NpsAuv2Full>().model.inverse_mass() == NpsAuv2Full::mss_rounded_inverse_mass());
  CHECK(NpsAuv2Full::mss_rounded_inverse_mass() != NpsAuv2Full{}.inverse_mass());
  j["model_parameters"] = {{"inverse_mass", "exact"}};
  CHECK(parse(j).as<NpsAuv2Full>().model.inverse_mass() == NpsAuv2Full{}.inverse_mass());
  // `{}` is the defaults.
  j["model_parameters"] = json::object();
  CHECK(parse(j).as<NpsAuv2Full>().model.input_sampling().sampled == NpsAuv2Full{}.input_sampling().sampled);
}

TEST_CASE("scenario: model_parameters are checked key by key", "[io][scenario][model_parameters][reject]") {
  check_rejections(base2d(), {
                                 {"kinematic2d has none", [](json& j) { j["model_parameters"] = {{"foo", 1}}; },
                                  "model_parameters.foo: unknown parameter of kinematic2d (it has none)"},
                                 {"not an object", [](json& j) { j["model_parameters"] = 3; },
                                  "model_parameters: expected an object"},
                             });
  check_rejections(base3d(), {
                                 {"kinematic3d has none",
                                  [](json& j) {
                                    j["model_parameters"] = {{"sampled_inputs", {true}}};
                                  },
                                  "model_parameters.sampled_inputs: unknown parameter of kinematic3d"},
                             });
  check_rejections(
      nps("nps_auv2_decoupled"),
      {
          {"unknown key", [](json& j) { j["model_parameters"] = {{"foo", 1}}; },
           "model_parameters.foo: unknown parameter of nps_auv2_decoupled"},
          {"full-only key", [](json& j) { j["model_parameters"] = {{"inverse_mass", "exact"}}; },
           "model_parameters.inverse_mass: unknown parameter"},
          {"number as string", [](json& j) { j["model_parameters"] = {{"a_qq", "fast"}}; },
           "model_parameters.a_qq: expected a number"},
          {"sampled length",
           [](json& j) {
             j["model_parameters"] = {{"sampled_inputs", {true, true}}};
           },
           "model_parameters.sampled_inputs: expected an array of 5 booleans"},
          {"sampled element",
           [](json& j) {
             j["model_parameters"] = {{"sampled_inputs", {true, true, 1, true, true}}};
           },
           "model_parameters.sampled_inputs[2]: expected true or false"},
          {"pinned length",
           [](json& j) {
             j["model_parameters"] = {{"pinned_inputs", {0, 0}}};
           },
           "model_parameters.pinned_inputs: expected an array of 5 numbers"},
      });
  check_rejections(nps("nps_auv2_full"), {
                                             {"unknown key", [](json& j) { j["model_parameters"] = {{"a_qq", -1}}; },
                                              "model_parameters.a_qq: unknown parameter of nps_auv2_full"},
                                             {"inverse_mass value",
                                              [](json& j) { j["model_parameters"] = {{"inverse_mass", "rounded"}}; },
                                              "model_parameters.inverse_mass: expected \"exact\" or \"mss_rounded\""},
                                         });
}
