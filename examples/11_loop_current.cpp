// Closed-loop SBMPC in a water current (issue 10, example 3, and the loop's
// design): on unseen loop-2d-like scenarios (the Table 4.3 field, half the
// spheres hidden until within 5 m, one sphere crossing the diagonal at
// t = 8-12 s, an unknown uniform current of 0.1-0.3 m/s):
//  1. open loop: the first plan (from what is known at t = 0) executed
//     without replanning, against the closed loop;
//  2. loop designs, each measured (goal, contact, clearance, length, replan
//     times): the naive loop (a fresh plan every control period, current
//     ignored, moving obstacles as a snapshot), naive with a 0.4 m margin,
//     then current estimation, motion prediction, search reuse (reroot),
//     a clearance margin with the bare-radius fallback, and a half-period replan;
//  3. reuse: on re-rooted steps the same step is also searched from scratch
//     (expansions and time, median and p90).
//
// Usage: 11_loop_current [--count N] [--seed S] [--quick] [--only D] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]
// --quick: the open loop and the robust (default) loop only. --only D: also design D
// (0-based; 8 is the robust loop with delta-u sampling).
// --expect keys: robust.goal_clean (runs reaching the goal without contact),
// robust.collisions, openloop.goal_clean.
#include <cstdio>
#include <sbmpc/control/closed_loop.hpp>
#include <sbmpc/io/closed_loop.hpp>
#include <string>
#include <vector>

#include "common.hpp"
#include "loop_common.hpp"

namespace ex = sbmpc::examples;
namespace ctl = sbmpc::control;
namespace io = sbmpc::io;
using sbmpc::Vec;
using sbmpc::models::Kinematic2D;

namespace {

/// The first plan, executed open loop on the plant (current included).
ctl::Run<3, 2, 2> open_loop(const io::TypedScenario<Kinematic2D>& s) {
  ctl::ControllerOptions o;
  o.estimate_current = false;
  o.reuse = false;
  auto world = io::loop_world(s);
  ctl::RecedingHorizon<Kinematic2D> first(s.model, s.problem, s.settings, s.info.vehicle_radius, o);
  std::vector<ctl::KnownObstacle<2>> known;
  for (std::size_t i = 0; i < world.obstacles.size(); ++i)
    if (!world.obstacles[i].hidden) known.push_back({i, world.obstacles[i].shape, world.obstacles[i].velocity, 0.0});
  (void)first.step(s.problem.start, 0.0, known);
  const auto plan = first.plan();
  // Its controls on the plant, with the loop's checks (control::run_closed_loop's rules).
  ctl::Run<3, 2, 2> run;
  const sbmpc::InCurrent<Kinematic2D> plant{s.model, world.current};
  ctl::KnownWorld<2> truth(s.info.vehicle_radius);
  for (std::size_t i = 0; i < world.obstacles.size(); ++i)
    truth.add({i, world.obstacles[i].shape, world.obstacles[i].velocity, 0.0});
  Vec<3> x = s.problem.start;
  const double dt = s.settings.integration_step;
  long k = 0;
  run.status = ctl::RunStatus::timeout;
  for (const auto& c : plan.controls) {
    for (int i = 0; i < sbmpc::steps_in(c.duration, dt); ++i, ++k) {
      const Vec<3> xn = sbmpc::integrate_step(plant, s.settings.integrator, x, c.input, dt);
      run.path_length += (xn.head<2>() - x.head<2>()).norm();
      for (const auto& o : world.obstacles)
        run.min_clearance = std::min(run.min_clearance,
                                     ctl::distance_to<2>(o.shape, Vec<2>(xn.head<2>() - o.velocity * (k + 1) * dt)));
      if (!truth.segment_free(x.head<2>(), xn.head<2>(), k * dt, (k + 1) * dt)) {
        run.status = ctl::RunStatus::collision;
        return run;
      }
      x = xn;
      if (s.problem.goal.contains(x.head<2>())) {
        run.status = ctl::RunStatus::goal_reached;
        return run;
      }
    }
  }
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 30;
  bool quick = false;
  int only = -1;
  std::uint64_t seed = 1000;
  std::string out = "example_output/11_loop_current";
  bool no_plot = false;
  ex::Expectations expect;
  ex::Args args("[--count N] [--seed S] [--quick] [--only D] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]");
  args.value("--count", count).value("--seed", seed).value("--out", out).flag("--no-plot", no_plot).flag("--quick", quick).value("--only", only).help();
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (count < 1) return std::fprintf(stderr, "--count: must be >= 1\n"), 2;

  struct Design {
    const char* name;
    ctl::ControllerOptions options;
  };
  ctl::ControllerOptions naive;
  naive.reuse = false;
  naive.estimate_current = false;
  naive.predict_motion = false;
  naive.replan_budget = 2.0;
  auto with = [](ctl::ControllerOptions o, auto f) {
    f(o);
    return o;
  };
  const ctl::ControllerOptions robust{};  // the defaults: reuse, current estimate, motion prediction
  const std::vector<Design> designs{
      {"naive (fresh, no current, snapshot)", naive},
      {"naive + 0.4 m margin (no fallback)", with(naive, [](auto& o) { o.clearance = 0.4; o.bare_radius_fallback = false; })},
      {"+ current estimate", with(naive, [](auto& o) { o.estimate_current = true; })},
      {"+ current + motion prediction", with(naive, [](auto& o) { o.estimate_current = true; o.predict_motion = true; })},
      {"robust: + reuse (default)", robust},
      {"robust + 0.1 m margin, bare fallback", with(robust, [](auto& o) { o.clearance = 0.1; })},
      {"robust + replan every 0.5 s", with(robust, [](auto& o) { o.replan_period = 0.5; })},
      {"naive + replan every 0.5 s", with(naive, [](auto& o) { o.replan_period = 0.5; })},
      {"robust + delta-u (0.5 m/s, 0.1 rad/s)", with(robust, [](auto& o) { o.input_change = {0.5, 0.1}; })},
  };
  // Control smoothness of the applied commands per design: sum and max of |u_k+1 - u_k|.
  std::vector<Vec<2>> du_sum(designs.size(), Vec<2>::Zero()), du_max(designs.size(), Vec<2>::Zero());
  std::vector<ex::LoopTally> tallies(designs.size());
  ex::LoopTally openloop;
  std::vector<double> reuse_exp, fresh_exp, reuse_ms, fresh_ms, ratio;
  std::vector<double> reuse_exp_changed, fresh_exp_changed;
  for (int n = 0; n < count; ++n) {
    const auto s = ex::loop2d_like(seed + static_cast<std::uint64_t>(n));
    openloop.add(open_loop(s), s.settings.control_period);
    for (std::size_t d = 0; d < designs.size(); ++d) {
      if (quick && d != 4) continue;  // --quick: the robust loop only (design index 4)
      if (only >= 0 && static_cast<int>(d) != only && d != 4) continue;  // --only D: design D and the robust loop
      auto o = designs[d].options;
      o.measure_fresh = d == 4;
      const auto run = io::run_typed(s, s.model, o);
      tallies[d].add(run, s.settings.control_period, s.info.name);
      for (std::size_t k = 1; k < run.controls.size(); ++k) {
        const Vec<2> du = (run.controls[k].input - run.controls[k - 1].input).cwiseAbs();
        du_sum[d] += du;
        du_max[d] = du_max[d].cwiseMax(du);
      }
      if (d != 4) continue;
      for (const auto& r : run.replans) {
        if (r.mode != ctl::StepMode::reroot || !r.fresh_expansions) continue;
        reuse_exp.push_back(static_cast<double>(r.expansions));
        fresh_exp.push_back(static_cast<double>(*r.fresh_expansions));
        reuse_ms.push_back(1e3 * r.planning_time_s);
        fresh_ms.push_back(1e3 * *r.fresh_time_s);
        ratio.push_back(static_cast<double>(r.expansions) / std::max<double>(1.0, static_cast<double>(*r.fresh_expansions)));
        if (r.rederived_nodes > 0) {
          reuse_exp_changed.push_back(static_cast<double>(r.expansions));
          fresh_exp_changed.push_back(static_cast<double>(*r.fresh_expansions));
        }
      }
    }
    if (n == 0 && !no_plot) {
      const io::Scenario sc = io::make_scenario(s);
      ex::plot_run(sc, io::run_scenario(sc, naive), out, "naive", "naive loop");
      ex::plot_run(sc, io::run_scenario(sc, robust), out, "robust", "robust loop (default)");
    }
    ex::progress("scenario", n + 1, count);
  }
  std::printf("Closed loop on %d unseen loop-2d-like scenarios (seeds %llu-%llu), control period 1 s\n\n", count,
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(seed + count - 1));
  ex::LoopTally::header();
  openloop.print("open loop: first plan, no replanning");
  for (std::size_t d = 0; d < designs.size(); ++d)
    if (tallies[d].runs > 0) tallies[d].print(designs[d].name);
  std::printf("\napplied control smoothness (|u_k+1 - u_k| over consecutive commands):\n");
  std::printf("  %-40s %14s %14s %10s %12s\n", "design", "sum|dv|/run", "sum|dw|/run", "max|dv|", "max|dw|");
  for (std::size_t d = 0; d < designs.size(); ++d)
    if (tallies[d].runs > 0)
      std::printf("  %-40s %14.3f %14.3f %10.3f %12.3f\n", designs[d].name, du_sum[d][0] / tallies[d].runs,
                  du_sum[d][1] / tallies[d].runs, du_max[d][0], du_max[d][1]);
  std::printf("\nruns not reaching the goal without contact:\n");
  for (std::size_t d = 0; d < designs.size(); ++d)
    if (!tallies[d].failures.empty()) std::printf("  %s: %s\n", designs[d].name, tallies[d].failures.c_str());
  const auto& naive_t = tallies[0];
  const auto& robust_t = tallies[4];
  if (naive_t.runs > 0)
    std::printf("\nreplan time, robust vs naive in the same run: median %.3f / %.3f ms, p99 %.3f / %.3f ms "
              "(p99 ratio %.3f)\n",
              ex::median(robust_t.replan_ms), ex::median(naive_t.replan_ms), ex::quantile(robust_t.replan_ms, 0.99),
              ex::quantile(naive_t.replan_ms, 0.99),
              ex::quantile(robust_t.replan_ms, 0.99) / std::max(1e-9, ex::quantile(naive_t.replan_ms, 0.99)));
  std::printf("\nreuse on %zu re-rooted steps (robust loop; the same step also searched from scratch):\n",
              reuse_exp.size());
  std::printf("  expansions: re-rooted median %.0f p90 %.0f, fresh median %.0f p90 %.0f; per-step ratio median %.3f "
              "p90 %.3f\n",
              ex::median(reuse_exp), ex::quantile(reuse_exp, 0.9), ex::median(fresh_exp), ex::quantile(fresh_exp, 0.9),
              ex::median(ratio), ex::quantile(ratio, 0.9));
  std::printf("  with a newly sensed obstacle (%zu steps): re-rooted median %.0f, fresh median %.0f expansions\n",
              reuse_exp_changed.size(), ex::median(reuse_exp_changed), ex::median(fresh_exp_changed));
  std::printf("  time: re-rooted (reroot + repair + search) median %.4f p90 %.4f ms, fresh median %.4f p90 %.4f ms\n",
              ex::median(reuse_ms), ex::quantile(reuse_ms, 0.9), ex::median(fresh_ms), ex::quantile(fresh_ms, 0.9));
  expect.check("robust.goal_clean", robust_t.goal_clean);
  expect.check("robust.collisions", robust_t.collision);
  expect.check("openloop.goal_clean", openloop.goal_clean);
  return expect.finish();
}
