// Open-loop replay of a control sequence through a scenario's model, with
// constraint checking (sbmpc simulate), and one-shot planning.
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/io/run.hpp>

#include <string>

namespace sbmpc::io {

namespace {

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
Result simulate_typed(const TypedScenario<M>& sc, const ControlSequence& cs) {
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
  const M& model = sc.model;
  const collision::World& world = *sc.world;
  const auto segments = to_segments<I>(cs.controls);
  const auto trajectory = simulate(model, cs.integrator, cs.integration_step, sc.problem.start, segments);
  const Bounds<S>& state_bounds = sc.problem.state_bounds;
  const Bounds<I>& input_bounds = sc.problem.input_bounds;
  const Goal<M::position_dim>& goal = sc.problem.goal;

  SimulationReport report;
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  std::size_t last_ok = none;  // index of the last admissible trajectory point
  auto violate = [&](double t, ViolationKind kind) { report.violation = Violation{t, kind}; };
  if (!world.point_free(model.position(trajectory[0].state))) {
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
      if (!world.segment_free(model.position(trajectory[k - 1].state), model.position(x))) {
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
      report.goal_reached = goal.contains(model.position(trajectory[i].state));
  }

  Plan<S, I> plan;
  plan.status = PlanStatus::success;  // replaced by `simulated` below
  plan.controls = segments;
  plan.trajectory = trajectory;
  for (std::size_t i = 1; i < trajectory.size(); ++i)
    plan.path_length += (model.position(trajectory[i].state) - model.position(trajectory[i - 1].state)).norm();
  plan.cost = plan.path_length;
  Result r = make_result(sc.info.name, std::string(M::name), plan, cs.integrator, cs.integration_step);
  r.status = ResultStatus::simulated;
  r.simulation = report;
  return r;
}

}  // namespace

Result plan_scenario(const Scenario& scenario) {
  ScenarioPlanner planner;
  return planner.plan(scenario);
}

Result simulate_scenario(const Scenario& scenario, const ControlSequence& controls) {
  return scenario.visit([&](const auto& s) { return simulate_typed(s, controls); });
}

}  // namespace sbmpc::io
