#pragma once
/// \file
/// Scenario files (`sbmpc-scenario/1`, see shared/scenario-format.md): the
/// model registry (dimensions, default bounds and planner settings of every
/// model the format names), the run-time sized Scenario, and loading /
/// validating / writing it. Everything here is the configuration boundary:
/// invalid input throws ScenarioError with a message that starts with the
/// path of the offending field, e.g. `obstacles[3].radius: must be >= 0`.
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/base/types.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sbmpc::io {

/// A rejected input file (scenario, controls or result). what() is
/// `<field path>: <reason>`, or `invalid JSON...` / `cannot open file...`.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Box bounds of run-time dimension; +-infinity means unbounded (JSON `null`).
struct DynamicBounds {
  Eigen::VectorXd min;
  Eigen::VectorXd max;
  /// True iff every coordinate of `x` lies in [min, max] (NaN fails).
  [[nodiscard]] bool contains(const Eigen::VectorXd& x) const;
};

/// Planner settings with every value resolved (model defaults applied).
/// The run-time counterpart of sbmpc::Settings; see to_settings().
struct PlannerValues {
  int branching = 10;
  Eigen::VectorXd grid_resolution;  ///< one entry per state coordinate
  Integrator integrator = Integrator::euler;
  double integration_step = 0.1;
  double control_period = 1.0;
  double g_weight = 0.8;
  double h_weight = 1.0;
  std::size_t max_expansions = 200000;
  double time_limit = 10.0;  ///< wall clock [s]; <= 0 disables it
};

/// The `planner` object as written: an empty optional means "not given".
/// Values are validated (e.g. branching >= 1, steps > 0, control_period a
/// whole multiple of integration_step, grid entries >= 0).
struct PlannerOptions {
  std::optional<int> branching;
  /// As written: 1 entry (same for every coordinate) or state_dim entries.
  std::optional<Eigen::VectorXd> grid_resolution;
  std::optional<Integrator> integrator;
  std::optional<double> integration_step;
  std::optional<double> control_period;
  std::optional<double> g_weight;
  std::optional<double> h_weight;
  std::optional<std::size_t> max_expansions;
  std::optional<double> time_limit;
};

/// One row of the model registry: what the file formats need to know about a
/// model compiled into this build. Rows are derived from the C++ model types
/// (dimensions, position, default bounds, grid mapping) plus the dissertation's
/// planner settings for the model; the table lives in src/io/run.cpp next to
/// the dispatch, so adding a model is one line there.
struct ModelInfo {
  std::string_view name;  ///< the scenario's `model` string
  int state_dim = 0;
  int input_dim = 0;
  int position_dim = 0;                ///< 2 or 3 (length of goal.position)
  int position_index = 0;              ///< the position is state[i .. i + position_dim)
  DynamicBounds default_state_bounds;  ///< the model's default_state_bounds() (Tables 4.5 / 4.6)
  DynamicBounds default_input_bounds;  ///< the model's default_input_bounds() (Tables 4.5 / 4.6)
  /// Table 4.2 (kinematic) / Table 4.7 (NPS AUV II); grid_resolution already mapped.
  PlannerValues default_planner;
  /// Per-coordinate grid for one number (sbmpc::default_grid_resolution: e.g.
  /// kinematic2d grids x, y but not psi).
  Eigen::VectorXd (*grid_resolution_for)(double resolution) = nullptr;
};

/// The models of this build, in the format document's order.
[[nodiscard]] std::span<const ModelInfo> model_registry();

/// The registry row for `name`, or nullptr when the model is not in this build.
[[nodiscard]] const ModelInfo* find_model(std::string_view name);

/// The model names of the scenario format (shared/scenario-format.md), whether
/// or not compiled into this build.
[[nodiscard]] std::span<const std::string_view> format_models();

/// A parsed and validated scenario. Vectors have the model's dimensions.
struct Scenario {
  std::string name;               ///< `name`; load_scenario() defaults it to the file stem
  std::string model;              ///< registry name, see find_model()
  Eigen::VectorXd start;          ///< start.state (state_dim)
  Eigen::VectorXd goal_position;  ///< goal.position (position_dim)
  double goal_radius = 0.0;       ///< goal.radius
  DynamicBounds state_bounds;     ///< resolved: given, else the model's default
  DynamicBounds input_bounds;     ///< resolved: given, else the model's default
  bool state_bounds_given = false;
  bool input_bounds_given = false;
  double vehicle_radius = 0.0;  ///< vehicle.radius (default 0: a point)
  /// In world coordinates. For 2-D models the z parts are unused: spheres and
  /// boxes get z = 0 (box size z = 0), polygons z_range = (-inf, inf).
  std::vector<collision::Obstacle> obstacles;
  PlannerOptions planner;  ///< as written
  /// Resolved: model defaults overridden by `planner`; a single grid
  /// resolution (a number or a 1-element array) goes through the model's
  /// grid mapping (ModelInfo::grid_resolution_for).
  PlannerValues settings;

  /// The registry row of `model` (never null for a parsed scenario).
  [[nodiscard]] const ModelInfo& model_info() const;
  /// The position part of a state of this scenario's model.
  [[nodiscard]] Eigen::VectorXd position(const Eigen::VectorXd& state) const;
  /// A collision::World of dimension position_dim with the vehicle radius,
  /// holding the obstacles (ids 0, 1, ... in order).
  [[nodiscard]] collision::World make_world() const;
};

/// Parse and validate a scenario document. A missing `name` stays empty.
/// \throws ScenarioError naming the offending field.
[[nodiscard]] Scenario parse_scenario(std::string_view json);

/// Read and parse a scenario file; a missing `name` becomes the file stem.
/// \throws ScenarioError (also when the file cannot be read).
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& path);

/// Serialize a scenario as given: bounds and planner fields only when they were
/// given (the rest stay defaults), so parse_scenario() of the text returns an
/// equal scenario.
[[nodiscard]] std::string scenario_to_json(const Scenario& scenario);

/// Write scenario_to_json() to `path` atomically (temp file + rename).
/// \throws std::runtime_error on I/O failure (naming the path).
void write_scenario(const Scenario& scenario, const std::filesystem::path& path);

// ---- Conversions to the compile-time types of the core -------------------

/// Copy a run-time vector of length N into a fixed-size one.
template <int N>
[[nodiscard]] Vec<N> to_vec(const Eigen::VectorXd& v) {
  if (v.size() != N) throw std::invalid_argument("sbmpc::io::to_vec: dimension mismatch");
  return Vec<N>(v);
}

/// Run-time bounds to sbmpc::Bounds<N>.
template <int N>
[[nodiscard]] Bounds<N> to_bounds(const DynamicBounds& b) {
  return {to_vec<N>(b.min), to_vec<N>(b.max)};
}

/// The resolved planner values as sbmpc::Settings<StateDim>.
template <int StateDim>
[[nodiscard]] Settings<StateDim> to_settings(const PlannerValues& p) {
  Settings<StateDim> s;
  s.branching = p.branching;
  s.grid_resolution = to_vec<StateDim>(p.grid_resolution);
  s.integrator = p.integrator;
  s.integration_step = p.integration_step;
  s.control_period = p.control_period;
  s.g_weight = p.g_weight;
  s.h_weight = p.h_weight;
  s.max_expansions = p.max_expansions;
  s.time_limit = p.time_limit;
  return s;
}

/// Text of an Integrator as in the file format (`euler`, `rk4`).
[[nodiscard]] std::optional<Integrator> parse_integrator(std::string_view text);

}  // namespace sbmpc::io
