#pragma once
/// \file
/// Result files (`sbmpc-result/1`, docs/scenario-format.md) and control
/// sequence files (any JSON with `controls`, `integrator`, `integration_step`,
/// e.g. a result), with run-time dimensions. Numbers are written with full
/// double precision (shortest round-trip form), so replaying `controls`
/// reproduces `trajectory` exactly.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <sbmpc/base/types.hpp>
#include <sbmpc/io/scenario.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace sbmpc::io {

/// `status` of a result: the planner's outcomes plus `simulated`.
enum class ResultStatus : std::uint8_t { success, no_path, limit_reached, simulated };

[[nodiscard]] std::string_view to_string(ResultStatus s);
[[nodiscard]] std::optional<ResultStatus> parse_result_status(std::string_view text);
[[nodiscard]] ResultStatus to_result_status(PlanStatus s);

/// One piecewise-constant control, held for `duration` seconds from `t`.
struct ControlRecord {
  double t = 0.0;
  double duration = 0.0;
  Eigen::VectorXd input;
};

/// The state at one integration step.
struct StateRecord {
  double t = 0.0;
  Eigen::VectorXd state;
};

/// Which constraint a simulated trajectory breaks first.
enum class ViolationKind : std::uint8_t { obstacle, state_bounds, input_bounds };

[[nodiscard]] std::string_view to_string(ViolationKind k);

/// The first constraint violation of a simulated trajectory.
struct Violation {
  double t = 0.0;  ///< time of the offending state, or start time of the offending control
  ViolationKind kind = ViolationKind::obstacle;
};

/// The extra fields of a `simulated` result.
struct SimulationReport {
  std::optional<Violation> violation;  ///< null in the file when none
  bool goal_reached = false;           ///< some position before any violation is within the goal radius
};

/// A result file's content.
struct Result {
  std::string scenario;  ///< the scenario's name
  std::string model;
  ResultStatus status = ResultStatus::no_path;
  Integrator integrator = Integrator::euler;
  double integration_step = 0.1;
  double cost = 0.0;
  double path_length = 0.0;
  double planning_time_s = 0.0;
  std::size_t expansions = 0;
  std::size_t nodes = 0;
  std::size_t refinements = 0;  ///< sample doublings the search made (0 in files without the member)
  std::vector<ControlRecord> controls;
  std::vector<StateRecord> trajectory;
  /// Present iff status == simulated (`violation`, `goal_reached` in the file).
  std::optional<SimulationReport> simulation;
};

/// Convert a planner's Plan into a Result.
/// \param integrator, \param integration_step the settings the plan was made with.
template <int StateDim, int InputDim>
[[nodiscard]] Result make_result(std::string scenario, std::string model, const Plan<StateDim, InputDim>& plan,
                                 Integrator integrator, double integration_step) {
  Result r;
  r.scenario = std::move(scenario);
  r.model = std::move(model);
  r.status = to_result_status(plan.status);
  r.integrator = integrator;
  r.integration_step = integration_step;
  r.cost = plan.cost;
  r.path_length = plan.path_length;
  r.planning_time_s = plan.planning_time_s;
  r.expansions = plan.expansions;
  r.nodes = plan.nodes;
  r.refinements = plan.refinements;
  r.controls.reserve(plan.controls.size());
  for (const auto& c : plan.controls) r.controls.push_back({c.t, c.duration, c.input});
  r.trajectory.reserve(plan.trajectory.size());
  for (const auto& p : plan.trajectory) r.trajectory.push_back({p.t, p.state});
  return r;
}

/// The result document (compact JSON, fields in the format document's order,
/// then `violation` and `goal_reached` for simulated results; ends in '\n').
[[nodiscard]] std::string result_to_json(const Result& result);

/// Write result_to_json() to `path` atomically: a temp file in the same
/// directory, fsync'ed, then renamed over `path`; no partial file is ever
/// visible under `path`.
/// \throws std::runtime_error naming `path` on I/O failure.
void write_result(const Result& result, const std::filesystem::path& path);

/// Parse and validate a result document (dimensions checked against the
/// model registry). \throws ScenarioError naming the field.
[[nodiscard]] Result parse_result(std::string_view json);
/// Read and parse a result file. \throws ScenarioError.
[[nodiscard]] Result load_result(const std::filesystem::path& path);

/// An open-loop control sequence to replay (`sbmpc simulate --controls`).
struct ControlSequence {
  Integrator integrator = Integrator::euler;
  double integration_step = 0.1;
  std::vector<ControlRecord> controls;  ///< t as written (informative only)
};

/// Read `controls`, `integrator` and `integration_step` (all required; other
/// fields ignored, so a result of any model works) and check every input has
/// `input_dim` numbers and every duration is a non-negative whole multiple of
/// integration_step. \throws ScenarioError, e.g. `controls[2].input: expected
/// an array of 2 numbers, got 3`.
/// Unknown members (of the document and of each control; every member of a
/// result or run file is known) are warnings or, with options.strict, errors,
/// as for parse_scenario().
[[nodiscard]] ControlSequence parse_controls(std::string_view json, int input_dim, const ParseOptions& options = {},
                                             std::vector<ParseWarning>* warnings = nullptr);
/// Read and parse a control sequence file. \throws ScenarioError.
[[nodiscard]] ControlSequence load_controls(const std::filesystem::path& path, int input_dim,
                                            const ParseOptions& options = {},
                                            std::vector<ParseWarning>* warnings = nullptr);

/// Run-time controls to the core's fixed-size ControlSegment, with t recomputed
/// as the cumulative duration (the input size must be InputDim).
template <int InputDim>
[[nodiscard]] std::vector<ControlSegment<InputDim>> to_segments(const std::vector<ControlRecord>& controls) {
  std::vector<ControlSegment<InputDim>> out;
  out.reserve(controls.size());
  double t = 0.0;
  for (const auto& c : controls) {
    out.push_back({t, c.duration, Vec<InputDim>(c.input)});  // sizes checked by parse_controls
    t += c.duration;
  }
  return out;
}

}  // namespace sbmpc::io
