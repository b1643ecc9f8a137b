#pragma once
/// \file
/// Scenario files (`sbmpc-scenario/1`, docs/scenario-format.md) parsed once
/// into typed values: a Scenario holds, for the model the file names, a
/// TypedScenario<M> with the model (and its parameters), the Problem<M>, the
/// Settings, and the collision world built once. Planning, simulating and
/// writing are visits over it (sbmpc/io/run.hpp); nothing is converted back
/// and forth. The models are the one list models::ShippedModels.
///
/// Everything here is the configuration boundary: invalid input throws
/// ScenarioError whose message starts with the path of the offending field,
/// e.g. `obstacles[3].radius: must be >= 0, got -1`. Checks of the problem
/// itself (start in collision, goal outside the bounds, degenerate grid) are
/// the library's (sbmpc::validate); the parser delegates to them.
#include <sbmpc/base/problem.hpp>
#include <sbmpc/base/types.hpp>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/validate.hpp>
#include <sbmpc/models/in_current.hpp>
#include <sbmpc/models/models.hpp>

#include <cstdint>
#include <optional>

#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace sbmpc::io {

/// A rejected input file (scenario, controls or result). what() is
/// `<field path>: <reason>`, or `invalid JSON...` / `cannot open file...`.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How strictly a document is read (scenario and control files).
struct ParseOptions {
  /// Unknown fields are errors (ScenarioError naming the field) instead of warnings.
  bool strict = false;
};

/// A finding that does not reject the document: an unknown field, which is ignored.
struct ParseWarning {
  std::string field;    ///< its path, e.g. `planner.brancing`
  std::string message;  ///< e.g. "planner.brancing: unknown field, ignored (did you mean `branching`?)"
};

/// The model-independent part of a scenario.
struct ScenarioInfo {
  std::string name;             ///< `name`; load_scenario() defaults it to the file stem
  double vehicle_radius = 0.0;  ///< vehicle.radius (default 0: a point)
  /// In world coordinates, in file order (world ids 0, 1, ...). For 2-D models
  /// the z parts are unused: spheres and boxes get z = 0 (box size z = 0),
  /// polygons z_range = (-inf, inf).
  std::vector<collision::Obstacle> obstacles;
};

/// Coefficients of the plant perturbed for a closed-loop run (`plant.perturbation`):
/// each coefficient c becomes c (1 + scale w), w uniform in [-1, 1] drawn in a
/// fixed order from a SplitMix64 stream seeded with `seed` (NPS AUV II models:
/// the decoupled model's 17 coefficients, the full model's inverse mass matrix).
struct PlantPerturbation {
  std::uint64_t seed = 0;
  double scale = 0.0;
};

/// The project's controller members of `loop` (each optional: unset = the
/// controller's default, control::ControllerOptions).
struct LoopTuning {
  std::optional<double> replan_budget;          ///< loop.replan_budget [s]
  std::optional<std::size_t> replan_expansions; ///< loop.replan_expansions
  std::optional<double> replan_period;          ///< loop.replan_period [s]
  std::optional<double> clearance;              ///< loop.clearance [m]
  std::optional<bool> estimate_current;         ///< loop.estimate_current
  std::optional<bool> predict_motion;           ///< loop.predict_motion
  std::optional<bool> reuse;                    ///< loop.reuse
  std::optional<double> reroot_tolerance;       ///< loop.reroot_tolerance
};

/// The closed-loop members of a scenario (docs/scenario-format.md, section 7),
/// typed for the model's position dimension P. `sbmpc plan` ignores them.
template <int P>
struct ClosedLoopSpec {
  std::optional<Current<P>> current;      ///< `current` (velocity + gradient * p)
  std::optional<double> sensing_range;    ///< `sensing.range`
  std::vector<bool> hidden;               ///< `obstacles[i].hidden`, one per obstacle
  std::vector<Vec<P>> velocity;           ///< `obstacles[i].velocity`, one per obstacle (zero: fixed)
  std::optional<std::string> plant;       ///< `plant.model`
  std::optional<PlantPerturbation> perturbation;  ///< `plant.perturbation`
  std::optional<double> max_time;         ///< `loop.max_time` [s]
  LoopTuning tuning;                      ///< the project's `loop` members
};

/// A scenario for model M, every value resolved.
template <DynamicsModel M>
struct TypedScenario {
  using Model = M;
  ScenarioInfo info;
  M model;  ///< with the file's `model_parameters` applied
  /// start, goal, and the bounds (given, else the model's defaults).
  Problem<M> problem;
  /// The model's default_settings() overridden by the file's `planner`; grid resolved.
  Settings<M::state_dim> settings;
  /// Built once from info.obstacles and info.vehicle_radius (see make_scenario()).
  std::shared_ptr<const collision::World> world;
  /// The closed-loop members (hidden / velocity sized like info.obstacles).
  ClosedLoopSpec<M::position_dim> loop;
};

namespace detail {
template <class List>
struct ScenarioVariantOf;
template <DynamicsModel... M>
struct ScenarioVariantOf<models::ModelList<M...>> {
  using type = std::variant<TypedScenario<M>...>;
};
}  // namespace detail

/// A parsed scenario of any shipped model.
class Scenario {
 public:
  using Variant = typename detail::ScenarioVariantOf<models::ShippedModels>::type;

  explicit Scenario(Variant v) : v_(std::move(v)) {}
  template <DynamicsModel M>
  explicit Scenario(TypedScenario<M> s) : v_(std::move(s)) {}

  [[nodiscard]] const Variant& variant() const { return v_; }
  [[nodiscard]] Variant& variant() { return v_; }
  /// Call f(const TypedScenario<M>&) for this scenario's model.
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), v_);
  }
  /// The typed scenario of model M. \throws std::bad_variant_access for another model.
  template <DynamicsModel M>
  [[nodiscard]] const TypedScenario<M>& as() const& {
    return std::get<TypedScenario<M>>(v_);
  }
  template <DynamicsModel M>
  [[nodiscard]] TypedScenario<M>& as() & {
    return std::get<TypedScenario<M>>(v_);
  }
  /// On a temporary (`load_scenario(path).as<M>()`): the typed scenario by value,
  /// so no reference into the destroyed Scenario can be kept.
  template <DynamicsModel M>
  [[nodiscard]] TypedScenario<M> as() && {
    return std::get<TypedScenario<M>>(std::move(v_));
  }

  [[nodiscard]] const ScenarioInfo& info() const {
    return std::visit([](const auto& s) -> const ScenarioInfo& { return s.info; }, v_);
  }
  [[nodiscard]] ScenarioInfo& info() {
    return std::visit([](auto& s) -> ScenarioInfo& { return s.info; }, v_);
  }
  [[nodiscard]] const std::string& name() const { return info().name; }
  /// The `model` name (M::name).
  [[nodiscard]] std::string_view model() const {
    return std::visit([](const auto& s) { return std::decay_t<decltype(s)>::Model::name; }, v_);
  }
  [[nodiscard]] int position_dim() const {
    return std::visit([](const auto& s) { return std::decay_t<decltype(s)>::Model::position_dim; }, v_);
  }
  [[nodiscard]] const collision::World& world() const {
    return *std::visit([](const auto& s) { return s.world.get(); }, v_);
  }

 private:
  Variant v_;
};

/// The scenario format's `type` of an obstacle: sphere, box, polygon or heightmap.
[[nodiscard]] const char* obstacle_kind(const collision::Obstacle& obstacle);

/// A library ProblemError as the scenario file names it: settings fields
/// live under `planner.` (e.g. `planner.grid_resolution: ...`), the others
/// (start, goal, bounds) at the top level.
[[nodiscard]] std::string scenario_message(const ProblemError& e);

/// The `model` names of models::ShippedModels, in the format's order.
[[nodiscard]] std::span<const std::string_view> model_names();

/// Call f(std::type_identity<M>{}) for the shipped model M named `name` and
/// return true, or return false when no shipped model has that name.
template <class F>
bool with_model(std::string_view name, F&& f) {
  return [&]<DynamicsModel... M>(models::ModelList<M...>) {
    return ((M::name == name ? (f(std::type_identity<M>{}), true) : false) || ...);
  }(models::ShippedModels{});
}

/// Build the world of `s` from s.info (obstacle errors name `obstacles[i].<field>`),
/// validate the problem against it (sbmpc::validate) and wrap it. This is how
/// parse_scenario() finishes, and how a program makes a Scenario of its own.
/// \throws ScenarioError naming the field.
template <DynamicsModel M>
[[nodiscard]] Scenario make_scenario(TypedScenario<M> s) {
  constexpr int P = M::position_dim;
  std::shared_ptr<collision::World> world;
  try {
    world = std::make_shared<collision::World>(P, s.info.vehicle_radius);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(std::string("vehicle.radius: ") + e.what());
  }
  for (std::size_t i = 0; i < s.info.obstacles.size(); ++i) {
    try {
      (void)world->add(s.info.obstacles[i]);
    } catch (const std::invalid_argument& e) {  // "<field>: <reason>" of the obstacle
      throw ScenarioError("obstacles[" + std::to_string(i) + "]." + e.what());
    }
  }
  s.settings = resolve_grid(s.model, s.settings);
  s.loop.hidden.resize(s.info.obstacles.size(), false);
  s.loop.velocity.resize(s.info.obstacles.size(), Vec<P>::Zero());
  try {
    validate_problem(s.model, s.problem, *world, s.settings);
  } catch (const ProblemError& e) {
    std::string what = scenario_message(e);
    if (e.field() == "start.state" && !world->point_free(s.model.position(s.problem.start))) {
      // Name the (first) obstacle that holds the start (a world of its own for
      // those whose bounds hold it: linear in the number of obstacles).
      const Vec<P> p = s.model.position(s.problem.start);
      const Eigen::Vector3d q(p[0], p[1], P == 3 ? p[P - 1] : 0.0);
      for (std::size_t i = 0; i < s.info.obstacles.size(); ++i) {
        if (!world->bounds(i).contains(q)) continue;
        collision::World single(P, s.info.vehicle_radius);
        (void)single.add(s.info.obstacles[i]);
        if (!single.point_free(s.model.position(s.problem.start))) {
          what = "start.state: start position is inside obstacles[" + std::to_string(i) + "] (" +
                 obstacle_kind(s.info.obstacles[i]) + ")";
          break;
        }
      }
    }
    throw ScenarioError(what);
  }
  s.world = std::move(world);
  return Scenario(std::move(s));
}

/// Parse and validate a scenario document. A missing `name` stays empty.
/// Every object of the format is checked for unknown members: each one is
/// appended to `*warnings` (when given) with the nearest known name, or with
/// options.strict is an error. Warnings are appended as they are found, so a
/// document rejected for another reason still reports those found before.
/// \throws ScenarioError naming the offending field.
[[nodiscard]] Scenario parse_scenario(std::string_view json, const ParseOptions& options = {},
                                      std::vector<ParseWarning>* warnings = nullptr);

/// Read and parse a scenario file; a missing `name` becomes the file stem.
/// \throws ScenarioError (also when the file cannot be read).
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& path, const ParseOptions& options = {},
                                     std::vector<ParseWarning>* warnings = nullptr);

/// Serialize a scenario from its typed values: the bounds always, `planner`
/// with the fields that differ from the model's default_settings(), and
/// `model_parameters` with the parameters that differ from the model's
/// defaults; parse_scenario() of the text gives back equal values.
[[nodiscard]] std::string scenario_to_json(const Scenario& scenario);

/// Write scenario_to_json() to `path` atomically (temp file + rename).
/// \throws std::runtime_error on I/O failure (naming the path).
void write_scenario(const Scenario& scenario, const std::filesystem::path& path);

/// Text of an Integrator as in the file format (`euler`, `rk4`).
[[nodiscard]] std::optional<Integrator> parse_integrator(std::string_view text);

}  // namespace sbmpc::io
