// Reproduces section 4.2 of Caldwell (2011), SBMPC with the 3-D kinematic
// AUV model (eq. 2.10) under Table 4.5's bounds, sampling 25, grid 0.1 m:
//  4.2.1 steep hill   (Fig. 4.7; dissertation: reached, 11.38 s),
//  4.2.2 cliff        (Fig. 4.8; B = 35; dissertation: reached, 117.02 s), also as
//                     one box and one polygon prism (the wish of sec. 5.2) and as terrain,
//  4.2.3 local minima (Fig. 4.9; dissertation: reached, 0.59 s),
//  4.2.4 multiple obstacles (Figs. 4.10, 4.11; the 100 public scenario files;
//                     dissertation: 100 % success, mean 0.43 s, median 0.15 s),
// plus the hill and the cliff as seafloor terrain (collision::Heightmap).
// Geometry, settings and the re-verification are in 03_sec_4_2_scenarios.hpp.
//
// Usage: 03_sec_4_2_kinematic3d [CASE...] [--scenarios N] [--max-expansions N]
//            [--g-weight W] [--grid R] [--quick] [--out DIR] [--no-plot]
//            [--write-scenarios DIR] [--expect CASE=STATUS,...,multiple=N]
// CASE: steep-hill steep-hill-terrain cliff cliff-box cliff-polygon cliff-terrain
//       local-minima multiple (default: all). --quick caps every named case at
//       20000 expansions (CTest); the cliff family otherwise gets 800000
//       (about 2.5 GB of search graph). Every plan is re-verified: replay ==
//       trajectory bit for bit, bounds, model guard, FCL segment queries, goal.
// Prints each case beside the dissertation's figure and writes 3-D plots
// (path, obstacles, terrain, start, goal) as PNG with examples/plot_3d.py.
// --write-scenarios DIR writes the selected named cases as scenario files
// (sbmpc-scenario/1, for `sbmpc plan`; terrain as `heightmap` obstacles) and exits.
// --expect CASE=STATUS,...,multiple=N (CTest): exit 1 unless each named case
// ends with STATUS (success, no_path, limit_reached) and N of the 4.2.4 files
// are solved. All plans share one planner (rebound to each world).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "03_sec_4_2_scenarios.hpp"
#include "common.hpp"

namespace {

using namespace sbmpc_examples::sec42;
namespace ex = sbmpc::examples;

const bool tty = isatty(STDERR_FILENO) != 0;  // progress only on a terminal

std::string ms_or_s(double s) {
  char b[32];
  if (s < 1.0)
    std::snprintf(b, sizeof b, "%.1f ms", 1e3 * s);
  else
    std::snprintf(b, sizeof b, "%.2f s", s);
  return b;
}

struct Options {
  std::vector<std::string> cases;
  int scenarios = 100;
  long max_expansions = -1;  // -1: per case
  double g_weight = -1.0;    // < 0: the case's
  double grid = -1.0;        // < 0: the case's
  bool quick = false;
  bool plot = true;
  std::filesystem::path out = "sec_4_2_out";
  std::filesystem::path write_scenarios;
};

/// A named case as a scenario file (bounds, settings and budget written out;
/// terrain as heightmap obstacles).
bool write_scenario_file(const Case& c, const std::filesystem::path& dir) {
  Case budget = c;
  budget.settings.time_limit = 0.0;  // budgets in expansions
  const sbmpc::io::Scenario sc = to_scenario(
      budget, "sec-" + c.title.substr(0, c.title.find(' ')) + "/" + c.name + " | " + c.title + " | dissertation: " + c.paper);
  std::filesystem::create_directories(dir);
  const auto path = dir / (c.name + ".json");
  sbmpc::io::write_scenario(sc, path);
  std::printf("  wrote %s\n", path.string().c_str());
  return true;
}

/// Render `panels` (JSON objects from plot_case_json) to out/<stem>.png.
void plot(const Options& o, const std::string& stem, const std::string& title, const std::vector<std::string>& panels) {
  if (!o.plot || panels.empty()) return;
  ex::plot(
      SBMPC_SOURCE_DIR "/examples/plot_3d.py", o.out, stem,
      [&](std::ostream& f) {
        f << "{\"title\": \"" << title << "\", \"cases\": [";
        for (std::size_t i = 0; i < panels.size(); ++i) f << (i ? "," : "") << panels[i];
        f << "]}\n";
      },
      "  ", "  ");
}

void apply(const Options& o, Case& c) {
  const Model m;
  if (o.g_weight >= 0.0) c.settings.g_weight = o.g_weight;
  if (o.grid >= 0.0) c.settings.grid_resolution = m.grid_resolution(o.grid);
  if (o.max_expansions > 0)
    c.settings.max_expansions = static_cast<std::size_t>(o.max_expansions);
  else if (o.quick)
    c.settings.max_expansions = 20000;
  else if (c.name.rfind("cliff", 0) == 0)
    c.settings.max_expansions = 800000;
}

/// Plans one named case; returns false if a successful plan fails verification.
bool run_named(const Options& o, Case c, CasePlanner& planner, ex::Expectations& expect) {
  apply(o, c);
  const Model m;
  const World world = make_world(c);
  const Plan plan = planner.plan(c, world);
  expect.check(c.name, sbmpc::to_string(plan.status));
  const bool ok = plan.status == sbmpc::PlanStatus::success;
  const std::string why = ok ? verify(m, world, c.problem, c.settings, plan) : "";
  char exp_rate[32];
  std::snprintf(exp_rate, sizeof exp_rate, "%.0f k/s",
                1e-3 * static_cast<double>(plan.expansions) / std::max(plan.planning_time_s, 1e-9));
  std::printf("%-54s %3d %5.2f  %-13s %9s %9zu %9s %8.2f m  %-9s %s\n", c.title.c_str(), c.settings.branching,
              (*c.settings.grid_resolution)[0], std::string(sbmpc::to_string(plan.status)).c_str(),
              ms_or_s(plan.planning_time_s).c_str(), plan.expansions, exp_rate, ok ? plan.path_length : 0.0,
              ok ? (why.empty() ? "yes" : "NO") : "-", c.paper.c_str());
  if (!why.empty()) std::printf("    verification failed: %s\n", why.c_str());
  std::fflush(stdout);
  char label[128];
  std::snprintf(label, sizeof label, "%s: %s, %s", c.name.c_str(), std::string(sbmpc::to_string(plan.status)).c_str(),
                ms_or_s(plan.planning_time_s).c_str());
  plot(o, "sec_4_2_" + c.name, c.title, {plot_case_json(c, label, ok ? &plan : nullptr)});
  return why.empty();
}

/// Section 4.2.4: the public scenario files.
bool run_multiple(const Options& o, CasePlanner& planner, ex::Expectations& expect) {
  const auto files = sec424_files();
  const int n = std::min<int>(o.scenarios, static_cast<int>(files.size()));
  std::vector<double> times, lengths, expansions;
  int successes = 0, verified = 0;
  std::vector<std::string> panels;
  const Model m;
  for (int k = 0; k < n; ++k) {
    Case c = load_case(files[static_cast<std::size_t>(k)]);
    apply(o, c);
    if (o.max_expansions <= 0 && !o.quick) c.settings.max_expansions = 200000;
    const World world = make_world(c);
    const Plan plan = planner.plan(c, world);
    times.push_back(plan.planning_time_s);
    expansions.push_back(static_cast<double>(plan.expansions));
    if (plan.status == sbmpc::PlanStatus::success) {
      ++successes;
      lengths.push_back(plan.path_length);
      const std::string why = verify(m, world, c.problem, c.settings, plan);
      if (why.empty())
        ++verified;
      else
        std::printf("  %s: verification failed: %s\n", c.name.c_str(), why.c_str());
      if (panels.size() < 2) {  // Figs. 4.10 and 4.11: two random scenarios
        char label[96];
        std::snprintf(label, sizeof label, "%s: %s", c.title.c_str(), ms_or_s(plan.planning_time_s).c_str());
        panels.push_back(plot_case_json(c, label, &plan));
      }
    } else {
      std::printf("  %s: %s after %zu expansions\n", c.name.c_str(), std::string(sbmpc::to_string(plan.status)).c_str(),
                  plan.expansions);
    }
    if (tty && ((k + 1) % 10 == 0 || k + 1 == n)) std::fprintf(stderr, "\r  planned %d/%d", k + 1, n);
  }
  if (tty) std::fprintf(stderr, "\r%30s\r", "");
  const Case first = load_case(files.front());
  std::printf(
      "\n4.2.4 multiple obstacles: %d public scenarios (tests/data/scenarios/sec-4.2.4), B = %d, grid %.2f m, "
      "f = %.2f g + %.2f h\n",
      n, first.settings.branching, (*first.settings.grid_resolution)[0],
      o.g_weight >= 0 ? o.g_weight : first.settings.g_weight, first.settings.h_weight);
  std::printf("%-28s %14s %20s\n", "", "sbmpc (here)", "SBMPC (sec. 4.2.4)");
  std::printf("%-28s %13.0f%% %20s\n", "success rate", 100.0 * successes / std::max(n, 1), "100%");
  std::printf("%-28s %14s %20s\n", "mean planning time", ms_or_s(ex::mean(times)).c_str(), "0.43 s");
  std::printf("%-28s %14s %20s\n", "median planning time", ms_or_s(ex::median(times)).c_str(), "0.15 s");
  std::printf("%-28s %12.2f m %20s\n", "mean path length", ex::mean(lengths), "-");
  std::printf("%-28s %14.0f\n", "median expansions", ex::median(expansions));
  std::printf("%-28s %10d/%d\n", "plans re-verified", verified, successes);
  expect.check("multiple", successes);
  plot(o, "sec_4_2_4_multiple", "4.2.4 random start, goal and 40 obstacles (Figs. 4.10, 4.11)", panels);
  return verified == successes;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  ex::Expectations expect;
  ex::Args args(
      "[CASE...] [--scenarios N] [--max-expansions N] [--g-weight W] [--grid R] [--quick] [--out DIR] [--no-plot] "
      "[--write-scenarios DIR] [--expect CASE=STATUS,...,multiple=N]\nCASE: steep-hill steep-hill-terrain cliff cliff-box cliff-polygon cliff-terrain "
      "local-minima multiple (default: all)");
  args.value("--scenarios", o.scenarios)
      .value("--max-expansions", o.max_expansions)
      .value("--g-weight", o.g_weight)
      .value("--grid", o.grid)
      .value("--out", o.out)
      .flag("--quick", o.quick)
      .flag("--no-plot", o.plot, false)
      .value("--write-scenarios", o.write_scenarios)
      .positional(o.cases)
      .help();
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (o.scenarios < 1 || (o.max_expansions == 0) || (o.grid == 0.0)) {
    std::fprintf(stderr, "--scenarios, --max-expansions and --grid must be positive\n");
    return 2;
  }
  const auto named = named_cases();
  bool multiple = o.cases.empty();
  std::vector<Case> selected;
  for (const auto& name : o.cases) {
    if (name == "multiple") {
      multiple = true;
      continue;
    }
    const auto it = std::find_if(named.begin(), named.end(), [&](const Case& c) { return c.name == name; });
    if (it == named.end()) {
      std::fprintf(stderr, "unknown case '%s'\n", name.c_str());
      return args.usage();
    }
    selected.push_back(*it);
  }
  if (o.cases.empty()) selected = named;

  bool all_verified = true;
  CasePlanner planner;  // every plan of the run
  try {
    if (!o.write_scenarios.empty()) {
      for (Case c : selected) {
        apply(o, c);
        write_scenario_file(c, o.write_scenarios);
      }
      return 0;
    }
    if (!selected.empty()) {
      std::printf(
          "Section 4.2: 3-D kinematic AUV (eq. 2.10), Table 4.5 bounds, T = 0.1 s, control period 1 s, "
          "f = %.2f g + h, goal radius 0.5 m%s\n\n",
          o.g_weight >= 0 ? o.g_weight : selected.front().settings.g_weight,
          o.quick ? ", --quick (20000 expansions)" : "");
      std::printf("%-54s %3s %5s  %-13s %9s %9s %9s %10s  %-9s %s\n", "case", "B", "grid", "status", "time", "expans.",
                  "rate", "length", "verified", "dissertation");
      for (const Case& c : selected) all_verified = run_named(o, c, planner, expect) && all_verified;
    }
    if (multiple) all_verified = run_multiple(o, planner, expect) && all_verified;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  std::printf("\n(dissertation: 2.93 GHz Core 2 Duo; here: this machine, one thread, wall-clock planning time)\n");
  const int outcome = expect.finish();
  return all_verified ? outcome : 1;
}
