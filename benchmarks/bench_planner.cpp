// Planner benchmarks on the Table 4.3 family (tests/data/scenarios/table-4.3, 100
// public scenario files): plan time per scenario (median, mean, p90, worst),
// expansions per second, and the planner's own overhead, i.e. the share of plan
// time not spent in model integration or collision queries.
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/kinematic2d.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <numeric>
#include <vector>

namespace {

using sbmpc::Vec;
using Model = sbmpc::models::Kinematic2D;

/// Counts model derivative calls and collision queries (cheap: two increments).
struct CountingModel : Model {
  mutable std::size_t calls = 0;
  [[nodiscard]] State derivative(const State& x, const Input& u) const {
    ++calls;
    return Model::derivative(x, u);
  }
};
struct CountingWorld {
  const sbmpc::collision::World* world;
  mutable std::size_t queries = 0;
  [[nodiscard]] bool point_free(const Vec<2>& p) const {
    ++queries;
    return world->point_free(p);
  }
  [[nodiscard]] bool segment_free(const Vec<2>& a, const Vec<2>& b) const {
    ++queries;
    return world->segment_free(a, b);
  }
};

struct Case {
  sbmpc::io::Scenario scenario;
  std::unique_ptr<sbmpc::collision::World> world;
  sbmpc::Sbmpo<Model, sbmpc::collision::World>::Problem problem;
  sbmpc::Settings<3> settings;
};

const std::vector<Case>& table_4_3() {
  static const std::vector<Case> cases = [] {
    std::vector<Case> out;
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(SBMPC_DATA_DIR "/scenarios/table-4.3"))
      if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      Case c;
      c.scenario = sbmpc::io::load_scenario(f);
      c.world = std::make_unique<sbmpc::collision::World>(c.scenario.make_world());
      c.problem.start = sbmpc::io::to_vec<3>(c.scenario.start);
      c.problem.goal = {sbmpc::io::to_vec<2>(c.scenario.goal_position), c.scenario.goal_radius};
      c.problem.state_bounds = sbmpc::io::to_bounds<3>(c.scenario.state_bounds);
      c.problem.input_bounds = sbmpc::io::to_bounds<2>(c.scenario.input_bounds);
      c.settings = sbmpc::io::to_settings<3>(c.scenario.settings);
      out.push_back(std::move(c));
    }
    return out;
  }();
  return cases;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

/// Every iteration plans all 100 scenarios once (fresh planner each, as the CLI does).
void BM_PlanTable43(benchmark::State& state) {
  const auto& cases = table_4_3();
  const Model model;
  std::vector<std::vector<double>> times(cases.size());
  std::size_t expansions = 0, successes = 0;
  double total_time = 0.0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      sbmpc::Sbmpo<Model, sbmpc::collision::World> planner(model, *cases[i].world, cases[i].settings);
      const auto plan = planner.plan(cases[i].problem);
      benchmark::DoNotOptimize(plan.cost);
      times[i].push_back(plan.planning_time_s);
      total_time += plan.planning_time_s;
      expansions += plan.expansions;
      successes += plan.status == sbmpc::PlanStatus::success;
    }
  }
  std::vector<double> per_case;  // each scenario's median over iterations
  for (auto& t : times) per_case.push_back(percentile(t, 0.5));
  state.counters["median_ms"] = 1e3 * percentile(per_case, 0.5);
  state.counters["mean_ms"] = 1e3 * std::accumulate(per_case.begin(), per_case.end(), 0.0) / per_case.size();
  state.counters["p90_ms"] = 1e3 * percentile(per_case, 0.9);
  state.counters["max_ms"] = 1e3 * percentile(per_case, 1.0);
  state.counters["success_pct"] = 100.0 * successes / (cases.size() * state.iterations());
  state.counters["expansions_per_s"] = expansions / total_time;
}
BENCHMARK(BM_PlanTable43)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// Share of plan time outside model integration and collision queries: plan with
/// counting adapters, then price the counted calls at their measured unit cost.
void BM_PlannerOverheadTable43(benchmark::State& state) {
  const auto& cases = table_4_3();
  double plan_time = 0.0, model_time = 0.0, query_time = 0.0;
  for (auto _ : state) {
    for (const auto& c : cases) {
      CountingModel model;
      CountingWorld world{c.world.get()};
      sbmpc::Sbmpo<CountingModel, CountingWorld> planner(model, world, c.settings);
      const auto plan = planner.plan({c.problem.start, c.problem.goal, c.problem.state_bounds, c.problem.input_bounds});
      plan_time += plan.planning_time_s;
      // unit costs on this scenario: an Euler step and a 0.2 m segment query near the path
      const Model plain;
      constexpr int reps = 20000;
      Vec<3> x = c.problem.start;
      auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < reps; ++k) {
        x = sbmpc::integrate_step(plain, sbmpc::Integrator::euler, x, Vec<2>(1.0, 0.1), 1e-9);
        benchmark::DoNotOptimize(x);
      }
      const double step_cost = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
      std::size_t free_count = 0;
      t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < reps; ++k) {
        const auto& p = plan.trajectory.empty() ? c.problem.start : plan.trajectory[k % plan.trajectory.size()].state;
        const Vec<2> a = p.head<2>();
        free_count += c.world->segment_free(a, Vec<2>(a + Vec<2>(0.2, 0.0)));
      }
      benchmark::DoNotOptimize(free_count);
      const double query_cost = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
      model_time += static_cast<double>(model.calls) * step_cost;
      query_time += static_cast<double>(world.queries) * query_cost;
    }
  }
  state.counters["model_pct"] = 100.0 * model_time / plan_time;
  state.counters["collision_pct"] = 100.0 * query_time / plan_time;
  state.counters["overhead_pct"] = 100.0 * (plan_time - model_time - query_time) / plan_time;
}
BENCHMARK(BM_PlannerOverheadTable43)->Unit(benchmark::kMillisecond)->Iterations(3);

/// Expansion throughput on one mid-difficulty scenario with a warm workspace.
void BM_ExpansionsWarm(benchmark::State& state) {
  const auto& c = table_4_3()[static_cast<std::size_t>(state.range(0))];
  const Model model;
  sbmpc::Sbmpo<Model, sbmpc::collision::World> planner(model, *c.world, c.settings);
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
