// Planning benchmarks on the section 4.3.1 family (tests/data/scenarios/
// sec-4.3.1-{decoupled,full}, 100 public files each) with the NPS AUV II
// decoupled and full models, Table 4.7 parameters. One iteration plans all 100
// scenarios; counters give the per-scenario plan time (median, mean, p90, max in
// ms over every plan of the run), the success rate, the median expansions and
// expansions per second, plus the share of plan time spent in the model and in
// collision queries (measured by a separate, instrumented pass; its timed model
// and world have no lane derivative and no path query, so that pass is the search
// one rollout and one segment query at a time, not the lane search timed above:
// bench_planner's BM_PlannerOverheadSec431Full gives the floor of the search as it runs).
// Targets (issue 4): median under 20 ms (decoupled) and 50 ms (full).
#include "../examples/common.hpp"
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>
#include <vector>

namespace {

using sbmpc::Vec;
namespace io = sbmpc::io;
namespace col = sbmpc::collision;

/// A scenario file as the parser typed it (model, problem, Table 4.7 settings, world).
template <class M>
using Case = io::TypedScenario<M>;

template <class M>
const std::vector<Case<M>>& family(const char* dir) {
  static const std::vector<Case<M>> cases = [dir] {
    std::vector<Case<M>> out;
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(SBMPC_DATA_DIR) / "scenarios" / dir))
      if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      out.push_back(io::load_scenario(f).as<M>());
      out.back().settings.time_limit = 0.0;  // the expansion budget (200000) bounds every plan
    }
    return out;
  }();
  return cases;
}

/// Linearly interpolated quantile (examples/common.hpp).
using sbmpc::examples::quantile;

/// Cost of one steady_clock::now() pair, subtracted from the timed calls below.
double clock_pair_seconds() {
  static const double v = [] {
    constexpr int n = 200000;
    const auto t0 = std::chrono::steady_clock::now();
    double sink = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto a = std::chrono::steady_clock::now();
      const auto b = std::chrono::steady_clock::now();
      sink += std::chrono::duration<double>(b - a).count();
    }
    benchmark::DoNotOptimize(sink);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
  }();
  return v;
}

/// Wraps a model and times derivative() (steady_clock per call; the clock's cost is subtracted).
template <class M>
struct TimedModel : M {
  mutable double seconds = 0.0;
  mutable std::size_t calls = 0;
  [[nodiscard]] typename M::State derivative(const typename M::State& x, const typename M::Input& u) const {
    const auto t0 = std::chrono::steady_clock::now();
    auto d = M::derivative(x, u);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++calls;
    return d;
  }
};
struct TimedWorld {
  const col::World* world;
  mutable double seconds = 0.0;
  mutable std::size_t calls = 0;
  [[nodiscard]] bool point_free(const Vec<3>& p) const {
    const auto t0 = std::chrono::steady_clock::now();
    const bool r = world->point_free(p);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++calls;
    return r;
  }
  [[nodiscard]] bool segment_free(const Vec<3>& a, const Vec<3>& b) const {
    const auto t0 = std::chrono::steady_clock::now();
    const bool r = world->segment_free(a, b);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++calls;
    return r;
  }
};

template <class M>
void plan_family(benchmark::State& state, const char* dir) {
  const auto& cases = family<M>(dir);
  io::ScenarioPlanner planner;  // one workspace rebound to every scenario, as `sbmpc batch` per thread
  std::vector<double> ms, expansions;
  double total_s = 0.0, total_expansions = 0.0;
  int successes = 0, plans = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const auto plan = planner.plan_plan(cases[i]);
      benchmark::DoNotOptimize(plan.cost);
      ms.push_back(1e3 * plan.planning_time_s);
      expansions.push_back(static_cast<double>(plan.expansions));
      total_s += plan.planning_time_s;
      total_expansions += static_cast<double>(plan.expansions);
      successes += plan.status == sbmpc::PlanStatus::success ? 1 : 0;
      ++plans;
    }
  }
  state.counters["median_ms"] = quantile(ms, 0.5);
  state.counters["mean_ms"] = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  state.counters["p90_ms"] = quantile(ms, 0.9);
  state.counters["max_ms"] = ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
  state.counters["success_pct"] = 100.0 * successes / std::max(1, plans);
  state.counters["median_expansions"] = quantile(expansions, 0.5);
  state.counters["expansions_per_s"] = total_s > 0 ? total_expansions / total_s : 0.0;

  // One instrumented pass: where the time goes (model / collision / the rest).
  TimedModel<M> timed_model;
  double model_s = 0.0, world_s = 0.0, plan_s = 0.0;
  const double clock = clock_pair_seconds();
  for (const auto& c : cases) {
    TimedWorld tw{c.world.get()};
    sbmpc::Sbmpo<TimedModel<M>, TimedWorld> p(timed_model, tw, c.settings);
    typename sbmpc::Sbmpo<TimedModel<M>, TimedWorld>::Problem pr;
    pr.start = c.problem.start;
    pr.goal = c.problem.goal;
    pr.state_bounds = c.problem.state_bounds;
    pr.input_bounds = c.problem.input_bounds;
    timed_model.seconds = 0.0;
    timed_model.calls = 0;
    const auto plan = p.plan(pr);
    const double overhead = clock * static_cast<double>(timed_model.calls + tw.calls);
    // A timed interval holds about one clock call (half a pair); the plan time holds two per call.
    model_s += timed_model.seconds - 0.5 * clock * static_cast<double>(timed_model.calls);
    world_s += tw.seconds - 0.5 * clock * static_cast<double>(tw.calls);
    plan_s += plan.planning_time_s - overhead;
  }
  state.counters["model_share_pct"] = plan_s > 0 ? 100.0 * model_s / plan_s : 0.0;
  state.counters["collision_share_pct"] = plan_s > 0 ? 100.0 * world_s / plan_s : 0.0;
}

void BM_Plan_4_3_1_Decoupled(benchmark::State& state) {
  plan_family<sbmpc::models::NpsAuv2Decoupled>(state, "sec-4.3.1-decoupled");
}
void BM_Plan_4_3_1_Full(benchmark::State& state) { plan_family<sbmpc::models::NpsAuv2Full>(state, "sec-4.3.1-full"); }

}  // namespace

BENCHMARK(BM_Plan_4_3_1_Decoupled)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Plan_4_3_1_Full)->Unit(benchmark::kMillisecond)->MinTime(2.0);
