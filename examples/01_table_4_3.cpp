// Reproduces section 4.1.1 / Table 4.3 of Caldwell (2011): the 2-D kinematic AUV
// (eq. 4.1) from (0, 0) to (20, 20) (goal radius 0.5 m) through 30 random circular
// obstacles, Table 4.2 parameters (step 0.1 s, control update 1 s, B = 10,
// grid 0.1 m, f = 0.8 g + h), 100 scenarios, and a Fig. 4.2-like plot.
//
// Usage: 01_table_4_3 [--count N] [--seed S] [--out DIR] [--no-plot]
// Prints success rate, mean/median planning time and mean distance beside the
// dissertation's SBMPC column; every plan is re-verified (replayed from its
// controls and checked against FCL's exact collision queries).
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/kinematic2d.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace {

using sbmpc::Vec;
using Model = sbmpc::models::Kinematic2D;
using Planner = sbmpc::Sbmpo<Model, sbmpc::collision::World>;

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

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// Independent re-check of a plan: replay the controls, compare, check bounds and
/// FCL's exact segment queries, and the goal.
bool verify(const Model& m, const sbmpc::collision::World& world, const Planner::Problem& pr,
            const sbmpc::Settings<3>& s, const sbmpc::Plan<3, 2>& plan) {
  const auto replay = sbmpc::simulate(m, s.integrator, s.integration_step, pr.start, plan.controls);
  if (replay.size() != plan.trajectory.size()) return false;
  for (std::size_t i = 0; i < replay.size(); ++i) {
    if (replay[i].state != plan.trajectory[i].state || !pr.state_bounds.contains(replay[i].state)) return false;
    if (i > 0 && !world.segment_free_fcl(Vec<2>(replay[i - 1].state.head<2>()), Vec<2>(replay[i].state.head<2>())))
      return false;
  }
  return pr.goal.contains(replay.back().state.head<2>());
}

}  // namespace

int main(int argc, char** argv) {
  int count = 100;
  unsigned long seed = 2011;
  std::filesystem::path out_dir = "table_4_3_out";
  bool plot = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: missing value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--count") count = std::stoi(value("--count"));
      else if (a == "--seed") seed = std::stoul(value("--seed"));
      else if (a == "--out") out_dir = value("--out");
      else if (a == "--no-plot") plot = false;
      else {
        std::fprintf(stderr, "unknown argument '%s'\nusage: %s [--count N] [--seed S] [--out DIR] [--no-plot]\n",
                     a.c_str(), argv[0]);
        return 2;
      }
    } catch (const std::exception&) {
      std::fprintf(stderr, "%s: expected a number\n", a.c_str());
      return 2;
    }
  }
  if (count < 1) {
    std::fprintf(stderr, "--count: must be >= 1\n");
    return 2;
  }

  const Model model;
  sbmpc::Settings<3> settings;  // Table 4.2
  settings.branching = 10;
  settings.grid_resolution = sbmpc::default_grid_resolution(model, 0.1);  // 0.1 m in x, y
  settings.integration_step = 0.1;
  settings.control_period = 1.0;
  settings.g_weight = 0.8;
  settings.h_weight = 1.0;

  std::mt19937_64 rng(seed);
  std::vector<double> times, lengths, expansions;
  int successes = 0, verified = 0;
  struct Shown {
    std::vector<Circle> obstacles;
    std::vector<Vec<3>> path;
    double time_s;
  };
  std::vector<Shown> shown;
  std::printf("Table 4.3 reproduction: %d scenarios, seed %lu\n", count, seed);
  for (int k = 0; k < count; ++k) {
    Planner::Problem pr;
    pr.start = Vec<3>(0.0, 0.0, 0.0);
    pr.goal = {Vec<2>(20.0, 20.0), 0.5};
    pr.state_bounds = model.default_state_bounds();
    pr.input_bounds = model.default_input_bounds();
    const auto circles = make_obstacles(rng, pr.start.head<2>(), pr.goal.position);
    sbmpc::collision::World world(2);
    for (const auto& c : circles) world.add(sbmpc::collision::Sphere{Eigen::Vector3d(c.x, c.y, 0.0), c.r});
    Planner planner(model, world, settings);
    const auto plan = planner.plan(pr);
    times.push_back(plan.planning_time_s);
    expansions.push_back(static_cast<double>(plan.expansions));
    if (plan.status == sbmpc::PlanStatus::success) {
      ++successes;
      lengths.push_back(plan.path_length);
      verified += verify(model, world, pr, settings, plan) ? 1 : 0;
      if (shown.size() < 4 && k % std::max(1, count / 4) == 0) {
        Shown s{circles, {}, plan.planning_time_s};
        for (const auto& p : plan.trajectory) s.path.push_back(p.state);
        shown.push_back(std::move(s));
      }
    }
    if ((k + 1) % 10 == 0 || k + 1 == count) std::fprintf(stderr, "\r  planned %d/%d", k + 1, count);
  }
  std::fprintf(stderr, "\n");

  const double rate = 100.0 * successes / count;
  std::printf("\n%-28s %14s %16s\n", "", "sbmpc (here)", "SBMPC (Table 4.3)");
  std::printf("%-28s %13.0f%% %15s\n", "success rate", rate, "100%");
  std::printf("%-28s %12.3f ms %16s\n", "mean planning time", 1e3 * mean(times), "1.59 s");
  std::printf("%-28s %12.3f ms %16s\n", "median planning time", 1e3 * median(times), "0.11 s");
  std::printf("%-28s %12.2f m %16s\n", "mean distance (successes)", mean(lengths), "30.62 m");
  std::printf("%-28s %14.0f\n", "median expansions", median(expansions));
  std::printf("%-28s %10d/%d\n", "plans re-verified", verified, successes);
  std::printf("(dissertation: 2.93 GHz Core 2 Duo; here: this machine, one thread)\n");

  if (plot && !shown.empty()) {
    std::filesystem::create_directories(out_dir);
    const auto data = out_dir / "table_4_3_paths.json";
    {
      std::ofstream f(data);
      f << "{\"title\": \"Table 4.3 scenarios (seed " << seed << ")\", \"goal\": [20, 20, 0.5], \"cases\": [";
      for (std::size_t i = 0; i < shown.size(); ++i) {
        f << (i ? "," : "") << "{\"label\": \"" << shown[i].time_s * 1e3 << " ms\", \"circles\": [";
        for (std::size_t j = 0; j < shown[i].obstacles.size(); ++j)
          f << (j ? "," : "") << "[" << shown[i].obstacles[j].x << "," << shown[i].obstacles[j].y << ","
            << shown[i].obstacles[j].r << "]";
        f << "], \"path\": [";
        for (std::size_t j = 0; j < shown[i].path.size(); ++j)
          f << (j ? "," : "") << "[" << shown[i].path[j][0] << "," << shown[i].path[j][1] << "]";
        f << "]}";
      }
      f << "]}\n";
    }
    const auto png = out_dir / "table_4_3_paths.png";
    const std::string cmd = "/usr/bin/python3 \"" SBMPC_SOURCE_DIR "/examples/plot_paths_2d.py\" \"" +
                            data.string() + "\" \"" + png.string() + "\"";
    if (std::system(cmd.c_str()) == 0) std::printf("plot: %s\n", png.string().c_str());
    else std::fprintf(stderr, "plot failed (needs /usr/bin/python3 with matplotlib); data in %s\n", data.c_str());
  }
  return verified == successes ? 0 : 1;
}
