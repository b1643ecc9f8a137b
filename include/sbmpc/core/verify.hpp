#pragma once
/// \file
/// Independent re-check of a plan: replay its controls open loop with the
/// stated integrator and check what a plan promises (bit-exact trajectory,
/// inputs and states in bounds, model guard, swept segments collision-free,
/// final position in the goal region).
#include <sbmpc/base/collision.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/core/sbmpo.hpp>

namespace sbmpc {

/// What verify_plan() found; converts to true when every check passed.
struct PlanCheck {
  bool replays = false;           ///< simulate(controls) == trajectory, bit for bit
  bool inputs_in_bounds = false;
  bool states_in_bounds = false;  ///< state bounds and the model's valid() guard
  bool collision_free = false;    ///< every segment between consecutive states
  bool reaches_goal = false;      ///< the last state's position is in the goal region
  explicit operator bool() const {
    return replays && inputs_in_bounds && states_in_bounds && collision_free && reaches_goal;
  }
};

/// \tparam Checker any CollisionChecker; pass an exact reference checker (e.g. a
/// World's FCL path wrapped in a small adaptor) for a check independent of the planner's.
template <DynamicsModel M, class Checker>
  requires CollisionChecker<Checker, M::position_dim>
[[nodiscard]] PlanCheck verify_plan(const M& model, const Checker& checker, const Problem<M>& problem,
                                    const Settings<M::state_dim>& settings,
                                    const Plan<M::state_dim, M::input_dim>& plan) {
  PlanCheck c;
  const auto replay =
      simulate(model, settings.integrator, settings.integration_step, problem.start, plan.controls);
  c.replays = replay.size() == plan.trajectory.size();
  for (std::size_t i = 0; c.replays && i < replay.size(); ++i) c.replays = replay[i].state == plan.trajectory[i].state;
  c.inputs_in_bounds = true;
  for (const auto& u : plan.controls) c.inputs_in_bounds = c.inputs_in_bounds && problem.input_bounds.contains(u.input);
  c.states_in_bounds = true;
  c.collision_free = !replay.empty() && checker.point_free(model.position(replay.front().state));
  for (std::size_t i = 0; i < replay.size(); ++i) {
    bool ok = problem.state_bounds.contains(replay[i].state);
    if constexpr (GuardedModel<M>) ok = ok && model.valid(replay[i].state);
    c.states_in_bounds = c.states_in_bounds && ok;
    if (i > 0)
      c.collision_free = c.collision_free && checker.segment_free(model.position(replay[i - 1].state),
                                                                  model.position(replay[i].state));
  }
  c.reaches_goal = !replay.empty() && problem.goal.contains(model.position(replay.back().state));
  return c;
}

}  // namespace sbmpc
