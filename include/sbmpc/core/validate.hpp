#pragma once
/// \file
/// The library's checks of what it is asked to plan: settings (Tables 4.2 /
/// 4.7 style tuning) and problems (start, goal, bounds) against a model and a
/// collision checker. The planner runs them before every plan(); the scenario
/// parser delegates to them, so a C++ caller and the command line get the same
/// answer. Errors are ProblemError, whose field() is the scenario-format path
/// of the offending value (`start.state[2]`, `goal.position`, `grid_resolution`).
#include <sbmpc/base/collision.hpp>
#include <sbmpc/base/problem.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sbmpc {

/// A rejected setting or problem: `field()` names it, what() is "field: reason".
class ProblemError : public std::invalid_argument {
 public:
  ProblemError(std::string field, const std::string& reason)
      : std::invalid_argument(field + ": " + reason), field_(std::move(field)), reason_(reason) {}
  [[nodiscard]] const std::string& field() const { return field_; }
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  std::string field_;
  std::string reason_;
};

/// Documented ceilings on the counts that scale a search's memory and time.
/// B (samples per expansion). An expansion updates each of its B targets by
/// scanning the target's in-edges, so its cost can grow as B^2 / (cells
/// reached): on the Table 4.3 base B = 1e5 took 19 s for one expansion, past
/// any time_limit (checked between expansions); B = 1e4 plans in about 1 s.
inline constexpr int max_branching = 10'000;
inline constexpr double max_steps_per_edge = 1'000'000.0;  ///< control_period / integration_step
/// B x steps per edge: integration steps (and segment checks) of one expansion,
/// which runs between two checks of time_limit.
inline constexpr double max_steps_per_expansion = 10'000'000.0;
/// A gridded coordinate's cells must stay within +-max_grid_cells of 0 over the
/// state bounds (cell indices are 64-bit and computed in double, exact below
/// 2^53 ~ 9e15; finer grids would make distinct cells collide).
inline constexpr double max_grid_cells = 1.0e15;

namespace detail {
inline std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}
inline std::string at(const char* field, int i) { return std::string(field) + "[" + std::to_string(i) + "]"; }
}  // namespace detail

/// Check settings on their own. \throws ProblemError naming the field.
template <int S>
void validate(const Settings<S>& s) {
  using detail::num;
  if (s.branching < 1) throw ProblemError("branching", "must be >= 1, got " + std::to_string(s.branching));
  if (s.branching > max_branching)
    throw ProblemError("branching", "must be <= " + std::to_string(max_branching) + ", got " + std::to_string(s.branching));
  if (!(s.integration_step > 0.0) || !std::isfinite(s.integration_step))
    throw ProblemError("integration_step", "must be finite and > 0, got " + num(s.integration_step));
  if (!(s.control_period >= s.integration_step) || !std::isfinite(s.control_period))
    throw ProblemError("control_period", "must be finite and >= integration_step, got " + num(s.control_period));
  const double ratio = s.control_period / s.integration_step;
  if (ratio > max_steps_per_edge)
    throw ProblemError("control_period", "more than " + num(max_steps_per_edge) +
                                             " integration steps per control period (" + num(ratio) + ")");
  if (static_cast<double>(s.branching) * std::round(ratio) > max_steps_per_expansion)
    throw ProblemError("branching", "branching x integration steps per control period must be <= " +
                                        num(max_steps_per_expansion) + " (the work of one expansion), got " +
                                        std::to_string(s.branching) + " x " + num(std::round(ratio)));
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    throw ProblemError("control_period", "must be a whole multiple of integration_step (" + num(s.control_period) +
                                             " / " + num(s.integration_step) + " = " + num(ratio) + ")");
  if (s.max_refinements < 0 || s.max_refinements > 30)
    throw ProblemError("max_refinements", "must be in [0, 30], got " + std::to_string(s.max_refinements));
  if (!(s.g_weight >= 0.0) || !std::isfinite(s.g_weight))
    throw ProblemError("g_weight", "must be finite and >= 0, got " + num(s.g_weight));
  if (!(s.h_weight >= 0.0) || !std::isfinite(s.h_weight))
    throw ProblemError("h_weight", "must be finite and >= 0, got " + num(s.h_weight));
  if (std::isnan(s.time_limit)) throw ProblemError("time_limit", "NaN");
  if (s.grid_resolution) {
    const Vec<S>& g = *s.grid_resolution;
    bool any = false;
    for (int i = 0; i < S; ++i) {
      if (std::isnan(g[i])) throw ProblemError(detail::at("grid_resolution", i), "NaN");
      if (g[i] < 0.0)
        throw ProblemError(detail::at("grid_resolution", i),
                           "must be >= 0 (0 excludes the coordinate from the grid), got " + num(g[i]));
      any = any || (g[i] > 0.0 && std::isfinite(g[i]));
    }
    if (!any)
      throw ProblemError("grid_resolution", "no coordinate is gridded (every entry is 0 or infinite): every "
                                            "state would fall into one cell and the search could not leave the start");
  }
}

/// Check a problem for `model` with `checker` and `settings` (grid resolved or
/// not), everything but the input sampling: the settings; state bounds with
/// min > max; a grid so fine that cell indices would overflow over the
/// bounds; a non-finite start, or one outside the state bounds, failing the
/// model's guard or in collision; a goal region that is not finite or lies
/// wholly outside the state bounds' position box. (What an open-loop replay
/// of the problem needs.) \throws ProblemError naming the field.
template <DynamicsModel M, class Checker>
  requires CollisionChecker<Checker, M::position_dim>
void validate_problem(const M& model, const Problem<M>& problem, const Checker& checker, const Settings<M::state_dim>& settings) {
  using detail::at;
  using detail::num;
  constexpr int S = M::state_dim;
  constexpr int P = M::position_dim;
  validate(settings);
  const auto& sb = problem.state_bounds;
  for (int i = 0; i < S; ++i)
    if (!(sb.min[i] <= sb.max[i]))
      throw ProblemError(at("state_bounds.min", i), "greater than state_bounds.max[" + std::to_string(i) + "] (" +
                                                        num(sb.min[i]) + " > " + num(sb.max[i]) + ")");
  const Vec<S> grid = resolve_grid(model, settings).grid_resolution.value();
  for (int i = 0; i < S; ++i) {
    if (!(grid[i] > 0.0) || !std::isfinite(grid[i])) continue;
    const double reach = std::max(std::abs(sb.min[i]), std::abs(sb.max[i]));
    if (std::isfinite(reach) && reach / grid[i] > max_grid_cells)
      throw ProblemError(at("grid_resolution", i), "too fine for the state bounds: |x| up to " + num(reach) + " / " +
                                                       num(grid[i]) + " would exceed " + num(max_grid_cells) +
                                                       " cells (cell indices must not overflow)");
  }
  const auto& x = problem.start;
  for (int i = 0; i < S; ++i) {
    if (!std::isfinite(x[i])) throw ProblemError(at("start.state", i), "must be finite, got " + num(x[i]));
    if (!(x[i] >= sb.min[i] && x[i] <= sb.max[i]))
      throw ProblemError(at("start.state", i), num(x[i]) + " is outside state_bounds [" + num(sb.min[i]) + ", " +
                                                   num(sb.max[i]) + "]");
  }
  if constexpr (GuardedModel<M>) {
    if (!model.valid(x)) throw ProblemError("start.state", "fails the model's validity guard (e.g. pitch near 90 deg)");
  }
  const auto& goal = problem.goal;
  for (int i = 0; i < P; ++i)
    if (!std::isfinite(goal.position[i]))
      throw ProblemError(at("goal.position", i), "must be finite, got " + num(goal.position[i]));
  if (!(goal.radius >= 0.0) || !std::isfinite(goal.radius))
    throw ProblemError("goal.radius", "must be finite and >= 0, got " + num(goal.radius));
  // The goal ball must meet the position box of the state bounds.
  const Vec<P> lo = model.position(sb.min), hi = model.position(sb.max);
  Vec<P> gap = Vec<P>::Zero();
  for (int i = 0; i < P; ++i) {
    const double a = std::min(lo[i], hi[i]), b = std::max(lo[i], hi[i]);
    const double c = goal.position[i];
    gap[i] = c < a ? a - c : (c > b ? c - b : 0.0);
  }
  const double distance = gap.stableNorm();  // no overflow for a goal at 1e308
  if (distance > goal.radius)
    throw ProblemError("goal.position", "the goal region lies outside the state bounds (" + num(distance) +
                                            " m from their position box, radius " + num(goal.radius) + ")");
  if (!std::isfinite(problem.start_time)) throw ProblemError("start_time", "must be finite, got " + num(problem.start_time));
  bool start_free = false;
  if constexpr (TimedCollisionChecker<Checker, P>) start_free = checker.point_free(model.position(x), problem.start_time);
  else start_free = checker.point_free(model.position(x));
  if (!start_free)
    throw ProblemError("start.state", "the start position is in collision with an obstacle");
}

/// Check what sampling the inputs needs: finite input bounds with min <= max
/// (inputs are sampled from the box), and B > 1 samples that are not all
/// equal (some sampled range non-empty). \throws ProblemError naming the field.
template <DynamicsModel M>
void validate_sampling(const M& model, const Problem<M>& problem, const Settings<M::state_dim>& settings) {
  using detail::at;
  using detail::num;
  constexpr int I = M::input_dim;
  const auto& ib = problem.input_bounds;
  for (int i = 0; i < I; ++i) {
    if (!std::isfinite(ib.min[i]))
      throw ProblemError(at("input_bounds.min", i), "must be finite for planning (inputs are sampled from the box)");
    if (!std::isfinite(ib.max[i]))
      throw ProblemError(at("input_bounds.max", i), "must be finite for planning (inputs are sampled from the box)");
    if (!(ib.min[i] <= ib.max[i]))
      throw ProblemError(at("input_bounds.min", i), "greater than input_bounds.max[" + std::to_string(i) + "] (" +
                                                        num(ib.min[i]) + " > " + num(ib.max[i]) + ")");
  }
  const auto& d = problem.input_change;
  bool delta_u = false;
  for (int i = 0; i < I; ++i) {
    if (!(d[i] >= 0.0))
      throw ProblemError(at("input_change", i), "must be >= 0 (+inf: sample the input itself), got " + num(d[i]));
    delta_u = delta_u || std::isfinite(d[i]);
  }
  const auto& u0 = problem.start_input;
  for (int i = 0; i < I; ++i) {
    if (std::isnan(u0[i])) continue;  // the centre of the sampled range
    if (!std::isfinite(u0[i])) throw ProblemError(at("start_input", i), "must be finite or NaN, got " + num(u0[i]));
    if (u0[i] < ib.min[i] || u0[i] > ib.max[i])
      throw ProblemError(at("start_input", i), num(u0[i]) + " is outside input_bounds [" + num(ib.min[i]) + ", " +
                                                   num(ib.max[i]) + "]");
  }
  if (settings.branching > 1 && delta_u) {
    const Bounds<I> sampled = sampling_bounds(model, ib);
    bool spread = false;
    for (int i = 0; i < I; ++i) spread = spread || (sampled.max[i] > sampled.min[i] && d[i] > 0.0);
    if (!spread)
      throw ProblemError("input_change", "zero for every sampled input, so the " + std::to_string(settings.branching) +
                                             " samples would all be equal (give some input_change > 0, or B = 1)");
  }
  if (settings.branching > 1) {
    const Bounds<I> sampled = sampling_bounds(model, ib);
    bool spread = false;
    for (int i = 0; i < I; ++i) spread = spread || sampled.max[i] > sampled.min[i];
    if (!spread)
      throw ProblemError("branching", "every sampled input range is empty, so the " + std::to_string(settings.branching) +
                                          " samples would all be equal (give input_bounds with min < max, or B = 1)");
  }
}

/// Everything the planner needs: validate_problem() and validate_sampling().
/// Sbmpo::plan() runs it. \throws ProblemError naming the field.
template <DynamicsModel M, class Checker>
  requires CollisionChecker<Checker, M::position_dim>
void validate(const M& model, const Problem<M>& problem, const Checker& checker, const Settings<M::state_dim>& settings) {
  validate_problem(model, problem, checker, settings);
  validate_sampling(model, problem, settings);
}

}  // namespace sbmpc
