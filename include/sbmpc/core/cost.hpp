#pragma once
/// \file
/// The shipped edge costs and heuristics (sec. 3.4.1); their concepts are in
/// sbmpc/base/cost.hpp.
#include <sbmpc/base/cost.hpp>

#include <algorithm>

namespace sbmpc {

/// Distance travelled: Euclidean length of the position path (the dissertation's cost).
struct DistanceCost {
  template <DynamicsModel M>
  [[nodiscard]] double step_cost(const M& m, const StateOf<M>& a, const StateOf<M>& b, const InputOf<M>& /*u*/,
                                 double /*dt*/) const {
    return (m.position(b) - m.position(a)).norm();
  }
};

/// Straight-line distance to the goal region's boundary; admissible for DistanceCost.
struct DistanceHeuristic {
  template <DynamicsModel M>
  [[nodiscard]] double estimate(const M& m, const StateOf<M>& x, const Goal<M::position_dim>& goal) const {
    return std::max(0.0, (m.position(x) - goal.position).norm() - goal.radius);
  }
};

/// Elapsed time: every step costs dt.
struct TimeCost {
  template <DynamicsModel M>
  [[nodiscard]] double step_cost(const M& /*m*/, const StateOf<M>& /*a*/, const StateOf<M>& /*b*/,
                                 const InputOf<M>& /*u*/, double dt) const {
    return dt;
  }
};

/// Distance to the goal region over the vehicle's top speed; admissible for
/// TimeCost when `max_speed` bounds the position's rate of change.
struct TimeHeuristic {
  double max_speed = 1.0;
  template <DynamicsModel M>
  [[nodiscard]] double estimate(const M& m, const StateOf<M>& x, const Goal<M::position_dim>& goal) const {
    return DistanceHeuristic{}.estimate(m, x, goal) / max_speed;
  }
};

/// Control effort: sum_i weight_i u_i^2 dt (eq. 3.8 with an input-weighted term).
template <int InputDim>
struct ControlEffortCost {
  Vec<InputDim> weight = Vec<InputDim>::Ones();
  template <DynamicsModel M>
    requires(M::input_dim == InputDim)
  [[nodiscard]] double step_cost(const M& /*m*/, const StateOf<M>& /*a*/, const StateOf<M>& /*b*/,
                                 const InputOf<M>& u, double dt) const {
    return u.cwiseAbs2().dot(weight) * dt;
  }
};

/// h = 0: admissible for every non-negative cost (the search becomes Dijkstra's);
/// the heuristic to pair with ControlEffortCost, whose inputs may be zero.
struct ZeroHeuristic {
  template <DynamicsModel M>
  [[nodiscard]] double estimate(const M& /*m*/, const StateOf<M>& /*x*/, const Goal<M::position_dim>& /*g*/) const {
    return 0.0;
  }
};

}  // namespace sbmpc
