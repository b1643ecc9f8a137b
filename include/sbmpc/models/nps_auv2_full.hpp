#pragma once
/// \file
/// Full nonlinear 6-DOF NPS AUV II model: dynamics eqs. 2.21-2.26 with the
/// Table A.1 coefficients (corrected, see nps_auv2_coefficients.hpp) and the
/// kinematics eq. 2.11 (J1 of eq. 2.7, J2 of eq. 2.9).
///
/// State  [u v w p q r x y z phi theta psi] (body velocities, NED position,
///        ZYX Euler angles; SI units, radians),
/// input  [delta_r delta_s delta_bp delta_bs n] (fins in rad, n in rpm).
/// Sign conventions follow the coefficients: +delta_s pitches nose down
/// (dive), +delta_r turns to port.
///
/// The equations are written as M nu_dot = tau(x, u), M the constant 6x6
/// rigid-body + added-mass matrix (the nu_dot terms of eqs. 2.21-2.26), tau
/// everything else. M is inverted once, in the constructor.
///
/// Notes on the printed equations (the form implemented is the one of Healey &
/// Lienard 1993 / Fossen's MSS `npsauv.m`, which the reference data use):
///  - Pitch, eq. 2.25: the printed "-Ixy (qr - p_dot)" gives +Ixy p_dot, which
///    makes the inertia tensor asymmetric with roll's "Ixy (pr - q_dot)". The
///    implemented form is Fossen's "-(p_dot + qr) Ixy" (symmetric tensor).
///  - Kinematics, eq. 2.7: the extracted J1 lost signs (its (1,3), (2,2) and
///    (3,1) entries); the standard ZYX rotation is used.
///  - The Kprop term is L^3 u^2 Kprop as printed in eq. 2.24 (MSS: u^3); Kprop
///    = Nprop = 0, so neither matters.
///  - The pitch cross-flow integrand is (w + x q) as printed in eq. 2.25 and
///    as MSS has it (the other integrals use w - x q).
///  - eps(n) uses |Ct| as printed below eq. 2.26 (MSS: no absolute value); both
///    agree for n u >= 0, the model's range.
///  - No input saturation inside the model (MSS clamps the fins at +-20 deg and
///    n at 1500 rpm); the planner's input bounds (Table 4.6: +-22 deg) apply.
///
/// u -> 0 guard. eta = 0.012 n / u and eps(n) divide by u, but every term they
/// enter carries at least one factor u, so the model uses the exact limits
///   u^2 Xprop = Cd0 (sgn(u) (0.012 n)|0.012 n| - u^2),
///   u eps(n)  = -u + sgn(n) Ct1 (0.012 n)^2 / ((sqrt(u^2 + Ct1 (0.012 n)^2) + |u|) d),
///   d = sqrt(Ct1 + 1) - 1, sgn(0) taken as +1 for u,
/// which are algebraically identical to eqs. 2.21-2.26 for u != 0, finite and
/// continuous at u = 0 (the propeller pushes at zero speed), and never divide
/// by u. The cross-flow integrands divide by Ucf(x) = |(v + xr, w - xq)|; a
/// station with Ucf = 0 contributes its limit 0. (MSS instead skips the whole
/// cross-flow term when v = w = 0; the two differ only in that degenerate case
/// with q or r != 0.) The model is meant for u > 0 (Table 4.6: u in [0, 2]).
///
/// Planning with SBMPO (section 4.3):
///  - grid_resolution(r) grids the position only ("grid resolution 0.5" of
///    Table 4.7 read as 0.5 m cells in x, y, z, as the implicit grid of sec.
///    3.3.1.2 discretizes the output space); velocities and angles are not gridded.
///  - input_sampling() says which of the five inputs SBMPO samples. An input
///    that is not sampled is *pinned*: sampling_bounds() collapses its bounds
///    to min == max == the pin value, so every Halton sample carries that value
///    and the controls stay 5-D [delta_r delta_s delta_bp delta_bs n] and say
///    what was applied. Default here: all five sampled (Table 4.6 gives every
///    input of the model a range and the text names no subset). The bow planes
///    enter eqs. 2.21-2.26 only through delta_bp + delta_bs (K_delta_b/2 = 0),
///    so sampling both spreads their sum over [-44, 44] deg.
#include <sbmpc/base/lanes.hpp>
#include <sbmpc/base/model.hpp>
#include <sbmpc/base/sin_cos.hpp>
#include <sbmpc/models/nps_auv2_coefficients.hpp>

#include <Eigen/LU>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string_view>

namespace sbmpc::models {

/// Which of the NPS AUV II inputs [delta_r delta_s delta_bp delta_bs n] SBMPO
/// samples; the others are pinned at `pin` (see NpsAuv2Full's file comment).
/// A pinned input is expressed as a degenerate input bound (min == max), which
/// the Halton sampler maps to that value in every sample, so no core support
/// is needed and the same choice can be written into a scenario file's
/// `input_bounds`. Because each Halton coordinate depends only on its own prime
/// base, pinning some inputs leaves the sampled values of the others unchanged.
struct NpsInputSampling {
  std::array<bool, 5> sampled{true, true, true, true, true};
  Vec<5> pin = Vec<5>::Zero();  ///< value of each input that is not sampled (rad, rpm)

  /// Every input sampled within its bounds (Table 4.6): the full model's default.
  [[nodiscard]] static NpsInputSampling all() { return {}; }
  /// delta_r, delta_s, n sampled; the bow planes pinned at 0 (the decoupled model's default).
  [[nodiscard]] static NpsInputSampling without_bow_planes() {
    NpsInputSampling s;
    s.sampled[2] = s.sampled[3] = false;
    return s;
  }

  /// `bounds` with every pinned input collapsed to its pin value (min == max).
  /// A pin outside `bounds` is used as given (the caller's choice).
  [[nodiscard]] Bounds<5> apply(const Bounds<5>& bounds) const {
    Bounds<5> b = bounds;
    for (int i = 0; i < 5; ++i)
      if (!sampled[static_cast<std::size_t>(i)]) b.min[i] = b.max[i] = pin[i];
    return b;
  }
};

/// What both NPS AUV II models share: the choice of sampled inputs
/// (InputSamplingModel) and the position-only state grid.
class NpsAuv2Common {
 public:
  explicit NpsAuv2Common(const NpsInputSampling& sampling) : sampling_(sampling) {}

  /// Which inputs SBMPO samples (full model: all five, Table 4.6; decoupled: without the bow planes).
  [[nodiscard]] const NpsInputSampling& input_sampling() const { return sampling_; }
  /// Change the sampling choice (not while a planner is using the model).
  void set_input_sampling(const NpsInputSampling& s) { sampling_ = s; }
  /// The input bounds to give the planner: `bounds` with the unsampled inputs pinned.
  [[nodiscard]] Bounds<5> sampling_bounds(const Bounds<5>& bounds) const { return sampling_.apply(bounds); }

  /// "Grid resolution r" (Table 4.7: 0.5) as cells of r metres in x, y, z;
  /// velocities and angles are not gridded (0), so one node per position cell.
  [[nodiscard]] Vec<12> grid_resolution(double position_resolution) const {
    Vec<12> g = Vec<12>::Zero();
    g.segment<3>(6).setConstant(position_resolution);
    return g;
  }

  /// Table 4.7: B = 20, grid 0.5 m (position), T = 0.5 s, control period 10 s, f = g + 1.2 h.
  [[nodiscard]] Settings<12> default_settings() const {
    return {.branching = 20,
            .grid_resolution = grid_resolution(0.5),
            .integration_step = 0.5,
            .control_period = 10.0,
            .g_weight = 1.0,
            .h_weight = 1.2};
  }

 private:
  NpsInputSampling sampling_;
};

class NpsAuv2Full : public NpsAuv2Common {
 public:
  static constexpr std::string_view name = "nps_auv2_full";
  static constexpr int state_dim = 12;
  static constexpr int input_dim = 5;
  static constexpr int position_dim = 3;
  /// position(x) is the state slice [position_at, position_at + position_dim).
  static constexpr int position_at = 6;
  using State = Vec<12>;
  using Input = Vec<5>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using Vector6 = Vec<6>;

  /// |theta| at or beyond this is rejected by valid() (J2 of eq. 2.9 is singular at 90 deg).
  static constexpr double max_abs_pitch = 89.0 * std::numbers::pi / 180.0;

  /// Uses the exact inverse of mass_matrix().
  NpsAuv2Full() : NpsAuv2Full(mass_matrix().inverse()) {}
  /// Uses the given inverse mass matrix instead (e.g. mss_rounded_inverse_mass()).
  explicit NpsAuv2Full(const Matrix6& inverse_mass)
      : NpsAuv2Common(NpsInputSampling::all()), m_inv_(inverse_mass) {}

  /// The constant mass matrix of eqs. 2.21-2.26 (rigid body + added mass),
  /// rows X Y Z K M N, columns u_dot v_dot w_dot p_dot q_dot r_dot.
  [[nodiscard]] static Matrix6 mass_matrix() {
    using namespace nps_auv2;
    constexpr double m = mass;
    Matrix6 M;
    // clang-format off
    M << m - r3 * X_udot, 0, 0, 0, m * zG, -m * yG,
         0, m - r3 * Y_vdot, 0, -m * zG - r4 * Y_pdot, 0, m * xG - r4 * Y_rdot,
         0, 0, m - r3 * Z_wdot, m * yG, -m * xG - r4 * Z_qdot, 0,
         0, -m * zG - r4 * K_vdot, m * yG, Ix - r5 * K_pdot, -Ixy, -Ixz - r5 * K_rdot,
         m * zG, 0, -m * xG - r4 * M_wdot, -Ixy, Iy - r5 * M_qdot, -Iyz,
         -m * yG, m * xG - r4 * N_vdot, 0, -Ixz - r5 * N_pdot, -Iyz, Iz - r5 * N_rdot;
    // clang-format on
    return M;
  }

  /// The inverse mass matrix hard-coded in MSS `npsauv.m`, rounded to 4
  /// significant figures (the reference data's open-loop runs use it).
  [[nodiscard]] static Matrix6 mss_rounded_inverse_mass() {
    Matrix6 Mi;
    // clang-format off
    Mi << 1.662e-4, 1.846e-10, 1.303e-7, 3.726e-9, -1.132e-6, 7.320e-10,
          1.846e-10, 1.052e-4, 3.843e-10, 9.638e-6, -3.340e-9, 2.368e-6,
          1.303e-7, 3.843e-10, 4.315e-5, 7.757e-9, -2.357e-6, 1.524e-9,
          3.726e-9, 9.638e-6, 7.757e-9, 2.431e-4, -6.742e-8, -7.740e-7,
          -1.132e-6, -3.340e-9, -2.357e-6, -6.742e-8, 2.049e-5, -1.324e-8,
          7.320e-10, 2.368e-6, 1.524e-9, -7.740e-7, -1.324e-8, 4.838e-5;
    // clang-format on
    return Mi;
  }

  [[nodiscard]] const Matrix6& inverse_mass() const { return m_inv_; }

  /// tau(x, u): the right-hand sides of eqs. 2.21-2.26 with the Coriolis /
  /// centripetal terms of their left-hand sides moved over, i.e. M nu_dot = tau.
  [[nodiscard]] Vector6 generalized_forces(const State& x, const Input& in) const {
    const auto a = as_array(x);
    return as_vec(forces(a, as_array(in), Trig<double>(a)));
  }

  /// x' = f(x, u): nu_dot = M^-1 tau (eqs. 2.21-2.26), eta_dot = J(eta) nu (eq. 2.11).
  [[nodiscard]] State derivative(const State& x, const Input& in) const {
    return as_vec(derivative(as_array(x), as_array(in)));
  }
  /// The same for T = double or Lanes<W> (W states, coordinate by coordinate:
  /// LaneDerivativeModel); one text, so every lane is derivative() bit for bit.
  template <class T>
  [[nodiscard]] std::array<T, 12> derivative(const std::array<T, 12>& x, const std::array<T, 5>& in) const {
    const Trig<T> t(x);
    const std::array<T, 6> tau = forces(x, in, t);
    std::array<T, 12> d;
    for (int i = 0; i < 6; ++i) {  // nu_dot = M^-1 tau, each row summed in column order
      T s = m_inv_(i, 0) * tau[0];
      for (int j = 1; j < 6; ++j) s = s + m_inv_(i, j) * tau[static_cast<std::size_t>(j)];
      d[static_cast<std::size_t>(i)] = s;
    }
    const std::array<T, 6> k = kinematics(x, t);
    for (int i = 0; i < 6; ++i) d[static_cast<std::size_t>(6 + i)] = k[static_cast<std::size_t>(i)];
    return d;
  }

  /// Eq. 2.11 (J1 of eq. 2.7, J2 of eq. 2.9): world-frame position and Euler-angle rates.
  [[nodiscard]] static Vector6 kinematics(const State& x) {
    const auto a = as_array(x);
    return as_vec(kinematics(a, Trig<double>(a)));
  }

  /// [x y z]_dot = J1(phi, theta, psi) [u v w] (eq. 2.7, standard ZYX rotation).
  [[nodiscard]] static Vec<3> position_rate(const State& x) {
    const auto a = as_array(x);
    return as_vec(position_rate(a, Trig<double>(a)));
  }
  /// The same for T = double or Lanes<W>.
  template <class T>
  [[nodiscard]] static std::array<T, 3> position_rate(const std::array<T, 12>& x) {
    return position_rate(x, Trig<T>(x));
  }

  [[nodiscard]] Vec<3> position(const State& x) const { return x.segment<3>(6); }

  /// False when |theta| >= max_abs_pitch (or the state is not finite): eq. 2.9
  /// is singular at theta = +-90 deg.
  [[nodiscard]] bool valid(const State& x) const {
    return std::abs(x[10]) < max_abs_pitch && x.allFinite();
  }
  /// valid() per lane (LaneGuardedModel): finite is |x| <= the largest double (false for inf, NaN).
  template <int W>
  [[nodiscard]] LaneMask<W> valid(const std::array<Lanes<W>, 12>& x) const {
    using L = Lanes<W>;
    const L largest = L::broadcast(std::numeric_limits<double>::max());
    LaneMask<W> ok = abs(x[10]) < L::broadcast(max_abs_pitch);
    for (const L& c : x) ok = ok & (abs(c) <= largest);
    return ok;
  }

  /// Table 4.6: u [0, 2] m/s, v, w [-2, 2] m/s, p, q [-5, 5] deg/s, r [-15, 15] deg/s,
  /// x, y [-30, 130] m, z [-20, 5] m, phi [-15, 15] deg, theta [-85, 85] deg,
  /// psi [-360, 360] deg.
  [[nodiscard]] Bounds<12> default_state_bounds() const { return table_4_6_state_bounds(); }
  /// Table 4.6: delta_r, delta_s, delta_bp, delta_bs [-22, 22] deg; n [0, 1500] rpm.
  [[nodiscard]] Bounds<5> default_input_bounds() const { return table_4_6_input_bounds(); }

  [[nodiscard]] static Bounds<12> table_4_6_state_bounds() {
    constexpr double deg = std::numbers::pi / 180.0;
    Bounds<12> b;
    b.min << 0.0, -2.0, -2.0, -5 * deg, -5 * deg, -15 * deg, -30.0, -30.0, -20.0, -15 * deg, -85 * deg,
        -360 * deg;
    b.max << 2.0, 2.0, 2.0, 5 * deg, 5 * deg, 15 * deg, 130.0, 130.0, 5.0, 15 * deg, 85 * deg, 360 * deg;
    return b;
  }
  [[nodiscard]] static Bounds<5> table_4_6_input_bounds() {
    constexpr double fin = 22.0 * std::numbers::pi / 180.0;
    Bounds<5> b;
    b.min << -fin, -fin, -fin, -fin, 0.0;
    b.max << fin, fin, fin, fin, 1500.0;
    return b;
  }

 private:
  template <class T>
  struct Trig {
    T sphi, cphi, sth, cth, spsi, cpsi;
    explicit Trig(const std::array<T, 12>& x) : Trig(sin_cos(x[9]), sin_cos(x[10]), sin_cos(x[11])) {}
    template <class SC>
    Trig(const SC& phi, const SC& theta, const SC& psi)
        : sphi(phi.sin), cphi(phi.cos), sth(theta.sin), cth(theta.cos), spsi(psi.sin), cpsi(psi.cos) {}
  };

  template <class T>
  [[nodiscard]] static std::array<T, 3> position_rate(const std::array<T, 12>& x, const Trig<T>& t) {
    const T &u = x[0], &v = x[1], &w = x[2];
    return {t.cpsi * t.cth * u + (t.cpsi * t.sth * t.sphi - t.spsi * t.cphi) * v +
                (t.spsi * t.sphi + t.cpsi * t.cphi * t.sth) * w,
            t.spsi * t.cth * u + (t.cphi * t.cpsi + t.sphi * t.sth * t.spsi) * v +
                (t.cphi * t.sth * t.spsi - t.cpsi * t.sphi) * w,
            -t.sth * u + t.cth * t.sphi * v + t.cphi * t.cth * w};
  }

  template <class T>
  [[nodiscard]] static std::array<T, 6> kinematics(const std::array<T, 12>& x, const Trig<T>& t) {
    const T &p = x[3], &q = x[4], &r = x[5];
    const std::array<T, 3> pr = position_rate(x, t);
    const T a = t.sphi * q + t.cphi * r;  // J2 of eq. 2.9
    return {pr[0], pr[1], pr[2], p + a * t.sth / t.cth, t.cphi * q - t.sphi * r, a / t.cth};
  }

  template <class T>
  [[nodiscard]] static std::array<T, 6> forces(const std::array<T, 12>& x, const std::array<T, 5>& in,
                                               const Trig<T>& t) {
    using namespace nps_auv2;
    using std::abs;
    using std::sqrt;
    constexpr double m = mass;
    const T zero = splat<T>(0.0), one = splat<T>(1.0), minus_one = splat<T>(-1.0);
    const T &u = x[0], &v = x[1], &w = x[2], &p = x[3], &q = x[4], &r = x[5];
    const T &dr = in[0], &ds = in[1], &dbp = in[2], &dbs = in[3];
    const T n = in[4] * rpm_to_rad_s;  // rpm -> rad/s

    const T &sphi = t.sphi, &cphi = t.cphi, &sth = t.sth, &cth = t.cth;

    // Propulsion (below eq. 2.26), in the u -> 0 safe form documented above.
    const T en = eta_gain * n;  // eta * u
    const T sgn_u = select(u < zero, minus_one, one);
    const T sgn_n = select(n > zero, one, select(n < zero, minus_one, zero));
    const T u2_xprop = Cd0 * (sgn_u * en * abs(en) - u * u);  // u^2 Xprop
    const T root_plus_u = sqrt(u * u + Ct1 * en * en) + abs(u);  // 0 only if u = n = 0
    const T u_eps =                                              // u eps(n)
        -u + select(root_plus_u > zero, sgn_n * (Ct1 * en * en) / (root_plus_u * eps_denominator), zero);

    // Cross-flow drag integrals (eqs. 2.22, 2.23, 2.25, 2.26), rectangle rule.
    T cy = zero, cz = zero, cm = zero, cn = zero;
    for (int i = 0; i < cross_flow_stations; ++i) {
      const double xl = -0.5 * L + i * cross_flow_dx;
      const T a = v + xl * r, b = w - xl * q;
      const T ucf2 = a * a + b * b;
      const auto flow = ucf2 > zero;  // where Ucf = 0 the integrand's limit is 0: the station adds nothing
      const T c = (cross_flow_cdy_h * a * a + cross_flow_cdz_b * b * b) / sqrt(ucf2);
      if (all_of(flow)) {
        cy = cy + c * a;
        cz = cz + c * b;
        cm = cm + c * (w + xl * q) * xl;
        cn = cn + c * a * xl;
      } else {
        cy = select(flow, cy + c * a, cy);
        cz = select(flow, cz + c * b, cz);
        cm = select(flow, cm + c * (w + xl * q) * xl, cm);
        cn = select(flow, cn + c * a * xl, cn);
      }
    }
    constexpr double cf = 0.5 * rho * cross_flow_dx;
    cy = cy * cf;
    cz = cz * cf;
    cm = cm * cf;
    cn = cn * cf;

    const T uu = u * u;
    std::array<T, 6> tau;
    // Surge, eq. 2.21.
    tau[0] = m * (v * r - w * q + xG * (q * q + r * r) - yG * p * q - zG * p * r) +
             r4 * (X_pp * p * p + X_qq * q * q + X_rr * r * r + X_pr * p * r) +
             r3 * (X_wq * w * q + X_vp * v * p + X_vr * v * r +
                   u * q * (X_q_ds * ds + X_q_db2 * (dbp + dbs)) + X_r_dr * u * r * dr) +
             r2 * (X_vv * v * v + X_ww * w * w + X_v_dr * u * v * dr +
                   u * w * (X_w_ds * ds + X_w_db2 * (dbs + dbp)) +
                   uu * (X_ds_ds * ds * ds + X_dr_dr * dr * dr)) -
             (W - B) * sth + r3 * X_q_ds_n * q * ds * u_eps +
             r2 * (X_w_ds_n * w * ds + X_ds_ds_n * u * ds * ds) * u_eps + r2 * u2_xprop;
    // Sway, eq. 2.22.
    tau[1] = -m * (u * r - w * p + xG * p * q - yG * (p * p + r * r) + zG * q * r) +
             r4 * (Y_pq * p * q + Y_qr * q * r) +
             r3 * (Y_p * u * p + Y_r * u * r + Y_vq * v * q + Y_wp * w * p + Y_wr * w * r) +
             r2 * (Y_v * u * v + Y_vw * v * w + Y_dr * uu * dr) - cy + (W - B) * cth * sphi;
    // Heave, eq. 2.23.
    tau[2] = -m * (-u * q + v * p - xG * p * r + yG * q * r - zG * (p * p + q * q)) +
             r4 * (Z_pp * p * p + Z_pr * p * r + Z_rr * r * r) +
             r3 * (Z_q * u * q + Z_vp * v * p + Z_vr * v * r) +
             r2 * (Z_w * u * w + Z_vv * v * v + uu * (Z_ds * ds + Z_db2 * (dbs + dbp))) + cz +
             (W - B) * cth * cphi + r3 * Z_q_n * q * u_eps +
             r2 * (Z_w_n * w + Z_ds_n * u * ds) * u_eps;
    // Roll, eq. 2.24.
    tau[3] = -((Iz - Iy) * q * r + Ixy * p * r - Iyz * (q * q - r * r) - Ixz * p * q) -
             m * (yG * (-u * q + v * p) - zG * (u * r - w * p)) +
             r5 * (K_pq * p * q + K_qr * q * r) +
             r4 * (K_p * u * p + K_r * u * r + K_vq * v * q + K_wp * w * p + K_wr * w * r) +
             r3 * (K_v * u * v + K_vw * v * w + uu * (K_db2 * (dbp + dbs))) +
             (yG * W - yB * B) * cth * cphi - (zG * W - zB * B) * cth * sphi +
             r4 * K_p_n * p * u_eps + r3 * uu * K_prop;
    // Pitch, eq. 2.25 (Fossen's -(p_dot + qr) Ixy, see the file comment).
    tau[4] = -((Ix - Iz) * p * r - Ixy * q * r + Iyz * p * q + Ixz * (p * p - r * r)) +
             m * (xG * (-u * q + v * p) - zG * (-v * r + w * q)) +
             r5 * (M_pp * p * p + M_pr * p * r + M_rr * r * r) +
             r4 * (M_uq * u * q + M_vp * v * p + M_vr * v * r) +
             r3 * (M_uw * u * w + M_vv * v * v + uu * (M_ds * ds + M_db2 * (dbp + dbs))) - cm -
             (xG * W - xB * B) * cth * cphi - (zG * W - zB * B) * sth +
             r4 * M_q_n * q * u_eps + r3 * (M_w_n * w + M_ds_n * u * ds) * u_eps;
    // Yaw, eq. 2.26.
    tau[5] = -((Iy - Ix) * p * q - Ixy * (p * p - q * q) - Iyz * p * r + Ixz * q * r) -
             m * (xG * (u * r - w * p) - yG * (-v * r + w * q)) +
             r5 * (N_pq * p * q + N_qr * q * r) +
             r4 * (N_p * u * p + N_r * u * r + N_vq * v * q + N_wp * w * p + N_wr * w * r) +
             r3 * (N_v * u * v + N_vw * v * w + N_dr * uu * dr) - cn +
             (xG * W - xB * B) * cth * sphi + (yG * W - yB * B) * sth + r3 * uu * N_prop;
    return tau;
  }

  Matrix6 m_inv_;
};

static_assert(DynamicsModel<NpsAuv2Full>);
static_assert(GuardedModel<NpsAuv2Full>);
static_assert(LaneDerivativeModel<NpsAuv2Full> && LaneGuardedModel<NpsAuv2Full>);
static_assert(GridAwareModel<NpsAuv2Full>);

}  // namespace sbmpc::models
