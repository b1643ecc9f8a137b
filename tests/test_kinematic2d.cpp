// 2-D kinematic model, eq. 4.1: closed forms for straight runs and constant turns,
// and the Euler/RK4 integrators against them.
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/models/kinematic2d.hpp>

#include <catch2/catch.hpp>

#include <numbers>

using sbmpc::Vec;
using sbmpc::models::Kinematic2D;

TEST_CASE("eq. 4.1 derivative", "[model][kinematic2d]") {
  const Kinematic2D m;
  const Vec<3> d = m.derivative(Vec<3>(1, 2, std::numbers::pi / 3), Vec<2>(2.0, 0.1));
  CHECK(d[0] == Approx(1.0));
  CHECK(d[1] == Approx(std::sqrt(3.0)));
  CHECK(d[2] == Approx(0.1));
  CHECK(m.position(Vec<3>(4, 5, 6)) == Vec<2>(4, 5));
}

TEST_CASE("straight run is exact under both integrators", "[model][kinematic2d]") {
  const Kinematic2D m;
  for (auto integ : {sbmpc::Integrator::euler, sbmpc::Integrator::rk4}) {
    Vec<3> x(0, 0, 0.5);
    for (int i = 0; i < 10; ++i) x = sbmpc::integrate_step(m, integ, x, Vec<2>(1.5, 0.0), 0.1);
    CHECK(x[0] == Approx(1.5 * std::cos(0.5)).epsilon(1e-12));
    CHECK(x[1] == Approx(1.5 * std::sin(0.5)).epsilon(1e-12));
    CHECK(x[2] == 0.5);
  }
}

TEST_CASE("constant turn follows the circular arc; RK4 is 4th order, Euler 1st", "[model][kinematic2d]") {
  const Kinematic2D m;
  const double u = 1.0, r = 15.0 * std::numbers::pi / 180.0, T = 10.0;
  // closed form: x = u/r sin(r t), y = u/r (1 - cos(r t))
  const Vec<2> exact(u / r * std::sin(r * T), u / r * (1 - std::cos(r * T)));
  auto error = [&](sbmpc::Integrator integ, double dt) {
    sbmpc::ControlSegment<2> c{0.0, T, Vec<2>(u, r)};
    const auto traj = sbmpc::simulate(m, integ, dt, Vec<3>::Zero(), {c});
    REQUIRE(traj.size() == static_cast<std::size_t>(std::lround(T / dt)) + 1);
    CHECK(traj.back().t == Approx(T));
    CHECK(traj.back().state[2] == Approx(r * T));
    return (traj.back().state.head<2>() - exact).norm();
  };
  const double e1 = error(sbmpc::Integrator::euler, 0.1), e2 = error(sbmpc::Integrator::euler, 0.05);
  CHECK(e1 / e2 == Approx(2.0).epsilon(0.05));
  const double r1 = error(sbmpc::Integrator::rk4, 0.1), r2 = error(sbmpc::Integrator::rk4, 0.05);
  CHECK(r1 < 1e-6);
  CHECK(r1 / r2 == Approx(16.0).epsilon(0.1));
}

TEST_CASE("default bounds are section 4.1.1's", "[model][kinematic2d]") {
  const Kinematic2D m;
  const auto ib = m.default_input_bounds();
  CHECK(ib.min[0] == 0.0);
  CHECK(ib.max[0] == 2.0);
  CHECK(ib.max[1] == Approx(15.0 * std::numbers::pi / 180.0));
  CHECK(ib.min[1] == Approx(-15.0 * std::numbers::pi / 180.0));
  const auto sb = m.default_state_bounds();
  CHECK(sb.contains(Vec<3>(0, 0, 0)));
  CHECK(sb.contains(Vec<3>(20, 20, 1)));
  CHECK_FALSE(sb.contains(Vec<3>(31, 0, 0)));
}
