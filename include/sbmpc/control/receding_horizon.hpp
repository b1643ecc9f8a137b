#pragma once
/// \file
/// SBMPC as a controller: the receding-horizon loop of the dissertation's
/// Algorithm 1 (plan, apply the first control, measure, update the graph,
/// replan) with the replanning cases of section 5.2 (unknown and moving
/// obstacles, disturbances, model mismatch).
///
/// The core is step(): given the measured state, the time and the obstacles
/// known now, it returns the control to apply until the next call. It embeds
/// in any vehicle loop (a ROS node, a simulator); sbmpc::control::run_closed_loop
/// is one such loop.
///
/// How the search is reused from step to step:
///  - **No disturbance** (the measured state is, within `reroot_tolerance`,
///    the exact state of the node the first control of the last plan leads
///    to): Sbmpo::reroot() makes that node the start and keeps its subtree
///    (states, edges, times; costs recomputed from the new root), newly known
///    obstacles are applied with Sbmpo::on_obstacles_added() (only nodes whose
///    edges reach the obstacle's region, swept over the graph's time span for
///    a moving one, are re-derived) and replan() repairs. The plan still
///    replays bit for bit from the node's state.
///  - **Disturbance** (the measured state is new): the graph's states were
///    integrated from states the vehicle is not in, so no edge of it is
///    exact any more; the controller plans afresh from the measured state in
///    the same workspace (no allocation once warm).
///  - **Over budget or no plan**: the still-valid tail of the previous plan
///    is applied (its next control, re-checked from the measured state
///    against the known obstacles); else the sampled input whose one-period
///    rollout stays valid and ends nearest the goal; else the step reports
///    stuck.
///
/// Disturbance handling (measured on loop-2d, see examples/10_closed_loop_current):
///  - `estimate_current`: the drift between the predicted and the measured
///    position over the last control, divided by its duration, corrects a
///    uniform current estimate that the planning model (InCurrent<M>) uses.
///    Exact after one step for a uniform current, since the current enters
///    the position rate additively (models/in_current.hpp).
///  - `clearance`: planning adds this margin to the vehicle radius; when the
///    measured start lies inside the margin, that step plans with the bare
///    radius instead of being rejected.
///  - `replan_period`: apply only this much of each plan's first control
///    before replanning (shorter than the control period).
#include <sbmpc/control/known_world.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/core/sbmpo.hpp>
#include <sbmpc/models/in_current.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <unordered_set>
#include <vector>

namespace sbmpc::control {

/// How one step was decided.
enum class StepMode : std::uint8_t {
  fresh,     ///< a new search from the measured state
  reroot,    ///< the previous search re-rooted at the reached node and repaired
  fallback,  ///< no plan in time: the previous plan's tail or a safe sampled input
  stuck,     ///< nothing safe to apply
};

[[nodiscard]] constexpr std::string_view to_string(StepMode m) {
  switch (m) {
    case StepMode::fresh: return "fresh";
    case StepMode::reroot: return "reroot";
    case StepMode::fallback: return "fallback";
    case StepMode::stuck: return "stuck";
  }
  return "unknown";
}

/// Tuning of the controller (see the file comment). Defaults are the robust loop.
struct ControllerOptions {
  bool reuse = true;             ///< reroot the previous search when the state is exact
  double reroot_tolerance = 0.0; ///< max |measured - node state| (per coordinate) still treated as exact
  bool estimate_current = true;  ///< estimate a uniform current from the drift and plan with it
  double current_gain = 1.0;     ///< fraction of the measured drift correction applied per step
  double clearance = 0.0;        ///< margin added to the vehicle radius while planning [m]
  bool bare_radius_fallback = true;  ///< a start inside the margin plans with the bare radius (else: rejected)
  bool predict_motion = true;    ///< false: moving obstacles planned as a snapshot at the step's time
  double replan_period = 0.0;    ///< > 0: apply at most this long before replanning [s]
  double replan_budget = 0.25;   ///< wall-clock limit per planner call [s] (Settings::time_limit); <= 0: none
  std::size_t replan_expansions = 200000;  ///< expansion limit per planner call (deterministic)
  /// When a fresh search exhausts its graph (no_path), search again with this
  /// many samples per expansion (0: no retry); the dissertation's remedy for
  /// Fig. 4.3's failure (a larger B), applied only when needed.
  int retry_branching = 40;
  bool measure_fresh = false;    ///< on reroot steps, also run a fresh search and report its work
  /// Delta-u sampling (Problem::input_change, sec. 5.2 / Fig. 5.3b): one bound
  /// per input (empty: the problem's own input_change, by default plain input
  /// sampling). Each search starts from the input the controller applied last
  /// (Problem::start_input), and reroot() requires the reached node's input to
  /// be that one, so successive commands of planned steps change by at most the
  /// bound (fallback commands are not bounded).
  std::vector<double> input_change;
};

/// What one step did (the run file's `replans` entry).
template <int P>
struct StepReport {
  double t = 0.0;
  StepMode mode = StepMode::fresh;
  PlanStatus status = PlanStatus::no_path;  ///< of the planner call (fallback/stuck: the failed call's)
  bool planned = false;            ///< the planner was called
  double planning_time_s = 0.0;    ///< wall clock of reroot + world update + search
  std::size_t expansions = 0;
  std::size_t reused_nodes = 0;    ///< nodes kept by reroot (0 for a fresh search)
  std::size_t rederived_nodes = 0; ///< nodes whose edges were re-derived for new obstacles
  std::size_t known_obstacles = 0;
  bool bare_radius = false;        ///< planned without the clearance (start inside the margin)
  bool over_budget = false;        ///< the planner hit replan_budget / replan_expansions
  bool retried = false;            ///< the graph ran dry and the step searched again with retry_branching
  Vec<P> current_estimate = Vec<P>::Zero();
  double cost = 0.0;               ///< of the plan used (success only)
  std::vector<Vec<P>> horizon;     ///< the plan's positions at its control boundaries (success only)
  // measure_fresh: the same step searched from scratch
  std::optional<std::size_t> fresh_expansions;
  std::optional<double> fresh_time_s;
  std::optional<double> fresh_cost;
};

/// The receding-horizon SBMPC controller for model M (see the file comment).
template <PositionSliceModel M>
class RecedingHorizon {
 public:
  static constexpr int S = M::state_dim;
  static constexpr int I = M::input_dim;
  static constexpr int P = M::position_dim;
  using State = Vec<S>;
  using Input = Vec<I>;
  using PlanningModel = InCurrent<M>;
  using Checker = KnownWorld<P>;
  using Planner = Sbmpo<PlanningModel, Checker>;
  using PlanType = Plan<S, I>;

  /// The control to apply from the step's time for `duration` seconds.
  struct Command {
    Input input = Input::Zero();
    double duration = 0.0;
    bool stuck = false;  ///< nothing safe: input and duration are meaningless
    StepReport<P> report;
  };

  /// \param problem goal and bounds (its start is replaced by each measured state).
  /// \param vehicle_radius the vehicle's radius [m]; options.clearance is added while planning.
  /// \throws ProblemError on invalid settings.
  RecedingHorizon(const M& model, const Problem<M>& problem, const Settings<S>& settings, double vehicle_radius,
                  ControllerOptions options = {})
      : state_(std::make_unique<Shared>(model, problem, settings, vehicle_radius, options)) {}

  [[nodiscard]] const ControllerOptions& options() const { return state_->options; }
  /// The plan being followed (controls relative to plan_start()); empty before the first success.
  [[nodiscard]] const PlanType& plan() const { return state_->plan; }
  [[nodiscard]] double plan_start() const { return state_->plan_start; }
  [[nodiscard]] const Vec<P>& current_estimate() const { return state_->model.current.velocity; }
  /// The planner (e.g. for check_invariants() in tests).
  [[nodiscard]] const Planner& planner() const { return state_->planner; }

  /// One control decision at time `t` from the measured state `x`, knowing
  /// the obstacles `known` (all obstacles known now, each with a stable id;
  /// obstacles missing from the list are forgotten). A moved obstacle is
  /// reported with a new id (or with its velocity, once).
  /// \throws std::invalid_argument for an obstacle the World rejects.
  [[nodiscard]] Command step(const State& x, double t, std::span<const KnownObstacle<P>> known) {
    Shared& s = *state_;
    Command cmd;
    StepReport<P>& rep = cmd.report;
    rep.t = t;

    // 1. Disturbance estimate from the last prediction (same time, same model).
    const bool exact = s.predicted && within(x, *s.predicted, s.options.reroot_tolerance);
    if (s.predicted && !exact && s.options.estimate_current && s.last_duration > 0.0) {
      const Vec<P> drift = s.model.position(x) - s.model.position(*s.predicted);
      s.model.current.velocity += s.options.current_gain * drift / s.last_duration;
    }
    rep.current_estimate = s.model.current.velocity;

    // 2. Knowledge: forget what is gone, add what is new (remember regions for the repair).
    bool removed = false;
    added_.clear();
    seen_.clear();
    for (const auto& o : known) seen_.insert(o.id);
    for (auto it = s.ids.begin(); it != s.ids.end();) {
      if (seen_.count(*it)) {
        ++it;
        continue;
      }
      s.world.remove(*it);
      s.bare.remove(*it);
      it = s.ids.erase(it);
      removed = true;
    }
    for (const auto& o : known) {
      if (s.ids.count(o.id)) continue;
      s.world.add(o);
      s.bare.add(o);
      s.ids.insert(o.id);
      added_.push_back(o.id);
    }
    rep.known_obstacles = s.ids.size();
    const bool snapshot = !s.options.predict_motion;
    if (snapshot) {
      s.world.freeze_at(t);
      s.bare.freeze_at(t);
    }

    // 3. Plan: reroot + repair when the state is exact, else a fresh search.
    Settings<S> settings = s.settings;
    settings.time_limit = s.options.replan_budget;
    settings.max_expansions = s.options.replan_expansions;
    std::optional<PlanType> result;
    if (s.has_last_input) s.problem.start_input = s.last_input;
    const auto t0 = std::chrono::steady_clock::now();
    const bool movers_moved = snapshot && s.any_moving;
    if (s.options.reuse && exact && !removed && !movers_moved && s.has_graph && !s.graph_bare) {
      const std::size_t kept = s.planner.reroot(
          *s.predicted_node, s.predicted_time, s.has_last_input ? std::optional<Input>(s.last_input) : std::nullopt);
      if (kept > 0) {
        rep.mode = StepMode::reroot;
        rep.reused_nodes = kept;
        const double horizon = s.planner.latest_node_time();
        for (const std::size_t id : added_) rep.rederived_nodes += s.planner.on_obstacles_added(s.world.region(id, s.predicted_time, horizon));
        result = s.planner.replan();
      }
    }
    if (!result) {
      rep.mode = StepMode::fresh;
      result = fresh_plan(x, t, settings, rep);
      if (result && result->status == PlanStatus::no_path && s.options.retry_branching > settings.branching) {
        Settings<S> dense = settings;
        dense.branching = s.options.retry_branching;
        if (settings.time_limit > 0.0)  // the two searches share the step's budget
          dense.time_limit = std::max(1e-6, settings.time_limit - std::chrono::duration<double>(
                                                                     std::chrono::steady_clock::now() - t0).count());
        const std::size_t first = result->expansions;
        result = fresh_plan(x, t, dense, rep);
        if (result) result->expansions += first;
        rep.retried = true;
        s.has_graph = false;  // the dense graph is not the one reroot() continues
      }
    }
    rep.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const std::size_t id : added_) s.any_moving = s.any_moving || s.world.moving(id);
    if (result) {
      rep.planned = true;
      rep.status = result->status;
      rep.expansions = result->expansions;
      rep.over_budget = result->status == PlanStatus::limit_reached;
    }
    if (rep.mode == StepMode::reroot && s.options.measure_fresh) measure_fresh(x, t, settings, rep);

    // 4. The command: the new plan's first control, else the fallback.
    if (result && result->status == PlanStatus::success && !result->controls.empty()) {
      s.plan = std::move(*result);
      s.plan_start = t;
      rep.cost = s.plan.cost;
      rep.horizon.reserve(s.plan.node_states.size());
      for (const State& n : s.plan.node_states) rep.horizon.push_back(s.model.position(n));
      const auto& first = s.plan.controls.front();
      cmd.input = first.input;
      cmd.duration = clip(first.duration);
      remember(x, t, cmd, cmd.duration == first.duration ? &s.plan.node_states[1] : nullptr,
               t + first.duration);
      s.last_input = cmd.input;
      s.has_last_input = true;
      return cmd;
    }
    rep.mode = StepMode::fallback;
    if (fallback(x, t, cmd)) {
      s.last_input = cmd.input;
      s.has_last_input = true;
      return cmd;
    }
    rep.mode = StepMode::stuck;
    cmd.stuck = true;
    s.predicted.reset();
    return cmd;
  }

 private:
  struct Shared {
    Shared(const M& m, const Problem<M>& p, const Settings<S>& st, double radius, ControllerOptions o)
        : model{m, {}},
          problem{p.start, p.goal, p.state_bounds, p.input_bounds, p.start_time, p.input_change, p.start_input},
          settings(resolve_grid(m, st)),
          options(o),
          world(radius + o.clearance),
          bare(radius),
          planner(model, world, settings),
          bare_planner(model, bare, settings),
          fresh_planner(model, world, settings) {
      // The fallback's candidates: the search's B Halton inputs, the corners and the centre of the sampled box.
      inputs.resize(static_cast<std::size_t>(settings.branching));
      const Bounds<I> box = sampling_bounds(model, problem.input_bounds);
      HaltonSampler<I>{}.generate(box, inputs);
      for (unsigned corner = 0; corner < (1u << I); ++corner) {
        Input u;
        for (int i = 0; i < I; ++i) u[i] = (corner >> i) & 1u ? box.max[i] : box.min[i];
        inputs.push_back(u);
      }
      inputs.push_back(0.5 * (box.min + box.max));
      if (!o.input_change.empty()) {
        if (o.input_change.size() != static_cast<std::size_t>(I))
          throw ProblemError("input_change", "needs " + std::to_string(I) + " entries, got " +
                                                 std::to_string(o.input_change.size()));
        for (int i = 0; i < I; ++i) problem.input_change[i] = o.input_change[static_cast<std::size_t>(i)];
      }
    }
    PlanningModel model;
    Problem<PlanningModel> problem;
    Settings<S> settings;
    ControllerOptions options;
    Checker world;  ///< with the clearance
    Checker bare;   ///< the bare vehicle radius
    Planner planner;
    Planner bare_planner;
    Planner fresh_planner;  ///< measure_fresh only
    std::vector<Input> inputs;  ///< the planner's B Halton inputs, for the fallback
    std::unordered_set<std::size_t> ids;
    bool any_moving = false;
    bool has_graph = false;
    bool graph_bare = false;
    PlanType plan;
    double plan_start = 0.0;
    std::optional<State> predicted;       ///< the planning model's prediction of the next measured state
    std::optional<State> predicted_node;  ///< the plan node it reaches (full first control only)
    double predicted_time = 0.0;
    double last_duration = 0.0;
    bool has_last_input = false;
    Input last_input = Input::Zero();  ///< the last command's input (delta-u: the next search's start_input)
  };

  static bool within(const State& a, const State& b, double tol) {
    for (int i = 0; i < S; ++i)
      if (!(std::abs(a[i] - b[i]) <= tol)) return false;
    return true;
  }

  [[nodiscard]] double clip(double duration) const {
    const double rp = state_->options.replan_period;
    if (!(rp > 0.0) || rp >= duration) return duration;
    const double dt = state_->settings.integration_step;
    return std::max(1, steps_in(rp, dt)) * dt;
  }

  /// Fresh search from x at t; with a clearance, a start inside the margin plans with the bare radius.
  std::optional<PlanType> fresh_plan(const State& x, double t, const Settings<S>& settings, StepReport<P>& rep) {
    Shared& s = *state_;
    s.problem.start = x;
    s.problem.start_time = t;
    s.has_graph = false;
    const bool padded = s.options.clearance > 0.0 && s.options.bare_radius_fallback;
    for (Planner* p : {&s.planner, &s.bare_planner}) {
      if (p == &s.bare_planner && !padded) break;
      try {
        p->bind(s.model, p == &s.planner ? s.world : s.bare, settings);
        PlanType out = p->plan(s.problem);
        s.has_graph = p == &s.planner;
        s.graph_bare = p == &s.bare_planner;
        rep.bare_radius = p == &s.bare_planner;
        return out;
      } catch (const ProblemError& e) {
        // Only a start inside the margin moves on to the bare radius; any other rejection ends the attempt.
        if (std::string_view(e.field()) != "start.state" || !padded || p != &s.planner) return std::nullopt;
      }
    }
    return std::nullopt;
  }

  void measure_fresh(const State& x, double t, const Settings<S>& settings, StepReport<P>& rep) {
    Shared& s = *state_;
    Problem<PlanningModel> p = s.problem;
    p.start = x;
    p.start_time = t;
    try {
      s.fresh_planner.bind(s.model, s.world, settings);
      const auto t0 = std::chrono::steady_clock::now();
      const PlanType out = s.fresh_planner.plan(p);
      rep.fresh_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rep.fresh_expansions = out.expansions;
      if (out.status == PlanStatus::success) rep.fresh_cost = out.cost;
    } catch (const ProblemError&) {
    }
  }

  /// Remember the prediction of the next measurement (planning model, current estimate included).
  void remember(const State& x, double t, const Command& cmd, const State* node, double node_time) {
    Shared& s = *state_;
    State xp = x;
    const int n = steps_in(cmd.duration, s.settings.integration_step);
    for (int i = 0; i < n; ++i)
      xp = integrate_step(s.model, s.settings.integrator, xp, cmd.input, s.settings.integration_step);
    s.predicted = xp;
    s.last_duration = cmd.duration;
    if (node) {
      s.predicted_node = *node;
      s.predicted_time = node_time;
    } else {
      s.predicted_node.reset();
      s.has_graph = false;
    }
    (void)t;
  }

  /// Roll `u` from x at t for `duration` through the planning model, checking
  /// bounds, guard and the known obstacles (bare radius); the end state or nullopt.
  std::optional<State> safe_rollout(const State& x, double t, const Input& u, double duration) const {
    const Shared& s = *state_;
    const double dt = s.settings.integration_step;
    const int n = steps_in(duration, dt);
    State xc = x;
    for (int k = 1; k <= n; ++k) {
      const State xn = integrate_step(s.model, s.settings.integrator, xc, u, dt);
      if (!s.problem.state_bounds.contains(xn)) return std::nullopt;
      if constexpr (GuardedModel<PlanningModel>) {
        if (!s.model.valid(xn)) return std::nullopt;
      }
      if (!s.bare.segment_free(s.model.position(xc), s.model.position(xn), t + (k - 1) * dt, t + k * dt))
        return std::nullopt;
      xc = xn;
    }
    return xc;
  }

  bool fallback(const State& x, double t, Command& cmd) {
    Shared& s = *state_;
    const double period = s.settings.control_period;
    // The previous plan's control in force at t, for the rest of its segment.
    for (const auto& c : s.plan.controls) {
      const double begin = s.plan_start + c.t, end = begin + c.duration;
      if (!(t >= begin - 1e-9 && t < end - 1e-9)) continue;
      const double dt = s.settings.integration_step;
      const double rest = std::max(1, steps_in(end - t, dt)) * dt;
      if (safe_rollout(x, t, c.input, rest)) {
        cmd.input = c.input;
        cmd.duration = clip(rest);
        remember(x, t, cmd, nullptr, 0.0);
        return true;
      }
      break;
    }
    // Else the candidate input that stays valid for one period (else half, else a quarter of
    // it) and ends nearest the goal; the shorter the safe horizon, the sooner the next replan.
    const double dt = s.settings.integration_step;
    for (const double fraction : {1.0, 0.5, 0.25}) {
      const double horizon = std::max(1, steps_in(fraction * period, dt)) * dt;
      double best = infinity;
      for (const Input& u : s.inputs) {
        const auto end = safe_rollout(x, t, u, horizon);
        if (!end) continue;
        const double d = (s.model.position(*end) - s.problem.goal.position).norm();
        if (d < best) {
          best = d;
          cmd.input = u;
        }
      }
      if (!std::isfinite(best)) continue;
      cmd.duration = clip(horizon);
      remember(x, t, cmd, nullptr, 0.0);
      return true;
    }
    return false;
  }

  std::unique_ptr<Shared> state_;
  std::vector<std::size_t> added_;
  std::unordered_set<std::size_t> seen_;
};

}  // namespace sbmpc::control
