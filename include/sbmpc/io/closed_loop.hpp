#pragma once
/// \file
/// Closed-loop runs of scenario files (`sbmpc run`, docs/scenario-format.md
/// section 7): one more visit over the typed scenario. The scenario's
/// closed-loop members become a control::LoopWorld (the truth), the plant
/// (the `plant.model`, perturbed if asked) and the controller's options;
/// control::run_closed_loop runs it; run_to_json writes `sbmpc-run/1`.
#include <sbmpc/control/closed_loop.hpp>
#include <sbmpc/io/scenario.hpp>

#include <filesystem>
#include <optional>
#include <string>

namespace sbmpc::io {

/// `base` with the scenario's `loop` members applied.
[[nodiscard]] inline control::ControllerOptions controller_options(const LoopTuning& t,
                                                                   control::ControllerOptions base = {}) {
  if (t.replan_budget) base.replan_budget = *t.replan_budget;
  if (t.replan_expansions) base.replan_expansions = *t.replan_expansions;
  if (t.replan_period) base.replan_period = *t.replan_period;
  if (t.clearance) base.clearance = *t.clearance;
  if (t.estimate_current) base.estimate_current = *t.estimate_current;
  if (t.predict_motion) base.predict_motion = *t.predict_motion;
  if (t.reuse) base.reuse = *t.reuse;
  if (t.reroot_tolerance) base.reroot_tolerance = *t.reroot_tolerance;
  return base;
}

/// The truth of a closed-loop scenario.
/// \throws ScenarioError when `loop.max_time` is missing.
template <DynamicsModel M>
[[nodiscard]] control::LoopWorld<M::position_dim> loop_world(const TypedScenario<M>& s) {
  if (!s.loop.max_time) throw ScenarioError("loop.max_time: required field missing (sbmpc run needs it)");
  control::LoopWorld<M::position_dim> w;
  w.vehicle_radius = s.info.vehicle_radius;
  if (s.loop.current) w.current = *s.loop.current;
  w.sensing_range = s.loop.sensing_range;
  w.max_time = *s.loop.max_time;
  for (std::size_t i = 0; i < s.info.obstacles.size(); ++i)
    w.obstacles.push_back({s.info.obstacles[i], s.loop.velocity[i], s.loop.hidden[i] && s.loop.sensing_range});
  return w;
}

/// A perturbed copy of an NPS AUV II model (see PlantPerturbation).
[[nodiscard]] models::NpsAuv2Decoupled perturbed(const models::NpsAuv2Decoupled& m, const PlantPerturbation& p);
[[nodiscard]] models::NpsAuv2Full perturbed(const models::NpsAuv2Full& m, const PlantPerturbation& p);
template <DynamicsModel M>
[[nodiscard]] M perturbed(const M& m, const PlantPerturbation&) {
  return m;  // the parser rejects perturbation for models without coefficients
}

/// Run the closed loop of typed scenario `s` with plant model `plant`.
template <PositionSliceModel M, PositionSliceModel Plant>
[[nodiscard]] control::Run<M::state_dim, M::input_dim, M::position_dim> run_typed(
    const TypedScenario<M>& s, const Plant& plant, const control::ControllerOptions& options) {
  const auto world = loop_world(s);
  control::RecedingHorizon<M> controller(s.model, s.problem, s.settings, s.info.vehicle_radius, options);
  return control::run_closed_loop(controller, plant, s.problem, s.settings, world);
}

/// A finished `sbmpc run`: its status and the `sbmpc-run/1` document.
struct RunOutcome {
  control::RunStatus status = control::RunStatus::timeout;
  std::string json;
};

/// Run a scenario's closed loop with its plant and its `loop` options
/// (`options` replaces the controller's defaults under them when given).
/// \throws ScenarioError when the scenario cannot run (no loop.max_time, an obstacle the controller rejects).
[[nodiscard]] RunOutcome run_scenario(const Scenario& scenario,
                                      const std::optional<control::ControllerOptions>& options = std::nullopt);

/// Write a run document atomically (a temporary file renamed into place).
/// \throws std::runtime_error when the file cannot be written.
void write_run(const RunOutcome& run, const std::filesystem::path& path);

}  // namespace sbmpc::io
