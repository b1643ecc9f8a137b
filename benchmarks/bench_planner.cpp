// Planner benchmarks on the Table 4.3 family (tests/data/scenarios/table-4.3, 100
// public scenario files): plan time per scenario (median, mean, p90, worst) and
// expansions per second; on the Table 4.4 family (tests/data/scenarios/table-4.4,
// 100 files, B = 10): success, median and the two slowest files (BM_PlanTable44,
// about 10 s an iteration; skip it with --benchmark_filter=-Table44); and, for
// Table 4.3, Table 4.4, section 4.2.4 and section 4.3.1 full, the planner's own
// share of plan time and the replay floor of each family (BM_PlannerOverhead*:
// the model steps and collision queries of its plans timed alone, so the least
// a plan of this search can take; benchmarks/replay_floor.hpp). The fine cliffs'
// rows are bench_kinematic3d's.
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/kinematic2d.hpp>
#include <sbmpc/models/kinematic3d.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>

#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "replay_floor.hpp"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>
#include <span>
#include <vector>

namespace {

using Model = sbmpc::models::Kinematic2D;

/// A Table 4.3 file as the parser typed it: model, problem, settings, world.
using Case = sbmpc::io::TypedScenario<Model>;

/// The sorted .json files of tests/data/scenarios/<family>.
std::vector<std::filesystem::path> family_files(const char* family) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(SBMPC_DATA_DIR "/scenarios") / family))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

/// Scenario `files` as the parser typed them; with the wall-clock limit off
/// (time_limit = 0) where `no_time_limit`, so that the hard files finish on a
/// loaded machine too.
template <sbmpc::DynamicsModel M>
std::vector<sbmpc::io::TypedScenario<M>> load_family(const std::vector<std::filesystem::path>& files,
                                                     bool no_time_limit) {
  std::vector<sbmpc::io::TypedScenario<M>> out;
  for (const auto& f : files) {
    out.push_back(sbmpc::io::load_scenario(f).as<M>());
    if (no_time_limit) out.back().settings.time_limit = 0.0;
  }
  return out;
}

const std::vector<Case>& table_4_3() {
  static const std::vector<Case> cases = load_family<Model>(family_files("table-4.3"), false);
  return cases;
}

/// The Table 4.4 files with their own settings (B = 10, grid 0.1 m, f = 0.8 g + h,
/// refinement on) but no wall-clock limit; and their file names.
struct Family {
  std::vector<Case> cases;
  std::vector<std::string> names;
};
const Family& table_4_4() {
  static const Family family = [] {
    const auto files = family_files("table-4.4");
    Family out{load_family<Model>(files, true), {}};
    for (const auto& f : files) out.names.push_back(f.filename().string());
    return out;
  }();
  return family;
}

using sbmpc_bench::percentile;

/// Every iteration plans all the scenarios once (one io::ScenarioPlanner rebound
/// to each, as `sbmpc batch` does per thread); on_plan(i, plan) sees each plan.
template <class OnPlan>
sbmpc_bench::FamilyTimes plan_each(benchmark::State& state, const std::vector<Case>& cases, OnPlan&& on_plan) {
  sbmpc_bench::FamilyTimes times(cases.size());
  sbmpc::io::ScenarioPlanner planner;
  for (auto _ : state) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const auto plan = planner.plan_plan(cases[i]);
      benchmark::DoNotOptimize(plan.cost);
      times.add(i, plan);
      on_plan(i, plan);
    }
  }
  return times;
}

void BM_PlanTable43(benchmark::State& state) {
  plan_each(state, table_4_3(), [](std::size_t, const auto&) {}).report(state);
}
BENCHMARK(BM_PlanTable43)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// The Table 4.4 family as BM_PlanTable43 (one io::ScenarioPlanner rebound to each file;
/// each file's median over the iterations, then median / mean / p90 / max over the
/// files), plus the two slowest files' median times (hardest_ms, second_hardest_ms; their
/// names in the label) and how many files needed a search refinement (refined_files).
/// A pass takes about 10 s (two files refine their samples for seconds each), so it
/// runs a fixed 3 iterations: each file's figure is its median of 3 plans.
/// The argument is planner.stall_expansions (0: the files' own settings; 1000: refine
/// once a search stops coming closer to the goal) and changed_plans counts the files
/// whose plan (cost or expansions) differs from the files' own settings'.
void BM_PlanTable44(benchmark::State& state) {
  const auto stall = static_cast<std::size_t>(state.range(0));
  auto [cases, names] = table_4_4();  // a copy, with this stall_expansions
  std::vector<std::pair<double, std::size_t>> own;  // cost, expansions with the files' settings
  if (stall > 0) {
    sbmpc::io::ScenarioPlanner first;
    for (auto& c : cases) {
      const auto plan = first.plan_plan(c);
      own.emplace_back(plan.cost, plan.expansions);
      c.settings.stall_expansions = stall;
    }
  }
  std::vector<char> changed(cases.size(), 0);
  std::vector<std::size_t> refined(cases.size(), 0);  // plans of each file that refined
  const auto times =
      plan_each(state, cases, [&](std::size_t i, const auto& plan) {
        refined[i] += plan.refinements > 0 ? 1 : 0;
        if (stall > 0 && std::pair(plan.cost, plan.expansions) != own[i]) changed[i] = 1;
      });
  times.report(state);
  const std::vector<double> medians = times.medians();
  const std::vector<std::size_t> hard = times.slowest(2);
  state.counters["hardest_ms"] = 1e3 * medians[hard[0]];
  state.counters["second_hardest_ms"] = 1e3 * medians[hard[1]];
  state.counters["refined_files"] =
      static_cast<double>(std::count_if(refined.begin(), refined.end(), [](std::size_t n) { return n > 0; }));
  state.counters["changed_plans"] = static_cast<double>(std::count(changed.begin(), changed.end(), 1));
  state.SetLabel("hardest " + names[hard[0]] + ", " + names[hard[1]]);
}
BENCHMARK(BM_PlanTable44)->Unit(benchmark::kMillisecond)->Iterations(3)->Arg(0)->Arg(1000);

/// The planner's own share of plan time, and the floor under each target: every
/// file is planned warm (median of 5), then once more through a ReplayRecorder,
/// whose replayed model steps and collision queries (the exact ones of that
/// plan, timed alone: benchmarks/replay_floor.hpp) are the file's floor. A
/// planner with no work of its own would still take the floor, so
/// floor_median_ms / floor_mean_ms / floor_max_ms (over the files) bound what
/// this search can reach for the family's median / mean / slowest plan. The
/// shares (model_pct, collision_pct, overhead_pct) are of the summed plan time.
template <sbmpc::DynamicsModel M>
void planner_overhead(benchmark::State& state, const std::vector<sbmpc::io::TypedScenario<M>>& cases) {
  std::vector<double> plan_times(cases.size()), floors(cases.size());
  double model_time = 0.0, query_time = 0.0;
  std::size_t model_calls = 0, queries = 0;
  sbmpc::io::ScenarioPlanner planner;
  for (auto _ : state) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const auto& c = cases[i];
      std::vector<double> t;
      for (int k = 0; k < 5; ++k) t.push_back(planner.plan_plan(c).planning_time_s);
      plan_times[i] = percentile(t, 0.5);
      const sbmpc_bench::Floor f = sbmpc_bench::replay_floor(c.model, *c.world, c.settings, c.problem);
      floors[i] = f.model_s + f.collision_s;
      model_time += f.model_s;
      query_time += f.collision_s;
      model_calls += f.model_calls;
      queries += f.queries;
    }
  }
  const double plan_time = std::accumulate(plan_times.begin(), plan_times.end(), 0.0);
  const double n = static_cast<double>(cases.size());
  state.counters["model_pct"] = 100.0 * model_time / plan_time;
  state.counters["collision_pct"] = 100.0 * query_time / plan_time;
  state.counters["overhead_pct"] = 100.0 * (plan_time - model_time - query_time) / plan_time;
  state.counters["median_ms"] = 1e3 * percentile(plan_times, 0.5);
  state.counters["mean_ms"] = 1e3 * plan_time / n;
  state.counters["max_ms"] = 1e3 * percentile(plan_times, 1.0);
  state.counters["floor_median_ms"] = 1e3 * percentile(floors, 0.5);
  state.counters["floor_mean_ms"] = 1e3 * std::accumulate(floors.begin(), floors.end(), 0.0) / n;
  state.counters["floor_max_ms"] = 1e3 * percentile(floors, 1.0);
  // A check on the replay: no file's floor can exceed its own plan time.
  std::size_t above = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) above += floors[i] > plan_times[i] ? 1 : 0;
  state.counters["files_floor_above_plan"] = static_cast<double>(above);
  state.counters["ns_per_step"] = 1e9 * model_time / static_cast<double>(model_calls);
  state.counters["ns_per_query"] = 1e9 * query_time / static_cast<double>(queries);
}
void BM_PlannerOverheadTable43(benchmark::State& state) {
  planner_overhead(state, table_4_3());
}
void BM_PlannerOverheadTable44(benchmark::State& state) {
  planner_overhead(state, table_4_4().cases);
}
void BM_PlannerOverheadSec424(benchmark::State& state) {
  planner_overhead(state, load_family<sbmpc::models::Kinematic3D>(family_files("sec-4.2.4"), true));
}
void BM_PlannerOverheadSec431Full(benchmark::State& state) {
  planner_overhead(state, load_family<sbmpc::models::NpsAuv2Full>(family_files("sec-4.3.1-full"), true));
}
BENCHMARK(BM_PlannerOverheadTable43)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlannerOverheadTable44)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlannerOverheadSec424)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlannerOverheadSec431Full)->Unit(benchmark::kMillisecond)->Iterations(1);

/// Expansion throughput on one mid-difficulty scenario with a warm workspace.
void BM_ExpansionsWarm(benchmark::State& state) {
  const auto& c = table_4_3()[static_cast<std::size_t>(state.range(0))];
  sbmpc::Sbmpo<Model, sbmpc::collision::World> planner(c.model, *c.world, c.settings);
  std::size_t expansions = 0;
  for (auto _ : state) {
    const auto plan = planner.plan(c.problem);
    expansions += plan.expansions;
    benchmark::DoNotOptimize(plan.cost);
  }
  state.counters["expansions_per_s"] = benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
  state.counters["expansions"] = static_cast<double>(expansions) / state.iterations();
}
BENCHMARK(BM_ExpansionsWarm)->Arg(0)->Arg(17)->Arg(42)->Unit(benchmark::kMicrosecond);

}  // namespace
