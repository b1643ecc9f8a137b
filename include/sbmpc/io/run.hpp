#pragma once
/// \file
/// Running a scenario: dispatch of the scenario's run-time model name to the
/// templated planner `Sbmpo<Model, collision::World>` (planning) or to
/// sbmpc::simulate (open-loop replay with constraint checking).
/// Every call builds its own model, world and planner, so concurrent calls
/// (one per thread) are safe.
#include <sbmpc/io/result.hpp>
#include <sbmpc/io/scenario.hpp>
#include <string_view>

namespace sbmpc::io {

/// True if `model` is compiled into this build (find_model() != nullptr).
[[nodiscard]] bool model_available(std::string_view model);

/// Plan the scenario with SBMPO (settings from `scenario.settings`).
/// "No path" and "limit reached" are outcomes in the Result's status.
/// \throws ScenarioError if the scenario cannot be planned (e.g. unbounded
///         input_bounds, or a model that is not in this build).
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
