// Reproduces section 4.3.2 (Figs. 4.14, 4.15) of Caldwell (2011): SBMPC over a
// steep hill with the NPS AUV II decoupled model (eqs. 2.27-2.29) and full 6-DOF
// model (eqs. 2.21-2.26), Table 4.6 constraints, Table 4.7 parameters (step
// 0.5 s, control update 10 s, 20 samples, grid 0.5 m, f = g + 1.2 h). The
// dissertation: the decoupled model reaches the goal (55.2 s of computation),
// the full model finds no path ("the vehicle was too close to the steep hill",
// "not enough momentum"), and the decoupled plan's controls replayed on the full
// model do not clear the hill (Fig. 4.15b).
//
// Scene (the text gives no coordinates in 4.3.2; this is our reading of the
// same hill as section 4.2.1, see docs/nps_auv2.md):
//  - start (-4, 17, -18) and goal (19, 7, -14) of sec. 4.2.1, goal radius 2 m
//    (the 4.3.1 files' value); the vehicle starts at rest (the 4.2.1 start pose
//    gives no velocity; "too close ... to gain momentum"), heading at the goal
//    (at rest the fins have no authority, so the 4.2.1 heading 0 deg, 23.5 deg
//    off the goal, is unreachable for both dynamic models: printed below);
//  - the hill: six spheres of radius 5 m, centres on the line x = 12 m at
//    y = -2.5, 3.5, ..., 27.5 m (a ridge across the whole y range of the scene),
//    tops at z_top; "highest point 8 m" read as 8 m above the z = -20 m floor
//    (z_top = -12). The numbers are used as written, in NED: see the note below;
//  - positions bounded by the 4.2.1 scene box of Table 4.5 (x, y in [-5, 30] m),
//    everything else by Table 4.6 (so the ridge cannot be bypassed).
// NED note: with the dissertation's numbers taken literally (the scenario
// format's rule), z increases "over" the hill, which in NED is a dive: the hill
// hangs from the shallow side. The models are nearly mirror-symmetric in heave
// and pitch (W = B; only the zG righting moment and small coefficient
// asymmetries differ), and the mirrored scene (z -> -z, a hill rising from the
// seabed) is planned too, to show the outcome does not depend on this reading.
//
// Each scene and model is one io::TypedScenario (io::make_scenario builds the
// world and validates the problem), all planned by one io::ScenarioPlanner.
//
// Usage: 06_sec_4_3_2_steep_hill [--max-expansions N] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]
// --expect (CTest): exit 1 unless each outcome is as given. Keys SCENE.decoupled,
// SCENE.full (success, no_path, limit_reached) and SCENE.replay (the decoupled
// controls on the full model: goal, hits_hill, state_bounds, misses, none) for
// SCENE = text, lower, mirrored, open, open-heading0; sweep.B.lower.full,
// sweep.B.open.full, ... for the sample-count sweep.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <ostream>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>
#include <string>
#include <vector>

#include "common.hpp"
#include "sec_4_3_2_hill.hpp"

namespace {

namespace ex = sbmpc::examples;
using sbmpc::Vec;
namespace col = sbmpc::collision;
namespace io = sbmpc::io;
using Decoupled = sbmpc::models::NpsAuv2Decoupled;
using Full = sbmpc::models::NpsAuv2Full;
using State = Vec<12>;
using Input = Vec<5>;
constexpr double deg = std::numbers::pi / 180.0;
using sbmpc::examples::Scene;

/// Table 4.7 (the NPS AUV II models' default settings) with an expansion budget instead of a
/// wall-clock limit, and the dissertation's search: no refinement when the graph runs dry
/// (with the default max_refinements the full model finds the open-water path, B = 40).
sbmpc::Settings<12> table_4_7(std::size_t max_expansions) {
  auto s = sbmpc::default_settings(Full{});
  s.max_expansions = max_expansions;
  s.max_refinements = 0;
  s.time_limit = 0.0;  // the expansion budget bounds the search
  return s;
}

template <class M>
struct Run {
  io::Scenario scenario;  ///< what was planned (a TypedScenario<M>)
  sbmpc::Plan<12, 5> plan;
  std::string verification;  ///< "" when the plan passed every check
  [[nodiscard]] const io::TypedScenario<M>& typed() const { return scenario.as<M>(); }
};

template <class M>
Run<M> plan_scene(io::ScenarioPlanner& planner, const M& model, const Scene& sc, const sbmpc::Settings<12>& s) {
  Run<M> r{sc.scenario(model, s), {}, {}};
  const auto& t = r.typed();
  r.plan = planner.plan_plan(t);
  if (r.plan.status == sbmpc::PlanStatus::success)
    r.verification = ex::verify(t.model, *t.world, t.problem, t.settings, r.plan);
  return r;
}

/// Open-loop replay of `controls` on `model`: where it first breaks a constraint, and how close it gets to the goal.
struct Replay {
  std::vector<State> states;
  double t_violation = -1.0;
  std::string violation;
  double min_goal_distance = 1e300;
  bool goal_reached = false;
};

template <class M>
Replay replay_on(const io::TypedScenario<M>& scenario, const std::vector<sbmpc::ControlSegment<5>>& controls) {
  const M& model = scenario.model;
  const auto& pr = scenario.problem;
  const auto& s = scenario.settings;
  const col::World& world = *scenario.world;
  Replay out;
  const auto traj = sbmpc::simulate(model, s.integrator, s.integration_step, pr.start, controls);
  for (std::size_t i = 0; i < traj.size(); ++i) {
    if (out.t_violation >= 0.0) break;  // the path ends where it breaks a constraint
    out.states.push_back(traj[i].state);
    const Vec<3> p = model.position(traj[i].state);
    out.min_goal_distance = std::min(out.min_goal_distance, (p - pr.goal.position).norm());
    if (pr.goal.contains(p)) {
      out.goal_reached = true;
      break;
    }
    if (!pr.state_bounds.contains(traj[i].state)) {
      out.t_violation = traj[i].t;
      out.violation = "state bounds";
    } else if (i > 0 && !world.segment_free_fcl(Vec<3>(model.position(traj[i - 1].state)), p)) {
      out.t_violation = traj[i].t;
      out.violation = "hits the hill";
    }
  }
  return out;
}

/// Height gained toward the crest (NED +z, the direction over the literal-number
/// hill) at each distance, under the strongest constant dive command.
template <class M>
std::vector<double> envelope(const M& model, double u0, const Input& u, const std::vector<double>& at) {
  State x = State::Zero();
  x[0] = u0;
  std::vector<double> out;
  std::size_t k = 0;
  for (int step = 0; step < 4000 && k < at.size(); ++step) {
    x = sbmpc::integrate_step(model, sbmpc::Integrator::euler, x, u, 0.5);
    while (k < at.size() && x[6] >= at[k]) {
      out.push_back(x[8]);
      ++k;
    }
  }
  while (out.size() < at.size()) out.push_back(std::nan(""));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t max_expansions = 200000;
  std::filesystem::path out_dir = "sec_4_3_2_out";
  bool plot = true;
  ex::Expectations expect;
  ex::Args args("[--max-expansions N] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]");
  args.value("--max-expansions", max_expansions).value("--out", out_dir).flag("--no-plot", plot, false);
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (max_expansions < 1) {
    std::fprintf(stderr, "--max-expansions: must be >= 1\n");
    return 2;
  }

  const Decoupled decoupled;
  const Full full;
  const auto settings = table_4_7(max_expansions);

  // 1. Why: the climb envelopes (strongest constant command: n = 1500 rpm, delta_s = +22 deg,
  //    full model also bow planes -22 deg; z gain at each distance travelled).
  const std::vector<double> at{4, 8, 12, 16, 20, 24};
  Input cmd_d = Input::Zero(), cmd_f = Input::Zero();
  cmd_d[1] = cmd_f[1] = 22.0 * deg;
  cmd_f[2] = cmd_f[3] = -22.0 * deg;
  cmd_d[4] = cmd_f[4] = 1500.0;
  std::printf("Section 4.3.2 steep hill. Climb envelopes: height gained (m) after x metres, strongest dive command\n");
  std::printf("  %-28s", "x [m]");
  for (double s : at) std::printf(" %6.0f", s);
  std::printf("\n");
  for (double u0 : {0.0, 1.5}) {
    const auto ed = envelope(decoupled, u0, cmd_d, at), ef = envelope(full, u0, cmd_f, at);
    std::printf("  decoupled, from u = %.1f m/s ", u0);
    for (double v : ed) std::printf(" %6.2f", v);
    std::printf("\n  full 6-DOF, from u = %.1f m/s", u0);
    for (double v : ef) std::printf(" %6.2f", v);
    std::printf("\n");
  }
  std::printf(
      "  From rest the decoupled model out-climbs the full one over the first ~20 m (its pitch subsystem,\n"
      "  eq. 2.29, is speed-independent; the full model's fin lift grows with u^2): the dissertation's\n"
      "  mechanism. From 1.5 m/s the full model out-climbs the decoupled one several times over.\n\n");

  // 2. The scenes.
  std::vector<Scene> scenes;
  {
    Scene s;
    s.key = "text";
    s.name = "text hill (tops 8 m above the z = -20 floor)";
    s.z_top = -12.0;
    scenes.push_back(s);
    s.key = "lower";
    s.name = "lower hill (tops 5 m above the floor)";
    s.z_top = -15.0;
    scenes.push_back(s);
    s.key = "mirrored";
    s.name = "lower hill, mirrored z (rising from the seabed)";
    s.mirror = -1.0;
    scenes.push_back(s);
    s.key = "open";
    s.name = "no hill";
    s.mirror = 1.0;
    s.z_top = std::nan("");
    scenes.push_back(s);
    s.key = "open-heading0";
    s.name = "no hill, 4.2.1 heading 0 deg";
    s.aim = false;
    scenes.push_back(s);
  }
  std::printf("Start at rest at (-4, 17, -18), goal (19, 7, -14) r = 2 m; budget %zu expansions per plan.\n",
              max_expansions);
  std::printf("%-48s %-30s %-22s %s\n", "scene", "decoupled", "full 6-DOF", "decoupled controls on full");
  struct Kept {
    Run<Decoupled> d;
    Run<Full> f;
    Replay r;
    Scene scene;
  };
  std::vector<Kept> kept;
  bool all_verified = true;
  io::ScenarioPlanner planner;  // every plan of the run
  for (const Scene& sc : scenes) {
    Kept k{plan_scene(planner, decoupled, sc, settings), plan_scene(planner, full, sc, settings), {}, sc};
    std::string replay = "none";
    char dtext[64], ftext[64], rtext[96] = "-";
    std::snprintf(dtext, sizeof dtext, "%s (%zu exp, %.0f ms)", std::string(sbmpc::to_string(k.d.plan.status)).c_str(),
                  k.d.plan.expansions, 1e3 * k.d.plan.planning_time_s);
    std::snprintf(ftext, sizeof ftext, "%s (%zu exp)", std::string(sbmpc::to_string(k.f.plan.status)).c_str(),
                  k.f.plan.expansions);
    if (k.d.plan.status == sbmpc::PlanStatus::success) {
      all_verified = all_verified && k.d.verification.empty();
      k.r = replay_on(k.f.typed(), k.d.plan.controls);  // same start, goal, bounds and hill
      if (k.r.goal_reached) {
        replay = "goal";
        std::snprintf(rtext, sizeof rtext, "reaches the goal");
      } else if (k.r.t_violation >= 0) {
        replay = k.r.violation == "hits the hill" ? "hits_hill" : "state_bounds";
        std::snprintf(rtext, sizeof rtext, "%s at t = %.1f s (closest %.1f m)", k.r.violation.c_str(), k.r.t_violation,
                      k.r.min_goal_distance);
      } else {
        replay = "misses";
        std::snprintf(rtext, sizeof rtext, "misses the goal by %.1f m", k.r.min_goal_distance);
      }
    }
    expect.check(sc.key + ".decoupled", sbmpc::to_string(k.d.plan.status));
    expect.check(sc.key + ".full", sbmpc::to_string(k.f.plan.status));
    expect.check(sc.key + ".replay", replay);
    if (k.f.plan.status == sbmpc::PlanStatus::success) all_verified = all_verified && k.f.verification.empty();
    std::printf("%-48s %-30s %-22s %s\n", sc.name.c_str(), dtext, ftext, rtext);
    kept.push_back(std::move(k));
  }

  // 3. Beside the dissertation.
  const Kept& text = kept[0];
  const Kept& low = kept[1];
  const Kept& open = kept[3];
  auto ok = [](const auto& run) { return run.plan.status == sbmpc::PlanStatus::success; };
  std::printf("\nBeside the dissertation (decoupled: path, 55.2 s; full: no path; replay: does not clear the hill):\n");
  std::printf("  text hill : decoupled %s, full %s -> %s\n", ok(text.d) ? "path" : "no path",
              ok(text.f) ? "path" : "no path",
              ok(text.d) && !ok(text.f) ? "REPRODUCED"
              : !ok(text.d)             ? "NOT reproduced: from rest neither model gains the 6 m to the crest in the\n"
                                          "              ~12 m before the ridge (envelopes above; the sampled graph is exhausted)"
                                        : "NOT reproduced: the full model found a path");
  std::printf("  lower hill: decoupled %s (%.1f ms, %.1f m, %.1f s of motion), full %s, replay %s -> %s\n",
              ok(low.d) ? "path" : "no path", 1e3 * low.d.plan.planning_time_s, low.d.plan.path_length,
              low.d.plan.trajectory.empty() ? 0.0 : low.d.plan.trajectory.back().t, ok(low.f) ? "path" : "no path",
              low.r.goal_reached ? "reaches the goal" : "fails",
              ok(low.d) && !ok(low.f) && !low.r.goal_reached ? "all three outcomes REPRODUCED" : "NOT reproduced");
  std::printf("  no hill   : decoupled %s, full %s (with 20 samples; see the sample-count sweep below)\n",
              ok(open.d) ? "path" : "no path", ok(open.f) ? "path" : "no path");
  std::printf("  mirrored  : decoupled %s, full %s (same outcome as the literal-number scene: %s)\n",
              ok(kept[2].d) ? "path" : "no path", ok(kept[2].f) ? "path" : "no path",
              ok(kept[2].d) == ok(low.d) && ok(kept[2].f) == ok(low.f) ? "yes" : "NO");

  // 4. Is the full model's failure a property of the 20-sample graph? Sweep the sample count.
  std::printf("\nSample-count sweep (B input samples per expansion, otherwise Table 4.7):\n");
  std::printf("  %-12s %-34s %-34s\n", "B", "lower hill: decoupled / full", "no hill: decoupled / full");
  bool full_never_clears_low_hill = true, full_finds_open_water = false;
  for (int b : {20, 40, 80, 160}) {
    auto sb = settings;
    sb.branching = b;
    std::printf("  %-12d", b);
    for (const Kept* k : {&low, &open}) {
      const auto d = plan_scene(planner, decoupled, k->scene, sb);
      const auto f = plan_scene(planner, full, k->scene, sb);
      const std::string key = "sweep." + std::to_string(b) + "." + k->scene.key;
      expect.check(key + ".decoupled", sbmpc::to_string(d.plan.status));
      expect.check(key + ".full", sbmpc::to_string(f.plan.status));
      if (k == &low && ok(f)) full_never_clears_low_hill = false;
      if (k == &open && ok(f)) full_finds_open_water = true;
      char cell[64];
      std::snprintf(cell, sizeof cell, "%s / %s", std::string(sbmpc::to_string(d.plan.status)).c_str(),
                    std::string(sbmpc::to_string(f.plan.status)).c_str());
      std::printf(" %-34s", cell);
    }
    std::printf("\n");
  }
  std::printf("  -> the full model %s the lower hill at any sample count tried%s\n",
              full_never_clears_low_hill ? "never clears" : "DOES clear",
              full_finds_open_water
                  ? "; without the hill it does reach the goal with more\n"
                    "     samples, so its 20-sample failure there is a sampling artifact, the hill's is not"
                  : "");

  if (plot && ok(low.d)) {
    const auto position = [](const State& x) { return Vec<3>(x.segment<3>(6)); };
    const Vec<3> g = low.scene.goal_pos();
    auto panel = [&](const char* title, const char* view, const std::vector<State>& xs, const char* label,
                     const char* color) {
      return ex::Panel3d{title,
                         view,
                         low.scene.spheres(),
                         {{label, color, ex::positions(xs, position)}},
                         low.scene.start_pos(),
                         Vec<4>(g[0], g[1], g[2], low.scene.goal_radius)};
    };
    std::vector<State> dpath;
    for (const auto& p : low.d.plan.trajectory) dpath.push_back(p.state);
    ex::plot(SBMPC_SOURCE_DIR "/examples/plot_paths_3d.py", out_dir, "sec_4_3_2_hill", [&](std::ostream& f) {
      ex::write_figure(
          f,
          "Section 4.3.2, lower hill: (a) decoupled plan (Fig. 4.14), (b) its controls on the full "
          "model (Fig. 4.15b); the full model itself finds no path (Fig. 4.15a)",
          {panel("(a) decoupled model: SBMPC path", "3d", dpath, "decoupled plan", "tab:orange"),
           panel("(b) full model, decoupled controls", "3d", low.r.states, "full-model replay", "tab:blue"),
           panel("(a) side view", "xz", dpath, "decoupled plan", "tab:orange"),
           panel("(b) side view", "xz", low.r.states, "full-model replay", "tab:blue")});
    });
  }
  const int outcome = expect.finish();
  if (!all_verified) {
    std::fprintf(stderr, "a returned plan failed verification\n");
    return 1;
  }
  return outcome;
}
