// Reproduces section 4.3.1 / Table 4.8 of Caldwell (2011): SBMPC with the NPS
// AUV II decoupled model (eqs. 2.27-2.29) and full 6-DOF model (eqs.
// 2.21-2.26) through 60 random spherical obstacles, Table 4.6 constraints and
// Table 4.7 parameters (time step 0.5 s, control update 10 s, 20 input samples,
// grid 0.5 m, f = g + 1.2 h), on the 100 public scenario files of each model
// (tests/data/scenarios/sec-4.3.1-{decoupled,full}: same geometry index by
// index; start u = 1.5 m/s and the other open choices are in each file's name).
//
// Prints completion rate and mean/median CPU time beside Table 4.8 and
// re-verifies every plan independently: the controls are re-integrated and must
// reproduce the trajectory bit for bit, every state must be inside the state
// bounds, every control inside the input bounds, every segment between two
// integration states free by FCL's exact query (World::segment_free_fcl), and
// the last position inside the goal region. Writes a Fig. 4.12 / 4.13-like 3D
// plot of one scenario per model.
//
// Input sampling (docs/nps_auv2.md): the models' defaults, i.e. the decoupled
// model samples delta_r, delta_s, n (bow planes pinned at 0: eqs. 2.27-2.29 have
// none) and the full model samples all five inputs within Table 4.6.
//
// Each file is planned as the parser typed it (io::load_scenario(path).as<M>():
// model, problem, Table 4.7 settings, world), one io::ScenarioPlanner for all.
//
// Usage: 05_sec_4_3_1_obstacles [--count N] [--first K] [--out DIR] [--no-plot]
//            [--expect decoupled=N,full=M]
// --expect: exit 1 unless N decoupled and M full-model plans succeed.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>
#include <string>
#include <variant>
#include <vector>

#include "common.hpp"

namespace {

namespace ex = sbmpc::examples;
using sbmpc::Vec;
namespace io = sbmpc::io;
namespace col = sbmpc::collision;

struct Family {
  std::vector<double> times, expansions, lengths;
  int successes = 0, verified = 0, count = 0;
  std::vector<std::string> failures;
};

template <class M>
Family plan_family(io::ScenarioPlanner& planner, const char* dir, int first, int count, const char* color,
                   ex::Panel3d* shown) {
  Family fam;
  for (int k = first; k < first + count; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%03d.json", k);
    const auto path = std::filesystem::path(SBMPC_DATA_DIR) / "scenarios" / dir / name;
    const io::Scenario scenario = io::load_scenario(path);
    const auto& sc = scenario.as<M>();
    const auto& model = sc.model;
    const auto plan = planner.plan_plan(sc);
    ++fam.count;
    fam.times.push_back(plan.planning_time_s);
    fam.expansions.push_back(static_cast<double>(plan.expansions));
    if (plan.status != sbmpc::PlanStatus::success) {
      fam.failures.push_back(std::string(name) + ": " + std::string(sbmpc::to_string(plan.status)) + " after " +
                             std::to_string(plan.expansions) + " expansions");
      continue;
    }
    ++fam.successes;
    fam.lengths.push_back(plan.path_length);
    const std::string why = ex::verify(model, *sc.world, sc.problem, sc.settings, plan);
    if (why.empty())
      ++fam.verified;
    else
      fam.failures.push_back(std::string(name) + ": VERIFICATION FAILED: " + why);
    if (shown && shown->paths.empty()) {
      shown->title = std::string(dir) + "/" + name + ", " + std::to_string(plan.planning_time_s * 1e3).substr(0, 5) +
                     " ms, " + std::to_string(plan.expansions) + " expansions";
      for (const auto& o : sc.info.obstacles)
        if (const auto* sp = std::get_if<col::Sphere>(&o))
          shown->spheres.emplace_back(sp->center[0], sp->center[1], sp->center[2], sp->radius);
      shown->paths.push_back({"SBMPC path", color,
                              ex::positions(plan.trajectory, [&](const auto& p) { return model.position(p.state); })});
      const auto& goal = sc.problem.goal;
      shown->start = model.position(sc.problem.start);
      shown->goal = Vec<4>(goal.position[0], goal.position[1], goal.position[2], goal.radius);
    }
    if ((k - first + 1) % 10 == 0 || k + 1 == first + count)
      std::fprintf(stderr, "\r  %s: planned %d/%d", dir, k - first + 1, count);
  }
  std::fprintf(stderr, "\n");
  return fam;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 100, first = 0;
  std::filesystem::path out_dir = "sec_4_3_1_out";
  bool plot = true;
  ex::Expectations expect;
  ex::Args args("[--count N] [--first K] [--out DIR] [--no-plot] [--expect decoupled=N,full=M]");
  args.value("--count", count).value("--first", first).value("--out", out_dir).flag("--no-plot", plot, false);
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (count < 1 || first < 0 || first + count > 100) {
    std::fprintf(stderr, "--first/--count: need 0 <= first and first + count <= 100 (the public files)\n");
    return 2;
  }

  io::ScenarioPlanner planner;  // one workspace per model, rebound to every file
  ex::Panel3d shown_d, shown_f;
  std::printf("Section 4.3.1 / Table 4.8: %d public scenarios per model (files %03d..%03d)\n", count, first,
              first + count - 1);
  const Family d =
      plan_family<sbmpc::models::NpsAuv2Decoupled>(planner, "sec-4.3.1-decoupled", first, count, "tab:orange", &shown_d);
  const Family f = plan_family<sbmpc::models::NpsAuv2Full>(planner, "sec-4.3.1-full", first, count, "tab:blue", &shown_f);

  std::printf("\n%-30s %12s %12s   %-24s\n", "", "decoupled", "full 6-DOF", "Table 4.8 (dec. / full)");
  std::printf("%-30s %11.0f%% %11.0f%%   %-24s\n", "completion", 100.0 * d.successes / d.count,
              100.0 * f.successes / f.count, "100% / 100%");
  std::printf("%-30s %9.2f ms %9.2f ms   %-24s\n", "mean CPU time", 1e3 * ex::mean(d.times), 1e3 * ex::mean(f.times),
              "0.40 s / 1.02 s");
  std::printf("%-30s %9.2f ms %9.2f ms   %-24s\n", "median CPU time", 1e3 * ex::median(d.times),
              1e3 * ex::median(f.times), "0.13 s / 0.46 s");
  std::printf("%-30s %9.2f ms %9.2f ms\n", "max CPU time",
              d.times.empty() ? 0.0 : 1e3 * *std::max_element(d.times.begin(), d.times.end()),
              f.times.empty() ? 0.0 : 1e3 * *std::max_element(f.times.begin(), f.times.end()));
  std::printf("%-30s %12.0f %12.0f\n", "median expansions", ex::median(d.expansions), ex::median(f.expansions));
  std::printf("%-30s %10.1f m %10.1f m\n", "mean path length (successes)", ex::mean(d.lengths), ex::mean(f.lengths));
  std::printf("%-30s %8d/%-3d %8d/%-3d\n", "plans re-verified", d.verified, d.successes, f.verified, f.successes);
  std::printf("(dissertation: 2.93 GHz Core 2 Duo; here: this machine, one thread)\n");
  for (const auto& s : d.failures) std::printf("  decoupled %s\n", s.c_str());
  for (const auto& s : f.failures) std::printf("  full      %s\n", s.c_str());
  if (d.successes < d.count || f.successes < f.count)
    std::printf(
        "Unsolved scenarios are reported as they are. A no_path after a handful of expansions means every\n"
        "one of the 20 sampled 10-s controls from the start (or its few successors) leaves the bounds or\n"
        "hits an obstacle: at 1.5 m/s a control update commits the vehicle to ~15 m, and the decoupled model\n"
        "turns and dives slowly (eq. 2.29's identified gains), so an obstacle 10-15 m ahead can be unavoidable.\n");

  if (plot && !shown_d.paths.empty() && !shown_f.paths.empty())
    ex::plot(SBMPC_SOURCE_DIR "/examples/plot_paths_3d.py", out_dir, "sec_4_3_1_paths", [&](std::ostream& o) {
      ex::write_figure(o, "Section 4.3.1 (Figs. 4.12, 4.13): decoupled (left) and full 6-DOF (right) model",
                       {shown_d, shown_f});
    });
  expect.check("decoupled", d.successes);
  expect.check("full", f.successes);
  const int outcome = expect.finish();
  return d.verified == d.successes && f.verified == f.successes ? outcome : 1;
}
