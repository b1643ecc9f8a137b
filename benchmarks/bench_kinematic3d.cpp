// 3-D kinematic planning benchmarks (section 4.2 of Caldwell 2011):
//  - BM_PlanSec424: the 100 public 4.2.4 scenario files with their own settings
//    (B = 25, grid 0.1 m, f = 0.8 g + h), one planner rebound to each as `sbmpc batch` does:
//    median / mean / p90 / worst plan time, success, expansions per second.
//    Target: median under 20 ms (dissertation: 0.15 s median, 0.43 s mean).
//  - BM_PlanSec424_GPlusH: the same with f = g + h (slow: about a minute per
//    iteration; skip with --benchmark_filter=-GPlusH).
//  - BM_PlanNamed: steep hill (spheres / terrain) and local minima, warm workspace.
//  - BM_PlanCliffCoarse: the cliff as 39 spheres / one box / one polygon / terrain
//    at grid 0.5 m (the 0.1 m runs take 0.4-0.8 M expansions: examples/03).
//  - BM_PlanCliffFine: the cliff at the dissertation's grid 0.1 m, as 39 spheres
//    (/0, sec. 4.2.2: B = 35) and as terrain (/1, also B = 35), with examples/03's
//    cliff budget of 800000 expansions; one plan each (about 10 s and up to 550 MB
//    each): time, expansions, status, graph bytes and peak resident memory; /x/1 keeps
//    the dormant edges (the library's default), /x/0 does not (`sbmpc plan`'s planner).
//  - BM_PlannerOverheadCliff: the fine cliffs' replay floor, the model steps and
//    collision queries of that plan timed alone (about a minute per row).
//  - BM_SegmentCliff: one 0.2 m swept-segment query near the cliff for each
//    representation (the dissertation blamed the 39 spheres for its 117 s).
// Skip the slow rows with --benchmark_filter=-'GPlusH|CliffFine|OverheadCliff'.
#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "replay_floor.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "../examples/03_sec_4_2_scenarios.hpp"

namespace {

using namespace sbmpc_examples::sec42;

/// The sec-4.2.4 files as the parser typed them (wall-clock limit off, as load_case()).
const std::vector<sbmpc::io::TypedScenario<Model>>& sec424() {
  static const std::vector<sbmpc::io::TypedScenario<Model>> cases = [] {
    std::vector<sbmpc::io::TypedScenario<Model>> out;
    for (const auto& f : sec424_files()) {
      out.push_back(sbmpc::io::load_scenario(f).as<Model>());
      out.back().settings.time_limit = 0.0;
    }
    return out;
  }();
  return cases;
}

/// Every iteration plans all 100 files with one planner rebound to each (as `sbmpc batch` per
/// thread: io::ScenarioPlanner, which keeps no dormant edges).
void plan_family(benchmark::State& state, double g_weight) {
  const auto& cases = sec424();
  sbmpc_bench::FamilyTimes times(cases.size());
  std::vector<sbmpc::Settings<6>> settings;  // each file's, with the g_weight override
  settings.reserve(cases.size());
  for (const auto& c : cases) {
    settings.push_back(sbmpc::plan_only(c.settings));
    if (g_weight > 0) settings.back().g_weight = g_weight;
  }
  std::optional<Planner> planner;
  for (auto _ : state) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const auto& s = settings[i];
      if (planner)
        planner->bind(cases[i].model, *cases[i].world, s);
      else
        planner.emplace(cases[i].model, *cases[i].world, s);
      const Plan plan = planner->plan(cases[i].problem);
      benchmark::DoNotOptimize(plan.cost);
      times.add(i, plan);
    }
  }
  times.report(state);
}

void BM_PlanSec424(benchmark::State& state) { plan_family(state, -1.0); }
BENCHMARK(BM_PlanSec424)->Unit(benchmark::kMillisecond)->MinTime(5.0);

void BM_PlanSec424_GPlusH(benchmark::State& state) { plan_family(state, 1.0); }
BENCHMARK(BM_PlanSec424_GPlusH)->Unit(benchmark::kMillisecond)->Iterations(1);

void plan_warm(benchmark::State& state, Case c, double grid) {
  const Model model;
  if (grid > 0) c.settings.grid_resolution = model.grid_resolution(grid);
  c.settings.max_expansions = 200000;
  const World world = make_world(c);
  Planner planner(model, world, c.settings);
  std::size_t expansions = 0, successes = 0;
  for (auto _ : state) {
    const Plan plan = planner.plan(c.problem);
    expansions += plan.expansions;
    successes += plan.status == sbmpc::PlanStatus::success;
    benchmark::DoNotOptimize(plan.cost);
  }
  state.counters["expansions"] = static_cast<double>(expansions) / static_cast<double>(state.iterations());
  state.counters["expansions_per_s"] = benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
  state.counters["success_pct"] = 100.0 * static_cast<double>(successes) / static_cast<double>(state.iterations());
}

void BM_PlanNamed(benchmark::State& state) {
  const Case cases[] = {steep_hill(), steep_hill_terrain(), local_minima()};
  const Case& c = cases[state.range(0)];
  state.SetLabel(c.name);
  plan_warm(state, c, -1.0);
}
BENCHMARK(BM_PlanNamed)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_PlanCliffCoarse(benchmark::State& state) {
  const Case cases[] = {cliff(), cliff_box(), cliff_polygon(), cliff_terrain()};
  const Case& c = cases[state.range(0)];
  state.SetLabel(c.name + " grid 0.5");
  plan_warm(state, c, 0.5);
}
BENCHMARK(BM_PlanCliffCoarse)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->Iterations(3);

/// The fine cliff i (0: 39 spheres, 1: terrain) with its own settings, examples/03's
/// budget of 800000 expansions and no wall-clock limit.
Case fine_cliff(std::int64_t i) {
  const Case cases[] = {cliff(), cliff_terrain()};
  Case c = cases[i];
  c.settings.max_expansions = 800000;
  c.settings.time_limit = 0.0;
  return c;
}

/// The cliff at grid 0.1 m, one plan from a new planner: /0 the 39 spheres with B = 35
/// (sec. 4.2.2, the dissertation's 117.02 s row), /1 the cliff as terrain; the cases'
/// own settings (examples/03_sec_4_2_scenarios.hpp: grid 0.1 m in position, T = 0.1 s,
/// period 1 s, f = 0.8 g + h, no wall-clock limit) with examples/03's cliff budget of
/// 800000 expansions. Counters: planning time, expansions, success (1/0; the status is
/// in the label), graph_bytes() after the plan, the bytes per node and per edge,
/// the edges re-integrated for their end state, and the peak resident memory.
/// peak_rss_bytes is VmHWM reset just before the world and planner are built
/// (/proc/self/clear_refs), so it is this row's own peak, including the process's
/// baseline (rss_start_bytes: the loaded families and what earlier rows left mapped).
/// Where that reset fails the label says "process peak": the figure is then the
/// lifetime peak of the process (run the row alone, --benchmark_filter=BM_PlanCliffFine/1).
/// The second argument is Settings::keep_dormant_edges: 1 the library's default (an
/// incremental planner), 0 a planner that only plans (`sbmpc plan`; the same plan,
/// without the edges dormant at once: dormant_dropped).
void BM_PlanCliffFine(benchmark::State& state) {
  Case c = fine_cliff(state.range(0));
  c.settings.keep_dormant_edges = state.range(1) != 0;
  const bool own_peak = sbmpc_bench::reset_peak_rss();
  const std::size_t rss_start = sbmpc_bench::rss_bytes();
  const Model model;
  const World world = make_world(c);
  Planner planner(model, world, c.settings);
  Plan plan;
  for (auto _ : state) {
    plan = planner.plan(c.problem);
    benchmark::DoNotOptimize(plan.cost);
  }
  state.counters["planning_time_s"] = plan.planning_time_s;
  state.counters["expansions"] = static_cast<double>(plan.expansions);
  state.counters["success"] = plan.status == sbmpc::PlanStatus::success ? 1.0 : 0.0;
  const auto bytes = [](std::size_t n) {  // printed in binary units (Mi, Gi)
    return benchmark::Counter(static_cast<double>(n), benchmark::Counter::kDefaults, benchmark::Counter::kIs1024);
  };
  state.counters["graph_bytes"] = bytes(planner.graph_bytes());
  state.counters["nodes"] = static_cast<double>(planner.node_count());
  state.counters["edges"] = static_cast<double>(planner.edge_count());
  state.counters["node_bytes"] = static_cast<double>(Planner::node_bytes());
  state.counters["edge_bytes"] = static_cast<double>(Planner::edge_bytes());
  state.counters["end_replays"] = static_cast<double>(planner.stats().end_replays);  // edges re-integrated for their end state
  state.counters["dormant_dropped"] = static_cast<double>(planner.stats().dormant_dropped);
  state.counters["peak_rss_bytes"] = bytes(sbmpc_bench::peak_rss_bytes());
  state.counters["rss_start_bytes"] = bytes(rss_start);
  char grid[16];
  std::snprintf(grid, sizeof grid, "%.2g", (*c.settings.grid_resolution)[0]);
  state.SetLabel(c.name + " B " + std::to_string(c.settings.branching) + " grid " + grid + ": " +
                 std::string(sbmpc::to_string(plan.status)) + (own_peak ? "" : ", process peak"));
}
BENCHMARK(BM_PlanCliffFine)->ArgsProduct({{0, 1}, {1, 0}})->Unit(benchmark::kSecond)->Iterations(1);

/// The fine cliffs' floor (benchmarks/replay_floor.hpp): the exact model steps and
/// collision queries of the BM_PlanCliffFine plan, replayed and timed alone, against that
/// plan's time (one plan each: about a minute a row). floor_s bounds what this search,
/// with these settings and expansions, can reach; overhead_pct is the rest's share. The
/// plan keeps no dormant edges, as `sbmpc plan` (the same steps and queries either way).
void BM_PlannerOverheadCliff(benchmark::State& state) {
  Case c = fine_cliff(state.range(0));
  c.settings = sbmpc::plan_only(c.settings);
  const Model model;
  const World world = make_world(c);
  double plan_s = 0.0;
  sbmpc_bench::Floor f;
  for (auto _ : state) {
    {
      Planner planner(model, world, c.settings);
      plan_s = planner.plan(c.problem).planning_time_s;
    }
    f = sbmpc_bench::replay_floor(model, world, c.settings, c.problem);
  }
  state.counters["planning_time_s"] = plan_s;
  state.counters["floor_s"] = f.model_s + f.collision_s;
  state.counters["model_pct"] = 100.0 * f.model_s / plan_s;
  state.counters["collision_pct"] = 100.0 * f.collision_s / plan_s;
  state.counters["overhead_pct"] = 100.0 * (plan_s - f.model_s - f.collision_s) / plan_s;
  state.counters["steps"] = static_cast<double>(f.model_calls);
  state.counters["queries"] = static_cast<double>(f.queries);
  state.counters["expansions"] = static_cast<double>(f.expansions);
  state.SetLabel(c.name);
}
BENCHMARK(BM_PlannerOverheadCliff)->DenseRange(0, 1)->Unit(benchmark::kSecond)->Iterations(1);

void BM_SegmentCliff(benchmark::State& state) {
  const Case cases[] = {cliff(), cliff_box(), cliff_polygon(), cliff_terrain()};
  const Case& c = cases[state.range(0)];
  state.SetLabel(c.name);
  const World world = make_world(c);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(8.0, 22.0), y(-5.0, 30.0), z(-20.0, -2.0), d(-0.1, 0.1);
  std::vector<std::pair<Vec<3>, Vec<3>>> segs(4096);
  for (auto& [a, b] : segs) {
    a = Vec<3>(x(rng), y(rng), z(rng));
    b = a + Vec<3>(2 * d(rng), 2 * d(rng), d(rng));
  }
  (void)world.point_free(segs[0].first);  // builds the grid
  std::size_t k = 0, free_count = 0;
  for (auto _ : state) {
    const auto& [a, b] = segs[k++ & 4095u];
    free_count += world.segment_free(a, b) ? 1 : 0;
  }
  benchmark::DoNotOptimize(free_count);
  state.counters["free_pct"] = 100.0 * static_cast<double>(free_count) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SegmentCliff)->DenseRange(0, 3);

}  // namespace
