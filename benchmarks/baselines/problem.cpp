#include "baselines/problem.hpp"

#include <sbmpc/core/core.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <numeric>
#include <stdexcept>
#include <variant>

#include "../../examples/common.hpp"

namespace sbmpc::baselines {

Problem2D make_problem(const io::Scenario& scenario, int horizon) {
  if (scenario.model() != Model::name)
    throw std::invalid_argument(scenario.name() + ": model must be kinematic2d, not " + std::string(scenario.model()));
  const auto& s = scenario.as<Model>();
  if (s.settings.integrator != Integrator::euler) throw std::invalid_argument(s.info.name + ": integrator must be euler");
  Problem2D p;
  p.name = s.info.name;
  p.start = s.problem.start;
  p.goal = s.problem.goal.position;
  p.goal_radius = s.problem.goal.radius;
  p.state_bounds = s.problem.state_bounds;
  p.input_bounds = s.problem.input_bounds;
  for (std::size_t i = 0; i < s.info.obstacles.size(); ++i) {
    const auto* c = std::get_if<collision::Sphere>(&s.info.obstacles[i]);
    if (!c) throw std::invalid_argument(s.info.name + ": obstacles[" + std::to_string(i) + "] is not a sphere");
    p.circles.push_back({c->center.head<2>(), c->radius + s.info.vehicle_radius});
  }
  p.world = s.world.get();
  p.integration_step = s.settings.integration_step;
  p.control_period = s.settings.control_period;
  p.horizon = horizon;
  return p;
}

OwnedProblem::OwnedProblem(const Vec<3>& start, const Vec<2>& goal, std::vector<Circle> circles, int horizon) {
  const Model model;
  p.name = "problem";
  p.start = start;
  p.goal = goal;
  p.goal_radius = 0.5;
  p.state_bounds = model.default_state_bounds();
  p.input_bounds = model.default_input_bounds();
  p.circles = std::move(circles);
  for (const auto& c : p.circles) world.add(collision::Sphere{Eigen::Vector3d(c.center.x(), c.center.y(), 0.0), c.radius});
  p.world = &world;
  p.horizon = horizon;
}

Run judge(const Problem2D& p, const std::vector<AppliedControl>& controls, Run r) {
  const Model model;
  r.success = false;
  r.controls.clear();
  r.path.assign(1, p.start);
  r.distance = 0.0;
  const double dt = p.integration_step;
  Vec<3> x = p.start;
  auto inside_goal = [&](const Vec<3>& s) { return (s.head<2>() - p.goal).norm() <= p.goal_radius; };
  if (!p.state_bounds.contains(x)) return r.outcome = "out_of_bounds", r;
  if (!p.world->point_free(Eigen::Vector2d(x.head<2>()))) return r.outcome = "collision", r;
  if (inside_goal(x)) return r.success = true, r.outcome = "success", r;
  for (const auto& c : controls) {
    if (!p.input_bounds.contains(c.input)) return r.outcome = "input_bounds", r;
    const int n = steps_in(c.duration, dt);
    AppliedControl applied{c.input, 0.0};
    for (int k = 0; k < n; ++k) {
      const Vec<3> next = integrate_step<Integrator::euler>(model, x, c.input, dt);
      applied.duration = (k + 1) * dt;
      r.path.push_back(next);
      r.distance += (next.head<2>() - x.head<2>()).norm();
      if (!p.state_bounds.contains(next)) return r.controls.push_back(applied), r.outcome = "out_of_bounds", r;
      if (!p.world->segment_free(Eigen::Vector2d(x.head<2>()), Eigen::Vector2d(next.head<2>())))
        return r.controls.push_back(applied), r.outcome = "collision", r;
      x = next;
      if (inside_goal(x)) {
        r.controls.push_back(applied);
        r.success = true;
        r.outcome = "success";
        return r;
      }
    }
    r.controls.push_back(applied);
  }
  r.outcome = controls.empty() ? "no_solution" : "not_reached";
  return r;
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

SbmpcRun SbmpcRunner::run(const io::Scenario& scenario) {
  const Problem2D p = make_problem(scenario, 0);
  const auto& s = scenario.as<Model>();
  model_ = s.model;
  settings_ = s.settings;
  settings_.time_limit = 0.0;  // bounded by max_expansions; CPU time is measured here
  if (planner_)
    planner_->bind(model_, *s.world, settings_);
  else
    planner_.emplace(model_, *s.world, settings_);
  auto& planner = *planner_;
  const auto& pr = s.problem;
  const double t0 = cpu_seconds();
  const auto plan = planner.plan(pr);
  const double t = cpu_seconds() - t0;
  Run timing;
  timing.first_update_s = timing.total_s = t;
  timing.updates = 1;
  std::vector<AppliedControl> controls;
  for (const auto& c : plan.controls) controls.push_back({c.input, c.duration});
  SbmpcRun out;
  if (plan.status != PlanStatus::success) {
    out.run = judge(p, {}, timing);
    out.run.outcome = std::string(to_string(plan.status));  // no_path / limit_reached
    return out;
  }
  out.run = judge(p, controls, timing);
  out.horizon = static_cast<int>(plan.controls.size());
  return out;
}

SbmpcRun run_sbmpc(const io::Scenario& scenario) { return SbmpcRunner().run(scenario); }

// The examples' statistics (examples/common.hpp), shared rather than repeated.
double median(std::vector<double> v) { return examples::median(std::move(v)); }

double mean(const std::vector<double>& v) { return examples::mean(v); }

}  // namespace sbmpc::baselines
