// Closed-loop benchmarks (issue 10): replanning time per control step of the
// receding-horizon controller, on the public loop-2d files (Table 4.3 field,
// hidden spheres, a moving sphere, an unknown current) and on a 3-D family
// (the section 4.2.4 files, kinematic3d, B = 25, each sphere hidden until
// within 5 m with probability 1/2, a 0.1 m/s current), for the default
// (robust) controller and the naive loop (a fresh plan each period, current
// ignored, moving obstacles as a snapshot, 2 s limit), in the same run.
// Counters: per-step replanning time median / p90 / p99 / max [ms], runs
// reaching the goal without contact, re-rooted share of the steps.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <sbmpc/io/closed_loop.hpp>
#include <sbmpc/io/scenario.hpp>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace io = sbmpc::io;
namespace ctl = sbmpc::control;

std::vector<io::Scenario> family(const std::string& name, bool make_loop) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(SBMPC_DATA_DIR) / "scenarios" / name))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<io::Scenario> out;
  unsigned k = 0;
  for (const auto& f : files) {
    io::Scenario s = io::load_scenario(f);
    if (make_loop) {
      auto t = std::move(s).as<sbmpc::models::Kinematic3D>();
      for (std::size_t i = 0; i < t.loop.hidden.size(); ++i) t.loop.hidden[i] = (i + k) % 2 == 0;
      t.loop.sensing_range = 5.0;
      t.loop.current = sbmpc::Current<3>{sbmpc::Vec<3>(0.07, -0.07, 0.0), Eigen::Matrix3d::Zero()};
      t.loop.max_time = 200.0;
      s = io::make_scenario(std::move(t));
    }
    out.push_back(std::move(s));
    if (++k == 30) break;
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void run_family(benchmark::State& state, const std::vector<io::Scenario>& scenarios, bool naive) {
  ctl::ControllerOptions o;
  if (naive) {
    o.reuse = false;
    o.estimate_current = false;
    o.predict_motion = false;
    o.replan_budget = 2.0;
  }
  std::vector<double> ms;
  int clean = 0, runs = 0;
  std::size_t reroots = 0;
  for (auto _ : state) {
    ms.clear();
    clean = runs = 0;
    reroots = 0;
    for (const auto& sc : scenarios) {
      sc.visit([&](const auto& s) {
        const auto r = io::run_typed(s, s.model, o);
        ++runs;
        if (r.status == ctl::RunStatus::goal_reached && r.min_clearance > 0.0) ++clean;
        for (const auto& p : r.replans) {
          ms.push_back(1e3 * p.planning_time_s);
          if (p.mode == ctl::StepMode::reroot) ++reroots;
        }
      });
    }
  }
  state.counters["step_median_ms"] = quantile(ms, 0.5);
  state.counters["step_p90_ms"] = quantile(ms, 0.9);
  state.counters["step_p99_ms"] = quantile(ms, 0.99);
  state.counters["step_max_ms"] = ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
  state.counters["goal_clean"] = clean;
  state.counters["runs"] = runs;
  state.counters["reroot_share"] = ms.empty() ? 0.0 : static_cast<double>(reroots) / static_cast<double>(ms.size());
}

const std::vector<io::Scenario>& loop2d() {
  static const auto s = family("loop-2d", false);
  return s;
}
const std::vector<io::Scenario>& loop3d() {
  static const auto s = family("sec-4.2.4", true);
  return s;
}

void BM_Loop2d_Robust(benchmark::State& state) { run_family(state, loop2d(), false); }
void BM_Loop2d_Naive(benchmark::State& state) { run_family(state, loop2d(), true); }
void BM_Loop3d_Robust(benchmark::State& state) { run_family(state, loop3d(), false); }
void BM_Loop3d_Naive(benchmark::State& state) { run_family(state, loop3d(), true); }

}  // namespace

BENCHMARK(BM_Loop2d_Robust)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Loop2d_Naive)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Loop3d_Robust)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Loop3d_Naive)->Iterations(1)->Unit(benchmark::kMillisecond);
