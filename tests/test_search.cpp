// SBMPO search (Algorithms 2 and 3): optimality against Dijkstra on the same explicit
// graph, executable plans (re-integration), one node per grid cell, incremental
// replanning equal to from-scratch search, limits, and no allocation per expansion.
#include "brute_force_balls.hpp"
#include "same_plan.hpp"
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/kinematic2d.hpp>
#include <sbmpc/models/kinematic3d.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <queue>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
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

/// A closed ring of 64 circles (radius 0.9) of radius 6 around (15, 15), the lattice goal
/// of the exhaustion tests: no path gets in.
Circles ring_around_goal() {
  Circles walled;
  for (int i = 0; i < 64; ++i) {
    const double a = i * 2 * std::numbers::pi / 64;
    walled.balls.push_back({Vec<2>(15 + 6 * std::cos(a), 15 + 6 * std::sin(a)), 0.9});
  }
  return walled;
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
  s.max_refinements = 0;  // the graph of the first `branching` samples (the refinement tests set it)
  return s;
}

/// A random lattice query: start on the bottom row, goal (radius 1) on the top row.
sbmpc::Problem<LatticeModel> random_lattice_problem(std::mt19937& rng, const LatticeModel& m) {
  std::uniform_int_distribution<int> c(0, 30);
  sbmpc::Problem<LatticeModel> pr;
  pr.start = Vec<2>(c(rng), 0);
  pr.goal = {Vec<2>(c(rng), 30), 1.0};
  pr.state_bounds = m.default_state_bounds();
  pr.input_bounds = m.default_input_bounds();
  return pr;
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
    const auto pr = random_lattice_problem(rng, m);
    if (!world.point_free(pr.start)) continue;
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

TEST_CASE("weighted search stays within the h_weight / g_weight bound", "[search][oracle][weighted]") {
  // f = g_weight g + h_weight h is weighted A* with heuristic weight
  // eps = h_weight / g_weight (Table 4.2: 0.8 g + h, eps = 1.25): the plan costs
  // at most eps times the cheapest path of the graph (Dijkstra), and with these
  // seeds it is sometimes strictly worse, so the search is not optimal.
  const LatticeModel m;
  const double g_weight = GENERATE(0.8, 0.5);
  const double eps = 1.0 / g_weight;
  int worse = 0, solved = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    INFO("seed " << seed << " g_weight " << g_weight);
    std::mt19937 rng(seed);
    const Circles world = random_circles(rng, 14, 3.0, 27.0, 0.5, 2.5);
    auto s = lattice_settings(12, 3);
    s.g_weight = g_weight;
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, world, s);
    const auto pr = random_lattice_problem(rng, m);
    if (!world.point_free(pr.start)) continue;
    const auto plan = planner.plan(pr);
    const double oracle = dijkstra(m, world, planner.samples(), pr.start, pr.goal, 3, pr.state_bounds);
    if (std::isinf(oracle)) continue;
    REQUIRE(plan.status == sbmpc::PlanStatus::success);
    ++solved;
    CHECK(plan.cost >= oracle * (1.0 - 1e-12));
    CHECK(plan.cost <= eps * oracle * (1.0 + 1e-12));
    if (plan.cost > oracle * (1.0 + 1e-9)) ++worse;
  }
  INFO("solved " << solved << ", strictly worse than Dijkstra " << worse);
  CHECK(solved >= 20);
  CHECK(worse > 0);  // the bound is not optimality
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

TEST_CASE("edges keep their sample and step count at validate()'s limits", "[search][memory]") {
  // An edge into the goal packs its sample index and step count into 25 bits
  // (Sbmpo::Edge); validate() allows at most max_steps_per_expansion = 10^7
  // samples x steps.
  // Both cases sit at that product: 1024 steps per edge (the step count needs
  // 11 bits) with 9765 samples, and 1 step with max_branching = 10^4 samples.
  const auto [steps_per_edge, branching] = GENERATE(std::pair{1024, 9765}, std::pair{1, 10000});
  INFO(steps_per_edge << " steps per edge, B = " << branching);
  const sbmpc::models::Kinematic2D m;
  const sbmpc::FreeSpace world;
  sbmpc::Settings<3> s;
  s.branching = branching;
  s.control_period = 1.0;
  s.integration_step = 1.0 / steps_per_edge;  // exact in binary
  REQUIRE(static_cast<double>(branching) * steps_per_edge <= sbmpc::max_steps_per_expansion);
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, sbmpc::FreeSpace> planner(m, world, s);
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, sbmpc::FreeSpace>::Problem pr;
  pr.start = Vec<3>(0, 0, 0);
  pr.goal = {Vec<2>(3.05, 0.4), 0.2};  // two controls away at 2 m/s (the last shortened if it can be)
  pr.state_bounds = m.default_state_bounds();
  pr.input_bounds = m.default_input_bounds();
  const auto plan = planner.plan(pr);
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  // Every out-edge re-integrates from its source with its decoded sample to its
  // stored step count, cost and target cell.
  CHECK(planner.check_invariants().empty());
  // The plan's controls, inputs and durations come from the decoded edges; the
  // node states and the cost come from the search. They must agree.
  REQUIRE(plan.controls.size() >= 2);
  REQUIRE(plan.node_states.size() == plan.controls.size() + 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < plan.controls.size(); ++i) {
    const auto& c = plan.controls[i];
    CHECK(std::find(planner.samples().begin(), planner.samples().end(), c.input) != planner.samples().end());
    const double steps = c.duration / s.integration_step;
    CHECK(steps == std::round(steps));
    k += static_cast<std::size_t>(std::lround(steps));
    REQUIRE(k < plan.trajectory.size());
    CHECK(plan.trajectory[k].state == plan.node_states[i + 1]);
  }
  CHECK(k + 1 == plan.trajectory.size());
  if (steps_per_edge > 1) CHECK(plan.controls.back().duration < s.control_period);
  CHECK(plan.cost == Approx(plan.path_length).epsilon(1e-9));  // distance cost, summed by the search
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
  const Circles walled = ring_around_goal();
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

TEST_CASE("re-rooted and repaired searches equal a fresh search and Dijkstra (receding horizon)",
          "[search][reroot]") {
  const LatticeModel m;
  std::size_t repaired_expansions = 0, fresh_expansions = 0, steps_checked = 0;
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
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, world, s);
    auto plan = planner.plan(pr);
    std::uniform_real_distribution<double> c(3.0, 27.0), r(0.5, 2.0);
    for (int step = 0; step < 8 && plan.status == sbmpc::PlanStatus::success && plan.controls.size() > 1; ++step) {
      INFO("step " << step);
      // Execute the first control exactly, re-root at the node it reaches.
      const Vec<2> next = plan.node_states[1];
      REQUIRE(planner.reroot(next, 0.0) >= 1);
      REQUIRE(planner.check_invariants().empty());
      pr.start = next;
      // Sense a new obstacle now and then (near the remaining path, never on the vehicle).
      if (step % 2 == 1) {
        Vec<2> centre(c(rng), c(rng));
        if (plan.trajectory.size() > 6) centre = plan.trajectory[plan.trajectory.size() / 2].state + Vec<2>(0.3, -0.2);
        const double rad = r(rng);
        if ((centre - next).norm() > rad + 0.5) {
          world.balls.push_back({centre, rad});
          (void)planner.on_obstacles_added({centre.array() - rad, centre.array() + rad});
        }
      }
      plan = planner.replan();
      REQUIRE(planner.check_invariants().empty());
      sbmpc::Sbmpo<LatticeModel, Circles> scratch(m, world, s);
      const auto fresh = scratch.plan(pr);
      const double oracle = dijkstra(m, world, scratch.samples(), pr.start, pr.goal, 2, pr.state_bounds);
      REQUIRE(plan.status == fresh.status);
      if (fresh.status != sbmpc::PlanStatus::success) break;
      CHECK(plan.cost == Approx(fresh.cost).epsilon(1e-12));
      CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
      check_plan_executable(m, world, plan, pr, s);
      repaired_expansions += plan.expansions;
      fresh_expansions += fresh.expansions;
      ++steps_checked;
    }
  }
  INFO("expansions: re-rooted " << repaired_expansions << ", fresh " << fresh_expansions);
  REQUIRE(steps_checked > 60);
  // The subtree is reused (1823 vs 5799 here; nodes reached through other first moves are re-explored
  // when their key is below the goal's: the root of a forward search moves).
  CHECK(2 * repaired_expansions < fresh_expansions);
}

TEST_CASE("a re-rooted 2-D kinematic search keeps plans bit-exact and its invariants", "[search][reroot]") {
  const sbmpc::models::Kinematic2D m;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    BruteForceBalls<2> world = random_circles(rng, 20, 2.0, 18.0, 0.5, 1.2);
    auto s = sbmpc::default_settings(m);
    s.g_weight = 1.0;
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, BruteForceBalls<2>>::Problem pr;
    pr.start = Vec<3>(0, 0, 0.7);
    pr.goal = {Vec<2>(19, 19), 0.5};
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, BruteForceBalls<2>> planner(m, world, s);
    auto plan = planner.plan(pr);
    for (int step = 0; step < 10 && plan.status == sbmpc::PlanStatus::success && plan.controls.size() > 1; ++step) {
      INFO("step " << step);
      const Vec<3> next = plan.node_states[1];
      // A state that is not a node's exact state cannot be re-rooted at.
      REQUIRE(planner.reroot(next + Vec<3>(1e-12, 0, 0), 0.0) == 0);
      REQUIRE(planner.reroot(next, 0.0) >= 1);
      pr.start = next;
      plan = planner.replan();
      REQUIRE(planner.check_invariants().empty());
      if (plan.status != sbmpc::PlanStatus::success) break;
      REQUIRE(plan.node_states.front() == next);
      check_plan_executable(m, world, plan, pr, s);  // bit-exact replay from the new root
    }
  }
}

TEST_CASE("incremental replanning keeps 2-D kinematic plans executable", "[search][incremental]") {
  const sbmpc::models::Kinematic2D m;
  int repaired = 0;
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
    check_plan_executable(m, world, plan, pr, s);  // every seed's first plan succeeds
    const Vec<3> mid = plan.trajectory[plan.trajectory.size() / 2].state;
    world.balls.push_back({mid.head<2>(), 0.8});
    planner.on_world_changed({mid.head<2>().array() - 0.8, mid.head<2>().array() + 0.8}, 2.5);
    plan = planner.replan();
    REQUIRE(planner.check_invariants() == "");
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> fresh_planner(m, world, s);
    const auto fresh = fresh_planner.plan(pr);
    INFO("repaired " << sbmpc::to_string(plan.status) << ", fresh " << sbmpc::to_string(fresh.status));
    if (fresh.status == sbmpc::PlanStatus::success) REQUIRE(plan.status == sbmpc::PlanStatus::success);
    if (plan.status == sbmpc::PlanStatus::success) {
      check_plan_executable(m, world, plan, pr, s);
      ++repaired;
    }
  }
  CHECK(repaired >= 9);
}

namespace {

/// Counters summed over a randomized incremental run.
struct IncrementalTally {
  std::size_t generations = 0, state_changes = 0, edges_removed = 0, dormant_woken = 0;
  int replans = 0, fresh_successes = 0, verified = 0, plain_compared = 0;
  int extra_budgets = 0;  ///< replan() calls continuing a repair stopped by max_expansions
  int diverged = 0;       ///< repairs finding no path where a fresh search (on a different graph) succeeds
  int undecided = 0;      ///< repairs still at the budget after the extra ones where a fresh search succeeds
  double worst_ratio = 0.0;  ///< repaired cost / fresh cost with g_weight == h_weight == 1
};

template <class Stats>
void tally(IncrementalTally& t, const Stats& now, const Stats& before = {}) {
  t.generations += now.generations - before.generations;
  t.state_changes += now.state_changes - before.state_changes;
  t.edges_removed += now.edges_removed - before.edges_removed;
  t.dormant_woken += now.dormant_woken - before.dormant_woken;
}

/// One seed: plan, then `steps` world changes (balls added onto the current path,
/// balls next to it removed), each applied with on_world_changed() + replan().
/// check_invariants() after every call; every repaired plan verified independently
/// (replay, bounds, guard, brute-force collision along every segment, goal); the
/// repaired plan succeeds wherever a fresh search on the same world succeeds.
template <class M>
void incremental_run(const M& m, const sbmpc::Settings<M::state_dim>& s, const sbmpc::Problem<M>& pr,
                     BruteForceBalls<M::position_dim> world, std::mt19937& rng, int steps, double reach,
                     IncrementalTally& t) {
  constexpr int P = M::position_dim;
  using W = BruteForceBalls<P>;
  using Planner = sbmpc::Sbmpo<M, W>;
  const bool plain = s.g_weight == 1.0 && s.h_weight == 1.0;
  Planner planner(m, world, s);
  auto plan = planner.plan(pr);
  REQUIRE(planner.check_invariants() == "");
  tally(t, planner.stats());
  const Vec<P> start = m.position(pr.start);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  bool undo = false;
  for (int step = 0; step < steps; ++step) {
    INFO("step " << step << ", " << world.balls.size() << " balls");
    Eigen::AlignedBox<double, P> region;
    bool added = false;
    if ((step % 3 == 2 || undo) && !world.balls.empty()) {
      // Remove the ball nearest to the current path (the one it detours around), or
      // the one just added when it left no path a fresh search finds.
      std::size_t k = undo ? world.balls.size() - 1 : static_cast<std::size_t>(rng() % world.balls.size());
      if (!undo && plan.status == sbmpc::PlanStatus::success) {
        double best = sbmpc::infinity;
        for (std::size_t b = 0; b < world.balls.size(); ++b)
          for (const auto& pt : plan.trajectory) {
            const double d = (m.position(pt.state) - world.balls[b].c).norm() - world.balls[b].r;
            if (d < best) best = d, k = b;
          }
      }
      const auto gone = world.balls[k];
      world.balls.erase(world.balls.begin() + static_cast<long>(k));
      region = {gone.c.array() - gone.r, gone.c.array() + gone.r};
      UNSCOPED_INFO("step " << step << ": removed a ball at " << gone.c.transpose());
    } else {
      // Add a ball onto the current path (anywhere between start and goal without one),
      // clear of the start and of the goal region (a ball hugging the goal makes the goal
      // approach a matter of which heading first reached its cells).
      const double r = 0.25 + 0.4 * unit(rng);
      auto clear = [&](const Vec<P>& p) {
        return (p - start).norm() > r + 1.0 && (p - pr.goal.position).norm() > r + pr.goal.radius + 1.5;
      };
      std::vector<Vec<P>> on_path;
      if (plan.status == sbmpc::PlanStatus::success)
        for (const auto& pt : plan.trajectory)
          if (clear(m.position(pt.state))) on_path.push_back(m.position(pt.state));
      Vec<P> c = start + unit(rng) * (pr.goal.position - start);
      if (!on_path.empty()) c = on_path[rng() % on_path.size()];
      if (!clear(c)) continue;
      world.balls.push_back({c, r});
      region = {c.array() - r, c.array() + r};
      added = true;
      UNSCOPED_INFO("step " << step << ": added a ball at " << c.transpose() << " r " << r);
    }
    const auto before = planner.stats();
    planner.on_world_changed(region, reach);
    REQUIRE(planner.check_invariants() == "");
    tally(t, planner.stats(), before);  // replan() resets the counters: keep what the repair did
    plan = planner.replan();
    REQUIRE(planner.check_invariants() == "");
    tally(t, planner.stats());
    ++t.replans;
    Planner fresh_planner(m, world, s);
    const auto fresh = fresh_planner.plan(pr);
    undo = added && fresh.status != sbmpc::PlanStatus::success;
    if (fresh.status == sbmpc::PlanStatus::success) {
      ++t.fresh_successes;
      // A repair may need more expansions than a fresh search (a change near the start
      // re-derives most of the graph): replan() continues where the budget stopped it.
      for (int extra = 0; extra < 1 && plan.status == sbmpc::PlanStatus::limit_reached; ++extra) {
        plan = planner.replan();
        REQUIRE(planner.check_invariants() == "");
        ++t.extra_budgets;
      }
      if (plan.status == sbmpc::PlanStatus::limit_reached) {
        // LPA* repairs of a graph grown by a search that hit its budget can cost many
        // times a fresh search; not a wrong answer, but this seed's graph is spent.
        ++t.undecided;
        UNSCOPED_INFO("step " << step << ": repair still at the budget where a fresh search succeeds");
        break;
      }
    }
    INFO("repaired: " << sbmpc::to_string(plan.status) << " after " << plan.expansions << " expansions; fresh: "
                      << sbmpc::to_string(fresh.status) << " after " << fresh.expansions);
    if (fresh.status == sbmpc::PlanStatus::success && plan.status != sbmpc::PlanStatus::success) {
      // Beyond the lattice the repaired and the fresh graphs differ: a cell's state depends on
      // the path that first reached it, so even a fresh search is not monotone in the world
      // (an added obstacle can turn no_path into success). A failure is a bug exactly when the
      // repaired graph holds every node state of the fresh plan: then the fresh plan's edges
      // are all in it (out-edges start at the nodes' states) and LPA* must find a path.
      bool contained = true;
      for (std::size_t k = 1; contained && k + 1 < fresh.node_states.size(); ++k) {
        const auto v = planner.node_at(fresh.node_states[k]);
        contained = v && planner.node_state(*v) == fresh.node_states[k];
      }
      INFO("the repaired graph holds every node state of the fresh plan: " << contained);
      REQUIRE_FALSE(contained);  // else a silent failure of the repair
      if (plan.status == sbmpc::PlanStatus::no_path) ++t.diverged;
      UNSCOPED_INFO("step " << step << ": repaired " << sbmpc::to_string(plan.status)
                            << " where the fresh search (on a different graph) succeeds");
    }
    if (plan.status != sbmpc::PlanStatus::success) continue;
    REQUIRE(sbmpc::verify_plan(m, world, pr, s, plan));
    check_plan_executable(m, world, plan, pr, s);
    ++t.verified;
    if (plain && fresh.status == sbmpc::PlanStatus::success) {
      // Beyond the lattice the graphs differ (states depend on the path that reached a
      // cell), so no equality: report the ratio.
      const double ratio = plan.cost / fresh.cost;
      UNSCOPED_INFO("step " << step << ": repaired / fresh cost " << ratio);
      t.worst_ratio = std::max(t.worst_ratio, ratio);
      ++t.plain_compared;
    }
  }
}

std::string report(const IncrementalTally& t) {
  std::ostringstream o;
  o << t.replans << " replans, " << t.verified << " verified, " << t.fresh_successes << " fresh successes, "
    << t.diverged << " no_path on a diverged graph, " << t.undecided << " undecided, " << t.extra_budgets
    << " extra budgets; " << t.generations
    << " generations, " << t.state_changes << " state changes, " << t.edges_removed << " edges removed, "
    << t.dormant_woken << " dormant edges woken; worst repaired / fresh cost (g = h = 1, " << t.plain_compared
    << " compared) " << t.worst_ratio;
  return o.str();
}

}  // namespace

TEST_CASE("randomized incremental repairs keep the invariants and match fresh searches (2-D kinematic)",
          "[search][incremental][random]") {
  const sbmpc::models::Kinematic2D m;
  IncrementalTally t;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    Circles world = random_circles(rng, 6, 1.5, 6.5, 0.3, 0.8);
    sbmpc::Settings<3> s;  // Table 4.2: f = 0.8 g + h; every other seed plain LPA* (g + h)
    if (seed % 2 == 0) s.g_weight = 1.0;
    s.max_expansions = 3000;
    s.time_limit = 0.0;
    const auto pr = sbmpc::default_problem(m, Vec<3>(0, 0, std::uniform_real_distribution<double>(0, 1.5)(rng)),
                                           sbmpc::Goal<2>{Vec<2>(8, 7), 0.5});
    if (!world.point_free(pr.start.head<2>())) continue;
    incremental_run(m, s, pr, world, rng, 5, 2.5, t);
  }
  INFO(report(t));
  CHECK(t.replans >= 50);
  CHECK(t.verified >= 42);
  // Empirical regression guard on these fixed seeds, not a bound the algorithm promises
  // (beyond the lattice the graphs differ): 1.05 today; 1.35 when drain_pending does not
  // wake dormant in-edges.
  CHECK(t.worst_ratio < 1.2);
  CHECK(t.diverged * 10 <= t.fresh_successes);
  CHECK(t.state_changes > 0);
  CHECK(t.edges_removed > 0);
  CHECK(t.dormant_woken > 0);
}

TEST_CASE("randomized incremental repairs keep the invariants and match fresh searches (3-D kinematic)",
          "[search][incremental][random]") {
  const sbmpc::models::Kinematic3D m;
  IncrementalTally t;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(100 + seed);
    std::uniform_real_distribution<double> xy(1.5, 4.0), z(-11.5, -9.5), r(0.3, 0.7);
    BruteForceBalls<3> world;
    for (int i = 0; i < 4; ++i) world.balls.push_back({Vec<3>(xy(rng), xy(rng), z(rng)), r(rng)});
    auto s = sbmpc::default_settings(m);  // B = 25; a coarse grid keeps the graphs small
    s.grid_resolution = m.grid_resolution(0.5);
    s.g_weight = seed % 2 == 0 ? 1.0 : 0.8;
    s.max_expansions = 2000;
    s.time_limit = 0.0;
    Vec<6> start;
    start << 0, 0, -10, 0, 0, std::atan2(5.0, 5.0);
    const auto pr = sbmpc::default_problem(m, start, sbmpc::Goal<3>{Vec<3>(5, 5, -10.5), 0.5});
    if (!world.point_free(start.head<3>())) continue;
    incremental_run(m, s, pr, world, rng, 4, 2.5, t);
  }
  INFO(report(t));
  CHECK(t.replans >= 20);
  CHECK(t.verified >= 15);
  CHECK(t.diverged * 10 <= t.fresh_successes);
  CHECK(t.state_changes > 0);
  CHECK(t.edges_removed > 0);
  CHECK(t.dormant_woken > 0);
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
  const std::size_t warm_bytes = planner.graph_bytes();
  const long before = sbmpc_test::allocation_count();
  const auto plan = planner.plan(pr);
  const long during = sbmpc_test::allocation_count() - before;
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  INFO("expansions " << plan.expansions << ", allocations " << during);
  CHECK(plan.expansions > 20);
  CHECK(during <= 3);  // only the result's path, controls and trajectory vectors
  // The edge pool grows by realloc, which operator new does not see.
  CHECK(planner.stats().edge_pool_growths == 0);
  CHECK(planner.graph_bytes() == warm_bytes);
}

// ---- One targeted test per collision rule: an obstacle only one kind of step can hit ----

namespace {

using K2 = sbmpc::models::Kinematic2D;

/// The shortest 2-D kinematic plan with no obstacles (Table 4.2).
sbmpc::Plan<3, 2> free_plan(const sbmpc::Problem<K2>& pr, const sbmpc::Settings<3>& s) {
  const K2 m;
  const sbmpc::FreeSpace none;
  sbmpc::Sbmpo<K2, sbmpc::FreeSpace> planner(m, none, s);
  auto plan = planner.plan(pr);
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  return plan;
}

/// Plan around `world` and check the plan: replay, bounds, brute force along every
/// segment (the last one included) and verify_plan().
template <class W>
void plan_and_verify(const W& world, const sbmpc::Problem<K2>& pr, const sbmpc::Settings<3>& s) {
  const K2 m;
  sbmpc::Sbmpo<K2, W> planner(m, world, s);
  const auto plan = planner.plan(pr);
  INFO(sbmpc::to_string(plan.status) << " after " << plan.expansions << " expansions");
  check_plan_executable(m, world, plan, pr, s);
  REQUIRE(sbmpc::verify_plan(m, world, pr, s, plan));
}

/// Indices i of the segments trajectory[i-1] -> trajectory[i] that `world` blocks.
template <class W>
std::vector<std::size_t> blocked_segments(const W& world, const sbmpc::Plan<3, 2>& plan) {
  std::vector<std::size_t> out;
  for (std::size_t i = 1; i < plan.trajectory.size(); ++i)
    if (!world.segment_free(Vec<2>(plan.trajectory[i - 1].state.head<2>()), Vec<2>(plan.trajectory[i].state.head<2>())))
      out.push_back(i);
  return out;
}

/// Brute-force yawed rectangles with exact geometry: a segment touches a rectangle when
/// an endpoint is inside it or the segment meets one of its four edges (segment-segment
/// distance 0 by orientation tests, no sampling).
struct YawedRects {
  struct Rect {
    Vec<2> c;
    Vec<2> half;
    double yaw;
  };
  std::vector<Rect> rects;
  [[nodiscard]] static Vec<2> corner(const Rect& r, double sx, double sy) {
    const double c = std::cos(r.yaw), s = std::sin(r.yaw);
    const double x = sx * r.half.x(), y = sy * r.half.y();
    return r.c + Vec<2>(c * x - s * y, s * x + c * y);
  }
  [[nodiscard]] static bool inside(const Rect& r, const Vec<2>& p) {
    const double c = std::cos(r.yaw), s = std::sin(r.yaw);
    const Vec<2> d = p - r.c;
    return std::abs(c * d.x() + s * d.y()) <= r.half.x() && std::abs(-s * d.x() + c * d.y()) <= r.half.y();
  }
  [[nodiscard]] static double cross(const Vec<2>& o, const Vec<2>& a, const Vec<2>& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  }
  /// Exact segment-segment distance: 0 when they intersect (orientation tests), else the
  /// smallest endpoint-to-segment distance.
  [[nodiscard]] static double seg_seg(const Vec<2>& a, const Vec<2>& b, const Vec<2>& c, const Vec<2>& d) {
    const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return 0.0;
    return std::min({BruteForceBalls<2>::seg_dist(c, d, a), BruteForceBalls<2>::seg_dist(c, d, b),
                     BruteForceBalls<2>::seg_dist(a, b, c), BruteForceBalls<2>::seg_dist(a, b, d)});
  }
  [[nodiscard]] bool point_free(const Vec<2>& p) const {
    for (const auto& r : rects)
      if (inside(r, p)) return false;
    return true;
  }
  [[nodiscard]] bool segment_free(const Vec<2>& a, const Vec<2>& b) const {
    for (const auto& r : rects) {
      if (inside(r, a) || inside(r, b)) return false;
      const Vec<2> k[4] = {corner(r, 1, 1), corner(r, -1, 1), corner(r, -1, -1), corner(r, 1, -1)};
      for (int e = 0; e < 4; ++e)
        if (seg_seg(a, b, k[e], k[(e + 1) % 4]) <= 0.0) return false;
    }
    return true;
  }
};
static_assert(sbmpc::CollisionChecker<YawedRects, 2>);

}  // namespace

TEST_CASE("collision rule: the step that enters the goal region is segment-checked", "[search][collision]") {
  const K2 m;
  sbmpc::Settings<3> s;  // Table 4.2: steps of at most 2 m/s * 0.1 s = 0.2 m
  s.time_limit = 0.0;
  auto pr = sbmpc::default_problem(m, Vec<3>(0, 0, 0), sbmpc::Goal<2>{Vec<2>(4, 1), 0.5});
  pr.input_bounds.min[0] = 1.5;  // steps of 0.15 to 0.2 m: a goal-entering step goes deep
  // A core inside the goal ball: a step with both ends outside the goal (|p - c| > 0.5)
  // and length <= 0.2 stays farther than sqrt(0.5^2 - 0.1^2) = 0.4899 from the centre,
  // so only a goal-entering step can touch a core of radius 0.485.
  Circles world;
  world.balls.push_back({pr.goal.position, 0.485});
  const auto straight = free_plan(pr, s);
  const auto hit = blocked_segments(world, straight);
  REQUIRE(hit.size() == 1);
  REQUIRE(hit.front() == straight.trajectory.size() - 1);  // the free-space path enters through it
  plan_and_verify(world, pr, s);
}

TEST_CASE("collision rule: the first step from the start is segment-checked", "[search][collision]") {
  const K2 m;
  sbmpc::Settings<3> s;
  s.time_limit = 0.0;
  const auto pr = sbmpc::default_problem(m, Vec<3>(0, 0, 0), sbmpc::Goal<2>{Vec<2>(4, 0), 0.5});
  // Just ahead of the start, 3 mm right of the initial heading: the free-space path's
  // first step (0 -> 0.175 m, nearly straight) crosses it, no later step comes back;
  // slow, sharply turning first edges pass it on the left (8 mm off at x = 0.1).
  Circles world;
  world.balls.push_back({Vec<2>(0.1, -0.003), 0.0035});
  REQUIRE(world.point_free(pr.start.head<2>()));
  const auto straight = free_plan(pr, s);
  const auto hit = blocked_segments(world, straight);
  REQUIRE(hit.size() == 1);
  REQUIRE(hit.front() == 1);
  plan_and_verify(world, pr, s);
}

TEST_CASE("collision rule: a step grazing a yawed box corner is blocked (exact geometry)", "[search][collision]") {
  const K2 m;
  sbmpc::Settings<3> s;
  s.time_limit = 0.0;
  const auto pr = sbmpc::default_problem(m, Vec<3>(0, 0, 0.3), sbmpc::Goal<2>{Vec<2>(5, 3), 0.5});
  const auto straight = free_plan(pr, s);
  // A square's corner poking 1 cm across the middle of one step of the free-space path,
  // both of that step's ends outside the square; the square lies off to one side.
  const std::size_t i = straight.trajectory.size() / 2;
  const Vec<2> a = straight.trajectory[i - 1].state.head<2>(), b = straight.trajectory[i].state.head<2>();
  const Vec<2> dir = (b - a).normalized(), n(-dir.y(), dir.x());
  const double h = 0.3, eps = 0.01;
  const Vec<2> tip = 0.5 * (a + b) - eps * n;
  YawedRects world;
  world.rects.push_back({tip + n * (h * std::sqrt(2.0)), Vec<2>(h, h), std::atan2(n.y(), n.x()) - std::numbers::pi / 4});
  REQUIRE(YawedRects::inside(world.rects[0], tip + 1e-9 * n));  // the corner is where intended
  REQUIRE(world.point_free(a));
  REQUIRE(world.point_free(b));
  const auto hit = blocked_segments(world, straight);
  REQUIRE(hit.size() == 1);
  REQUIRE(hit.front() == i);  // only that step, and only through its interior
  for (const auto& pt : straight.trajectory) REQUIRE(world.point_free(Vec<2>(pt.state.head<2>())));
  plan_and_verify(world, pr, s);
}

// --- delta-u sampling (sec. 5.2, Fig. 5.3b) --------------------------------------

namespace {

/// A lattice model whose state carries the input in force: (x, y, u). Each step
/// moves up one row and round(2 u dt) columns and records u, so grid cells of
/// (1, 1, 1/8) are exactly the pairs (lattice point, input) when the inputs are
/// multiples of 1/8 (the B = 7 base-2 Halton changes of +-0.5 are).
struct LatticeInputModel {
  static constexpr int state_dim = 3;
  static constexpr int input_dim = 1;
  static constexpr int position_dim = 2;
  [[nodiscard]] Vec<3> derivative(const Vec<3>& /*x*/, const Vec<1>& u) const { return Vec<3>(2.0 * u[0], 1.0, 0.0); }
  [[nodiscard]] Vec<3> step(const Vec<3>& x, const Vec<1>& u, double dt) const {
    return Vec<3>(x[0] + std::round(2.0 * u[0] * dt), x[1] + dt, u[0]);
  }
  [[nodiscard]] Vec<2> position(const Vec<3>& x) const { return x.head<2>(); }
  [[nodiscard]] sbmpc::Bounds<3> default_state_bounds() const { return {Vec<3>(0, 0, -1), Vec<3>(30, 30, 1)}; }
  [[nodiscard]] sbmpc::Bounds<1> default_input_bounds() const { return {Vec<1>(-1.0), Vec<1>(1.0)}; }
};
static_assert(sbmpc::DiscreteStepModel<LatticeInputModel>);

/// Dijkstra over the explicit graph whose nodes are (lattice point, input in
/// force): from (p, u) the change delta_s leads with u' = clamp(u + delta_s) to
/// (p after `steps` steps of u', u'), with Algorithm 3's checks and goal stop.
double dijkstra_delta_u(const LatticeInputModel& m, const Circles& world, const std::vector<Vec<1>>& deltas,
                        const Vec<3>& start, const sbmpc::Goal<2>& goal, int steps, const sbmpc::Bounds<3>& bounds,
                        const sbmpc::Bounds<1>& ib) {
  using K = std::tuple<double, double, double>;  // exact (x, y, u)
  std::map<K, double> dist;
  using Q = std::pair<double, K>;
  std::priority_queue<Q, std::vector<Q>, std::greater<>> q;
  if (goal.contains(start.head<2>())) return 0.0;
  const K s0{start[0], start[1], start[2]};
  dist[s0] = 0.0;
  q.push({0.0, s0});
  double best_goal = sbmpc::infinity;
  while (!q.empty()) {
    const auto [d, k] = q.top();
    q.pop();
    if (d >= best_goal) break;
    if (d > dist[k]) continue;
    for (const auto& delta : deltas) {
      const double u = std::clamp(std::get<2>(k) + delta[0], ib.min[0], ib.max[0]);
      Vec<3> x(std::get<0>(k), std::get<1>(k), std::get<2>(k));
      double c = 0.0;
      bool ok = true, in_goal = false;
      for (int s = 0; s < steps; ++s) {
        const Vec<3> xn = m.step(x, Vec<1>(u), 1.0);
        if (!bounds.contains(xn) || !world.segment_free(x.head<2>(), xn.head<2>())) {
          ok = false;
          break;
        }
        c += (xn.head<2>() - x.head<2>()).norm();
        x = xn;
        if (goal.contains(xn.head<2>())) {
          in_goal = true;
          break;
        }
      }
      if (!ok) continue;
      if (in_goal) {
        best_goal = std::min(best_goal, d + c);
        continue;
      }
      const K nk{x[0], x[1], x[2]};
      if (!dist.count(nk) || d + c < dist[nk]) {
        dist[nk] = d + c;
        q.push({d + c, nk});
      }
    }
  }
  return best_goal;
}

/// Consecutive controls (the first against start_input) differ by at most the bound.
template <int I>
void check_smooth(const std::vector<sbmpc::ControlSegment<I>>& controls, const Vec<I>& start_input, const Vec<I>& bound) {
  Vec<I> prev = start_input;
  for (const auto& c : controls) {
    for (int i = 0; i < I; ++i) REQUIRE(std::abs(c.input[i] - prev[i]) <= bound[i] * (1 + 1e-12) + 1e-15);
    prev = c.input;
  }
}

}  // namespace

TEST_CASE("delta-u search equals Dijkstra over (lattice point, input)", "[search][oracle][delta-u]") {
  const LatticeInputModel m;
  const int steps = GENERATE(1, 2);
  const double h_weight = GENERATE(0.0, 1.0);
  int solved = 0;
  for (unsigned seed = 1; seed <= 25; ++seed) {
    INFO("seed " << seed << " steps " << steps << " h_weight " << h_weight);
    std::mt19937 rng(seed);
    const Circles world = random_circles(rng, 14, 3.0, 27.0, 0.5, 2.5);
    sbmpc::Settings<3> s;
    s.branching = 7;
    s.grid_resolution = Vec<3>(1.0, 1.0, 0.125);
    s.integration_step = 1.0;
    s.control_period = steps;
    s.g_weight = 1.0;
    s.h_weight = h_weight;
    std::uniform_int_distribution<int> c(0, 30);
    sbmpc::Problem<LatticeInputModel> pr;
    pr.start = Vec<3>(c(rng), 0, 0);
    pr.goal = {Vec<2>(c(rng), 30), 1.0};
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    pr.input_change = Vec<1>(0.5);
    if (seed % 3 == 0) pr.start_input = Vec<1>(0.25), pr.start[2] = 0.25;
    if (!world.point_free(pr.start.head<2>())) continue;
    sbmpc::Sbmpo<LatticeInputModel, Circles> planner(m, world, s);
    const auto plan = planner.plan(pr);
    for (const auto& d : planner.samples()) REQUIRE(d[0] * 8 == std::round(d[0] * 8));  // exact eighths
    REQUIRE(planner.check_invariants().empty());
    const double oracle = dijkstra_delta_u(m, world, planner.samples(), pr.start, pr.goal, steps, pr.state_bounds,
                                           pr.input_bounds);
    if (std::isinf(oracle)) {
      CHECK(plan.status == sbmpc::PlanStatus::no_path);
      continue;
    }
    REQUIRE(plan.status == sbmpc::PlanStatus::success);
    ++solved;
    CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
    check_plan_executable(m, world, plan, pr, s);
    check_smooth(plan.controls, Vec<1>(pr.start[2]), pr.input_change);
    for (std::size_t k = 1; k < plan.node_states.size(); ++k)  // the state records the control that reached it
      REQUIRE(plan.node_states[k][2] == plan.controls[k - 1].input[0]);
  }
  CHECK(solved >= 10);
}

TEST_CASE("delta-u 2-D kinematic plans replay exactly and change the input by at most the bound",
          "[search][replay][delta-u]") {
  const sbmpc::models::Kinematic2D m;
  const auto integrator = GENERATE(sbmpc::Integrator::euler, sbmpc::Integrator::rk4);
  int solved = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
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
    pr.input_change = Vec<2>(0.5, 0.1);
    if (seed % 2 == 0) pr.start_input = pr.input_bounds.min;  // starting at rest, turning right hard
    const auto plan = planner.plan(pr);
    REQUIRE(planner.check_invariants().empty());
    if (plan.status != sbmpc::PlanStatus::success) continue;
    ++solved;
    check_plan_executable(m, world, plan, pr, s);
    check_one_node_per_cell(planner, m);
    const Vec<2> u0 = seed % 2 == 0 ? pr.input_bounds.min : Vec<2>(0.5 * (pr.input_bounds.min + pr.input_bounds.max));
    check_smooth(plan.controls, u0, pr.input_change);
    REQUIRE(planner.node_input(0) == u0);
  }
  CHECK(solved >= 15);
}

TEST_CASE("a re-rooted delta-u search keeps plans bit-exact, smooth and its invariants", "[search][reroot][delta-u]") {
  const sbmpc::models::Kinematic2D m;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    BruteForceBalls<2> world = random_circles(rng, 20, 2.0, 18.0, 0.5, 1.2);
    auto s = sbmpc::default_settings(m);
    s.g_weight = 1.0;
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, BruteForceBalls<2>>::Problem pr;
    pr.start = Vec<3>(0, 0, 0.7);
    pr.goal = {Vec<2>(19, 19), 0.5};
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    pr.input_change = Vec<2>(0.5, 0.1);
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, BruteForceBalls<2>> planner(m, world, s);
    auto plan = planner.plan(pr);
    for (int step = 0; step < 8 && plan.status == sbmpc::PlanStatus::success && plan.controls.size() > 1; ++step) {
      INFO("step " << step);
      const Vec<3> next = plan.node_states[1];
      const Vec<2> applied = plan.controls[0].input;
      REQUIRE(planner.reroot(next, 0.0, Vec<2>(applied + Vec<2>(1e-9, 0))) == 0);  // another input in force
      REQUIRE(planner.reroot(next, 0.0, applied) >= 1);
      pr.start = next;
      pr.start_input = applied;
      plan = planner.replan();
      REQUIRE(planner.check_invariants().empty());
      if (plan.status != sbmpc::PlanStatus::success) break;
      REQUIRE(plan.node_states.front() == next);
      check_plan_executable(m, world, plan, pr, s);
      check_smooth(plan.controls, applied, pr.input_change);
    }
  }
}

TEST_CASE("node_input is the input of the control that reached each node of a plan, with and without delta-u",
          "[search][delta-u]") {
  // Without delta-u the planner keeps no input per node (it derives it from the
  // node's best in-edge); with delta-u it stores one. Either way a plan's k-th
  // control is what reached its (k+1)-th node, and the start holds start_input.
  const sbmpc::models::Kinematic2D m;
  const bool delta_u = GENERATE(false, true);
  INFO("delta-u " << delta_u);
  int checked = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    const Circles world = random_circles(rng, 20, 2.0, 18.0, 0.5, 1.2);
    auto s = sbmpc::default_settings(m);
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles>::Problem pr;
    pr.start = Vec<3>(0, 0, 0.7);
    pr.goal = {Vec<2>(19, 19), 0.5};
    pr.state_bounds = m.default_state_bounds();
    pr.input_bounds = m.default_input_bounds();
    if (delta_u) pr.input_change = Vec<2>(0.5, 0.1);
    pr.start_input = Vec<2>(0.25, -0.05);
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> planner(m, world, s);
    auto plan = planner.plan(pr);
    if (plan.status != sbmpc::PlanStatus::success || plan.controls.size() < 3) continue;
    REQUIRE(planner.node_input(0) == pr.start_input);
    for (std::size_t k = 0; k + 1 < plan.controls.size(); ++k) {
      const auto node = planner.node_at(plan.node_states[k + 1]);
      REQUIRE(node.has_value());
      REQUIRE(planner.node_state(*node) == plan.node_states[k + 1]);
      REQUIRE(planner.node_input(*node) == plan.controls[k].input);
      ++checked;
    }
    // Re-rooted at the first control's end, the new start holds that control's input.
    const Vec<2> applied = plan.controls[0].input;
    REQUIRE(planner.reroot(plan.node_states[1], 0.0, applied) >= 1);
    REQUIRE(planner.node_input(0) == applied);
    plan = planner.replan();
    REQUIRE(planner.check_invariants().empty());
  }
  CHECK(checked >= 20);
}

TEST_CASE("delta-u options are validated naming the field", "[search][settings][delta-u]") {
  const sbmpc::models::Kinematic2D m;
  const Circles world;
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> planner(m, world, sbmpc::Settings<3>{});
  auto pr = sbmpc::default_problem(m, Vec<3>(0, 0, 0), {Vec<2>(5, 5), 0.5});
  auto field = [&](const sbmpc::Problem<sbmpc::models::Kinematic2D>& p) -> std::string {
    try {
      (void)planner.plan(p);
    } catch (const sbmpc::ProblemError& e) {
      return e.field();
    }
    return "";
  };
  auto p = pr;
  p.input_change = Vec<2>(0.5, -0.1);
  CHECK(field(p) == "input_change[1]");
  p.input_change = Vec<2>(std::nan(""), 0.1);
  CHECK(field(p) == "input_change[0]");
  p.input_change = Vec<2>(0.0, 0.0);
  CHECK(field(p) == "input_change");
  p.input_change = Vec<2>(0.5, 0.1);
  p.start_input = Vec<2>(0.5, 9.0);
  CHECK(field(p) == "start_input[1]");
  p.start_input = Vec<2>(sbmpc::infinity, 0.0);
  CHECK(field(p) == "start_input[0]");
  p.start_input = Vec<2>(std::nan(""), 0.0);
  CHECK(field(p).empty());
  CHECK(field(pr).empty());
}

TEST_CASE("delta-u on the position lattice: edges meet at exact states with other inputs", "[search][delta-u]") {
  // Here the state does not record the input, so in-edges reaching a node's exact
  // state with another input must stay dormant once it is expanded (same_arrival).
  const LatticeModel m;
  const int steps = GENERATE(1, 3);
  int solved = 0;
  for (unsigned seed = 1; seed <= 25; ++seed) {
    INFO("seed " << seed << " steps " << steps);
    std::mt19937 rng(seed);
    const Circles world = random_circles(rng, 12, 3.0, 27.0, 0.5, 2.5);
    const auto s = lattice_settings(12, steps);
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, world, s);
    auto pr = random_lattice_problem(rng, m);
    pr.input_change = Vec<2>(0.4, 0.4);
    if (!world.point_free(pr.start)) continue;
    const auto plan = planner.plan(pr);
    REQUIRE(planner.check_invariants().empty());
    if (plan.status != sbmpc::PlanStatus::success) continue;
    ++solved;
    check_plan_executable(m, world, plan, pr, s);
    check_smooth(plan.controls, Vec<2>(0, 0), pr.input_change);
  }
  CHECK(solved >= 10);
}

// --- Refinement (completeness, Settings::max_refinements) --------------------------

/// The lattice query of seed `seed` for the refinement oracles: 12 circles, then
/// random_lattice_problem() (in that order from one generator).
struct LatticeQuery {
  Circles world;
  sbmpc::Problem<LatticeModel> problem;
};
LatticeQuery lattice_query(unsigned seed, const LatticeModel& m) {
  std::mt19937 rng(seed);
  LatticeQuery q;
  q.world = random_circles(rng, 12, 3.0, 27.0, 0.5, 2.5);
  q.problem = random_lattice_problem(rng, m);
  return q;
}

/// A Table 4.4-like 2-D kinematic query of seed `seed` (40 circles, goal (20, 20)) with
/// Table 4.2's settings but B = 3, sparse enough to run dry often, and no wall clock.
struct SparseQuery {
  Circles world;
  sbmpc::Settings<3> settings;
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles>::Problem problem;
};
SparseQuery sparse_kinematic_query(unsigned seed, const sbmpc::models::Kinematic2D& m) {
  std::mt19937 rng(seed);
  SparseQuery q;
  q.world = random_circles(rng, 40, 1.0, 19.0, 0.5, 1.5);
  q.settings.branching = 3;
  q.settings.time_limit = 0;
  q.problem.start = Vec<3>(0, 0, std::uniform_real_distribution<double>(0, 1.5)(rng));
  q.problem.goal = {Vec<2>(20, 20), 0.5};
  q.problem.state_bounds = m.default_state_bounds();
  q.problem.input_bounds = m.default_input_bounds();
  return q;
}

TEST_CASE("a refined search equals Dijkstra over the refined samples, and the coarser graph has no path",
          "[search][oracle][refine]") {
  // On the lattice every edge is exact, so after r doublings the search is LPA* over
  // "lattice + the first B 2^r Halton samples": Dijkstra over that sample set is the
  // truth, and the graph of the previous level must have had no path at all.
  const LatticeModel m;
  int refined = 0, unrefined = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    INFO("seed " << seed);
    const auto [world, pr] = lattice_query(seed, m);
    const int b = 3 + static_cast<int>(seed % 3);  // B = 3 runs dry on every query here, B = 5 on none
    auto s = lattice_settings(b, 2);
    s.max_refinements = 4;
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, world, s);
    if (!world.point_free(pr.start)) continue;
    const auto plan = planner.plan(pr);
    const std::size_t r = plan.refinements;
    REQUIRE(planner.samples().size() == static_cast<std::size_t>(b) << r);
    const std::vector<Vec<2>> all = planner.samples();
    const double oracle = dijkstra(m, world, all, pr.start, pr.goal, 2, pr.state_bounds);
    if (r > 0) {
      const std::vector<Vec<2>> coarser(all.begin(), all.begin() + static_cast<long>(all.size() / 2));
      CHECK(std::isinf(dijkstra(m, world, coarser, pr.start, pr.goal, 2, pr.state_bounds)));
    }
    if (std::isinf(oracle)) {
      CHECK(plan.status == sbmpc::PlanStatus::no_path);
      CHECK(r == 4);  // no_path only at the floor
      continue;
    }
    REQUIRE(plan.status == sbmpc::PlanStatus::success);
    CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
    check_plan_executable(m, world, plan, pr, s);
    check_one_node_per_cell(planner, m);
    REQUIRE(planner.check_invariants().empty());
    (r > 0 ? refined : unrefined) += 1;
  }
  UNSCOPED_INFO("refined " << refined << ", unrefined " << unrefined);
  CHECK(refined >= 5);  // the property is exercised
  CHECK(unrefined >= 1);
}

TEST_CASE("refinement rescues 2-D kinematic searches that run dry, and changes nothing else", "[search][refine]") {
  const sbmpc::models::Kinematic2D m;
  int rescued = 0, same = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    INFO("seed " << seed);
    auto [world, s, pr] = sparse_kinematic_query(seed, m);
    if (!world.point_free(Vec<2>(0, 0))) continue;
    s.max_refinements = 0;  // the dissertation's search
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> plain(m, world, s);
    const auto a = plain.plan(pr);
    s.max_refinements = 5;
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> refining(m, world, s);
    const auto b = refining.plan(pr);
    REQUIRE(a.status != sbmpc::PlanStatus::limit_reached);
    CHECK(a.refinements == 0);
    if (a.status == sbmpc::PlanStatus::success) {
      // Never worse: a search that reaches the goal never refines, so it is the same plan.
      REQUIRE(b.status == sbmpc::PlanStatus::success);
      CHECK(b.refinements == 0);
      CHECK(b.cost == a.cost);
      CHECK(b.expansions == a.expansions);
      REQUIRE(b.controls.size() == a.controls.size());
      for (std::size_t i = 0; i < a.controls.size(); ++i) CHECK(b.controls[i].input == a.controls[i].input);
      ++same;
      continue;
    }
    REQUIRE(b.refinements > 0);  // it ran dry, so it refined
    if (b.status == sbmpc::PlanStatus::no_path) {
      CHECK(b.refinements == 5);
      continue;
    }
    REQUIRE(b.status == sbmpc::PlanStatus::success);
    check_plan_executable(m, world, b, pr, s);  // replays bit for bit, in bounds, free, in the goal
    check_one_node_per_cell(refining, m);
    REQUIRE(refining.check_invariants().empty());
    REQUIRE(refining.samples().size() == 3u << b.refinements);
    ++rescued;
  }
  UNSCOPED_INFO("rescued " << rescued << ", unchanged " << same);
  CHECK(rescued >= 3);
  CHECK(same >= 3);
}

TEST_CASE("a search refined on a stall equals Dijkstra over its final samples", "[search][oracle][refine]") {
  // Settings::stall_expansions refines while the open list is still full: LPA* edge
  // insertions on every expanded node, the queued nodes expand with all samples. On the
  // lattice the result must still be the optimum over the samples the search ended with.
  const LatticeModel m;
  int stalled = 0, plain = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    INFO("seed " << seed);
    const auto [world, pr] = lattice_query(seed, m);
    auto s = lattice_settings(5, 2);  // B = 5 runs dry on none of these queries
    s.max_refinements = 3;
    s.stall_expansions = 8;
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, world, s);
    if (!world.point_free(pr.start)) continue;
    const auto plan = planner.plan(pr);
    REQUIRE(planner.samples().size() == std::size_t{5} << plan.refinements);
    const double oracle = dijkstra(m, world, planner.samples(), pr.start, pr.goal, 2, pr.state_bounds);
    REQUIRE(std::isfinite(oracle));
    REQUIRE(plan.status == sbmpc::PlanStatus::success);
    CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
    check_plan_executable(m, world, plan, pr, s);
    check_one_node_per_cell(planner, m);
    REQUIRE(planner.check_invariants().empty());
    (plan.refinements > 0 ? stalled : plain) += 1;
  }
  UNSCOPED_INFO("refined on a stall " << stalled << ", not " << plain);
  CHECK(stalled >= 5);  // the property is exercised
}

TEST_CASE("refinement on a stall leaves quick searches alone and refined plans exact", "[search][refine]") {
  // Table 4.4-like worlds with B = 3. stall_expansions cannot fire within the first N
  // expansions, so a search that ends within N is the same plan bit for bit; a longer one
  // may refine early, and its plan must still replay exactly. (Table 4.4's floods:
  // tests/test_cli_replay.cpp, 021 and 083.)
  const sbmpc::models::Kinematic2D m;
  constexpr std::size_t stall = 300;
  int quick = 0, early_refined = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    INFO("seed " << seed);
    auto [world, s, pr] = sparse_kinematic_query(seed, m);
    if (!world.point_free(Vec<2>(0, 0))) continue;
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> dry(m, world, s);
    const auto a = dry.plan(pr);
    s.stall_expansions = stall;
    sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> early(m, world, s);
    const auto b = early.plan(pr);
    REQUIRE(a.status != sbmpc::PlanStatus::limit_reached);
    REQUIRE(b.status != sbmpc::PlanStatus::limit_reached);
    if (a.expansions <= stall) {
      REQUIRE(b.status == a.status);
      CHECK(b.refinements == a.refinements);
      CHECK(b.expansions == a.expansions);
      CHECK(b.cost == a.cost);
      REQUIRE(b.controls.size() == a.controls.size());
      for (std::size_t i = 0; i < a.controls.size(); ++i) CHECK(b.controls[i].input == a.controls[i].input);
      ++quick;
      continue;
    }
    if (b.status != sbmpc::PlanStatus::success) continue;
    check_plan_executable(m, world, b, pr, s);  // replays bit for bit, in bounds, free, in the goal
    check_one_node_per_cell(early, m);
    REQUIRE(early.check_invariants().empty());
    if (b.refinements > a.refinements) ++early_refined;
  }
  UNSCOPED_INFO("quick " << quick << ", refined early " << early_refined);
  CHECK(quick >= 3);
  CHECK(early_refined >= 2);  // the stall trigger is exercised
}

TEST_CASE("an unreachable goal ends no_path at the refinement floor", "[search][refine][status]") {
  const LatticeModel m;
  const Circles walled = ring_around_goal();
  auto s = lattice_settings(3, 1);
  sbmpc::Sbmpo<LatticeModel, Circles>::Problem pr;
  pr.start = Vec<2>(2, 2);
  pr.goal = {Vec<2>(15, 15), 1.0};
  pr.state_bounds = m.default_state_bounds();
  pr.input_bounds = m.default_input_bounds();
  for (const int k : {0, 1, 3}) {
    s.max_refinements = k;
    sbmpc::Sbmpo<LatticeModel, Circles> planner(m, walled, s);
    const auto plan = planner.plan(pr);
    CHECK(plan.status == sbmpc::PlanStatus::no_path);
    CHECK(plan.refinements == static_cast<std::size_t>(k));
    CHECK(planner.samples().size() == (3u << k));
    REQUIRE(planner.check_invariants().empty());
  }
  s.max_refinements = 31;
  CHECK_THROWS_WITH((sbmpc::Sbmpo<LatticeModel, Circles>(m, walled, s)), Catch::Contains("max_refinements"));
}

namespace {

/// Plan `pr` with the dormant edges kept (the default, tested above against Dijkstra,
/// replay and fresh searches) and without (Settings::keep_dormant_edges false): the
/// same plan bit for bit, both graphs consistent, and the second short of exactly the
/// edges it did not store. \return how many it did not store.
template <class M, class W>
std::size_t require_same_without_dormant(const M& m, const W& world, sbmpc::Settings<M::state_dim> s,
                                         const sbmpc::Problem<M>& pr) {
  s.keep_dormant_edges = true;
  sbmpc::Sbmpo<M, W> kept(m, world, s);
  const auto a = kept.plan(pr);
  s.keep_dormant_edges = false;
  sbmpc::Sbmpo<M, W> dropped(m, world, s);
  const auto b = dropped.plan(pr);
  require_same_plan(a, b);
  REQUIRE(kept.check_invariants().empty());
  REQUIRE(dropped.check_invariants().empty());
  CHECK(kept.stats().dormant_dropped == 0);
  CHECK(dropped.edge_count() + dropped.stats().dormant_dropped == kept.edge_count());
  CHECK(dropped.node_count() == kept.node_count());
  return dropped.stats().dormant_dropped;
}

/// Runs `plan_seed(seed)` for seeds 1..seeds (it returns the edges not stored, or
/// nullopt for a seed it skips) and requires at least `min_plans` plans and at
/// least `min_dropped` edges not stored over them.
template <class F>
void over_seeds(unsigned seeds, int min_plans, std::size_t min_dropped, F&& plan_seed) {
  std::size_t dropped = 0;
  int plans = 0;
  for (unsigned seed = 1; seed <= seeds; ++seed) {
    INFO("seed " << seed);
    if (const std::optional<std::size_t> d = plan_seed(seed)) {
      dropped += *d;
      ++plans;
    }
  }
  CHECK(plans >= min_plans);
  CHECK(dropped >= min_dropped);
}

}  // namespace

TEST_CASE("without its dormant edges a search makes the same plans in fewer edges", "[search][memory][dormant]") {
  using Dropped = std::optional<std::size_t>;
  SECTION("2-D kinematic, f = 0.8 g + h and g + h, Euler and RK4") {
    const sbmpc::models::Kinematic2D m;
    over_seeds(16, 12, 1000, [&](unsigned seed) -> Dropped {
      std::mt19937 rng(seed);
      const Circles world = random_circles(rng, 30, 1.0, 19.0, 0.5, 1.5);
      sbmpc::Settings<3> s;
      s.max_expansions = 20000;
      if (seed % 2 == 0) s.g_weight = 1.0;
      if (seed % 4 == 1) s.integrator = sbmpc::Integrator::rk4;
      auto pr = sbmpc::default_problem(m, Vec<3>(0, 0, std::uniform_real_distribution<double>(0, 1.5)(rng)),
                                       sbmpc::Goal<2>{Vec<2>(20, 20), 0.5});
      if (seed % 3 == 0) pr.input_change = Vec<2>(0.5, 0.1);  // delta-u: an arrival is a state and an input
      if (!world.point_free(pr.start.head<2>())) return std::nullopt;
      return require_same_without_dormant(m, world, s, pr);
    });
  }
  SECTION("2-D kinematic searches that run dry and refine") {
    const sbmpc::models::Kinematic2D m;
    over_seeds(40, 3, 1, [&](unsigned seed) -> Dropped {
      auto [world, s, pr] = sparse_kinematic_query(seed, m);
      if (!world.point_free(Vec<2>(0, 0))) return std::nullopt;
      sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles> probe(m, world, s);
      if (probe.plan(pr).refinements == 0) return std::nullopt;
      return require_same_without_dormant(m, world, s, pr);
    });
  }
  SECTION("3-D kinematic") {
    const sbmpc::models::Kinematic3D m;
    over_seeds(6, 4, 100, [&](unsigned seed) -> Dropped {
      std::mt19937 rng(100 + seed);
      std::uniform_real_distribution<double> xy(1.5, 4.0), z(-11.5, -9.5), r(0.3, 0.7);
      BruteForceBalls<3> world;
      for (int i = 0; i < 4; ++i) world.balls.push_back({Vec<3>(xy(rng), xy(rng), z(rng)), r(rng)});
      auto s = sbmpc::default_settings(m);  // B = 25, grid 0.1 m
      s.g_weight = seed % 2 == 0 ? 1.0 : 0.8;
      s.max_expansions = 20000;
      Vec<6> start;
      start << 0, 0, -10, 0, 0, std::atan2(5.0, 5.0);
      const auto pr = sbmpc::default_problem(m, start, sbmpc::Goal<3>{Vec<3>(5, 5, -10.5), 0.5});
      if (!world.point_free(start.head<3>())) return std::nullopt;
      return require_same_without_dormant(m, world, s, pr);
    });
  }
  SECTION("the lattice: every edge meets its target's state, none is dormant, and the cost is Dijkstra's") {
    const LatticeModel m;
    over_seeds(10, 6, 0, [&](unsigned seed) -> Dropped {
      std::mt19937 rng(seed);
      const Circles world = random_circles(rng, 12, 3.0, 27.0, 0.5, 2.5);
      auto s = lattice_settings(12, 3);
      const auto pr = random_lattice_problem(rng, m);
      if (!world.point_free(pr.start)) return std::nullopt;
      s.keep_dormant_edges = false;
      sbmpc::Sbmpo<LatticeModel, Circles> planner(m, world, s);
      const auto plan = planner.plan(pr);
      const double oracle = dijkstra(m, world, planner.samples(), pr.start, pr.goal, 3, pr.state_bounds);
      if (std::isinf(oracle)) {
        CHECK(plan.status == sbmpc::PlanStatus::no_path);
      } else {
        REQUIRE(plan.status == sbmpc::PlanStatus::success);
        CHECK(plan.cost == Approx(oracle).epsilon(1e-12));
      }
      CHECK(planner.stats().dormant_dropped == 0);
      const std::size_t dropped = require_same_without_dormant(m, world, s, pr);
      CHECK(dropped == 0);
      return dropped;
    });
  }
}

TEST_CASE("without its dormant edges a search answers a world change with a fresh plan", "[search][incremental][dormant]") {
  const sbmpc::models::Kinematic2D m;
  using Planner = sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Circles>;
  sbmpc::Settings<3> s;
  s.max_expansions = 20000;
  s.keep_dormant_edges = false;
  const auto pr = sbmpc::default_problem(m, Vec<3>(0, 0, 0.7), sbmpc::Goal<2>{Vec<2>(20, 20), 0.5});
  // Each seed: a plan, a ball added on it (on_obstacles_added), then another removed
  // (on_world_changed); each replan() must be what a new planner finds on that world.
  over_seeds(10, 8, 1, [&](unsigned seed) -> std::optional<std::size_t> {
    std::mt19937 rng(seed);
    Circles world = random_circles(rng, 20, 1.0, 19.0, 0.5, 1.2);
    Planner planner(m, world, s);
    const auto first = planner.plan(pr);
    if (first.status != sbmpc::PlanStatus::success) return std::nullopt;
    const std::size_t dropped = planner.stats().dormant_dropped;
    CHECK(planner.reroot(first.node_states[1], 0.0) == 0);  // nothing to keep a subtree with
    const Vec<2> mid = first.trajectory[first.trajectory.size() / 2].state.head<2>();
    world.balls.push_back({mid, 0.8});
    CHECK(planner.on_obstacles_added({mid.array() - 0.8, mid.array() + 0.8}) == 0);
    const auto after_add = planner.replan();
    REQUIRE(planner.check_invariants().empty());
    require_same_plan(after_add, Planner(m, world, s).plan(pr));
    if (after_add.status == sbmpc::PlanStatus::success) REQUIRE(sbmpc::verify_plan(m, world, pr, s, after_add));
    world.balls.erase(world.balls.begin());
    planner.on_world_changed({Vec<2>(0, 0), Vec<2>(20, 20)});
    const auto after_change = planner.replan();
    REQUIRE(planner.check_invariants().empty());
    require_same_plan(after_change, Planner(m, world, s).plan(pr));
    return dropped;
  });
}
