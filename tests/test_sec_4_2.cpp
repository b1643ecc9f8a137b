// Section 4.2 (3-D kinematic model) plans, every one re-verified independently:
// replaying the controls reproduces the trajectory bit for bit, every state is
// inside Table 4.5's bounds and passes the model guard, every control is inside
// the input bounds, every segment between consecutive integration states is
// free by both the fast path and FCL's reference queries, no state is under a
// terrain surface (Heightmap::height as an oracle), and the goal is reached.
// Budgets are in expansions, never seconds. Scenes: a few public 4.2.4 files,
// the steep hill (spheres and terrain), the local minima cup, the cliff as one
// box, one polygon and terrain (coarse grid: the 0.1 m cliff needs ~400k
// expansions, see docs/kinematic3d.md), and a world mixing every obstacle type.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "../examples/03_sec_4_2_scenarios.hpp"

using namespace sbmpc_examples::sec42;

namespace {

/// verify() plus the fast path, the terrain oracle and the goal being entered only at the end.
void check_plan(const Case& c, const World& world, const Plan& plan) {
  const Model m;
  INFO(c.name << ": " << sbmpc::to_string(plan.status) << " after " << plan.expansions << " expansions");
  REQUIRE(plan.status == sbmpc::PlanStatus::success);
  const std::string why = verify(m, world, c.problem, c.settings, plan);
  INFO("verify: " << why);
  REQUIRE(why.empty());
  double length = 0.0;
  for (std::size_t i = 0; i < plan.trajectory.size(); ++i) {
    const Vec<3> b = m.position(plan.trajectory[i].state);
    if (i > 0) {
      const Vec<3> a = m.position(plan.trajectory[i - 1].state);
      REQUIRE(world.segment_free(a, b));
      length += (b - a).norm();
    }
    for (const auto& t : c.terrain) {
      const double h = t.height(b.x(), b.y());
      if (std::isfinite(h)) REQUIRE(b.z() > h);
    }
    if (i + 1 < plan.trajectory.size()) REQUIRE_FALSE(c.problem.goal.contains(b));
  }
  CHECK(plan.path_length == Approx(length).epsilon(1e-12));
  CHECK(plan.cost == Approx(plan.path_length).epsilon(1e-9));  // DistanceCost
  const double straight = (c.problem.goal.position - m.position(c.problem.start)).norm() - c.problem.goal.radius;
  CHECK(plan.path_length >= straight - 1e-9);
}

Plan plan_case(const Case& c, const World& world) {
  const Model m;
  Planner planner(m, world, c.settings);
  return planner.plan(c.problem);
}

}  // namespace

TEST_CASE("sec 4.2.4: public scenario files plan and verify", "[sec42][kinematic3d]") {
  const auto files = sec424_files();
  REQUIRE(files.size() == 100);
  for (const int k : {0, 17, 42, 99}) {
    Case c = load_case(files[static_cast<std::size_t>(k)]);
    c.settings.max_expansions = 50000;
    CHECK(c.settings.branching == 25);
    CHECK(c.settings.grid_resolution == Model{}.grid_resolution(0.1));
    CHECK(c.obstacles.size() == 40);
    const World world = make_world(c);
    const Plan plan = plan_case(c, world);
    check_plan(c, world, plan);
    // Replanning on the same workspace is deterministic.
    const Model m;
    Planner planner(m, world, c.settings);
    const Plan again = planner.plan(c.problem);
    const Plan third = planner.plan(c.problem);
    for (const Plan* p : {&again, &third}) {  // every control and every state, bit for bit
      REQUIRE(p->status == plan.status);
      REQUIRE(p->cost == plan.cost);
      REQUIRE(p->controls.size() == plan.controls.size());
      for (std::size_t k = 0; k < plan.controls.size(); ++k) {
        REQUIRE(p->controls[k].t == plan.controls[k].t);
        REQUIRE(p->controls[k].duration == plan.controls[k].duration);
        REQUIRE(p->controls[k].input == plan.controls[k].input);
      }
      REQUIRE(p->trajectory.size() == plan.trajectory.size());
      for (std::size_t i = 0; i < plan.trajectory.size(); ++i) {
        REQUIRE(p->trajectory[i].t == plan.trajectory[i].t);
        REQUIRE(p->trajectory[i].state == plan.trajectory[i].state);
      }
      REQUIRE(p->node_states == plan.node_states);
    }
  }
}

TEST_CASE("sec 4.2.1: the steep hill is climbed, with spheres and as terrain", "[sec42][kinematic3d][heightmap]") {
  for (Case c : {steep_hill(), steep_hill_terrain()}) {
    c.settings.max_expansions = 150000;
    const World world = make_world(c);
    REQUIRE(world.point_free(Model{}.position(c.problem.start)));
    REQUIRE_FALSE(world.segment_free(Model{}.position(c.problem.start), c.problem.goal.position));
    const Plan plan = plan_case(c, world);
    check_plan(c, world, plan);
    // It goes over the ridge: above its crest (z = -13 at the saddles) near x = 12.
    double z_at_ridge = -100.0;
    for (const auto& p : plan.trajectory)
      if (std::abs(p.state[0] - 12.0) < 0.5) z_at_ridge = std::max(z_at_ridge, p.state[2]);
    CHECK(z_at_ridge > -13.5);
  }
  // The terrain is the spheres' upper envelope: the same inside/outside answers away from the 1 m sampling.
  const Case s = steep_hill(), t = steep_hill_terrain();
  const World ws = make_world(s), wt = make_world(t);
  for (const Vec<3>& p : {Vec<3>(12, 3.5, -12.2), Vec<3>(12, 0.5, -13.2), Vec<3>(8, 3.5, -15.5)}) {
    INFO(p.transpose());
    CHECK_FALSE(ws.point_free(p));
    CHECK_FALSE(wt.point_free(p));
  }
  for (const Vec<3>& p : {Vec<3>(12, 3.5, -11.8), Vec<3>(12, 0.5, -12.5), Vec<3>(5, 3.5, -19.5)}) {
    INFO(p.transpose());
    CHECK(ws.point_free(p));
    CHECK(wt.point_free(p));
  }
  CHECK(wt.point_free(Vec<3>(0, 0, -19.5)));
  CHECK_FALSE(wt.point_free(Vec<3>(0, 0, -20.0)));  // the seafloor is the surface
}

TEST_CASE("sec 4.2.3: the local minima cup is escaped", "[sec42][kinematic3d]") {
  Case c = local_minima();
  c.settings.max_expansions = 60000;
  const World world = make_world(c);
  REQUIRE_FALSE(world.segment_free(Model{}.position(c.problem.start), c.problem.goal.position));
  const Plan plan = plan_case(c, world);
  check_plan(c, world, plan);
}

TEST_CASE("sec 4.2.2: the cliff as one box, one polygon and terrain (grid 0.5 m)", "[sec42][kinematic3d][heightmap]") {
  for (Case c : {cliff_box(), cliff_polygon(), cliff_terrain()}) {
    c.settings.grid_resolution = Model{}.grid_resolution(0.5);
    c.settings.max_expansions = 80000;
    const World world = make_world(c);
    REQUIRE_FALSE(world.segment_free(Model{}.position(c.problem.start), c.problem.goal.position));
    const Plan plan = plan_case(c, world);
    check_plan(c, world, plan);
  }
}

TEST_CASE("a plan through a world of every obstacle type, terrain included", "[sec42][kinematic3d][heightmap]") {
  Case c = local_minima();
  c.name = "mixed";
  c.settings.max_expansions = 100000;
  // A bumpy seafloor rising to z = -12.5 under the cup, a yawed box and a polygon prism beside the straight line.
  c.terrain.push_back(terrain_grid(
      [](double x, double y) {
        return -19.0 + 6.5 * std::exp(-((x - 8) * (x - 8) + (y - 12) * (y - 12)) / 10.0) + 0.3 * std::sin(x + 2 * y);
      },
      1.0));
  c.obstacles.push_back(sbmpc::collision::Box{Eigen::Vector3d(6.0, 14.0, -9.0), Eigen::Vector3d(2, 3, 4), 0.6});
  sbmpc::collision::Polygon p;
  p.vertices = {{19, 9}, {22, 10}, {20, 11}, {22, 13}, {19, 14}};  // non-convex
  p.z_min = -13.0;
  p.z_max = -7.0;
  c.obstacles.push_back(p);
  const World world = make_world(c);
  REQUIRE(world.point_free(Model{}.position(c.problem.start)));
  REQUIRE(world.point_free(c.problem.goal.position));
  const Plan plan = plan_case(c, world);
  check_plan(c, world, plan);
}
