#pragma once
/// \file
/// A vehicle model drifting in a water current (section 5.2's disturbance):
/// the current field c(p) = velocity + gradient * p (world axes) is added to
/// the rate of the position slice of the state,
///   x' = f(x, u) + E c(p(x)),   E = the position rows of the state.
/// For the kinematic models this is the contract's eq. 4.1 with drift
/// (x' = u cos psi + c_x, ...). For NPS AUV II the body velocities u, v, w of
/// the state are then the vehicle's velocity *through the water* (nu_r),
/// which is what the hydrodynamic terms of eqs. 2.21-2.29 see, and the
/// position moves with J1(eta) nu_r + c: Fossen's relative-velocity form
/// (Handbook of Marine Craft Hydrodynamics, 2011, sec. 10.3), exact for a
/// uniform current (gradient 0) and used as the model for a slowly varying one.
/// The same adapter is the closed loop's plant (the true current) and,
/// when the controller estimates the current, its planning model.
#include <sbmpc/base/model.hpp>

#include <Eigen/Core>
#include <string_view>

namespace sbmpc {

/// A model whose position is a contiguous slice of its state (every shipped model).
template <class M>
concept PositionSliceModel = DynamicsModel<M> && requires {
  { M::position_at } -> std::convertible_to<int>;
} && (M::position_at >= 0) && (M::position_at + M::position_dim <= M::state_dim);

/// Water velocity field in world axes: velocity + gradient * p.
template <int P>
struct Current {
  Vec<P> velocity = Vec<P>::Zero();
  Eigen::Matrix<double, P, P> gradient = Eigen::Matrix<double, P, P>::Zero();

  [[nodiscard]] Vec<P> at(const Vec<P>& p) const { return velocity + gradient * p; }
  [[nodiscard]] bool zero() const { return velocity.isZero(0.0) && gradient.isZero(0.0); }
  [[nodiscard]] bool finite() const { return velocity.allFinite() && gradient.allFinite(); }
};

/// Model M in the current field `current` (see the file comment).
template <PositionSliceModel M>
struct InCurrent {
  static constexpr std::string_view name = M::name;
  static constexpr int state_dim = M::state_dim;
  static constexpr int input_dim = M::input_dim;
  static constexpr int position_dim = M::position_dim;
  static constexpr int position_at = M::position_at;
  using State = Vec<state_dim>;
  using Input = Vec<input_dim>;

  M model{};
  Current<position_dim> current{};

  [[nodiscard]] State derivative(const State& x, const Input& u) const {
    State d = model.derivative(x, u);
    d.template segment<position_dim>(position_at) += current.at(model.position(x));
    return d;
  }
  [[nodiscard]] Vec<position_dim> position(const State& x) const { return model.position(x); }
  [[nodiscard]] Bounds<state_dim> default_state_bounds() const { return model.default_state_bounds(); }
  [[nodiscard]] Bounds<input_dim> default_input_bounds() const { return model.default_input_bounds(); }

  [[nodiscard]] bool valid(const State& x) const
    requires GuardedModel<M>
  {
    return model.valid(x);
  }
  [[nodiscard]] Bounds<input_dim> sampling_bounds(const Bounds<input_dim>& b) const
    requires InputSamplingModel<M>
  {
    return model.sampling_bounds(b);
  }
  [[nodiscard]] State grid_resolution(double r) const { return default_grid_resolution(model, r); }
  [[nodiscard]] Settings<state_dim> default_settings() const { return sbmpc::default_settings(model); }
};

}  // namespace sbmpc
