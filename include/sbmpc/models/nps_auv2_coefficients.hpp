#pragma once
/// \file
/// NPS AUV II parameters and nondimensional hydrodynamic coefficients
/// (dissertation Table A.1; Healey & Lienard 1993, IEEE JOE 18(3):327-339;
/// Fossen's MSS `npsauv.m`). Shared by NpsAuv2Full (eqs. 2.21-2.26) and
/// NpsAuv2Decoupled (eqs. 2.27-2.29).
///
/// Naming: `X_udot` is X_u-dot, `X_q_ds` is X_{q delta_s}, `X_q_db2` is
/// X_{q delta_b/2}, `_n` marks the propeller terms multiplied by eps(n).
///
/// Corrections to Table A.1 as it appears in the dissertation text (each value
/// below is the one of Healey & Lienard 1993 as transcribed in MSS `npsauv.m`):
///  - Zw: text "-3.0e13" -> -3.0e-1. Extraction lost the "e-" characters; a
///    heave damping of 3e13 is meaningless and MSS / H&L give -0.3.
///  - Y_rdot: text prints "Yr = 1.2e-3" next to a second "Yr = 3.0e-2". The dot
///    was lost: Y_rdot = 1.2e-3 (added-mass symmetric with N_vdot = 1.2e-3),
///    Yr = 3.0e-2.
///  - Ix: text prints "Iy = 2038" next to "Iy = 13587"; a label typo, Ix = 2038
///    N m s^2 (a slender hull: Ix << Iy = Iz).
///  - K_vdot: text 1.3e-4 -> 1.2e-4 (MSS and a second public transcription of
///    H&L; the added-mass matrix is symmetric, K_vdot = Y_pdot = 1.2e-4).
///  - M_wdot: text -6.8e-2 -> -6.8e-3 (MSS and the second transcription;
///    symmetric with Z_qdot = -6.8e-3). This one matters: q_dot changes by up to
///    0.13 rad/s^2 over the validation samples.
///  - Mrr: text -2.9e-3 -> +2.9e-3 (MSS and the second transcription agree).
/// Further notes on the printed equations (not Table A.1 values):
///  - "Xδb δb/2 δδb" in eq. 2.21 is X_{db db/2} delta_b^2 with delta_b the
///    top/bottom bow plane of H&L / MSS, which is not one of this model's five
///    inputs: the term is identically 0 here (as in every reference file).
///  - Table A.1 gives no Cdy h(x), Cdz b(x) for the cross-flow integrals: MSS
///    uses the constant block-body values Cdy h(x) = 0.5 * 0.6 = 0.3 and
///    Cdz b(x) = 0.6 (see cross_flow_*).
#include <numbers>

namespace sbmpc::models::nps_auv2 {

// ---- vehicle and environment (Table A.1) ----
inline constexpr double rho = 1000.0;        ///< water density [kg/m^3]
inline constexpr double L = 5.3;             ///< hull length [m]
inline constexpr double mass = 5454.54;      ///< m [kg]
inline constexpr double W = 53.4e3;          ///< weight [N]
inline constexpr double B = 53.4e3;          ///< buoyancy [N]
inline constexpr double xG = 0.0, yG = 0.0, zG = 0.061;  ///< centre of gravity [m]
inline constexpr double xB = 0.0, yB = 0.0, zB = 0.0;    ///< centre of buoyancy [m]
inline constexpr double Ix = 2038.0;         ///< [N m s^2] (text: "Iy = 2038", corrected)
inline constexpr double Iy = 13587.0;
inline constexpr double Iz = 13587.0;
inline constexpr double Ixy = -13.58, Iyz = -13.58, Ixz = -13.58;

// ---- scaling factors rho/2 L^k of the nondimensional coefficients ----
inline constexpr double r2 = 0.5 * rho * L * L;
inline constexpr double r3 = r2 * L;
inline constexpr double r4 = r3 * L;
inline constexpr double r5 = r4 * L;

// ---- surge (eq. 2.21) ----
inline constexpr double X_pp = 7.0e-3, X_qq = -1.5e-2, X_rr = 4.0e-3, X_pr = 7.5e-4;
inline constexpr double X_udot = -7.6e-3, X_wq = -2.0e-1, X_vp = -3.0e-3, X_vr = 2.0e-2;
inline constexpr double X_q_ds = 2.5e-2, X_q_db2 = -1.3e-3, X_r_dr = -1.0e-3;
inline constexpr double X_vv = 5.3e-2, X_ww = 1.7e-1, X_v_dr = 1.7e-3, X_w_ds = 4.6e-2;
inline constexpr double X_w_db2 = 0.5e-2, X_ds_ds = -1.0e-2, X_db_db2 = -4.0e-3;
inline constexpr double X_dr_dr = -1.0e-2;
inline constexpr double X_q_ds_n = 2.0e-3, X_w_ds_n = 3.5e-3, X_ds_ds_n = -1.6e-3;

// ---- sway (eq. 2.22) ----
inline constexpr double Y_pdot = 1.2e-4;
inline constexpr double Y_rdot = 1.2e-3;     ///< text: "Yr = 1.2e-3", corrected
inline constexpr double Y_pq = 4.0e-3, Y_qr = -6.5e-3, Y_vdot = -5.5e-2;
inline constexpr double Y_p = 3.0e-3, Y_r = 3.0e-2, Y_vq = 2.4e-2, Y_wp = 2.3e-1;
inline constexpr double Y_wr = -1.9e-2, Y_v = -1.0e-1, Y_vw = 6.8e-2, Y_dr = 2.7e-2;

// ---- heave (eq. 2.23) ----
inline constexpr double Z_qdot = -6.8e-3, Z_pp = 1.3e-4, Z_pr = 6.7e-3, Z_rr = -7.4e-3;
inline constexpr double Z_wdot = -2.4e-1, Z_q = -1.4e-1, Z_vp = -4.8e-2, Z_vr = 4.5e-2;
inline constexpr double Z_w = -3.0e-1;       ///< text: "-3.0e13", corrected
inline constexpr double Z_vv = -6.8e-2, Z_ds = -7.3e-2, Z_db2 = -1.3e-2;
inline constexpr double Z_q_n = -2.9e-3, Z_w_n = -5.1e-3, Z_ds_n = -1.0e-2;

// ---- roll (eq. 2.24) ----
inline constexpr double K_pdot = -1.0e-3, K_rdot = -3.4e-5, K_pq = -6.9e-5, K_qr = 1.7e-2;
inline constexpr double K_vdot = 1.2e-4;     ///< text: 1.3e-4, corrected
inline constexpr double K_p = -1.1e-2, K_r = -8.4e-4, K_vq = -5.1e-3;
inline constexpr double K_wp = -1.3e-4, K_wr = 1.4e-2, K_v = 3.1e-3, K_vw = -1.9e-1;
inline constexpr double K_db2 = 0.0, K_p_n = -5.7e-4, K_prop = 0.0;

// ---- pitch (eq. 2.25) ----
inline constexpr double M_qdot = -1.7e-2, M_pp = 5.3e-5, M_pr = 5.0e-3;
inline constexpr double M_rr = 2.9e-3;       ///< text: -2.9e-3, corrected
inline constexpr double M_wdot = -6.8e-3;    ///< text: -6.8e-2, corrected
inline constexpr double M_uq = -6.8e-2, M_vp = 1.2e-3, M_vr = 1.7e-2;
inline constexpr double M_uw = 1.0e-1, M_vv = -2.6e-2, M_ds = -4.1e-2, M_db2 = 3.5e-3;
inline constexpr double M_q_n = -1.6e-3, M_w_n = -2.9e-3, M_ds_n = -5.2e-3;

// ---- yaw (eq. 2.26) ----
inline constexpr double N_pdot = -3.4e-5, N_rdot = -3.4e-3, N_pq = -2.1e-2, N_qr = 2.7e-3;
inline constexpr double N_vdot = 1.2e-3, N_p = -8.4e-4, N_r = -1.6e-2, N_vq = -1.0e-2;
inline constexpr double N_wp = -1.7e-2, N_wr = 7.4e-3, N_v = -7.4e-3, N_vw = -2.7e-2;
inline constexpr double N_dr = -1.3e-2, N_prop = 0.0;

// ---- propulsion (below eq. 2.26) ----
inline constexpr double Cd0 = 0.00385;            ///< hull drag coefficient in Xprop
inline constexpr double eta_gain = 0.012;         ///< eta = 0.012 n / u, n in rad/s
inline constexpr double Ct1 = 0.008 * L * L / 2;  ///< Ct at eta = 1

/// sqrt for constant expressions (Newton's iteration to a fixed point), x >= 0.
[[nodiscard]] constexpr double constexpr_sqrt(double x) {
  if (!(x > 0.0)) return 0.0;
  double g = x > 1.0 ? x : 1.0;
  for (int i = 0; i < 200; ++i) {
    const double next = 0.5 * (g + x / g);
    if (next >= g) break;  // decreasing from above until it stops
    g = next;
  }
  return g;
}
/// sqrt(Ct1 + 1) - 1, the denominator of eps(n).
inline constexpr double eps_denominator = constexpr_sqrt(Ct1 + 1.0) - 1.0;
inline constexpr double rpm_to_rad_s = 2.0 * std::numbers::pi / 60.0;

// ---- cross-flow drag (integrals of eqs. 2.22, 2.23, 2.25, 2.26) ----
inline constexpr double cross_flow_cdy_h = 0.5 * 0.6;  ///< Cdy h(x), constant block body
inline constexpr double cross_flow_cdz_b = 0.6;        ///< Cdz b(x), constant block body
inline constexpr int cross_flow_stations = 11;         ///< x = -L/2 : L/10 : L/2
inline constexpr double cross_flow_dx = L / 10.0;      ///< rectangle-rule weight

/// Surge speed per propeller rpm at which eta = 1 (Xprop = 0, eps = 0):
/// u = 0.012 * n [rad/s] = 1.2566e-3 * n [rpm] [(m/s)/rpm].
inline constexpr double steady_speed_per_rpm = eta_gain * rpm_to_rad_s;

}  // namespace sbmpc::models::nps_auv2
