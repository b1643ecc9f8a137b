#pragma once
/// \file
/// Decoupled NPS AUV II model (section 2.4, after Healey & Lienard 1993):
/// non-interacting speed (eq. 2.27), steering (eq. 2.28) and diving
/// (eq. 2.29) subsystems, with the position from the kinematics (J1 of eq. 2.7).
///
/// Same state and input as NpsAuv2Full: state [u v w p q r x y z phi theta psi],
/// input [delta_r delta_s delta_bp delta_bs n] (fins in rad, n in rpm).
///  - speed:    u_dot = -alpha u|u| + alpha beta n|n|                 (2.27)
///  - steering: [m1 m2; m3 m4] [v_dot; r_dot] = [Y1 Y2; N1 N2] [v; r]
///              + [Y3; N3] delta_r,  psi_dot = r                     (2.28)
///  - diving:   q_dot = a_qq q + a_qtheta theta + b_q delta_s,
///              theta_dot = q                                        (2.29)
///  - position: [x y z]_dot = J1(phi, theta, psi) [u v w] (eq. 2.7). Eq. 2.29's
///    z_dot = -u theta is its small-angle form with v = w = phi = 0.
/// w, p and phi are not evolved (derivative 0: they stay as given); the bow
/// planes delta_bp, delta_bs do not enter (the model has no bow-plane input).
///
/// Planning: grid_resolution(r) grids x, y, z only, as NpsAuv2Full's. Input
/// sampling (NpsInputSampling): default delta_r, delta_s and n sampled, the bow
/// planes pinned at 0. They do not enter eqs. 2.27-2.29, so sampling them would
/// change no trajectory, only record bow-plane angles that were never applied
/// (and that would act if the controls were replayed on the full model, as in
/// Fig. 4.15b). Pinning them leaves the sampled delta_r, delta_s, n values as
/// they are (each Halton coordinate has its own base).
#include <sbmpc/base/model.hpp>
#include <sbmpc/models/nps_auv2_coefficients.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>

#include <array>
#include <cmath>

namespace sbmpc::models {

class NpsAuv2Decoupled : public NpsAuv2Common {
 public:
  static constexpr std::string_view name = "nps_auv2_decoupled";
  static constexpr int state_dim = 12;
  static constexpr int input_dim = 5;
  static constexpr int position_dim = 3;
  /// position(x) is the state slice [position_at, position_at + position_dim).
  static constexpr int position_at = 6;
  using State = Vec<12>;
  using Input = Vec<5>;

  /// Parameters of eqs. 2.27-2.29. The defaults are derived from the same
  /// Table A.1 set as the full model (nps_auv2_coefficients.hpp); each choice:
  struct Params {
    // ---- speed, eq. 2.27 ----
    /// Cd = 0.0034, printed with eq. 2.27. The full model's Xprop uses Cd0 = 0.00385;
    /// with Cd = Cd0 the speed subsystem would match the full model's straight, level
    /// surge to 0.1 % (with Cd = 0.0034 its time constant is 13 % longer).
    double cd = 0.0034;
    /// alpha = rho L^2 Cd / (2m - rho L^3 X_udot) = 7.932e-3 1/m: the surge balance
    /// (m - rho/2 L^3 X_udot) u_dot = -rho/2 L^2 Cd u|u| + ..., i.e. the full model's
    /// surge mass-matrix entry. The text prints "2m + rho L^3 X_udot" (9.768e-3 1/m),
    /// which with X_udot < 0 would make the added mass reduce the inertia; the
    /// minus sign was most likely lost in extraction like others in the text.
    double alpha = nps_auv2::rho * nps_auv2::L * nps_auv2::L * cd /
                   (2.0 * nps_auv2::mass - nps_auv2::rho * nps_auv2::L * nps_auv2::L * nps_auv2::L *
                                               nps_auv2::X_udot);
    /// Design point n0 [rpm] and u0 [m/s]: u0 = 1.2566e-3 n0, the full model's steady
    /// surge (eta = 0.012 n[rad/s] / u = 1, where Xprop = eps(n) = 0). beta = u0^2/n0^2
    /// [(m/s)^2/rpm^2], so the steady speed is u = sqrt(beta) n = 1.2566e-3 n for any n.
    double n0 = 1000.0;
    double u0 = nps_auv2::steady_speed_per_rpm * n0;

    // ---- steering, eq. 2.28 (entries of the full model's mass matrix) ----
    double m1 = nps_auv2::mass - nps_auv2::r3 * nps_auv2::Y_vdot;  ///< m - rho/2 L^3 Y_vdot = 9548.66
    double m2 = -nps_auv2::r4 * nps_auv2::Y_rdot;                  ///< -rho/2 L^4 Y_rdot = -473.43
    double m3 = -nps_auv2::r4 * nps_auv2::N_vdot;                  ///< -rho/2 L^4 N_vdot = -473.43
    double m4 = nps_auv2::Iz - nps_auv2::r5 * nps_auv2::N_rdot;    ///< Iz - rho/2 L^5 N_rdot = 20696.3
    /// Y1..N3 per power of the current surge speed u (the state's u, which the speed
    /// subsystem evolves): Y1 = y_v u, Y2 = y_r u, Y3 = y_dr u^2, N1 = n_v u,
    /// N2 = n_r u, N3 = n_dr u^2.
    double y_v = nps_auv2::r2 * nps_auv2::Y_v;  ///< Y1 = rho/2 L^2 u Yv
    /// Y2 = (rho/2 L^3 Yr - m) u. Eq. 2.28 prints rho/2 L^3 u Yr, omitting the -m u r
    /// centripetal term of eq. 2.22; with it the steering matrix matches the full
    /// model's Jacobian (dv_dot/dr -0.4435 vs -0.4447 at 1000 rpm), without it the
    /// sign of dv_dot/dr is wrong.
    double y_r = nps_auv2::r3 * nps_auv2::Y_r - nps_auv2::mass;
    double y_dr = nps_auv2::r2 * nps_auv2::Y_dr;  ///< Y3 = rho/2 L^2 u^2 Y_delta_r
    double n_v = nps_auv2::r3 * nps_auv2::N_v;    ///< N1 = rho/2 L^3 u Nv
    double n_r = nps_auv2::r4 * nps_auv2::N_r;    ///< N2 = rho/2 L^4 u Nr
    double n_dr = nps_auv2::r3 * nps_auv2::N_dr;  ///< N3 = rho/2 L^3 u^2 N_delta_r

    // ---- diving, eq. 2.29 (the printed, identified values) ----
    /// dq_dot/dq; the full model's is -0.676 at 1000 rpm (u = 1.2566 m/s).
    double a_qq = -0.7;
    /// dq_dot/dtheta (identified); the full model's restoring -zG W / (Iy - rho/2 L^5 M_qdot)
    /// gives -0.067 at every speed.
    double a_qtheta = -0.035;
    /// dq_dot/d delta_s (identified); the full model's (~ u^2) equals it near u = 0.7 m/s
    /// (-0.024 at 500 rpm, -0.095 at 1000 rpm).
    double b_q = -0.03;

    [[nodiscard]] double beta() const { return (u0 * u0) / (n0 * n0); }
  };

  NpsAuv2Decoupled() : NpsAuv2Decoupled(Params{}) {}
  explicit NpsAuv2Decoupled(const Params& params)
      : NpsAuv2Common(NpsInputSampling::without_bow_planes()), p_(params) {
    // Steering mass matrix of eq. 2.28 inverted once.
    const double det = p_.m1 * p_.m4 - p_.m2 * p_.m3;
    i11_ = p_.m4 / det;
    i12_ = -p_.m2 / det;
    i21_ = -p_.m3 / det;
    i22_ = p_.m1 / det;
    alpha_beta_ = p_.alpha * p_.beta();
  }

  [[nodiscard]] const Params& params() const { return p_; }

  [[nodiscard]] State derivative(const State& x, const Input& in) const {
    return as_vec(derivative(as_array(x), as_array(in)));
  }
  /// The same for T = double or Lanes<W> (W states, coordinate by coordinate:
  /// LaneDerivativeModel); one text, so every lane is derivative() bit for bit.
  template <class T>
  [[nodiscard]] std::array<T, 12> derivative(const std::array<T, 12>& x, const std::array<T, 5>& in) const {
    using std::abs;
    const T &u = x[0], &v = x[1], &q = x[4], &r = x[5], &theta = x[10];
    const T &dr = in[0], &ds = in[1], &n = in[4];
    std::array<T, 12> d;
    d.fill(splat<T>(0.0));  // w, p, phi: not evolved
    // Speed, eq. 2.27 (n in rpm).
    d[0] = -p_.alpha * u * abs(u) + alpha_beta_ * n * abs(n);
    // Steering, eq. 2.28.
    const T fy = p_.y_v * u * v + p_.y_r * u * r + p_.y_dr * u * u * dr;
    const T fn = p_.n_v * u * v + p_.n_r * u * r + p_.n_dr * u * u * dr;
    d[1] = i11_ * fy + i12_ * fn;
    d[5] = i21_ * fy + i22_ * fn;
    d[11] = r;
    // Diving, eq. 2.29.
    d[4] = p_.a_qq * q + p_.a_qtheta * theta + p_.b_q * ds;
    d[10] = q;
    // Position, J1 of eq. 2.7.
    const std::array<T, 3> pr = NpsAuv2Full::position_rate(x);
    d[6] = pr[0];
    d[7] = pr[1];
    d[8] = pr[2];
    return d;
  }

  [[nodiscard]] Vec<3> position(const State& x) const { return x.segment<3>(6); }

  /// Table 4.6 (shared with the full model).
  [[nodiscard]] Bounds<12> default_state_bounds() const { return NpsAuv2Full::table_4_6_state_bounds(); }
  [[nodiscard]] Bounds<5> default_input_bounds() const { return NpsAuv2Full::table_4_6_input_bounds(); }

 private:
  Params p_;
  double i11_ = 0, i12_ = 0, i21_ = 0, i22_ = 0;  // inverse of [m1 m2; m3 m4]
  double alpha_beta_ = 0;
};

static_assert(DynamicsModel<NpsAuv2Decoupled>);
static_assert(GridAwareModel<NpsAuv2Decoupled>);
static_assert(LaneDerivativeModel<NpsAuv2Decoupled>);

}  // namespace sbmpc::models
