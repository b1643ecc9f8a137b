// The model registry and the dispatch of a scenario's model name to the
// templated planner / simulator. Adding a model: include its header and add
// one `compiled<Model>(...)` row to `build_registry()`.
#include <array>
#include <cmath>
#include <exception>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/core/sbmpo.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/models/kinematic2d.hpp>
#include <sbmpc/models/kinematic3d.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>
#include <stdexcept>
#include <string>

namespace sbmpc::io {

namespace {

/// The position of a run-time state as the model's fixed-size position.
template <DynamicsModel M>
PositionOf<M> position_of(const M& model, const Vec<M::state_dim>& x) {
  return model.position(x);
}

/// The model's validity guard (GuardedModel), true for unguarded models.
template <DynamicsModel M>
bool guard_ok(const M& model, const Vec<M::state_dim>& x) {
  if constexpr (GuardedModel<M>) {
    return model.valid(x);
  } else {
    (void)model;
    (void)x;
    return true;
  }
}

template <DynamicsModel M>
Result plan_with(const Scenario& sc) {
  constexpr int S = M::state_dim;
  constexpr int I = M::input_dim;
  constexpr int P = M::position_dim;
  for (int i = 0; i < I; ++i) {
    for (const bool lower : {true, false}) {
      if (std::isfinite(lower ? sc.input_bounds.min[i] : sc.input_bounds.max[i])) continue;
      std::string msg = lower ? "input_bounds.min[" : "input_bounds.max[";
      msg += std::to_string(i);
      msg += "]: must be finite for planning (inputs are sampled from the box)";
      throw ScenarioError(msg);
    }
  }
  const M model{};
  const collision::World world = sc.make_world();
  const Settings<S> settings = to_settings<S>(sc.settings);
  using Planner = Sbmpo<M, collision::World>;
  typename Planner::Problem problem;
  problem.start = to_vec<S>(sc.start);
  problem.goal.position = to_vec<P>(sc.goal_position);
  problem.goal.radius = sc.goal_radius;
  problem.state_bounds = to_bounds<S>(sc.state_bounds);
  problem.input_bounds = to_bounds<I>(sc.input_bounds);
  Plan<S, I> plan;
  try {
    Planner planner(model, world, settings);
    plan = planner.plan(problem);
  } catch (const std::invalid_argument& e) {  // the planner's own configuration checks
    throw ScenarioError(std::string("planner: ") + e.what());
  }
  return make_result(sc.name, sc.model, plan, settings.integrator, settings.integration_step);
}

template <DynamicsModel M>
Result simulate_with(const Scenario& sc, const ControlSequence& cs) {
  constexpr int S = M::state_dim;
  constexpr int I = M::input_dim;
  for (std::size_t i = 0; i < cs.controls.size(); ++i) {
    if (cs.controls[i].input.size() != I) {
      std::string msg = "controls[";
      msg += std::to_string(i);
      msg += "].input: expected ";
      msg += std::to_string(I);
      msg += " numbers";
      throw ScenarioError(msg);
    }
  }
  const M model{};
  const collision::World world = sc.make_world();
  const auto segments = to_segments<I>(cs.controls);
  const auto trajectory = simulate(model, cs.integrator, cs.integration_step, to_vec<S>(sc.start), segments);
  const Bounds<S> state_bounds = to_bounds<S>(sc.state_bounds);
  const Bounds<I> input_bounds = to_bounds<I>(sc.input_bounds);
  const Goal<M::position_dim> goal{to_vec<M::position_dim>(sc.goal_position), sc.goal_radius};

  SimulationReport report;
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  std::size_t last_ok = none;  // index of the last admissible trajectory point
  auto violate = [&](double t, ViolationKind kind) { report.violation = Violation{t, kind}; };
  if (!world.point_free(position_of(model, trajectory[0].state))) {
    violate(trajectory[0].t, ViolationKind::obstacle);
  } else if (!state_bounds.contains(trajectory[0].state) || !guard_ok(model, trajectory[0].state)) {
    violate(trajectory[0].t, ViolationKind::state_bounds);
  } else {
    last_ok = 0;
  }
  std::size_t k = 0;
  for (std::size_t c = 0; c < segments.size() && !report.violation; ++c) {
    if (!input_bounds.contains(segments[c].input)) {
      violate(segments[c].t, ViolationKind::input_bounds);
      break;
    }
    const int n = steps_in(segments[c].duration, cs.integration_step);
    for (int i = 0; i < n; ++i) {
      ++k;
      const auto& x = trajectory[k].state;
      if (!x.allFinite()) {
        violate(trajectory[k].t, ViolationKind::state_bounds);
        break;
      }
      if (!world.segment_free(position_of(model, trajectory[k - 1].state), position_of(model, x))) {
        violate(trajectory[k].t, ViolationKind::obstacle);
        break;
      }
      if (!state_bounds.contains(x) || !guard_ok(model, x)) {
        violate(trajectory[k].t, ViolationKind::state_bounds);
        break;
      }
      last_ok = k;
    }
  }
  if (last_ok != none) {
    for (std::size_t i = 0; i <= last_ok && !report.goal_reached; ++i)
      report.goal_reached = goal.contains(position_of(model, trajectory[i].state));
  }

  Plan<S, I> plan;
  plan.status = PlanStatus::success;  // replaced by `simulated` below
  plan.controls = segments;
  plan.trajectory = trajectory;
  for (std::size_t i = 1; i < trajectory.size(); ++i)
    plan.path_length += (position_of(model, trajectory[i].state) - position_of(model, trajectory[i - 1].state)).norm();
  plan.cost = plan.path_length;
  Result r = make_result(sc.name, sc.model, plan, cs.integrator, cs.integration_step);
  r.status = ResultStatus::simulated;
  r.simulation = report;
  return r;
}

/// The dissertation's planner settings for a model (Tables 4.2 / 4.7).
struct PlannerDefaults {
  int branching;
  double grid;  ///< one number, mapped per coordinate by the model
  double integration_step;
  double control_period;
  double g_weight;
  double h_weight;
};

struct RegistryEntry {
  ModelInfo info;
  Result (*plan)(const Scenario&);
  Result (*simulate)(const Scenario&, const ControlSequence&);
};

template <DynamicsModel M>
Eigen::VectorXd grid_for(double r) {
  return default_grid_resolution(M{}, r);
}

/// A registry row from the model type: dimensions, position index (probed),
/// default bounds and grid mapping come from M itself.
template <DynamicsModel M>
RegistryEntry compiled(std::string_view name, const PlannerDefaults& d) {
  const M model{};
  RegistryEntry e;
  ModelInfo& m = e.info;
  m.name = name;
  m.state_dim = M::state_dim;
  m.input_dim = M::input_dim;
  m.position_dim = M::position_dim;
  Vec<M::state_dim> probe;
  for (int i = 0; i < M::state_dim; ++i) probe[i] = i;
  const auto pos = model.position(probe);
  m.position_index = static_cast<int>(pos[0]);
  for (int i = 0; i < M::position_dim; ++i)
    if (pos[i] != m.position_index + i)
      throw std::logic_error("sbmpc::io: model '" + std::string(name) + "': position is not a state slice");
  const auto sb = model.default_state_bounds();
  const auto ib = model.default_input_bounds();
  m.default_state_bounds = {sb.min, sb.max};
  m.default_input_bounds = {ib.min, ib.max};
  m.grid_resolution_for = &grid_for<M>;
  PlannerValues& p = m.default_planner;
  p.branching = d.branching;
  p.grid_resolution = grid_for<M>(d.grid);
  p.integrator = Integrator::euler;
  p.integration_step = d.integration_step;
  p.control_period = d.control_period;
  p.g_weight = d.g_weight;
  p.h_weight = d.h_weight;
  p.max_expansions = 200000;
  p.time_limit = 10.0;
  e.plan = &plan_with<M>;
  e.simulate = &simulate_with<M>;
  return e;
}

/// The models of this build: one row per model.
std::vector<RegistryEntry> build_registry() {
  // Table 4.2 (2-D runs): B = 10, grid 0.1, T = 0.1 s, control period 1 s, f = 0.8 g + h.
  constexpr PlannerDefaults table_4_2{10, 0.1, 0.1, 1.0, 0.8, 1.0};
  // Sec. 4.2 (3-D kinematic runs): B = 25, grid 0.1, T = 0.1 s, period 1 s; the text gives no
  // weights, so Table 4.2's f = 0.8 g + h (100 % on sec. 4.2.4 vs 25x the expansions with
  // g + h, see docs/kinematic3d.md).
  constexpr PlannerDefaults kinematic_3d{25, 0.1, 0.1, 1.0, 0.8, 1.0};
  // Table 4.7 (NPS AUV II): B = 20, grid 0.5, T = 0.5 s, period 10 s, f = g + 1.2 h.
  constexpr PlannerDefaults table_4_7{20, 0.5, 0.5, 10.0, 1.0, 1.2};
  return {
      compiled<models::Kinematic2D>("kinematic2d", table_4_2),
      compiled<models::Kinematic3D>("kinematic3d", kinematic_3d),
      compiled<models::NpsAuv2Decoupled>("nps_auv2_decoupled", table_4_7),
      compiled<models::NpsAuv2Full>("nps_auv2_full", table_4_7),
  };
}

const std::vector<RegistryEntry>& registry() {
  static const std::vector<RegistryEntry> r = build_registry();
  return r;
}

std::vector<ModelInfo> registry_infos() {
  std::vector<ModelInfo> out;
  for (const RegistryEntry& e : registry()) out.push_back(e.info);
  return out;
}

const RegistryEntry& dispatch(const Scenario& sc) {
  for (const RegistryEntry& e : registry())
    if (e.info.name == sc.model) return e;
  throw ScenarioError("model: model '" + sc.model + "' is not available in this build");
}

}  // namespace

std::span<const ModelInfo> model_registry() {
  static const std::vector<ModelInfo> infos = registry_infos();
  return infos;
}

const ModelInfo* find_model(std::string_view name) {
  for (const ModelInfo& m : model_registry())
    if (m.name == name) return &m;
  return nullptr;
}

bool model_available(std::string_view model) { return find_model(model) != nullptr; }

Result plan_scenario(const Scenario& scenario) { return dispatch(scenario).plan(scenario); }

Result simulate_scenario(const Scenario& scenario, const ControlSequence& controls) {
  return dispatch(scenario).simulate(scenario, controls);
}

}  // namespace sbmpc::io
