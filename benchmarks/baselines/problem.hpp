#pragma once
/// \file
/// The section 4.1 comparison problem (Tables 4.3 / 4.4) shared by every
/// baseline in benchmarks/baselines/: the 2-D kinematic model (eq. 4.1), its
/// bounds, circular obstacles, a 0.5 m goal region, model step 0.1 s and
/// control update 1 s (Table 4.2). Every method hands back the control
/// sequence it would execute; `judge()` replays it with the same Euler
/// integration SBMPC uses and decides success the same way for all of them.
/// Not part of the library: benchmark code only.
#include <sbmpc/collision/world.hpp>
#include <sbmpc/base/types.hpp>
#include <sbmpc/core/sbmpo.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/kinematic2d.hpp>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace sbmpc::baselines {

using Model = sbmpc::models::Kinematic2D;

struct Circle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

struct Problem2D {
  std::string name;
  Vec<3> start = Vec<3>::Zero();   ///< x, y, psi
  Vec<2> goal = Vec<2>::Zero();    ///< goal position
  double goal_radius = 0.5;
  Bounds<3> state_bounds;          ///< x, y, psi (psi bounded too: [-2 pi, 2 pi] in the public files)
  Bounds<2> input_bounds;          ///< u in [0, 2] m/s, r in [-15, 15] deg/s
  std::vector<Circle> circles;     ///< the obstacles (every table 4.3/4.4 obstacle is a circle)
  const collision::World* world = nullptr;  ///< the same obstacles, for judge()
  double integration_step = 0.1;   ///< model time step Ts (Table 4.2)
  double control_period = 1.0;     ///< control update period Tc (Table 4.2)
  int horizon = 0;                 ///< N*: control periods of SBMPC's plan (Table 4.2's N)
};

/// A 2-D kinematic scenario as a Problem2D, read from its typed values
/// (io::TypedScenario<Kinematic2D>); `world` points at the scenario's world, so
/// `scenario` must outlive the result.
/// \throws std::invalid_argument if the model is not kinematic2d, the
/// integrator is not Euler or an obstacle is not a sphere.
[[nodiscard]] Problem2D make_problem(const io::Scenario& scenario, int horizon);

/// A problem from its parts, owning its World (tests, one-off runs): the
/// model's default bounds (section 4.1.1), goal radius 0.5 m, Table 4.2 steps,
/// the circles added to a 2-D World. Not copyable or movable (p.world points
/// into it).
struct OwnedProblem {
  collision::World world{2};
  Problem2D p;
  OwnedProblem(const Vec<3>& start, const Vec<2>& goal, std::vector<Circle> circles = {}, int horizon = 20);
  OwnedProblem(const OwnedProblem&) = delete;
  OwnedProblem& operator=(const OwnedProblem&) = delete;
};

/// One control held for `duration` seconds (a whole number of integration steps).
struct AppliedControl {
  Vec<2> input = Vec<2>::Zero();
  double duration = 1.0;
};

/// What a method executed and how it went.
struct Run {
  bool success = false;      ///< reached the goal region with every step in bounds and collision-free
  std::string outcome;       ///< "success", "collision", "out_of_bounds", "input_bounds", "not_reached", "no_solution"
                             ///< (SBMPC: "no_path" / "limit_reached" when it returns no plan)
  double first_update_s = 0.0;  ///< CPU time of the first control update (SBMPC / OMPL: the whole plan)
  double total_s = 0.0;         ///< CPU time of all control updates together
  double distance = 0.0;        ///< path length up to the goal (or to where it stopped)
  int updates = 0;              ///< control updates (optimizations) performed
  std::vector<AppliedControl> controls;  ///< as executed
  std::vector<Vec<3>> path;              ///< state at every integration step, from the start
};

/// Replay `controls` from `p.start` with forward Euler at `p.integration_step`
/// (exactly sbmpc::simulate's arithmetic), stopping at the first step inside
/// the goal region. Fails on the first step that leaves the state bounds or
/// whose segment from the previous step hits an obstacle (World::segment_free),
/// or on an input outside the input bounds. Fills success, outcome, distance,
/// path and controls (truncated where the goal was reached); timing fields are
/// left as given in `timing`.
[[nodiscard]] Run judge(const Problem2D& p, const std::vector<AppliedControl>& controls, Run timing = {});

/// This thread's CPU time in seconds (CLOCK_THREAD_CPUTIME_ID), the clock
/// every method is timed with (the dissertation reports CPU time).
[[nodiscard]] double cpu_seconds();

/// SBMPC on the scenario with its own planner settings (Table 4.2: B = 10,
/// grid 0.1 m, f = 0.8 g + h), judged like every other method. SBMPC plans the
/// whole path in its first update, so first_update_s = total_s = the CPU time
/// of Sbmpo::plan(), updates = 1.
struct SbmpcRun {
  Run run;
  int horizon = 0;  ///< N*: control periods of the plan (0 without a plan)
};

/// run_sbmpc() for a sequence of scenarios with one planner, rebound
/// (Sbmpo::bind) to each scenario's world and settings, its workspace kept.
class SbmpcRunner {
 public:
  [[nodiscard]] SbmpcRun run(const io::Scenario& scenario);

 private:
  Model model_;
  Settings<Model::state_dim> settings_;
  std::optional<Sbmpo<Model, collision::World>> planner_;
};

/// One scenario with a fresh SbmpcRunner.
[[nodiscard]] SbmpcRun run_sbmpc(const io::Scenario& scenario);

/// Median and mean of a sample (0 for an empty one).
[[nodiscard]] double median(std::vector<double> v);
[[nodiscard]] double mean(const std::vector<double>& v);

}  // namespace sbmpc::baselines
