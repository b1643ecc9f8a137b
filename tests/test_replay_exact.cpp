// The README's claim "search states = replay", checked directly: for every shipped
// model, with Euler and RK4, the exact states the search stored at a plan's nodes
// (Plan::node_states) are the states that an independent re-integration of the
// plan's controls reaches at every control boundary, bit for bit. The
// re-integration is written out here (explicit per-coordinate Euler / RK4 loops
// calling the model's derivative(), in integrate.hpp's operation order), not
// sbmpc::simulate(), which made plan.trajectory. Also: the distance cost equals
// the replayed path length; every replayed segment is one the search itself
// collision-checked (a recording checker); after plain plans, plans with state
// replacements, and on_world_changed() + replan() repairs.
#include "brute_force_balls.hpp"
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/models.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

using sbmpc::Vec;

namespace {

/// Wraps BruteForceBalls and records every segment the planner asks about. With
/// ByPath it also answers path_free() (each segment of the polyline, recorded), so
/// the planner checks an edge's segments a chunk at a time and, for a model with a
/// lane derivative (Kinematic2D), integrates its samples in lockstep (lane rollouts).
template <int P, bool ByPath = false>
struct RecordingBalls {
  const BruteForceBalls<P>* inner = nullptr;
  mutable std::vector<std::array<double, 2 * P>> segments;
  [[nodiscard]] bool point_free(const Vec<P>& p) const { return inner->point_free(p); }
  [[nodiscard]] bool segment_free(const Vec<P>& a, const Vec<P>& b) const {
    std::array<double, 2 * P> k;
    for (int i = 0; i < P; ++i) {
      k[static_cast<std::size_t>(i)] = a[i];
      k[static_cast<std::size_t>(P + i)] = b[i];
    }
    segments.push_back(k);
    return inner->segment_free(a, b);
  }
  [[nodiscard]] bool path_free(std::span<const Vec<P>> points) const
    requires ByPath
  {
    bool free = true;
    for (std::size_t i = 1; i < points.size(); ++i) free = segment_free(points[i - 1], points[i]) && free;
    return free;
  }
};
static_assert(sbmpc::CollisionChecker<RecordingBalls<2>, 2> && sbmpc::CollisionChecker<RecordingBalls<3>, 3>);
static_assert(!sbmpc::PathCollisionChecker<RecordingBalls<2>, 2> && sbmpc::PathCollisionChecker<RecordingBalls<2, true>, 2>);
static_assert(sbmpc::Sbmpo<sbmpc::models::Kinematic2D, RecordingBalls<2, true>>::lane_rollouts &&
              !sbmpc::Sbmpo<sbmpc::models::Kinematic2D, RecordingBalls<2>>::lane_rollouts &&
              sbmpc::Sbmpo<sbmpc::models::Kinematic3D, RecordingBalls<3, true>>::lane_rollouts);

/// One integration step, a second implementation of integrate.hpp's formulas:
/// explicit loops over the coordinates, same operation order (bit-exact).
template <class M>
Vec<M::state_dim> step(const M& m, sbmpc::Integrator method, const Vec<M::state_dim>& x,
                       const Vec<M::input_dim>& u, double dt) {
  constexpr int S = M::state_dim;
  Vec<S> out;
  if (method == sbmpc::Integrator::euler) {
    const Vec<S> d = m.derivative(x, u);
    for (int i = 0; i < S; ++i) out[i] = x[i] + dt * d[i];  // x + T f(x, u)
    return out;
  }
  const double half = 0.5 * dt;
  Vec<S> y;
  const Vec<S> k1 = m.derivative(x, u);
  for (int i = 0; i < S; ++i) y[i] = x[i] + half * k1[i];
  const Vec<S> k2 = m.derivative(y, u);
  for (int i = 0; i < S; ++i) y[i] = x[i] + half * k2[i];
  const Vec<S> k3 = m.derivative(y, u);
  for (int i = 0; i < S; ++i) y[i] = x[i] + dt * k3[i];
  const Vec<S> k4 = m.derivative(y, u);
  const double sixth = dt / 6.0;
  for (int i = 0; i < S; ++i) out[i] = x[i] + sixth * (((k1[i] + 2.0 * k2[i]) + 2.0 * k3[i]) + k4[i]);
  return out;
}

struct Totals {
  int plans = 0;
  std::size_t state_changes = 0;
  std::size_t segments_checked = 0;
};

/// Replays `plan` independently and requires: node_states[k] == the replayed state at
/// control boundary k (bit for bit), the trajectory equal to the replay, every replayed
/// segment among those the search collision-checked and free by brute force, bounds,
/// guard, goal entered at the last step only, cost == path length (distance cost).
template <class M, class Rec>
void require_exact(const M& m, const BruteForceBalls<M::position_dim>& world,
                   const Rec& rec, const sbmpc::Problem<M>& pr,
                   const sbmpc::Settings<M::state_dim>& s, const sbmpc::Plan<M::state_dim, M::input_dim>& plan) {
  constexpr int S = M::state_dim;
  constexpr int P = M::position_dim;
  INFO(sbmpc::to_string(plan.status) << " after " << plan.expansions << " expansions");
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  REQUIRE_FALSE(plan.controls.empty());
  REQUIRE(plan.node_states.size() == plan.controls.size() + 1);
  REQUIRE(plan.node_states.front() == pr.start);
  const double dt = s.integration_step;
  const long per_edge = std::lround(s.control_period / dt);
  std::vector<Vec<S>> replay{pr.start};
  Vec<S> x = pr.start;
  for (std::size_t k = 0; k < plan.controls.size(); ++k) {
    const auto& c = plan.controls[k];
    const long n = std::lround(c.duration / dt);
    REQUIRE(std::abs(static_cast<double>(n) * dt - c.duration) <= 1e-9 * c.duration);
    REQUIRE(n >= 1);
    REQUIRE(n <= per_edge);
    if (k + 1 < plan.controls.size()) REQUIRE(n == per_edge);  // only the goal-entering control is shorter
    for (long i = 0; i < n; ++i) {
      x = step(m, s.integrator, x, c.input, dt);
      replay.push_back(x);
    }
    INFO("control boundary " << k + 1 << " of " << plan.controls.size() << ", max |difference| "
                             << (x - plan.node_states[k + 1]).cwiseAbs().maxCoeff());
    REQUIRE(x == plan.node_states[k + 1]);  // bit for bit, not Approx
  }
  REQUIRE(replay.size() == plan.trajectory.size());
  for (std::size_t i = 0; i < replay.size(); ++i) REQUIRE(replay[i] == plan.trajectory[i].state);

  std::vector<std::array<double, 2 * P>> checked = rec.segments;
  std::sort(checked.begin(), checked.end());
  double length = 0.0;
  REQUIRE(world.point_free(m.position(replay.front())));
  for (std::size_t i = 0; i < replay.size(); ++i) {
    REQUIRE(pr.state_bounds.contains(replay[i]));
    if constexpr (sbmpc::GuardedModel<M>) REQUIRE(m.valid(replay[i]));
    const Vec<P> b = m.position(replay[i]);
    if (i + 1 < replay.size()) REQUIRE_FALSE(pr.goal.contains(b));
    if (i == 0) continue;
    const Vec<P> a = m.position(replay[i - 1]);
    std::array<double, 2 * P> key;
    for (int j = 0; j < P; ++j) {
      key[static_cast<std::size_t>(j)] = a[j];
      key[static_cast<std::size_t>(P + j)] = b[j];
    }
    INFO("segment " << i << " of " << replay.size() - 1);
    REQUIRE(std::binary_search(checked.begin(), checked.end(), key));  // the search checked exactly this segment
    REQUIRE(world.segment_free(a, b));
    length += (b - a).norm();
  }
  REQUIRE(pr.goal.contains(m.position(replay.back())));
  for (const auto& c : plan.controls) REQUIRE(pr.input_bounds.contains(c.input));
  CHECK(std::abs(plan.cost - length) <= 1e-9 * length);             // distance cost = replayed length
  CHECK(std::abs(plan.cost - plan.path_length) <= 1e-9 * length);
}

/// Plan, then add a ball on the path (on_world_changed + replan), then remove one
/// (on_world_changed + replan); every successful plan must replay exactly.
template <class M, bool ByPath = false>
Totals run_scene(const M& m, sbmpc::Settings<M::state_dim> s, const sbmpc::Problem<M>& pr,
                 BruteForceBalls<M::position_dim> world, double reach, double added_radius) {
  constexpr int P = M::position_dim;
  using Rec = RecordingBalls<P, ByPath>;
  Totals t;
  s.time_limit = 0.0;  // budgets in expansions only
  Rec rec{&world, {}};
  sbmpc::Sbmpo<M, Rec> planner(m, rec, s);
  auto plan = planner.plan(pr);
  INFO("plan: " << planner.stats().state_changes << " state changes, " << plan.nodes << " nodes");
  require_exact(m, world, rec, pr, s, plan);
  REQUIRE(planner.check_invariants().empty());
  ++t.plans;
  t.state_changes += planner.stats().state_changes;

  // An obstacle onto the middle of the current path.
  const Vec<P> mid = m.position(plan.trajectory[plan.trajectory.size() / 2].state);
  REQUIRE((mid - m.position(pr.start)).norm() > added_radius + 0.5);
  REQUIRE((mid - pr.goal.position).norm() > added_radius + pr.goal.radius + 0.5);
  world.balls.push_back({mid, added_radius});
  Eigen::AlignedBox<double, P> region(mid.array() - added_radius, mid.array() + added_radius);
  planner.on_world_changed(region, reach);
  plan = planner.replan();
  {
    INFO("after adding a ball at " << mid.transpose() << ": " << planner.stats().state_changes << " state changes");
    require_exact(m, world, rec, pr, s, plan);
    REQUIRE(planner.check_invariants().empty());
  }
  ++t.plans;
  t.state_changes += planner.stats().state_changes;

  // Remove the first original ball again.
  const auto gone = world.balls.front();
  world.balls.erase(world.balls.begin());
  planner.on_world_changed({gone.c.array() - gone.r, gone.c.array() + gone.r}, reach);
  plan = planner.replan();
  {
    INFO("after removing the ball at " << gone.c.transpose());
    require_exact(m, world, rec, pr, s, plan);
    REQUIRE(planner.check_invariants().empty());
  }
  ++t.plans;
  t.state_changes += planner.stats().state_changes;
  t.segments_checked = rec.segments.size();
  return t;
}

const auto integrators = {sbmpc::Integrator::euler, sbmpc::Integrator::rk4};

}  // namespace

TEST_CASE("replay exact: Kinematic2D node states are the re-integrated states", "[replay][exact][kinematic2d]") {
  const sbmpc::models::Kinematic2D m;
  const sbmpc::Integrator integ = GENERATE(values(integrators));
  INFO(sbmpc::to_string(integ));
  auto s = sbmpc::default_settings(m);  // Table 4.2
  s.integrator = integ;
  s.max_expansions = 20000;
  BruteForceBalls<2> world;
  world.balls = {{Vec<2>(4, 4), 1.0}, {Vec<2>(2, 6), 0.8}, {Vec<2>(7, 3), 0.8}};
  const auto pr = sbmpc::default_problem(m, Vec<3>(0, 0, 0.3), {Vec<2>(9, 8), 0.5});
  const Totals t = run_scene(m, s, pr, world, 2.5, 0.7);
  CHECK(t.plans == 3);
  CHECK(t.state_changes > 0);
  // The same scene checked by path: with Euler the search integrates its samples in
  // lockstep (lane rollouts), whose states must replay just as exactly. Branching 10
  // and 7 (lane groups and a sample left over), 100 steps per edge (chunks of 4 to 64).
  const int branching = GENERATE(10, 7);
  const double dt = GENERATE(0.1, 0.01);
  INFO("by path, branching " << branching << ", integration step " << dt);
  s.branching = branching;
  s.integration_step = dt;
  const Totals tp = run_scene<sbmpc::models::Kinematic2D, true>(m, s, pr, world, 2.5, 0.7);
  CHECK(tp.plans == 3);
}

TEST_CASE("replay exact: Kinematic3D node states are the re-integrated states", "[replay][exact][kinematic3d]") {
  const sbmpc::models::Kinematic3D m;
  const sbmpc::Integrator integ = GENERATE(values(integrators));
  INFO(sbmpc::to_string(integ));
  auto s = sbmpc::default_settings(m);
  s.integrator = integ;
  s.grid_resolution = m.grid_resolution(0.5);
  s.g_weight = 1.0;
  s.max_expansions = 20000;
  BruteForceBalls<3> world;
  world.balls = {{Vec<3>(4, 4, -10.5), 1.2}, {Vec<3>(6, 3, -11), 0.7}};
  Vec<6> start;
  start << 0, 0, -10, 0, 0, std::atan2(8.0, 8.0);
  const auto pr = sbmpc::default_problem(m, start, {Vec<3>(8, 8, -11), 0.5});
  const Totals t = run_scene(m, s, pr, world, 2.5, 0.6);
  CHECK(t.plans == 3);
  CHECK(t.state_changes > 0);
  // By path: with Euler, lane rollouts (Kinematic3D's lane derivative and guard); branching 25
  // (twelve pairs and one sample alone) and 24.
  const int branching = GENERATE(25, 24);
  INFO("by path, branching " << branching);
  s.branching = branching;
  const Totals tp = run_scene<sbmpc::models::Kinematic3D, true>(m, s, pr, world, 2.5, 0.6);
  CHECK(tp.plans == 3);
}

TEMPLATE_TEST_CASE("replay exact: NPS AUV II node states are the re-integrated states", "[replay][exact][nps]",
                   sbmpc::models::NpsAuv2Decoupled, sbmpc::models::NpsAuv2Full) {
  const TestType m;
  const sbmpc::Integrator integ = GENERATE(values(integrators));
  INFO(sbmpc::to_string(integ));
  auto s = sbmpc::default_settings(m);  // Table 4.7: B 20, grid 0.5, T 0.5 s, period 10 s, g + 1.2 h
  s.integrator = integ;
  s.max_expansions = 3000;
  BruteForceBalls<3> world;
  world.balls = {{Vec<3>(22, 0, -10), 4.0}, {Vec<3>(30, 8, -10), 3.0}};
  Vec<12> start = Vec<12>::Zero();
  start[0] = 1.0;  // surge [m/s]
  start[8] = -10.0;
  const auto pr = sbmpc::default_problem(m, start, {Vec<3>(45, 0, -10), 2.0});
  const Totals t = run_scene(m, s, pr, world, 25.0, 2.0);
  CHECK(t.plans == 3);
  CHECK(t.state_changes > 0);
  // By path: with Euler, lane rollouts (the NPS lane derivative, the full model's lane
  // guard); branching 20 (ten pairs) and 15 (seven pairs and one sample alone).
  const int branching = GENERATE(20, 15);
  INFO("by path, branching " << branching);
  s.branching = branching;
  const Totals tp = run_scene<TestType, true>(m, s, pr, world, 25.0, 2.0);
  CHECK(tp.plans == 3);
}
