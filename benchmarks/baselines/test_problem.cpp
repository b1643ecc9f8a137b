// The shared judge of the section 4.1 comparison and the SBMPC runner.
#include "baselines/problem.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>

using namespace sbmpc::baselines;
using sbmpc::Vec;

namespace {

/// East along y = 0 to a goal at (10, 0); circles are added to `world` per test.
struct Fixture : OwnedProblem {
  Fixture() : OwnedProblem(Vec<3>(0, 0, 0), Vec<2>(10, 0), {}, 6) {}
};

}  // namespace

TEST_CASE("judge: a straight run stops at the first step inside the goal region") {
  Fixture f;
  // 2 m/s east: after 4.8 s x = 9.6 (0.4 m short of the goal, inside its 0.5 m radius).
  const auto r = judge(f.p, std::vector<AppliedControl>(6, {Vec<2>(2.0, 0.0), 1.0}));
  CHECK(r.success);
  CHECK(r.outcome == "success");
  REQUIRE(r.path.size() == 49);  // start + 48 steps of 0.1 s
  CHECK(r.path.back().x() == Approx(9.6).margin(1e-12));
  CHECK(r.distance == Approx(9.6).margin(1e-12));
  REQUIRE(r.controls.size() == 5);
  CHECK(r.controls.back().duration == Approx(0.8));
}

TEST_CASE("judge: a constant turn follows the closed-form Euler recursion") {
  Fixture f;
  f.p.goal = Vec<2>(25, 25);
  const double rate = 10.0 * std::numbers::pi / 180.0;
  const auto r = judge(f.p, {{Vec<2>(1.0, rate), 1.0}, {Vec<2>(1.0, rate), 1.0}});
  CHECK_FALSE(r.success);
  CHECK(r.outcome == "not_reached");
  // Euler: x_{k+1} = x_k + dt cos(psi_k), psi_k = k dt rate.
  double x = 0, y = 0;
  for (int k = 0; k < 20; ++k) {
    x += 0.1 * std::cos(k * 0.1 * rate);
    y += 0.1 * std::sin(k * 0.1 * rate);
  }
  CHECK(r.path.back().x() == Approx(x).epsilon(1e-14));
  CHECK(r.path.back().y() == Approx(y).epsilon(1e-14));
  CHECK(r.path.back().z() == Approx(20 * 0.1 * rate).epsilon(1e-14));
  CHECK(r.distance == Approx(2.0).epsilon(1e-12));
}

TEST_CASE("judge: collisions, state bounds and input bounds fail at the offending step") {
  Fixture f;
  f.world.add(sbmpc::collision::Sphere{Eigen::Vector3d(5.0, 0.0, 0.0), 0.5});
  const std::vector<AppliedControl> east(6, {Vec<2>(2.0, 0.0), 1.0});
  const auto hit = judge(f.p, east);
  CHECK_FALSE(hit.success);
  CHECK(hit.outcome == "collision");
  // The step from x = 4.4 to 4.6 enters the circle (edge at 4.5): 23 steps taken.
  CHECK(hit.path.back().x() == Approx(4.6).margin(1e-12));

  Fixture g;
  g.p.start = Vec<3>(0, 0, std::numbers::pi);  // west, out of x >= -5 after 2.5 s
  const auto out = judge(g.p, east);
  CHECK(out.outcome == "out_of_bounds");
  CHECK(out.path.back().x() < -5.0);

  const auto fast = judge(g.p, {{Vec<2>(2.5, 0.0), 1.0}});
  CHECK(fast.outcome == "input_bounds");
  CHECK(judge(g.p, {}).outcome == "no_solution");
}

TEST_CASE("run_sbmpc: a public Table 4.3 scenario is solved and judged like the planner's own result") {
  const auto s = sbmpc::io::load_scenario(SBMPC_DATA_DIR "/scenarios/table-4.3/000.json");
  const auto r = run_sbmpc(s);
  REQUIRE(r.run.success);
  CHECK(r.horizon >= 15);  // at least 28.3 m at <= 2 m/s
  CHECK(r.run.distance >= std::hypot(20.0, 20.0) - 0.5);
  CHECK(r.run.distance < 1.2 * std::hypot(20.0, 20.0));
  CHECK(static_cast<int>(r.run.controls.size()) == r.horizon);
  const auto p = make_problem(s, r.horizon);
  CHECK(p.circles.size() == 30);
  CHECK(p.horizon == r.horizon);
  CHECK(r.run.first_update_s > 0.0);
}

TEST_CASE("statistics helpers") {
  CHECK(median({3.0, 1.0, 2.0}) == 2.0);
  CHECK(median({4.0, 1.0, 2.0, 3.0}) == 2.5);
  CHECK(median({}) == 0.0);
  CHECK(mean({1.0, 2.0, 6.0}) == 3.0);
}
