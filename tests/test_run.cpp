// Running parsed scenarios (sbmpc/io/run.hpp): the model list, planning through
// plan_scenario and a reused ScenarioPlanner, open-loop replay through
// simulate_scenario, and the library's own validation of what a C++ caller
// asks the planner (Sbmpo::plan throws ProblemError naming the field).
#include <cmath>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/core/sbmpo.hpp>
#include <sbmpc/models/models.hpp>

#include "io_test_util.hpp"

namespace sbmpc_test {
long allocation_count();  // tests/alloc_counter.cpp
}

using namespace io_test;
using sbmpc::models::Kinematic2D;
using sbmpc::models::Kinematic3D;
using sbmpc::models::NpsAuv2Decoupled;
using sbmpc::models::NpsAuv2Full;

namespace {


/// A public scenario with a budget in expansions (deterministic), not seconds.
io::Scenario budgeted(const char* family, const char* id, std::size_t max_expansions = 100000) {
  io::Scenario s = io::load_scenario(fs::path(SBMPC_DATA_DIR) / "scenarios" / family / (std::string(id) + ".json"));
  std::visit(
      [&](auto& t) {
        t.settings.time_limit = 0.0;
        t.settings.max_expansions = max_expansions;
      },
      s.variant());
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------
// The model list
// ---------------------------------------------------------------------------

TEST_CASE("run: the model names and with_model are derived from ShippedModels", "[io][run]") {
  const auto names = io::model_names();
  REQUIRE(names.size() == sbmpc::models::ShippedModels::size);
  REQUIRE(names.size() == 4);
  CHECK(names[0] == "kinematic2d");
  CHECK(names[1] == "kinematic3d");
  CHECK(names[2] == "nps_auv2_decoupled");
  CHECK(names[3] == "nps_auv2_full");
  for (const auto name : names) {
    INFO(name);
    int state_dim = 0, input_dim = 0, calls = 0;
    CHECK(io::with_model(name, [&](auto m) {
      using M = typename decltype(m)::type;
      CHECK(M::name == name);
      state_dim = M::state_dim;
      input_dim = M::input_dim;
      const M model;
      const auto sb = model.default_state_bounds();
      const auto ib = model.default_input_bounds();
      CHECK((sb.min.array() <= sb.max.array()).all());
      CHECK((ib.min.array() <= ib.max.array()).all());
      CHECK(sbmpc::default_settings(model).grid_resolution.has_value());
      ++calls;
    }));
    CHECK(calls == 1);
    CHECK(state_dim >= 3);
    CHECK(input_dim >= 2);
  }
  CHECK_FALSE(io::with_model("torpedo", [](auto) { FAIL("called for an unknown name"); }));
  CHECK_THROWS_WITH(io::parse_scenario(R"({"model":"glider","start":{"state":[]},"goal":{"position":[],"radius":1}})"),
                    StartsWith("model: unknown model 'glider' (expected one of kinematic2d, kinematic3d, "
                               "nps_auv2_decoupled, nps_auv2_full)"));
}

// ---------------------------------------------------------------------------
// Planning and simulating every model
// ---------------------------------------------------------------------------

TEST_CASE("run: every model plans away from its start and the plan replays", "[io][run]") {
  // One open-water scenario per model whose goal is well outside the start's reach
  // in one edge: the search has to expand, and the plan must replay into the goal.
  std::vector<json> docs;
  docs.push_back(json::parse(
      R"({"model":"kinematic2d","start":{"state":[0,0,0]},"goal":{"position":[6,2],"radius":0.5}})"));
  docs.push_back(json::parse(
      R"({"model":"kinematic3d","start":{"state":[0,0,-10,0,0,0]},"goal":{"position":[6,2,-10.5],"radius":0.5}})"));
  for (const char* m : {"nps_auv2_decoupled", "nps_auv2_full"}) {
    json j = nps(m);
    j["goal"] = {{"position", {45, 5, -10}}, {"radius", 3.0}};
    docs.push_back(j);
  }
  REQUIRE(docs.size() == io::model_names().size());
  for (json& j : docs) {
    j["planner"]["max_expansions"] = 20000;
    j["planner"]["time_limit"] = 0.0;
    const io::Scenario s = parse(j);
    INFO(s.model());
    const double start_to_goal = s.visit([](const auto& t) {
      return (t.model.position(t.problem.start) - t.problem.goal.position).norm() - t.problem.goal.radius;
    });
    REQUIRE(start_to_goal > 4.0);
    const io::Result r = io::plan_scenario(s);
    CHECK(r.model == std::string(s.model()));
    REQUIRE(r.status == io::ResultStatus::success);
    CHECK(r.expansions > 1);
    REQUIRE(!r.controls.empty());
    REQUIRE(r.trajectory.size() > 1);
    CHECK(r.path_length >= start_to_goal);
    CHECK(r.cost == Approx(r.path_length).epsilon(1e-9));
    // The result's controls replay through simulate_scenario to the same trajectory, into the goal.
    const io::Result sim = io::simulate_scenario(s, io::parse_controls(io::result_to_json(r), static_cast<int>(r.controls[0].input.size())));
    REQUIRE(sim.simulation);
    CHECK_FALSE(sim.simulation->violation);
    CHECK(sim.simulation->goal_reached);
    REQUIRE(sim.trajectory.size() == r.trajectory.size());
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) CHECK(sim.trajectory[i].state == r.trajectory[i].state);
    CHECK(sim.trajectory.front().state.size() == r.trajectory.front().state.size());
  }
}

TEST_CASE("run: ScenarioPlanner reuses its workspace across scenarios and models", "[io][run][planner]") {
  // Five scenarios of two models, interleaved: one reused planner gives exactly
  // what a fresh planner per scenario gives.
  const std::vector<io::Scenario> batch = [] {
    std::vector<io::Scenario> v;
    v.push_back(budgeted("table-4.3", "000"));
    v.push_back(budgeted("sec-4.2.4", "000"));
    v.push_back(budgeted("table-4.4", "017"));
    v.push_back(budgeted("sec-4.2.4", "001"));
    v.push_back(budgeted("table-4.3", "042"));
    return v;
  }();
  io::ScenarioPlanner planner;
  std::size_t successes = 0;
  for (const io::Scenario& s : batch) {
    INFO(s.model() << " " << s.name());
    const io::Result reused = planner.plan(s);
    const io::Result fresh = io::plan_scenario(s);
    check_same_result(reused, fresh, false);
    successes += reused.status == io::ResultStatus::success ? 1 : 0;
  }
  CHECK(successes == batch.size());
  // And again in reverse order on the same (now warm) planner.
  for (auto it = batch.rbegin(); it != batch.rend(); ++it) check_same_result(planner.plan(*it), io::plan_scenario(*it), false);
  // plan_plan gives the core's Plan of the same search.
  const auto plan = planner.plan_plan(batch[0].as<Kinematic2D>());
  const io::Result r = io::plan_scenario(batch[0]);
  CHECK(plan.cost == r.cost);
  CHECK(plan.expansions == r.expansions);
  REQUIRE(plan.controls.size() == r.controls.size());
}

TEST_CASE("run: a warm ScenarioPlanner allocates no more than a fresh one", "[io][run][planner][alloc]") {
  const io::Scenario s = budgeted("table-4.3", "017");
  io::ScenarioPlanner planner;
  const io::Result first = planner.plan(s);  // grows the workspace
  REQUIRE(first.status == io::ResultStatus::success);
  const long a0 = sbmpc_test::allocation_count();
  const io::Result warm = planner.plan(s);
  const long warm_allocs = sbmpc_test::allocation_count() - a0;
  const long f0 = sbmpc_test::allocation_count();
  const io::Result fresh = io::plan_scenario(s);
  const long fresh_allocs = sbmpc_test::allocation_count() - f0;
  check_same_result(warm, fresh, false);
  INFO("warm " << warm_allocs << " allocations, fresh " << fresh_allocs);
  CHECK(warm_allocs <= fresh_allocs);
  CHECK(warm_allocs < fresh_allocs / 2);  // the pools, heap and grid are kept, not rebuilt
}

// ---------------------------------------------------------------------------
// The library validates for C++ callers
// ---------------------------------------------------------------------------

namespace {

/// The ProblemError field() of planning `problem`, or "" when nothing is thrown.
template <class M>
std::string plan_error(const M& model, const sbmpc::collision::World& world, const sbmpc::Settings<M::state_dim>& s,
                       const sbmpc::Problem<M>& problem) {
  try {
    sbmpc::Sbmpo<M, sbmpc::collision::World> planner(model, world, s);
    (void)planner.plan(problem);
  } catch (const sbmpc::ProblemError& e) {
    return e.field();
  }
  return "";
}

}  // namespace

TEST_CASE("run: Sbmpo::plan throws ProblemError naming the field", "[io][run][validate]") {
  namespace col = sbmpc::collision;
  const Kinematic2D k;
  col::World world(2);
  (void)world.add(col::Sphere{Eigen::Vector3d(5, 5, 0), 1.0});
  auto settings = sbmpc::default_settings(k);
  settings.time_limit = 0.0;
  settings.max_expansions = 2000;
  const auto good = sbmpc::default_problem(k, sbmpc::Vec<3>(0, 0, 0), sbmpc::Goal<2>{Eigen::Vector2d(3, 0), 0.5});
  CHECK(plan_error(k, world, settings, good).empty());

  auto p = good;
  p.start = sbmpc::Vec<3>(5.2, 5, 0);  // inside the sphere
  CHECK(plan_error(k, world, settings, p) == "start.state");
  p = good;
  p.start[1] = -6.0;  // below state_bounds.min[1] = -5
  CHECK(plan_error(k, world, settings, p) == "start.state[1]");
  p = good;
  p.goal.position = Eigen::Vector2d(1e308, 0);
  CHECK(plan_error(k, world, settings, p) == "goal.position");
  auto zero_grid = settings;
  zero_grid.grid_resolution = sbmpc::Vec<3>::Zero();
  CHECK(plan_error(k, world, zero_grid, good) == "grid_resolution");  // thrown by the constructor (validate(settings))
  p = good;
  p.input_bounds.min = p.input_bounds.max;  // every input pinned, B = 10
  CHECK(plan_error(k, world, settings, p) == "branching");
  auto one = settings;
  one.branching = 1;
  CHECK(plan_error(k, world, one, p).empty());  // B = 1 needs no spread

  // NPS: every input pinned by the model's sampling choice, B > 1.
  NpsAuv2Full full;
  sbmpc::models::NpsInputSampling none;
  none.sampled = {false, false, false, false, false};
  full.set_input_sampling(none);
  col::World water(3);
  sbmpc::Vec<12> x0 = sbmpc::Vec<12>::Zero();
  x0[0] = 1.5;
  x0[8] = -10.0;
  const auto np = sbmpc::default_problem(full, x0, sbmpc::Goal<3>{Eigen::Vector3d(40, 0, -10), 2.0});
  CHECK(plan_error(full, water, sbmpc::default_settings(full), np) == "branching");
  // The message of the same problem through a scenario file names the field the same way.
  json j = nps("nps_auv2_full");
  j["model_parameters"]["sampled_inputs"] = {false, false, false, false, false};
  const io::Scenario s = parse(j);  // parsing does not need sampling
  CHECK_THROWS_AS(io::plan_scenario(s), io::ScenarioError);
  CHECK_THROWS_WITH(io::plan_scenario(s), StartsWith("planner.branching: every sampled input range is empty"));
}

TEST_CASE("simulate: free straight run reaches the goal and matches sbmpc::simulate", "[io][simulate]") {
  const io::Scenario s = parse(straight2d());
  for (const char* integrator : {"euler", "rk4"}) {
    const io::ControlSequence cs =
        io::parse_controls(controls_doc({{5.0, {1.0, 0.0}}, {5.0, {1.0, 0.0}}}, integrator).dump(), 2);
    const io::Result r = io::simulate_scenario(s, cs);
    CHECK(r.status == io::ResultStatus::simulated);
    CHECK(r.scenario == "unit/base2d");
    REQUIRE(r.simulation);
    CHECK_FALSE(r.simulation->violation);
    CHECK(r.simulation->goal_reached);
    REQUIRE(r.trajectory.size() == 101);
    CHECK(r.trajectory.back().t == Approx(10.0));
    CHECK(r.trajectory.back().state[0] == Approx(10.0));
    CHECK(r.path_length == Approx(10.0));
    CHECK(r.cost == r.path_length);
    CHECK(r.controls[1].t == 5.0);
    const auto direct = sbmpc::simulate(sbmpc::models::Kinematic2D{}, r.integrator, 0.1, Eigen::Vector3d(0, 0, 0),
                                        io::to_segments<2>(cs.controls));
    REQUIRE(direct.size() == r.trajectory.size());
    for (std::size_t i = 0; i < direct.size(); ++i) {
      CHECK(direct[i].t == r.trajectory[i].t);
      CHECK(Eigen::VectorXd(direct[i].state) == r.trajectory[i].state);
    }
  }
}

TEST_CASE("simulate: first violation and goal_reached", "[io][simulate]") {
  const auto run = [](const json& scenario, const json& controls) {
    return io::simulate_scenario(parse(scenario), io::parse_controls(controls.dump(), 2));
  };
  const json straight = controls_doc({{10.0, {1.0, 0.0}}});

  SECTION("obstacle: first segment that touches a circle") {
    json j = straight2d();
    j["obstacles"] = {{{"type", "sphere"}, {"center", {5.05, 0.0}}, {"radius", 1.0}}};
    const io::Result r = run(j, straight);
    REQUIRE(r.simulation->violation);
    CHECK(r.simulation->violation->kind == io::ViolationKind::obstacle);
    CHECK(r.simulation->violation->t == Approx(4.1));
    CHECK_FALSE(r.simulation->goal_reached);
    CHECK(r.trajectory.size() == 101);  // the whole trajectory is still reported
  }
  SECTION("obstacle: the vehicle radius counts") {
    json j = straight2d();
    j["obstacles"] = {{{"type", "sphere"}, {"center", {5.05, 1.3}}, {"radius", 1.0}}};
    CHECK_FALSE(run(j, straight).simulation->violation);
    j["vehicle"]["radius"] = 0.5;
    const io::Result r = run(j, straight);
    REQUIRE(r.simulation->violation);
    CHECK(r.simulation->violation->kind == io::ViolationKind::obstacle);
  }
  SECTION("state bounds: goal passed before leaving the bounds") {
    json j = straight2d();
    j["state_bounds"]["max"][0] = 3.05;
    j["goal"]["position"] = {2.0, 0.0};
    const io::Result r = run(j, straight);
    REQUIRE(r.simulation->violation);
    CHECK(r.simulation->violation->kind == io::ViolationKind::state_bounds);
    CHECK(r.simulation->violation->t == Approx(3.1));
    CHECK(r.simulation->goal_reached);
  }
  SECTION("state bounds: goal only after the violation does not count") {
    json j = straight2d();
    j["state_bounds"]["max"][0] = 3.05;
    // The goal ball reaches into the bounds' box (x <= 3.05) but the run enters it only at
    // x = 3.1 (distance 0.4 <= 0.46), the state that leaves the bounds.
    j["goal"]["position"] = {3.5, 0.0};
    j["goal"]["radius"] = 0.46;
    CHECK_FALSE(run(j, straight).simulation->goal_reached);
  }
  SECTION("input bounds: at the offending control's start time") {
    json j = straight2d();
    j["goal"]["position"] = {1.0, 0.0};
    j["goal"]["radius"] = 0.05;
    const io::Result r = run(j, controls_doc({{1.0, {1.0, 0.0}}, {1.0, {3.0, 0.0}}}));
    REQUIRE(r.simulation->violation);
    CHECK(r.simulation->violation->kind == io::ViolationKind::input_bounds);
    CHECK(r.simulation->violation->t == 1.0);
    CHECK(r.simulation->goal_reached);  // the state at t = 1 was reached with admissible inputs
    const io::Result r2 = run(j, controls_doc({{1.0, {1.0, 0.5}}}));
    REQUIRE(r2.simulation->violation);
    CHECK(r2.simulation->violation->kind == io::ViolationKind::input_bounds);
    CHECK(r2.simulation->violation->t == 0.0);
  }
  SECTION("empty control sequence: only the start") {
    json j = straight2d();
    j["goal"]["position"] = {0.2, 0.0};
    const io::Result r = run(j, controls_doc({}));
    CHECK(r.trajectory.size() == 1);
    CHECK_FALSE(r.simulation->violation);
    CHECK(r.simulation->goal_reached);
  }
}

TEST_CASE("plan: unbounded input bounds cannot be sampled", "[io][plan][reject]") {
  json j = base2d();
  j["input_bounds"]["min"][0] = nullptr;
  const io::Scenario s = parse(j);  // fine for simulation
  CHECK_THROWS_WITH(io::plan_scenario(s), StartsWith("input_bounds.min[0]: must be finite"));
}

TEST_CASE("plan: a shipped Table 4.3 scenario, replayed by simulate", "[io][plan]") {
  const io::Scenario s = budgeted("table-4.3", "000");  // budgets in expansions, not seconds
  const io::Result r = io::plan_scenario(s);
  CHECK(r.model == "kinematic2d");
  CHECK(r.scenario == s.name());
  CHECK(r.expansions > 0);
  REQUIRE(r.status == io::ResultStatus::success);
  REQUIRE(!r.controls.empty());
  CHECK(r.path_length > 28.28);  // at least the straight-line distance minus the goal radius
  // The written result replays to the same trajectory with no violation.
  const io::ControlSequence cs = io::parse_controls(io::result_to_json(r), 2);
  const io::Result sim = io::simulate_scenario(s, cs);
  REQUIRE(sim.trajectory.size() == r.trajectory.size());
  for (std::size_t i = 0; i < r.trajectory.size(); ++i) CHECK(sim.trajectory[i].state == r.trajectory[i].state);
  CHECK_FALSE(sim.simulation->violation);
  CHECK(sim.simulation->goal_reached);
  CHECK(sim.path_length == Approx(r.path_length).epsilon(1e-12));
}

TEST_CASE("plan: a scenario's world is built once and planning builds no FCL geometry", "[io][plan][fcl]") {
  // Spheres (sec. 4.2.4), a box and a polygon (cli/open_water) and terrain: the
  // parser builds the World once and planning uses its fast path only, so no
  // FCL object is made (World::fcl_objects_built()).
  const fs::path data(SBMPC_DATA_DIR);
  for (const fs::path& file : {data / "scenarios/sec-4.2.4/000.json", data / "scenarios/terrain/cliff_terrain.json",
                              data / "cli/open_water.json"}) {
    INFO(file);
    io::Scenario s = io::load_scenario(file);
    if (s.model() == Kinematic2D::name) {  // add a non-convex polygon (ear clipping is FCL's only)
      auto typed = s.as<Kinematic2D>();
      typed.info.obstacles.push_back(sbmpc::collision::Polygon{
          {{30.0, 30.0}, {34.0, 30.0}, {34.0, 34.0}, {32.0, 31.0}, {30.0, 34.0}}, 0.0, 0.0});
      s = io::make_scenario(std::move(typed));
    }
    std::visit([](auto& t) { t.settings.max_expansions = 300; }, s.variant());  // budget in expansions
    CHECK(s.world().size() == s.info().obstacles.size());
    const io::Result r = io::plan_scenario(s);
    CHECK(r.expansions > 0);
    CHECK(s.world().fcl_objects_built() == 0);
    // The reference path builds them on its first query (the counter is live).
    (void)s.world().point_free_fcl(Eigen::Vector3d(-100.0, -100.0, -100.0));
    CHECK(s.world().fcl_objects_built() > 0);
  }
}
