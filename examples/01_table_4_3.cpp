// Reproduces section 4.1.1 / Table 4.3 of Caldwell (2011): the 2-D kinematic AUV
// (eq. 4.1) from (0, 0) to (20, 20) (goal radius 0.5 m) through 30 random circular
// obstacles, Table 4.2 parameters (step 0.1 s, control update 1 s, B = 10,
// grid 0.1 m, f = 0.8 g + h), 100 scenarios, and a Fig. 4.2-like plot.
//
// Usage: 01_table_4_3 [--count N] [--seed S] [--out DIR] [--no-plot] [--expect successes=N] [--delta-u DV,DW]
// Prints success rate, mean/median planning time and mean distance beside the
// dissertation's SBMPC column; every plan is re-verified (replayed from its
// controls and checked against FCL's exact collision queries). Each scenario is
// an io::TypedScenario (world built by io::make_scenario), planned by one
// io::ScenarioPlanner. --expect successes=N: exit 1 unless N plans succeed.
// Also the success rate of the dissertation's search (planner.max_refinements 0):
// a plan that refined (its B = 10 graph ran dry) is planned again without refinement.
// --delta-u DV,DW: also plan every scenario with delta-u sampling (sec. 5.2,
// Fig. 5.3b; Problem::input_change = (DV m/s, DW rad/s)) and print control
// smoothness (sum and max of |u_k+1 - u_k| over consecutive controls) and path
// cost beside plain input sampling.
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/kinematic2d.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "common.hpp"

namespace {

namespace ex = sbmpc::examples;
using sbmpc::Vec;
using Model = sbmpc::models::Kinematic2D;
namespace io = sbmpc::io;

/// Control smoothness of one plan: sum and max of |u_k+1 - u_k| per input.
struct Smoothness {
  Vec<2> sum = Vec<2>::Zero(), max = Vec<2>::Zero();
};
template <class Plan>
Smoothness smoothness(const Plan& plan) {
  Smoothness s;
  for (std::size_t k = 1; k < plan.controls.size(); ++k) {
    const Vec<2> d = (plan.controls[k].input - plan.controls[k - 1].input).cwiseAbs();
    s.sum += d;
    s.max = s.max.cwiseMax(d);
  }
  return s;
}

struct Circle {
  double x, y, r;
};

/// Section 4.1.1 setup: 30 circles, radius U[0.5, 1.5] m ("various sizes"),
/// centres U[1, 19]^2, each kept at least 1 m clear of the start and goal.
std::vector<Circle> make_obstacles(std::mt19937_64& rng, const Vec<2>& start, const Vec<2>& goal) {
  std::uniform_real_distribution<double> c(1.0, 19.0), r(0.5, 1.5);
  std::vector<Circle> out;
  while (out.size() < 30) {
    const Circle k{c(rng), c(rng), r(rng)};
    const Vec<2> p(k.x, k.y);
    if ((p - start).norm() < k.r + 1.0 || (p - goal).norm() < k.r + 1.0) continue;
    out.push_back(k);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 100;
  unsigned long seed = 2011;
  std::filesystem::path out_dir = "table_4_3_out";
  bool plot = true;
  ex::Expectations expect;
  std::optional<Vec<2>> delta_u;
  ex::Args args("[--count N] [--seed S] [--out DIR] [--no-plot] [--expect successes=N] [--delta-u DV,DW]");
  args.value("--count", count).value("--seed", seed).value("--out", out_dir).flag("--no-plot", plot, false);
  args.value("--delta-u", std::function<bool(const std::string&)>([&](const std::string& v) {
    double a = 0, b = 0;
    char tail = 0;
    if (std::sscanf(v.c_str(), "%lf,%lf%c", &a, &b, &tail) != 2 || !(a >= 0) || !(b >= 0)) return false;
    delta_u = Vec<2>(a, b);
    return true;
  }));
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (count < 1) {
    std::fprintf(stderr, "--count: must be >= 1\n");
    return 2;
  }

  const Model model;
  const auto settings = sbmpc::default_settings(model);  // Table 4.2: B = 10, grid 0.1 m, T = 0.1 s, 1 s, f = 0.8 g + h

  std::mt19937_64 rng(seed);
  std::vector<double> times, lengths, expansions;
  int successes = 0, verified = 0;
  // Refinement (issue 13): plans that refined are planned again with the dissertation's
  // search (max_refinements 0); every other plan is that search's plan bit for bit.
  int refined = 0, dissertation_successes = 0;
  struct Shown {
    std::vector<Circle> obstacles;
    std::vector<Vec<2>> path;
    double time_s;
  };
  std::vector<Shown> shown;
  io::ScenarioPlanner planner;  // one workspace for every scenario
  // --delta-u: per setting (0 plain, 1 delta-u) over the scenarios both solve
  struct Tally {
    int solved = 0, verified = 0;
    Vec<2> sum = Vec<2>::Zero(), max = Vec<2>::Zero();
    double cost = 0.0;
    std::vector<double> times;
  };
  Tally tally[2];
  int both = 0;
  std::printf("Table 4.3 reproduction: %d scenarios, seed %lu\n", count, seed);
  for (int k = 0; k < count; ++k) {
    io::TypedScenario<Model> t;
    t.info.name = "table-4.3/" + std::to_string(k);
    t.problem = sbmpc::default_problem(model, Vec<3>(0.0, 0.0, 0.0), {Vec<2>(20.0, 20.0), 0.5});
    t.settings = settings;
    const auto circles = make_obstacles(rng, t.problem.start.head<2>(), t.problem.goal.position);
    for (const auto& c : circles) t.info.obstacles.emplace_back(sbmpc::collision::Sphere{Eigen::Vector3d(c.x, c.y, 0.0), c.r});
    std::optional<io::TypedScenario<Model>> dt;
    if (delta_u) {
      dt = t;
      dt->problem.input_change = *delta_u;
    }
    const io::Scenario scenario = io::make_scenario(std::move(t));
    const auto& sc = scenario.as<Model>();
    const auto plan = planner.plan_plan(sc);
    times.push_back(plan.planning_time_s);
    expansions.push_back(static_cast<double>(plan.expansions));
    if (plan.refinements > 0) {
      ++refined;
      io::TypedScenario<Model> plain = sc;
      plain.settings.max_refinements = 0;
      dissertation_successes += planner.plan_plan(plain).status == sbmpc::PlanStatus::success;
    } else {
      dissertation_successes += plan.status == sbmpc::PlanStatus::success;
    }
    if (plan.status == sbmpc::PlanStatus::success) {
      ++successes;
      lengths.push_back(plan.path_length);
      verified += ex::verify(sc.model, *sc.world, sc.problem, sc.settings, plan).empty() ? 1 : 0;
      if (shown.size() < 4 && k % std::max(1, count / 4) == 0) {
        Shown s{circles, {}, plan.planning_time_s};
        for (const auto& p : plan.trajectory) s.path.push_back(model.position(p.state));
        shown.push_back(std::move(s));
      }
    }
    if (dt) {
      const io::Scenario ds = io::make_scenario(std::move(*dt));
      const auto& dsc = ds.as<Model>();
      const auto dplan = planner.plan_plan(dsc);
      tally[0].solved += plan.status == sbmpc::PlanStatus::success;
      tally[1].solved += dplan.status == sbmpc::PlanStatus::success;
      tally[1].times.push_back(dplan.planning_time_s);
      if (dplan.status == sbmpc::PlanStatus::success)
        tally[1].verified += ex::verify(dsc.model, *dsc.world, dsc.problem, dsc.settings, dplan).empty() ? 1 : 0;
      if (plan.status == sbmpc::PlanStatus::success && dplan.status == sbmpc::PlanStatus::success) {
        ++both;
        int i = 0;
        for (const auto* p : {&plan, &dplan}) {
          const Smoothness sm = smoothness(*p);
          tally[i].sum += sm.sum;
          tally[i].max = tally[i].max.cwiseMax(sm.max);
          tally[i].cost += p->cost;
          ++i;
        }
      }
    }
    if ((k + 1) % 10 == 0 || k + 1 == count) std::fprintf(stderr, "\r  planned %d/%d", k + 1, count);
  }
  std::fprintf(stderr, "\n");

  const double rate = 100.0 * successes / count;
  std::printf("\n%-28s %14s %16s\n", "", "sbmpc (here)", "SBMPC (Table 4.3)");
  std::printf("%-28s %13.0f%% %15s\n", "success rate", rate, "100%");
  std::printf("%-28s %12.3f ms %16s\n", "mean planning time", 1e3 * ex::mean(times), "1.59 s");
  std::printf("%-28s %12.3f ms %16s\n", "median planning time", 1e3 * ex::median(times), "0.11 s");
  std::printf("%-28s %12.2f m %16s\n", "mean distance (successes)", ex::mean(lengths), "30.62 m");
  std::printf("%-28s %14.0f\n", "median expansions", ex::median(expansions));
  std::printf("%-28s %10d/%d\n", "plans re-verified", verified, successes);
  std::printf("%-28s %13.0f%% %15s  (max_refinements 0; %d of %d plans refined)\n", "success, no refinement",
              100.0 * dissertation_successes / count, "", refined, count);
  std::printf("(dissertation: 2.93 GHz Core 2 Duo; here: this machine, one thread)\n");

  if (delta_u) {
    std::printf("\nDelta-u sampling (sec. 5.2, Fig. 5.3b): |du| <= (%.3g m/s, %.3g rad/s) per control\n", (*delta_u)[0],
                (*delta_u)[1]);
    std::printf("(smoothness and cost over the %d scenarios both settings solve; max over all of them)\n", both);
    std::printf("%-36s %16s %16s\n", "", "plain u", "delta-u");
    std::printf("%-36s %16d %16d\n", "successes", tally[0].solved, tally[1].solved);
    std::printf("%-36s %16s %13d/%d\n", "plans re-verified", "-", tally[1].verified, tally[1].solved);
    const double n = std::max(both, 1);
    std::printf("%-36s %16.3f %16.3f\n", "mean sum |dv| per plan [m/s]", tally[0].sum[0] / n, tally[1].sum[0] / n);
    std::printf("%-36s %16.3f %16.3f\n", "mean sum |dw| per plan [rad/s]", tally[0].sum[1] / n, tally[1].sum[1] / n);
    std::printf("%-36s %16.3f %16.3f\n", "max |dv| [m/s]", tally[0].max[0], tally[1].max[0]);
    std::printf("%-36s %16.3f %16.3f\n", "max |dw| [rad/s]", tally[0].max[1], tally[1].max[1]);
    std::printf("%-36s %16.3f %16.3f\n", "mean path cost", tally[0].cost / n, tally[1].cost / n);
    std::printf("%-36s %16.3f %16.3f\n", "median planning time [ms]", 1e3 * ex::median(times),
                1e3 * ex::median(tally[1].times));
  }

  if (plot && !shown.empty()) {
    ex::plot(SBMPC_SOURCE_DIR "/examples/plot_paths_2d.py", out_dir, "table_4_3_paths", [&](std::ostream& f) {
      f << "{\"title\": \"Table 4.3 scenarios (seed " << seed << ")\", \"goal\": [20, 20, 0.5], \"cases\": [";
      for (std::size_t i = 0; i < shown.size(); ++i) {
        f << (i ? "," : "") << "{\"label\": \"" << shown[i].time_s * 1e3 << " ms\", \"circles\": [";
        for (std::size_t j = 0; j < shown[i].obstacles.size(); ++j)
          f << (j ? "," : "") << "[" << shown[i].obstacles[j].x << "," << shown[i].obstacles[j].y << ","
            << shown[i].obstacles[j].r << "]";
        f << "], \"path\": ";
        ex::write_rows(f, shown[i].path);
        f << "}";
      }
      f << "]}\n";
    });
  }
  expect.check("successes", successes);
  const int outcome = expect.finish();
  return verified == successes && tally[1].verified == tally[1].solved ? outcome : 1;
}
