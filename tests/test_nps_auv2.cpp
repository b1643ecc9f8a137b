// NPS AUV II models: the full model (eqs. 2.21-2.26, 2.11) against the MSS
// reference data in tests/data/nps_auv2 (see its README), model properties,
// and the decoupled model (eqs. 2.27-2.29) against hand-derived results.
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

// Global allocation counter for the "derivative() does not allocate" check. All
// replaceable non-aligned forms are replaced (including the nothrow ones Catch uses),
// so that allocation and deallocation always pair up, also under AddressSanitizer.
// noinline keeps GCC from pairing an inlined `operator new` with `free` at a call
// site (-Wmismatched-new-delete).
namespace {
std::atomic<long> allocations{0};
void* counted_malloc(std::size_t n) noexcept {
  ++allocations;
  return std::malloc(n == 0 ? 1 : n);
}
}  // namespace
[[gnu::noinline]] void* operator new(std::size_t n) {
  if (void* p = counted_malloc(n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t n) {
  if (void* p = counted_malloc(n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counted_malloc(n);
}
[[gnu::noinline]] void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counted_malloc(n);
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

using sbmpc::Vec;
using sbmpc::models::NpsAuv2Decoupled;
using sbmpc::models::NpsAuv2Full;
using State = Vec<12>;
using Input = Vec<5>;

constexpr double deg = std::numbers::pi / 180.0;

// ---- a small CSV reader: one header line of names, then rows of numbers ----
struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;

  [[nodiscard]] int column(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::runtime_error("no column " + name);
    return static_cast<int>(it - names.begin());
  }
  /// max - min of a column over all rows.
  [[nodiscard]] double range(int c) const {
    double lo = rows.at(0).at(static_cast<std::size_t>(c)), hi = lo;
    for (const auto& r : rows) {
      lo = std::min(lo, r[static_cast<std::size_t>(c)]);
      hi = std::max(hi, r[static_cast<std::size_t>(c)]);
    }
    return hi - lo;
  }
};

Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Csv csv;
  std::string line;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream ss(s);
    while (std::getline(ss, cell, ',')) {
      while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
      out.push_back(cell);
    }
    return out;
  };
  if (!std::getline(in, line)) throw std::runtime_error("empty " + path);
  csv.names = split(line);
  while (std::getline(in, line)) {
    if (line.empty() || line == "\r") continue;
    std::vector<double> row;
    for (const auto& cell : split(line)) {
      double v = 0.0;
      const auto res = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (res.ec != std::errc() || res.ptr != cell.data() + cell.size())
        throw std::runtime_error("bad number '" + cell + "' in " + path);
      row.push_back(v);
    }
    if (row.size() != csv.names.size()) throw std::runtime_error("ragged row in " + path);
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

std::string data_file(const std::string& name) {
  return std::string(SBMPC_DATA_DIR) + "/nps_auv2/" + name;
}

const char* const state_names[12] = {"u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"};
const char* const input_names[5] = {"delta_r", "delta_s", "delta_bp", "delta_bs", "n"};

State state_of(const Csv& csv, const std::vector<double>& row) {
  State x;
  for (int i = 0; i < 12; ++i) x[i] = row[static_cast<std::size_t>(csv.column(state_names[i]))];
  return x;
}
Input input_of(const Csv& csv, const std::vector<double>& row) {
  Input u;
  for (int i = 0; i < 5; ++i) u[i] = row[static_cast<std::size_t>(csv.column(input_names[i]))];
  return u;
}

/// Largest |model - reference| / range over every row, per derivative column.
Vec<12> derivative_errors(const NpsAuv2Full& model, const Csv& csv) {
  Vec<12> worst = Vec<12>::Zero();
  for (int j = 0; j < 12; ++j) {
    const int c = csv.column(std::string(state_names[j]) + "_dot");
    const double range = csv.range(c);
    REQUIRE(range > 0.0);
    for (const auto& row : csv.rows) {
      const State d = model.derivative(state_of(csv, row), input_of(csv, row));
      worst[j] = std::max(worst[j], std::abs(d[j] - row[static_cast<std::size_t>(c)]) / range);
    }
  }
  return worst;
}

struct OpenLoopError {
  double position = 0.0;     ///< max Euclidean position error [m]
  Vec<9> other = Vec<9>::Zero();  ///< max |error| of u v w p q r phi theta psi
};

OpenLoopError open_loop_errors(const NpsAuv2Full& model, const Csv& csv, sbmpc::Integrator integ,
                               double dt) {
  const auto& first = csv.rows.front();
  const Input in = input_of(csv, first);
  for (const auto& row : csv.rows) REQUIRE((input_of(csv, row) - in).norm() == 0.0);
  const double t_end = csv.rows.back()[0];
  const auto traj = sbmpc::simulate(model, integ, dt, state_of(csv, first),
                                    {sbmpc::ControlSegment<5>{0.0, t_end, in}});
  OpenLoopError e;
  for (const auto& row : csv.rows) {
    const auto k = static_cast<std::size_t>(std::lround(row[0] / dt));
    REQUIRE(k < traj.size());
    REQUIRE(traj[k].t == Approx(row[0]));
    const State diff = traj[k].state - state_of(csv, row);
    e.position = std::max(e.position, diff.segment<3>(6).norm());
    Vec<9> other;
    other << diff.head<6>(), diff.tail<3>();
    e.other = e.other.cwiseMax(other.cwiseAbs());
  }
  return e;
}

}  // namespace

// ============================ full model ====================================

TEST_CASE("full model: derivative matches the exact-inverse reference to 1e-9 of each range",
          "[model][nps_auv2][full]") {
  const Csv csv = read_csv(data_file("xdot_exact_inverse.csv"));
  REQUIRE(csv.rows.size() == 50);
  const Vec<12> err = derivative_errors(NpsAuv2Full{}, csv);
  std::printf("xdot_exact_inverse.csv: max error / range = %.3g (tolerance 1e-9)\n", err.maxCoeff());
  for (int j = 0; j < 12; ++j) {
    INFO(state_names[j] << "_dot: max error / range = " << err[j]);
    CHECK(err[j] <= 1e-9);
  }
}

TEST_CASE("full model: derivative matches MSS (rounded inverse) to 1e-3 of each range",
          "[model][nps_auv2][full]") {
  const Csv csv = read_csv(data_file("xdot_mss.csv"));
  REQUIRE(csv.rows.size() == 50);
  const Vec<12> err = derivative_errors(NpsAuv2Full{}, csv);
  std::printf("xdot_mss.csv: max error / range = %.3g (tolerance 1e-3)\n", err.maxCoeff());
  for (int j = 0; j < 12; ++j) {
    INFO(state_names[j] << "_dot: max error / range = " << err[j]);
    CHECK(err[j] <= 1e-3);
  }
  // With MSS's own rounded inverse the derivative is MSS's up to round-off.
  const Vec<12> err_rounded = derivative_errors(NpsAuv2Full{NpsAuv2Full::mss_rounded_inverse_mass()}, csv);
  std::printf("xdot_mss.csv with MSS's rounded inverse: max error / range = %.3g\n",
              err_rounded.maxCoeff());
  CHECK(err_rounded.maxCoeff() <= 1e-9);
}

TEST_CASE("full model: open-loop runs of the reference data to 5 mm / 1e-4 over 60 s",
          "[model][nps_auv2][full][openloop]") {
  struct Run {
    const char* file;
    sbmpc::Integrator integrator;
    double dt;
  };
  const Run runs[] = {{"openloop_fig2_3_rk4.csv", sbmpc::Integrator::rk4, 0.05},
                      {"openloop_fig2_4_rk4.csv", sbmpc::Integrator::rk4, 0.05},
                      {"openloop_fig2_3_euler.csv", sbmpc::Integrator::euler, 0.1},
                      {"openloop_fig2_4_euler.csv", sbmpc::Integrator::euler, 0.1}};
  const NpsAuv2Full exact;
  const NpsAuv2Full rounded{NpsAuv2Full::mss_rounded_inverse_mass()};
  for (const auto& run : runs) {
    INFO(run.file);
    const Csv csv = read_csv(data_file(run.file));
    REQUIRE(csv.rows.size() == 121);
    REQUIRE(csv.rows.back()[0] == 60.0);
    // The default model (exact inverse) against the tolerances.
    const OpenLoopError e = open_loop_errors(exact, csv, run.integrator, run.dt);
    // The remaining difference is MSS's 4-significant-figure inverse mass matrix:
    // with that inverse the runs are reproduced to round-off.
    const OpenLoopError er = open_loop_errors(rounded, csv, run.integrator, run.dt);
    std::printf("%s: exact inverse: position %.3g m (tol 5e-3), other states %.3g (tol 1e-4); "
                "MSS rounded inverse: %.3g m, %.3g\n",
                run.file, e.position, e.other.maxCoeff(), er.position, er.other.maxCoeff());
    CHECK(e.position <= 5e-3);
    for (int i = 0; i < 9; ++i) {
      INFO("state " << i << " (u v w p q r phi theta psi): max error " << e.other[i]);
      CHECK(e.other[i] <= 1e-4);
    }
    CHECK(er.position <= 1e-9);
    CHECK(er.other.maxCoeff() <= 1e-9);
  }
}

namespace {
/// Port-starboard mirror: v, p, r, y, phi, psi change sign.
State mirror_state(State x) {
  for (int i : {1, 3, 5, 7, 9, 11}) x[i] = -x[i];
  return x;
}
/// Mirrored input: the rudder changes sign, the port and starboard bow planes swap.
Input mirror_input(Input u) {
  u[0] = -u[0];
  std::swap(u[2], u[3]);
  return u;
}
State straight_run(double rpm) {
  State x = State::Zero();
  x[0] = sbmpc::models::nps_auv2::steady_speed_per_rpm * rpm;
  return x;
}
Input input(double dr, double ds, double dbp, double dbs, double n) {
  Input u;
  u << dr, ds, dbp, dbs, n;
  return u;
}
}  // namespace

TEST_CASE("full model: zero input at rest gives zero derivative apart from restoring",
          "[model][nps_auv2][full]") {
  using namespace sbmpc::models::nps_auv2;
  const NpsAuv2Full model;
  State x = State::Zero();
  x.segment<3>(6) << 3.0, -4.0, 7.0;
  x[11] = 0.7;  // heading and position do not matter
  CHECK(model.derivative(x, Input::Zero()).cwiseAbs().maxCoeff() == 0.0);

  // Tilted at rest: only the zG W restoring moments act (W = B).
  x[9] = 0.1;
  x[10] = 0.05;
  const State d = model.derivative(x, Input::Zero());
  Vec<6> restoring = Vec<6>::Zero();
  restoring[3] = -zG * W * std::cos(x[10]) * std::sin(x[9]);  // eq. 2.24
  restoring[4] = -zG * W * std::sin(x[10]);                   // eq. 2.25
  const Vec<6> expected = model.inverse_mass() * restoring;
  CHECK((d.head<6>() - expected).cwiseAbs().maxCoeff() <= 1e-15);
  CHECK(d[3] < 0.0);  // rights the roll
  CHECK(d[4] < 0.0);  // and the pitch
  CHECK(d.tail<6>().cwiseAbs().maxCoeff() == 0.0);  // nothing moves yet
}

TEST_CASE("full model: steady surge u = 1.2566e-3 n is an equilibrium", "[model][nps_auv2][full]") {
  const NpsAuv2Full model;
  for (double rpm : {300.0, 500.0, 1000.0, 1500.0}) {
    const State x = straight_run(rpm);
    const State d = model.derivative(x, input(0, 0, 0, 0, rpm));
    CHECK(d.head<6>().cwiseAbs().maxCoeff() <= 1e-15);
    CHECK(d[6] == Approx(x[0]).epsilon(1e-15));
    CHECK(d.tail<5>().cwiseAbs().maxCoeff() == 0.0);
  }
  // Above / below the steady speed the propeller decelerates / accelerates the hull.
  State x = straight_run(1000);
  x[0] *= 1.2;
  CHECK(model.derivative(x, input(0, 0, 0, 0, 1000))[0] < 0.0);
  x[0] /= 1.44;
  CHECK(model.derivative(x, input(0, 0, 0, 0, 1000))[0] > 0.0);
}

TEST_CASE("full model: u -> 0 guard keeps the derivative finite and continuous",
          "[model][nps_auv2][full]") {
  const NpsAuv2Full model;
  State x = State::Zero();
  x[1] = 0.05;
  x[4] = 0.01;
  x[5] = -0.02;
  const Input in = input(0.1, -0.2, 0.05, 0.05, 1000);
  const State d0 = model.derivative(x, in);
  REQUIRE(d0.allFinite());
  CHECK(d0[0] > 0.0);  // the propeller pushes at zero speed
  for (double u : {1e-12, 1e-9, 1e-6}) {
    x[0] = u;
    const State d = model.derivative(x, in);
    CHECK((d - d0).cwiseAbs().maxCoeff() <= 1e-3 * std::max(u * 1e3, 1e-6));
  }
  // n = 0 at u = 0 too: no thrust, eps(0) = -1.
  x[0] = 0.0;
  CHECK(model.derivative(x, input(0, 0, 0, 0, 0)).allFinite());
  // v = w = 0 with rotation: the cross-flow stations with Ucf = 0 contribute 0.
  State spin = State::Zero();
  spin[5] = 0.05;
  CHECK(model.derivative(spin, Input::Zero()).allFinite());
}

TEST_CASE("full model: mirrored rudder gives mirrored sway and yaw", "[model][nps_auv2][full]") {
  const NpsAuv2Full model;
  // Exact mirror symmetry is broken only by the products of inertia Ixy = Iyz = -13.58 N m s^2,
  // which flip sign under the mirror (with Ixy = Iyz = 0 in the coefficient table the mirror
  // is exact to the last bit). They couple roll, pitch and yaw through the mass matrix and
  // the Coriolis terms; here they change q_dot by 0.8 %, the other rates by <= 0.1 %.
  const Input in = input(15 * deg, -5 * deg, 3 * deg, -2 * deg, 1000);
  State x = straight_run(1000);
  x.head<6>() << 1.2, 0.1, -0.05, 0.02, -0.01, 0.03;
  x.tail<3>() << 0.1, -0.05, 0.4;
  const State d = model.derivative(x, in);
  const State dm = mirror_state(model.derivative(mirror_state(x), mirror_input(in)));
  for (int i = 0; i < 12; ++i) {
    INFO("state " << i << ": " << d[i] << " vs mirrored " << dm[i]);
    CHECK(std::abs(d[i] - dm[i]) <= (i == 4 ? 1e-2 : 2e-3) * std::abs(d[i]) + 1e-12);
  }
  // Along a 30 s turn from a straight run: v, r, y, psi mirror, u, w, z stay equal.
  auto run = [&](double dr) {
    const auto traj = sbmpc::simulate(model, sbmpc::Integrator::rk4, 0.05, straight_run(1000),
                                      {sbmpc::ControlSegment<5>{0, 30, input(dr, 0, 0, 0, 1000)}});
    return traj.back().state;
  };
  const State a = run(-15 * deg), b = mirror_state(run(15 * deg));
  CHECK(a[11] > 1.0);  // -delta_r turns to starboard (psi grows)
  CHECK(a[7] > 5.0);
  for (int i = 0; i < 12; ++i) {
    INFO("state " << i << ": " << a[i] << " vs mirrored " << b[i]);
    CHECK(std::abs(a[i] - b[i]) <= 1e-2 * std::abs(a[i]) + 1e-5);
  }
}

TEST_CASE("full model: valid() rejects pitch near 90 deg and the default bounds are Table 4.6",
          "[model][nps_auv2][full]") {
  const NpsAuv2Full model;
  State x = straight_run(1000);
  for (double th : {0.0, 85.0, -88.9}) {
    x[10] = th * deg;
    CHECK(model.valid(x));
  }
  for (double th : {89.001, 90.0, -90.0, 120.0}) {
    x[10] = th * deg;
    CHECK_FALSE(model.valid(x));
  }
  x[10] = std::nan("");
  CHECK_FALSE(model.valid(x));

  const auto ib = model.default_input_bounds();
  for (int i = 0; i < 4; ++i) {
    CHECK(ib.min[i] == Approx(-22 * deg));
    CHECK(ib.max[i] == Approx(22 * deg));
  }
  CHECK(ib.min[4] == 0.0);
  CHECK(ib.max[4] == 1500.0);
  const auto sb = model.default_state_bounds();
  REQUIRE(sb.finite());
  CHECK(sb.min[0] == 0.0);
  CHECK(sb.max[0] == 2.0);
  CHECK(sb.max[5] == Approx(15 * deg));
  CHECK(sb.min[8] == -20.0);
  CHECK(sb.max[8] == 5.0);
  CHECK(sb.max[10] == Approx(85 * deg));
  CHECK(sb.max[11] == Approx(2 * std::numbers::pi));
  CHECK(sb.contains(straight_run(1000)));
  const NpsAuv2Decoupled dec;
  CHECK(dec.default_state_bounds().min == sb.min);
  CHECK(dec.default_input_bounds().max == ib.max);
}

TEST_CASE("full model: mass matrix and derivative", "[model][nps_auv2][full]") {
  const NpsAuv2Full model;
  const auto M = NpsAuv2Full::mass_matrix();
  CHECK((M - M.transpose()).cwiseAbs().maxCoeff() == 0.0);  // corrected Table A.1 is symmetric
  const NpsAuv2Full::Matrix6 identity = M * model.inverse_mass();
  CHECK((identity - NpsAuv2Full::Matrix6::Identity()).cwiseAbs().maxCoeff() <= 1e-14);
  // MSS's hard-coded inverse is this one rounded to 4 significant figures.
  const NpsAuv2Full::Matrix6 diff =
      (NpsAuv2Full::mss_rounded_inverse_mass() - model.inverse_mass()).cwiseAbs();
  CHECK((diff.array() <= 5e-4 * model.inverse_mass().cwiseAbs().array() + 1e-21).all());

  // derivative() does not allocate.
  const State x = mirror_state(straight_run(800)) + State::Constant(0.01);
  const Input in = input(0.1, 0.1, 0.0, 0.0, 800);
  State acc = State::Zero();
  const long before = allocations.load();
  for (int i = 0; i < 1000; ++i) acc += model.derivative(x, in);
  const long after = allocations.load();
  CHECK(after == before);
  CHECK(acc.allFinite());
  // The counter works: a direct call of ::operator new (which, unlike a
  // new-expression, a compiler may not elide, as clang does) is counted.
  void* probe = ::operator new(16);
  CHECK(allocations.load() > after);
  ::operator delete(probe);
}

// ============================ decoupled model ===============================

TEST_CASE("decoupled model: parameters derived from Table A.1", "[model][nps_auv2][decoupled]") {
  const NpsAuv2Decoupled model;
  const auto& p = model.params();
  CHECK(p.m1 == Approx(9548.66).epsilon(1e-6));
  CHECK(p.m2 == Approx(-473.43).epsilon(1e-5));
  CHECK(p.m3 == Approx(-473.43).epsilon(1e-5));
  CHECK(p.m4 == Approx(20696.3).epsilon(1e-5));
  CHECK(p.alpha == Approx(7.932e-3).epsilon(1e-4));
  CHECK(p.u0 == Approx(1.2566).epsilon(1e-4));
  CHECK(p.beta() == Approx(1.2566e-3 * 1.2566e-3).epsilon(1e-4));
  // The steering mass matrix is the full model's v/r block.
  const auto M = NpsAuv2Full::mass_matrix();
  CHECK(p.m1 == M(1, 1));
  CHECK(p.m2 == M(1, 5));
  CHECK(p.m3 == M(5, 1));
  CHECK(p.m4 == M(5, 5));
}

TEST_CASE("decoupled model: straight run reaches u0 at n0 (closed form of eq. 2.27)",
          "[model][nps_auv2][decoupled]") {
  const NpsAuv2Decoupled model;
  const auto& p = model.params();
  State x = State::Zero();
  x[0] = 0.2;
  const Input in = input(0, 0, 0, 0, p.n0);
  // u_dot = alpha (u0^2 - u^2)  =>  u(t) = u0 tanh(alpha u0 t + atanh(u(0) / u0)).
  const auto traj = sbmpc::simulate(model, sbmpc::Integrator::rk4, 0.05, x,
                                    {sbmpc::ControlSegment<5>{0, 1500, in}});
  for (const auto& pt : traj) {
    const double exact = p.u0 * std::tanh(p.alpha * p.u0 * pt.t + std::atanh(0.2 / p.u0));
    REQUIRE(pt.state[0] == Approx(exact).epsilon(1e-9));
  }
  CHECK(traj.back().state[0] == Approx(p.u0).epsilon(1e-6));
  CHECK(std::abs(model.derivative(straight_run(p.n0), in)[0]) <= 1e-15);
  // Any other n: steady speed 1.2566e-3 n, as in the full model.
  const State steady = straight_run(600);
  CHECK(model.derivative(steady, input(0, 0, 0, 0, 600)).head<6>().cwiseAbs().maxCoeff() <= 1e-15);
  // Straight and level, the position advances at u along psi.
  State h = steady;
  h[11] = 0.5;
  const State d = model.derivative(h, input(0, 0, 0, 0, 600));
  CHECK(d[6] == Approx(steady[0] * std::cos(0.5)));
  CHECK(d[7] == Approx(steady[0] * std::sin(0.5)));
  CHECK(d[8] == 0.0);
}

TEST_CASE("decoupled model: steering steady turn (eq. 2.28)", "[model][nps_auv2][decoupled]") {
  const NpsAuv2Decoupled model;
  const auto& p = model.params();
  const double u = p.u0, dr = -15 * deg;
  // Steady state by hand: [Y1 Y2; N1 N2] [v; r] = -[Y3; N3] dr (Cramer's rule).
  const double Y1 = p.y_v * u, Y2 = p.y_r * u, Y3 = p.y_dr * u * u;
  const double N1 = p.n_v * u, N2 = p.n_r * u, N3 = p.n_dr * u * u;
  const double det = Y1 * N2 - Y2 * N1;
  const double v_ss = -(Y3 * N2 - Y2 * N3) * dr / det;
  const double r_ss = -(Y1 * N3 - N1 * Y3) * dr / det;
  CHECK(r_ss > 0.0);  // -delta_r turns to starboard, as in the full model
  // Stable: the 2x2 system matrix M^-1 A has negative trace and positive determinant.
  const double a11 = (p.m4 * Y1 - p.m2 * N1), a12 = (p.m4 * Y2 - p.m2 * N2);
  const double a21 = (p.m1 * N1 - p.m3 * Y1), a22 = (p.m1 * N2 - p.m3 * Y2);
  CHECK(a11 + a22 < 0.0);
  CHECK(a11 * a22 - a12 * a21 > 0.0);

  const auto traj = sbmpc::simulate(model, sbmpc::Integrator::rk4, 0.05, straight_run(p.n0),
                                    {sbmpc::ControlSegment<5>{0, 200, input(dr, 0, 0, 0, p.n0)}});
  const State end = traj.back().state;
  CHECK(end[1] == Approx(v_ss).epsilon(1e-6));
  CHECK(end[5] == Approx(r_ss).epsilon(1e-6));
  CHECK(end[0] == Approx(u).epsilon(1e-12));  // speed is decoupled
  CHECK(end[11] > 10.0);                     // psi keeps growing
  CHECK(end[8] == 0.0);                      // and the depth does not change
  // Linear in delta_r: the mirrored command gives exactly the mirrored turn.
  const State d1 = model.derivative(end, input(dr, 0, 0, 0, p.n0));
  const State d2 = model.derivative(mirror_state(end), input(-dr, 0, 0, 0, p.n0));
  CHECK(d1[1] == Approx(-d2[1]).epsilon(1e-12));
  CHECK(d1[5] == Approx(-d2[5]).epsilon(1e-12));
}

TEST_CASE("decoupled model: delta_s = -15 deg climbs (eq. 2.29 closed form)",
          "[model][nps_auv2][decoupled]") {
  const NpsAuv2Decoupled model;
  const auto& p = model.params();
  const double ds = -15 * deg, rpm = 500.0;
  State x0 = straight_run(rpm);
  const double u = x0[0];
  // theta'' = a_qq theta' + a_qtheta theta + b_q ds, theta(0) = theta'(0) = 0.
  const double disc = std::sqrt(p.a_qq * p.a_qq + 4 * p.a_qtheta);
  const double s1 = 0.5 * (p.a_qq + disc), s2 = 0.5 * (p.a_qq - disc);  // both < 0: overdamped
  REQUIRE(s1 < 0.0);
  const double theta_ss = -p.b_q * ds / p.a_qtheta;
  CHECK(theta_ss > 0.0);  // nose up
  auto theta = [&](double t) {
    return theta_ss * (1 + (s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s1 - s2));
  };
  const double T = 60.0;
  const double integral =  // of theta over [0, T]
      theta_ss * (T + (s2 * (std::exp(s1 * T) - 1) / s1 - s1 * (std::exp(s2 * T) - 1) / s2) / (s1 - s2));

  // w, p, phi are not evolved: they stay as given.
  x0[2] = 0.0;
  x0[3] = 0.01;
  x0[9] = 0.0;
  const auto traj = sbmpc::simulate(model, sbmpc::Integrator::rk4, 0.05, x0,
                                    {sbmpc::ControlSegment<5>{0, T, input(0, ds, 0.1, -0.1, rpm)}});
  for (const auto& pt : traj) REQUIRE(pt.state[10] == Approx(theta(pt.t)).margin(1e-8));
  const State end = traj.back().state;
  CHECK(end[3] == 0.01);
  CHECK(end[2] == 0.0);
  CHECK(end[9] == 0.0);
  CHECK(end[0] == Approx(u).epsilon(1e-12));
  // The monotone step response keeps theta in [0, theta(T)], so with
  // z_dot = -u sin(theta) and theta cos(theta) <= sin(theta) <= theta:
  CHECK(end[8] < 0.0);  // climbs (NED z down)
  CHECK(end[8] >= -u * integral - 1e-6);
  CHECK(end[8] <= -u * integral * std::cos(theta(T)) + 1e-6);
  std::printf("decoupled fig. 2.3 case: z(60) = %.3f m (eq. 2.29's linear -u theta: %.3f m)\n",
              end[8], -u * integral);
}

static_assert(sbmpc::DynamicsModel<NpsAuv2Full>);
static_assert(sbmpc::GuardedModel<NpsAuv2Full>);
static_assert(sbmpc::DynamicsModel<NpsAuv2Decoupled>);
static_assert(!sbmpc::DiscreteStepModel<NpsAuv2Full>);
