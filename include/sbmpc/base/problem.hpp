#pragma once
/// \file
/// One planning query for a model (sec. 3.3): start state, goal region, state
/// and input bounds. Checked by sbmpc::validate (sbmpc/core/validate.hpp).
#include <sbmpc/base/model.hpp>

#include <limits>

namespace sbmpc {

/// One planning query for model M: start state, goal region, state and input bounds.
template <DynamicsModel M>
struct Problem {
  StateOf<M> start = StateOf<M>::Zero();
  Goal<M::position_dim> goal{};
  Bounds<M::state_dim> state_bounds{};
  Bounds<M::input_dim> input_bounds{};
  /// Time of the start [s]: the clock of a timed checker (moving obstacles).
  /// Plans' control times stay relative to the start (the first control at t = 0).
  double start_time = 0.0;
  /// Delta-u sampling (dissertation sec. 5.2, Fig. 5.3b), per input coordinate:
  /// where input_change[i] is finite, the Halton samples' coordinate i is a
  /// *change* delta drawn in [-input_change[i], input_change[i]], and an edge
  /// leaving a node applies u[i] = clamp(u_node[i] + delta[i], sampled box) for
  /// its whole duration, u_node being the input of the edge that reached the
  /// node (start_input at the start); consecutive controls then differ by at
  /// most input_change[i] (the first from start_input). Where it is +infinity
  /// (the default everywhere: plain input sampling, the dissertation's
  /// default) the coordinate is sampled in the input box itself. Entries must
  /// be >= 0 (field "input_change[i]").
  Vec<M::input_dim> input_change = Vec<M::input_dim>::Constant(std::numeric_limits<double>::infinity());
  /// The input in force at the start, used by delta-u sampling (e.g. the control
  /// a receding-horizon controller applied last). NaN entries (the default) take
  /// the centre of the sampled input range; others must lie inside input_bounds
  /// (field "start_input[i]").
  Vec<M::input_dim> start_input = Vec<M::input_dim>::Constant(std::numeric_limits<double>::quiet_NaN());
};

/// A problem with the model's default bounds (Tables 4.5 / 4.6).
template <DynamicsModel M>
[[nodiscard]] Problem<M> default_problem(const M& model, const StateOf<M>& start, const Goal<M::position_dim>& goal) {
  return {start, goal, model.default_state_bounds(), model.default_input_bounds()};
}

}  // namespace sbmpc
