#pragma once
// The 3-D kinematic scenarios of section 4.2 of Caldwell (2011), shared by
// examples/03_sec_4_2_kinematic3d.cpp, examples/04_sec_4_4_tuning.cpp,
// tests/test_sec_4_2.cpp and benchmarks/bench_kinematic3d.cpp:
//  - 4.2.1 steep hill: six spheres rising to 8 m above the seafloor (z = -20),
//    start (-4, 17, -18, 0, 0, 0), goal (19, 7, -14);
//  - 4.2.2 cliff: 39 spheres, start (-4, 7, -17, 0, 0, 0), goal (25, 14, -5), B = 35;
//    also as one box, as one polygon prism, and as terrain;
//  - 4.2.3 local minima: a concave cup of spheres between start and goal;
//  - 4.2.4 multiple obstacles: the public scenario files tests/data/scenarios/sec-4.2.4;
//  - terrain versions of the hill and the cliff as a collision::Heightmap.
// The dissertation gives the start, goal, obstacle count and height only; the
// exact geometry below is ours (documented per case and in docs/kinematic3d.md).
// Every case uses Table 4.5's bounds and sec. 4.2's B = 25, grid 0.1 m, with
// T = 0.1 s, control period 1 s (Table 4.2) and f = 0.8 g + h (Table 4.2, as in
// the public 4.2.4 files); the callers may override the settings.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/kinematic3d.hpp>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "common.hpp"

// GCC 12 with -fsanitize=address reports -Wmaybe-uninitialized inside
// std::variant's move constructor for the obstacle vectors built below (the
// inactive alternatives' members); a false positive, silenced for this header.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace sbmpc_examples::sec42 {

using sbmpc::Vec;
using Model = sbmpc::models::Kinematic3D;
using World = sbmpc::collision::World;
using Planner = sbmpc::Sbmpo<Model, World>;
using Problem = Planner::Problem;
using Plan = sbmpc::Plan<6, 6>;

inline constexpr double deg = std::numbers::pi / 180.0;

/// One planning case: what to build the World from, the query and the settings.
struct Case {
  std::string name;           ///< command-line name, e.g. "steep-hill"
  std::string title;          ///< e.g. "4.2.1 steep hill (6 spheres)"
  std::string paper;          ///< the dissertation's figure, e.g. "reached, 11.38 s"
  double paper_time_s = 0.0;  ///< the dissertation's computation time (0: none given)
  std::vector<sbmpc::collision::Obstacle> obstacles;
  std::vector<sbmpc::collision::Heightmap> terrain;
  Problem problem;
  sbmpc::Settings<6> settings;
};

/// Sec. 4.2 settings: B = 25, grid 0.1 m (positions only), T = 0.1 s, period 1 s, f = 0.8 g + h.
inline sbmpc::Settings<6> sec42_settings(int branching = 25, double grid = 0.1) {
  const Model m;
  sbmpc::Settings<6> s;
  s.branching = branching;
  s.grid_resolution = m.grid_resolution(grid);
  s.integration_step = 0.1;
  s.control_period = 1.0;
  s.g_weight = 0.8;
  s.h_weight = 1.0;
  s.max_expansions = 200000;
  s.time_limit = 0.0;  // budgets in expansions; callers may set a wall-clock limit
  return s;
}

inline Vec<6> state(double x, double y, double z, double phi = 0, double theta = 0, double psi = 0) {
  Vec<6> s;
  s << x, y, z, phi, theta, psi;
  return s;
}

inline Problem make_problem(const Vec<6>& start, const Vec<3>& goal, double radius = 0.5) {
  const Model m;
  return {start, {goal, radius}, m.default_state_bounds(), m.default_input_bounds()};
}

/// The World of a case (vehicle radius 0: a point, as in the dissertation).
inline World make_world(const Case& c, double vehicle_radius = 0.0) {
  World w(3, vehicle_radius);
  for (const auto& o : c.obstacles) w.add(o);
  for (const auto& t : c.terrain) w.add(t);
  return w;
}

inline sbmpc::collision::Sphere sphere(double x, double y, double z, double r) { return {Eigen::Vector3d(x, y, z), r}; }

/// Seafloor depth of the dissertation's 3-D runs: the bottom of Table 4.5's z range.
inline constexpr double seafloor = -20.0;

/// A heightmap over the whole Table 4.5 x-y range [-5, 30]^2 (1 m cells, 36 x 36 depths).
template <class F>
sbmpc::collision::Heightmap terrain_grid(F height, double cell = 1.0) {
  sbmpc::collision::Heightmap t;
  t.origin = Eigen::Vector2d(-5.0, -5.0);
  t.cell = cell;
  const int n = static_cast<int>(std::lround(35.0 / cell)) + 1;
  for (int i = 0; i < n; ++i) {
    t.depths.emplace_back();
    for (int j = 0; j < n; ++j) t.depths.back().push_back(height(-5.0 + j * cell, -5.0 + i * cell));
  }
  t.base = seafloor - 1.0;
  return t;
}

/// Height of the upper envelope of a set of spheres over the seafloor.
inline double envelope(const std::vector<sbmpc::collision::Obstacle>& obstacles, double x, double y) {
  double h = seafloor;
  for (const auto& o : obstacles) {
    const auto* s = std::get_if<sbmpc::collision::Sphere>(&o);
    if (!s) continue;
    const double d2 = (s->center.head<2>() - Eigen::Vector2d(x, y)).squaredNorm();
    if (d2 < s->radius * s->radius) h = std::max(h, s->center.z() + std::sqrt(s->radius * s->radius - d2));
  }
  return h;
}

// ---- 4.2.1 steep hill --------------------------------------------------------

/// Six spheres of radius 5 m centred at x = 12 m, y = -2.5, 3.5, ..., 27.5 m,
/// z = -17 m: a ridge across the whole y range of the Table 4.5 box with its
/// tops 8 m above the z = -20 m seafloor (z = -12 m) and saddles at z = -13 m,
/// so the hill has to be climbed. The same reading of the hill as
/// examples/06_sec_4_3_2_steep_hill.cpp (sec. 4.3.2 reuses it).
inline std::vector<sbmpc::collision::Obstacle> steep_hill_spheres() {
  std::vector<sbmpc::collision::Obstacle> out;
  for (int k = 0; k < 6; ++k) out.push_back(sphere(12.0, -2.5 + 6.0 * k, seafloor + 8.0 - 5.0, 5.0));
  return out;
}

inline Case steep_hill() {
  Case c;
  c.name = "steep-hill";
  c.title = "4.2.1 steep hill (6 spheres, ridge)";
  c.paper = "reached, 11.38 s";
  c.paper_time_s = 11.38;
  c.obstacles = steep_hill_spheres();
  c.problem = make_problem(state(-4, 17, -18), Vec<3>(19, 7, -14));
  c.settings = sec42_settings();
  return c;
}

/// The same hill as seafloor terrain: the spheres' upper envelope sampled on 1 m cells.
inline Case steep_hill_terrain() {
  Case c = steep_hill();
  c.name = "steep-hill-terrain";
  c.title = "4.2.1 steep hill as terrain (36 x 36 heightmap)";
  c.paper = "(spheres only: 11.38 s)";
  c.paper_time_s = 0.0;
  const auto spheres = steep_hill_spheres();
  c.terrain.push_back(terrain_grid([&](double x, double y) { return envelope(spheres, x, y); }));
  c.obstacles.clear();
  return c;
}

// ---- 4.2.2 cliff -------------------------------------------------------------

/// A cliff face across the whole y range: 13 columns x 3 rows of spheres of
/// radius 2.6 m centred at x = 16 m, y = -5 ... 30 m (every 35/12 m),
/// z = -18, -14, -10 m, from below the seafloor up to z = -7.4 m with no gap a
/// point can pass; the vehicle must climb about 10 m before x = 13.4 m. The
/// same reading of the cliff as examples/07_sec_4_3_3_cliff.cpp (sec. 4.3.3).
inline std::vector<sbmpc::collision::Obstacle> cliff_spheres() {
  std::vector<sbmpc::collision::Obstacle> out;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 13; ++col) out.push_back(sphere(16.0, -5.0 + col * 35.0 / 12.0, -18.0 + 4.0 * row, 2.6));
  return out;
}

inline Case cliff() {
  Case c;
  c.name = "cliff";
  c.title = "4.2.2 cliff (39 spheres, B = 35)";
  c.paper = "reached, 117.02 s";
  c.paper_time_s = 117.02;
  c.obstacles = cliff_spheres();
  c.problem = make_problem(state(-4, 7, -17), Vec<3>(25, 14, -5));
  c.settings = sec42_settings(35);
  return c;
}

/// The cliff as the one box the dissertation wished for (sec. 5.2): the
/// spheres' bounding box x in [13.4, 18.6], y in [-7.6, 32.6], z in [-20.6, -7.4].
inline Case cliff_box() {
  Case c = cliff();
  c.name = "cliff-box";
  c.title = "4.2.2 cliff as one box (B = 35)";
  c.paper = "(39 spheres: 117.02 s)";
  c.paper_time_s = 0.0;
  c.obstacles = {sbmpc::collision::Box{Eigen::Vector3d(16.0, 12.5, -14.0), Eigen::Vector3d(5.2, 40.2, 13.2), 0.0}};
  return c;
}

/// The cliff as one polygon prism: a jagged (non-convex) cliff face in x-y
/// (teeth 1 m deep every 2.9 m), extruded over z in [-20.6, -7.4].
inline Case cliff_polygon() {
  Case c = cliff();
  c.name = "cliff-polygon";
  c.title = "4.2.2 cliff as one polygon prism (B = 35)";
  c.paper = "(39 spheres: 117.02 s)";
  c.paper_time_s = 0.0;
  sbmpc::collision::Polygon p;
  for (int k = 0; k <= 14; ++k) p.vertices.emplace_back(k % 2 ? 13.4 : 14.4, -7.6 + 40.2 / 14.0 * k);  // jagged front
  p.vertices.emplace_back(18.6, 32.6);
  p.vertices.emplace_back(18.6, -7.6);
  p.z_min = -20.6;
  p.z_max = -7.4;
  c.obstacles = {p};
  return c;
}

/// The cliff as seafloor terrain: the floor at -20 m steps up to a plateau at
/// -7.4 m (the sphere wall's top) over x in [13, 15] (an 81 deg face on 1 m
/// cells) and stays there up to x = 30 m.
inline Case cliff_terrain() {
  Case c = cliff();
  c.name = "cliff-terrain";
  c.title = "4.2.2 cliff as terrain (step to a plateau at -7.4 m)";
  c.paper = "(39 spheres: 117.02 s)";
  c.paper_time_s = 0.0;
  c.obstacles.clear();
  c.terrain.push_back(terrain_grid([](double x, double /*y*/) {
    return x <= 13.0 ? seafloor : x >= 15.0 ? -7.4 : seafloor + 6.3 * (x - 13.0);
  }));
  return c;
}

// ---- 4.2.3 local minima ------------------------------------------------------

/// A hemispherical cup of 18 spheres (radius 1.1 m) on a shell of radius 2 m
/// around (13, 12.5, -10), opening towards the start (rings at 0, 45 and 90 deg
/// from the cup's axis with 1, 7 and 10 spheres, no gap a point can pass):
/// the straight line to the goal runs into its bottom.
inline std::vector<sbmpc::collision::Obstacle> local_minima_spheres() {
  std::vector<sbmpc::collision::Obstacle> out;
  const Eigen::Vector3d centre(13.0, 12.5, -10.0);
  const double shell = 2.0;
  const int ring_count[] = {1, 7, 10};
  for (int k = 0; k < 3; ++k) {
    const double alpha = k * 45.0 * deg;  // from the cup's axis (+x)
    for (int m = 0; m < ring_count[k]; ++m) {
      const double beta = 2.0 * std::numbers::pi * (m + 0.5 * k) / ring_count[k];
      const Eigen::Vector3d p = centre + shell * Eigen::Vector3d(std::cos(alpha), std::sin(alpha) * std::cos(beta),
                                                                 std::sin(alpha) * std::sin(beta));
      out.push_back(sphere(p.x(), p.y(), p.z(), 1.1));
    }
  }
  return out;
}

inline Case local_minima() {
  Case c;
  c.name = "local-minima";
  c.title = "4.2.3 local minima (concave cup, 18 spheres)";
  c.paper = "reached, 0.59 s";
  c.paper_time_s = 0.59;
  c.obstacles = local_minima_spheres();
  c.problem = make_problem(state(0, 12.5, -10), Vec<3>(25, 12.5, -10));
  c.settings = sec42_settings();
  return c;
}

/// Every named case, in the order the example runs them.
inline std::vector<Case> named_cases() {
  return {steep_hill(), steep_hill_terrain(), cliff(), cliff_box(), cliff_polygon(), cliff_terrain(), local_minima()};
}

/// One planner for a sequence of cases: rebound (Sbmpo::bind) to each case's
/// world and settings, so its pools, heap and grid are reused. It only plans, so
/// it keeps no dormant edges (Settings::keep_dormant_edges false: the same plans).
class CasePlanner {
 public:
  CasePlanner() = default;
  CasePlanner(const CasePlanner&) = delete;  // the planner points at model_
  CasePlanner& operator=(const CasePlanner&) = delete;
  [[nodiscard]] Plan plan(const Case& c, const World& world) {
    const sbmpc::Settings<6> settings = sbmpc::plan_only(c.settings);
    if (planner_)
      planner_->bind(model_, world, settings);
    else
      planner_.emplace(model_, world, settings);
    return planner_->plan(c.problem);
  }

 private:
  Model model_;
  std::optional<Planner> planner_;
};

// ---- 4.2.4 multiple obstacles: the public scenario files ----------------------

inline std::filesystem::path sec424_dir() { return std::filesystem::path(SBMPC_DATA_DIR) / "scenarios" / "sec-4.2.4"; }

/// The sorted sec-4.2.4 scenario files (100).
inline std::vector<std::filesystem::path> sec424_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(sec424_dir()))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

/// A scenario file as a Case (its own settings, wall-clock limit off): the
/// parser's typed values (io::TypedScenario<Kinematic3D>), copied as they are.
inline Case load_case(const std::filesystem::path& file) {
  const sbmpc::io::Scenario sc = sbmpc::io::load_scenario(file);
  const auto& t = sc.as<Model>();
  Case c;
  c.name = file.stem().string();
  c.title = t.info.name.substr(0, t.info.name.find(' '));
  c.obstacles = t.info.obstacles;
  c.problem = t.problem;
  c.settings = t.settings;
  c.settings.time_limit = 0.0;
  return c;
}

/// A case as a scenario (obstacles, then terrain as heightmap obstacles; world
/// built and problem validated by io::make_scenario), e.g. to write it as a file.
inline sbmpc::io::Scenario to_scenario(const Case& c, std::string name, double vehicle_radius = 0.0) {
  sbmpc::io::TypedScenario<Model> t;
  t.info.name = std::move(name);
  t.info.vehicle_radius = vehicle_radius;
  t.info.obstacles = c.obstacles;
  for (const auto& h : c.terrain) t.info.obstacles.emplace_back(h);
  t.problem = c.problem;
  t.settings = c.settings;
  return sbmpc::io::make_scenario(std::move(t));
}

// ---- verification --------------------------------------------------------------

/// Independent re-check of a successful plan (sbmpc::examples::verify:
/// sbmpc::verify_plan against FCL's reference queries): replaying its controls
/// gives its trajectory bit for bit, every state is inside the bounds and
/// passes the model guard, every control is inside the input bounds, the start
/// and every segment between consecutive states are free, and the last state is
/// in the goal. Returns "" when all hold, else what failed.
inline std::string verify(const Model& m, const World& world, const Problem& pr, const sbmpc::Settings<6>& s,
                          const Plan& plan) {
  if (plan.status != sbmpc::PlanStatus::success) return "not a success";
  return sbmpc::examples::verify(m, world, pr, s, plan);
}

// ---- plot data (examples/plot_3d.py) -------------------------------------------

inline void write_json_number(std::ostream& o, double v) {
  if (std::isfinite(v))
    o << v;
  else
    o << "null";
}

/// One plot panel as JSON: obstacles, terrain, start, goal and path.
inline std::string plot_case_json(const Case& c, const std::string& label, const Plan* plan) {
  std::ostringstream o;
  o.precision(6);
  o << "{\"label\": \"" << label << "\", \"spheres\": [";
  bool first = true;
  for (const auto& ob : c.obstacles)
    if (const auto* s = std::get_if<sbmpc::collision::Sphere>(&ob)) {
      o << (first ? "" : ",") << "[" << s->center.x() << "," << s->center.y() << "," << s->center.z() << ","
        << s->radius << "]";
      first = false;
    }
  o << "], \"boxes\": [";
  first = true;
  for (const auto& ob : c.obstacles)
    if (const auto* b = std::get_if<sbmpc::collision::Box>(&ob)) {
      o << (first ? "" : ",") << "[" << b->center.x() << "," << b->center.y() << "," << b->center.z() << ","
        << b->size.x() << "," << b->size.y() << "," << b->size.z() << "," << b->yaw << "]";
      first = false;
    }
  o << "], \"polygons\": [";
  first = true;
  for (const auto& ob : c.obstacles)
    if (const auto* p = std::get_if<sbmpc::collision::Polygon>(&ob)) {
      o << (first ? "" : ",") << "{\"vertices\": [";
      for (std::size_t k = 0; k < p->vertices.size(); ++k)
        o << (k ? "," : "") << "[" << p->vertices[k].x() << "," << p->vertices[k].y() << "]";
      o << "], \"z\": [" << p->z_min << "," << p->z_max << "]}";
      first = false;
    }
  o << "], \"terrain\": [";
  std::vector<const sbmpc::collision::Heightmap*> terrain;  // c.terrain, then heightmap obstacles (scenario files)
  for (const auto& t : c.terrain) terrain.push_back(&t);
  for (const auto& ob : c.obstacles)
    if (const auto* t = std::get_if<sbmpc::collision::Heightmap>(&ob)) terrain.push_back(t);
  for (std::size_t k = 0; k < terrain.size(); ++k) {
    const auto& t = *terrain[k];
    o << (k ? "," : "") << "{\"origin\": [" << t.origin.x() << "," << t.origin.y() << "], \"cell\": " << t.cell
      << ", \"depths\": [";
    for (std::size_t i = 0; i < t.depths.size(); ++i) {
      o << (i ? "," : "") << "[";
      for (std::size_t j = 0; j < t.depths[i].size(); ++j) o << (j ? "," : "") << t.depths[i][j];
      o << "]";
    }
    o << "]}";
  }
  const auto& st = c.problem.start;
  const auto& g = c.problem.goal;
  o << "], \"start\": [" << st[0] << "," << st[1] << "," << st[2] << "], \"goal\": [" << g.position.x() << ","
    << g.position.y() << "," << g.position.z() << "," << g.radius << "], \"path\": [";
  if (plan)
    for (std::size_t i = 0; i < plan->trajectory.size(); ++i) {
      const auto& x = plan->trajectory[i].state;
      o << (i ? "," : "") << "[" << x[0] << "," << x[1] << "," << x[2] << "]";
    }
  o << "]}";
  return o.str();
}

}  // namespace sbmpc_examples::sec42

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
