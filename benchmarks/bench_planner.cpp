// Planner benchmarks on the Table 4.3 family (tests/data/scenarios/table-4.3, 100
// public scenario files): plan time per scenario (median, mean, p90, worst),
// expansions per second, and the planner's own overhead, i.e. the share of plan
// time not spent in model integration or collision queries; and on the Table 4.4
// family (tests/data/scenarios/table-4.4, 100 files, B = 10): success, median and
// the two slowest files (BM_PlanTable44, about 10 s an iteration; skip it with
// --benchmark_filter=-Table44).
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/kinematic2d.hpp>

#include <benchmark/benchmark.h>

#include "bench_common.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>
#include <span>
#include <vector>

namespace {

using sbmpc::Vec;
using Model = sbmpc::models::Kinematic2D;

/// Records the arguments of every model derivative call and collision query a plan makes,
/// so that exactly that work can be timed on its own afterwards.
struct RecordingModel : Model {
  mutable std::vector<std::pair<State, Input>>* calls = nullptr;
  [[nodiscard]] State derivative(const State& x, const Input& u) const {
    calls->emplace_back(x, u);
    return Model::derivative(x, u);
  }
};
struct RecordingWorld {
  const sbmpc::collision::World* world;
  std::vector<std::pair<Vec<2>, Vec<2>>>* queries;  ///< point (a == b) and segment queries
  std::vector<Vec<2>>* path_points;                 ///< path_free queries, one after another
  std::vector<std::size_t>* path_ends;              ///< where each path_free query ends in path_points
  [[nodiscard]] bool point_free(const Vec<2>& p) const {
    queries->emplace_back(p, p);
    return world->point_free(p);
  }
  [[nodiscard]] bool segment_free(const Vec<2>& a, const Vec<2>& b) const {
    queries->emplace_back(a, b);
    return world->segment_free(a, b);
  }
  [[nodiscard]] bool path_free(std::span<const Vec<2>> points) const {  // as the planner asks the World
    path_points->insert(path_points->end(), points.begin(), points.end());
    path_ends->push_back(path_points->size());
    return world->path_free(points);
  }
};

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

const std::vector<Case>& table_4_3() {
  static const std::vector<Case> cases = [] {
    std::vector<Case> out;
    for (const auto& f : family_files("table-4.3")) out.push_back(sbmpc::io::load_scenario(f).as<Model>());
    return out;
  }();
  return cases;
}

/// The Table 4.4 files with their own settings (B = 10, grid 0.1 m, f = 0.8 g + h,
/// refinement on) but the wall-clock limit off (time_limit = 0), so that the hard
/// files finish on a loaded machine too; and their file names.
struct Family {
  std::vector<Case> cases;
  std::vector<std::string> names;
};
const Family& table_4_4() {
  static const Family family = [] {
    Family out;
    for (const auto& f : family_files("table-4.4")) {
      out.cases.push_back(sbmpc::io::load_scenario(f).as<Model>());
      out.cases.back().settings.time_limit = 0.0;
      out.names.push_back(f.filename().string());
    }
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

/// Share of plan time outside model integration and collision queries: each scenario is
/// planned warm (median of 5), then planned once more recording every model call and
/// collision query; those exact calls are replayed and timed alone. The planner's own
/// overhead is plan time minus that floor.
void BM_PlannerOverheadTable43(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const auto& cases = table_4_3();
  double plan_time = 0.0, model_time = 0.0, query_time = 0.0;
  std::vector<std::pair<Vec<3>, Vec<2>>> calls;
  std::vector<std::pair<Vec<2>, Vec<2>>> queries;
  std::vector<Vec<2>> path_points;
  std::vector<std::size_t> path_ends;
  sbmpc::io::ScenarioPlanner planner;
  for (auto _ : state) {
    for (const auto& c : cases) {
      const Model& plain = c.model;
      std::vector<double> t;
      for (int k = 0; k < 5; ++k) t.push_back(planner.plan_plan(c).planning_time_s);
      plan_time += percentile(t, 0.5);
      calls.clear();
      queries.clear();
      path_points.clear();
      path_ends.clear();
      RecordingModel model;
      model.calls = &calls;
      const RecordingWorld world{c.world.get(), &queries, &path_points, &path_ends};
      sbmpc::Sbmpo<RecordingModel, RecordingWorld> recorder(model, world, c.settings);
      const sbmpc::Problem<RecordingModel> pr{c.problem.start, c.problem.goal, c.problem.state_bounds,
                                              c.problem.input_bounds};
      benchmark::DoNotOptimize(recorder.plan(pr).cost);
      const double dt = c.settings.integration_step;
      auto t0 = Clock::now();
      for (const auto& [x, u] : calls) {
        Vec<3> y = sbmpc::integrate_step(plain, sbmpc::Integrator::euler, x, u, dt);
        benchmark::DoNotOptimize(y);
      }
      model_time += std::chrono::duration<double>(Clock::now() - t0).count();
      std::size_t free_count = 0;
      t0 = Clock::now();
      for (const auto& [a, b] : queries) free_count += c.world->segment_free(a, b);
      for (std::size_t q = 0, begin = 0; q < path_ends.size(); begin = path_ends[q++])
        free_count += c.world->path_free(std::span<const Vec<2>>(path_points.data() + begin, path_ends[q] - begin));
      benchmark::DoNotOptimize(free_count);
      query_time += std::chrono::duration<double>(Clock::now() - t0).count();
    }
  }
  state.counters["model_pct"] = 100.0 * model_time / plan_time;
  state.counters["collision_pct"] = 100.0 * query_time / plan_time;
  state.counters["overhead_pct"] = 100.0 * (plan_time - model_time - query_time) / plan_time;
}
BENCHMARK(BM_PlannerOverheadTable43)->Unit(benchmark::kMillisecond)->Iterations(1);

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
