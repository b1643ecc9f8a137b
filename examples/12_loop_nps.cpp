// Closed-loop SBMPC with model mismatch (issue 10, example 4): the NPS AUV II
// *decoupled* model (eqs. 2.27-2.29) plans, the *full* 6-DOF model (eqs.
// 2.21-2.26) is the plant, in a water current, through the section 4.3.1
// field (60 spheres, Table 4.7 planner: step 0.5 s, control period 10 s,
// B = 20), and over the section 4.3.2 steep hill (the "lower" 5 m hill, where
// the one-shot decoupled plan replayed on the full model hits the hill).
// Designs: the same model as plant (no mismatch), the full plant without and
// with a current, with 10 % perturbed coefficients, and the full plant in the
// current replanning every 5 s with a 0.5 m clearance margin.
//
// Usage: 12_loop_nps [--count N] [--current C] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]
// --expect keys: DESIGN.goal_clean for DESIGN = same, full, current, perturbed, margin; hill.STATUS.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sbmpc/io/closed_loop.hpp>
#include <string>
#include <vector>

#include "common.hpp"
#include "loop_common.hpp"
#include "sec_4_3_2_hill.hpp"

namespace ex = sbmpc::examples;
namespace io = sbmpc::io;
namespace ctl = sbmpc::control;
using sbmpc::Vec;
using Decoupled = sbmpc::models::NpsAuv2Decoupled;
using Full = sbmpc::models::NpsAuv2Full;

int main(int argc, char** argv) {
  int count = 20;
  double current = 0.15;
  std::string out = "example_output/12_loop_nps";
  bool no_plot = false;
  ex::Expectations expect;
  ex::Args args("[--count N] [--current C] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]");
  args.value("--count", count).value("--current", current).value("--out", out).flag("--no-plot", no_plot).help();
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (count < 1 || count > 100) return std::fprintf(stderr, "--count: must be in [1, 100]\n"), 2;

  struct Design {
    const char* key;
    const char* name;
    bool full_plant;
    bool in_current;
    bool perturbed;
    ctl::ControllerOptions options;
  };
  ctl::ControllerOptions base;
  base.replan_budget = 0.0;         // an expansion budget instead of wall clock: the runs are deterministic
  base.replan_expansions = 5000;
  ctl::ControllerOptions margin = base;
  margin.replan_period = 5.0;
  margin.clearance = 0.5;
  const std::vector<Design> designs{
      {"same", "decoupled plans, decoupled plant", false, false, false, base},
      {"full", "decoupled plans, full plant", true, false, false, base},
      {"current", "full plant in the current", true, true, false, base},
      {"perturbed", "full plant, current, 10 % perturbed", true, true, true, base},
      {"margin", "current + replan 5 s + 0.5 m margin", true, true, false, margin},
  };
  std::vector<ex::LoopTally> tallies(designs.size());
  const std::filesystem::path dir = std::filesystem::path(SBMPC_DATA_DIR) / "scenarios" / "sec-4.3.1-decoupled";
  ex::Rng rng(4301);
  for (int n = 0; n < count; ++n) {
    char file[16];
    std::snprintf(file, sizeof file, "%03d.json", n);
    auto s = io::load_scenario(dir / file).as<Decoupled>();
    const double a = rng.uniform(0, 2 * 3.141592653589793);
    s.loop.max_time = 400.0;
    for (std::size_t d = 0; d < designs.size(); ++d) {
      auto t = s;
      if (designs[d].in_current) t.loop.current = sbmpc::Current<3>{Vec<3>(current * std::cos(a), current * std::sin(a), 0.0), Eigen::Matrix3d::Zero()};
      const Full plant = designs[d].perturbed ? io::perturbed(Full{}, {static_cast<std::uint64_t>(n), 0.1}) : Full{};
      const auto run = designs[d].full_plant ? io::run_typed(t, plant, designs[d].options)
                                             : io::run_typed(t, t.model, designs[d].options);
      tallies[d].add(run, t.settings.control_period, t.info.name.substr(0, 24));
      if (n == 0 && d == 2 && !no_plot) {
        t.loop.plant = "nps_auv2_full";
        const io::Scenario sc = io::make_scenario(t);
        ex::plot_run(sc, io::run_scenario(sc, base), out, "sec_4_3_1_full_plant_current", "decoupled plans, full plant, current");
      }
    }
    ex::progress("scenario", n + 1, count);
  }
  std::printf("Section 4.3.1 field, %d scenarios, current %.2f m/s (random horizontal direction), control period 10 s\n\n",
              count, current);
  ex::LoopTally::header();
  for (std::size_t d = 0; d < designs.size(); ++d) {
    tallies[d].print(designs[d].name);
    expect.check(std::string(designs[d].key) + ".goal_clean", tallies[d].goal_clean);
  }
  for (std::size_t d = 0; d < designs.size(); ++d)
    if (!tallies[d].failures.empty()) std::printf("  %s, not clean: %s\n", designs[d].name, tallies[d].failures.c_str());

  // The steep hill (sec. 4.3.2), lower 5 m hill, start at rest heading at the goal.
  ex::Scene hill;
  hill.key = "lower";
  hill.name = "sec-4.3.2 lower hill, closed loop";
  hill.z_top = -15.0;
  auto settings = sbmpc::default_settings(Full{});
  settings.time_limit = 0.0;
  settings.max_expansions = 20000;
  auto h = hill.scenario(Decoupled{}, settings).as<Decoupled>();
  h.loop.max_time = 300.0;
  h.loop.plant = "nps_auv2_full";
  ctl::ControllerOptions ho;
  ho.replan_budget = 0.0;  // the expansion limit bounds each search
  ho.replan_expansions = 20000;
  const auto hr = io::run_typed(h, Full{}, ho);
  std::printf("\nsec. 4.3.2 lower hill, decoupled plans, full plant: %s after %.0f s, %zu replans, path %.1f m, "
              "min clearance %.2f m\n",
              std::string(ctl::to_string(hr.status)).c_str(), hr.trajectory.back().t, hr.replans.size(),
              hr.path_length, hr.min_clearance);
  expect.check("hill." + std::string(ctl::to_string(hr.status)), "yes");
  if (!no_plot) {
    const io::Scenario sc = io::make_scenario(h);
    ex::plot_run(sc, io::run_scenario(sc, ho), out, "sec_4_3_2_hill", "lower hill: decoupled plans, full plant");
  }
  return expect.finish();
}
