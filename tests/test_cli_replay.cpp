// Plans public scenario files of every family through `sbmpc plan` and re-verifies
// each result independently of the planner's own collision code (World::segment_free
// is never asked): the controls are re-integrated through the scenario's typed model
// (io::load_scenario + as<M>(), model_parameters included) and compared bit for bit
// with the trajectory; every state must be inside the bounds and pass the model's
// guard, every control inside the input bounds; every position and every segment
// between consecutive positions must be free by two independent checkers, FCL
// (World::point_free_fcl / segment_free_fcl, the reference path) and a brute-force
// exact geometric check written here (spheres: closed-form segment distance;
// heightmaps: the segment split where it crosses grid lines and cell diagonals, so
// that surface and segment are both linear on each piece); the last state must be in
// the goal, path_length the length of the trajectory and cost == path_length (the
// distance cost) to 1e-9 relative. Finally `sbmpc simulate` on the result must report
// no violation, the goal reached and the same trajectory.
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/models.hpp>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <type_traits>
#include <variant>
#include <vector>

namespace fs = std::filesystem;
namespace col = sbmpc::collision;
using sbmpc::Vec;

namespace {

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

// ---------------------------------------------------------------------------
// Brute-force collision checks (no sbmpc::collision code, only the obstacle data)
// ---------------------------------------------------------------------------

/// Distance from p to the segment [a, b].
double segment_point_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

/// Surface height of `h` at (x, y) by its definition (docs/scenario-format.md 2.6:
/// two triangles per cell split along the diagonal (i, j)-(i+1, j+1)), or NaN
/// outside the footprint.
double terrain_height(const col::Heightmap& h, double x, double y) {
  const auto rows = static_cast<double>(h.depths.size()), cols = static_cast<double>(h.depths[0].size());
  const double gx = (x - h.origin.x()) / h.cell, gy = (y - h.origin.y()) / h.cell;
  if (!(gx >= 0.0 && gy >= 0.0 && gx <= cols - 1.0 && gy <= rows - 1.0)) return std::nan("");
  const auto j = static_cast<std::size_t>(std::min(std::floor(gx), cols - 2.0));
  const auto i = static_cast<std::size_t>(std::min(std::floor(gy), rows - 2.0));
  const double fx = gx - static_cast<double>(j), fy = gy - static_cast<double>(i);
  const double h00 = h.depths[i][j], h01 = h.depths[i][j + 1], h10 = h.depths[i + 1][j], h11 = h.depths[i + 1][j + 1];
  if (fx >= fy) return h00 + fx * (h01 - h00) + fy * (h11 - h01);
  return h00 + fy * (h10 - h00) + fx * (h11 - h10);
}

/// The segment [a, b] (point vehicle) meets the solid base <= z <= h(x, y) of `h`.
/// On each piece between crossings of the grid lines, the diagonals and the
/// footprint's edges both z and h are linear in t, so the pieces' end points decide.
bool terrain_hit(const col::Heightmap& h, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double base = h.base ? *h.base : [&] {
    double lo = h.depths[0][0];
    for (const auto& r : h.depths)
      for (const double z : r) lo = std::min(lo, z);
    return lo - 1.0;
  }();
  const double ax = (a.x() - h.origin.x()) / h.cell, ay = (a.y() - h.origin.y()) / h.cell;
  const double dx = (b.x() - a.x()) / h.cell, dy = (b.y() - a.y()) / h.cell;
  std::vector<double> ts{0.0, 1.0};
  auto crossings = [&](double start, double rate) {  // t where start + rate t is an integer
    if (rate == 0.0) return;
    const double lo = std::min(start, start + rate), hi = std::max(start, start + rate);
    for (double k = std::ceil(lo); k <= hi; k += 1.0) ts.push_back((k - start) / rate);
  };
  crossings(ax, dx);
  crossings(ay, dy);
  crossings(ax - ay, dx - dy);  // the diagonals gx - gy = const
  std::sort(ts.begin(), ts.end());
  auto at = [&](double t) { return a + t * (b - a); };
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    const double t0 = std::clamp(ts[k], 0.0, 1.0), t1 = std::clamp(ts[k + 1], 0.0, 1.0);
    const Eigen::Vector3d pm = at(0.5 * (t0 + t1));
    if (std::isnan(terrain_height(h, pm.x(), pm.y()))) continue;  // this piece is outside the footprint
    // Feasible t in [t0, t1] with z(t) - h(t) <= 0 and z(t) - base >= 0 (both linear).
    double lo = t0, hi = t1;
    const Eigen::Vector3d p0 = at(t0), p1 = at(t1);
    const double g0 = p0.z() - terrain_height(h, p0.x(), p0.y()), g1 = p1.z() - terrain_height(h, p1.x(), p1.y());
    const double b0 = p0.z() - base, b1 = p1.z() - base;
    auto restrict = [&](double v0, double v1, bool want_le0) {  // keep t with v(t) <= 0 (or >= 0)
      if (!want_le0) {
        v0 = -v0;
        v1 = -v1;
      }
      if (v0 <= 0.0 && v1 <= 0.0) return;
      if (v0 > 0.0 && v1 > 0.0) {
        hi = lo - 1.0;
        return;
      }
      const double tc = t0 + (t1 - t0) * v0 / (v0 - v1);
      if (v0 > 0.0) lo = std::max(lo, tc);
      else hi = std::min(hi, tc);
    };
    restrict(g0, g1, true);
    restrict(b0, b1, false);
    if (lo <= hi) return true;
  }
  return false;
}

/// Brute force over every obstacle of the scenario: is the segment [a, b] (positions
/// of a model with P coordinates) free for a ball of `radius`? Touching counts as collision.
template <int P>
bool brute_force_segment_free(const sbmpc::io::ScenarioInfo& info, const Vec<P>& pa, const Vec<P>& pb) {
  const auto lift = [](const Vec<P>& v) {
    return P == 3 ? Eigen::Vector3d(v[0], v[1], v[P - 1]) : Eigen::Vector3d(v[0], v[1], 0.0);
  };
  const Eigen::Vector3d a = lift(pa), b = lift(pb);
  for (const col::Obstacle& o : info.obstacles) {
    const bool hit = std::visit(
        [&](const auto& s) -> bool {
          using T = std::decay_t<decltype(s)>;
          if constexpr (std::is_same_v<T, col::Sphere>) {
            // 2-D: centres have z = 0 like the lifted positions.
            return segment_point_distance(a, b, s.center) <= s.radius + info.vehicle_radius;
          } else if constexpr (std::is_same_v<T, col::Heightmap>) {
            REQUIRE(info.vehicle_radius == 0.0);  // this checker handles a point vehicle over terrain
            return terrain_hit(s, a, b);
          } else {
            FAIL("brute-force checker: no exact test for this obstacle type; add one");
            return true;
          }
        },
        o);
    if (hit) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------
// Plan through the CLI, verify independently
// ---------------------------------------------------------------------------

struct Verified {
  std::size_t states = 0;
  std::size_t over_terrain = 0;  ///< states over a heightmap's footprint
};

template <sbmpc::DynamicsModel M>
Verified verify_typed(const sbmpc::io::TypedScenario<M>& sc, const nlohmann::json& result) {
  constexpr int S = M::state_dim, I = M::input_dim, P = M::position_dim;
  const M& m = sc.model;
  const auto& pr = sc.problem;
  REQUIRE(result["status"] == "success");
  REQUIRE(result["model"] == std::string(M::name));
  const auto integrator = *sbmpc::io::parse_integrator(result["integrator"].get<std::string>());
  const double dt = result["integration_step"];
  CHECK(integrator == sc.settings.integrator);
  CHECK(dt == sc.settings.integration_step);
  std::vector<sbmpc::ControlSegment<I>> controls;
  for (const auto& c : result["controls"]) {
    Vec<I> u;
    REQUIRE(c["input"].size() == static_cast<std::size_t>(I));
    for (int k = 0; k < I; ++k) u[k] = c["input"][static_cast<std::size_t>(k)].get<double>();
    controls.push_back({c["t"], c["duration"], u});
    REQUIRE(pr.input_bounds.contains(u));
    REQUIRE(c["duration"].get<double>() <= sc.settings.control_period + 1e-12);
  }
  REQUIRE(!controls.empty());
  const auto replay = sbmpc::simulate(m, integrator, dt, pr.start, controls);
  const auto& traj = result["trajectory"];
  REQUIRE(replay.size() == traj.size());
  Verified v;
  double length = 0.0;
  for (std::size_t i = 0; i < replay.size(); ++i) {
    Vec<S> x;
    for (int k = 0; k < S; ++k) x[k] = traj[i]["state"][static_cast<std::size_t>(k)].get<double>();
    REQUIRE(x == replay[i].state);  // exact: JSON keeps full double precision
    REQUIRE(pr.state_bounds.contains(x));
    if constexpr (sbmpc::GuardedModel<M>) REQUIRE(m.valid(x));
    const Vec<P> b = m.position(x);
    REQUIRE(sc.world->point_free_fcl(b));
    if (i > 0) {
      const Vec<P> a = m.position(replay[i - 1].state);
      REQUIRE(sc.world->segment_free_fcl(a, b));
      REQUIRE(brute_force_segment_free<P>(sc.info, a, b));
      length += (b - a).norm();
    } else {
      REQUIRE(brute_force_segment_free<P>(sc.info, b, b));
    }
    if constexpr (P == 3) {
      for (const auto& o : sc.info.obstacles) {
        const auto* t = std::get_if<col::Heightmap>(&o);
        if (t == nullptr) continue;
        const double h = terrain_height(*t, b.x(), b.y());
        if (std::isnan(h)) continue;  // outside the footprint
        ++v.over_terrain;
        REQUIRE(b.z() > h);
      }
    }
  }
  v.states = replay.size();
  REQUIRE(pr.goal.contains(m.position(replay.back().state)));
  const double path_length = result["path_length"], cost = result["cost"];
  CHECK(path_length == Approx(length).epsilon(1e-9));
  CHECK(cost == Approx(path_length).epsilon(1e-9));  // the distance cost: g is the length travelled
  return v;
}

/// `sbmpc plan` the file, verify the result (verify_typed), then `sbmpc simulate` it.
Verified plan_and_verify(const fs::path& scenario_file, const fs::path& work, const std::string& tag) {
  INFO(scenario_file.string());
  const fs::path result_file = work / (tag + ".result.json");
  const fs::path sim_file = work / (tag + ".sim.json");
  REQUIRE(run(std::string(SBMPC_CLI) + " -q plan '" + scenario_file.string() + "' -o '" + result_file.string() + "'") ==
          0);
  const auto result = read_json(result_file);
  const sbmpc::io::Scenario sc = sbmpc::io::load_scenario(scenario_file);
  const Verified v = sc.visit([&](const auto& t) { return verify_typed(t, result); });

  REQUIRE(run(std::string(SBMPC_CLI) + " -q simulate '" + scenario_file.string() + "' --controls '" +
              result_file.string() + "' -o '" + sim_file.string() + "'") == 0);
  const auto sim = read_json(sim_file);
  CHECK(sim["status"] == "simulated");
  CHECK(sim["violation"].is_null());
  CHECK(sim["goal_reached"] == true);
  REQUIRE(sim["trajectory"].size() == result["trajectory"].size());
  for (std::size_t i = 0; i < sim["trajectory"].size(); ++i)
    REQUIRE(sim["trajectory"][i]["state"] == result["trajectory"][i]["state"]);  // bit-exact replay
  return v;
}

fs::path work_dir(const char* tag) {
  const fs::path work = fs::temp_directory_path() / (std::string(tag) + "-" + std::to_string(::getpid()));
  fs::create_directories(work);
  return work;
}

}  // namespace

TEST_CASE("brute-force checker: terrain and spheres by hand", "[cli][replay][checker]") {
  col::Heightmap h;
  h.origin = Eigen::Vector2d(0, 0);
  h.cell = 1.0;
  h.depths = {{0.0, 0.0}, {0.0, 2.0}};  // one cell, a peak of 2 at (1, 1)
  CHECK(terrain_height(h, 0.5, 0.25) == Approx(0.5));  // fx >= fy: h00 + fx (h01 - h00) + fy (h11 - h01)
  CHECK(terrain_height(h, 0.25, 0.5) == Approx(0.5));  // the other triangle
  CHECK(std::isnan(terrain_height(h, 1.5, 0.5)));
  // Over the diagonal at z = 1.1: the surface there reaches 2 t, so a segment through
  // (0.6, 0.6, 1.1) hits (h = 1.2) while one at z = 1.3 to (0.6, 0.6) does not.
  CHECK(terrain_hit(h, Eigen::Vector3d(0.0, 0.0, 1.1), Eigen::Vector3d(0.9, 0.9, 1.1)));
  CHECK_FALSE(terrain_hit(h, Eigen::Vector3d(0.0, 0.0, 1.3), Eigen::Vector3d(0.6, 0.6, 1.3)));
  CHECK_FALSE(terrain_hit(h, Eigen::Vector3d(2.0, 2.0, -5.0), Eigen::Vector3d(3.0, 3.0, -5.0)));  // off the footprint
  CHECK_FALSE(terrain_hit(h, Eigen::Vector3d(0.5, 0.5, -1.5), Eigen::Vector3d(0.6, 0.5, -1.5)));  // below the base
  CHECK(terrain_hit(h, Eigen::Vector3d(0.5, 0.5, 3.0), Eigen::Vector3d(0.5, 0.5, -3.0)));          // straight down through it
  sbmpc::io::ScenarioInfo info;
  info.obstacles.push_back(col::Sphere{Eigen::Vector3d(5, 0, 0), 1.0});
  CHECK_FALSE(brute_force_segment_free<2>(info, Vec<2>(0, 1.0), Vec<2>(10, 1.0)));  // touching counts
  CHECK(brute_force_segment_free<2>(info, Vec<2>(0, 1.01), Vec<2>(10, 1.01)));
  info.vehicle_radius = 0.1;
  CHECK_FALSE(brute_force_segment_free<2>(info, Vec<2>(0, 1.05), Vec<2>(10, 1.05)));
}

TEST_CASE("sbmpc plan on public Table 4.3 and 4.4 scenarios re-verifies", "[cli][replay]") {
  const fs::path work = work_dir("sbmpc-cli-replay");
  for (const char* family : {"table-4.3", "table-4.4"})
    for (const char* id : {"000", "017", "042", "063", "099"})
      plan_and_verify(fs::path(SBMPC_DATA_DIR) / "scenarios" / family / (std::string(id) + ".json"), work,
                      std::string(family) + "-" + id);
  fs::remove_all(work);
}

// Table 4.4's 021 and 083 have no path in their B = 10 graph: the dissertation's search
// floods it (the reference's no_path after 107 451 and 105 836 expansions) before it may
// refine. With planner.stall_expansions the search refines once it stops coming closer
// to the goal: the plans must re-verify and need at most a tenth of those expansions.
TEST_CASE("refinement on a stall solves Table 4.4's 021 and 083 without the flood", "[cli][replay][refine]") {
  const fs::path work = work_dir("sbmpc-cli-replay-stall");
  const auto reference = read_json(fs::path(SBMPC_DATA_DIR) / "reference" / "plan_results.json");
  for (const char* id : {"021", "083"}) {
    const auto dry = reference.at(std::string("table-4.4/") + id + ".json");
    REQUIRE(dry.at("status") == "no_path");
    auto scenario = read_json(fs::path(SBMPC_DATA_DIR) / "scenarios" / "table-4.4" / (std::string(id) + ".json"));
    scenario["planner"]["stall_expansions"] = 1000;
    scenario["planner"]["time_limit"] = 0;  // budgets in expansions only: a loaded machine must not end it
    const fs::path file = work / (std::string(id) + ".json");
    std::ofstream(file) << scenario.dump();
    plan_and_verify(file, work, std::string("stall-") + id);
    const auto result = read_json(work / (std::string("stall-") + id + ".result.json"));
    CHECK(result.at("refinements").get<int>() >= 1);
    CHECK(10 * result.at("expansions").get<long>() <= dry.at("expansions").get<long>());
  }
  fs::remove_all(work);
}

TEST_CASE("sbmpc plan on public sec. 4.2.4 and 4.3.1 scenarios re-verifies", "[cli][replay]") {
  const fs::path work = work_dir("sbmpc-cli-replay-3d");
  for (const char* family : {"sec-4.2.4", "sec-4.3.1-decoupled", "sec-4.3.1-full"})
    for (const char* id : {"000", "001", "002"})
      plan_and_verify(fs::path(SBMPC_DATA_DIR) / "scenarios" / family / (std::string(id) + ".json"), work,
                      std::string(family) + "-" + id);
  fs::remove_all(work);
}

// Heightmap terrain through the command line: the example's steep hill and cliff
// terrain cases (examples/03_sec_4_2_scenarios.hpp) as scenario files, planned and
// re-verified against the terrain (about 3 s and 1.5 s of planning in Release).
TEST_CASE("sbmpc plan on the terrain scenarios re-verifies against the heightmap", "[cli][replay][heightmap]") {
  const fs::path work = work_dir("sbmpc-cli-replay-terrain");
  for (const char* name : {"steep_hill_terrain", "cliff_terrain"}) {
    const Verified v =
        plan_and_verify(fs::path(SBMPC_DATA_DIR) / "scenarios" / "terrain" / (std::string(name) + ".json"), work, name);
    CHECK(v.over_terrain == v.states);  // both files' terrain covers the whole x-y range
  }
  fs::remove_all(work);
}
