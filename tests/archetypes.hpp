#pragma once
// Concept archetypes: the least a user's types can be and still plug into the
// planner. ArchetypeModel has only the required members of sbmpc::DynamicsModel
// (no step, valid, sampling_bounds, grid_resolution, default_settings or name);
// ArchetypeChecker has only the two functions of sbmpc::CollisionChecker. Both
// are neither default-constructible nor copyable, so code that compiles with
// them assumes nothing beyond the concepts (planner, validate, simulate and
// verify_plan take them by reference).
#include <sbmpc/base/collision.hpp>
#include <sbmpc/base/model.hpp>

#include <algorithm>
#include <cmath>

namespace archetypes {

/// A unicycle, state [x y psi], input [speed turn_rate]: the required members only.
class ArchetypeModel {
 public:
  static constexpr int state_dim = 3;
  static constexpr int input_dim = 2;
  static constexpr int position_dim = 2;

  explicit ArchetypeModel(double max_speed) : max_speed_(max_speed) {}
  ArchetypeModel(const ArchetypeModel&) = delete;
  ArchetypeModel& operator=(const ArchetypeModel&) = delete;

  [[nodiscard]] sbmpc::Vec<3> derivative(const sbmpc::Vec<3>& x, const sbmpc::Vec<2>& u) const {
    return {u[0] * std::cos(x[2]), u[0] * std::sin(x[2]), u[1]};
  }
  [[nodiscard]] sbmpc::Vec<2> position(const sbmpc::Vec<3>& x) const { return x.head<2>(); }
  [[nodiscard]] sbmpc::Bounds<3> default_state_bounds() const {
    return {sbmpc::Vec<3>(-10.0, -10.0, -7.0), sbmpc::Vec<3>(10.0, 10.0, 7.0)};
  }
  [[nodiscard]] sbmpc::Bounds<2> default_input_bounds() const {
    return {sbmpc::Vec<2>(0.0, -0.5), sbmpc::Vec<2>(max_speed_, 0.5)};
  }

 private:
  double max_speed_;
};

/// One disc obstacle, the two required functions only.
class ArchetypeChecker {
 public:
  ArchetypeChecker(sbmpc::Vec<2> centre, double radius) : centre_(centre), radius_(radius) {}
  ArchetypeChecker(const ArchetypeChecker&) = delete;
  ArchetypeChecker& operator=(const ArchetypeChecker&) = delete;

  [[nodiscard]] bool point_free(const sbmpc::Vec<2>& p) const { return (p - centre_).norm() > radius_; }
  [[nodiscard]] bool segment_free(const sbmpc::Vec<2>& a, const sbmpc::Vec<2>& b) const {
    const sbmpc::Vec<2> d = b - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0.0 ? std::clamp((centre_ - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    return (a + t * d - centre_).norm() > radius_;
  }

 private:
  sbmpc::Vec<2> centre_;
  double radius_;
};

// The archetypes satisfy the concepts and nothing optional.
static_assert(sbmpc::DynamicsModel<ArchetypeModel>);
static_assert(!sbmpc::DiscreteStepModel<ArchetypeModel> && !sbmpc::GuardedModel<ArchetypeModel> &&
              !sbmpc::InputSamplingModel<ArchetypeModel> && !sbmpc::GridAwareModel<ArchetypeModel> &&
              !sbmpc::TunedModel<ArchetypeModel>);
static_assert(sbmpc::CollisionChecker<ArchetypeChecker, 2>);

}  // namespace archetypes
