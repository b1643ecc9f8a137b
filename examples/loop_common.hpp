#pragma once
/// \file
/// What the closed-loop examples (examples/09-12) share: a generator of
/// scenarios like the contract's loop-2d samples (unseen ones, by seed), the
/// summary of a set of runs, and the run document + plot of one run.
/// Not part of the library: example code only.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sbmpc/io/closed_loop.hpp>
#include <sbmpc/io/scenario.hpp>
#include <string>
#include <vector>

#include "common.hpp"

namespace sbmpc::examples {

/// SplitMix64 stream (portable: the same scenarios on every platform).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed * 0x2545F4914F6CDD1Dull + 1) {}
  double uniform(double lo, double hi) {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * (static_cast<double>(z >> 11) * 0x1.0p-53);
  }

 private:
  std::uint64_t s_;
};

/// What a generated loop-2d-like scenario contains.
struct LoopField {
  int spheres = 30;             ///< the Table 4.3 field: radius 0.5-1.5 m, centres in [1, 19]^2
  double hidden_fraction = 0.5; ///< each static sphere hidden with this probability (sensing 5 m)
  bool moving = true;           ///< one 1 m sphere crossing the diagonal near (10, 10)
  double cross_from = 8.0, cross_to = 12.0;  ///< when it crosses the diagonal [s]
  double cross_spread = 2.0;    ///< crossing point (10 + d, 10 + d), |d| <= cross_spread
  bool current = true;          ///< a uniform current of 0.1-0.3 m/s in a random direction
};

/// A scenario like the contract's loop-2d samples: start (0, 0) heading 0,
/// goal (20, 20) radius 0.5, Table 4.2 planner, sensing range 5 m,
/// loop.max_time 120 s. Different seeds give unseen scenarios.
[[nodiscard]] inline io::TypedScenario<models::Kinematic2D> loop2d_like(std::uint64_t seed,
                                                                       const LoopField& o = {}) {
  using models::Kinematic2D;
  Rng rng(seed);
  io::TypedScenario<Kinematic2D> s;
  s.info.name = "loop-2d-like/" + std::to_string(seed);
  const Kinematic2D m;
  s.problem = default_problem(m, Vec<3>(0, 0, 0), Goal<2>{Vec<2>(20, 20), 0.5});
  s.settings = default_settings(m);
  while (static_cast<int>(s.info.obstacles.size()) < o.spheres) {
    const Vec<2> c(rng.uniform(1, 19), rng.uniform(1, 19));
    const double r = rng.uniform(0.5, 1.5);
    if (c.norm() <= r + 1.0 || (c - Vec<2>(20, 20)).norm() <= r + 1.0) continue;  // keep start and goal clear
    s.info.obstacles.push_back(collision::Sphere{Eigen::Vector3d(c[0], c[1], 0), r});
    s.loop.hidden.push_back(rng.uniform(0, 1) < o.hidden_fraction);
    s.loop.velocity.push_back(Vec<2>::Zero());
  }
  if (o.moving) {
    const double along = rng.uniform(-o.cross_spread, o.cross_spread), speed = rng.uniform(0.3, 0.6),
                 tc = rng.uniform(o.cross_from, o.cross_to);
    const double side = rng.uniform(0, 1) < 0.5 ? 1.0 : -1.0;
    const Vec<2> q(10 + along, 10 + along), n = side * Vec<2>(1, -1) / std::sqrt(2.0);
    const Vec<2> c0 = q - speed * tc * n;
    s.info.obstacles.push_back(collision::Sphere{Eigen::Vector3d(c0[0], c0[1], 0), 1.0});
    s.loop.hidden.push_back(false);
    s.loop.velocity.push_back(speed * n);
  }
  if (o.current) {
    const double a = rng.uniform(0, 2 * std::numbers::pi), c = rng.uniform(0.1, 0.3);
    s.loop.current = Current<2>{Vec<2>(c * std::cos(a), c * std::sin(a)), Eigen::Matrix2d::Zero()};
  }
  s.loop.sensing_range = 5.0;
  s.loop.max_time = 120.0;
  return io::make_scenario(std::move(s)).as<Kinematic2D>();  // the world built, the problem validated
}

/// Summary of a set of runs of one loop design.
struct LoopTally {
  int runs = 0, goal = 0, goal_clean = 0, collision = 0, other = 0;
  std::vector<double> clearance, length, replan_ms, expansions;
  int over_control_period = 0;
  std::string failures;  ///< "name: status" of the runs that did not reach the goal cleanly

  template <int S, int I, int P>
  void add(const control::Run<S, I, P>& r, double control_period, const std::string& name = "") {
    ++runs;
    if (r.status != control::RunStatus::goal_reached || !(r.min_clearance > 0.0))
      failures += (failures.empty() ? "" : ", ") + name + " " + std::string(control::to_string(r.status));
    if (r.status == control::RunStatus::goal_reached) {
      ++goal;
      if (r.min_clearance > 0.0) ++goal_clean;
      length.push_back(r.path_length);
    } else if (r.status == control::RunStatus::collision) {
      ++collision;
    } else {
      ++other;
    }
    if (std::isfinite(r.min_clearance)) clearance.push_back(r.min_clearance);
    for (const auto& p : r.replans) {
      replan_ms.push_back(1e3 * p.planning_time_s);
      expansions.push_back(static_cast<double>(p.expansions));
      if (p.planning_time_s > control_period) ++over_control_period;
    }
  }

  /// One table row: design, goal, contact-free goal, collisions, min / median clearance, median length, replan times.
  void print(const char* design) const {
    const double min_clear = clearance.empty() ? 0.0 : *std::min_element(clearance.begin(), clearance.end());
    std::printf("| %-34s | %2d/%d | %2d/%d | %2d | %7.3f | %6.3f | %6.2f | %7.3f | %7.3f | %8.3f | %8.2f | %d |\n", design,
                goal, runs, goal_clean, runs, collision, min_clear, median(clearance), median(length),
                median(replan_ms), quantile(replan_ms, 0.9), quantile(replan_ms, 0.99),
                replan_ms.empty() ? 0.0 : *std::max_element(replan_ms.begin(), replan_ms.end()), over_control_period);
  }
  static void header() {
    std::printf("| design | goal | goal, no contact | collisions | min clearance [m] | median clearance [m] | "
                "median length [m] | replan median [ms] | p90 [ms] | p99 [ms] | max [ms] | replans > control period |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  }
};

/// Write `run`'s document and its plot (examples/plot_run.py) under `dir`.
inline void plot_run(const io::Scenario& scenario, const io::RunOutcome& run, const std::filesystem::path& dir,
                     const std::string& stem, const std::string& title) {
  std::filesystem::create_directories(dir);
  const auto sc = dir / (stem + ".scenario.json");
  const auto rn = dir / (stem + ".run.json");
  io::write_scenario(scenario, sc);
  io::write_run(run, rn);
  const std::string cmd = "/usr/bin/python3 " SBMPC_SOURCE_DIR "/examples/plot_run.py '" + sc.string() + "' '" +
                          rn.string() + "' '" + (dir / (stem + ".png")).string() + "' --title '" + title + "'";
  if (std::system(cmd.c_str()) == 0) std::printf("plot: %s\n", (dir / (stem + ".png")).string().c_str());
  else std::fprintf(stderr, "plot failed (needs /usr/bin/python3 with matplotlib); data in %s\n", rn.string().c_str());
}

}  // namespace sbmpc::examples
