#pragma once
// Shared by the planning benchmarks: the per-family timing report and the
// process's resident memory (Linux /proc).
#include <benchmark/benchmark.h>
#include <sbmpc/base/types.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <cstddef>
#include <fstream>
#include <numeric>
#include <string>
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

  /// Each scenario's median time over the iterations [s], in scenario order.
  [[nodiscard]] std::vector<double> medians() const {
    std::vector<double> out;
    for (const auto& t : times_) out.push_back(percentile(t, 0.5));
    return out;
  }

  /// The `k` slowest scenarios by their median time, slowest first.
  [[nodiscard]] std::vector<std::size_t> slowest(std::size_t k) const {
    const std::vector<double> m = medians();
    std::vector<std::size_t> order(m.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return m[a] > m[b]; });
    order.resize(std::min(k, order.size()));
    return order;
  }

 private:
  std::vector<std::vector<double>> times_;
  double total_time_ = 0.0;
  std::size_t expansions_ = 0, successes_ = 0, plans_ = 0;
};

/// One "Name:   123 kB" field of /proc/self/status in bytes (0 when absent).
inline std::size_t proc_status_bytes(const std::string& field) {
  std::ifstream f("/proc/self/status");
  std::string key;
  while (f >> key) {
    if (key == field + ":") {
      std::size_t kb = 0;
      f >> kb;
      return kb * 1024;
    }
    f.ignore(1 << 16, '\n');
  }
  return 0;
}

/// Resident set size of this process now [bytes] (VmRSS).
inline std::size_t rss_bytes() { return proc_status_bytes("VmRSS"); }

/// Peak resident set size [bytes]: VmHWM, i.e. since the process started or
/// since the last successful reset_peak_rss(); getrusage's ru_maxrss (a
/// lifetime peak) where /proc is not there.
inline std::size_t peak_rss_bytes() {
  if (const std::size_t hwm = proc_status_bytes("VmHWM")) return hwm;
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return static_cast<std::size_t>(r.ru_maxrss) * 1024;
}

/// Resets VmHWM to the current RSS (Linux >= 4.0: "5" written to
/// /proc/self/clear_refs), so that peak_rss_bytes() measures from here on.
/// False when that is not possible: the peak is then the process's lifetime peak.
inline bool reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.flush();
  return static_cast<bool>(f);
}

}  // namespace sbmpc_bench
