#pragma once
// The replay floor of a plan: the exact model integration steps and collision
// queries one plan asks for, timed on their own. A plan through
// ReplayRecorder's RecordingModel and RecordingWorld records every derivative
// call (with its state and input) and every point, segment and path query.
// Each batch of records is replayed alone when a buffer fills (the rest at
// finish()), three times, and the fastest pass counts; so plans of any size
// (the cliffs: ~10^8 steps) fit in a few MB, and timer noise stays out. What a
// plan takes beyond its floor is the planner's own work (search, grid, heap,
// edges, bounds and cost per step). The replayed calls run faster alone than
// inside the search (warm caches, trained branches), so the floor is a lower
// bound and the planner's share an upper one.
//
// Replay: a derivative call is one Euler step x + dt f(x, u) (the planner's
// integration step; an RK4 step is four such calls), followed by the model's
// guard valid() where it has one; queries go to the same World. For a model
// with a lane derivative (sbmpc::LaneDerivativeModel: the search integrates four
// samples in lockstep in AVX2 registers where the CPU has AVX2, else two) the
// calls are replayed four (Lanes<4>, in an AVX2 function) or two at a time, as
// the search takes them, with the lane guard. (RecordingModel's derivative() hides M's lane one, so
// the recorded plan takes one rollout at a time: the same plan, bit for bit,
// and every step recorded.)
#include <benchmark/benchmark.h>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

namespace sbmpc_bench {

template <sbmpc::DynamicsModel M>
class ReplayRecorder {
 public:
  static constexpr int D = M::position_dim;
  using State = sbmpc::StateOf<M>;
  using Input = sbmpc::InputOf<M>;
  using Position = sbmpc::Vec<D>;

  /// The model as the planner sees it: M, recording each derivative call.
  struct RecordingModel : M {
    ReplayRecorder* recorder = nullptr;
    [[nodiscard]] State derivative(const State& x, const Input& u) const {
      recorder->calls_.emplace_back(x, u);
      if (recorder->calls_.size() == batch) recorder->replay_model();
      return M::derivative(x, u);
    }
  };
  /// The world as the planner sees it, recording each query.
  struct RecordingWorld {
    ReplayRecorder* recorder = nullptr;
    [[nodiscard]] bool point_free(const Position& p) const {
      recorder->record_query(p, p);
      return recorder->world_->point_free(p);
    }
    [[nodiscard]] bool segment_free(const Position& a, const Position& b) const {
      recorder->record_query(a, b);
      return recorder->world_->segment_free(a, b);
    }
    [[nodiscard]] bool path_free(std::span<const Position> points) const {
      recorder->path_points_.insert(recorder->path_points_.end(), points.begin(), points.end());
      recorder->path_ends_.push_back(recorder->path_points_.size());
      const bool free = recorder->world_->path_free(points);
      if (recorder->path_ends_.size() == batch) recorder->replay_queries();
      return free;
    }
  };

  ReplayRecorder(const M& model, const sbmpc::collision::World& world, double integration_step)
      : model_(model), world_(&world), dt_(integration_step), recording_model_{model, this}, recording_world_{this} {
    calls_.reserve(batch);
    queries_.reserve(batch);
    path_ends_.reserve(batch);
  }
  ReplayRecorder(const ReplayRecorder&) = delete;
  ReplayRecorder& operator=(const ReplayRecorder&) = delete;

  [[nodiscard]] const RecordingModel& model() const { return recording_model_; }
  [[nodiscard]] const RecordingWorld& world() const { return recording_world_; }

  /// The problem for a planner over RecordingModel (the same fields).
  [[nodiscard]] static sbmpc::Problem<RecordingModel> problem(const sbmpc::Problem<M>& p) {
    sbmpc::Problem<RecordingModel> out;
    out.start = p.start;
    out.goal = p.goal;
    out.state_bounds = p.state_bounds;
    out.input_bounds = p.input_bounds;
    out.start_time = p.start_time;
    out.input_change = p.input_change;
    out.start_input = p.start_input;
    return out;
  }

  /// Replays what is still buffered; afterwards model_s() and collision_s() are the plan's.
  void finish() {
    replay_model();
    replay_queries();
  }
  [[nodiscard]] double model_s() const { return model_s_; }
  [[nodiscard]] double collision_s() const { return collision_s_; }
  [[nodiscard]] std::size_t model_calls() const { return model_calls_; }
  [[nodiscard]] std::size_t queries() const { return query_count_; }

 private:
  using Clock = std::chrono::steady_clock;
  static constexpr std::size_t batch = std::size_t{1} << 16;
  /// Each batch is replayed this many times and the fastest counts (timer and scheduling noise out).
  static constexpr int replays = 3;

  void record_query(const Position& a, const Position& b) {
    queries_.emplace_back(a, b);
    if (queries_.size() == batch) replay_queries();
  }
  void replay_model() {
    double best = 0.0;
    for (int r = 0; r < replays; ++r) {
      const auto t0 = Clock::now();
      std::size_t i = 0;
      if constexpr (sbmpc::LaneDerivativeModel<M>) {
#ifdef SBMPC_LANES_AVX2
        if (sbmpc::cpu_has_avx2()) i = replay_wide_lanes();
#endif
        i = replay_lanes<2>(i);
      }
      for (; i < calls_.size(); ++i) {
        const auto& [x, u] = calls_[i];
        const State y = sbmpc::integrate_step(model_, sbmpc::Integrator::euler, x, u, dt_);
        benchmark::DoNotOptimize(y);
        if constexpr (sbmpc::GuardedModel<M>) {
          const bool ok = model_.valid(y);
          benchmark::DoNotOptimize(ok);
        }
      }
      const double t = std::chrono::duration<double>(Clock::now() - t0).count();
      best = r == 0 ? t : std::min(best, t);
    }
    model_s_ += best;
    model_calls_ += calls_.size();
    calls_.clear();
  }
  /// Replays calls_[i..] W at a time (the last fewer than W left); returns the first left.
  template <int W>
  [[gnu::always_inline]] std::size_t replay_lanes(std::size_t i) {
    using L = sbmpc::Lanes<W>;
    for (; i + W <= calls_.size(); i += W) {
      std::array<L, M::state_dim> x;
      std::array<L, M::input_dim> u;
      for (int j = 0; j < M::state_dim; ++j) {
        double v[W];
        for (int l = 0; l < W; ++l) v[l] = calls_[i + static_cast<std::size_t>(l)].first[j];
        x[static_cast<std::size_t>(j)] = L::load(v);
      }
      for (int j = 0; j < M::input_dim; ++j) {
        double v[W];
        for (int l = 0; l < W; ++l) v[l] = calls_[i + static_cast<std::size_t>(l)].second[j];
        u[static_cast<std::size_t>(j)] = L::load(v);
      }
      const auto d = model_.derivative(x, u);
      std::array<L, M::state_dim> y;
      for (std::size_t j = 0; j < x.size(); ++j) {
        y[j] = x[j] + dt_ * d[j];
        benchmark::DoNotOptimize(y[j]);
      }
      if constexpr (sbmpc::GuardedModel<M>) {  // the lane guard, as the search applies it
        const unsigned ok = model_.valid(y).bits();
        benchmark::DoNotOptimize(ok);
      }
    }
    return i;
  }
#ifdef SBMPC_LANES_AVX2
  /// replay_lanes<4>(0) compiled for AVX2, the model's lane code inlined (as Sbmpo::rollout_wide_lanes()).
  [[gnu::target("avx2"), gnu::flatten]] std::size_t replay_wide_lanes() { return replay_lanes<4>(0); }
#endif
  void replay_queries() {
    double best = 0.0;
    for (int r = 0; r < replays; ++r) {
      std::size_t free_count = 0;
      const auto t0 = Clock::now();
      for (const auto& [a, b] : queries_) free_count += world_->segment_free(a, b);
      for (std::size_t q = 0, begin = 0; q < path_ends_.size(); begin = path_ends_[q++])
        free_count += world_->path_free(std::span<const Position>(path_points_.data() + begin, path_ends_[q] - begin));
      benchmark::DoNotOptimize(free_count);
      const double t = std::chrono::duration<double>(Clock::now() - t0).count();
      best = r == 0 ? t : std::min(best, t);
    }
    collision_s_ += best;
    query_count_ += queries_.size() + path_ends_.size();
    queries_.clear();
    path_points_.clear();
    path_ends_.clear();
  }

  M model_;
  const sbmpc::collision::World* world_;
  double dt_;
  RecordingModel recording_model_;
  RecordingWorld recording_world_;
  std::vector<std::pair<State, Input>> calls_;
  std::vector<std::pair<Position, Position>> queries_;  ///< point (a == b) and segment queries
  std::vector<Position> path_points_;                   ///< path_free queries, one after another
  std::vector<std::size_t> path_ends_;                  ///< where each path_free query ends in path_points_
  double model_s_ = 0.0, collision_s_ = 0.0;
  std::size_t model_calls_ = 0, query_count_ = 0;
};

/// What replay_floor() measured of one plan: its replayed model and collision
/// times, the calls they replayed, and the plan's expansions.
struct Floor {
  double model_s = 0.0;
  double collision_s = 0.0;
  std::size_t model_calls = 0;
  std::size_t queries = 0;
  std::size_t expansions = 0;
};
/// Plans `problem` once through a ReplayRecorder and returns its Floor.
template <sbmpc::DynamicsModel M>
[[nodiscard]] Floor replay_floor(const M& model, const sbmpc::collision::World& world,
                                 const sbmpc::Settings<M::state_dim>& settings, const sbmpc::Problem<M>& problem) {
  using Recorder = ReplayRecorder<M>;
  Recorder recorder(model, world, settings.integration_step);
  sbmpc::Sbmpo<typename Recorder::RecordingModel, typename Recorder::RecordingWorld> planner(recorder.model(),
                                                                                             recorder.world(), settings);
  const auto plan = planner.plan(Recorder::problem(problem));
  benchmark::DoNotOptimize(plan.cost);
  recorder.finish();
  return {recorder.model_s(), recorder.collision_s(), recorder.model_calls(), recorder.queries(), plan.expansions};
}

}  // namespace sbmpc_bench
