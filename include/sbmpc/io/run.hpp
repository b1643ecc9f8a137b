#pragma once
/// \file
/// Running a parsed scenario: planning (Sbmpo<M, collision::World>) and
/// open-loop replay with constraint checking, each a visit over the
/// Scenario's typed alternative. A ScenarioPlanner keeps one planner (and
/// its workspace) per model and rebinds it to each scenario's model, world
/// and settings, so a batch thread plans file after file without rebuilding
/// pools, heap or grid. One ScenarioPlanner per thread.
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/sbmpo.hpp>
#include <sbmpc/io/result.hpp>
#include <sbmpc/io/scenario.hpp>

#include <optional>
#include <tuple>

namespace sbmpc::io {

/// Plans scenarios with SBMPO, reusing one workspace per model.
class ScenarioPlanner {
 public:
  /// Plan `scenario` (its own model, problem, settings and world). "No path"
  /// and "limit reached" are outcomes in the Result's status.
  /// \throws ScenarioError when the scenario cannot be planned (e.g. unbounded input_bounds).
  [[nodiscard]] Result plan(const Scenario& scenario) {
    return scenario.visit([this](const auto& s) { return plan_typed(s); });
  }

  /// Plan a typed scenario and return the core's Plan (node states included).
  /// It only plans, never replans, so its planner keeps no dormant edges
  /// (Settings::keep_dormant_edges false: the same plan in less memory).
  template <DynamicsModel M>
  [[nodiscard]] Plan<M::state_dim, M::input_dim> plan_plan(const TypedScenario<M>& s) {
    const Settings<M::state_dim> settings = plan_only(s.settings);
    auto& slot = std::get<std::optional<Sbmpo<M, collision::World>>>(planners_);
    if (slot) slot->bind(s.model, *s.world, settings);
    else slot.emplace(s.model, *s.world, settings);
    return slot->plan(s.problem);
  }

 private:
  template <DynamicsModel M>
  [[nodiscard]] Result plan_typed(const TypedScenario<M>& s) {
    try {
      return make_result(s.info.name, std::string(M::name), plan_plan(s), s.settings.integrator,
                         s.settings.integration_step);
    } catch (const ProblemError& e) {  // what planning needs beyond the parser's checks (input sampling)
      throw ScenarioError(scenario_message(e));
    }
  }

  template <class List>
  struct Slots;
  template <DynamicsModel... M>
  struct Slots<models::ModelList<M...>> {
    using type = std::tuple<std::optional<Sbmpo<M, collision::World>>...>;
  };
  typename Slots<models::ShippedModels>::type planners_;
};

/// Plan one scenario with a fresh ScenarioPlanner.
[[nodiscard]] Result plan_scenario(const Scenario& scenario);

/// Integrate `controls` open loop from the scenario's start through its model
/// and check, in time order: the start position is free, each control's input
/// is inside input_bounds, every state is inside state_bounds and every
/// segment between consecutive positions is free (a state failing the model's
/// validity guard, e.g. |theta| >= 85 deg, counts as `state_bounds`). The Result has status
/// `simulated`, the whole trajectory (also past a violation), cost =
/// path_length (distance travelled), zero planning time/expansions/nodes, and
/// a SimulationReport: the first violation (t = the offending state's time,
/// or the offending control's start time) and whether a position at or
/// before the last admissible state is inside the goal region.
/// \throws ScenarioError if an input has the wrong dimension.
[[nodiscard]] Result simulate_scenario(const Scenario& scenario, const ControlSequence& controls);

}  // namespace sbmpc::io
