// Reproduces section 4.4 of Caldwell (2011), the tuning parameters of SBMPC with
// the 3-D kinematic model on a section 4.2.4 scenario (40 spheres):
//  4.4.1 sample number B = 10, 12, ..., 40 at grid 0.1 m: computation time
//        (Fig. 4.17) and path cost (Fig. 4.19);
//  4.4.2 grid resolution at B = 25: computation time (Fig. 4.20) and path cost
//        (Fig. 4.21).
// One scenario is noisy (the dissertation's own explanation of Fig. 4.17 is the
// path's luck with obstacle clusters), so both sweeps are then repeated over the
// public 4.2.4 scenarios, reporting the success rate and the median and spread
// (quartiles, 10th / 90th percentiles) of time and of cost / straight-line distance.
// Settings otherwise as the scenario files (T = 0.1 s, period 1 s, f = 0.8 g + h).
//
// Usage: 04_sec_4_4_tuning [--scenario K] [--scenarios N] [--samples LO:HI:STEP]
//            [--grids G1,G2,...] [--max-expansions N] [--g-weight W] [--repeats R]
//            [--out DIR] [--no-plot] [--expect KEY=VALUE,...]
// Defaults: scenario 0, all 100 scenarios, samples 10:40:2, grids
// 0.05,0.1,0.15,0.2,0.25,0.3,0.4,0.5,0.6,0.8,1.0, a budget of 20000 expansions
// per plan (a plan that needs more counts as a failure, its time as spent),
// 3 repeats of each single-scenario plan (minimum time; the search itself is
// deterministic). --scenarios 0 skips the family sweep.
// Every successful plan is re-verified (see 03_sec_4_2_scenarios.hpp); all
// plans share one planner (rebound to each world). --expect (CTest): exit 1
// unless each single-scenario point ends as given (single.samples.20=success,
// single.grids.0.5=limit) and each family row solves as many scenarios as
// given (family.samples.20=2, family.grids.0.1=2).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "03_sec_4_2_scenarios.hpp"
#include "common.hpp"

namespace {

using namespace sbmpc_examples::sec42;
namespace ex = sbmpc::examples;
using ex::quantile;

struct Options {
  int scenario = 0;
  int scenarios = 100;
  int b_lo = 10, b_hi = 40, b_step = 2;
  std::vector<double> grids{0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0};
  std::size_t max_expansions = 20000;
  double g_weight = -1.0;
  int repeats = 3;
  bool plot = true;
  std::filesystem::path out = "sec_4_4_out";
};

struct Run {
  bool success = false;
  bool verified = false;
  double time_s = 0.0;
  double cost = 0.0;
  double expansions = 0.0;
};

CasePlanner planner;  // every plan of the run: one workspace, rebound to each world and settings

Run plan_once(const Case& base, int branching, double grid, const Options& o, int repeats) {
  const Model m;
  Case c = base;
  c.settings.branching = branching;
  c.settings.grid_resolution = m.grid_resolution(grid);
  c.settings.max_expansions = o.max_expansions;
  if (o.g_weight >= 0.0) c.settings.g_weight = o.g_weight;
  const World world = make_world(c);
  Run r;
  r.time_s = 1e300;
  for (int k = 0; k < std::max(1, repeats); ++k) {
    const Plan plan = planner.plan(c, world);
    r.time_s = std::min(r.time_s, plan.planning_time_s);
    if (k == 0) {
      r.success = plan.status == sbmpc::PlanStatus::success;
      r.cost = plan.cost;
      r.expansions = static_cast<double>(plan.expansions);
      r.verified = r.success && verify(m, world, c.problem, c.settings, plan).empty();
    }
  }
  return r;
}

std::string fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// Parameter value -> plan of one scenario, printed as the dissertation's figure pairs.
struct Sweep {
  std::string name;  // "samples" / "grids"
  std::vector<double> values;
};

int failures_verification = 0;
ex::Expectations expect;  // --expect: single.samples.B=success|limit, family.grids.G=N, ...
const bool tty = isatty(STDERR_FILENO) != 0;  // progress only on a terminal

std::string single_sweep(const Options& o, const Case& c, const Sweep& s) {
  std::ostringstream json;
  json << "[";
  const bool samples = s.name == "samples";
  std::printf("\n%s on %s (%s)\n",
              samples ? "4.4.1 sample number, grid 0.1 m (Figs. 4.17, 4.19)"
                      : "4.4.2 grid resolution, B = 25 (Figs. 4.20, 4.21)",
              c.title.c_str(), c.name.c_str());
  std::printf("%8s  %-8s %10s %10s %11s\n", samples ? "B" : "grid [m]", "status", "time", "cost [m]", "expansions");
  for (std::size_t k = 0; k < s.values.size(); ++k) {
    const double v = s.values[k];
    const Run r = samples ? plan_once(c, static_cast<int>(v), 0.1, o, o.repeats) : plan_once(c, 25, v, o, o.repeats);
    if (r.success && !r.verified) ++failures_verification;
    expect.check("single." + s.name + "." + fmt(samples ? "%.0f" : "%g", v), r.success ? "success" : "limit");
    std::printf("%8s  %-8s %8.1f ms %10s %11.0f%s\n", fmt(samples ? "%.0f" : "%.2f", v).c_str(),
                r.success ? "success" : "limit", 1e3 * r.time_s, r.success ? fmt("%.2f", r.cost).c_str() : "-",
                r.expansions, r.success && !r.verified ? "  VERIFICATION FAILED" : "");
    std::fflush(stdout);
    json << (k ? "," : "") << "[" << v << "," << (r.success ? 1 : 0) << "," << r.time_s << "," << r.cost << ","
         << r.expansions << "]";
  }
  json << "]";
  return json.str();
}

std::string family_sweep(const Options& o, const std::vector<Case>& cases, const Sweep& s) {
  std::ostringstream json;
  json << "[";
  const bool samples = s.name == "samples";
  std::printf("\n%s over %zu scenarios (budget %zu expansions per plan)\n",
              samples ? "4.4.1 sample number, grid 0.1 m" : "4.4.2 grid resolution, B = 25", cases.size(),
              o.max_expansions);
  std::printf("%8s %8s %11s %23s %11s %21s %9s\n", samples ? "B" : "grid [m]", "success", "median", "time IQR",
              "time p90", "cost/dist med [IQR]", "med exp");
  for (std::size_t k = 0; k < s.values.size(); ++k) {
    const double v = s.values[k];
    std::vector<double> times, ratios, exps;
    int ok = 0;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const Case& c = cases[i];
      const Run r = samples ? plan_once(c, static_cast<int>(v), 0.1, o, 1) : plan_once(c, 25, v, o, 1);
      times.push_back(r.time_s);
      exps.push_back(r.expansions);
      if (r.success) {
        ++ok;
        if (!r.verified) ++failures_verification;
        const double straight =
            (c.problem.goal.position - Model{}.position(c.problem.start)).norm() - c.problem.goal.radius;
        ratios.push_back(r.cost / straight);
      }
      if (tty) std::fprintf(stderr, "\r  %s %s: %zu/%zu", s.name.c_str(), fmt("%g", v).c_str(), i + 1, cases.size());
    }
    if (tty) std::fprintf(stderr, "\r%60s\r", "");
    expect.check("family." + s.name + "." + fmt(samples ? "%.0f" : "%g", v), ok);
    const double rate = 100.0 * ok / static_cast<double>(cases.size());
    std::printf("%8s %7.0f%% %8.1f ms   [%7.1f, %7.1f] ms %8.1f ms   %5.3f [%5.3f, %5.3f] %9.0f\n",
                fmt(samples ? "%.0f" : "%.2f", v).c_str(), rate, 1e3 * quantile(times, 0.5),
                1e3 * quantile(times, 0.25), 1e3 * quantile(times, 0.75), 1e3 * quantile(times, 0.9),
                quantile(ratios, 0.5), quantile(ratios, 0.25), quantile(ratios, 0.75), quantile(exps, 0.5));
    std::fflush(stdout);
    json << (k ? "," : "") << "[" << v << "," << rate;
    for (const double q : {0.1, 0.25, 0.5, 0.75, 0.9}) json << "," << quantile(times, q);
    for (const double q : {0.25, 0.5, 0.75}) json << "," << quantile(ratios, q);
    json << "," << quantile(exps, 0.5) << "]";
  }
  json << "]";
  return json.str();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  ex::Args args(
      "[--scenario K] [--scenarios N] [--samples LO:HI:STEP] [--grids G1,G2,...] [--max-expansions N] "
      "[--g-weight W] [--repeats R] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]");
  args.value("--scenario", o.scenario)
      .value("--scenarios", o.scenarios)
      .value("--samples",
             [&](const std::string& v) { return std::sscanf(v.c_str(), "%d:%d:%d", &o.b_lo, &o.b_hi, &o.b_step) == 3; })
      .value("--grids",
             [&](const std::string& v) {
               o.grids.clear();
               std::stringstream ss(v);
               for (std::string g; std::getline(ss, g, ',');) {
                 const auto x = ex::parse_number<double>(g);
                 if (!x) return false;
                 o.grids.push_back(*x);
               }
               return true;
             })
      .value("--max-expansions", o.max_expansions)
      .value("--g-weight", o.g_weight)
      .value("--repeats", o.repeats)
      .value("--out", o.out)
      .flag("--no-plot", o.plot, false)
      .help();
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (o.b_lo < 1 || o.b_step < 1 || o.b_hi < o.b_lo || o.grids.empty() || o.max_expansions == 0 || o.scenarios < 0 ||
      std::any_of(o.grids.begin(), o.grids.end(), [](double g) { return !(g > 0.0); })) {
    std::fprintf(stderr, "bad sweep ranges\n");
    return args.usage();
  }

  try {
    const auto files = sec424_files();
    if (o.scenario < 0 || o.scenario >= static_cast<int>(files.size())) {
      std::fprintf(stderr, "--scenario: must be in [0, %zu)\n", files.size());
      return 2;
    }
    const auto t0 = std::chrono::steady_clock::now();
    Sweep samples{"samples", {}}, grids{"grids", o.grids};
    for (int b = o.b_lo; b <= o.b_hi; b += o.b_step) samples.values.push_back(b);
    const Case one = load_case(files[static_cast<std::size_t>(o.scenario)]);
    std::printf(
        "Section 4.4 tuning sweeps: 3-D kinematic model, T = 0.1 s, period 1 s, f = %.2f g + h, "
        "budget %zu expansions, min of %d runs per point\n",
        o.g_weight >= 0 ? o.g_weight : one.settings.g_weight, o.max_expansions, o.repeats);
    std::printf(
        "(dissertation: Fig. 4.17 nonlinear in B, slow and costly at B = 10, 12, best near 14, rising "
        "from 14 to 22, 0.5 s at B = 26 vs 0.29 s at 36; Fig. 4.19 cost larger at B = 10, 12, then flat; "
        "Fig. 4.20 time not monotonic in the grid; Fig. 4.21 cost tends to grow with the grid)\n");
    std::ostringstream json;
    json << "{\"scenario\": \"" << one.title << "\", \"budget\": " << o.max_expansions
         << ", \"single\": {\"samples\": " << single_sweep(o, one, samples)
         << ", \"grids\": " << single_sweep(o, one, grids) << "}";
    const int n = std::min<int>(o.scenarios, static_cast<int>(files.size()));
    if (n > 0) {
      std::vector<Case> cases;
      for (int k = 0; k < n; ++k) cases.push_back(load_case(files[static_cast<std::size_t>(k)]));
      json << ", \"family\": {\"n\": " << n << ", \"samples\": " << family_sweep(o, cases, samples)
           << ", \"grids\": " << family_sweep(o, cases, grids) << "}";
    }
    json << "}\n";
    std::printf("\ntotal sweep time %.1f s; plans failing re-verification: %d\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), failures_verification);
    if (o.plot)
      ex::plot(SBMPC_SOURCE_DIR "/examples/plot_sweeps.py", o.out, "sec_4_4_sweeps",
               [&](std::ostream& f) { f << json.str(); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  const int outcome = expect.finish();
  return failures_verification == 0 ? outcome : 1;
}
