#pragma once
/// \file
/// A simulated closed loop (the dissertation's Algorithm 1 around a plant):
/// the controller's command is applied to the *plant* -- a model, possibly
/// another one than the planner's, drifting in the water current -- one
/// integration step at a time; after each step the run checks the plant
/// against the true obstacles (hidden and moving ones at their true
/// position), the state bounds and the goal, and reveals hidden obstacles
/// within the sensing range. What `sbmpc run` executes (docs/scenario-format.md, section 7).
#include <sbmpc/collision/distance.hpp>
#include <sbmpc/control/receding_horizon.hpp>

#include <optional>
#include <string_view>
#include <utility>
#include <vector>

namespace sbmpc::control {

/// One obstacle of a closed-loop scenario: its pose at t = 0, velocity, and
/// whether it is hidden until sensed.
template <int P>
struct LoopObstacle {
  collision::Obstacle shape;
  Vec<P> velocity = Vec<P>::Zero();
  bool hidden = false;
};

/// The world of a run: the truth the plant meets.
template <int P>
struct LoopWorld {
  std::vector<LoopObstacle<P>> obstacles;
  double vehicle_radius = 0.0;
  Current<P> current{};
  std::optional<double> sensing_range;  ///< absent: nothing is hidden
  double max_time = 120.0;              ///< simulated seconds before `timeout`
};

enum class RunStatus : std::uint8_t { goal_reached, collision, state_bounds, timeout, stuck };

[[nodiscard]] constexpr std::string_view to_string(RunStatus s) {
  switch (s) {
    case RunStatus::goal_reached: return "goal_reached";
    case RunStatus::collision: return "collision";
    case RunStatus::state_bounds: return "state_bounds";
    case RunStatus::timeout: return "timeout";
    case RunStatus::stuck: return "stuck";
  }
  return "unknown";
}

/// A finished run: what was applied, what the plant did, what the planner did.
template <int S, int I, int P>
struct Run {
  RunStatus status = RunStatus::timeout;
  std::vector<ControlSegment<I>> controls;      ///< applied, back to back from t = 0
  std::vector<TrajectoryPoint<S>> trajectory;   ///< the plant's state at every integration step
  std::vector<StepReport<P>> replans;           ///< one per controller step
  double path_length = 0.0;
  /// Least distance between the vehicle sphere and any obstacle over the
  /// trajectory's states (negative: penetration), infinity without obstacles.
  double min_clearance = infinity;
  /// Hidden obstacles revealed to the planner: (index in LoopWorld::obstacles, time).
  std::vector<std::pair<std::size_t, double>> revealed;
};

/// Distance from point p to obstacle o (0 inside; vertical clearance for a heightmap).
template <int P>
[[nodiscard]] double distance_to(const collision::Obstacle& o, const Vec<P>& p) {
  using namespace collision;
  using namespace collision::distance;
  return std::visit(
      [&](const auto& ob) -> double {
        using T = std::decay_t<decltype(ob)>;
        if constexpr (std::is_same_v<T, Sphere>) {
          return std::max(0.0, (p - ob.center.template head<P>()).norm() - ob.radius);
        } else if constexpr (std::is_same_v<T, Box>) {
          const double c = std::cos(ob.yaw), s = std::sin(ob.yaw);
          Vec<P> q = p - ob.center.template head<P>();
          const double x = c * q[0] + s * q[1], y = -s * q[0] + c * q[1];
          q[0] = x;
          q[1] = y;
          return std::sqrt(point_aabb_dist2<P>(q, Vec<P>(0.5 * ob.size.template head<P>())));
        } else if constexpr (std::is_same_v<T, Polygon>) {
          const Eigen::Vector2d q = p.template head<2>();
          const auto n = static_cast<std::uint32_t>(ob.vertices.size());
          double d2 = point_in_polygon(ob.vertices.data(), n, q) ? 0.0 : infinity;
          for (std::uint32_t i = 0; i < n; ++i)
            d2 = std::min(d2, point_segment_dist2<2>(q, ob.vertices[i], ob.vertices[(i + 1) % n]));
          double dz = 0.0;
          if constexpr (P == 3) dz = std::max({0.0, ob.z_min - p[2], p[2] - ob.z_max});
          return std::sqrt(d2 + dz * dz);
        } else {
          if constexpr (P == 3) {
            const double h = ob.height(p[0], p[1]);
            return std::isfinite(h) ? std::max(0.0, p[2] - h) : infinity;
          }
          return infinity;
        }
      },
      o);
}

/// Run the closed loop: `controller` (planning with its own model) against
/// `plant` (same state and input layout) in `world`, from `start`.
/// The goal and the bounds are the controller's problem's.
template <PositionSliceModel PlanM, PositionSliceModel PlantM>
  requires(PlanM::state_dim == PlantM::state_dim && PlanM::input_dim == PlantM::input_dim &&
           PlanM::position_dim == PlantM::position_dim)
[[nodiscard]] Run<PlanM::state_dim, PlanM::input_dim, PlanM::position_dim> run_closed_loop(
    RecedingHorizon<PlanM>& controller, const PlantM& plant, const Problem<PlanM>& problem,
    const Settings<PlanM::state_dim>& settings, const LoopWorld<PlanM::position_dim>& world) {
  constexpr int P = PlanM::position_dim;
  using State = Vec<PlanM::state_dim>;
  Run<PlanM::state_dim, PlanM::input_dim, P> run;
  const InCurrent<PlantM> truth_plant{plant, world.current};
  // The truth: every obstacle where it really is, and a sensor per hidden one.
  KnownWorld<P> truth(world.vehicle_radius);
  std::vector<KnownWorld<P>> sensors;
  std::vector<KnownObstacle<P>> known;
  std::vector<std::size_t> sensor_of(world.obstacles.size(), static_cast<std::size_t>(-1));
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const auto& o = world.obstacles[i];
    const KnownObstacle<P> k{i, o.shape, o.velocity, 0.0};
    truth.add(k);
    if (o.hidden && world.sensing_range) {
      sensor_of[i] = sensors.size();
      sensors.emplace_back(*world.sensing_range);
      sensors.back().add(k);
    } else {
      known.push_back(k);
    }
  }
  std::vector<bool> revealed(world.obstacles.size(), false);
  auto sense = [&](const Vec<P>& p, double t) {
    for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
      if (sensor_of[i] == static_cast<std::size_t>(-1) || revealed[i]) continue;
      if (!sensors[sensor_of[i]].point_free(p, t)) {
        revealed[i] = true;
        run.revealed.emplace_back(i, t);
        known.push_back({i, world.obstacles[i].shape, world.obstacles[i].velocity, 0.0});
      }
    }
  };
  auto clearance = [&](const Vec<P>& p, double t) {
    for (const auto& o : world.obstacles) {
      const Vec<P> q = p - o.velocity * t;  // the obstacle's frame at t = 0
      run.min_clearance = std::min(run.min_clearance, distance_to<P>(o.shape, q) - world.vehicle_radius);
    }
  };

  const double dt = settings.integration_step;
  State x = problem.start;
  long long k = 0;  // integration steps so far: t = k * dt
  run.trajectory.push_back({0.0, x});
  clearance(truth_plant.position(x), 0.0);
  sense(truth_plant.position(x), 0.0);
  auto in_goal = [&](const State& s) { return problem.goal.contains(truth_plant.position(s)); };
  if (!truth.point_free(truth_plant.position(x), 0.0)) run.status = RunStatus::collision;
  else if (in_goal(x)) run.status = RunStatus::goal_reached;
  else {
    for (;;) {
      const double t = static_cast<double>(k) * dt;
      if (t >= world.max_time) {
        run.status = RunStatus::timeout;
        break;
      }
      auto cmd = controller.step(x, t, known);
      run.replans.push_back(cmd.report);
      if (cmd.stuck) {
        run.status = RunStatus::stuck;
        break;
      }
      const int n = steps_in(cmd.duration, dt);
      const long long k_begin = k;
      std::optional<RunStatus> end;
      int done = 0;
      for (int i = 1; i <= n && !end; ++i) {
        const State xn = integrate_step(truth_plant, settings.integrator, x, cmd.input, dt);
        const double t0 = static_cast<double>(k) * dt, t1 = static_cast<double>(k + 1) * dt;
        ++k;
        ++done;
        run.trajectory.push_back({t1, xn});
        const Vec<P> p0 = truth_plant.position(x), p1 = truth_plant.position(xn);
        run.path_length += (p1 - p0).norm();
        x = xn;
        clearance(p1, t1);
        bool guard = true;
        if constexpr (GuardedModel<PlantM>) guard = plant.valid(xn);
        if (!truth.segment_free(p0, p1, t0, t1)) end = RunStatus::collision;
        else if (!problem.state_bounds.contains(xn) || !guard) end = RunStatus::state_bounds;
        else if (in_goal(xn)) end = RunStatus::goal_reached;
        sense(p1, t1);
      }
      run.controls.push_back({static_cast<double>(k_begin) * dt, done * dt, cmd.input});
      if (end) {
        run.status = *end;
        break;
      }
    }
  }
  return run;
}

}  // namespace sbmpc::control
