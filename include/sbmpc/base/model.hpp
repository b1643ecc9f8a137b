#pragma once
/// \file
/// The DynamicsModel concept: how a vehicle model plugs into SBMPO.
///
/// Required members of a model type `M`:
///  - `static constexpr int state_dim, input_dim, position_dim;`
///  - `Vec<state_dim> derivative(const Vec<state_dim>& x, const Vec<input_dim>& u) const;`
///    the continuous dynamics x' = f(x, u);
///  - `Vec<position_dim> position(const Vec<state_dim>& x) const;`
///  - `Bounds<state_dim> default_state_bounds() const;` and
///    `Bounds<input_dim> default_input_bounds() const;` (Tables 4.5 / 4.6).
/// Optional members:
///  - `Vec<state_dim> step(const Vec<state_dim>& x, const Vec<input_dim>& u, double dt) const;`
///    a discrete one-step map used instead of the integrator (discrete models);
///  - `bool valid(const Vec<state_dim>& x) const;` an extra guard evaluated at
///    every integration step (e.g. the theta = +-90 deg singularity of eq. 2.9);
///  - `Bounds<input_dim> sampling_bounds(const Bounds<input_dim>&) const;` which
///    inputs SBMPO samples: an input it does not sample is pinned by collapsing
///    its bounds (min == max), so controls keep the model's full input vector;
///  - `Vec<state_dim> grid_resolution(double position_resolution) const;` the
///    model's implicit-grid cell sizes when the user gives one number (the
///    dissertation's "grid 0.1 m"): which coordinates are gridded and how;
///  - `Settings<state_dim> default_settings() const;` the model's planner tuning
///    (Table 4.2 for the kinematic models, Table 4.7 for NPS AUV II), grid included;
///  - `static constexpr std::string_view name;` the model's name in scenario files;
///  - `template <class T> std::array<T, state_dim> derivative(const std::array<T, state_dim>& x,
///    const std::array<T, input_dim>& u) const;` the same dynamics for T = Lanes<W>
///    (W states at once, coordinate by coordinate) with `static constexpr int position_at`
///    (position(x) is the state slice from there): the search then integrates W
///    samples in lockstep (LaneDerivativeModel; its lanes must equal derivative() bit for bit);
///    a guarded model then also gives `template <int W> LaneMask<W> valid(const std::array<Lanes<W>,
///    state_dim>&) const;` (LaneGuardedModel).
/// Models are immutable during planning and must be safe to call from
/// several threads when several planners share one model.
#include <sbmpc/base/lanes.hpp>
#include <sbmpc/base/types.hpp>

#include <array>
#include <concepts>

namespace sbmpc {

template <class M>
using StateOf = Vec<M::state_dim>;
template <class M>
using InputOf = Vec<M::input_dim>;
template <class M>
using PositionOf = Vec<M::position_dim>;

template <class M>
concept DynamicsModel = requires {
  { M::state_dim } -> std::convertible_to<int>;
  { M::input_dim } -> std::convertible_to<int>;
  { M::position_dim } -> std::convertible_to<int>;
} && (M::state_dim > 0) && (M::input_dim > 0) && (M::position_dim == 2 || M::position_dim == 3) &&
    requires(const M& m, const StateOf<M>& x, const InputOf<M>& u) {
      { m.derivative(x, u) } -> std::convertible_to<StateOf<M>>;
      { m.position(x) } -> std::convertible_to<PositionOf<M>>;
      { m.default_state_bounds() } -> std::convertible_to<Bounds<M::state_dim>>;
      { m.default_input_bounds() } -> std::convertible_to<Bounds<M::input_dim>>;
    };

/// A model that supplies its own discrete one-step map.
template <class M>
concept DiscreteStepModel = DynamicsModel<M> && requires(const M& m, const StateOf<M>& x,
                                                         const InputOf<M>& u, double dt) {
  { m.step(x, u, dt) } -> std::convertible_to<StateOf<M>>;
};

/// A model whose derivative also takes Lanes<2> (two states, coordinate by
/// coordinate), with the same arithmetic lane by lane as derivative(), and whose
/// position is the state slice [position_at, position_at + position_dim): the
/// search integrates several samples from one node in lockstep (forward Euler).
template <class M>
concept LaneDerivativeModel =
    DynamicsModel<M> && requires(const M& m, const std::array<Lanes<2>, M::state_dim>& x,
                                 const std::array<Lanes<2>, M::input_dim>& u) {
      { m.derivative(x, u) } -> std::same_as<std::array<Lanes<2>, M::state_dim>>;
      { M::position_at } -> std::convertible_to<int>;
    } && (M::position_at >= 0) && (M::position_at + M::position_dim <= M::state_dim);

/// A guarded lane model: valid() also takes Lanes<2> and answers per lane (a LaneMask).
template <class M>
concept LaneGuardedModel = requires(const M& m, const std::array<Lanes<2>, M::state_dim>& x) {
  { m.valid(x) } -> std::same_as<LaneMask<2>>;
};

/// A model with an extra state-validity guard.
template <class M>
concept GuardedModel = DynamicsModel<M> && requires(const M& m, const StateOf<M>& x) {
  { m.valid(x) } -> std::convertible_to<bool>;
};

/// A model that chooses which input dimensions are sampled.
template <class M>
concept InputSamplingModel = DynamicsModel<M> && requires(const M& m, const Bounds<M::input_dim>& b) {
  { m.sampling_bounds(b) } -> std::convertible_to<Bounds<M::input_dim>>;
};

/// The box SBMPO samples inputs from: the model's choice when it has one, else `bounds`.
template <DynamicsModel M>
[[nodiscard]] Bounds<M::input_dim> sampling_bounds(const M& model, const Bounds<M::input_dim>& bounds) {
  if constexpr (InputSamplingModel<M>) return model.sampling_bounds(bounds);
  else return bounds;
}

/// A model that says how a single grid resolution maps onto its coordinates.
template <class M>
concept GridAwareModel = DynamicsModel<M> && requires(const M& m, double r) {
  { m.grid_resolution(r) } -> std::convertible_to<StateOf<M>>;
};

/// Per-coordinate grid resolution for one number `r`: the model's own mapping
/// when it has one, else `r` for every coordinate.
template <DynamicsModel M>
[[nodiscard]] StateOf<M> default_grid_resolution(const M& model, double r) {
  if constexpr (GridAwareModel<M>) return model.grid_resolution(r);
  else return StateOf<M>::Constant(r);
}

/// A model that carries its own planner tuning (Tables 4.2 / 4.7).
template <class M>
concept TunedModel = DynamicsModel<M> && requires(const M& m) {
  { m.default_settings() } -> std::convertible_to<Settings<M::state_dim>>;
};

/// The planner settings to use with `model` when the caller gives none: the
/// model's own tuning when it has one, else Table 4.2 with the model's grid for
/// 0.1 m. The grid resolution is always filled in.
template <DynamicsModel M>
[[nodiscard]] Settings<M::state_dim> default_settings(const M& model) {
  Settings<M::state_dim> s;
  if constexpr (TunedModel<M>) s = model.default_settings();
  if (!s.grid_resolution) s.grid_resolution = default_grid_resolution(model, 0.1);
  return s;
}

/// `settings` with an empty grid_resolution replaced by the model's default grid.
template <DynamicsModel M>
[[nodiscard]] Settings<M::state_dim> resolve_grid(const M& model, Settings<M::state_dim> settings) {
  if (!settings.grid_resolution) settings.grid_resolution = default_settings(model).grid_resolution;
  return settings;
}

}  // namespace sbmpc
