// NMPC baselines (section 4.1): the shrinking-horizon NLP's analytic
// gradients, the genetic algorithm on known problems, and MPC_SQ / MPC_GA1 /
// MPC_GA2 closed loops judged by judge().
#include "baselines/ga.hpp"
#include "baselines/nmpc.hpp"

#include <sbmpc/collision/world.hpp>
#include <sbmpc/io/scenario.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <numbers>
#include <random>

using namespace sbmpc::baselines;
using sbmpc::Vec;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

/// Start (0, 0, 0), goal (20, 20), Table 4.2 steps, default bounds, the given circles.
struct TestProblem : OwnedProblem {
  explicit TestProblem(std::vector<Circle> circles = {}, int horizon = 16)
      : OwnedProblem(Vec<3>(0, 0, 0), Vec<2>(20, 20), std::move(circles), horizon) {
    p.name = "test";
  }
};

double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

/// max over entries of |analytic - central difference| / max(1, |analytic row|_inf).
template <class F>
double gradient_error(F&& f, std::vector<double> v, int outputs, const std::vector<double>& analytic) {
  const int n = static_cast<int>(v.size());
  std::vector<double> plus(outputs), minus(outputs);
  double worst = 0.0;
  for (int q = 0; q < n; ++q) {
    const double h = 1e-6 * std::max(1.0, std::abs(v[q]));
    const double v0 = v[q];
    v[q] = v0 + h;
    f(v, plus);
    v[q] = v0 - h;
    f(v, minus);
    v[q] = v0;
    for (int i = 0; i < outputs; ++i) {
      double row = 0.0;
      for (int k = 0; k < n; ++k) row = std::max(row, std::abs(analytic[static_cast<std::size_t>(i) * n + k]));
      const double fd = (plus[i] - minus[i]) / (2.0 * h);
      worst = std::max(worst, std::abs(analytic[static_cast<std::size_t>(i) * n + q] - fd) / std::max(1.0, row));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("NLP: analytic gradients of cost and constraints match central differences", "[nmpc][nlp]") {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    // Circles scattered around the start so plenty of obstacle constraints are active or close.
    std::vector<Circle> circles;
    for (int j = 0; j < 6; ++j) circles.push_back({Eigen::Vector2d(-4 + 12 * unit(rng), -4 + 12 * unit(rng)), 0.5 + unit(rng)});
    TestProblem t(circles, 8);
    // Near the state bounds sometimes so the x/y/psi bound constraints are in the set.
    const Vec<3> state(trial % 3 == 0 ? -4.0 : 4 * unit(rng), 4 * unit(rng), (trial % 4 == 1 ? 5.5 : 2 * unit(rng) - 1));
    const int periods = 1 + trial % 8;
    for (const int M : {1, 2, std::max(1, periods / 2), periods}) {
      ShrinkingHorizonNlp nlp(t.p, state, periods, M);
      const int n = nlp.variables(), m = nlp.constraints();
      REQUIRE(n == 2 * std::min(M, periods));
      REQUIRE(m > 0);
      std::vector<double> v(n);
      for (int q = 0; q < n; ++q) v[q] = nlp.lower()[q] + unit(rng) * (nlp.upper()[q] - nlp.lower()[q]);
      std::vector<double> grad(n), jac(static_cast<std::size_t>(m) * n), c(m);
      nlp.cost(v, grad);
      const double cost_err = gradient_error(
          [&](const std::vector<double>& x, std::vector<double>& out) { out[0] = nlp.cost(x); }, v, 1, grad);
      nlp.constraint_values(v, c, jac);
      const double cons_err = gradient_error(
          [&](const std::vector<double>& x, std::vector<double>& out) { nlp.constraint_values(x, out); }, v, m, jac);
      INFO("trial " << trial << " periods " << periods << " M " << M << " constraints " << m);
      CHECK(cost_err < 1e-5);
      CHECK(cons_err < 1e-5);
      // Evaluation with gradients reproduces the plain values.
      std::vector<double> c2(m);
      CHECK(nlp.evaluate(v, c2) == nlp.cost(v));
      CHECK(c2 == c);
    }
  }
}

TEST_CASE("NLP: prediction, cost and the constraint filter agree with a brute-force check", "[nmpc][nlp]") {
  std::mt19937_64 rng(11);
  std::vector<Circle> circles;
  for (int j = 0; j < 25; ++j) circles.push_back({Eigen::Vector2d(-3 + 26 * unit(rng), -3 + 26 * unit(rng)), 0.5 + unit(rng)});
  TestProblem t(circles, 12);
  const double half = 0.5 * 2.0 * 0.1;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec<3> state(-4 + 30 * unit(rng), -4 + 30 * unit(rng), -6 + 12 * unit(rng));
    const int periods = 1 + trial % 12, M = 1 + trial % 3;
    ShrinkingHorizonNlp nlp(t.p, state, periods, M);
    std::vector<double> v(nlp.variables());
    for (std::size_t q = 0; q < v.size(); ++q) v[q] = nlp.lower()[q] + unit(rng) * (nlp.upper()[q] - nlp.lower()[q]);
    const auto path = nlp.predict(v);
    REQUIRE(path.size() == static_cast<std::size_t>(10 * periods + 1));
    double worst = 0.0, J = 0.0;
    for (std::size_t n = 1; n < path.size(); ++n) {
      for (const auto& c : circles)
        worst = std::max(worst, std::sqrt(c.radius * c.radius + half * half) + 1e-5 - (path[n].head<2>() - c.center).norm());
      for (int d = 0; d < 3; ++d)
        worst = std::max({worst, t.p.state_bounds.min[d] + 1e-5 - path[n][d], path[n][d] - t.p.state_bounds.max[d] + 1e-5});
      if (n % 10 == 0) J += (t.p.goal - path[n].head<2>()).squaredNorm();
    }
    INFO("trial " << trial);
    CHECK(nlp.max_violation(v) == Approx(worst).margin(1e-9));
    CHECK(nlp.cost(v) == Approx(J).epsilon(1e-12));
  }
}

TEST_CASE("GA: minimizes a shifted sphere to the known optimum", "[nmpc][ga]") {
  const std::vector<double> a{1.234, -2.5, 0.75};
  GaProblem p;
  p.lower.assign(3, -5.0);
  p.upper.assign(3, 5.0);
  p.evaluate = [&](std::span<const double> x, std::span<double>) {
    double f = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) f += (x[i] - a[i]) * (x[i] - a[i]);
    return f;
  };
  GaSettings s;
  s.population = 20;
  s.generations = 150;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    s.seed = seed;
    const GaResult r = ga_minimize(p, s);
    INFO("seed " << seed << " f " << r.f);
    CHECK(r.feasible);
    CHECK(r.generations == 150);
    CHECK(r.evaluations == 20 + 150 * 18);  // elites are not re-evaluated
    CHECK(r.f < 1e-3);
    for (int i = 0; i < 3; ++i) CHECK(r.x[i] == Approx(a[i]).margin(0.03));
  }
}

TEST_CASE("GA: every evaluated individual respects the bounds", "[nmpc][ga]") {
  GaProblem p;
  p.lower = {0.0, -1.0, 10.0, -3.0};
  p.upper = {1.0, 1.0, 10.5, -2.0};
  bool outside = false;
  int calls = 0;
  // Optimum outside the box (pulls individuals against the bounds).
  p.evaluate = [&](std::span<const double> x, std::span<double>) {
    ++calls;
    for (std::size_t i = 0; i < x.size(); ++i) outside = outside || x[i] < p.lower[i] || x[i] > p.upper[i];
    return -x[0] + x[1] * x[1] + x[2] - x[3];
  };
  GaSettings s;
  s.population = 15;
  s.generations = 60;
  const GaResult r = ga_minimize(p, s);
  CHECK_FALSE(outside);
  CHECK(calls == r.evaluations);
  // optimum at the corner (1, 0, 10, -2)
  CHECK(r.x[0] == Approx(1.0).margin(0.02));
  CHECK(r.x[1] == Approx(0.0).margin(0.1));
  CHECK(r.x[2] == Approx(10.0).margin(0.02));
  CHECK(r.x[3] == Approx(-2.0).margin(0.02));
}

TEST_CASE("GA: finds the feasible optimum of a constrained problem", "[nmpc][ga]") {
  // minimize x + y  s.t.  x^2 + y^2 >= 1,  0 <= x, y <= 2: optima (1, 0) and (0, 1), f = 1.
  GaProblem p;
  p.lower = {0.0, 0.0};
  p.upper = {2.0, 2.0};
  p.constraints = 1;
  p.evaluate = [](std::span<const double> x, std::span<double> c) {
    c[0] = 1.0 - x[0] * x[0] - x[1] * x[1];
    return x[0] + x[1];
  };
  GaSettings s;
  s.population = 20;
  s.generations = 100;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    s.seed = seed;
    const GaResult r = ga_minimize(p, s);
    INFO("seed " << seed << " x " << r.x[0] << ", " << r.x[1] << " f " << r.f);
    REQUIRE(r.feasible);
    CHECK(1.0 - r.x[0] * r.x[0] - r.x[1] * r.x[1] <= s.constraint_tolerance);
    CHECK(r.f == Approx(1.0).margin(0.02));
    CHECK(std::min(r.x[0], r.x[1]) < 0.02);
  }
  // Deb's rule: with an infeasible-only start and a tiny budget the best is still the least violating.
  s.population = 4;
  s.generations = 0;
  s.elite_count = 1;
  const GaResult r0 = ga_minimize(p, s, {{0.1, 0.1}, {0.2, 0.2}, {0.3, 0.3}, {0.4, 0.4}});
  CHECK_FALSE(r0.feasible);
  CHECK(r0.x == std::vector<double>{0.4, 0.4});
  CHECK(r0.violation == Approx(1.0 - 0.32));
}

TEST_CASE("GA: deterministic for a fixed seed", "[nmpc][ga]") {
  GaProblem p;
  p.lower = {-3.0, -3.0};
  p.upper = {3.0, 3.0};
  p.constraints = 1;
  p.evaluate = [](std::span<const double> x, std::span<double> c) {
    c[0] = 0.5 - std::abs(x[0] - x[1]);
    return std::sin(3 * x[0]) + std::cos(2 * x[1]) + 0.1 * (x[0] * x[0] + x[1] * x[1]);
  };
  GaSettings s;
  s.population = 10;
  s.generations = 10;
  s.seed = 42;
  const GaResult a = ga_minimize(p, s), b = ga_minimize(p, s);
  CHECK(a.x == b.x);
  CHECK(a.f == b.f);
  CHECK(a.evaluations == b.evaluations);
  s.seed = 43;
  const GaResult c = ga_minimize(p, s);
  CHECK(c.x != a.x);
}

TEST_CASE("GA: stops at the time limit", "[nmpc][ga]") {
  GaProblem p;
  p.lower = {-1.0};
  p.upper = {1.0};
  p.evaluate = [](std::span<const double> x, std::span<double>) {
    const double t0 = cpu_seconds();  // ~1 ms of CPU per evaluation
    double acc = x[0];
    while (cpu_seconds() - t0 < 1e-3) acc = std::sin(acc) + x[0];
    return x[0] * x[0] + 1e-300 * acc;
  };
  GaSettings s;
  s.population = 10;
  s.generations = 100000;
  s.time_limit_s = 0.1;
  const double t0 = cpu_seconds();
  const GaResult r = ga_minimize(p, s);
  const double t = cpu_seconds() - t0;
  CHECK(r.time_limit_reached);
  CHECK(r.generations < 100000);
  CHECK(t >= 0.1);  // it does not stop before its limit (no upper time window: budgets, not speed)
}

namespace {

/// Shortest path at full speed (u = 2 m/s, |r| <= 15 deg/s => turning radius R = 2 / r_max)
/// from (0, 0, 0) to the 0.5 m disc around (20, 20): the Dubins-type "turn left on the circle
/// of radius R about (0, R) until heading at G, then straight" (tangent from G plus the arc).
double full_speed_shortest() {
  const double R = 2.0 / (15 * deg);
  const Eigen::Vector2d C(0, R), G(20, 20);
  const double dc = (G - C).norm(), tangent = std::sqrt(dc * dc - R * R);
  // final heading: direction C -> G plus the angle between C -> G and the tangent line
  const double phi = std::atan2(G.y() - C.y(), G.x() - C.x()) + std::atan2(R, tangent);
  return R * phi + tangent - 0.5;
}

}  // namespace

TEST_CASE("MPC_SQ reaches the goal on an obstacle-free problem, close to the shortest feasible path", "[nmpc][sq]") {
  TestProblem t({}, 16);
  std::vector<UpdateRecord> trace;
  const Run r = mpc_sq(t.p, {}, &trace);
  INFO("outcome " << r.outcome << " distance " << r.distance << " updates " << r.updates);
  REQUIRE(r.success);
  CHECK(r.outcome == "success");
  CHECK(r.updates == static_cast<int>(trace.size()));
  CHECK(r.updates <= 16);
  CHECK(r.first_update_s > 0.0);
  CHECK(r.total_s >= r.first_update_s);
  CHECK(r.controls.size() == static_cast<std::size_t>(r.updates));
  // Lower bound: no path reaches the 0.5 m goal disc in less than |G - start| - 0.5.
  const double straight = std::sqrt(800.0);
  CHECK(r.distance >= straight - 0.5 - 1e-9);
  // With M = 1 every prediction is one constant-input arc. The constant arc from (0, 0, 0)
  // through G is the quarter circle of radius 20 (r = 0.1 rad/s at 2 m/s, 15.7 s <= 16 s):
  // 10 pi m to G, about 0.5 m less to the disc. Re-optimizing every second can only
  // straighten it; it must not be worse than that arc, nor 10 % above the straight line.
  CHECK(r.distance <= 10 * std::numbers::pi - 0.5 + 0.05);
  CHECK(r.distance <= 1.10 * straight);
  // The verdict is judge()'s on the executed controls.
  const Run replay = judge(t.p, r.controls);
  CHECK(replay.success);
  CHECK(replay.distance == r.distance);
  CHECK(replay.path.size() == r.path.size());
  // Every update's solver result is a converged, feasible optimum.
  for (const auto& u : trace) {
    CHECK(u.converged);
    CHECK(u.max_violation <= 1e-6);
    CHECK(u.control_horizon == 1);
  }
}

TEST_CASE("MPC_SQ with M = N/2 (documented variant) nearly achieves the full-speed shortest path", "[nmpc][sq]") {
  const double shortest = full_speed_shortest();
  REQUIRE(shortest == Approx(28.5).margin(0.1));  // 6.76 m of arc + 22.24 m straight - 0.5 m
  TestProblem t({}, 16);
  SqpOptions o;
  o.control_horizon = 8;
  std::vector<UpdateRecord> trace;
  const Run r = mpc_sq(t.p, o, &trace);
  INFO("outcome " << r.outcome << " distance " << r.distance << " shortest " << shortest);
  REQUIRE(r.success);
  // Euler at 0.1 s and slower-but-tighter turns (u < 2) make a little shorter possible; the
  // cost is not path length, so allow 1 % above.
  CHECK(r.distance >= std::sqrt(800.0) - 0.5 - 1e-9);
  CHECK(r.distance <= 1.01 * shortest);
  REQUIRE(!trace.empty());
  CHECK(trace[0].control_horizon == 8);
  CHECK(trace.back().control_horizon == std::min(8, trace.back().periods));
}

TEST_CASE("MPC_SQ never enters a circle on the straight line; converged solutions are feasible", "[nmpc][sq]") {
  TestProblem t({{Eigen::Vector2d(10, 10), 2.0}}, 20);
  std::vector<UpdateRecord> trace;
  const Run r = mpc_sq(t.p, {}, &trace);
  INFO("outcome " << r.outcome << " distance " << r.distance << " updates " << r.updates);
  CHECK(r.outcome != "collision");
  for (const auto& x : r.path) CHECK((x.head<2>() - Eigen::Vector2d(10, 10)).norm() > 2.0);
  REQUIRE(!trace.empty());
  int converged = 0;
  for (const auto& u : trace) {
    if (!u.converged) continue;
    ++converged;
    // Re-check with an independently built NLP at the recorded state.
    ShrinkingHorizonNlp nlp(t.p, u.state, u.periods, u.control_horizon);
    REQUIRE(static_cast<int>(u.solution.size()) == nlp.variables());
    CHECK(nlp.max_violation(u.solution) <= 1e-6);
    for (std::size_t q = 0; q < u.solution.size(); ++q) {
      CHECK(u.solution[q] >= nlp.lower()[q]);
      CHECK(u.solution[q] <= nlp.upper()[q]);
    }
  }
  CHECK(converged > 0);
}

TEST_CASE("MPC_GA1 and MPC_GA2 reach the goal on an obstacle-free problem", "[nmpc][ga]") {
  TestProblem t({}, 16);
  for (const bool two : {false, true}) {
    GaOptions o = two ? mpc_ga2_options() : mpc_ga1_options();
    std::vector<UpdateRecord> trace;
    const Run r = mpc_ga(t.p, o, &trace);
    INFO((two ? "GA2" : "GA1") << " outcome " << r.outcome << " distance " << r.distance);
    CHECK(r.success);
    CHECK(r.updates <= 16);
    CHECK(r.distance >= std::sqrt(800.0) - 0.5 - 1e-9);
    REQUIRE(!trace.empty());
    CHECK(trace[0].control_horizon == (two ? 8 : 1));
    for (const auto& u : trace) CHECK(u.control_horizon == (two ? std::max(1, u.periods / 2) : 1));
    // Reproducible: same seed, same executed controls.
    const Run again = mpc_ga(t.p, o);
    REQUIRE(again.controls.size() == r.controls.size());
    for (std::size_t i = 0; i < r.controls.size(); ++i) CHECK(again.controls[i].input == r.controls[i].input);
  }
}

TEST_CASE("MPC_SQ per-update limits: CPU time limit and evaluation count stop SLSQP", "[nmpc][sq]") {
  TestProblem t({}, 16);
  SqpOptions o;
  o.time_limit_s = 0.0;  // forced stop at the first objective evaluation of every update
  std::vector<UpdateRecord> trace;
  const Run r = mpc_sq(t.p, o, &trace);
  REQUIRE(trace.size() == 16);
  for (const auto& u : trace) {
    CHECK(u.status == -5);  // NLOPT_FORCED_STOP
    CHECK(u.evaluations == 1);
    CHECK(u.solution == std::vector<double>{0.0, 0.0});  // nothing better than the standstill start
  }
  CHECK(r.outcome == "not_reached");
  CHECK(r.distance == 0.0);
  o = SqpOptions{};
  o.max_evaluations = 2;
  trace.clear();
  (void)mpc_sq(t.p, o, &trace);
  REQUIRE(!trace.empty());
  CHECK(trace[0].status == 5);  // NLOPT_MAXEVAL_REACHED
  for (const auto& u : trace) CHECK(u.evaluations <= 2);
}

TEST_CASE("A horizon too short to reach the goal: exactly N* updates, then not_reached", "[nmpc]") {
  TestProblem t({}, 5);  // 5 s at <= 2 m/s cannot cover 27.8 m
  const Run sq = mpc_sq(t.p);
  CHECK(sq.outcome == "not_reached");
  CHECK(sq.updates == 5);
  CHECK(sq.controls.size() == 5);
  const Run ga = mpc_ga(t.p, mpc_ga2_options());
  CHECK(ga.outcome == "not_reached");
  CHECK(ga.updates == 5);
  // Start already in the goal region: nothing to optimize.
  TestProblem there({}, 5);
  there.p.start = Vec<3>(19.8, 19.9, 0.0);
  const Run none = mpc_sq(there.p);
  CHECK(none.success);
  CHECK(none.updates == 0);
}

TEST_CASE("Table 4.1 / 4.2 settings", "[nmpc]") {
  const GaOptions a = mpc_ga1_options(), b = mpc_ga2_options();
  CHECK(a.population == 10);
  CHECK(a.generations == 10);
  CHECK(a.time_limit_s == 0.7);
  CHECK_FALSE(a.half_horizon);
  CHECK(b.population == 20);
  CHECK(b.generations == 40);
  CHECK(b.time_limit_s == 1.0);
  CHECK(b.half_horizon);
  CHECK(a.crossover_fraction == 0.8);
  CHECK(b.crossover_fraction == 0.8);
  CHECK(SqpOptions{}.control_horizon == 1);
}

TEST_CASE("Table 4.3 scenarios: every applied plan is feasible, nothing collides or leaves the bounds",
          "[nmpc][scenario]") {
  for (const int index : {0, 4, 5, 7, 9}) {
    char name[64];
    std::snprintf(name, sizeof name, "/scenarios/table-4.3/%03d.json", index);
    const auto scenario = sbmpc::io::load_scenario(std::string(SBMPC_DATA_DIR) + name);
    const SbmpcRun sbmpc = run_sbmpc(scenario);
    REQUIRE(sbmpc.run.success);
    const Problem2D p = make_problem(scenario, sbmpc.horizon);  // N* from SBMPC, as in the dissertation
    INFO("scenario " << index << " N* " << p.horizon);
    for (int method = 0; method < 3; ++method) {
      std::vector<UpdateRecord> trace;
      GaOptions g = method == 1 ? mpc_ga1_options() : mpc_ga2_options();
      g.seed = 100 + static_cast<std::uint64_t>(index);
      const Run r = method == 0 ? mpc_sq(p, {}, &trace) : mpc_ga(p, g, &trace);
      INFO("method " << method << " outcome " << r.outcome << " updates " << r.updates);
      CHECK((r.outcome == "success" || r.outcome == "not_reached"));
      CHECK(r.updates <= p.horizon);
      CHECK(r.updates == static_cast<int>(trace.size()));
      for (const auto& u : trace) {
        ShrinkingHorizonNlp nlp(p, u.state, u.periods, u.control_horizon);
        const std::vector<double>& applied = u.fallback ? u.warm_start : u.solution;
        CHECK(nlp.max_violation(applied) <= 1e-6);
        if (method == 0 && u.converged) CHECK(u.max_violation <= 1e-6);
      }
    }
  }
}
