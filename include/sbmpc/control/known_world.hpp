#pragma once
/// \file
/// What a receding-horizon controller knows of the obstacles (section 5.2:
/// unknown and moving obstacles): a timed CollisionChecker over the obstacles
/// reported so far, each fixed or translating at a constant velocity.
///
/// A moving obstacle is checked exactly against the vehicle's motion between
/// two integration states: the vehicle goes from a at t0 to b at t1 and the
/// obstacle translates by v (t1 - t0) meanwhile, so in the obstacle's frame
/// the vehicle sweeps the straight segment a - v (t0 - t_ref) ->
/// b - v (t1 - t_ref), checked against the obstacle at its reported pose
/// (time t_ref) by the World's exact swept-sphere test. Any obstacle type
/// translates this way (a heightmap may not move).
#include <sbmpc/base/collision.hpp>
#include <sbmpc/collision/world.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <variant>
#include <vector>

namespace sbmpc::control {

/// One obstacle as the controller learns it: a caller-chosen id (stable
/// across steps), its shape and pose at time `time`, and its velocity.
template <int P>
struct KnownObstacle {
  std::size_t id = 0;
  collision::Obstacle shape;
  Vec<P> velocity = Vec<P>::Zero();
  double time = 0.0;  ///< the time at which `shape` gives the pose [s]
};

/// The known obstacles as a timed CollisionChecker (see the file comment).
template <int P>
class KnownWorld {
 public:
  using Region = Eigen::AlignedBox<double, P>;

  /// \param vehicle_radius the radius planned with (vehicle radius plus any clearance margin).
  explicit KnownWorld(double vehicle_radius) : radius_(vehicle_radius), fixed_(P, vehicle_radius) {}

  [[nodiscard]] double vehicle_radius() const { return radius_; }
  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  [[nodiscard]] bool contains(std::size_t id) const { return entries_.count(id) != 0; }
  [[nodiscard]] bool moving(std::size_t id) const { return entries_.at(id).mover != none; }

  /// Add obstacle `o` (its id must be new).
  /// \throws std::invalid_argument for a repeated id, a moving heightmap, or
  ///         an obstacle World::add rejects ("<field>: <reason>").
  void add(const KnownObstacle<P>& o) {
    if (contains(o.id)) throw std::invalid_argument("obstacle id " + std::to_string(o.id) + " is already known");
    const bool moves = !o.velocity.isZero(0.0);
    if (moves && std::holds_alternative<collision::Heightmap>(o.shape))
      throw std::invalid_argument("velocity: a heightmap cannot move");
    if (!o.velocity.allFinite() || !std::isfinite(o.time)) throw std::invalid_argument("velocity: must be finite");
    Entry e;
    if (moves) {
      Mover m{collision::World(P, radius_), o.velocity, o.time};
      m.world.add(o.shape);
      e.mover = movers_.size();
      movers_.push_back(std::move(m));
    } else {
      e.fixed_id = fixed_.add(o.shape);
    }
    entries_.emplace(o.id, e);
  }

  /// Remove obstacle `id`. \throws std::out_of_range if it is unknown.
  void remove(std::size_t id) {
    const Entry e = entries_.at(id);
    entries_.erase(id);
    if (e.mover == none) {
      fixed_.remove(e.fixed_id);
      return;
    }
    // Keep movers_ dense: move the last one into the hole.
    if (e.mover + 1 != movers_.size()) {
      movers_[e.mover] = std::move(movers_.back());
      for (auto& [other, entry] : entries_)
        if (entry.mover == movers_.size() - 1) entry.mover = e.mover;
    }
    movers_.pop_back();
  }

  /// Snapshot planning: with a time set, every moving obstacle is treated
  /// as fixed where it is at that time (what a planner without motion
  /// prediction sees); std::nullopt (the default) predicts the motion.
  void freeze_at(std::optional<double> t) { frozen_ = t; }

  /// The box (inflated by the vehicle radius) that obstacle `id` occupies
  /// over the times [t0, t1]. \throws std::out_of_range if it is unknown.
  [[nodiscard]] Region region(std::size_t id, double t0, double t1) const {
    const Entry& e = entries_.at(id);
    if (e.mover == none) return slice(fixed_.bounds(e.fixed_id));
    const Mover& m = movers_[e.mover];
    const Region at_ref = slice(m.world.bounds(0));  // the mover's World holds this obstacle alone, id 0
    return shifted(at_ref, m.offset(t0, frozen_)).merged(shifted(at_ref, m.offset(t1, frozen_)));
  }

  // --- CollisionChecker (time 0) and TimedCollisionChecker ---------------------
  [[nodiscard]] bool point_free(const Vec<P>& p) const { return point_free(p, 0.0); }
  [[nodiscard]] bool segment_free(const Vec<P>& a, const Vec<P>& b) const { return segment_free(a, b, 0.0, 0.0); }
  [[nodiscard]] bool point_free(const Vec<P>& p, double t) const {
    if (!fixed_.point_free(p)) return false;
    for (const Mover& m : movers_)
      if (!m.world.point_free(Vec<P>(p - m.offset(t, frozen_)))) return false;
    return true;
  }
  [[nodiscard]] bool segment_free(const Vec<P>& a, const Vec<P>& b, double t0, double t1) const {
    if (!fixed_.segment_free(a, b)) return false;
    for (const Mover& m : movers_)
      if (!m.world.segment_free(Vec<P>(a - m.offset(t0, frozen_)), Vec<P>(b - m.offset(t1, frozen_)))) return false;
    return true;
  }

 private:
  static constexpr std::size_t none = static_cast<std::size_t>(-1);
  struct Entry {
    std::size_t fixed_id = 0;
    std::size_t mover = none;
  };
  struct Mover {
    collision::World world;  ///< the obstacle alone, at its pose at t_ref
    Vec<P> velocity;
    double t_ref = 0.0;
    /// Displacement from the reported pose at time t (at the frozen time when frozen).
    [[nodiscard]] Vec<P> offset(double t, const std::optional<double>& frozen) const {
      return velocity * ((frozen ? *frozen : t) - t_ref);
    }
  };
  static Region slice(const Eigen::AlignedBox3d& b) {
    return Region(b.min().template head<P>(), b.max().template head<P>());
  }
  static Region shifted(const Region& r, const Vec<P>& d) { return Region(r.min() + d, r.max() + d); }

  double radius_;
  collision::World fixed_;
  std::vector<Mover> movers_;
  std::unordered_map<std::size_t, Entry> entries_;
  std::optional<double> frozen_;
};

static_assert(TimedCollisionChecker<KnownWorld<2>, 2> && TimedCollisionChecker<KnownWorld<3>, 3>);

}  // namespace sbmpc::control
