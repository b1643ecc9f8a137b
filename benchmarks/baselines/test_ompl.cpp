// OMPL kinodynamic baselines (SST, RRT, KPIECE1) on the section 4.1 problem.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "baselines/ompl_planners.hpp"

using namespace sbmpc::baselines;
using sbmpc::Vec;

namespace {

constexpr OmplPlanner all_planners[] = {OmplPlanner::sst, OmplPlanner::rrt, OmplPlanner::kpiece1};

/// Start (0, 0, 0), goal (20, 20) r = 0.5, Table 4.3 bounds, given circles.
struct Fixture : OwnedProblem {
  explicit Fixture(const std::vector<Circle>& circles = {})
      : OwnedProblem(Vec<3>(0, 0, 0), Vec<2>(20, 20), circles, 20) {
    p.name = "test";
  }
};

/// A wall of r = 0.6 circles on x = 10 from y = -5 to 30 every 1 m (overlapping),
/// without the centres in [gap_lo, gap_hi]: with gap 12..14 the opening is
/// y in (11.6, 14.4).
std::vector<Circle> wall(double gap_lo, double gap_hi) {
  std::vector<Circle> cs;
  for (int k = -5; k <= 30; ++k)
    if (k < gap_lo || k > gap_hi) cs.push_back({Eigen::Vector2d(10.0, k), 0.6});
  return cs;
}

/// Checks controls: inside the input bounds and held one control period. judge()
/// cuts the last executed control at the first step inside the goal region, so
/// with `executed` the last one may be shorter (a whole number of steps).
void check_controls(const Problem2D& p, const std::vector<AppliedControl>& cs, bool executed) {
  REQUIRE_FALSE(cs.empty());
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const auto& c = cs[i];
    CHECK(p.input_bounds.contains(c.input));
    if (executed && i + 1 == cs.size()) {
      CHECK(c.duration > 0.0);
      CHECK(c.duration <= p.control_period + 1e-12);
    } else {
      CHECK(c.duration == Approx(p.control_period).margin(1e-12));
    }
  }
}

/// Independent of World and judge(): every recorded position keeps the clearance
/// and the last one is inside the goal region.
void check_path_geometry(const Problem2D& p, const Run& r) {
  REQUIRE(r.path.size() >= 2);
  for (const auto& x : r.path) {
    for (const auto& c : p.circles) REQUIRE((x.head<2>() - c.center).norm() > c.radius);
    REQUIRE(p.state_bounds.contains(x));
  }
  CHECK((r.path.back().head<2>() - p.goal).norm() <= p.goal_radius);
  // Steps are 0.1 s at <= 2 m/s: consecutive states are at most 0.2 m apart.
  double length = 0.0;
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    const double d = (r.path[i].head<2>() - r.path[i - 1].head<2>()).norm();
    CHECK(d <= 0.2 + 1e-12);
    length += d;
  }
  CHECK(r.distance == Approx(length).epsilon(1e-12));
}

}  // namespace

TEST_CASE("ompl: planner names") {
  CHECK(to_string(OmplPlanner::sst) == "OMPL SST");
  CHECK(to_string(OmplPlanner::rrt) == "OMPL RRT");
  CHECK(to_string(OmplPlanner::kpiece1) == "OMPL KPIECE1");
}

TEST_CASE("ompl: the propagator is bit-identical to judge()'s Euler replay") {
  Fixture f;
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> ud(0.0, 2.0),
      rd(-15.0 * std::numbers::pi / 180, 15.0 * std::numbers::pi / 180);
  std::uniform_real_distribution<double> pd(-3.0, 3.0);
  const sbmpc::models::Kinematic2D model;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec<2> u(ud(gen), rd(gen));
    const Vec<3> x0(pd(gen) + 5, pd(gen) + 5, pd(gen));
    f.p.start = x0;
    // Reference: x += dt * f(x, u), ten times, written out here.
    Vec<3> ref = x0;
    for (int k = 0; k < 10; ++k) ref = ref + f.p.integration_step * model.derivative(ref, u);
    // judge()'s replay of the same control.
    const Run judged = judge(f.p, {{u, f.p.control_period}});
    REQUIRE(judged.path.size() == 11);
    CHECK((judged.path.back().array() == ref.array()).all());
    // SST / RRT: 10 OMPL propagation steps of 0.1 s; KPIECE1: 1 step of 1 s.
    for (const OmplPlanner pl : all_planners) {
      const int steps = pl == OmplPlanner::kpiece1 ? 1 : 10;
      const Vec<3> got = detail::ompl_propagate(f.p, pl, x0, u, steps);
      INFO(to_string(pl) << " trial " << trial);
      CHECK(got[0] == ref[0]);
      CHECK(got[1] == ref[1]);
      CHECK(got[2] == ref[2]);
    }
    // Intermediate steps too (SST / RRT set-up): k steps == judge's path[k].
    for (int k = 1; k <= 10; ++k) {
      const Vec<3> got = detail::ompl_propagate(f.p, OmplPlanner::rrt, x0, u, k);
      CHECK((got.array() == judged.path[static_cast<std::size_t>(k)].array()).all());
    }
  }
}

TEST_CASE("ompl: KPIECE1's one-step-per-period propagator rejects a period with a blocked step") {
  // A circle crossed between t = 0.3 s and 0.6 s of a straight 2 m/s run: the end state (2, 0) is free,
  // but an intermediate step is not, so the propagated state must be invalid (NaN).
  Fixture f({{Eigen::Vector2d(1.0, 0.0), 0.25}});
  const Vec<3> got = detail::ompl_propagate(f.p, OmplPlanner::kpiece1, Vec<3>(0, 0, 0), Vec<2>(2.0, 0.0), 1);
  CHECK(std::isnan(got[0]));
  const Vec<3> free = detail::ompl_propagate(f.p, OmplPlanner::kpiece1, Vec<3>(0, 1, 0), Vec<2>(2.0, 0.0), 1);
  CHECK(free[0] == Approx(2.0).margin(1e-12));
  CHECK(free[1] == 1.0);
}

TEST_CASE("ompl: a step whose segment crosses a circle is rejected although both states are free") {
  // From (0, 0) east at 2 m/s one 0.1 s step ends at (0.2, 0); a 0.05 m circle at (0.1, 0) lies
  // between the two free states. Point checks alone would accept the step.
  Fixture f({{Eigen::Vector2d(0.1, 0.0), 0.05}});
  CHECK(f.world.point_free(Eigen::Vector2d(0.0, 0.0)));
  CHECK(f.world.point_free(Eigen::Vector2d(0.2, 0.0)));
  for (const auto pl : {OmplPlanner::sst, OmplPlanner::rrt})
    CHECK(std::isnan(detail::ompl_propagate(f.p, pl, Vec<3>(0, 0, 0), Vec<2>(2.0, 0.0), 1)[0]));
  CHECK(std::isnan(detail::ompl_propagate(f.p, OmplPlanner::kpiece1, Vec<3>(0, 0, 0), Vec<2>(2.0, 0.0), 1)[0]));
  // One metre north of it the same step is free.
  CHECK(detail::ompl_propagate(f.p, OmplPlanner::sst, Vec<3>(0, 1, 0), Vec<2>(2.0, 0.0), 1)[0] ==
        Approx(0.2).margin(1e-12));
}

TEST_CASE("ompl: every planner solves the obstacle-free problem and judge() accepts it") {
  Fixture f;
  for (const OmplPlanner pl : all_planners) {
    INFO(to_string(pl));
    OmplOptions o;
    // Termination, not speed: SST must stop at its first solution (its cost threshold is
    // +inf). Were it to run on, it would run to this limit and past the CTest timeout.
    o.time_limit_s = 3600.0;
    const auto t = detail::ompl_plan_traced(f.p, pl, o);
    const Run& r = t.run;
    REQUIRE(r.outcome == "success");
    CHECK(r.success);
    CHECK(r.updates == 1);
    CHECK(r.first_update_s == r.total_s);
    CHECK(r.first_update_s > 0.0);
    check_controls(f.p, t.controls, false);  // (d) as OMPL returned them
    check_controls(f.p, r.controls, true);   // as executed
    check_path_geometry(f.p, r);
    // OMPL's own states are judge()'s states at every control boundary, bit for bit.
    REQUIRE(t.states.size() == t.controls.size() + 1);
    for (std::size_t i = 0; i < t.states.size(); ++i) {
      const std::size_t k = 10 * i;
      if (k >= r.path.size()) break;  // judge stopped early inside the goal region
      CHECK((t.states[i].array() == r.path[k].array()).all());
    }
    // OMPL ends in the goal region, so judge() never needs more than all of OMPL's controls.
    CHECK(r.path.size() <= 10 * t.controls.size() + 1);
    CHECK(r.path.size() > 10 * (t.controls.size() - 1) + 1);
    // Straight-line distance is 28.3 m; with a turn-rate limit nothing is much shorter.
    CHECK(r.distance >= 20.0 * std::sqrt(2.0) - 0.5);
  }
}

TEST_CASE("ompl: through the gap of a wall of circles") {
  Fixture f(wall(12, 14));
  for (const OmplPlanner pl : all_planners) {
    INFO(to_string(pl));
    OmplOptions o;
    o.time_limit_s = 8.0;
    const auto t = detail::ompl_plan_traced(f.p, pl, o);
    const Run& r = t.run;
    REQUIRE(r.outcome == "success");
    CHECK(r.success);
    check_controls(f.p, t.controls, false);  // (d)
    check_controls(f.p, r.controls, true);
    check_path_geometry(f.p, r);
    // It crossed x = 10 inside the opening y in (11.6, 14.4).
    bool crossed = false;
    for (std::size_t i = 1; i < r.path.size(); ++i)
      if ((r.path[i - 1].x() - 10.0) * (r.path[i].x() - 10.0) <= 0.0) {
        crossed = true;
        CHECK(r.path[i].y() > 11.6);
        CHECK(r.path[i].y() < 14.4);
      }
    CHECK(crossed);
  }
}

TEST_CASE("ompl: a closed wall gives no_solution") {
  Fixture f(wall(100, 100));
  for (const OmplPlanner pl : all_planners) {
    INFO(to_string(pl));
    OmplOptions o;
    o.time_limit_s = 0.3;
    const Run r = ompl_plan(f.p, pl, o);
    CHECK_FALSE(r.success);
    CHECK(r.outcome == "no_solution");
    CHECK(r.controls.empty());
    CHECK(r.updates == 1);
  }
}

TEST_CASE("ompl: a seed reproduces a run within one process; another seed gives another path") {
  Fixture f(wall(12, 14));
  for (const OmplPlanner pl : all_planners) {
    INFO(to_string(pl));
    OmplOptions o;
    o.time_limit_s = 8.0;
    o.seed = 42;
    const Run a = ompl_plan(f.p, pl, o);
    const Run b = ompl_plan(f.p, pl, o);
    REQUIRE(a.success);
    REQUIRE(b.success);
    REQUIRE(a.controls.size() == b.controls.size());
    for (std::size_t i = 0; i < a.controls.size(); ++i)
      CHECK((a.controls[i].input.array() == b.controls[i].input.array()).all());
    CHECK(a.distance == b.distance);
    o.seed = 43;
    const Run c = ompl_plan(f.p, pl, o);
    REQUIRE(c.success);
    bool same = c.controls.size() == a.controls.size();
    for (std::size_t i = 0; same && i < a.controls.size(); ++i)
      same = (a.controls[i].input.array() == c.controls[i].input.array()).all();
    CHECK_FALSE(same);
  }
}

TEST_CASE("ompl: ompl_seed takes effect at most once per process") {
  // The earlier test cases (or this one) already made the first call.
  (void)ompl_seed(5);
  CHECK_FALSE(ompl_seed(6));
}
