#pragma once
// Brute-force circles (P = 2) / spheres (P = 3): an independent CollisionChecker
// for the search tests, checking every ball with closed-form distances.
#include <sbmpc/base/types.hpp>

#include <algorithm>
#include <vector>

template <int P>
struct BruteForceBalls {
  struct Ball {
    sbmpc::Vec<P> c;
    double r;
  };
  std::vector<Ball> balls;
  [[nodiscard]] static double seg_dist(const sbmpc::Vec<P>& a, const sbmpc::Vec<P>& b, const sbmpc::Vec<P>& p) {
    const sbmpc::Vec<P> d = b - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    return (a + t * d - p).norm();
  }
  [[nodiscard]] bool point_free(const sbmpc::Vec<P>& p) const {
    for (const auto& s : balls)
      if ((p - s.c).norm() <= s.r) return false;
    return true;
  }
  [[nodiscard]] bool segment_free(const sbmpc::Vec<P>& a, const sbmpc::Vec<P>& b) const {
    for (const auto& s : balls)
      if (seg_dist(a, b, s.c) <= s.r) return false;
    return true;
  }
};
