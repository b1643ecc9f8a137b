// SBMPC planning with the NPS AUV II models (section 4.3): a few public
// sec-4.3.1 scenario files per model planned and independently verified
// (exact replay, bounds, FCL collision checks, goal, cost == path length), the
// scenario bound through io::load_scenario + as<M>(), the input-sampling choice
// (pinned inputs through degenerate bounds), the position-only grid mapping.
// Budgets are expansions, never seconds.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>
#include <string>
#include <type_traits>
#include <vector>

namespace {

using sbmpc::Vec;
namespace io = sbmpc::io;
namespace col = sbmpc::collision;
using Decoupled = sbmpc::models::NpsAuv2Decoupled;
using Full = sbmpc::models::NpsAuv2Full;

std::filesystem::path scenario_file(const char* dir, int k) {
  char name[16];
  std::snprintf(name, sizeof name, "%03d.json", k);
  return std::filesystem::path(SBMPC_DATA_DIR) / "scenarios" / dir / name;
}

/// The typed binding of a public file (io::load_scenario + as<M>()), with a budget
/// in expansions instead of seconds.
template <class M>
io::TypedScenario<M> load_typed(const char* dir, int k) {
  io::TypedScenario<M> t = io::load_scenario(scenario_file(dir, k)).template as<M>();
  t.settings.time_limit = 0.0;        // no wall clock in tests
  t.settings.max_expansions = 20000;  // budget in expansions
  return t;
}

/// The independent checks every returned plan must pass.
template <class M, class Problem>
void require_valid_plan(const M& model, const col::World& world, const Problem& pr, const sbmpc::Settings<12>& s,
                        const sbmpc::Plan<12, 5>& plan) {
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  REQUIRE_FALSE(plan.controls.empty());
  CHECK(plan.cost == Approx(plan.path_length).epsilon(1e-9));  // the distance cost
  const auto replay = sbmpc::simulate(model, s.integrator, s.integration_step, pr.start, plan.controls);
  REQUIRE(replay.size() == plan.trajectory.size());
  double t = 0.0;
  for (const auto& c : plan.controls) {
    CHECK(c.t == Approx(t));
    CHECK(c.duration <= s.control_period + 1e-12);
    CHECK(sbmpc::sampling_bounds(model, pr.input_bounds).contains(c.input));  // pinned inputs at their pins
    t += c.duration;
  }
  bool exact = true, in_bounds = true, guard = true, free = true;
  for (std::size_t i = 0; i < replay.size(); ++i) {
    exact = exact && replay[i].state == plan.trajectory[i].state;  // bit for bit
    in_bounds = in_bounds && pr.state_bounds.contains(replay[i].state);
    if constexpr (sbmpc::GuardedModel<M>) guard = guard && model.valid(replay[i].state);
    if (i > 0)
      free = free && world.segment_free_fcl(Vec<3>(model.position(replay[i - 1].state)),
                                            Vec<3>(model.position(replay[i].state)));
  }
  CHECK(exact);
  CHECK(in_bounds);
  CHECK(guard);
  CHECK(free);
  CHECK(pr.goal.contains(model.position(replay.back().state)));
  // The goal is entered only at the last integration step.
  for (std::size_t i = 0; i + 1 < replay.size(); ++i) CHECK_FALSE(pr.goal.contains(model.position(replay[i].state)));
}

template <class M>
void plan_and_verify(const M& model, const char* dir, int k) {
  const auto sc = load_typed<M>(dir, k);
  (void)model;  // the scenario's own model (its model_parameters applied)
  const col::World& world = *sc.world;
  sbmpc::Sbmpo<M, col::World> planner(sc.model, world, sc.settings);
  const auto plan = planner.plan(sc.problem);
  INFO(dir << "/" << k << ": " << sbmpc::to_string(plan.status) << " after " << plan.expansions << " expansions");
  require_valid_plan(sc.model, world, sc.problem, sc.settings, plan);
  // The planner's own collision path agrees with FCL on the start.
  CHECK(world.point_free(Vec<3>(sc.model.position(sc.problem.start))));
  CHECK(world.point_free_fcl(Vec<3>(sc.model.position(sc.problem.start))));
}

}  // namespace

TEST_CASE("nps planning: grid resolution grids the position only", "[nps][planning]") {
  const Decoupled d;
  const Full f;
  for (const auto& g : {d.grid_resolution(0.5), f.grid_resolution(0.5)}) {
    for (int i = 0; i < 12; ++i) CHECK(g[i] == (i >= 6 && i < 9 ? 0.5 : 0.0));
    CHECK(sbmpc::default_grid_resolution(d, 0.5) == g);
  }
}

TEST_CASE("nps planning: input sampling pins inputs through degenerate bounds", "[nps][planning]") {
  const Decoupled d;
  const Full f;
  const auto table = Full::table_4_6_input_bounds();
  // Defaults: full samples all five inputs, decoupled pins the bow planes at 0.
  for (int i = 0; i < 5; ++i) CHECK(f.input_sampling().sampled[static_cast<std::size_t>(i)]);
  const auto bd = d.sampling_bounds(table);
  CHECK(bd.min[2] == 0.0);
  CHECK(bd.max[2] == 0.0);
  CHECK(bd.min[3] == 0.0);
  CHECK(bd.max[3] == 0.0);
  for (int i : {0, 1, 4}) {
    CHECK(bd.min[i] == table.min[i]);
    CHECK(bd.max[i] == table.max[i]);
  }
  CHECK(f.sampling_bounds(table).min == table.min);
  CHECK(f.sampling_bounds(table).max == table.max);

  // The Halton samples of the sampled dimensions are the same with or without the pins.
  std::vector<Vec<5>> pinned(20), all(20);
  sbmpc::HaltonSampler<5>().generate(bd, pinned);
  sbmpc::HaltonSampler<5>().generate(table, all);
  for (std::size_t k = 0; k < 20; ++k) {
    CHECK(pinned[k][2] == 0.0);
    CHECK(pinned[k][3] == 0.0);
    for (int i : {0, 1, 4}) CHECK(pinned[k][i] == all[k][i]);
  }

  // A custom choice: rudder and propeller only, stern pinned at 5 deg.
  sbmpc::models::NpsInputSampling s;
  s.sampled = {true, false, false, false, true};
  s.pin[1] = 0.0872664626;
  Full g;
  g.set_input_sampling(s);
  const auto bg = g.sampling_bounds(table);
  CHECK(bg.min[1] == s.pin[1]);
  CHECK(bg.max[1] == s.pin[1]);
}

TEST_CASE("nps planning: decoupled model plans public sec-4.3.1 files", "[nps][planning][sec-4.3.1]") {
  const Decoupled model;
  for (int k : {0, 1, 2, 3}) {
    SECTION("file " + std::to_string(k)) { plan_and_verify(model, "sec-4.3.1-decoupled", k); }
  }
}

TEST_CASE("nps planning: full model plans public sec-4.3.1 files", "[nps][planning][sec-4.3.1]") {
  const Full model;
  for (int k : {0, 1, 2, 3}) {
    SECTION("file " + std::to_string(k)) { plan_and_verify(model, "sec-4.3.1-full", k); }
  }
}

TEST_CASE("nps planning: decoupled plans carry the pinned bow planes", "[nps][planning]") {
  const auto sc = load_typed<Decoupled>("sec-4.3.1-decoupled", 0);
  const auto& pr = sc.problem;  // raw input bounds: SBMPO applies the model's sampling choice itself
  REQUIRE(pr.input_bounds.min[2] < pr.input_bounds.max[2]);
  sbmpc::Sbmpo<Decoupled, col::World> planner(sc.model, *sc.world, sc.settings);
  const auto plan = planner.plan(pr);
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  for (const auto& c : plan.controls) {
    CHECK(c.input.size() == 5);
    CHECK(c.input[2] == 0.0);
    CHECK(c.input[3] == 0.0);
  }
}

TEST_CASE("nps planning: a start with no admissible 10-s control is no_path, not an error", "[nps][planning]") {
  // sec-4.3.1-decoupled/051: every sampled control from the start hits an obstacle
  // or leads into a dead end within a few expansions (the decoupled model turns
  // slowly at 1.5 m/s); the dissertation's search exhausts its graph.
  const auto sc = load_typed<Decoupled>("sec-4.3.1-decoupled", 51);
  auto s = sc.settings;
  s.max_refinements = 0;
  sbmpc::Sbmpo<Decoupled, col::World> planner(sc.model, *sc.world, s);
  const auto plan = planner.plan(sc.problem);
  CHECK(plan.status == sbmpc::PlanStatus::no_path);
  CHECK(plan.expansions < 100);
  CHECK(plan.controls.empty());
  // Refining (the default) adds samples until an admissible control appears: a plan
  // that replays exactly and passes the independent (FCL) checks.
  sbmpc::Sbmpo<Decoupled, col::World> refining(sc.model, *sc.world, sc.settings);
  const auto refined = refining.plan(sc.problem);
  CHECK(refined.refinements > 0);
  require_valid_plan(sc.model, *sc.world, sc.problem, sc.settings, refined);
}

namespace {

/// The "lower hill" of examples/06_sec_4_3_2_steep_hill.cpp: six spheres of radius
/// 5 m on x = 12 m, y = -2.5 + 6 i, tops at z = -15 m; start at rest at
/// (-4, 17, -18) heading at the goal (19, 7, -14), r = 2 m; x, y in [-5, 30] m.
col::World lower_hill_world() {
  col::World w(3);
  for (int i = 0; i < 6; ++i) w.add(col::Sphere{Eigen::Vector3d(12.0, -2.5 + 6.0 * i, -20.0), 5.0});
  return w;
}

template <class M>
typename sbmpc::Sbmpo<M, col::World>::Problem hill_problem(const M& model) {
  typename sbmpc::Sbmpo<M, col::World>::Problem pr;
  pr.start = Vec<12>::Zero();
  pr.start.template segment<3>(6) = Vec<3>(-4.0, 17.0, -18.0);
  pr.start[11] = std::atan2(7.0 - 17.0, 19.0 + 4.0);
  pr.goal = {Vec<3>(19.0, 7.0, -14.0), 2.0};
  pr.state_bounds = Full::table_4_6_state_bounds();
  pr.state_bounds.min[6] = pr.state_bounds.min[7] = -5.0;
  pr.state_bounds.max[6] = pr.state_bounds.max[7] = 30.0;
  pr.input_bounds = model.sampling_bounds(model.default_input_bounds());
  return pr;
}

sbmpc::Settings<12> table_4_7(int branching = 20) {
  sbmpc::Settings<12> s;
  s.branching = branching;
  s.grid_resolution = Full{}.grid_resolution(0.5);
  s.integration_step = 0.5;
  s.control_period = 10.0;
  s.g_weight = 1.0;
  s.h_weight = 1.2;
  s.max_expansions = 50000;
  s.time_limit = 0.0;
  return s;
}

}  // namespace

TEST_CASE("nps planning: steep hill (sec. 4.3.2, lower hill) reproduces the three outcomes",
          "[nps][planning][sec-4.3.2]") {
  const Decoupled decoupled;
  const Full full;
  const col::World world = lower_hill_world();
  const auto s = table_4_7();

  // (1) The decoupled model finds a path over the hill.
  const auto pd = hill_problem(decoupled);
  sbmpc::Sbmpo<Decoupled, col::World> dplanner(decoupled, world, s);
  const auto dplan = dplanner.plan(pd);
  require_valid_plan(decoupled, world, pd, s, dplan);

  // (2) The full model finds none: its sampled graph is exhausted (not a budget stop).
  const auto pf = hill_problem(full);
  sbmpc::Sbmpo<Full, col::World> fplanner(full, world, s);
  const auto fplan = fplanner.plan(pf);
  CHECK(fplan.status == sbmpc::PlanStatus::no_path);
  CHECK(fplan.expansions < s.max_expansions);

  // (3) The decoupled plan's controls on the full model do not clear the hill.
  const auto replay = sbmpc::simulate(full, s.integrator, s.integration_step, pf.start, dplan.controls);
  bool blocked = false, reached = false;
  for (std::size_t i = 1; i < replay.size() && !blocked && !reached; ++i) {
    const Vec<3> a = full.position(replay[i - 1].state), b = full.position(replay[i].state);
    blocked = !world.segment_free_fcl(a, b) || !pf.state_bounds.contains(replay[i].state);
    reached = pf.goal.contains(b);
  }
  CHECK(blocked);
  CHECK_FALSE(reached);

  // The full model's failure does not depend on the sample count (the hill's, not sampling's).
  for (int b : {40, 80}) {
    const auto sb = table_4_7(b);
    sbmpc::Sbmpo<Full, col::World> p(full, world, sb);
    CHECK(p.plan(pf).status == sbmpc::PlanStatus::no_path);
  }
}

TEST_CASE("nps planning: cliff (sec. 4.3.3) is out of reach of both dynamic models from rest",
          "[nps][planning][sec-4.3.3]") {
  // The wall of examples/07_sec_4_3_3_cliff.cpp: 13 x 3 spheres of radius 2.6 m at x = 16 m.
  col::World world(3);
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 13; ++c)
      world.add(col::Sphere{Eigen::Vector3d(16.0, -5.0 + c * 35.0 / 12.0, -18.0 + 4.0 * row), 2.6});
  const auto s = table_4_7();
  auto problem = [](const auto& model) {
    typename sbmpc::Sbmpo<std::decay_t<decltype(model)>, col::World>::Problem pr;
    pr.start = Vec<12>::Zero();
    pr.start.template segment<3>(6) = Vec<3>(-4.0, 7.0, -17.0);
    pr.goal = {Vec<3>(25.0, 14.0, -5.0), 2.0};
    pr.state_bounds = Full::table_4_6_state_bounds();
    pr.state_bounds.min[6] = pr.state_bounds.min[7] = -5.0;
    pr.state_bounds.max[6] = pr.state_bounds.max[7] = 30.0;
    pr.input_bounds = model.sampling_bounds(model.default_input_bounds());
    return pr;
  };
  const Decoupled decoupled;
  const Full full;
  sbmpc::Sbmpo<Decoupled, col::World> dp(decoupled, world, s);
  sbmpc::Sbmpo<Full, col::World> fp(full, world, s);
  const auto d = dp.plan(problem(decoupled));
  const auto f = fp.plan(problem(full));
  CHECK(d.status == sbmpc::PlanStatus::no_path);
  CHECK(f.status == sbmpc::PlanStatus::no_path);
  CHECK(d.expansions < s.max_expansions);
  CHECK(f.expansions < s.max_expansions);
}
