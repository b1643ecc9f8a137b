#pragma once
/// \file
/// One integration step (forward Euler as in the dissertation, or RK4) and
/// open-loop simulation of a piecewise-constant control sequence.
#include <sbmpc/base/model.hpp>

#include <cmath>
#include <vector>

namespace sbmpc {

/// Advance `x` by `dt` under constant input `u` with the integrator fixed at compile time.
/// Always inlined: it is the innermost step of the search's rollout, where GCC's
/// growth limits for the (large) expansion otherwise leave it a call.
template <Integrator Method, DynamicsModel M>
[[nodiscard, gnu::always_inline]] inline StateOf<M> integrate_step(const M& model, const StateOf<M>& x, const InputOf<M>& u, double dt) {
  if constexpr (DiscreteStepModel<M>) {
    return model.step(x, u, dt);
  } else if constexpr (Method == Integrator::euler) {
    // x(k+1) = x(k) + T f(x(k), u). For states of an even number of doubles Eigen's
    // `x + dt * f` works in 2-double packets, for which GCC stores the derivative's
    // entries and reloads them in pairs (a store-forwarding stall, 1/6 of a Kinematic3D
    // rollout); there it is done one coordinate at a time, the same arithmetic. Odd
    // sizes (Kinematic2D) are scalar either way and keep the expression (faster there).
    if constexpr (StateOf<M>::SizeAtCompileTime % 2 == 0) {
      const StateOf<M> d = model.derivative(x, u);
      StateOf<M> xn = x;
      for (Eigen::Index i = 0; i < xn.size(); ++i) xn[i] += dt * d[i];
      return xn;
    } else {
      return x + dt * model.derivative(x, u);
    }
  } else {
    const StateOf<M> k1 = model.derivative(x, u);
    const StateOf<M> k2 = model.derivative(x + 0.5 * dt * k1, u);
    const StateOf<M> k3 = model.derivative(x + 0.5 * dt * k2, u);
    const StateOf<M> k4 = model.derivative(x + dt * k3, u);
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
}

/// Advance `x` by `dt` under constant input `u` (same arithmetic as the template above).
template <DynamicsModel M>
[[nodiscard]] StateOf<M> integrate_step(const M& model, Integrator integrator, const StateOf<M>& x,
                                        const InputOf<M>& u, double dt) {
  return integrator == Integrator::euler ? integrate_step<Integrator::euler>(model, x, u, dt)
                                         : integrate_step<Integrator::rk4>(model, x, u, dt);
}

/// Number of integration steps of length `dt` in a control held for `duration`.
[[nodiscard]] inline int steps_in(double duration, double dt) {
  return static_cast<int>(std::lround(duration / dt));
}

/// Integrate `controls` open loop from `start`, recording the state at every
/// integration step (t = 0 included). This is how a Plan's trajectory is
/// produced, so re-running it on a plan's controls reproduces the trajectory.
template <DynamicsModel M>
[[nodiscard]] std::vector<TrajectoryPoint<M::state_dim>> simulate(
    const M& model, Integrator integrator, double dt, const StateOf<M>& start,
    const std::vector<ControlSegment<M::input_dim>>& controls) {
  std::vector<TrajectoryPoint<M::state_dim>> out;
  std::size_t total = 1;
  for (const auto& c : controls) total += static_cast<std::size_t>(std::max(0, steps_in(c.duration, dt)));
  out.reserve(total);
  StateOf<M> x = start;
  double t = 0.0;
  int k = 0;
  out.push_back({t, x});
  for (const auto& c : controls) {
    const int n = steps_in(c.duration, dt);
    for (int i = 0; i < n; ++i) {
      x = integrate_step(model, integrator, x, c.input, dt);
      ++k;
      t = k * dt;
      out.push_back({t, x});
    }
  }
  return out;
}

}  // namespace sbmpc
