// Issue 11 ("Hardening"): one test per row of its table on the Table 4.3 base
// scenario, plus the limits behind them (time_limit over the whole plan() call,
// the graph's memory budget, the ceilings on per-expansion work and grid
// fineness) and unknown-field warnings. Outcomes only: no wall-clock
// assertion (timings are in benchmarks/scale_report.cpp and the README).
#include <sbmpc/collision/distance.hpp>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/core/verify.hpp>
#include <sbmpc/io/result.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/models.hpp>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace io = sbmpc::io;
namespace col = sbmpc::collision;
using json = nlohmann::json;
using sbmpc::PlanStatus;
using sbmpc::models::Kinematic2D;

/// The Table 4.3 base scenario (tests/data/cli/table-4.3-000.json: 30 circles,
/// start (0, 0), goal (20, 20), default time_limit 10 s).
json table43() {
  std::ifstream f(std::string(SBMPC_DATA_DIR) + "/cli/table-4.3-000.json");
  return json::parse(f);
}

io::Scenario parse(const json& j, std::vector<io::ParseWarning>* w = nullptr, bool strict = false) {
  return io::parse_scenario(j.dump(), io::ParseOptions{strict}, w);
}

/// Plans `s` and, on success, re-verifies the plan against FCL (the reference path).
template <class M>
io::Result plan_verified(const io::Scenario& s) {
  const auto& t = s.as<M>();
  io::ScenarioPlanner planner;
  const auto plan = planner.plan_plan(t);
  if (plan.status == PlanStatus::success) {
    struct Fcl {
      const col::World* w;
      bool point_free(const sbmpc::Vec<M::position_dim>& p) const { return w->point_free_fcl(p); }
      bool segment_free(const sbmpc::Vec<M::position_dim>& a, const sbmpc::Vec<M::position_dim>& b) const {
        return w->segment_free_fcl(a, b);
      }
    };
    CHECK(static_cast<bool>(sbmpc::verify_plan(t.model, Fcl{t.world.get()}, t.problem, t.settings, plan)));
  }
  return io::make_result(t.info.name, std::string(M::name), plan, t.settings.integrator, t.settings.integration_step);
}

}  // namespace

// ---- Row 1: "branching": 200000000 -------------------------------------------

TEST_CASE("hardening: branching 2e8 is rejected naming the field", "[hardening]") {
  json j = table43();
  j["planner"]["branching"] = 200000000;
  CHECK_THROWS_WITH(parse(j), "planner.branching: must be <= 10000, got 200000000");
  // The per-expansion work B x steps per edge has its own ceiling (1e7).
  j["planner"]["branching"] = 10000;
  j["planner"]["control_period"] = 200.0;
  CHECK_THROWS_WITH(parse(j), Catch::StartsWith("planner.branching: branching x integration steps per control "
                                                "period must be <= 10000000"));
}

TEST_CASE("hardening: the largest branching plans within its budgets", "[hardening]") {
  // B = 1e4 (the ceiling) x 10 steps: one expansion makes up to 1e4 nodes; a
  // 1 MB graph budget ends the search with limit_reached after it.
  json j = table43();
  j["planner"]["branching"] = 10000;
  j["planner"]["max_graph_bytes"] = 1 << 20;
  const io::Scenario s = parse(j);
  const io::Result r = io::plan_scenario(s);
  CHECK(r.status == io::ResultStatus::limit_reached);
  CHECK(r.expansions >= 1);
}

// ---- Limits: time_limit covers set-up, memory budget --------------------------

namespace {
/// A collision checker whose first query (plan()'s validation of the start) is slow.
struct SlowFirstQuery {
  mutable int calls = 0;
  bool point_free(const sbmpc::Vec<2>& /*p*/) const {
    if (calls++ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return true;
  }
  bool segment_free(const sbmpc::Vec<2>& /*a*/, const sbmpc::Vec<2>& /*b*/) const { return true; }
};
}  // namespace

TEST_CASE("hardening: time_limit counts validation and set-up", "[hardening]") {
  const Kinematic2D model;
  const SlowFirstQuery checker;
  auto settings = sbmpc::default_settings(model);
  settings.time_limit = 0.01;  // less than the validation's 50 ms
  sbmpc::Sbmpo<Kinematic2D, SlowFirstQuery> planner(model, checker, settings);
  const auto problem = sbmpc::default_problem(model, {0.0, 0.0, 0.0}, {.position = {20.0, 20.0}, .radius = 0.5});
  const auto plan = planner.plan(problem);
  CHECK(plan.status == PlanStatus::limit_reached);
  CHECK(plan.expansions == 0);
  CHECK(plan.planning_time_s >= 0.05);  // the reported time includes the validation (not a timing window)
}

TEST_CASE("hardening: the graph's memory budget ends a search with limit_reached", "[hardening]") {
  json j = table43();
  j["planner"]["branching"] = 40;
  j["planner"]["max_expansions"] = 100000000;
  j["planner"]["time_limit"] = 0;  // only the memory budget can stop it
  j["planner"]["grid_resolution"] = 1e-6;  // every state its own node: the graph grows fastest
  j["obstacles"].push_back({{"type", "box"}, {"center", {20.0, 20.0}}, {"size", {3.0, 3.0}}});  // goal unreachable
  j["goal"]["radius"] = 0.5;
  j["planner"]["max_graph_bytes"] = 8 << 20;
  const io::Scenario s = parse(j);
  const auto& t = s.as<Kinematic2D>();
  sbmpc::Sbmpo<Kinematic2D, col::World> planner(t.model, *t.world, t.settings);
  const auto plan = planner.plan(t.problem);
  CHECK(plan.status == PlanStatus::limit_reached);
  CHECK(planner.graph_bytes() > t.settings.max_graph_bytes);
  // Checked between expansions: over by at most one expansion and one growth step of the pools.
  CHECK(planner.graph_bytes() < 4 * t.settings.max_graph_bytes);
}

TEST_CASE("hardening: max_graph_bytes is parsed, written and validated", "[hardening]") {
  json j = table43();
  j["planner"]["max_graph_bytes"] = 123456789;
  const io::Scenario s = parse(j);
  CHECK(s.as<Kinematic2D>().settings.max_graph_bytes == 123456789u);
  const io::Scenario back = io::parse_scenario(io::scenario_to_json(s));
  CHECK(back.as<Kinematic2D>().settings.max_graph_bytes == 123456789u);
  j["planner"]["max_graph_bytes"] = 0;
  CHECK_THROWS_WITH(parse(j), "planner.max_graph_bytes: must be >= 1, got 0");
}

TEST_CASE("planner.stall_expansions is parsed, written and validated", "[hardening][refine]") {
  json j = table43();
  CHECK(parse(j).as<Kinematic2D>().settings.stall_expansions == 0u);  // off by default
  j["planner"]["stall_expansions"] = 1000;
  const io::Scenario s = parse(j);
  CHECK(s.as<Kinematic2D>().settings.stall_expansions == 1000u);
  const io::Scenario back = io::parse_scenario(io::scenario_to_json(s));
  CHECK(back.as<Kinematic2D>().settings.stall_expansions == 1000u);
  j["planner"]["stall_expansions"] = -1;
  CHECK_THROWS_WITH(parse(j), "planner.stall_expansions: must be >= 0, got -1");
  j["planner"]["stall_expansions"] = 2.5;
  CHECK_THROWS_WITH(parse(j), Catch::Contains("planner.stall_expansions"));
}

// ---- Row 2: 200 000 small spheres ---------------------------------------------

namespace {
/// A sonar-like point cloud: n spheres of radius 0.05 m scattered about a
/// wavy seafloor near z = -15 m, with the vehicle at z = -10 m.
std::string sphere_cloud_3d(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-5.0, 30.0), jitter(-0.3, 0.3);
  std::ostringstream o;
  o.precision(6);
  o << R"({"format":"sbmpc-scenario/1","name":"cloud","model":"kinematic3d","start":{"state":[0,0,-10,0,0,0]},)"
    << R"("goal":{"position":[20,20,-10],"radius":0.5},)"
    << R"("state_bounds":{"min":[-5,-5,-20,-3.2,-1.5,-7],"max":[30,30,0,3.2,1.5,7]},"obstacles":[)";
  for (std::size_t i = 0; i < n; ++i) {
    const double x = xy(rng), y = xy(rng);
    const double z = -15.0 + 2.0 * std::sin(x / 5.0) * std::cos(y / 4.0) + jitter(rng);
    o << (i ? "," : "") << R"({"type":"sphere","center":[)" << x << ',' << y << ',' << z << R"(],"radius":0.05})";
  }
  o << "]}";
  return o.str();
}
/// n circles of radius 0.5 mm over the Table 4.3 field (2-D).
std::string sphere_cloud_2d(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-5.0, 30.0);
  json j = table43();
  j["obstacles"] = json::array();
  while (j["obstacles"].size() < n) {
    const double x = xy(rng), y = xy(rng);
    if (std::hypot(x, y) < 0.5 || std::hypot(x - 20.0, y - 20.0) < 1.0) continue;
    j["obstacles"].push_back({{"type", "sphere"}, {"center", {x, y}}, {"radius", 0.0005}});
  }
  return j.dump();
}
}  // namespace

TEST_CASE("hardening: 200 000 spheres load and plan", "[hardening][scale]") {
  SECTION("3-D sonar cloud") {
    const io::Scenario s = io::parse_scenario(sphere_cloud_3d(200000, 7));
    CHECK(s.world().size() == 200000);
    const io::Result r = plan_verified<sbmpc::models::Kinematic3D>(s);
    CHECK(r.status == io::ResultStatus::success);
  }
  SECTION("2-D field") {
    const io::Scenario s = io::parse_scenario(sphere_cloud_2d(200000, 8));
    CHECK(s.world().size() == 200000);
    const io::Result r = plan_verified<Kinematic2D>(s);
    CHECK(r.status == io::ResultStatus::success);
  }
}

TEST_CASE("hardening: a start inside one of 200 000 spheres is named quickly", "[hardening][scale]") {
  std::string text = sphere_cloud_3d(200000, 9);
  // Append a sphere around the start: obstacles[200000].
  text.insert(text.size() - 2, R"(,{"type":"sphere","center":[0,0,-10],"radius":0.5})");
  CHECK_THROWS_WITH(io::parse_scenario(text), "start.state: start position is inside obstacles[200000] (sphere)");
}

// ---- Row 3: one polygon with 50 000 vertices ----------------------------------

namespace {
/// A wavy ring r = 3 + 0.5 sin(40 t) about (10, 10): 50 000 vertices, non-convex.
json wavy_polygon(std::size_t n) {
  json vs = json::array();
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    const double r = 3.0 + 0.5 * std::sin(40.0 * t);
    vs.push_back({10.0 + r * std::cos(t), 10.0 + r * std::sin(t)});
  }
  return {{"type", "polygon"}, {"vertices", vs}};
}
}  // namespace

TEST_CASE("hardening: a 50 000-vertex polygon is validated and planned around", "[hardening][scale]") {
  json j = table43();
  j["obstacles"] = json::array({wavy_polygon(50000)});
  const io::Scenario s = parse(j);
  const io::Result r = plan_verified<Kinematic2D>(s);
  CHECK(r.status == io::ResultStatus::success);
  CHECK(s.world().fcl_objects_built() > 0);  // verified against FCL (lazy triangulation)

  // A self-intersection far into the ring is still found and named.
  json bad = j;
  auto& vs = bad["obstacles"][0]["vertices"];
  std::swap(vs[30000], vs[30001]);  // a bow tie between two neighbours
  CHECK_THROWS_WITH(parse(bad), Catch::StartsWith("obstacles[0].vertices: self-intersecting (edge 29999-30000 crosses "
                                                  "edge 30001-30002)"));
}

// ---- Rows 4-6: grid_resolution 1e-9, 1e-11, 0 -----------------------------------

TEST_CASE("hardening: grid 1e-9 and 1e-11 search correctly (64-bit cells, no saturation)", "[hardening]") {
  for (const double g : {1e-9, 1e-11}) {
    INFO("grid " << g);
    json j = table43();
    j["planner"]["grid_resolution"] = g;
    j["planner"]["max_expansions"] = 3000;
    const io::Scenario s = parse(j);
    const auto& t = s.as<Kinematic2D>();
    sbmpc::Sbmpo<Kinematic2D, col::World> planner(t.model, *t.world, t.settings);
    const auto plan = planner.plan(t.problem);
    // Distinct states far apart in distinct cells: one node per cell and,
    // with cells this fine, every generated state its own node.
    CHECK(planner.cell_count() == planner.node_count());
    CHECK(planner.check_invariants().empty());
    CHECK(plan.status != PlanStatus::no_path);  // never a false no_path from colliding cells
    if (plan.status == PlanStatus::success)
      CHECK(static_cast<bool>(sbmpc::verify_plan(t.model, *t.world, t.problem, t.settings, plan)));
  }
  // The cell of x at the bounds does not saturate: 30 / 1e-11 = 3e12 cells.
  sbmpc::StateGrid<3> grid(sbmpc::Vec<3>(1e-11, 1e-11, 0.0));
  const auto c1 = grid.cell_of(sbmpc::Vec<3>(30.0, -5.0, 0.0));
  const auto c2 = grid.cell_of(sbmpc::Vec<3>(29.9999, -4.9999, 0.0));
  CHECK(c1 != c2);
  CHECK(c1[0] > 2'999'999'000'000);
}

TEST_CASE("hardening: grid 0 and a grid finer than the cell ceiling are rejected naming the field", "[hardening]") {
  json j = table43();
  j["planner"]["grid_resolution"] = 0;
  CHECK_THROWS_WITH(parse(j), Catch::StartsWith("planner.grid_resolution: must be > 0"));
  j["planner"]["grid_resolution"] = 1e-14;  // 30 / 1e-14 = 3e15 cells > 1e15
  CHECK_THROWS_WITH(parse(j), Catch::StartsWith("planner.grid_resolution[0]: too fine for the state bounds"));
}

// ---- Row 7: goal at 1e308 --------------------------------------------------------

TEST_CASE("hardening: a goal at 1e308 is rejected, also by the library's plan()", "[hardening]") {
  json j = table43();
  j["goal"]["position"] = {1e308, 1e308};
  CHECK_THROWS_WITH(parse(j), Catch::StartsWith("goal.position: the goal region lies outside the state bounds"));
  const Kinematic2D model;
  const col::World world(2);
  sbmpc::Sbmpo<Kinematic2D, col::World> planner(model, world);
  const auto problem = sbmpc::default_problem(model, {0.0, 0.0, 0.0}, {.position = {1e308, 1e308}, .radius = 0.5});
  try {
    (void)planner.plan(problem);
    FAIL("no ProblemError");
  } catch (const sbmpc::ProblemError& e) {
    CHECK(e.field() == "goal.position");
  }
}

// ---- Row 8: misspelt fields -------------------------------------------------------

TEST_CASE("hardening: unknown fields warn with the nearest known name; strict rejects", "[hardening][io]") {
  json j = table43();
  j["planner"]["brancing"] = 20;
  j["obstcles"] = j["obstacles"];
  j.erase("obstacles");
  j["goal"]["raduis"] = 1.0;
  j["start"]["sate"] = {1, 2, 3};
  j["vehicle"] = {{"radius", 0.0}, {"radios", 1.0}};
  j["state_bounds"] = {{"min", {-5, -5, -7}}, {"max", {30, 30, 7}}, {"mx", 1}};
  j["obstcles"][0]["centre"] = {1, 2};
  j["whatever_else"] = 1;
  std::vector<io::ParseWarning> w;
  const io::Scenario s = parse(j, &w);
  std::vector<std::string> messages;
  for (const auto& x : w) messages.push_back(x.message);
  CAPTURE(messages);
  REQUIRE(w.size() == 7);
  const auto has = [&](const std::string& m) { return std::find(messages.begin(), messages.end(), m) != messages.end(); };
  CHECK(has("obstcles: unknown field, ignored (did you mean `obstacles`?)"));
  CHECK(has("planner.brancing: unknown field, ignored (did you mean `branching`?)"));
  CHECK(has("goal.raduis: unknown field, ignored (did you mean `radius`?)"));
  CHECK(has("start.sate: unknown field, ignored (did you mean `state`?)"));
  CHECK(has("vehicle.radios: unknown field, ignored (did you mean `radius`?)"));
  CHECK(has("state_bounds.mx: unknown field, ignored (did you mean `max`?)"));
  CHECK(std::any_of(messages.begin(), messages.end(), [](const std::string& m) {
    return m.rfind("whatever_else: unknown field, ignored (known: format, name, model,", 0) == 0;
  }));
  CHECK(w[0].field == "obstcles");  // the field's path, alone
  CHECK(s.as<Kinematic2D>().settings.branching == 10);  // ignored: the default
  CHECK(s.info().obstacles.empty());

  // The misspelt obstacle member, once the obstacles are where they belong.
  json k = table43();
  k["obstacles"][3]["centre"] = {1, 2};
  w.clear();
  (void)parse(k, &w);
  REQUIRE(w.size() == 1);
  CHECK(w[0].message == "obstacles[3].centre: unknown field, ignored (did you mean `center`?)");
  CHECK_THROWS_WITH(parse(k, nullptr, true), "obstacles[3].centre: unknown field (did you mean `center`?)");

  // Strict: the first unknown field is the error.
  json p = table43();
  p["planner"]["brancing"] = 20;
  CHECK_THROWS_WITH(parse(p, nullptr, true), "planner.brancing: unknown field (did you mean `branching`?)");
}

TEST_CASE("hardening: closed-loop members are known fields", "[hardening][io]") {
  json j = table43();
  j["current"] = {{"velocity", {0.2, -0.1}}};
  j["sensing"] = {{"range", 5.0}};
  j["plant"] = {{"model", "kinematic2d"}};
  j["loop"] = {{"max_time", 120.0}};
  j["obstacles"][0]["hidden"] = true;
  j["obstacles"][1]["velocity"] = {-0.4, 0.4};
  std::vector<io::ParseWarning> w;
  CHECK_NOTHROW(parse(j, &w, true));
  CHECK(w.empty());
  // Inside the closed-loop objects the members are checked too.
  j["current"]["anything"] = 1;
  j["loop"]["replan_budjet"] = 0.1;
  (void)parse(j, &w);
  REQUIRE(w.size() == 2);
  CHECK(w[0].field == "current.anything");
  CHECK(w[1].message == "loop.replan_budjet: unknown field, ignored (did you mean `replan_budget`?)");
}

TEST_CASE("hardening: every member of a result or run file is known to the controls reader", "[hardening][io]") {
  const io::Scenario s = parse(table43());
  const io::Result r = io::plan_scenario(s);
  std::vector<io::ParseWarning> w;
  CHECK_NOTHROW((void)io::parse_controls(io::result_to_json(r), 2, io::ParseOptions{true}, &w));
  json c = json::parse(io::result_to_json(r));
  c["controls"][0]["duraton"] = 1.0;
  c["integrater"] = "rk4";
  (void)io::parse_controls(c.dump(), 2, {}, &w);
  REQUIRE(w.size() == 2);
  CHECK(w[0].message == "integrater: unknown field, ignored (did you mean `integrator`?)");
  CHECK(w[1].message == "controls[0].duraton: unknown field, ignored (did you mean `duration`?)");
  CHECK_THROWS_WITH(io::parse_controls(c.dump(), 2, io::ParseOptions{true}),
                    "integrater: unknown field (did you mean `integrator`?)");
}

// ---- Large polygons: the chunked fast path answers as the exact kernels --------------

TEST_CASE("hardening: a large polygon's chunked queries answer exactly as the distance kernels", "[hardening]") {
  namespace dist = sbmpc::collision::distance;
  // A counter-clockwise wavy ring without collinear vertices: the World's cleaned ring is the input.
  std::vector<Eigen::Vector2d> v;
  const std::size_t n = 5000;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    const double r = 3.0 + 0.5 * std::sin(40.0 * t);
    v.emplace_back(10.0 + r * std::cos(t), 10.0 + r * std::sin(t));
  }
  const auto nv = static_cast<std::uint32_t>(n);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xy(5.5, 14.5), zz(-10.0, -2.0), len(0.0, 0.6), ang(-3.2, 3.2);
  for (const double radius : {0.0, 0.05, 0.3}) {
    for (const int dim : {2, 3}) {
      INFO("dimension " << dim << ", vehicle radius " << radius);
      col::World w(dim, radius);
      (void)w.add(col::Polygon{v, -8.0, -4.0});
      std::size_t hits = 0, frees = 0, mismatches = 0;
      for (int q = 0; q < 5000; ++q) {  // x 6 configurations, points and segments
        const Eigen::Vector3d a(xy(rng), xy(rng), zz(rng));
        const double l = q % 10 == 0 ? 10.0 * len(rng) : len(rng), h = ang(rng), e = 0.5 * ang(rng);
        const Eigen::Vector3d b = a + l * Eigen::Vector3d(std::cos(h) * std::cos(e), std::sin(h) * std::cos(e), std::sin(e));
        bool lib = false, ref = false;
        if (dim == 2) {
          lib = w.segment_free(Eigen::Vector2d(a.head<2>()), Eigen::Vector2d(b.head<2>()));
          ref = !dist::polygon_segment_within(v.data(), nv, a.head<2>(), b.head<2>(), radius * radius);
          mismatches += w.point_free(Eigen::Vector2d(a.head<2>())) ==
                        dist::polygon_point_within(v.data(), nv, a.head<2>(), radius * radius);
        } else {
          lib = w.segment_free(a, b);
          ref = !dist::prism_segment_within(v.data(), nv, -8.0, -4.0, a, b, radius, radius * radius);
          mismatches += w.point_free(a) == dist::prism_point_within(v.data(), nv, -8.0, -4.0, a, radius * radius);
        }
        mismatches += lib != ref;
        (lib ? frees : hits) += 1;
      }
      CHECK(mismatches == 0);
      CHECK(hits > 1000);
      CHECK(frees > 1000);
    }
  }
}
