// SBMPO search (Algorithms 2 and 3): optimality against Dijkstra on the same explicit
// graph, executable plans (re-integration), one node per grid cell, incremental
// replanning equal to from-scratch search, limits, and no allocation per expansion.
#include "brute_force_balls.hpp"
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/kinematic2d.hpp>

#include <catch2/catch.hpp>

#include <map>
#include <queue>
#include <random>
#include <vector>

namespace sbmpc_test {
long allocation_count();  // alloc_counter.cpp
}

using sbmpc::Vec;

namespace {

/// A discrete lattice model: each step moves to the integer lattice point nearest
/// x + 1.5 u dt, so every state is an exact lattice point and the graph SBMPO
/// explores is the explicit graph "lattice points + sampled moves", which
/// Dijkstra can enumerate independently.
struct LatticeModel {
  static constexpr int state_dim = 2;
  static constexpr int input_dim = 2;
  static constexpr int position_dim = 2;
  [[nodiscard]] Vec<2> derivative(const Vec<2>& /*x*/, const Vec<2>& u) const { return u; }
  [[nodiscard]] Vec<2> step(const Vec<2>& x, const Vec<2>& u, double dt) const {
    return Vec<2>(x[0] + std::round(1.5 * u[0] * dt), x[1] + std::round(1.5 * u[1] * dt));
  }
  [[nodiscard]] Vec<2> position(const Vec<2>& x) const { return x; }
  [[nodiscard]] sbmpc::Bounds<2> default_state_bounds() const { return {Vec<2>(0, 0), Vec<2>(30, 30)}; }
  [[nodiscard]] sbmpc::Bounds<2> default_input_bounds() const { return {Vec<2>(-1, -1), Vec<2>(1, 1)}; }
};
static_assert(sbmpc::DiscreteStepModel<LatticeModel>);

using Circles = BruteForceBalls<2>;

/// Dijkstra over the explicit lattice graph with the same edge semantics as
/// Algorithm 3 (bounds and swept-segment checks per step, early stop in the goal).
template <class Cost = sbmpc::DistanceCost>
double dijkstra(const LatticeModel& m, const Circles& world, const std::vector<Vec<2>>& samples, const Vec<2>& start,
                const sbmpc::Goal<2>& goal, int steps, const sbmpc::Bounds<2>& bounds, const Cost& cost = {}) {
  using P = std::pair<long, long>;
  std::map<P, double> dist;
  using Q = std::pair<double, P>;
  std::priority_queue<Q, std::vector<Q>, std::greater<>> q;
  auto key = [](const Vec<2>& x) { return P{std::lround(x[0]), std::lround(x[1])}; };
  if (goal.contains(start)) return 0.0;
  dist[key(start)] = 0.0;
  q.push({0.0, key(start)});
  while (!q.empty()) {
    const auto [d, k] = q.top();
    q.pop();
    if (k.first == (1L << 40)) return d;
    if (d > dist[k]) continue;
    for (const auto& u : samples) {
      Vec<2> x(static_cast<double>(k.first), static_cast<double>(k.second));
      double c = 0.0;
      bool ok = true, in_goal = false;
      for (int s = 0; s < steps; ++s) {
        const Vec<2> xn = m.step(x, u, 1.0);
        if (!bounds.contains(xn) || !world.segment_free(x, xn)) {
          ok = false;
          break;
        }
        c += cost.step_cost(m, x, xn, u, 1.0);
        x = xn;
        if (goal.contains(xn)) {
          in_goal = true;
          break;
        }
      }
      if (!ok) continue;
      if (in_goal) {
        // goal edges end the path: push a sentinel
        const P gk{1L << 40, 0};
        if (!dist.count(gk) || d + c < dist[gk]) {
          dist[gk] = d + c;
          q.push({d + c, gk});
        }
        continue;
      }
      const P nk = key(x);
      if (!dist.count(nk) || d + c < dist[nk]) {
        dist[nk] = d + c;
        q.push({d + c, nk});
      }
    }
  }
  return sbmpc::infinity;
}

Circles random_circles(std::mt19937& rng, int n, double lo, double hi, double rmin, double rmax) {
  std::uniform_real_distribution<double> c(lo, hi), r(rmin, rmax);
  Circles w;
  for (int i = 0; i < n; ++i) w.balls.push_back({Vec<2>(c(rng), c(rng)), r(rng)});
  return w;
}

sbmpc::Settings<2> lattice_settings(int branching, int steps) {
  sbmpc::Settings<2> s;
  s.branching = branching;
  s.grid_resolution = Vec<2>::Constant(1.0);
  s.integration_step = 1.0;
  s.control_period = steps;
  s.g_weight = 1.0;
  s.h_weight = 1.0;
  return s;
}

/// Checks every property a returned plan must have; returns nothing, REQUIREs inside.
template <class M, class W>
void check_plan_executable(const M& model, const W& world, const sbmpc::Plan<M::state_dim, M::input_dim>& plan,
                           const typename sbmpc::Sbmpo<M, W>::Problem& problem, const sbmpc::Settings<M::state_dim>& s) {
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  const auto replay = sbmpc::simulate(model, s.integrator, s.integration_step, problem.start, plan.controls);
  REQUIRE(replay.size() == plan.trajectory.size());
  double len = 0.0;
  for (std::size_t i = 0; i < replay.size(); ++i) {
    REQUIRE(replay[i].state == plan.trajectory[i].state);  // bit-exact replay
    REQUIRE(replay[i].t == Approx(plan.trajectory[i].t));
    REQUIRE(problem.state_bounds.contains(replay[i].state));
    if (i > 0) {
      const auto a = model.position(replay[i - 1].state), b = model.position(replay[i].state);
      REQUIRE(world.segment_free(a, b));
      len += (b - a).norm();
    }
  }
  REQUIRE(problem.goal.contains(model.position(replay.back().state)));
  for (std::size_t i = 0; i + 1 < replay.size(); ++i)  // the goal is first entered at the end
    REQUIRE_FALSE(problem.goal.contains(model.position(replay[i].state)));
  CHECK(plan.path_length == Approx(len).epsilon(1e-12));
  double t = 0.0;
  for (const auto& c : plan.controls) {
    REQUIRE(problem.input_bounds.contains(c.input));
    REQUIRE(c.t == Approx(t));
    REQUIRE(c.duration <= s.control_period + 1e-12);
    t += c.duration;
  }
}

template <class Planner, class M>
void check_one_node_per_cell(const Planner& p, const M& /*model*/) {
  for (std::size_t i = 0; i < p.node_count(); ++i) {
    REQUIRE(p.node_at(p.node_state(i)) == i);  // node i owns its cell
  }
  REQUIRE(p.cell_count() == p.node_count());
}

}  // namespace

TEST_CASE("SBMPO cost equals Dijkstra's on the same explicit graph", "[search][oracle]") {
  const LatticeModel m;
  const int steps = GENERATE(1, 3);
  const double h_weight = GENERATE(0.0, 1.0);
  for (unsigned seed = 1; seed <= 25; ++seed) {
    INFO("seed " << seed << " steps " << steps << " h_weight " << h_weight);
    std::mt19937 rng(seed);
    const Circles world = random_circles(rng, 12, 3.0, 27.0, 0.5, 2.5);
    auto s = lattice_settings(12, steps);
    s.h_weight = h_weight;
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, world, s);
    sbmpc::Sbmpo<LatticeModel, Circles>::Problem pr;
    std::uniform_int_distribution<int> c(0, 30);
    pr.start = Vec<2>(c(rng), 0);
    pr.goal = {Vec<2>(c(rng), 30), 1.0};
    if (!world.point_free(pr.start)) continue;
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    const auto plan = planner.plan(pr);
    const double oracle = dijkstra(m, world, planner.samples(), pr.start, pr.goal, steps, pr.state_bounds);
    if (std::isinf(oracle)) {
      CHECK(plan.status == sbmpc::PlanStatus::no_path);
      continue;
    }
    REQUIRE(plan.status == sbmpc::PlanStatus::success);
    CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
    check_plan_executable(m, world, plan, pr, s);
    check_one_node_per_cell(planner, m);
  }
}

TEST_CASE("time and control-effort costs are optimal against Dijkstra", "[search][oracle][cost]") {
  const LatticeModel m;
  for (unsigned seed = 1; seed <= 15; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    const Circles world = random_circles(rng, 10, 3.0, 27.0, 0.5, 2.5);
    const auto s = lattice_settings(12, 2);
    sbmpc::Sbmpo<LatticeModel, Circles>::Problem pr;
    pr.start = Vec<2>(3, 0);
    pr.goal = {Vec<2>(24, 29), 1.0};
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    {  // minimum time; the vehicle moves at most 1.5 sqrt(2) per unit time
      const sbmpc::TimeHeuristic h{1.5 * std::sqrt(2.0)};
      sbmpc::Sbmpo<LatticeModel, Circles, sbmpc::TimeCost, sbmpc::TimeHeuristic> planner(m, world, s, {}, h);
      const auto plan = planner.plan(pr);
      const double oracle = dijkstra(m, world, planner.samples(), pr.start, pr.goal, 2, pr.state_bounds,
                                     sbmpc::TimeCost{});
      REQUIRE(std::isfinite(oracle));
      REQUIRE(plan.status == sbmpc::PlanStatus::success);
      CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
      double duration = 0.0;
      for (const auto& c : plan.controls) duration += c.duration;
      CHECK(duration == Approx(plan.cost));  // time cost = plan duration
    }
    {  // control effort with input weights
      const sbmpc::ControlEffortCost<2> cost{Vec<2>(1.0, 3.0)};
      sbmpc::Sbmpo<LatticeModel, Circles, sbmpc::ControlEffortCost<2>, sbmpc::ZeroHeuristic> planner(m, world, s, cost);
      const auto plan = planner.plan(pr);
      const double oracle = dijkstra(m, world, planner.samples(), pr.start, pr.goal, 2, pr.state_bounds, cost);
      REQUIRE(plan.status == sbmpc::PlanStatus::success);
      CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
      double effort = 0.0;
      for (const auto& c : plan.controls) effort += (c.input[0] * c.input[0] + 3.0 * c.input[1] * c.input[1]) * c.duration;
      CHECK(effort == Approx(plan.cost).epsilon(1e-12));
    }
  }
}

TEST_CASE("2-D kinematic plans replay exactly, stay in bounds and avoid obstacles", "[search][replay]") {
  const sbmpc::models::Kinematic2D m;
  const auto integrator = GENERATE(sbmpc::Integrator::euler, sbmpc::Integrator::rk4);
  int solved = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    const Circles world = random_circles(rng, 30, 1.0, 19.0, 0.5, 1.5);
    sbmpc::Settings<3> s;  // Table 4.2
    s.integrator = integrator;
    s.max_expansions = 20000;
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> planner(m, world, s);
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles>::Problem pr;
    pr.start = Vec<3>(0, 0, std::uniform_real_distribution<double>(0, 1.5)(rng));
    pr.goal = {Vec<2>(20, 20), 0.5};
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    const auto plan = planner.plan(pr);
    UNSCOPED_INFO("seed " << seed << ": " << sbmpc::to_string(plan.status) << " after " << plan.expansions);
    if (plan.status != sbmpc::PlanStatus::success) continue;
    ++solved;
    check_plan_executable(m, world, plan, pr, s);
    check_one_node_per_cell(planner, m);
    CHECK(plan.cost == Approx(plan.path_length).epsilon(1e-9));  // distance cost
  }
  CHECK(solved >= 27);
}

TEST_CASE("the last control is shortened to the step that enters the goal", "[search][goal]") {
  const sbmpc::models::Kinematic2D m;
  const sbmpc::FreeSpace world;
  sbmpc::Settings<3> s;
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, sbmpc::FreeSpace> planner(m, world, s);
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, sbmpc::FreeSpace>::Problem pr;
  pr.start = Vec<3>(0, 0, 0);
  pr.goal = {Vec<2>(3.3, 0.0), 0.05};
  pr.state_bounds = m.default_state_bounds();
  pr.input_bounds = m.default_input_bounds();
  const auto plan = planner.plan(pr);
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  check_plan_executable(m, world, plan, pr, s);
  bool shortened = false;
  for (const auto& c : plan.controls) shortened |= c.duration < s.control_period - 1e-9;
  CHECK(shortened);
}

TEST_CASE("start inside the goal region gives the empty plan", "[search][goal]") {
  const sbmpc::models::Kinematic2D m;
  const sbmpc::FreeSpace world;
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, sbmpc::FreeSpace> planner(m, world, sbmpc::Settings<3>{});
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, sbmpc::FreeSpace>::Problem pr;
  pr.start = Vec<3>(1, 1, 0);
  pr.goal = {Vec<2>(1.2, 1.0), 0.5};
  pr.state_bounds = m.default_state_bounds();
  pr.input_bounds = m.default_input_bounds();
  const auto plan = planner.plan(pr);
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  CHECK(plan.controls.empty());
  CHECK(plan.trajectory.size() == 1);
  CHECK(plan.cost == 0.0);
}

TEST_CASE("limits and exhaustion give limit_reached and no_path", "[search][status]") {
  const LatticeModel m;
  Circles walled;  // a ring of circles enclosing the goal
  for (int i = 0; i < 64; ++i) {
    const double a = i * 2 * 3.14159265358979 / 64;
    walled.balls.push_back({Vec<2>(15 + 6 * std::cos(a), 15 + 6 * std::sin(a)), 0.9});
  }
  auto s = lattice_settings(12, 1);
  sbmpc::Sbmpo<LatticeModel, Circles>::Problem pr;
  pr.start = Vec<2>(2, 2);
  pr.goal = {Vec<2>(15, 15), 1.0};
  pr.state_bounds = m.default_state_bounds();
  pr.input_bounds = m.default_input_bounds();
  {
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, walled, s);
    const auto plan = planner.plan(pr);
    CHECK(plan.status == sbmpc::PlanStatus::no_path);
    CHECK(plan.controls.empty());
    CHECK(plan.expansions > 100);
  }
  {
    s.time_limit = 1e-12;  // checked before the first expansion
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, walled, s);
    const auto plan = planner.plan(pr);
    CHECK(plan.status == sbmpc::PlanStatus::limit_reached);
    s.time_limit = 10.0;
  }
  {
    s.max_expansions = 5;
    const Circles open_world;
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, open_world, s);
    const auto plan = planner.plan(pr);
    CHECK(plan.status == sbmpc::PlanStatus::limit_reached);
    CHECK(plan.expansions == 5);
  }
}

TEST_CASE("bad settings are rejected naming the field", "[search][settings]") {
  const sbmpc::models::Kinematic2D m;
  const sbmpc::FreeSpace w;
  using Planner = sbmpc::Sbmpo<sbmpc::models::Kinematic2D, sbmpc::FreeSpace>;
  sbmpc::Settings<3> s;
  s.branching = 0;
  CHECK_THROWS_WITH(Planner(m, w, s), Catch::Contains("branching"));
  s = {};
  s.integration_step = -1;
  CHECK_THROWS_WITH(Planner(m, w, s), Catch::Contains("integration_step"));
  s = {};
  s.control_period = 0.25;
  s.integration_step = 0.1;
  CHECK_THROWS_WITH(Planner(m, w, s), Catch::Contains("control_period"));
}

TEST_CASE("incremental replanning equals a from-scratch search", "[search][incremental]") {
  const LatticeModel m;
  std::size_t incremental_expansions = 0, scratch_expansions = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    Circles world = random_circles(rng, 8, 3.0, 27.0, 0.5, 2.0);
    const auto s = lattice_settings(12, 2);
    sbmpc::Sbmpo<LatticeModel, Circles>::Problem pr;
    pr.start = Vec<2>(5, 0);
    pr.goal = {Vec<2>(25, 30), 1.0};
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    sbmpc::Sbmpo<LatticeModel, Circles> incremental(m, world, s);
    auto plan = incremental.plan(pr);
    std::uniform_real_distribution<double> c(3.0, 27.0), r(1.0, 3.0);
    for (int change = 0; change < 6; ++change) {
      Eigen::AlignedBox<double, 2> region;
      if (change % 3 == 2 && !world.balls.empty()) {  // remove an obstacle
        const auto k = static_cast<std::size_t>(rng() % world.balls.size());
        const auto old = world.balls[k];
        world.balls.erase(world.balls.begin() + static_cast<long>(k));
        region = {old.c.array() - old.r, old.c.array() + old.r};
      } else {  // add an obstacle, preferably on the current path
        Vec<2> centre(c(rng), c(rng));
        if (plan.status == sbmpc::PlanStatus::success && plan.trajectory.size() > 4)
          centre = plan.trajectory[plan.trajectory.size() / 2].state;
        const double rad = r(rng);
        if ((centre - pr.start).norm() <= rad + 0.5) continue;
        world.balls.push_back({centre, rad});
        region = {centre.array() - rad, centre.array() + rad};
      }
      incremental.on_world_changed(region, 6.0);  // edges span <= 2 steps of <= sqrt(2)
      plan = incremental.replan();
      sbmpc::Sbmpo<LatticeModel, Circles> scratch(m, world, s);
      const auto fresh = scratch.plan(pr);
      const double oracle = dijkstra(m, world, scratch.samples(), pr.start, pr.goal, 2, pr.state_bounds);
      INFO("change " << change);
      REQUIRE(plan.status == fresh.status);
      if (fresh.status == sbmpc::PlanStatus::success) {
        CHECK(plan.cost == Approx(fresh.cost).epsilon(1e-12));
        CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
        check_plan_executable(m, world, plan, pr, s);
        incremental_expansions += plan.expansions;
        scratch_expansions += fresh.expansions;
      }
      check_one_node_per_cell(incremental, m);
    }
  }
  INFO("expansions: incremental " << incremental_expansions << ", from scratch " << scratch_expansions);
  CHECK(incremental_expansions < scratch_expansions);  // the search is reused
}

TEST_CASE("incremental replanning keeps 2-D kinematic plans executable", "[search][incremental]") {
  const sbmpc::models::Kinematic2D m;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    Circles world = random_circles(rng, 20, 1.0, 19.0, 0.5, 1.2);
    sbmpc::Settings<3> s;
    s.max_expansions = 20000;
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> planner(m, world, s);
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles>::Problem pr;
    pr.start = Vec<3>(0, 0, 0.7);
    pr.goal = {Vec<2>(20, 20), 0.5};
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    auto plan = planner.plan(pr);
    if (plan.status != sbmpc::PlanStatus::success) continue;
    const Vec<3> mid = plan.trajectory[plan.trajectory.size() / 2].state;
    world.balls.push_back({mid.head<2>(), 0.8});
    planner.on_world_changed({mid.head<2>().array() - 0.8, mid.head<2>().array() + 0.8}, 2.5);
    plan = planner.replan();
    if (plan.status == sbmpc::PlanStatus::success) check_plan_executable(m, world, plan, pr, s);
  }
}

TEST_CASE("a warm plan() allocates nothing per expansion", "[search][alloc]") {
  const sbmpc::models::Kinematic2D m;
  std::mt19937 rng(3);
  const Circles world = random_circles(rng, 30, 1.0, 19.0, 0.5, 1.5);
  sbmpc::Settings<3> s;
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> planner(m, world, s);
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles>::Problem pr;
  pr.start = Vec<3>(0, 0, 0);
  pr.goal = {Vec<2>(20, 20), 0.5};
  pr.state_bounds = m.default_state_bounds();
  pr.input_bounds = m.default_input_bounds();
  (void)planner.plan(pr);  // warm-up sizes the workspace
  const long before = sbmpc_test::allocation_count();
  const auto plan = planner.plan(pr);
  const long during = sbmpc_test::allocation_count() - before;
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  INFO("expansions " << plan.expansions << ", allocations " << during);
  CHECK(plan.expansions > 20);
  CHECK(during <= 3);  // only the result's path, controls and trajectory vectors
}
