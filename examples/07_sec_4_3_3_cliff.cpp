// Reproduces section 4.3.3 of Caldwell (2011): the cliff of section 4.2.2 (Fig.
// 4.8), planned with the 3D kinematic model (eq. 2.10) and with the NPS AUV II
// decoupled (eqs. 2.27-2.29) and full 6-DOF (eqs. 2.21-2.26) models from the
// same start. The dissertation: the kinematic model finds a path (4.2.2:
// 117.02 s with 35 samples), the dynamic models do not ("because of the vehicle
// dynamic limitations ... when starting at the given distance away from the cliff").
//
// Scene (our reading of sec. 4.2.2, see docs/nps_auv2.md): start (-4, 7, -17)
// with zero attitude, at rest for the dynamic models; goal (25, 14, -5); the
// cliff is 39 spheres of radius 2.6 m in a wall of 13 columns x 3 rows at
// x = 16 m, y = -5 ... 30 m (every 35/12 m), z = -18, -14, -10 m (from the
// z = -20 m floor up to -7.4 m, gap-free for a point vehicle), across the whole
// y range of the Table 4.5 scene box, so the cliff has to be climbed. The goal
// radius is 2 m for every model (the 4.3.1 files' value). Numbers are used as
// written (NED for the dynamic models; the kinematic model's z reads as up, see
// kinematic3d.hpp): "up the cliff" is +z in both.
//  - kinematic: Table 4.5 bounds, 35 samples (sec. 4.2.2), step 0.1 s, control
//    update 1 s, f = 0.8 g + h (Table 4.2), grid --kinematic-grid (default
//    0.5 m, Table 4.7's value, so all three models share the grid; the
//    dissertation's 0.1 m takes far longer here, see the printout);
//  - dynamic: Table 4.6 bounds with x, y limited to the scene box [-5, 30] m,
//    Table 4.7 parameters.
//
// Each model's query is one io::TypedScenario (io::make_scenario builds the
// world and validates the problem), all planned by one io::ScenarioPlanner.
//
// Usage: 07_sec_4_3_3_cliff [--kinematic-grid R] [--max-expansions N] [--out DIR] [--no-plot]
//            [--expect KEY=VALUE,...]
// --expect (CTest): exit 1 unless each outcome (success, no_path, limit_reached)
// is as given. Keys kinematic, decoupled, full; B.heading0.decoupled,
// B.aimed.full, ... (B = 40, 80) for the variants.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/kinematic3d.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common.hpp"

namespace {

using sbmpc::Vec;
namespace col = sbmpc::collision;
using Kinematic = sbmpc::models::Kinematic3D;
using Decoupled = sbmpc::models::NpsAuv2Decoupled;
using Full = sbmpc::models::NpsAuv2Full;
namespace ex = sbmpc::examples;
namespace io = sbmpc::io;

const Vec<3> start_pos(-4.0, 7.0, -17.0);
const Vec<3> goal_pos(25.0, 14.0, -5.0);
constexpr double goal_radius = 2.0;
constexpr double cliff_x = 16.0, sphere_r = 2.6;

std::vector<Vec<4>> cliff_spheres() {
  std::vector<Vec<4>> out;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 13; ++col) out.emplace_back(cliff_x, -5.0 + col * 35.0 / 12.0, -18.0 + 4.0 * row, sphere_r);
  return out;
}

/// The cliff scene for `model`: its start state, problem bounds and settings.
template <class M>
io::Scenario cliff_scenario(const M& model, const sbmpc::StateOf<M>& start, const sbmpc::Bounds<M::state_dim>& bounds,
                            const sbmpc::Settings<M::state_dim>& settings) {
  io::TypedScenario<M> t;
  t.info.name = "sec-4.3.3/cliff";
  for (const auto& s : cliff_spheres()) t.info.obstacles.emplace_back(col::Sphere{Eigen::Vector3d(s[0], s[1], s[2]), s[3]});
  t.model = model;
  t.problem = {start, {goal_pos, goal_radius}, bounds, model.default_input_bounds()};
  t.settings = settings;
  return io::make_scenario(std::move(t));
}

/// Plans `scenario` (model M) and re-verifies a success into *verification.
template <class M>
sbmpc::Plan<M::state_dim, M::input_dim> plan_verified(io::ScenarioPlanner& planner, const io::Scenario& scenario,
                                                      std::string* verification) {
  const auto& t = scenario.as<M>();
  auto plan = planner.plan_plan(t);
  if (verification && plan.status == sbmpc::PlanStatus::success)
    *verification = ex::verify(t.model, *t.world, t.problem, t.settings, plan);
  return plan;
}

template <class M>
sbmpc::Plan<12, 5> plan_dynamic(io::ScenarioPlanner& planner, const M& model, int branching,
                                std::size_t max_expansions, bool aim, std::string* verification) {
  auto s = sbmpc::default_settings(model);  // Table 4.7
  s.branching = branching;
  s.max_expansions = max_expansions;
  s.time_limit = 0.0;
  Vec<12> start = Vec<12>::Zero();  // at rest, zero attitude
  start.segment<3>(6) = start_pos;
  if (aim) start[11] = std::atan2(goal_pos[1] - start_pos[1], goal_pos[0] - start_pos[0]);
  auto bounds = Full::table_4_6_state_bounds();
  bounds.min[6] = bounds.min[7] = -5.0;
  bounds.max[6] = bounds.max[7] = 30.0;
  return plan_verified<M>(planner, cliff_scenario(model, start, bounds, s), verification);
}

/// Height gained (+z) within `distance` metres of travel from rest under the strongest constant climb command.
template <class M>
double climb_at(const M& model, double distance, bool bow_planes) {
  Vec<12> x = Vec<12>::Zero();
  Vec<5> u = Vec<5>::Zero();
  u[1] = 22.0 * 3.14159265358979 / 180.0;
  if (bow_planes) u[2] = u[3] = -u[1];
  u[4] = 1500.0;
  for (int k = 0; k < 4000 && x[6] < distance; ++k)
    x = sbmpc::integrate_step(model, sbmpc::Integrator::euler, x, u, 0.5);
  return x[8];
}

}  // namespace

int main(int argc, char** argv) {
  double kinematic_grid = 0.5;
  std::size_t max_expansions = 200000;
  std::filesystem::path out_dir = "sec_4_3_3_out";
  bool plot = true;
  ex::Expectations expect;
  ex::Args args("[--kinematic-grid R] [--max-expansions N] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]");
  args.value("--kinematic-grid", kinematic_grid)
      .value("--max-expansions", max_expansions)
      .value("--out", out_dir)
      .flag("--no-plot", plot, false);
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (!(kinematic_grid > 0.0) || max_expansions < 1) {
    std::fprintf(stderr, "--kinematic-grid: must be > 0; --max-expansions: >= 1\n");
    return 2;
  }

  io::ScenarioPlanner planner;  // every plan of the run
  std::printf(
      "Section 4.3.3 cliff: 39 spheres (wall at x = %.0f m up to z = %.1f m), start (-4, 7, -17), goal\n"
      "(25, 14, -5) r = %.0f m; budget %zu expansions per plan\n",
      cliff_x, -10.0 + sphere_r, goal_radius, max_expansions);

  // Kinematic model (sec. 4.2.2 settings, grid as chosen).
  const Kinematic kin;
  auto ks = sbmpc::default_settings(kin);  // sec. 4.2.2: B = 35, T = 0.1 s, period 1 s, f = 0.8 g + h
  ks.branching = 35;
  ks.grid_resolution = kin.grid_resolution(kinematic_grid);
  ks.max_expansions = max_expansions;
  ks.time_limit = 0.0;
  Vec<6> kstart = Vec<6>::Zero();
  kstart.head<3>() = start_pos;
  std::string kver;
  const auto kplan =
      plan_verified<Kinematic>(planner, cliff_scenario(kin, kstart, kin.default_state_bounds(), ks), &kver);

  std::string dver, fver;
  const Decoupled decoupled;
  const Full full;
  const auto dplan = plan_dynamic(planner, decoupled, 20, max_expansions, false, &dver);
  const auto fplan = plan_dynamic(planner, full, 20, max_expansions, false, &fver);
  expect.check("kinematic", sbmpc::to_string(kplan.status));
  expect.check("decoupled", sbmpc::to_string(dplan.status));
  expect.check("full", sbmpc::to_string(fplan.status));

  auto line = [](const char* name, const auto& plan, const std::string& ver, const char* diss) {
    char what[96];
    if (plan.status == sbmpc::PlanStatus::success)
      std::snprintf(what, sizeof what, "path, %.1f m, %.0f s of motion%s", plan.path_length, plan.trajectory.back().t,
                    ver.empty() ? ", verified" : ", VERIFICATION FAILED");
    else
      std::snprintf(what, sizeof what, "%s", std::string(sbmpc::to_string(plan.status)).c_str());
    std::printf("  %-22s %-44s %8zu %9.2f s   %s\n", name, what, plan.expansions, plan.planning_time_s, diss);
  };
  std::printf("\n  %-22s %-44s %8s %11s   %s\n", "model", "outcome here", "expans.", "CPU time", "dissertation");
  char kname[48];
  std::snprintf(kname, sizeof kname, "kinematic (grid %.2g m)", kinematic_grid);
  line(kname, kplan, kver, "path (117.02 s, grid 0.1 m)");
  line("decoupled", dplan, dver, "no path");
  line("full 6-DOF", fplan, fver, "no path");
  const bool k_ok = kplan.status == sbmpc::PlanStatus::success;
  const bool d_ok = dplan.status == sbmpc::PlanStatus::success, f_ok = fplan.status == sbmpc::PlanStatus::success;
  std::printf("  -> %s\n", k_ok && !d_ok && !f_ok
                               ? "REPRODUCED: the kinematic model climbs the cliff, the dynamic models cannot"
                               : "NOT reproduced (see the outcomes above)");
  if (k_ok) {
    double max_climb = 0.0;
    for (std::size_t i = 1; i < kplan.trajectory.size(); ++i) {
      const auto& a = kplan.trajectory[i - 1].state;
      const auto& b = kplan.trajectory[i].state;
      const double run = (b.head<2>() - a.head<2>()).norm();
      if (run > 1e-9) max_climb = std::max(max_climb, std::atan2(b[2] - a[2], run) * 180.0 / 3.14159265358979);
    }
    std::printf(
        "     the kinematic path climbs at up to %.0f deg (theta up to 15 deg plus w up to 0.1 m/s): no forces limit "
        "it\n",
        max_climb);
  }

  // Robustness of the dynamic models' failure: more samples, and the heading aimed at the goal.
  std::printf("\nDynamic models with more input samples / the start heading aimed at the goal (13.6 deg):\n");
  bool any_dynamic_path = d_ok || f_ok;
  for (int b : {40, 80}) {
    for (bool aim : {false, true}) {
      const auto d = plan_dynamic(planner, decoupled, b, max_expansions, aim, nullptr);
      const auto f = plan_dynamic(planner, full, b, max_expansions, aim, nullptr);
      const std::string key = std::to_string(b) + (aim ? ".aimed." : ".heading0.");
      expect.check(key + "decoupled", sbmpc::to_string(d.status));
      expect.check(key + "full", sbmpc::to_string(f.status));
      any_dynamic_path =
          any_dynamic_path || d.status == sbmpc::PlanStatus::success || f.status == sbmpc::PlanStatus::success;
      std::printf("  B = %-3d %-12s decoupled %-14s (%zu exp)   full %-14s (%zu exp)\n", b, aim ? "aimed" : "heading 0",
                  std::string(sbmpc::to_string(d.status)).c_str(), d.expansions,
                  std::string(sbmpc::to_string(f.status)).c_str(), f.expansions);
    }
  }
  const double face = cliff_x - sphere_r - start_pos[0], rise = -10.0 + sphere_r - start_pos[2];
  std::printf(
      "  %s. Why: under the strongest constant command (1500 rpm, delta_s = +22 deg, full model also\n"
      "  bow planes -22 deg) from rest, the decoupled model gains %.1f m and the full one %.1f m of height in\n"
      "  the %.1f m to the cliff face; the cliff top is %.1f m above the start.\n",
      any_dynamic_path ? "A dynamic model found a path in a variant" : "No dynamic-model path in any variant",
      climb_at(decoupled, face, false), climb_at(full, face, true), face, rise);

  if (plot && k_ok) {
    std::ostringstream title;
    title << "kinematic model (" << kplan.path_length << " m)";
    std::vector<ex::Panel3d> panels;
    for (const char* view : {"3d", "xz"})
      panels.push_back({title.str(),
                        view,
                        cliff_spheres(),
                        {{"kinematic SBMPC path", "tab:green",
                          ex::positions(kplan.trajectory, [&](const auto& p) { return kin.position(p.state); })}},
                        start_pos,
                        Vec<4>(goal_pos[0], goal_pos[1], goal_pos[2], goal_radius)});
    ex::plot(SBMPC_SOURCE_DIR "/examples/plot_paths_3d.py", out_dir, "sec_4_3_3_cliff", [&](std::ostream& f) {
      ex::write_figure(f,
                       "Section 4.3.3 cliff (Fig. 4.8 scene): the kinematic model's path; the decoupled and full "
                       "models find none from this start",
                       panels, 2, "z [m] (the dissertation's numbers)");
    });
  }
  const int outcome = expect.finish();
  const bool verified = kver.empty() && dver.empty() && fver.empty();
  if (!verified) std::fprintf(stderr, "a returned plan failed verification\n");
  return verified ? outcome : 1;
}
