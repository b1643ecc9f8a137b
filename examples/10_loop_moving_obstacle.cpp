// Closed-loop SBMPC with a moving obstacle (issue 10, example 2): a 1 m sphere
// crossing the diagonal near (10, 10) at t = 6-7.5 s (when the vehicle gets
// there) at 0.3-0.6 m/s, in the
// Table 4.3 field (all other spheres known, no current). Predicted-motion
// planning (each integration step checked against the sphere where it will
// be at that time, control::KnownWorld) against snapshot planning (the sphere
// frozen where it is at each replan), on the same scenarios.
//
// Usage: 10_loop_moving_obstacle [--count N] [--seed S] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]
// --expect keys: predicted.goal_clean, predicted.collisions, snapshot.collisions.
#include <cstdio>
#include <sbmpc/io/closed_loop.hpp>
#include <string>
#include <vector>

#include "common.hpp"
#include "loop_common.hpp"

namespace ex = sbmpc::examples;
namespace io = sbmpc::io;
namespace ctl = sbmpc::control;

int main(int argc, char** argv) {
  int count = 30;
  std::uint64_t seed = 3000;
  std::string out = "example_output/10_loop_moving_obstacle";
  bool no_plot = false;
  ex::Expectations expect;
  ex::Args args("[--count N] [--seed S] [--out DIR] [--no-plot] [--expect KEY=VALUE,...]");
  args.value("--count", count).value("--seed", seed).value("--out", out).flag("--no-plot", no_plot).help();
  expect.add_to(args);
  if (const auto status = args.parse(argc, argv)) return *status;
  if (count < 1) return std::fprintf(stderr, "--count: must be >= 1\n"), 2;

  ex::LoopField field;
  field.hidden_fraction = 0.0;
  field.current = false;
  field.cross_from = 6.0;  // about when the vehicle (2 m/s) passes (10, 10): the sphere crosses its way
  field.cross_to = 7.5;
  field.cross_spread = 1.0;
  ctl::ControllerOptions predicted, snapshot;
  snapshot.predict_motion = false;
  ex::LoopTally pred, snap;
  std::vector<double> detour;
  bool plotted = false;
  for (int n = 0; n < count; ++n) {
    const auto s = ex::loop2d_like(seed + static_cast<std::uint64_t>(n), field);
    const auto a = io::run_typed(s, s.model, predicted);
    const auto b = io::run_typed(s, s.model, snapshot);
    pred.add(a, s.settings.control_period, s.info.name);
    snap.add(b, s.settings.control_period, s.info.name);
    if (a.status == ctl::RunStatus::goal_reached && b.status == ctl::RunStatus::goal_reached)
      detour.push_back(b.path_length - a.path_length);
    if (!plotted && !no_plot && b.status == ctl::RunStatus::collision) {
      const io::Scenario sc = io::make_scenario(s);
      ex::plot_run(sc, io::run_scenario(sc, predicted), out, "predicted", "predicted motion: " + s.info.name);
      ex::plot_run(sc, io::run_scenario(sc, snapshot), out, "snapshot", "snapshot: " + s.info.name);
      plotted = true;
    }
    ex::progress("scenario", n + 1, count);
  }
  std::printf("A sphere crossing the path, %d scenarios (seeds %llu-%llu), no current, no hidden obstacles\n\n", count,
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(seed + count - 1));
  ex::LoopTally::header();
  pred.print("predicted motion (default)");
  snap.print("snapshot at each replan");
  std::printf("\nwhere both reach the goal (%zu): snapshot path minus predicted path, median %.2f m, max %.2f m\n",
              detour.size(), ex::median(detour), detour.empty() ? 0.0 : *std::max_element(detour.begin(), detour.end()));
  if (!pred.failures.empty()) std::printf("predicted, not clean: %s\n", pred.failures.c_str());
  if (!snap.failures.empty()) std::printf("snapshot, not clean: %s\n", snap.failures.c_str());
  expect.check("predicted.goal_clean", pred.goal_clean);
  expect.check("predicted.collisions", pred.collision);
  expect.check("snapshot.collisions", snap.collision);
  return expect.finish();
}
