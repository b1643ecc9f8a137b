// The closed loop (issue 10): `sbmpc run`'s documents checked the way an
// outside tool checks them -- every trajectory step re-integrated by an
// independent plant written here (eq. 4.1 with the current), every obstacle
// (hidden and moving ones at their true position) checked by closed-form
// distances written here -- plus the parts of the loop with known answers.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sbmpc/control/closed_loop.hpp>
#include <sbmpc/io/closed_loop.hpp>
#include <sbmpc/models/models.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using json = nlohmann::json;
using sbmpc::Vec;

namespace {

/// The public closed-loop samples (copied from the contract's scenarios/loop-2d/).
std::vector<fs::path> loop_files() {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(SBMPC_DATA_DIR) / "scenarios" / "loop-2d";
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str());
}

/// Distance from p to the segment a-b (independent of the library's kernels).
double segment_distance(const Vec<2>& a, const Vec<2>& b, const Vec<2>& p) {
  const Vec<2> d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

/// The outside check of a kinematic2d run with spheres: replay, bounds, obstacles, goal.
/// Returns the least clearance at the trajectory's states (the run file's min_clearance).
double check_run_2d(const json& sc, const json& run) {
  const double dt = run.at("integration_step").get<double>();
  REQUIRE(run.at("integrator") == "euler");
  REQUIRE(run.at("format") == "sbmpc-run/1");
  const Vec<2> c(sc.at("current").at("velocity")[0].get<double>(), sc.at("current").at("velocity")[1].get<double>());
  const auto& controls = run.at("controls");
  const auto& traj = run.at("trajectory");
  REQUIRE(controls.size() >= 1);
  // Controls are back to back from t = 0 and inside the input bounds.
  double t = 0.0;
  std::size_t steps = 0;
  for (const auto& u : controls) {
    REQUIRE(u.at("t").get<double>() == Approx(t).margin(1e-9));
    const double d = u.at("duration").get<double>();
    t += d;
    steps += static_cast<std::size_t>(std::lround(d / dt));
    for (int i = 0; i < 2; ++i) {
      const double v = u.at("input")[static_cast<std::size_t>(i)].get<double>();
      REQUIRE(v >= sc.at("input_bounds").at("min")[static_cast<std::size_t>(i)].get<double>());
      REQUIRE(v <= sc.at("input_bounds").at("max")[static_cast<std::size_t>(i)].get<double>());
    }
  }
  REQUIRE(traj.size() == steps + 1);
  // Every step is one Euler step of eq. 4.1 plus the current, under the control in force.
  std::size_t k = 0;
  double least = sbmpc::infinity;
  for (const auto& o : sc.at("obstacles"))  // at t = 0
    least = std::min(least, (Vec<2>(sc["start"]["state"][0].get<double>(), sc["start"]["state"][1].get<double>()) -
                             Vec<2>(o["center"][0].get<double>(), o["center"][1].get<double>())).norm() -
                                o["radius"].get<double>());
  auto state = [&](std::size_t i) {
    const auto& s = traj[i].at("state");
    return Vec<3>(s[0].get<double>(), s[1].get<double>(), s[2].get<double>());
  };
  const Vec<3> start(sc.at("start").at("state")[0].get<double>(), sc.at("start").at("state")[1].get<double>(),
                     sc.at("start").at("state")[2].get<double>());
  REQUIRE(state(0) == start);
  for (const auto& u : controls) {
    const double v = u.at("input")[0].get<double>(), r = u.at("input")[1].get<double>();
    const auto n = static_cast<std::size_t>(std::lround(u.at("duration").get<double>() / dt));
    for (std::size_t i = 0; i < n; ++i, ++k) {
      const Vec<3> x = state(k), y = state(k + 1);
      const Vec<3> expect(x[0] + dt * (v * std::cos(x[2]) + c[0]), x[1] + dt * (v * std::sin(x[2]) + c[1]),
                          x[2] + dt * r);
      INFO("step " << k);
      REQUIRE((y - expect).cwiseAbs().maxCoeff() <= 1e-12);
      REQUIRE(traj[k + 1].at("t").get<double>() == Approx(static_cast<double>(k + 1) * dt).margin(1e-9));
      // bounds
      for (int j = 0; j < 3; ++j) {
        REQUIRE(y[j] >= sc.at("state_bounds").at("min")[static_cast<std::size_t>(j)].get<double>());
        REQUIRE(y[j] <= sc.at("state_bounds").at("max")[static_cast<std::size_t>(j)].get<double>());
      }
      // obstacles at their true position over the step: in the obstacle's frame the
      // vehicle moves on the segment (a - v t0) -> (b - v t1).
      const double t0 = static_cast<double>(k) * dt, t1 = t0 + dt;
      for (const auto& o : sc.at("obstacles")) {
        REQUIRE(o.at("type") == "sphere");
        const Vec<2> centre(o.at("center")[0].get<double>(), o.at("center")[1].get<double>());
        Vec<2> vel = Vec<2>::Zero();
        if (o.contains("velocity")) vel = Vec<2>(o["velocity"][0].get<double>(), o["velocity"][1].get<double>());
        const double d = segment_distance(x.head<2>() - vel * t0, y.head<2>() - vel * t1, centre) -
                         o.at("radius").get<double>();
        REQUIRE(d > 0.0);  // touching counts as contact
        least = std::min(least, (y.head<2>() - vel * t1 - centre).norm() - o.at("radius").get<double>());
      }
    }
  }
  // The goal: the last state is inside the goal disc.
  const Vec<2> goal(sc.at("goal").at("position")[0].get<double>(), sc.at("goal").at("position")[1].get<double>());
  REQUIRE((state(traj.size() - 1).head<2>() - goal).norm() <= sc.at("goal").at("radius").get<double>());
  return least;
}

}  // namespace

TEST_CASE("every public loop-2d run reaches the goal and passes the outside replay check", "[loop][contract]") {
  const auto files = loop_files();
  REQUIRE(files.size() == 20);
  for (const auto& f : files) {
    INFO(f.filename().string());
    const json sc = read_json(f);
    const auto outcome = sbmpc::io::run_scenario(sbmpc::io::load_scenario(f));
    REQUIRE(outcome.status == sbmpc::control::RunStatus::goal_reached);
    const json run = json::parse(outcome.json);
    REQUIRE(run.at("status") == "goal_reached");
    REQUIRE(run.at("plant") == "kinematic2d");
    const double least = check_run_2d(sc, run);
    CHECK(run.at("min_clearance").get<double>() == Approx(least).margin(1e-9));
    // One replan per control; the planner learned of every obstacle it met.
    REQUIRE(run.at("replans").size() == run.at("controls").size());
    std::size_t known = 0;
    for (const auto& r : run.at("replans")) {
      REQUIRE(r.at("known_obstacles").get<std::size_t>() >= known);  // never forgets
      known = r.at("known_obstacles").get<std::size_t>();
      REQUIRE(r.at("planning_time_s").get<double>() < 1.0);  // never past the control period
    }
  }
}

TEST_CASE("a current adds to the position rate only (known values)", "[loop][current]") {
  using namespace sbmpc;
  InCurrent<models::Kinematic2D> k{{}, {Vec<2>(0.2, -0.1), Eigen::Matrix2d::Zero()}};
  const Vec<3> x(1.0, 2.0, 0.5);
  const Vec<2> u(1.5, 0.1);
  const Vec<3> d = k.derivative(x, u);
  // The model's sin_cos is within 1 ulp of the libm values, not always equal to them.
  CHECK(d[0] == Approx(1.5 * std::cos(0.5) + 0.2).epsilon(1e-15));
  CHECK(d[1] == Approx(1.5 * std::sin(0.5) - 0.1).epsilon(1e-15));
  CHECK(d[2] == 0.1);
  // The gradient: c(p) = v + G p.
  k.current.gradient << 0.0, 0.1, -0.1, 0.0;
  const Vec<3> e = k.derivative(x, u);
  CHECK(e[0] == Approx(1.5 * std::cos(0.5) + 0.2 + 0.1 * 2.0));
  CHECK(e[1] == Approx(1.5 * std::sin(0.5) - 0.1 - 0.1 * 1.0));
  // NPS AUV II: the velocities are through the water, so their rates do not change; the position rate gains c.
  const models::NpsAuv2Full full;
  const InCurrent<models::NpsAuv2Full> drift{full, {Vec<3>(0.3, 0.1, -0.05), Eigen::Matrix3d::Zero()}};
  Vec<12> s = Vec<12>::Zero();
  s << 1.2, 0.05, 0.01, 0.0, 0.01, 0.02, 10, 20, 5, 0.02, 0.05, 0.7;
  Vec<5> in;
  in << 0.1, -0.05, 0.0, 0.0, 900.0;
  const Vec<12> a = full.derivative(s, in), b = drift.derivative(s, in);
  for (int i = 0; i < 6; ++i) CHECK(b[i] == a[i]);
  for (int i = 9; i < 12; ++i) CHECK(b[i] == a[i]);
  CHECK(b[6] == a[6] + 0.3);
  CHECK(b[7] == a[7] + 0.1);
  CHECK(b[8] == a[8] - 0.05);
}

TEST_CASE("the controller estimates a uniform current exactly after one step", "[loop][current]") {
  using namespace sbmpc;
  const models::Kinematic2D m;
  Problem<models::Kinematic2D> pr = default_problem(m, Vec<3>(0, 0, 0.8), Goal<2>{Vec<2>(20, 20), 0.5});
  control::ControllerOptions o;
  control::RecedingHorizon<models::Kinematic2D> ctl(m, pr, default_settings(m), 0.0, o);
  const InCurrent<models::Kinematic2D> plant{m, {Vec<2>(-0.15, 0.22), Eigen::Matrix2d::Zero()}};
  Vec<3> x = pr.start;
  double t = 0.0;
  const std::vector<control::KnownObstacle<2>> none;
  for (int step = 0; step < 3; ++step) {
    const auto cmd = ctl.step(x, t, none);
    REQUIRE_FALSE(cmd.stuck);
    if (step >= 1) CHECK((ctl.current_estimate() - Vec<2>(-0.15, 0.22)).norm() < 1e-12);
    for (int i = 0; i < steps_in(cmd.duration, 0.1); ++i) x = integrate_step(plant, Integrator::euler, x, cmd.input, 0.1);
    t += cmd.duration;
  }
  // Without a current the prediction is exact and the search is re-rooted.
  control::RecedingHorizon<models::Kinematic2D> calm(m, pr, default_settings(m), 0.0, o);
  x = pr.start;
  t = 0.0;
  std::vector<control::StepMode> modes;
  for (int step = 0; step < 4; ++step) {
    const auto cmd = calm.step(x, t, none);
    modes.push_back(cmd.report.mode);
    for (int i = 0; i < steps_in(cmd.duration, 0.1); ++i) x = integrate_step(m, Integrator::euler, x, cmd.input, 0.1);
    t += cmd.duration;
    REQUIRE(calm.planner().check_invariants().empty());
  }
  CHECK(modes == std::vector<control::StepMode>{control::StepMode::fresh, control::StepMode::reroot,
                                                control::StepMode::reroot, control::StepMode::reroot});
}

TEST_CASE("moving obstacles are checked at their predicted position over each step", "[loop][moving]") {
  using namespace sbmpc;
  // A sphere of radius 1 moving at 1 m/s along +x from (0, 5): at time t its centre is (t, 5).
  control::KnownWorld<2> w(0.0);
  w.add({7, collision::Sphere{Eigen::Vector3d(0, 5, 0), 1.0}, Vec<2>(1.0, 0.0), 0.0});
  CHECK_FALSE(w.point_free(Vec<2>(3, 5), 3.0));  // the centre is there at t = 3
  CHECK(w.point_free(Vec<2>(3, 5), 0.0));        // not yet at t = 0
  CHECK(w.point_free(Vec<2>(3, 5), 5.0));        // gone by t = 5
  // Vehicle crossing x = 3 southwards during [2.5, 3.5]: the sphere passes there then.
  CHECK_FALSE(w.segment_free(Vec<2>(3, 7), Vec<2>(3, 3), 2.5, 3.5));
  CHECK(w.segment_free(Vec<2>(3, 7), Vec<2>(3, 3), 8.0, 9.0));
  // Relative motion: vehicle moving with the sphere stays 1.5 m ahead: free.
  CHECK(w.segment_free(Vec<2>(1.5, 5), Vec<2>(2.5, 5), 0.0, 1.0));
  // A snapshot at t = 0 sees it at (0, 5) forever.
  w.freeze_at(0.0);
  CHECK(w.point_free(Vec<2>(3, 5), 3.0));
  CHECK_FALSE(w.point_free(Vec<2>(0.5, 5), 9.0));
  // The region it sweeps over [0, 4], inflated by the vehicle radius (0 here).
  w.freeze_at(std::nullopt);
  const auto r = w.region(7, 0.0, 4.0);
  CHECK(r.min().x() == Approx(-1.0));
  CHECK(r.max().x() == Approx(5.0));
  CHECK(r.min().y() == Approx(4.0));
  CHECK(r.max().y() == Approx(6.0));
}

TEST_CASE("closed-loop members are checked like every other field", "[loop][parse]") {
  std::ifstream in(fs::path(SBMPC_DATA_DIR) / "scenarios" / "loop-2d" / "000.json");
  std::stringstream ss;
  ss << in.rdbuf();
  json doc = json::parse(ss.str());
  doc["loop"]["clearnce"] = 0.1;  // misspelt
  sbmpc::io::ParseOptions strict;
  strict.strict = true;
  try {
    (void)sbmpc::io::parse_scenario(doc.dump(), strict);
    FAIL("a misspelt loop member passed --strict");
  } catch (const sbmpc::io::ScenarioError& e) {
    CHECK_THAT(e.what(), Catch::Contains("loop.clearnce") && Catch::Contains("clearance"));
  }
  std::vector<sbmpc::io::ParseWarning> warnings;
  const auto s = sbmpc::io::parse_scenario(doc.dump(), {}, &warnings).as<sbmpc::models::Kinematic2D>();
  REQUIRE(warnings.size() == 1);
  // The members round-trip through the writer.
  const auto again = sbmpc::io::parse_scenario(sbmpc::io::scenario_to_json(sbmpc::io::make_scenario(s)))
                         .as<sbmpc::models::Kinematic2D>();
  REQUIRE(again.loop.hidden == s.loop.hidden);
  REQUIRE(again.loop.velocity == s.loop.velocity);
  REQUIRE(again.loop.current->velocity == s.loop.current->velocity);
  REQUIRE(again.loop.sensing_range == s.loop.sensing_range);
  REQUIRE(again.loop.max_time == s.loop.max_time);
  std::size_t hidden = 0;
  for (const bool h : s.loop.hidden) hidden += h;
  CHECK(hidden == 19);  // loop-2d/000: 19 of its 31 obstacles are hidden
  CHECK(s.loop.velocity.back() == Vec<2>(0.3885, -0.3885));
}
