#pragma once
/// \file
/// One planning query for a model (sec. 3.3): start state, goal region, state
/// and input bounds. Checked by sbmpc::validate (sbmpc/core/validate.hpp).
#include <sbmpc/base/model.hpp>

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
};

/// A problem with the model's default bounds (Tables 4.5 / 4.6).
template <DynamicsModel M>
[[nodiscard]] Problem<M> default_problem(const M& model, const StateOf<M>& start, const Goal<M::position_dim>& goal) {
  return {start, goal, model.default_state_bounds(), model.default_input_bounds()};
}

}  // namespace sbmpc
