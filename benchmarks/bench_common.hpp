#pragma once
// Shared by the planning benchmarks: the per-family timing report.
#include <benchmark/benchmark.h>
#include <sbmpc/base/types.hpp>

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace sbmpc_bench {

/// Nearest-rank quantile q in [0, 1] of a non-empty sample.
inline double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

/// Planning times of a scenario family over benchmark iterations: each
/// scenario's median over the iterations, then median / mean / p90 / max over
/// the scenarios, success rate and expansions per second as counters.
class FamilyTimes {
 public:
  explicit FamilyTimes(std::size_t scenarios) : times_(scenarios) {}

  template <int S, int I>
  void add(std::size_t scenario, const sbmpc::Plan<S, I>& plan) {
    times_[scenario].push_back(plan.planning_time_s);
    total_time_ += plan.planning_time_s;
    expansions_ += plan.expansions;
    successes_ += plan.status == sbmpc::PlanStatus::success ? 1 : 0;
    ++plans_;
  }

  void report(benchmark::State& state) const {
    std::vector<double> per_case;  // each scenario's median over iterations
    for (const auto& t : times_) per_case.push_back(percentile(t, 0.5));
    state.counters["median_ms"] = 1e3 * percentile(per_case, 0.5);
    state.counters["mean_ms"] =
        1e3 * std::accumulate(per_case.begin(), per_case.end(), 0.0) / static_cast<double>(per_case.size());
    state.counters["p90_ms"] = 1e3 * percentile(per_case, 0.9);
    state.counters["max_ms"] = 1e3 * percentile(per_case, 1.0);
    state.counters["success_pct"] = 100.0 * static_cast<double>(successes_) / static_cast<double>(plans_);
    state.counters["expansions_per_s"] = static_cast<double>(expansions_) / total_time_;
  }

 private:
  std::vector<std::vector<double>> times_;
  double total_time_ = 0.0;
  std::size_t expansions_ = 0, successes_ = 0, plans_ = 0;
};

}  // namespace sbmpc_bench
