// The model contract (include/sbmpc/base/model.hpp) checked for every shipped
// model, generated from sbmpc::models::ShippedModels: static dimensions and
// name, the documented state layout (README "Models and conventions"), default
// bounds, the default settings (Tables 4.2 / 4.7, grid on position only), the
// derivative (finite, deterministic, translation invariant, position rate of
// the documented speed), RK4 convergence order, the guard, and plan -> replay
// exactness on a small scene. Plus the concept archetypes (tests/archetypes.hpp):
// a model and a checker with only the required members plan with Sbmpo.
//
// What the documentation says about each model is written down once, in
// Doc<M> below; adding a model to ShippedModels without a Doc<M> does not compile.
#include "archetypes.hpp"
#include "brute_force_balls.hpp"
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/models.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

using sbmpc::Vec;
namespace models = sbmpc::models;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

/// The documented facts about one model, and a small scene it must plan.
template <class M>
struct Doc;

template <>
struct Doc<models::Kinematic2D> {
  static constexpr std::string_view name = "kinematic2d";
  static constexpr int state_dim = 3, input_dim = 2, position_dim = 2;
  static constexpr int position_at = 0;  ///< state [x y psi]
  static constexpr int pitch_at = -1;    ///< no pitch, no guard
  static constexpr bool guarded = false;
  // Table 4.2: B = 10, grid 0.1 m, T = 0.1 s, control period 1 s, f = 0.8 g + h.
  static constexpr int branching = 10;
  static constexpr double grid = 0.1, step = 0.1, period = 1.0, g_weight = 0.8, h_weight = 1.0;
  static constexpr double rk4_step = 2.0;  ///< RK4 convergence check step [s]
  /// |d position / dt| = |u| (eq. 4.1).
  static double speed(const Vec<3>& /*x*/, const Vec<2>& u) { return std::abs(u[0]); }
  static Vec<3> start() { return {0.0, 0.0, 0.3}; }
  static sbmpc::Goal<2> goal() { return {Vec<2>(9.0, 8.0), 0.5}; }
  static BruteForceBalls<2> world() { return {{{Vec<2>(4.0, 4.0), 1.0}, {Vec<2>(7.0, 3.0), 0.8}}}; }
};

template <>
struct Doc<models::Kinematic3D> {
  static constexpr std::string_view name = "kinematic3d";
  static constexpr int state_dim = 6, input_dim = 6, position_dim = 3;
  static constexpr int position_at = 0;  ///< state [x y z phi theta psi]
  static constexpr int pitch_at = 4;
  static constexpr bool guarded = true;
  // Sec. 4.2: B = 25, grid 0.1 m, T = 0.1 s, control period 1 s; Table 4.2's weights.
  static constexpr int branching = 25;
  static constexpr double grid = 0.1, step = 0.1, period = 1.0, g_weight = 0.8, h_weight = 1.0;
  static constexpr double rk4_step = 0.8;
  /// |d position / dt| = |(u, v, w)| (J1 of eq. 2.10 is a rotation).
  static double speed(const Vec<6>& /*x*/, const Vec<6>& u) { return u.head<3>().norm(); }
  static Vec<6> start() {
    Vec<6> s;
    s << 0.0, 0.0, -10.0, 0.0, 0.0, std::atan2(6.0, 6.0);
    return s;
  }
  static sbmpc::Goal<3> goal() { return {Vec<3>(6.0, 6.0, -10.5), 0.5}; }
  static BruteForceBalls<3> world() { return {{{Vec<3>(3.0, 3.0, -10.5), 0.8}, {Vec<3>(5.0, 2.0, -10.0), 0.6}}}; }
};

/// Both NPS AUV II models: state [u v w p q r x y z phi theta psi], Table 4.7.
struct DocNps {
  static constexpr int state_dim = 12, input_dim = 5, position_dim = 3;
  static constexpr int position_at = 6;
  static constexpr int pitch_at = 10;
  // Table 4.7: B = 20, grid 0.5 m, T = 0.5 s, control period 10 s, f = g + 1.2 h.
  static constexpr int branching = 20;
  static constexpr double grid = 0.5, step = 0.5, period = 10.0, g_weight = 1.0, h_weight = 1.2;
  static constexpr double rk4_step = 0.25;
  /// |d position / dt| = |(u, v, w)| (J1 of eq. 2.7 is a rotation).
  static double speed(const Vec<12>& x, const Vec<5>& /*u*/) { return x.head<3>().norm(); }
  /// 1 m/s surge at 10 m depth, the goal 50 m ahead behind two spheres.
  static Vec<12> start() {
    Vec<12> s = Vec<12>::Zero();
    s[0] = 1.0;
    s[8] = -10.0;
    return s;
  }
  static sbmpc::Goal<3> goal() { return {Vec<3>(50.0, 0.0, -10.0), 2.0}; }
  static BruteForceBalls<3> world() { return {{{Vec<3>(22.0, 0.0, -10.0), 4.0}, {Vec<3>(34.0, 6.0, -10.0), 3.0}}}; }
};
template <>
struct Doc<models::NpsAuv2Decoupled> : DocNps {
  static constexpr std::string_view name = "nps_auv2_decoupled";
  static constexpr bool guarded = false;
};
template <>
struct Doc<models::NpsAuv2Full> : DocNps {
  static constexpr std::string_view name = "nps_auv2_full";
  static constexpr bool guarded = true;
};

template <class M>
struct Random {
  std::mt19937_64 rng{20110601};
  sbmpc::Bounds<M::state_dim> sb = M().default_state_bounds();
  sbmpc::Bounds<M::input_dim> ib = M().default_input_bounds();
  template <int N>
  Vec<N> in(const sbmpc::Bounds<N>& b) {
    Vec<N> v;
    for (int i = 0; i < N; ++i) v[i] = std::uniform_real_distribution<double>(b.min[i], b.max[i])(rng);
    return v;
  }
  Vec<M::state_dim> state() { return in(sb); }
  Vec<M::input_dim> input() { return in(ib); }
};

constexpr int samples = 200;

}  // namespace

using Shipped = models::ShippedModels::Tuple;

TEMPLATE_LIST_TEST_CASE("model contract: dimensions and name", "[contract]", Shipped) {
  using M = TestType;
  using D = Doc<M>;
  STATIC_REQUIRE(sbmpc::DynamicsModel<M>);
  STATIC_REQUIRE(M::state_dim == D::state_dim);
  STATIC_REQUIRE(M::input_dim == D::input_dim);
  STATIC_REQUIRE(M::position_dim == D::position_dim);
  STATIC_REQUIRE(D::position_at >= 0 && D::position_at + D::position_dim <= D::state_dim);
  STATIC_REQUIRE(M::position_at == D::position_at);  // what InCurrent<M> adds the current to
  STATIC_REQUIRE(sbmpc::GuardedModel<M> == D::guarded);
  STATIC_REQUIRE(sbmpc::TunedModel<M> && sbmpc::GridAwareModel<M>);  // every shipped model carries its tuning
  REQUIRE_FALSE(M::name.empty());
  REQUIRE(M::name == D::name);
}

TEST_CASE("model contract: names are unique, in the scenario format's order", "[contract]") {
  std::vector<std::string_view> names;
  std::apply([&](auto... m) { (names.push_back(decltype(m)::name), ...); }, Shipped{});
  REQUIRE(names.size() == models::ShippedModels::size);
  REQUIRE(names == std::vector<std::string_view>{"kinematic2d", "kinematic3d", "nps_auv2_decoupled", "nps_auv2_full"});
  REQUIRE(std::set<std::string_view>(names.begin(), names.end()).size() == names.size());
}

TEMPLATE_LIST_TEST_CASE("model contract: position is the documented slice of the state", "[contract]", Shipped) {
  using M = TestType;
  using D = Doc<M>;
  const M m;
  for (const double scale : {1.0, -2.5}) {
    Vec<M::state_dim> x;
    for (int i = 0; i < M::state_dim; ++i) x[i] = scale * (100.0 + i);  // distinct entries
    const Vec<M::position_dim> p = m.position(x);
    INFO("position " << p.transpose() << " of probe " << x.transpose());
    for (int i = 0; i < M::position_dim; ++i) REQUIRE(p[i] == x[D::position_at + i]);
  }
}

TEMPLATE_LIST_TEST_CASE("model contract: default bounds", "[contract]", Shipped) {
  using M = TestType;
  const M m;
  const auto sb = m.default_state_bounds();
  const auto ib = m.default_input_bounds();
  // Tables 4.5 / 4.6 and section 4.1.1 bound every state and input coordinate.
  REQUIRE(sb.finite());
  REQUIRE(ib.finite());  // inputs are sampled from this box
  for (int i = 0; i < M::state_dim; ++i) REQUIRE(sb.min[i] <= sb.max[i]);
  for (int i = 0; i < M::input_dim; ++i) REQUIRE(ib.min[i] < ib.max[i]);
  // The sampled box lies in the input bounds and is not a single point.
  const auto sampled = sbmpc::sampling_bounds(m, ib);
  bool spread = false;
  for (int i = 0; i < M::input_dim; ++i) {
    REQUIRE(sampled.min[i] >= ib.min[i]);
    REQUIRE(sampled.max[i] <= ib.max[i]);
    REQUIRE(sampled.min[i] <= sampled.max[i]);
    spread = spread || sampled.min[i] < sampled.max[i];
  }
  REQUIRE(spread);
  const auto problem = sbmpc::default_problem(m, Doc<M>::start(), Doc<M>::goal());
  REQUIRE(problem.state_bounds.contains(Doc<M>::start()));
  REQUIRE_NOTHROW(sbmpc::validate(m, problem, sbmpc::FreeSpace{}, sbmpc::default_settings(m)));
}

TEMPLATE_LIST_TEST_CASE("model contract: default settings are the documented tables", "[contract]", Shipped) {
  using M = TestType;
  using D = Doc<M>;
  const M m;
  const sbmpc::Settings<M::state_dim> s = sbmpc::default_settings(m);
  REQUIRE_NOTHROW(sbmpc::validate(s));
  CHECK(s.branching == D::branching);
  CHECK(s.integration_step == D::step);
  CHECK(s.control_period == D::period);
  CHECK(s.g_weight == D::g_weight);
  CHECK(s.h_weight == D::h_weight);
  CHECK(s.integrator == sbmpc::Integrator::euler);  // the dissertation's integrator
  REQUIRE(s.grid_resolution.has_value());
  REQUIRE(m.default_settings().grid_resolution.has_value());
  CHECK(*m.default_settings().grid_resolution == *s.grid_resolution);
  // The grid covers the position coordinates only, with the documented cell size;
  // default_grid_resolution(m, r) maps any r the same way.
  const Vec<M::state_dim> any = sbmpc::default_grid_resolution(m, 0.7);
  for (int i = 0; i < M::state_dim; ++i) {
    const bool pos = i >= D::position_at && i < D::position_at + D::position_dim;
    INFO("coordinate " << i);
    CHECK((*s.grid_resolution)[i] == (pos ? D::grid : 0.0));
    CHECK(any[i] == (pos ? 0.7 : 0.0));
  }
  // The planner built without settings uses exactly these.
  const sbmpc::FreeSpace free;
  const sbmpc::Sbmpo<M, sbmpc::FreeSpace> planner(m, free);
  CHECK(planner.settings().branching == s.branching);
  CHECK(*planner.settings().grid_resolution == *s.grid_resolution);
  CHECK(planner.settings().control_period == s.control_period);
}

TEMPLATE_LIST_TEST_CASE("model contract: derivative is finite, deterministic and translation invariant",
                        "[contract]", Shipped) {
  using M = TestType;
  using D = Doc<M>;
  const M m;
  Random<M> rnd;
  for (int k = 0; k < samples; ++k) {
    const auto x = rnd.state();
    const auto u = rnd.input();
    const auto d = m.derivative(x, u);
    INFO("x " << x.transpose() << "\nu " << u.transpose() << "\nf " << d.transpose());
    REQUIRE(d.allFinite());
    REQUIRE(m.derivative(x, u) == d);  // bit for bit
    // None of the shipped vehicles' dynamics depends on where it is.
    auto shifted = x;
    shifted.template segment<M::position_dim>(D::position_at).array() += 17.25;
    REQUIRE(m.derivative(shifted, u) == d);
    // The position rate has the documented speed (kinematics are rotations).
    const double rate = d.template segment<M::position_dim>(D::position_at).norm();
    const double speed = D::speed(x, u);
    REQUIRE(std::abs(rate - speed) <= 1e-12 * std::max(1.0, speed));
  }
}

TEMPLATE_LIST_TEST_CASE("model contract: the RK4 step converges with order 4", "[contract]", Shipped) {
  using M = TestType;
  const M m;
  if constexpr (sbmpc::DiscreteStepModel<M>) {
    SUCCEED("discrete model: integrate_step uses its own step()");
  } else {
    // One RK4 step of h and two of h/2 against 256 steps of h/256: global error
    // C h^4 per unit time, so error(h) / error(h/2) -> 16 (Euler-like, order 1 or 2,
    // would give 2 or 4). Samples whose error is at round-off level are skipped.
    using sbmpc::Integrator;
    const double h = Doc<M>::rk4_step;
    Random<M> rnd;
    std::vector<double> ratios;
    for (int k = 0; k < 50; ++k) {
      const auto x = rnd.state();
      const auto u = rnd.input();
      auto ref = x;
      for (int i = 0; i < 256; ++i) ref = sbmpc::integrate_step<Integrator::rk4>(m, ref, u, h / 256.0);
      const auto one = sbmpc::integrate_step<Integrator::rk4>(m, x, u, h);
      const auto two = sbmpc::integrate_step<Integrator::rk4>(
          m, sbmpc::integrate_step<Integrator::rk4>(m, x, u, 0.5 * h), u, 0.5 * h);
      const double e1 = (one - ref).norm(), e2 = (two - ref).norm();
      if (!(e2 > 1e-11 * (1.0 + x.norm()))) continue;
      INFO("x " << x.transpose() << "\nu " << u.transpose() << "\nerrors " << e1 << ", " << e2);
      CHECK(e1 / e2 > 10.0);
      CHECK(e1 / e2 < 32.0);
      ratios.push_back(e1 / e2);
    }
    REQUIRE(ratios.size() >= 10);
    std::sort(ratios.begin(), ratios.end());
    const double median = ratios[ratios.size() / 2];
    INFO(ratios.size() << " samples, error ratios " << ratios.front() << " .. " << ratios.back());
    CHECK(median > 14.5);
    CHECK(median < 18.5);
  }
}

TEMPLATE_LIST_TEST_CASE("model contract: the guard rejects +-90 deg pitch", "[contract]", Shipped) {
  using M = TestType;
  using D = Doc<M>;
  if constexpr (sbmpc::GuardedModel<M>) {
    const M m;
    auto x = D::start();
    x[D::pitch_at] = 0.0;
    REQUIRE(m.valid(x));
    for (const double pitch : {90.0 * deg, -90.0 * deg, std::nan("")}) {
      x[D::pitch_at] = pitch;
      INFO("pitch " << pitch);
      REQUIRE_FALSE(m.valid(x));
    }
    // The guard's margin lies inside (0, 90) deg: 1 deg is fine.
    x[D::pitch_at] = 1.0 * deg;
    REQUIRE(m.valid(x));
  } else {
    STATIC_REQUIRE(D::pitch_at < 0 || !D::guarded);
  }
}

TEMPLATE_LIST_TEST_CASE("model contract: a plan replays exactly and verifies", "[contract]", Shipped) {
  using M = TestType;
  using D = Doc<M>;
  const M m;
  const auto world = D::world();
  auto s = sbmpc::default_settings(m);  // the documented tuning
  s.max_expansions = 5000;
  s.time_limit = 0.0;  // budget in expansions only
  const auto problem = sbmpc::default_problem(m, D::start(), D::goal());
  REQUIRE_FALSE(world.segment_free(m.position(problem.start), problem.goal.position));  // a ball is in the way
  sbmpc::Sbmpo<M, BruteForceBalls<M::position_dim>> planner(m, world, s);
  const auto plan = planner.plan(problem);
  INFO(sbmpc::to_string(plan.status) << " after " << plan.expansions << " expansions");
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  REQUIRE(planner.check_invariants().empty());
  REQUIRE(plan.controls.size() >= 2);  // the goal is a few control periods away
  REQUIRE(plan.node_states.size() == plan.controls.size() + 1);

  const auto replay = sbmpc::simulate(m, s.integrator, s.integration_step, problem.start, plan.controls);
  std::size_t at = 0;  // trajectory index of the current control boundary
  for (std::size_t k = 0; k < plan.node_states.size(); ++k) {
    INFO("control boundary " << k);
    REQUIRE(at < replay.size());
    REQUIRE(replay[at].state == plan.node_states[k]);  // bit for bit
    if (k < plan.controls.size())
      at += static_cast<std::size_t>(sbmpc::steps_in(plan.controls[k].duration, s.integration_step));
  }
  REQUIRE(at + 1 == replay.size());
  const sbmpc::PlanCheck check = sbmpc::verify_plan(m, world, problem, s, plan);
  CHECK(check.replays);
  CHECK(check.inputs_in_bounds);
  CHECK(check.states_in_bounds);
  CHECK(check.collision_free);
  CHECK(check.reaches_goal);
  CHECK(std::abs(plan.cost - plan.path_length) <= 1e-9 * plan.path_length);  // distance cost
}

TEMPLATE_LIST_TEST_CASE("model contract: an edge of the search graph is 32 bytes", "[contract][memory]", Shipped) {
  // Edges dominate the graph's memory (up to B per expansion); an edge keeps a
  // 17-bit tag of its end state, not the state, so its size does not grow with the model.
  using Planner = sbmpc::Sbmpo<TestType, BruteForceBalls<TestType::position_dim>>;
  STATIC_REQUIRE(Planner::edge_bytes() == 32);
  STATIC_REQUIRE(Planner::node_bytes() >= sizeof(typename Planner::State));
}

TEST_CASE("model contract: the archetypes are all a user needs", "[contract][archetype]") {
  using archetypes::ArchetypeChecker;
  using archetypes::ArchetypeModel;
  const ArchetypeModel m(1.5);
  const ArchetypeChecker disc(Vec<2>(3.0, 3.0), 1.0);

  // Without default_settings() or grid_resolution(): Table 4.2, grid 0.1 on every coordinate.
  const auto s = sbmpc::default_settings(m);
  CHECK(s.branching == 10);
  CHECK(s.integration_step == 0.1);
  CHECK(s.control_period == 1.0);
  CHECK(s.g_weight == 0.8);
  CHECK(s.h_weight == 1.0);
  REQUIRE(s.grid_resolution.has_value());
  CHECK(*s.grid_resolution == Vec<3>::Constant(0.1));
  CHECK(sbmpc::default_grid_resolution(m, 0.3) == Vec<3>::Constant(0.3));
  const auto ib = m.default_input_bounds();
  CHECK(sbmpc::sampling_bounds(m, ib).min == ib.min);
  CHECK(sbmpc::sampling_bounds(m, ib).max == ib.max);

  sbmpc::Sbmpo<ArchetypeModel, ArchetypeChecker> planner(m, disc);
  REQUIRE(planner.settings().grid_resolution == s.grid_resolution);
  const auto problem = sbmpc::default_problem(m, Vec<3>(0.0, 0.0, 0.8), {Vec<2>(6.0, 5.0), 0.5});
  const auto plan = planner.plan(problem);
  INFO(sbmpc::to_string(plan.status) << " after " << plan.expansions << " expansions");
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  REQUIRE(planner.check_invariants().empty());
  REQUIRE(static_cast<bool>(sbmpc::verify_plan(m, disc, problem, planner.settings(), plan)));
  REQUIRE(plan.node_states.back() == plan.trajectory.back().state);
}
