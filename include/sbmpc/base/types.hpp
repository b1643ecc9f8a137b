#pragma once
/// \file
/// Basic value types shared by every part of sbmpc: fixed-size vectors,
/// box bounds, the planner settings (Tables 4.2 / 4.7 of the dissertation),
/// the plan result and its status.
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

namespace sbmpc {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

/// v's coordinates as a std::array: the argument of a derivative written once for
/// double and Lanes (LaneDerivativeModel), called from its Vec overload.
template <int N>
[[nodiscard, gnu::always_inline]] inline std::array<double, N> as_array(const Vec<N>& v) {
  std::array<double, N> a;
  for (int i = 0; i < N; ++i) a[static_cast<std::size_t>(i)] = v[i];
  return a;
}
/// The inverse of as_array().
template <std::size_t N>
[[nodiscard, gnu::always_inline]] inline Vec<static_cast<int>(N)> as_vec(const std::array<double, N>& a) {
  Vec<static_cast<int>(N)> v;
  for (std::size_t i = 0; i < N; ++i) v[static_cast<Eigen::Index>(i)] = a[i];
  return v;
}

inline constexpr double infinity = std::numeric_limits<double>::infinity();

/// Axis-aligned box bounds; an infinite entry means "unbounded" in that coordinate.
template <int N>
struct Bounds {
  Vec<N> min = Vec<N>::Constant(-infinity);
  Vec<N> max = Vec<N>::Constant(infinity);

  [[nodiscard]] bool contains(const Vec<N>& x) const {
    for (int i = 0; i < N; ++i)
      if (!(x[i] >= min[i] && x[i] <= max[i])) return false;  // NaN fails too
    return true;
  }
  [[nodiscard]] bool finite() const { return min.allFinite() && max.allFinite(); }
};

/// How one integration step is taken (the dissertation uses forward Euler, ch. 4 intro).
enum class Integrator : std::uint8_t { euler, rk4 };

[[nodiscard]] constexpr std::string_view to_string(Integrator i) {
  return i == Integrator::euler ? "euler" : "rk4";
}

/// Outcome of a search; "no path" is an outcome, not an error.
enum class PlanStatus : std::uint8_t {
  success,        ///< a path into the goal region was found
  no_path,        ///< the sampled search space was exhausted
  limit_reached,  ///< max_expansions, time_limit or max_graph_bytes was hit first
};

[[nodiscard]] constexpr std::string_view to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::success: return "success";
    case PlanStatus::no_path: return "no_path";
    case PlanStatus::limit_reached: return "limit_reached";
  }
  return "unknown";
}

/// SBMPO tuning parameters. Defaults are Table 4.2 (2D kinematic runs); a
/// model's own tuning is `default_settings(model)` (sbmpc/base/model.hpp).
/// \tparam StateDim dimension of the model state (for the per-coordinate grid).
template <int StateDim>
struct Settings {
  int branching = 10;               ///< B: Halton input samples per expansion (Alg. 3)
  /// Implicit state grid cell size per state coordinate (sec. 3.3.1.2);
  /// a value <= 0 or infinite excludes that coordinate from the grid.
  /// Empty (the default): the model's grid, `default_settings(model).grid_resolution`
  /// (e.g. 0.1 m in position only for the kinematic models), filled in by the planner.
  std::optional<Vec<StateDim>> grid_resolution;
  Integrator integrator = Integrator::euler;
  double integration_step = 0.1;    ///< model step inside an edge [s]
  double control_period = 1.0;      ///< duration of one edge (control update) [s]
  double g_weight = 0.8;            ///< priority f = g_weight*g + h_weight*h (Table 4.2)
  double h_weight = 1.0;
  std::size_t max_expansions = 200000;
  double time_limit = 10.0;         ///< wall-clock limit of the whole plan() call [s]; <= 0 disables it
  /// Memory budget of the search graph [bytes]: the search stops with
  /// limit_reached once its node and edge storage (pools, state grid, queue,
  /// counted by capacity) exceeds it. Checked between expansions, so it can be
  /// exceeded by one expansion's B nodes and edges (and a pool's growth step).
  std::size_t max_graph_bytes = std::size_t{4} << 30;
  /// Completeness (issue 13): when the open list runs dry before the goal is
  /// reached, the search doubles its input samples with the next points of
  /// the same Halton sequence (only the new samples are integrated, from
  /// every expanded node) and continues LPA* on the same graph, up to this
  /// many times. The floor: `branching * 2^max_refinements` samples, capped
  /// by max_branching and max_steps_per_expansion (validate.hpp); only then
  /// is the answer no_path. 0 is the dissertation's behaviour (Fig. 4.3:
  /// no_path as soon as the open list is empty).
  int max_refinements = 5;
  /// Refinement on a stalled search (0, the default: off). A search that has
  /// made this many expansions in a row, and at least as many as it had made
  /// before that stretch, without expanding a node closer to the goal (a
  /// smaller h) than every node before, refines at once instead of waiting for
  /// its open list to run dry (e.g. a B = 10 graph flooding a pocket behind an
  /// obstacle, Table 4.4's 021 and 083). The same refinement and the same
  /// max_refinements budget; the stretch restarts after each one. It changes
  /// plans that the search would have found without refining, to better or to
  /// worse ones (measured in the README), so it is off by default: with 0 a
  /// refined search is never worse than the unrefined one.
  std::size_t stall_expansions = 0;
  /// Keep the dormant edges (true, the default): an edge into a node that was
  /// already expanded and that misses the node's exact state takes no part in
  /// rhs (eq. 3.6), but a world change (on_world_changed(), on_obstacles_added())
  /// or reroot() can wake it, so the incremental search keeps it. A planner
  /// that only plans can set false: such an edge is then not stored, which
  /// gives the same plan, bit for bit, in less memory (the cliff terrain at
  /// grid 0.1 m: 6.5 M of its 13.6 M edges). With false, after a world change
  /// replan() plans afresh, and reroot() returns 0 (plan afresh).
  bool keep_dormant_edges = true;

  /// Number of integration steps per edge (control_period / integration_step, rounded).
  [[nodiscard]] int steps_per_edge() const {
    return static_cast<int>(std::lround(control_period / integration_step));
  }
};

/// `s` for a planner that only plans and never replans (io::ScenarioPlanner, the
/// examples' and benchmarks' family planners): keep_dormant_edges false, the same
/// plans in less memory.
template <int StateDim>
[[nodiscard]] Settings<StateDim> plan_only(Settings<StateDim> s) {
  s.keep_dormant_edges = false;
  return s;
}

/// A piecewise-constant control held for `duration` seconds from time `t`.
template <int InputDim>
struct ControlSegment {
  double t = 0.0;
  double duration = 0.0;
  Vec<InputDim> input = Vec<InputDim>::Zero();
};

/// The state at one integration step.
template <int StateDim>
struct TrajectoryPoint {
  double t = 0.0;
  Vec<StateDim> state = Vec<StateDim>::Zero();
};

/// The goal region: a ball of `radius` around `position` (in position space).
template <int PosDim>
struct Goal {
  Vec<PosDim> position = Vec<PosDim>::Zero();
  double radius = 0.5;
  [[nodiscard]] bool contains(const Vec<PosDim>& p) const {
    const double d2 = (p - position).squaredNorm();
    if (d2 > radius * radius * (1.0 + 1e-9)) return false;  // far outside: the same answer without the sqrt
    return std::sqrt(d2) <= radius;                          // |p - position| <= radius, as Eigen's norm()
  }
};

/// Result of SBMPO: status, the control sequence from the start and the
/// trajectory obtained by integrating it (see sbmpc::simulate).
template <int StateDim, int InputDim>
struct Plan {
  PlanStatus status = PlanStatus::no_path;
  double cost = 0.0;                 ///< sum of edge costs along the path
  double path_length = 0.0;          ///< Euclidean length of the trajectory's positions
  double planning_time_s = 0.0;
  std::size_t expansions = 0;        ///< priority-queue pops (Alg. 2 iterations)
  std::size_t nodes = 0;             ///< nodes created in the graph
  std::size_t refinements = 0;       ///< sample doublings made (Settings::max_refinements)
  std::vector<ControlSegment<InputDim>> controls;
  std::vector<TrajectoryPoint<StateDim>> trajectory;
  /// The exact states the search stored at the nodes of the path, start first
  /// (one per control boundary, the goal's entry state last): what the search
  /// integrated and collision-checked. Replaying `controls` must reach each of
  /// them bit for bit at the control boundaries (tests/test_replay_exact.cpp).
  std::vector<Vec<StateDim>> node_states;
};

}  // namespace sbmpc
