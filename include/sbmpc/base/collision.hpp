#pragma once
/// \file
/// The CollisionChecker concept: how obstacle checking plugs into SBMPO.
///
/// Required members of a checker `C` for position dimension P (2 or 3):
///  - `bool point_free(const Vec<P>& p) const;` the vehicle sphere at p is free;
///  - `bool segment_free(const Vec<P>& a, const Vec<P>& b) const;` the vehicle
///    sphere swept along the straight segment a -> b (two consecutive
///    integration states) touches no obstacle.
/// Queries must be const and safe to call concurrently from several planners.
///
/// A *path* checker (PathCollisionChecker) also answers for a whole polyline,
/// `path_free(std::span<const Vec<P>> points)`, which must equal segment_free
/// over its consecutive segments; SBMPO then checks an edge's integration
/// states a chunk at a time (4 steps, then 8, ... up to 64) instead of one
/// query per step.
///
/// A *timed* checker (TimedCollisionChecker) also answers at given times, for
/// worlds whose obstacles move (section 5.2): `point_free(p, t)` and
/// `segment_free(a, b, t0, t1)`, the vehicle moving from a at time t0 to b at
/// t1. SBMPO then gives each node the time of its exact path (the start's
/// time plus the durations of the edges leading to it) and checks every
/// integration step at its time span.
#include <sbmpc/base/types.hpp>

#include <concepts>
#include <span>

namespace sbmpc {

template <class C, int P>
concept CollisionChecker = requires(const C& c, const Vec<P>& a, const Vec<P>& b) {
  { c.point_free(a) } -> std::convertible_to<bool>;
  { c.segment_free(a, b) } -> std::convertible_to<bool>;
};

template <class C, int P>
concept PathCollisionChecker = CollisionChecker<C, P> && requires(const C& c, std::span<const Vec<P>> points) {
  { c.path_free(points) } -> std::convertible_to<bool>;
};

template <class C, int P>
concept TimedCollisionChecker =
    CollisionChecker<C, P> && requires(const C& c, const Vec<P>& a, const Vec<P>& b, double t0, double t1) {
      { c.point_free(a, t0) } -> std::convertible_to<bool>;
      { c.segment_free(a, b, t0, t1) } -> std::convertible_to<bool>;
    };

/// Obstacle-free space: every query succeeds.
struct FreeSpace {
  template <int P>
  [[nodiscard]] bool point_free(const Vec<P>& /*p*/) const { return true; }
  template <int P>
  [[nodiscard]] bool segment_free(const Vec<P>& /*a*/, const Vec<P>& /*b*/) const { return true; }
};

static_assert(CollisionChecker<FreeSpace, 2> && CollisionChecker<FreeSpace, 3>);

}  // namespace sbmpc
