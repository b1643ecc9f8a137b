#pragma once
/// \file
/// 3-D kinematic AUV model, eq. 2.10:
///   [x1'; x2'] = [J1(x2) 0; 0 J2(x2)] [v0; w0],
/// state [x y z phi theta psi] (position x1, Euler angles x2, eqs. 2.3-2.5),
/// input [u v w p q r] (body linear velocities v0 and angular rates w0, eq. 2.1).
/// Default bounds from Table 4.5.
///
/// Signs. The text of eq. 2.7 (as extracted) reads
///   J1 = [ cT cS,  sF sT cS - cF sS,  cF sT cS - sF sS ;
///          cT sS,  sF sT sS - cF cS,  cF sT sS - sF cS ;
///          sT,     sF cT,             cF cT            ]
/// (c = cos, s = sin, F = phi, T = theta, S = psi), which is not a rotation
/// (its second column has squared norm 1 - sin(2 phi) sin(theta) sin(2 psi)).
/// The extraction garbles signs; we use
/// the standard SNAME / Fossen ZYX (yaw-pitch-roll) body-to-world rotation
/// J1 = Rz(psi) Ry(theta) Rx(phi), which differs from the text in three
/// entries: J1(0,2) = cF sT cS + sF sS, J1(1,1) = sF sT sS + cF cS, J1(2,0) = -sT.
/// Eq. 2.9 as extracted matches the standard Euler-rate matrix
///   J2 = [1, sF tT, cF tT; 0, cF, -sF; 0, sF / cT, cF / cT]   (t = tan),
/// used unchanged. J2 is singular at theta = +-90 deg (noted after eq. 2.11).
///
/// Frames. These are the kinematics between two right-handed frames and hold
/// whether world z points up or down. Table 4.5 has z in [-20, 0] m (depth
/// below the surface is negative), so read z as "up": at zero angles w > 0
/// increases z, and theta > 0 gives z' = -u sin(theta) (nose down).
#include <sbmpc/base/model.hpp>
#include <sbmpc/base/sin_cos.hpp>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <numbers>
#include <string_view>

namespace sbmpc::models {

struct Kinematic3D {
  static constexpr std::string_view name = "kinematic3d";
  static constexpr int state_dim = 6;
  static constexpr int input_dim = 6;
  static constexpr int position_dim = 3;
  /// position(x) is the state slice [position_at, position_at + position_dim).
  static constexpr int position_at = 0;
  using State = Vec<6>;
  using Input = Vec<6>;

  /// Guard margin: valid() rejects |theta| >= 85 deg, 5 deg short of the
  /// J2 singularity (eq. 2.9).
  static constexpr double max_abs_pitch = 85.0 * std::numbers::pi / 180.0;

  /// J1 of eq. 2.7: body-to-world rotation Rz(psi) Ry(theta) Rx(phi).
  [[nodiscard]] static Eigen::Matrix3d rotation(double phi, double theta, double psi) {
    const auto [sf, cf] = sin_cos(phi);
    const auto [st, ct] = sin_cos(theta);
    const auto [ss, cs] = sin_cos(psi);
    Eigen::Matrix3d r;
    r << ct * cs, sf * st * cs - cf * ss, cf * st * cs + sf * ss,  //
        ct * ss, sf * st * ss + cf * cs, cf * st * ss - sf * cs,   //
        -st, sf * ct, cf * ct;
    return r;
  }

  /// J2 of eq. 2.9: body rates [p q r] to Euler rates [phi' theta' psi'].
  [[nodiscard]] static Eigen::Matrix3d euler_rate_matrix(double phi, double theta) {
    const auto [sf, cf] = sin_cos(phi);
    const auto [st, ct] = sin_cos(theta);
    const double tt = st / ct;
    Eigen::Matrix3d j;
    j << 1.0, sf * tt, cf * tt,  //
        0.0, cf, -sf,            //
        0.0, sf / ct, cf / ct;
    return j;
  }

  /// Eq. 2.10, written out with one sin/cos per angle (same entries as
  /// rotation() and euler_rate_matrix()).
  /// Always inlined into the integrator, as Kinematic2D's.
  [[nodiscard, gnu::always_inline]] State derivative(const State& x, const Input& in) const {
    const auto d = derivative(std::array<double, 6>{x[0], x[1], x[2], x[3], x[4], x[5]},
                              std::array<double, 6>{in[0], in[1], in[2], in[3], in[4], in[5]});
    State out;
    for (int i = 0; i < 6; ++i) out[i] = d[static_cast<std::size_t>(i)];
    return out;
  }
  /// The same for T = double or Lanes<W> (W states, coordinate by coordinate: LaneDerivativeModel).
  template <class T>
  [[nodiscard, gnu::always_inline]] std::array<T, 6> derivative(const std::array<T, 6>& x,
                                                                const std::array<T, 6>& in) const {
    const auto [sf, cf] = sin_cos(x[3]);
    const auto [st, ct] = sin_cos(x[4]);
    const auto [ss, cs] = sin_cos(x[5]);
    const T &u = in[0], &v = in[1], &w = in[2], &p = in[3], &q = in[4], &r = in[5];
    const T sfst = sf * st, cfst = cf * st;
    const T yaw_rate = (sf * q + cf * r) / ct;  // psi' (eq. 2.9, row 3)
    return {ct * cs * u + (sfst * cs - cf * ss) * v + (cfst * cs + sf * ss) * w,  // eq. 2.7, row 1
            ct * ss * u + (sfst * ss + cf * cs) * v + (cfst * ss - sf * cs) * w,  // row 2
            -st * u + sf * ct * v + cf * ct * w,                                  // row 3
            p + yaw_rate * st,                                                    // p + (sF q + cF r) tT
            cf * q - sf * r,
            yaw_rate};
  }

  [[nodiscard]] Vec<3> position(const State& x) const { return x.head<3>(); }

  /// Guard (GuardedModel), checked at every integration state: |theta| < 85 deg
  /// (false for NaN). The planner drops an edge at the first state that fails,
  /// so the J2 singularity at +-90 deg is never integrated through, even with
  /// user state bounds that allow it. One Euler step (or RK4 stage) changes
  /// theta by at most dt (|q| + |r|), so with dt (|q| + |r|) < 5 deg no stage
  /// reaches 90 deg (Table 4.5: 0.1 s * 20 deg/s = 2 deg).
  [[nodiscard]] bool valid(const State& x) const { return std::abs(x[4]) < max_abs_pitch; }
  /// valid() per lane (LaneGuardedModel).
  template <int W>
  [[nodiscard, gnu::always_inline]] LaneMask<W> valid(const std::array<Lanes<W>, 6>& x) const {
    return abs(x[4]) < Lanes<W>::broadcast(max_abs_pitch);
  }

  /// "Grid 0.1 m" (sec. 4.2) grids the position only: x, y, z get r; phi,
  /// theta and psi are not gridded (0 excludes them), so one node per position
  /// cell whatever the attitude, as in Kinematic2D. (Gridding angles too would
  /// multiply the nodes per position cell and let near-duplicate paths through.)
  [[nodiscard]] State grid_resolution(double position_resolution) const {
    State g = State::Zero();
    g.head<3>().setConstant(position_resolution);
    return g;
  }

  /// Sec. 4.2: B = 25, grid 0.1 m (position), T = 0.1 s, control period 1 s. The
  /// text gives no weights, so Table 4.2's f = 0.8 g + h (100 % on sec. 4.2.4 vs
  /// 25x the expansions with g + h, see docs/kinematic3d.md).
  [[nodiscard]] Settings<6> default_settings() const {
    return {.branching = 25, .grid_resolution = grid_resolution(0.1)};  // T, period, weights: Table 4.2's
  }

  /// Table 4.5: x, y in [-5, 30] m, z in [-20, 0] m, phi, theta in [-15, 15] deg,
  /// psi in [-360, 360] deg.
  [[nodiscard]] Bounds<6> default_state_bounds() const {
    constexpr double deg = std::numbers::pi / 180.0;
    constexpr double two_pi = 2.0 * std::numbers::pi;
    State lo, hi;
    lo << -5.0, -5.0, -20.0, -15.0 * deg, -15.0 * deg, -two_pi;
    hi << 30.0, 30.0, 0.0, 15.0 * deg, 15.0 * deg, two_pi;
    return {lo, hi};
  }
  /// Table 4.5: u in [0, 2] m/s, v, w in [-0.1, 0.1] m/s, p, q in [-5, 5] deg/s,
  /// r in [-15, 15] deg/s.
  [[nodiscard]] Bounds<6> default_input_bounds() const {
    constexpr double deg = std::numbers::pi / 180.0;
    Input lo, hi;
    lo << 0.0, -0.1, -0.1, -5.0 * deg, -5.0 * deg, -15.0 * deg;
    hi << 2.0, 0.1, 0.1, 5.0 * deg, 5.0 * deg, 15.0 * deg;
    return {lo, hi};
  }
};

static_assert(DynamicsModel<Kinematic3D> && GuardedModel<Kinematic3D> && GridAwareModel<Kinematic3D>);

}  // namespace sbmpc::models
