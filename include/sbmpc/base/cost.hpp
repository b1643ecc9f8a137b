#pragma once
/// \file
/// The CostModel and Heuristic concepts (sec. 3.4.1). An edge's cost is the sum
/// of `step_cost` over its integration steps; the heuristic must be admissible
/// (never above the true cost-to-go) and consistent for the cost it is paired
/// with, h(v) <= c(v, v') + h(v'), as LPA* requires.
///
/// CostModel `C` for model `M`: `double step_cost(const M&, const State& from,
/// const State& to, const Input& u, double dt) const`, >= 0.
/// Heuristic `H` for model `M`: `double estimate(const M&, const State&,
/// const Goal<M::position_dim>&) const`, >= 0 and 0 inside the goal region.
#include <sbmpc/base/model.hpp>

#include <concepts>

namespace sbmpc {

template <class C, class M>
concept CostModel = DynamicsModel<M> && requires(const C& c, const M& m, const StateOf<M>& a,
                                                 const StateOf<M>& b, const InputOf<M>& u, double dt) {
  { c.step_cost(m, a, b, u, dt) } -> std::convertible_to<double>;
};

template <class H, class M>
concept Heuristic = DynamicsModel<M> && requires(const H& h, const M& m, const StateOf<M>& x,
                                                 const Goal<M::position_dim>& goal) {
  { h.estimate(m, x, goal) } -> std::convertible_to<double>;
};

}  // namespace sbmpc
