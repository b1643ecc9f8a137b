#pragma once
/// \file
/// Reduced 2-D kinematic AUV model, eq. 4.1:
///   x' = u cos(psi),  y' = u sin(psi),  psi' = r.
/// State [x y psi], input [u r]. Default bounds from section 4.1.1.
#include <sbmpc/base/model.hpp>
#include <sbmpc/base/sin_cos.hpp>

#include <array>
#include <numbers>
#include <string_view>

namespace sbmpc::models {

struct Kinematic2D {
  static constexpr std::string_view name = "kinematic2d";
  static constexpr int state_dim = 3;
  static constexpr int input_dim = 2;
  static constexpr int position_dim = 2;
  /// position(x) is the state slice [position_at, position_at + position_dim).
  static constexpr int position_at = 0;
  using State = Vec<3>;
  using Input = Vec<2>;

  /// A few flops around one sin_cos: always inlined into integrate_step (itself
  /// always inlined), so the whole step stays inside the search's rollout.
  [[nodiscard, gnu::always_inline]] State derivative(const State& x, const Input& u) const {
    const auto d = derivative(std::array<double, 3>{x[0], x[1], x[2]}, std::array<double, 2>{u[0], u[1]});
    return State(d[0], d[1], d[2]);
  }
  /// The same for T = double or Lanes<W> (W states, coordinate by coordinate: LaneDerivativeModel).
  template <class T>
  [[nodiscard, gnu::always_inline]] std::array<T, 3> derivative(const std::array<T, 3>& x,
                                                                const std::array<T, 2>& u) const {
    const auto psi = sin_cos(x[2]);
    return {u[0] * psi.cos, u[0] * psi.sin, u[1]};  // eq. 4.1
  }
  [[nodiscard]] Vec<2> position(const State& x) const { return x.head<2>(); }

  /// "Grid 0.1 m" (Table 4.2) grids x and y; psi is not gridded (0 excludes it),
  /// so one node per position cell whatever the heading.
  [[nodiscard]] State grid_resolution(double position_resolution) const {
    return State(position_resolution, position_resolution, 0.0);
  }

  /// Table 4.2: B = 10, grid 0.1 m (x, y), T = 0.1 s, control period 1 s, f = 0.8 g + h.
  [[nodiscard]] Settings<3> default_settings() const { return {.grid_resolution = grid_resolution(0.1)}; }

  /// x, y in [-5, 30] m, psi in [-2 pi, 2 pi] (the public Table 4.3 scenarios' choice).
  [[nodiscard]] Bounds<3> default_state_bounds() const {
    constexpr double two_pi = 2.0 * std::numbers::pi;
    return {State(-5.0, -5.0, -two_pi), State(30.0, 30.0, two_pi)};
  }
  /// u in [0, 2] m/s, r in [-15, 15] deg/s (section 4.1.1).
  [[nodiscard]] Bounds<2> default_input_bounds() const {
    constexpr double r = 15.0 * std::numbers::pi / 180.0;
    return {Input(0.0, -r), Input(2.0, r)};
  }
};

static_assert(DynamicsModel<Kinematic2D> && LaneDerivativeModel<Kinematic2D>);

}  // namespace sbmpc::models
