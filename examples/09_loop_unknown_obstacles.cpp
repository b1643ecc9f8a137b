// Closed-loop SBMPC among unknown obstacles (issue 10, example 1): the Table
// 4.3 field (30 spheres of radius 0.5-1.5 m between start (0, 0) and goal
// (20, 20)) with every sphere hidden until it comes within the sensing range
// (5 m). The loop (sbmpc::control::RecedingHorizon: each newly sensed sphere is
// applied to the re-rooted search with on_obstacles_added) against the
// omniscient one-shot plan that knows every sphere from the start: success
// rate and path length over the same scenarios.
//
// Usage: 09_loop_unknown_obstacles [--count N] [--seed S] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]
// --expect keys: loop.goal_clean, omniscient.success.
#include <cstdio>
#include <sbmpc/io/closed_loop.hpp>
#include <sbmpc/io/run.hpp>
#include <string>
#include <vector>

#include "common.hpp"
#include "loop_common.hpp"

namespace ex = sbmpc::examples;
namespace io = sbmpc::io;

int main(int argc, char** argv) {
  int count = 100;
  std::uint64_t seed = 2000;
  std::string out = "example_output/09_loop_unknown_obstacles";
  bool no_plot = false;
  ex::Expectations expect;
  ex::Args args("[--count N] [--seed S] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]");
  args.value("--count", count).value("--seed", seed).value("--out", out).flag("--no-plot", no_plot).help();
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (count < 1) return std::fprintf(stderr, "--count: must be >= 1\n"), 2;

  ex::LoopField field;
  field.hidden_fraction = 1.0;
  field.moving = false;
  field.current = false;
  ex::LoopTally loop;
  int omniscient_success = 0, both = 0;
  std::vector<double> omniscient_length, ratio;
  io::ScenarioPlanner planner;
  for (int n = 0; n < count; ++n) {
    const auto s = ex::loop2d_like(seed + static_cast<std::uint64_t>(n), field);
    const auto plan = planner.plan_plan(s);  // every sphere known and fixed: the one-shot plan
    const auto run = io::run_typed(s, s.model, {});
    loop.add(run, s.settings.control_period, s.info.name);
    if (plan.status == sbmpc::PlanStatus::success) {
      ++omniscient_success;
      omniscient_length.push_back(plan.path_length);
      if (run.status == sbmpc::control::RunStatus::goal_reached) {
        ++both;
        ratio.push_back(run.path_length / plan.path_length);
      }
    }
    if (n == 0 && !no_plot) {
      const io::Scenario sc = io::make_scenario(s);
      ex::plot_run(sc, io::run_scenario(sc), out, "unknown_obstacles", "every sphere hidden until within 5 m");
    }
    ex::progress("scenario", n + 1, count);
  }
  std::printf("Unknown obstacles (all %d spheres hidden, sensing 5 m), %d scenarios (seeds %llu-%llu)\n\n",
              field.spheres, count, static_cast<unsigned long long>(seed),
              static_cast<unsigned long long>(seed + count - 1));
  ex::LoopTally::header();
  loop.print("closed loop (default controller)");
  std::printf("\nomniscient one-shot plan: %d/%d success, median length %.2f m\n", omniscient_success, count,
              ex::median(omniscient_length));
  std::printf("closed loop vs omniscient on the %d scenarios both solve: path length ratio median %.3f, p90 %.3f, "
              "max %.3f\n",
              both, ex::median(ratio), ex::quantile(ratio, 0.9), ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()));
  if (!loop.failures.empty()) std::printf("not reaching the goal without contact: %s\n", loop.failures.c_str());
  expect.check("loop.goal_clean", loop.goal_clean);
  expect.check("omniscient.success", omniscient_success);
  return expect.finish();
}
