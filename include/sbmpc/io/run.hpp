#pragma once
/// \file
/// Running a scenario: dispatch of the scenario's run-time model name to the
/// templated planner `Sbmpo<Model, collision::World>` (planning) or to
/// sbmpc::simulate (open-loop replay with constraint checking).
/// Every call builds its own model, world and planner, so concurrent calls
/// (one per thread) are safe.
#include <sbmpc/io/result.hpp>
#include <sbmpc/io/scenario.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace sbmpc::io {

/// True if the model's C++ type is compiled into this build (a registry model
/// may be known to the file format without being available).
[[nodiscard]] bool model_available(std::string_view model);

/// Names of the models compiled into this build.
[[nodiscard]] std::vector<std::string_view> available_models();

/// Disagreements between the model registry and the C++ models of this build
/// (dimensions, position index, default bounds); empty when consistent.
[[nodiscard]] std::vector<std::string> check_model_registry();

/// Plan the scenario with SBMPO (settings from `scenario.settings`).
/// "No path" and "limit reached" are outcomes in the Result's status.
/// \throws ScenarioError if the model is not available in this build
///         (`model: model 'X' is not available in this build`) or the
///         scenario cannot be planned (e.g. unbounded input_bounds).
[[nodiscard]] Result plan_scenario(const Scenario& scenario);

/// Integrate `controls` open loop from the scenario's start through its model
/// and check, in time order: the start position is free, each control's input
/// is inside input_bounds, every state is inside state_bounds and every
/// segment between consecutive positions is free. The Result has status
/// `simulated`, the whole trajectory (also past a violation), cost =
/// path_length (distance travelled), zero planning time/expansions/nodes, and
/// a SimulationReport: the first violation (t = the offending state's time,
/// or the offending control's start time) and whether a position at or
/// before the last admissible state is inside the goal region.
/// \throws ScenarioError if the model is not available or the input
///         dimension does not match.
[[nodiscard]] Result simulate_scenario(const Scenario& scenario, const ControlSequence& controls);

}  // namespace sbmpc::io
