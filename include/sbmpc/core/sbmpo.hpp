#pragma once
/// \file
/// Sampling Based Model Predictive Optimization (SBMPO), Algorithms 2 and 3
/// of the dissertation: an LPA*-style search over the graph made by
/// integrating Halton input samples through a model, with an implicit state
/// grid keeping one node per cell.
///
/// Design (how plans stay executable):
///  - Every node holds the exact continuous state reached by integrating its
///    best predecessor's state with the edge's input; states are never
///    snapped to cell centres. An edge stores a 17-bit tag of the exact end
///    state it reaches, not the state: when a node takes an edge's state, the
///    edge is re-integrated from its source (the same steps, bit for bit; the
///    expansion that made the edge hands its end states over directly). The
///    model must therefore not change while the planner keeps a graph.
///  - Invariant: every stored edge was integrated from the *current* state of
///    its source node, and a node's state is the end state of its best
///    incoming edge. Following best predecessors from the goal therefore
///    yields a control sequence whose open-loop replay reproduces the nodes'
///    states bit for bit.
///  - Before a node is expanded, a cheaper edge into its cell replaces its
///    state (Fig. 3.7). Once expanded, its out-edges start from its state, so
///    only incoming edges that reach exactly that state take part in rhs
///    (eq. 3.6: usable(), asked when an edge is used, not stored); the others
///    are kept dormant (Settings::keep_dormant_edges: a planner that only plans
///    does not store those dormant from the start). (With a model whose states are
///    path-independent, e.g. a lattice, every edge is exact and the search is
///    plain LPA*.) An expanded node changes state only when its best incoming
///    edge disappears (world change, or its source's own state changed): then
///    its out-edges are removed (UpdateVertex on each old successor, which may
///    cascade), its dormant in-edges wake up, g is reset to infinity and it
///    is queued for expansion from its new state.
///  - The goal region is one virtual node. The goal test runs at every
///    integration step; an edge that enters the region ends there, so the
///    last control of a plan may be shorter than control_period (a whole
///    number of integration steps).
///  - Edges leaving the state bounds, failing the model's guard, or whose
///    swept segment between two consecutive integration states is not
///    collision-free are dropped (Alg. 3). A PathCollisionChecker answers for
///    a chunk of an edge's segments at once (one broad-phase query per chunk).
///  - Changes of the world (obstacles added or removed) are applied with
///    on_world_changed(): edges near the change are re-derived and LPA*
///    UpdateVertex repairs g/rhs; replan() then continues the search.
///  - With a timed checker (TimedCollisionChecker: moving obstacles) every
///    node also holds the time of its exact path, start_time plus the
///    durations of the edges to it; each integration step is checked over
///    its time span, and an in-edge is usable at an expanded node only when
///    it reaches the node's state at the node's time.
///  - Refinement (completeness, Settings::max_refinements): when the open
///    list runs dry before the goal is reached, the B samples become 2B with
///    the next points of the same Halton sequence. Every expanded node gets
///    out-edges for the new samples only (integrated from its current state,
///    so the invariant above holds) and LPA* continues on the same graph; a
///    search that reaches the goal without refining is unchanged bit for bit.
///    Settings::stall_expansions (off by default) also refines a search that
///    stopped coming closer to the goal, with its open list not yet empty.
///  - Receding horizon (Algorithm 1): reroot() makes the node the vehicle
///    reached the new start, keeping the subtree of the search below it
///    (its states, edges and costs stay exact, so plans still replay bit for
///    bit); nodes only reachable through other branches are dropped, nodes
///    that kept-expanded nodes lead to are re-derived from those edges.
///  - Delta-u sampling (Problem::input_change finite, sec. 5.2 / Fig. 5.3b):
///    the B samples are input *changes* on those coordinates; every node also holds the input of its best
///    in-edge (the start: Problem::start_input; beside the node pool, in node_u_, which
///    a plain search leaves empty) and an edge from node v applies
///    u = clamp(u_v + delta_s, sampling box) for its whole duration (re-derived
///    from its sample and its source's input), so out-edges depend on the node's input as
///    well as its state: an expanded node's usable in-edges must reach its
///    state *and* arrive with its input (same_arrival), a replacement changes
///    both, and reroot() keeps them. The grid still keeps one node per state
///    cell (the input is not gridded). With input_change infinite everywhere
///    (the default) every edge applies its sample: the plain search, bit for bit.
/// The workspace (node and edge pools, heap, grid) is owned by the planner
/// and reused by the next plan(): no allocation per expansion once warm.
/// One planner per thread; models and checkers may be shared between planners.
#include <sbmpc/base/collision.hpp>
#include <sbmpc/base/lanes.hpp>
#include <sbmpc/base/prefetch.hpp>
#include <sbmpc/base/problem.hpp>
#include <sbmpc/core/cost.hpp>
#include <sbmpc/core/indexed_heap.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/core/pool.hpp>
#include <sbmpc/core/state_grid.hpp>
#include <sbmpc/core/validate.hpp>
#include <sbmpc/sampling/halton.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <optional>
#include <set>
#include <span>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sbmpc {

/// The SBMPO planner.
/// \tparam M model (DynamicsModel), \tparam Checker CollisionChecker for M's positions,
/// \tparam Cost CostModel, \tparam H Heuristic admissible for Cost.
template <DynamicsModel M, class Checker, class Cost = DistanceCost, class H = DistanceHeuristic>
  requires CollisionChecker<Checker, M::position_dim> && CostModel<Cost, M> && Heuristic<H, M>
class Sbmpo {
 public:
  static constexpr int S = M::state_dim;
  static constexpr int I = M::input_dim;
  static constexpr int P = M::position_dim;
  using State = Vec<S>;
  using Input = Vec<I>;
  using Position = Vec<P>;
  using PlanType = Plan<S, I>;
  using Region = Eigen::AlignedBox<double, P>;

  using Problem = sbmpc::Problem<M>;
  /// True when the checker answers at given times (moving obstacles).
  static constexpr bool timed = TimedCollisionChecker<Checker, P>;
  /// True when an edge's swept segments are checked with one path_free() call
  /// (PathCollisionChecker, not timed) rather than one segment_free() per step.
  static constexpr bool by_path = !timed && PathCollisionChecker<Checker, P>;
  /// True when an expansion integrates `lane_width` samples at once in lockstep
  /// (rollout_lanes(); with forward Euler, checked at run time): a model with a
  /// lane derivative (and a lane guard if it has a guard), no discrete step, path
  /// queries, the distance cost.
  static constexpr bool lane_rollouts = LaneDerivativeModel<M> && (!GuardedModel<M> || LaneGuardedModel<M>) &&
                                        !DiscreteStepModel<M> && by_path && std::same_as<Cost, DistanceCost>;
  static constexpr int lane_width = 2;
#ifdef SBMPC_LANES_AVX2
  /// Samples of a wide group: rollout_wide_lanes(), one AVX register per coordinate
  /// (on a CPU with AVX2: wide_lanes()).
  static constexpr int wide_lane_width = 4;
#else
  static constexpr int wide_lane_width = lane_width;
#endif

  /// \param model and \param checker are referenced, not copied: keep them alive.
  /// \param settings an empty grid_resolution takes the model's grid (default_settings(model)).
  /// \throws ProblemError on invalid settings.
  Sbmpo(const M& model, const Checker& checker, const Settings<S>& settings, Cost cost = {}, H heuristic = {})
      : cost_(cost), heuristic_(heuristic) {
    bind(model, checker, settings);
  }
  /// Planner with the model's own tuning (default_settings(model), Tables 4.2 / 4.7).
  Sbmpo(const M& model, const Checker& checker) : Sbmpo(model, checker, default_settings(model)) {}

  /// Settings in use, grid resolved.
  [[nodiscard]] const Settings<S>& settings() const { return settings_; }

  /// Point the planner at another model instance, world and settings, keeping
  /// its workspace (pools, heap, grid): a batch or a closed loop reuses one
  /// planner per thread across scenarios. The graph is discarded: call plan() next.
  /// \throws ProblemError on invalid settings.
  void bind(const M& model, const Checker& checker, const Settings<S>& settings) {
    Settings<S> resolved = resolve_grid(model, settings);
    validate(resolved);
    model_ = &model;
    checker_ = &checker;
    settings_ = std::move(resolved);
    grid_.set_resolution(*settings_.grid_resolution);
    nodes_.clear();
    node_u_.clear();
    edges_.clear();
  }
  /// Use another world (same model and settings); the graph is discarded: call plan() next.
  void bind(const Checker& checker) { bind(*model_, checker, settings_); }

  /// Plan from scratch (reusing the workspace's memory).
  /// \throws ProblemError when the problem is invalid (see sbmpc::validate).
  [[nodiscard]] PlanType plan(const Problem& problem) {
    const auto t0 = std::chrono::steady_clock::now();  // time_limit covers validation and set-up too
    validate(*model_, problem, *checker_, settings_);
    reset(problem);
    return replan(t0);
  }

  /// Obstacles changed inside `region` (inflated by the vehicle radius): re-derive the
  /// out-edges of every expanded node within `reach` of the region (all nodes when
  /// reach is infinite), drop edges that are now blocked, add those that are now free,
  /// and repair g/rhs with UpdateVertex. Call replan() afterwards.
  /// Without the dormant edges (Settings::keep_dormant_edges false) the graph cannot be
  /// repaired: it is discarded, and replan() plans afresh.
  void on_world_changed(const Region& region, double reach = infinity) {
    if (nodes_.empty()) return;
    if (!settings_.keep_dormant_edges) {
      restart();
      return;
    }
    const auto count = static_cast<std::uint32_t>(nodes_.size());
    for (std::uint32_t v = first_real; v < count; ++v) {
      Node& n = nodes_[v];
      if (!n.expanded) continue;
      if (std::isfinite(reach) && region.exteriorDistance(model_->position(n.x)) > reach) continue;
      rederive_edges(v);
    }
    drain_pending();
  }

  /// Receding-horizon reuse (Algorithm 1, section 5.2): the vehicle has
  /// executed the first control of the last plan exactly and sits at the
  /// node whose exact state is `x` (and, with a timed checker, whose time is
  /// `t`). That node becomes the start; its subtree in the best-predecessor
  /// tree is kept with its edges, states and times (path costs recomputed
  /// from the new root, so g stays exact), nodes reached only through other
  /// branches are dropped, and nodes that kept expanded nodes have edges to
  /// are kept unexpanded and take the best of those edges' states. Call
  /// on_obstacles_added() / on_world_changed() for what was sensed meanwhile, then replan().
  /// \return the number of nodes kept (>= 1), or 0 when no node holds exactly
  /// `x` at `t` (a disturbed state: plan() afresh from it). With delta-u
  /// sampling the new start's input is the node's (the input of the edge that
  /// reached it); pass `u`, the input the vehicle applied last, to also require
  /// that it is exactly the node's on the delta-u coordinates (0 otherwise).
  /// Always 0 without the dormant edges (Settings::keep_dormant_edges false).
  [[nodiscard]] std::size_t reroot(const State& x, double t, const std::optional<Input>& u = std::nullopt) {
    if (nodes_.empty() || !settings_.keep_dormant_edges) return 0;
    const std::uint32_t r = find_cell(grid_.cell_of(x));
    if (r == StateGrid<S>::npos || !(nodes_[r].x == x)) return 0;
    if (timed && nodes_[r].t != t) return 0;
    if (delta_u_ && u && !same_input(node_u_[r], *u)) return 0;
    // Membership: 1 = in r's subtree (its best chain passes r), 2 = not, 3 = target of a kept edge.
    auto& mark = mark_;
    mark.assign(nodes_.size(), 0);
    mark[r] = 1;
    auto& chain = scratch_;
    for (std::uint32_t v = first_real; v < nodes_.size(); ++v) {
      chain.clear();
      std::uint32_t w = v;
      while (mark[w] == 0) {
        chain.push_back(w);
        const std::uint32_t e = nodes_[w].best_in;
        if (w == start_id || e == npos) break;
        w = edges_[e].from;
      }
      const std::uint8_t m = mark[w] == 1 ? 1 : 2;
      for (const std::uint32_t c : chain) mark[c] = m;
    }
    if (mark[r] != 1 || (r != start_id && mark[start_id] == 1)) return 0;
    for (std::uint32_t v = first_real; v < nodes_.size(); ++v) {
      if (mark[v] != 1 || !nodes_[v].expanded) continue;
      for (std::uint32_t e = nodes_[v].first_out; e != npos; e = edges_[e].next_out)
        if (edges_[e].to != goal_id && mark[edges_[e].to] != 1) mark[edges_[e].to] = 3;
    }
    // New ids: the goal 0, the root 1, then the kept and the touched nodes in order.
    auto& remap = remap_;
    remap.assign(nodes_.size(), npos);
    auto& nodes = spare_nodes_;
    nodes.clear();
    auto& node_u = spare_node_u_;
    node_u.clear();
    Node goal;
    goal.x = x;  // unused: the goal is virtual
    nodes.push_back(goal);
    if (delta_u_) node_u.push_back(Input::Zero());
    remap[goal_id] = goal_id;
    auto take = [&](std::uint32_t v) {
      remap[v] = static_cast<std::uint32_t>(nodes.size());
      Node n;
      n.x = nodes_[v].x;
      n.t = nodes_[v].t;
      n.h = nodes_[v].h;
      n.reach = nodes_[v].reach;
      n.expanded = mark[v] == 1 && nodes_[v].expanded;
      nodes.push_back(n);
      if (delta_u_) node_u.push_back(node_u_[v]);
    };
    take(r);
    for (std::uint32_t v = first_real; v < nodes_.size(); ++v)
      if (v != r && mark[v] != 2) take(v);
    std::size_t kept = 0;
    auto& edges = spare_edges_;
    edges.clear();
    for (std::uint32_t v = first_real; v < nodes_.size(); ++v) {
      if (mark[v] == 1) ++kept;
      if (mark[v] != 1 || !nodes_[v].expanded) continue;
      for (std::uint32_t e = nodes_[v].first_out; e != npos; e = edges_[e].next_out) {
        const Edge& old = edges_[e];
        const auto id = static_cast<std::uint32_t>(edges.size());
        Edge ed = old;
        ed.from = remap[old.from];
        ed.to = remap[old.to];
        Node& target = nodes[ed.to];
        ed.prev_in = npos;
        ed.next_in = target.first_in;
        ed.next_out = nodes[ed.from].first_out;
        edges.push_back(ed);
        if (ed.next_in != npos) edges[ed.next_in].prev_in = id;
        target.first_in = id;
        nodes[ed.from].first_out = id;
        if (mark[old.to] == 1 && nodes_[old.to].best_in == e) target.best_in = id;
      }
    }
    const Input reached_u = node_input(r - first_real);  // the start's input from now on
    nodes_.swap(nodes);
    node_u_.swap(node_u);
    edges_.swap(edges);
    free_edge_ = npos;
    free_edges_ = 0;
    problem_.start = x;
    problem_.start_time = t;
    problem_.start_input = reached_u;
    // Path costs from the new root along the kept tree (parents first: follow the chain up).
    Node& root = nodes_[start_id];
    root.rhs = 0.0;
    root.g = root.expanded ? 0.0 : infinity;
    auto& order = scratch_;
    for (std::uint32_t v = first_real + 1; v < nodes_.size(); ++v) {
      Node& n = nodes_[v];
      if (!n.expanded || n.best_in == npos || std::isfinite(n.g)) continue;
      order.clear();
      for (std::uint32_t w = v; w != start_id && nodes_[w].best_in != npos && !std::isfinite(nodes_[w].g);
           w = edges_[nodes_[w].best_in].from)
        order.push_back(w);
      for (auto it = order.rbegin(); it != order.rend(); ++it) {
        Node& c = nodes_[*it];
        const Edge& ed = edges_[c.best_in];
        c.g = nodes_[ed.from].g + ed.cost;
      }
    }
    for (std::uint32_t v = first_real + 1; v < nodes_.size(); ++v)
      if (!nodes_[v].expanded) nodes_[v].g = infinity;
    grid_.clear();
    for (std::uint32_t v = first_real; v < nodes_.size(); ++v) find_or_insert_cell(grid_.cell_of(nodes_[v].x), v);
    heap_.clear();
    pending_.clear();
    for (std::uint32_t v = 0; v < nodes_.size(); ++v) update_vertex(v);
    return kept;
  }

  /// Latest node time in the graph (start_time without a timed checker's
  /// nodes): the horizon over which moving obstacles affect the graph.
  [[nodiscard]] double latest_node_time() const {
    double t = problem_.start_time;
    for (std::uint32_t v = first_real; v < nodes_.size(); ++v) t = std::max(t, nodes_[v].t);
    return t;
  }

  /// Obstacles were only added, inside `region` (their bounds inflated by the
  /// vehicle radius; for a moving obstacle the box it sweeps over the graph's
  /// time span, see latest_node_time()). Cheaper than on_world_changed():
  /// an addition can only block existing edges, so only expanded nodes whose
  /// out-edges come within `region` are re-derived (each node keeps the
  /// farthest distance its valid edges reach from its position). Call replan() afterwards.
  /// \return the number of nodes re-derived.
  /// \return 0 without the dormant edges (Settings::keep_dormant_edges false): the next replan() plans afresh.
  std::size_t on_obstacles_added(const Region& region) {
    if (nodes_.empty()) return 0;
    if (!settings_.keep_dormant_edges) {
      restart();
      return 0;
    }
    std::size_t count = 0;
    for (std::uint32_t v = first_real; v < nodes_.size(); ++v) {
      const Node& n = nodes_[v];
      if (!n.expanded || n.first_out == npos) continue;
      if (region.exteriorDistance(model_->position(n.x)) > n.reach) continue;
      rederive_edges(v);
      ++count;
    }
    drain_pending();
    return count;
  }

  /// Continue the search on the current graph (after plan() or on_world_changed()).
  [[nodiscard]] PlanType replan() { return replan(std::chrono::steady_clock::now()); }
  /// The same with time_limit counted from `t0` (plan() passes its own start).
  [[nodiscard]] PlanType replan(std::chrono::steady_clock::time_point t0) {
    if (nodes_.empty()) throw std::logic_error("Sbmpo::replan: no graph (call plan() first)");
    PlanType out;
    expansions_ = 0;
    stats_ = {};
    out.status = compute_shortest_path(t0);
    out.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.expansions = expansions_;
    out.nodes = node_count();
    out.refinements = refinements_;
    if (out.status == PlanStatus::success) extract(out);
    return out;
  }

  /// Bytes held by the search graph (node and edge pools, grid, queue; by
  /// capacity): what Settings::max_graph_bytes bounds.
  [[nodiscard]] std::size_t graph_bytes() const {
    return nodes_.capacity() * sizeof(Node) + node_u_.capacity() * sizeof(Input) +
           edges_.capacity() * sizeof(Edge) + grid_.memory_bytes() + heap_.memory_bytes();
  }
  /// Bytes of one node and of one edge in the pools (an edge: 32 whatever the model).
  [[nodiscard]] static constexpr std::size_t node_bytes() { return sizeof(Node); }
  [[nodiscard]] static constexpr std::size_t edge_bytes() { return sizeof(Edge); }

  /// Work counters of the last plan()/replan() call (for benchmarks and tuning).
  struct Stats {
    std::size_t generations = 0;    ///< Generate Neighbors calls (first and repeated expansions)
    std::size_t state_changes = 0;  ///< nodes that took a new state from a new best predecessor
    std::size_t edges_removed = 0;  ///< out-edges dropped because their source's state changed
    std::size_t dormant_woken = 0;  ///< dormant in-edges made usable again when their target was invalidated
    std::size_t end_replays = 0;    ///< edges re-integrated for their end state (an edge stores only a tag of it)
    std::size_t edge_pool_growths = 0;  ///< times the edge pool was full and grew (realloc, unseen by operator new)
    std::size_t dormant_dropped = 0;  ///< edges dormant at once and not stored (Settings::keep_dormant_edges false)
  };
  [[nodiscard]] const Stats& stats() const { return stats_; }

  /// Nodes currently in the graph (for tests and statistics).
  [[nodiscard]] std::size_t node_count() const { return nodes_.empty() ? 0 : nodes_.size() - first_real; }
  /// Edges currently in the graph (for statistics: the edge pool's bytes in use are edge_count() * edge_bytes()).
  [[nodiscard]] std::size_t edge_count() const { return edges_.size() - free_edges_; }
  /// Occupied grid cells; equals node_count() (one node per cell).
  [[nodiscard]] std::size_t cell_count() const { return grid_.size(); }
  /// The node owning the grid cell of state `x` (ids in [0, node_count())), if any.
  [[nodiscard]] std::optional<std::size_t> node_at(const State& x) const {
    const std::uint32_t v = find_cell(grid_.cell_of(x));
    if (v == StateGrid<S>::npos) return std::nullopt;
    return static_cast<std::size_t>(v - first_real);
  }
  /// The exact state held by node `i` (i in [0, node_count())).
  [[nodiscard]] const State& node_state(std::size_t i) const { return nodes_[i + first_real].x; }
  /// The input of node `i`'s best in-edge (the start, and a node without one:
  /// start_input), on which delta-u sampling builds its out-edges.
  [[nodiscard]] Input node_input(std::size_t i) const {
    const auto v = static_cast<std::uint32_t>(i + first_real);
    if (delta_u_) return node_u_[v];
    return v == start_id || nodes_[v].best_in == npos ? problem_.start_input : edge_u(edges_[nodes_[v].best_in]);
  }
  /// The samples used at every expansion (the first `branching` Halton points,
  /// `branching * 2^refinements` after refinements): inputs,
  /// or with delta-u sampling (Problem::input_change) input changes in [-input_change, input_change].
  [[nodiscard]] const std::vector<Input>& samples() const { return samples_; }

  /// True when an expansion integrates its samples four at a time in AVX2 registers
  /// (rollout_wide_lanes(); lane_rollouts with forward Euler), else two at a time:
  /// the same plans bit for bit either way (tests/test_lanes.cpp). On by default
  /// where the CPU has AVX2 (cpu_has_avx2()).
  [[nodiscard]] bool wide_lanes() const { return wide_lanes_; }
  /// Turn wide lanes on (where the CPU has AVX2 and lane_rollouts) or off; returns wide_lanes().
  bool set_wide_lanes(bool on) {
#ifdef SBMPC_LANES_AVX2
    wide_lanes_ = on && lane_rollouts && cpu_has_avx2();
#else
    (void)on;
#endif
    return wide_lanes_;
  }

  /// Debug check of the graph invariants that make plans executable; returns
  /// an empty string when they hold, else the first violation. Recomputed
  /// independently of the search's bookkeeping: (1) a node with a best
  /// in-edge holds exactly that edge's end state (re-integrated); (2) every
  /// out-edge of an expanded node re-integrates from the node's current state
  /// to its stored end-state hash, steps and cost (so it starts from that state); (3) no two nodes share a grid
  /// cell, with cells recomputed from the states as floor(x_i * (1 / r_i)) (the
  /// grid's definition, see StateGrid::cell_of) and counted in a std::set
  /// against the grid's own table; (4) every node's rhs is eq. 3.6 recomputed
  /// over its usable in-edges (an unexpanded node's: all of them), and
  /// an expanded node's in-edges are usable exactly when, re-integrated, they
  /// reach its state (at its time, with its input).
  /// O(nodes * B) re-integrations: tests only.
  [[nodiscard]] std::string check_invariants() const {
    if (nodes_.empty()) return {};
    const Vec<S>& res = *settings_.grid_resolution;
    std::set<std::vector<double>> cells;
    for (std::uint32_t v = first_real; v < nodes_.size(); ++v) {
      const Node& n = nodes_[v];
      const std::string id = "node " + std::to_string(v - first_real);
      if (n.best_in != npos) {
        const Edge& e = edges_[n.best_in];
        if (e.to != v) return id + ": best in-edge does not point to it";
        if (!(replay_end(e) == n.x)) return id + ": state differs from its best in-edge's end state";
        if (timed && edge_t_end(e) != n.t) return id + ": time differs from its best in-edge's arrival time";
        if (delta_u_ && !same_input(edge_u(e), node_u_[v])) return id + ": input differs from its best in-edge's input";
      }
      std::vector<double> cell(static_cast<std::size_t>(S));
      for (int i = 0; i < S; ++i)
        cell[static_cast<std::size_t>(i)] =
            (res[i] > 0.0 && std::isfinite(res[i])) ? std::floor(n.x[i] * (1.0 / res[i])) : 0.0;
      if (!cells.insert(cell).second) return id + ": shares its grid cell with another node";
      if (!n.expanded) continue;
      for (std::uint32_t e = n.first_out; e != npos; e = edges_[e].next_out) {
        const Edge& ed = edges_[e];
        if (ed.from != v) return id + ": out-edge list holds an edge of another node";
        const Rollout r = rollout(n.x, n.t, edge_input(v, edge_sample(ed)));
        if (!r.valid) return id + ": out-edge " + std::to_string(e) + " is no longer valid from the node's state";
        const bool same_target = r.goal ? ed.to == goal_id
                                        : ed.to != goal_id && grid_.cell_of(r.end) == grid_.cell_of(nodes_[ed.to].x);
        if ((!r.goal && end_tag_of(r.end) != edge_end_tag(ed)) || r.steps != edge_steps(ed) || r.cost != ed.cost ||
            !same_target)
          return id + ": out-edge " + std::to_string(e) + " was not integrated from the node's current state";
      }
    }
    if (cells.size() != grid_.size()) return "grid holds " + std::to_string(grid_.size()) + " cells for " +
                                             std::to_string(cells.size()) + " nodes";
    // (4) rhs is eq. 3.6 over the usable in-edges; an unexpanded node uses them all.
    for (std::uint32_t v = 0; v < nodes_.size(); ++v) {
      const Node& n = nodes_[v];
      if (v == start_id || n.stale) continue;
      const std::string id = v == goal_id ? std::string("goal") : "node " + std::to_string(v - first_real);
      double rhs = infinity;
      for (std::uint32_t e = n.first_in; e != npos; e = edges_[e].next_in) {
        const Edge& ed = edges_[e];
        if (nodes_[ed.from].stale) continue;
        bool used = true;  // unexpanded: every in-edge
        if (n.expanded) {
          // What usable() takes (the best in-edge, or a matching end tag confirmed by
          // re-integration) against what re-integration says.
          const bool reaches = same_arrival(replay_end(ed), edge_t_end(ed), edge_u(ed), v);
          used = e == n.best_in || (edge_end_tag(ed) == end_tag_of(n.x) && reaches);
          if (reaches != used)
            return id + ": in-edge " + std::to_string(e) + (reaches ? " reaches its state but its end tag differs"
                                                                    : " is its best but does not reach its state");
        }
        if (used) rhs = std::min(rhs, nodes_[ed.from].g + ed.cost);
      }
      if (rhs != n.rhs) return id + ": rhs differs from eq. 3.6 over its usable in-edges";
    }
    return {};
  }

 private:
  static constexpr std::uint32_t npos = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::uint32_t goal_id = 0;
  static constexpr std::uint32_t start_id = 1;
  static constexpr std::uint32_t first_real = 1;  ///< node 0 is the virtual goal
  /// Pool capacity a new planner reserves (address space: pages are touched as the search fills them).
  static constexpr std::size_t first_nodes = 4096, first_edges = 16384;

  struct Node {
    State x;
    double t = 0.0;  ///< time of x along the node's best path (used by timed checkers)
    double reach = 0.0;  ///< farthest distance of its valid out-edges' positions from its position
    double g = infinity;
    double rhs = infinity;
    double h = 0.0;
    std::uint32_t best_in = npos;    ///< edge defining rhs (eq. 3.6)
    std::uint32_t first_in = npos;   ///< PRED list
    std::uint32_t first_out = npos;  ///< SUCC list
    bool expanded = false;           ///< out-edges generated from the current state
    bool stale = false;              ///< lost its best in-edge while expanded; awaiting invalidation
  };
  /// 32 bytes whatever the model. What an edge does not store is re-derived
  /// from its source, whose state, time and input are the ones it was
  /// integrated from (an expanded node whose state, time or input changes
  /// loses its out-edges): its input edge_u() = edge_input(source, sample),
  /// its end state edge_end() by re-integration, its arrival time
  /// edge_t_end() = source time + steps * integration_step.
  struct Edge {
    std::uint32_t from = npos, to = npos;
    std::uint32_t prev_in = npos, next_in = npos;  ///< PRED list of `to` (doubly linked: unlinked in O(1))
    std::uint32_t next_out = npos;                 ///< SUCC list of `from` (and the free list)
    /// An edge into the goal stops at the step that enters it: code = sample <<
    /// steps_bits_ | steps (validate() bounds samples x steps per edge by
    /// max_steps_per_expansion, so 25 bits hold both; see reset()). An edge into
    /// a node takes all steps_per_edge_ steps: code = sample | end tag <<
    /// sample_bits, the tag being 17 bits of the hash of the exact state reached
    /// (same_arrival's filter; the goal is never expanded, so needs none).
    std::uint32_t code = 0;  ///< code_bits of it (whether it takes part in rhs: usable())
    double cost = 0.0;
  };
  static constexpr int code_bits = 31, sample_bits = 14, goal_code_bits = 25;
  static_assert(max_branching < (1 << sample_bits));
  /// The end tag of a state: cheap rejection before an exact comparison (same_arrival).
  [[nodiscard]] static std::uint32_t end_tag_of(const State& x) {
    return static_cast<std::uint32_t>(state_hash(x) >> (64 - (code_bits - sample_bits)));
  }
  [[nodiscard]] static std::uint32_t edge_end_tag(const Edge& e) { return e.code >> sample_bits; }  // e.to != goal
  [[nodiscard]] std::uint32_t edge_sample(const Edge& e) const {
    return e.to == goal_id ? e.code >> steps_bits_ : e.code & ((std::uint32_t{1} << sample_bits) - 1);
  }
  [[nodiscard]] std::uint32_t edge_steps(const Edge& e) const {
    return e.to == goal_id ? e.code & ((std::uint32_t{1} << steps_bits_) - 1) : steps_per_edge_;
  }
  /// An end state handed over by the expansion that integrated it (see fresh_).
  struct FreshEnd {
    std::uint32_t edge;
    State end;
  };
  /// Outcome of integrating one sample from a state (Alg. 3 lines 3-9).
  struct Rollout {
    bool valid = false;
    bool goal = false;
    std::uint32_t steps = 0;
    double cost = 0.0;
    State end = State::Zero();
    double t_end = 0.0;
    double extent = 0.0;  ///< farthest distance of the edge's positions from the first
  };

  /// A graph without dormant edges after a world change: start the search of the same problem again.
  void restart() {
    const Problem problem = problem_;
    reset(problem);
  }

  void reset(const Problem& problem) {
    problem_ = problem;
    samples_.resize(static_cast<std::size_t>(settings_.branching));
    HaltonSampler<I> sampler;  // index 1 onwards (Sec. 3.3.1.1)
    input_box_ = sampling_bounds(*model_, problem_.input_bounds);
    delta_u_ = problem_.input_change.array().isFinite().any();
    sample_box_ = input_box_;
    if (delta_u_) {  // delta-u coordinates sample the change
      for (int i = 0; i < I; ++i)
        if (std::isfinite(problem_.input_change[i])) {
          sample_box_.min[i] = -problem_.input_change[i];
          sample_box_.max[i] = problem_.input_change[i];
        }
    }
    sampler.generate(sample_box_, samples_);
    refinements_ = 0;
    steps_per_edge_ = static_cast<std::uint32_t>(settings_.steps_per_edge());
    steps_bits_ = std::bit_width(steps_per_edge_);
    // Every sample index (< the refinement ceiling, see refine()) and step count
    // must fit an edge into the goal's code: validate() guarantees it (< 2 x 10^7 < 2^25).
    if ((static_cast<std::uint64_t>(sample_ceiling()) << steps_bits_) > (std::uint64_t{1} << goal_code_bits))
      throw ProblemError("control_period", "too many integration steps per control period for the edge encoding");
    if constexpr (by_path) edge_path_.resize((lane_rollouts ? wide_lane_width : 1) * (path_chunk + 1));  // a chunk per lane
    nodes_.clear();
    edges_.clear();
    // A new planner makes room for a typical search at once: growing the pools by doubling
    // would take a fresh buffer, and its page faults, at every doubling (a cold first plan).
    if (nodes_.capacity() < first_nodes &&
        first_nodes * sizeof(Node) + first_edges * sizeof(Edge) <= settings_.max_graph_bytes / 4) {
      nodes_.reserve(first_nodes);
      edges_.reserve(first_edges);
    }
    free_edge_ = npos;
    free_edges_ = 0;
    heap_.clear();
    grid_.clear();
    pending_.clear();
    expansions_ = 0;
    Node goal;
    goal.x = problem.start;
    nodes_.push_back(goal);
    Node start;
    start.x = problem.start;
    start.t = problem.start_time;
    start.rhs = 0.0;
    start.h = heuristic_.estimate(*model_, start.x, problem_.goal);
    for (int i = 0; i < I; ++i)
      if (std::isnan(problem_.start_input[i]))
        problem_.start_input[i] = 0.5 * (input_box_.min[i] + input_box_.max[i]);
    nodes_.push_back(start);
    node_u_.clear();
    if (delta_u_) node_u_.insert(node_u_.end(), {Input::Zero(), problem_.start_input});  // goal, start
    find_or_insert_cell(grid_.cell_of(start.x), start_id);
    if (problem_.goal.contains(model_->position(start.x))) {
      // Start already in the goal region: the empty plan.
      add_edge(start_id, goal_id, 0, 0, 0.0, start.x);
      update_vertex(goal_id);
    }
    update_vertex(start_id);
  }

  /// Priority of eq. 3.7, f = g_weight * min(g, rhs) + h_weight * h, for a
  /// locally overconsistent node (g > rhs). An underconsistent node (g < rhs,
  /// only after a world change) uses min(g_weight, h_weight) for h, as AD*
  /// does (Likhachev et al. 2005): with a weighted heuristic its key would
  /// otherwise exceed the goal's while it still lies on the goal's
  /// best-predecessor chain, the search would stop with that chain broken.
  /// With g_weight >= h_weight (plain LPA*) both keys are eq. 3.7.
  [[nodiscard]] Key key(const Node& n) const {
    const double m = std::min(n.g, n.rhs);
    const double hw = n.g < n.rhs ? std::min(settings_.g_weight, settings_.h_weight) : settings_.h_weight;
    return {settings_.g_weight * m + hw * n.h, m};
  }

  // --- Algorithm 2 -----------------------------------------------------------
  /// time_limit has passed (checked between expansions: one can take long,
  /// B x steps per edge up to validate()'s ceiling).
  [[nodiscard]] bool out_of_time(std::chrono::steady_clock::time_point t0) const {
    return settings_.time_limit > 0.0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > settings_.time_limit;
  }

  PlanStatus compute_shortest_path(std::chrono::steady_clock::time_point t0) {
    double closest = infinity;    // least h of a node expanded in this call (Settings::stall_expansions)
    std::size_t progress_at = 0;  // expansions_ when it was reached, or at the last refinement
    bool stall_refines = settings_.stall_expansions > 0;
    for (;;) {
      const Node& goal = nodes_[goal_id];
      const bool done = (!(heap_.top_key() < key(goal)) && goal.rhs == goal.g) || heap_.empty();
      if (done && std::isfinite(goal.g)) break;
      // Refine when the open list ran dry, or when no expanded node came closer to the goal
      // for that long (the list not yet empty): more samples, or the floor.
      if (done || (stall_refines && expansions_ - progress_at >= std::max(settings_.stall_expansions, progress_at))) {
        const Refinement r = refine(t0);
        if (r == Refinement::limit) return PlanStatus::limit_reached;
        if (r == Refinement::floor) {
          if (done) break;
          stall_refines = false;  // at the floor on a stall: search on until the list runs dry
        }
        progress_at = expansions_;
        continue;
      }
      if (expansions_ >= settings_.max_expansions) return PlanStatus::limit_reached;
      if (out_of_time(t0)) return PlanStatus::limit_reached;
      if (graph_bytes() > settings_.max_graph_bytes) return PlanStatus::limit_reached;
      ++expansions_;
      const std::uint32_t v = heap_.top();
      if (!nodes_[v].expanded && v != goal_id) generate_neighbors(v);
      Node& best = nodes_[v];
      if (stall_refines && best.h < closest) {
        closest = best.h;
        progress_at = expansions_;
      }
      if (best.g > best.rhs) {
        best.g = best.rhs;
        heap_.remove(v);
        // The out-edges in list order are fresh_ backwards when v was just expanded.
        for (std::uint32_t e = best.first_out; e != npos; e = edges_[e].next_out) {
          const bool handed = !fresh_.empty() && fresh_.back().edge == e;
          update_vertex_via(e, handed ? &fresh_.back().end : nullptr);
          if (handed) fresh_.pop_back();
        }
      } else {
        best.g = infinity;
        for (std::uint32_t e = best.first_out; e != npos; e = edges_[e].next_out) update_vertex(edges_[e].to);
        update_vertex(v);
      }
      fresh_.clear();
      drain_pending();
    }
    return std::isfinite(nodes_[goal_id].g) ? PlanStatus::success : PlanStatus::no_path;
  }

  enum class Refinement : std::uint8_t { refined, floor, limit };
  /// Most samples refine() may reach: validate()'s bounds on branching and on the steps of one expansion.
  [[nodiscard]] std::size_t sample_ceiling() const {
    const double per_expansion = max_steps_per_expansion / std::max<std::uint32_t>(steps_per_edge_, 1);
    return std::max(samples_.size(), static_cast<std::size_t>(std::min<double>(max_branching, per_expansion)));
  }
  /// Double the samples (Settings::max_refinements): append the next points of
  /// the Halton sequence the B samples started, integrate only those from every
  /// expanded node's current state and update the targets (LPA* edge
  /// insertions). `floor` when no more samples are allowed; `limit` when
  /// time_limit or max_graph_bytes ran out meanwhile (checked per node).
  Refinement refine(std::chrono::steady_clock::time_point t0) {
    const std::size_t old = samples_.size();
    const std::size_t target = std::min(2 * old, sample_ceiling());
    if (refinements_ >= static_cast<std::size_t>(settings_.max_refinements) || target <= old)
      return Refinement::floor;
    samples_.resize(target);
    HaltonSampler<I> sampler(old + 1);  // reset() took indices 1..old
    sampler.generate(sample_box_, std::span<Input>(samples_).subspan(old));
    ++refinements_;
    const auto count = static_cast<std::uint32_t>(nodes_.size());  // nodes made here are unexpanded
    for (std::uint32_t v = first_real; v < count; ++v) {
      if (!nodes_[v].expanded) continue;
      if (out_of_time(t0) || graph_bytes() > settings_.max_graph_bytes) return Refinement::limit;
      add_out_edges(v, static_cast<std::uint32_t>(old), /*update_targets=*/true);
    }
    drain_pending();
    return Refinement::refined;
  }

  /// UpdateVertex of LPA*: recompute rhs (eq. 3.6) and the node's queue membership.
  /// `fresh` (optional) is the end state of edge `fresh_edge`, just integrated.
  void update_vertex(std::uint32_t v, std::uint32_t fresh_edge = npos, const State* fresh = nullptr) {
    Node& n = nodes_[v];
    if (n.stale) return;  // drain_pending() updates it after the invalidation
    if (v != start_id) {
      double rhs = infinity;
      std::uint32_t best = npos;
      for (std::uint32_t e = n.first_in; e != npos; e = edges_[e].next_in) {
        const Edge& ed = edges_[e];
        if (nodes_[ed.from].stale || !usable(e)) continue;
        const double val = nodes_[ed.from].g + ed.cost;
        if (val < rhs) {
          rhs = val;
          best = e;
        }
      }
      // Keep the current best predecessor on ties: no needless state change.
      if (n.best_in != npos && best != npos && best != n.best_in && !nodes_[edges_[n.best_in].from].stale &&
          nodes_[edges_[n.best_in].from].g + edges_[n.best_in].cost == rhs)
        best = n.best_in;
      n.rhs = rhs;
      if (best != n.best_in) {
        n.best_in = best;
        if (best != npos) take_state(v, best, best == fresh_edge ? fresh : nullptr);
      }
    }
    if (n.g != n.rhs) heap_.push_or_update(v, key(n));
    else heap_.remove(v);
  }

  /// UpdateVertex of edge e's target after its source's g decreased (an
  /// overconsistent expansion) or after e was added (refine()): every other
  /// term of eq. 3.6 is unchanged, so
  /// rhs = min(rhs, g(source) + cost) without walking the in-edges; the same
  /// rhs, best predecessor (ties keep the current one) and queue entry as
  /// update_vertex(), to which it defers in the cases it does not cover.
  /// An edge that is not usable (it misses its expanded target's exact state)
  /// is no term of eq. 3.6, so nothing changes.
  /// `fresh` (optional) is e's end state, just integrated.
  void update_vertex_via(std::uint32_t e, const State* fresh = nullptr) {
    const Edge& ed = edges_[e];
    const std::uint32_t w = ed.to;
    Node& n = nodes_[w];
    if (n.stale) return;  // drain_pending() updates it after the invalidation
    if (!nodes_[ed.from].stale && !usable(e, fresh)) return;
    if (w == start_id || nodes_[ed.from].stale ||
        (n.best_in != npos && nodes_[edges_[n.best_in].from].stale)) {
      update_vertex(w, e, fresh);
      return;
    }
    const double val = nodes_[ed.from].g + ed.cost;
    if (!(val < n.rhs)) return;  // rhs, best predecessor and queue entry stay as they are
    n.rhs = val;
    if (n.best_in != e) {
      n.best_in = e;
      take_state(w, e, fresh);
    }
    if (n.g != n.rhs) heap_.push_or_update(w, key(n));
    else heap_.remove(w);
  }

  /// Node v takes the state, time and input of its new best in-edge e (its
  /// end state `fresh` when the caller has it, else re-integrated).
  void take_state(std::uint32_t v, std::uint32_t e, const State* fresh) {
    const Edge& ed = edges_[e];
    set_state(v, fresh ? *fresh : edge_end(ed), edge_t_end(ed), edge_u(ed));
  }
  /// A node takes the state its best incoming edge reaches (Fig. 3.7 replacement).
  /// Only unexpanded nodes get here with a different state (expanded nodes'
  /// usable in-edges all end at their state), so no out-edge depends on it.
  void set_state(std::uint32_t v, const State& x, double t, const Input& u) {
    Node& n = nodes_[v];
    const bool same_time = !timed || t == n.t;
    const bool same_u = !delta_u_ || same_input(u, node_u_[v]);
    n.t = t;
    if (delta_u_) node_u_[v] = u;
    if (x == n.x && same_time && same_u) return;
    ++stats_.state_changes;
    n.x = x;
    n.h = v == goal_id ? 0.0 : heuristic_.estimate(*model_, x, problem_.goal);
    if (n.first_out != npos) invalidate(v);  // defensive: keep the invariant whatever happens
  }

  /// Schedule an expanded node whose state can no longer be kept.
  void invalidate(std::uint32_t v) {
    Node& n = nodes_[v];
    if (n.stale) return;
    n.stale = true;
    pending_.push_back(v);
  }

  /// Invalidate scheduled nodes: remove their out-edges, wake their dormant
  /// in-edges and queue them for expansion from their new state.
  void drain_pending() {
    while (!pending_.empty()) {
      const std::uint32_t v = pending_.back();
      pending_.pop_back();
      std::uint32_t e = nodes_[v].first_out;
      nodes_[v].first_out = npos;
      while (e != npos) {
        const std::uint32_t next = edges_[e].next_out;
        const std::uint32_t to = edges_[e].to;
        unlink_in(e);
        free_edge(e);
        ++stats_.edges_removed;
        update_vertex(to);
        e = next;
      }
      // Unexpanded, it uses every in-edge: count those that miss its state (they wake up).
      for (std::uint32_t e = nodes_[v].first_in; e != npos; e = edges_[e].next_in)
        if (!nodes_[edges_[e].from].stale && !same_arrival(edges_[e], v)) ++stats_.dormant_woken;
      Node& n = nodes_[v];
      n.stale = false;
      n.expanded = false;
      n.g = infinity;
      n.best_in = npos;
      update_vertex(v);
    }
  }

  // --- Algorithm 3 -----------------------------------------------------------
  /// The input sample `s` applies from node `n`: the sample itself, or with
  /// delta-u sampling the node's input plus the sampled change, clamped to the box.
  [[nodiscard]] Input edge_input(std::uint32_t v, std::uint32_t s) const {
    if (!delta_u_) return samples_[s];
    Input u = samples_[s];
    const Input& from = node_u_[v];
    for (int i = 0; i < I; ++i)
      if (std::isfinite(problem_.input_change[i])) u[i] = std::clamp(from[i] + u[i], input_box_.min[i], input_box_.max[i]);
    return u;
  }
  /// Inputs equal on the delta-u coordinates (those out-edges depend on).
  [[nodiscard]] bool same_input(const Input& a, const Input& b) const {
    for (int i = 0; i < I; ++i)
      if (std::isfinite(problem_.input_change[i]) && a[i] != b[i]) return false;
    return true;
  }
  /// by_path: an edge's swept segments are checked a chunk of steps at a time,
  /// first_path_chunk steps first, then chunks twice as long up to path_chunk:
  /// a blocked edge stops integrating soon after the obstacle (a costly model
  /// wastes few steps), a long free edge costs few queries, and the scratch is
  /// bounded whatever the control period. The same answers as per-step checks.
  static constexpr std::uint32_t first_path_chunk = 4, path_chunk = 64;
  /// Integrate input `u` from `x0` at time `t0` for one control period
  /// (Alg. 3 lines 3-9), checking bounds, the model guard and the swept
  /// segments (per step, or by_path one path_free() per chunk of steps);
  /// stop early in the goal.
  [[nodiscard]] Rollout rollout(const State& x0, double t0, const Input& u) const {
    return settings_.integrator == Integrator::euler ? rollout<Integrator::euler>(x0, t0, u)
                                                     : rollout<Integrator::rk4>(x0, t0, u);
  }
  template <Integrator Method>
  [[nodiscard]] Rollout rollout(const State& x0, double t0, const Input& u) const {
    const double dt = settings_.integration_step;
    const Position p0 = model_->position(x0);
    Rollout r;
    State x = x0;
    Position p = p0;
    // by_path: the positions since the last checked chunk are edge_path_[0..slot].
    std::uint32_t slot = 0;
    std::uint32_t chunk = first_path_chunk;
    auto chunk_free = [&] {
      if constexpr (by_path)
        return slot == 0 || checker_->path_free(std::span<const Position>(edge_path_.data(), slot + 1));
      else
        return true;
    };
    if constexpr (by_path) edge_path_[0] = p0;
    for (std::uint32_t k = 1; k <= steps_per_edge_; ++k) {
      const State xn = integrate_step<Method>(*model_, x, u, dt);
      if (!problem_.state_bounds.contains(xn)) return Rollout{};
      if constexpr (GuardedModel<M>) {
        if (!model_->valid(xn)) return Rollout{};
      }
      const Position pn = model_->position(xn);
      if constexpr (timed) {
        if (!checker_->segment_free(p, pn, t0 + (k - 1) * dt, t0 + k * dt)) return Rollout{};
      } else if constexpr (by_path) {
        edge_path_[++slot] = pn;  // checked a chunk of steps at a time
      } else {
        if (!checker_->segment_free(p, pn)) return Rollout{};
      }
      r.cost += cost_.step_cost(*model_, x, xn, u, dt);
      r.extent = std::max(r.extent, (pn - p0).squaredNorm());  // squared until the end
      x = xn;
      p = pn;
      r.steps = k;
      if (problem_.goal.contains(pn)) {
        r.goal = true;
        break;
      }
      if constexpr (by_path) {
        if (slot == chunk) {  // the chunk is full: check it, keep its last point
          if (!chunk_free()) return Rollout{};
          edge_path_[0] = pn;
          slot = 0;
          chunk = std::min(2 * chunk, path_chunk);
        }
      }
    }
    if (!chunk_free()) return Rollout{};
    r.valid = true;
    r.end = x;
    r.t_end = t0 + r.steps * dt;
    r.extent = std::sqrt(r.extent);
    return r;
  }

  /// rollout<Integrator::euler>() of lane_width inputs u[0..lane_width) from the same
  /// state, in lockstep (lane_rollouts): each lane does the scalar rollout's
  /// arithmetic in its order (the Euler step, bounds, distance cost, extent, goal
  /// test, the same chunks of path queries), so out[l] is rollout(x0, t0, u[l]) bit
  /// for bit; a lane that ends (goal, bounds, a blocked chunk) drops out, the others go on.
  void rollout_lanes(const State& x0, double t0, const Input* u, Rollout* out) const
    requires lane_rollouts
  {
    lockstep_rollouts<lane_width>(x0, t0, u, out);
  }
#ifdef SBMPC_LANES_AVX2
  /// rollout_lanes() of wide_lane_width inputs, compiled for AVX2 (one register per
  /// coordinate: Lanes<4>), the model's lane code inlined into it (flatten). The same
  /// operations lane by lane, so the same bits. Only on a CPU with AVX2 (wide_lanes()).
  [[gnu::target("avx2"), gnu::flatten]] void rollout_wide_lanes(const State& x0, double t0, const Input* u,
                                                                Rollout* out) const
    requires lane_rollouts
  {
    lockstep_rollouts<wide_lane_width>(x0, t0, u, out);
  }
#endif
  /// The lockstep rollout of W samples (rollout_lanes(), rollout_wide_lanes()).
  template <int W>
  [[gnu::always_inline]] void lockstep_rollouts(const State& x0, double t0, const Input* u, Rollout* out) const {
    using L = Lanes<W>;
    constexpr std::size_t stride = path_chunk + 1;  // lane l's unchecked positions: edge_path_[l * stride ..]
    const double dt = settings_.integration_step;
    std::array<L, S> x;
    for (int i = 0; i < S; ++i) x[i] = L::broadcast(x0[i]);
    const std::array<L, I> ul = gather<W, I>(u);
    const Position p0 = model_->position(x0);
    for (int l = 0; l < W; ++l) {
      out[l] = Rollout{};
      edge_path_[l * stride] = p0;
    }
    L cost = L::broadcast(0.0), extent = L::broadcast(0.0);
    unsigned live = (1u << W) - 1;
    std::uint32_t slot = 0, chunk = first_path_chunk;
    double pn[P][W];  // this step's positions, coordinate by coordinate
    auto chunk_free = [&](int l) {
      return checker_->path_free(std::span<const Position>(edge_path_.data() + l * stride, slot + 1));
    };
    auto finish = [&](int l, std::uint32_t steps, bool goal) {  // lane l ends valid after `steps`
      double v[W];
      Rollout& r = out[l];
      r.valid = true;
      r.goal = goal;
      r.steps = steps;
      cost.store(v);
      r.cost = v[l];
      for (int i = 0; i < S; ++i) {
        x[i].store(v);
        r.end[i] = v[l];
      }
      r.t_end = t0 + r.steps * dt;
      extent.store(v);
      r.extent = std::sqrt(v[l]);
    };
    for (std::uint32_t k = 1; k <= steps_per_edge_; ++k) {
      const std::array<L, S> d = model_->derivative(x, ul);
      std::array<L, S> xn;
      for (int i = 0; i < S; ++i) xn[i] = x[i] + dt * d[i];  // x(k+1) = x(k) + T f(x(k), u), as integrate_step
      unsigned inside = live;
      for (int i = 0; i < S; ++i)
        inside &= ((xn[i] >= L::broadcast(problem_.state_bounds.min[i])) &
                   (xn[i] <= L::broadcast(problem_.state_bounds.max[i]))).bits();
      if constexpr (GuardedModel<M>) inside &= model_->valid(xn).bits();
      live = inside;  // a lane leaving the bounds or failing the guard is an invalid rollout (out[l] stays Rollout{})
      if (live == 0) return;
      // DistanceCost: |pn - p| summed in coordinate order (Eigen's norm); extent and goal as in rollout().
      L step2 = L::broadcast(0.0), reach2 = L::broadcast(0.0), goal2 = L::broadcast(0.0);
      for (int j = 0; j < P; ++j) {
        const L a = xn[M::position_at + j], b = x[M::position_at + j];
        const L dp = a - b, dr = a - p0[j], dg = a - problem_.goal.position[j];
        step2 = j == 0 ? dp * dp : step2 + dp * dp;
        reach2 = j == 0 ? dr * dr : reach2 + dr * dr;
        goal2 = j == 0 ? dg * dg : goal2 + dg * dg;
        a.store(pn[j]);
      }
      cost = cost + sqrt(step2);
      extent = max(extent, reach2);
      x = xn;
      ++slot;
      for (int l = 0; l < W; ++l)
        for (int j = 0; j < P; ++j) edge_path_[l * stride + slot][j] = pn[j][l];
      const double r = problem_.goal.radius;
      unsigned near = (goal2 <= L::broadcast(r * r * (1.0 + 1e-9))).bits() & live;
      if (near != 0) {  // Goal::contains() confirms with the square root
        double g2[W];
        goal2.store(g2);
        for (int l = 0; l < W; ++l) {
          if (!(near >> l & 1u) || !(std::sqrt(g2[l]) <= r)) continue;
          live &= ~(1u << l);
          if (chunk_free(l)) finish(l, k, true);  // the edge ends in the goal: its last chunk checked
        }
        if (live == 0) return;
      }
      if (slot == chunk) {  // the chunk is full: check it per lane, keep its last point
        for (int l = 0; l < W; ++l) {
          if (!(live >> l & 1u)) continue;
          if (!chunk_free(l)) live &= ~(1u << l);
          edge_path_[l * stride] = edge_path_[l * stride + slot];
        }
        if (live == 0) return;
        slot = 0;
        chunk = std::min(2 * chunk, path_chunk);
      }
    }
    for (int l = 0; l < W; ++l)
      if ((live >> l & 1u) && (slot == 0 || chunk_free(l))) finish(l, steps_per_edge_, false);
  }

  /// The grid stores node indices only: a node's cell is its state's (one node per cell).
  [[nodiscard]] auto node_cell() const {
    return [this](std::uint32_t v) { return grid_.cell_of(nodes_[v].x); };
  }
  [[nodiscard]] std::uint32_t find_cell(const typename StateGrid<S>::Cell& cell) const {
    return grid_.find(cell, node_cell());
  }
  std::uint32_t find_or_insert_cell(const typename StateGrid<S>::Cell& cell, std::uint32_t new_node) {
    return grid_.find_or_insert(cell, new_node, node_cell());
  }
  std::uint32_t find_or_insert_cell(const typename StateGrid<S>::Cell& cell, std::uint32_t hash, std::uint32_t new_node) {
    return grid_.find_or_insert(cell, hash, new_node, node_cell());
  }

  /// Target node of a valid rollout from node v: the goal, an existing node in
  /// the end state's cell (`cell`, whose StateGrid::hash() is `hash`; unused for the
  /// goal), or a new node; npos for a self-loop into v's own cell.
  std::uint32_t target_of(const Rollout& r, const typename StateGrid<S>::Cell& cell, std::uint32_t hash,
                          const typename StateGrid<S>::Cell& own_cell) {
    if (r.goal) return goal_id;
    if (cell == own_cell) return npos;
    const auto fresh = static_cast<std::uint32_t>(nodes_.size());
    const std::uint32_t w = find_or_insert_cell(cell, hash, fresh);
    if (w == fresh) {
      Node n;
      n.x = r.end;
      n.t = r.t_end;
      n.h = heuristic_.estimate(*model_, r.end, problem_.goal);
      nodes_.push_back(n);
      if (delta_u_) node_u_.push_back(Input::Zero());  // set with its state (set_state)
    }
    return w;
  }

  void generate_neighbors(std::uint32_t v) {
    nodes_[v].expanded = true;  // from now on only in-edges reaching exactly its state define rhs (usable())
    nodes_[v].reach = 0.0;
    add_out_edges(v, 0, /*update_targets=*/false);  // the expansion updates them (Alg. 2)
    ++stats_.generations;
  }

  /// Integrate samples [first, end) from node v's state and add an edge per valid
  /// rollout that leaves v's cell (Alg. 3); refine() also updates each target.
  /// The end states of the added edges are left in fresh_ (in order).
  void add_out_edges(std::uint32_t v, std::uint32_t first, bool update_targets) {
    const auto own_cell = grid_.cell_of(nodes_[v].x);
    fresh_.clear();
    // All rollouts first (they read only v and the world), each starting the load of
    // its end cell's grid slot, then of the node found there: in a large graph these
    // are cache misses, which then overlap instead of following one another. The
    // graph is changed afterwards in sample order, exactly as one loop would.
    rolled_.clear();
    auto keep = [&](std::uint32_t s, const Rollout& r) {
      if (!r.valid) return;
      nodes_[v].reach = std::max(nodes_[v].reach, r.extent);
      const auto cell = grid_.cell_of(r.end);
      const std::uint32_t hash = StateGrid<S>::hash(cell);  // once per edge: prefetch, guess, insert
      if (!r.goal) grid_.prefetch(hash);
      rolled_.push_back({s, r, cell, hash});
    };
    const auto count = static_cast<std::uint32_t>(samples_.size());
    std::uint32_t s = first;
    if constexpr (lane_rollouts) {
      if (settings_.integrator == Integrator::euler) {
#ifdef SBMPC_LANES_AVX2
        if (wide_lanes_) {  // groups of 4 while 3 or more are left (the last repeats its last sample)
          for (; s + 2 < count; s += wide_lane_width) {
            std::array<Input, wide_lane_width> u;
            std::array<Rollout, wide_lane_width> r;
            const std::uint32_t n = std::min<std::uint32_t>(wide_lane_width, count - s);
            for (std::uint32_t l = 0; l < wide_lane_width; ++l) u[l] = edge_input(v, s + std::min(l, n - 1));
            rollout_wide_lanes(nodes_[v].x, nodes_[v].t, u.data(), r.data());
            for (std::uint32_t l = 0; l < n; ++l) keep(s + l, r[l]);
          }
        }
#endif
        for (; s + 1 < count; s += lane_width) {  // groups of lane_width; a shorter last group repeats its last sample, one left alone takes rollout()
          std::array<Input, lane_width> u;
          std::array<Rollout, lane_width> r;
          const std::uint32_t n = std::min<std::uint32_t>(lane_width, count - s);
          for (std::uint32_t l = 0; l < lane_width; ++l) u[l] = edge_input(v, s + std::min(l, n - 1));
          rollout_lanes(nodes_[v].x, nodes_[v].t, u.data(), r.data());
          for (std::uint32_t l = 0; l < n; ++l) keep(s + l, r[l]);
        }
      }
    }
    for (; s < count; ++s) keep(s, rollout(nodes_[v].x, nodes_[v].t, edge_input(v, s)));
    for (const auto& [s, r, cell, hash] : rolled_) {
      if (r.goal) continue;
      const std::uint32_t w = grid_.likely_node(hash);
      if (w == npos) continue;
      sbmpc::prefetch(&nodes_[w].x);
      sbmpc::prefetch(&nodes_[w].first_in);
    }
    for (const auto& [s, r, cell, hash] : rolled_) {
      const std::uint32_t w = target_of(r, cell, hash, own_cell);
      if (w == npos) continue;
      const std::uint32_t e = add_edge(v, w, s, r.steps, r.cost, r.end);
      if (e == npos) continue;  // dormant, not kept (Settings::keep_dormant_edges)
      if (update_targets) update_vertex_via(e, &r.end);  // one more term of the target's eq. 3.6
      else fresh_.push_back({e, r.end});
    }
  }

  /// Re-derive node v's out-edges after a world change; update changed targets.
  void rederive_edges(std::uint32_t v) {
    const auto own_cell = grid_.cell_of(nodes_[v].x);
    nodes_[v].reach = 0.0;
    for (std::uint32_t s = 0; s < samples_.size(); ++s) {
      std::uint32_t old = npos;
      for (std::uint32_t e = nodes_[v].first_out; e != npos; e = edges_[e].next_out)
        if (edge_sample(edges_[e]) == s) old = e;
      const Input u = edge_input(v, s);
      const Rollout r = rollout(nodes_[v].x, nodes_[v].t, u);
      if (r.valid) nodes_[v].reach = std::max(nodes_[v].reach, r.extent);
      if (old != npos) {
        if (r.valid && r.steps == edge_steps(edges_[old]) && r.cost == edges_[old].cost) continue;  // unchanged
        const std::uint32_t to = edges_[old].to;
        unlink_out(old);
        unlink_in(old);
        free_edge(old);
        update_vertex(to);
      }
      if (!r.valid) continue;
      const auto cell = grid_.cell_of(r.end);
      const std::uint32_t w = target_of(r, cell, StateGrid<S>::hash(cell), own_cell);
      if (w == npos) continue;
      const std::uint32_t e = add_edge(v, w, s, r.steps, r.cost, r.end);
      if (e != npos) update_vertex(w, e, &r.end);
    }
  }

  // --- edge pool ---------------------------------------------------------------
  /// An edge reaches node n exactly: its state (and, with a timed checker, its
  /// time; with delta-u sampling, with the node's input, on which its out-edges depend).
  /// Edge e (of the graph in nodes_) must be an edge whose source is not stale.
  [[nodiscard]] bool same_arrival(const Edge& e, std::uint32_t w) {
    const Node& n = nodes_[w];
    if (edge_end_tag(e) != end_tag_of(n.x) || (timed && edge_t_end(e) != n.t) ||
        (delta_u_ && !same_input(edge_u(e), node_u_[w])))
      return false;
    return edge_end(e) == n.x;  // the tags agree: confirm exactly
  }
  /// Edge e is a term of its target's rhs (eq. 3.6): the target is unexpanded, or e reaches
  /// its exact state (its best in-edge does: invariant). Dormant otherwise; only an
  /// invalidation of the target (its out-edges removed, unexpanded again) wakes it up.
  /// Computed when asked, not stored: an expansion touches none of its in-edges.
  /// e's source must not be stale; `end` (optional) is e's end state when the caller has it.
  [[nodiscard]] bool usable(std::uint32_t e, const State* end = nullptr) {
    const Edge& ed = edges_[e];
    const Node& n = nodes_[ed.to];
    if (!n.expanded || e == n.best_in) return true;
    return end ? same_arrival(*end, edge_t_end(ed), edge_u(ed), ed.to) : same_arrival(ed, ed.to);
  }
  /// The same for a new edge whose end state `end` and arrival time `t_end` are known.
  [[nodiscard]] bool same_arrival(const State& end, double t_end, const Input& u, std::uint32_t w) const {
    const Node& n = nodes_[w];
    return end == n.x && (!timed || t_end == n.t) && (!delta_u_ || same_input(u, node_u_[w]));
  }
  /// The input edge e applies: its sample from its source's input (see Edge).
  [[nodiscard]] Input edge_u(const Edge& e) const { return edge_input(e.from, edge_sample(e)); }
  /// The time edge e reaches its end: exactly the rollout's t0 + steps * integration_step.
  [[nodiscard]] double edge_t_end(const Edge& e) const {
    return nodes_[e.from].t + edge_steps(e) * settings_.integration_step;
  }
  /// The exact end state of edge e, re-integrated from its source's state with
  /// its input: the rollout's integration steps, bit for bit (counted in Stats).
  [[nodiscard]] State edge_end(const Edge& e) {
    ++stats_.end_replays;
    return replay_end(e);
  }
  [[nodiscard]] State replay_end(const Edge& e) const {
    const Input u = edge_u(e);
    State x = nodes_[e.from].x;
    const std::uint32_t steps = edge_steps(e);
    for (std::uint32_t k = 0; k < steps; ++k)
      x = integrate_step(*model_, settings_.integrator, x, u, settings_.integration_step);
    return x;
  }
  /// A 64-bit hash of a state's values (+0 and -0 alike, as State::operator== has them).
  [[nodiscard]] static std::uint64_t state_hash(const State& x) {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (int i = 0; i < S; ++i) {
      const double v = x[i] == 0.0 ? 0.0 : x[i];
      h = (h ^ std::bit_cast<std::uint64_t>(v)) * 0xbf58476d1ce4e5b9ULL;
      h ^= h >> 31;
    }
    return h;
  }

  /// Add the edge from `from` to `to` that applies `sample` and reaches `end` (exact) after `steps`.
  /// \return its index, or npos when it is dormant at once (its target is expanded and it
  /// misses the target's state) and Settings::keep_dormant_edges is false: not stored.
  std::uint32_t add_edge(std::uint32_t from, std::uint32_t to, std::uint32_t sample, std::uint32_t steps, double cost,
                         const State& end) {
    // edge_t_end() and edge_u() of the edge to be (steps == edge_steps(): see Edge).
    const bool reaches = !nodes_[to].expanded ||
                         same_arrival(end, nodes_[from].t + steps * settings_.integration_step, edge_input(from, sample), to);
    if (!reaches && !settings_.keep_dormant_edges) {
      ++stats_.dormant_dropped;
      return npos;
    }
    std::uint32_t e;
    if (free_edge_ != npos) {
      e = free_edge_;
      free_edge_ = edges_[e].next_out;
      --free_edges_;
    } else {
      e = static_cast<std::uint32_t>(edges_.size());
      if (edges_.size() == edges_.capacity()) ++stats_.edge_pool_growths;
      edges_.emplace_back();
    }
    Edge& ed = edges_[e];
    ed = Edge{};
    ed.from = from;
    ed.to = to;
    ed.code = to == goal_id ? (sample << steps_bits_ | steps) & ((std::uint32_t{1} << goal_code_bits) - 1)
                            : sample | end_tag_of(end) << sample_bits;  // steps == steps_per_edge_ (see Edge)
    ed.next_in = nodes_[to].first_in;
    ed.next_out = nodes_[from].first_out;
    ed.cost = cost;
    if (ed.next_in != npos) edges_[ed.next_in].prev_in = e;
    nodes_[to].first_in = e;
    nodes_[from].first_out = e;
    return e;
  }
  void unlink_in(std::uint32_t e) {
    Edge& ed = edges_[e];
    if (ed.prev_in != npos) edges_[ed.prev_in].next_in = ed.next_in;
    else nodes_[ed.to].first_in = ed.next_in;
    if (ed.next_in != npos) edges_[ed.next_in].prev_in = ed.prev_in;
    Node& target = nodes_[ed.to];
    if (target.best_in == e) {
      target.best_in = npos;
      if (target.expanded) invalidate(ed.to);  // its state came from this edge
    }
  }
  /// Singly linked: walks the source's at most samples_.size() out-edges (rederive_edges() only).
  void unlink_out(std::uint32_t e) {
    const Edge& ed = edges_[e];
    std::uint32_t* link = &nodes_[ed.from].first_out;
    while (*link != e) link = &edges_[*link].next_out;
    *link = ed.next_out;
  }
  void free_edge(std::uint32_t e) {
    edges_[e].from = edges_[e].to = npos;
    edges_[e].next_out = free_edge_;
    free_edge_ = e;
    ++free_edges_;
  }

  // --- result ----------------------------------------------------------------
  void extract(PlanType& out) {
    // Walk best predecessors back from the goal (bounded: costs are >= 0).
    std::vector<std::uint32_t>& path = path_;
    path.clear();
    for (std::uint32_t v = goal_id; v != start_id;) {
      const std::uint32_t e = nodes_[v].best_in;
      if (e == npos || path.size() > nodes_.size())
        throw std::logic_error("sbmpc::Sbmpo: broken invariant: the goal's best-predecessor chain does not reach "
                               "the start (please report this with the problem)");
      path.push_back(e);
      v = edges_[e].from;
    }
    out.controls.reserve(path.size());
    out.node_states.reserve(path.size() + 1);
    out.node_states.push_back(nodes_[start_id].x);
    double t = 0.0;
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      const Edge& ed = edges_[*it];
      if (edge_steps(ed) == 0) continue;  // start inside the goal region
      const double duration = edge_steps(ed) * settings_.integration_step;
      out.controls.push_back({t, duration, edge_u(ed)});
      out.node_states.push_back(ed.to == goal_id ? edge_end(ed) : nodes_[ed.to].x);  // the goal: its entry state
      t += duration;
    }
    out.cost = nodes_[goal_id].g;
    out.trajectory = simulate(*model_, settings_.integrator, settings_.integration_step, problem_.start, out.controls);
    out.path_length = 0.0;
    for (std::size_t i = 1; i < out.trajectory.size(); ++i)
      out.path_length += (model_->position(out.trajectory[i].state) - model_->position(out.trajectory[i - 1].state)).norm();
  }

  const M* model_ = nullptr;
  const Checker* checker_ = nullptr;
  Settings<S> settings_;
  Cost cost_;
  H heuristic_;
  Problem problem_{};
  std::vector<Input> samples_;
  bool delta_u_ = false;   ///< delta-u sampling (some problem_.input_change finite)
  /// With delta-u sampling only, beside nodes_: each node's input, that of its best
  /// in-edge (the start: start_input), on which its out-edges depend. Empty
  /// otherwise, where it would be a third of a 3-D node (Node).
  std::vector<Input> node_u_;
  Bounds<I> input_box_{};  ///< sampled input box: delta-u clamps to it
  Bounds<I> sample_box_{}; ///< the box the Halton samples are scaled into (delta-u: the changes)
  std::size_t refinements_ = 0;  ///< sample doublings of the graph in use (refine())
  std::uint32_t steps_per_edge_ = 0;
  int steps_bits_ = 0;  ///< low bits of an edge into the goal's code holding its steps: bit_width(steps_per_edge_)
  huge_pages::Vector<Node> nodes_;  ///< on huge pages once large
  Pool<Edge> edges_;  ///< grows without a second copy (see Pool)
  std::uint32_t free_edge_ = npos;
  std::size_t free_edges_ = 0;  ///< length of the free list
  IndexedHeap heap_;
  StateGrid<S> grid_;
  std::vector<std::uint32_t> pending_;
  std::vector<FreshEnd> fresh_;  ///< end states of the expansion's new out-edges (add_out_edges)
  struct Rolled {
    std::uint32_t sample;
    Rollout r;
    typename StateGrid<S>::Cell cell;  ///< of r.end (unused for the goal)
    std::uint32_t hash;                ///< StateGrid::hash(cell)
  };
  std::vector<Rolled> rolled_;  ///< an expansion's valid rollouts, before they become edges (add_out_edges)
#ifdef SBMPC_LANES_AVX2
  bool wide_lanes_ = lane_rollouts && cpu_has_avx2();  ///< see wide_lanes()
#else
  bool wide_lanes_ = false;
#endif
  std::vector<std::uint32_t> path_;  ///< scratch for extract()
  mutable std::vector<Position> edge_path_;  ///< scratch for rollout(): an edge's unchecked positions (by_path)
  std::vector<std::uint8_t> mark_;      ///< scratch for reroot()
  std::vector<std::uint32_t> scratch_;  ///< scratch for reroot()
  std::vector<std::uint32_t> remap_;    ///< scratch for reroot(): old node id -> new
  huge_pages::Vector<Node> spare_nodes_;  ///< reroot() builds the kept graph here, then swaps
  std::vector<Input> spare_node_u_;     ///< the same for node_u_
  Pool<Edge> spare_edges_;             ///< the same for the kept edges
  std::size_t expansions_ = 0;
  Stats stats_{};
};

}  // namespace sbmpc
