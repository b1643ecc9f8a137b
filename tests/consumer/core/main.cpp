// The header-only core (Eigen only) with a user's own collision checker, built
// against the installed package with FCL unfindable.
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/kinematic2d.hpp>

#include <algorithm>
#include <cstdio>
#include <string>

namespace {

// One disc obstacle; segments are checked by their closest point to the centre.
struct Disc {
  sbmpc::Vec<2> centre{5.0, 5.0};
  double radius = 1.5;
  [[nodiscard]] bool point_free(const sbmpc::Vec<2>& p) const { return (p - centre).norm() > radius; }
  [[nodiscard]] bool segment_free(const sbmpc::Vec<2>& a, const sbmpc::Vec<2>& b) const {
    const sbmpc::Vec<2> d = b - a;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((centre - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    return point_free(a + t * d);
  }
};

}  // namespace

int main() {
  const sbmpc::models::Kinematic2D model;
  const Disc checker;
  sbmpc::Sbmpo<sbmpc::models::Kinematic2D, Disc> planner(model, checker);  // the model's default settings
  const auto plan = planner.plan(sbmpc::default_problem(model, sbmpc::Vec<3>(0.0, 0.0, 0.0),
                                                        {.position = {10.0, 10.0}, .radius = 0.5}));
  std::printf("core consumer: %s, %.2f m in %zu controls, %zu expansions\n",
              std::string(sbmpc::to_string(plan.status)).c_str(), plan.path_length, plan.controls.size(),
              plan.expansions);
  if (plan.status != sbmpc::PlanStatus::success) return 1;
  // The replay of the controls is the trajectory, bit for bit.
  const auto& s = planner.settings();
  const auto replay = sbmpc::simulate(model, s.integrator, s.integration_step, plan.trajectory.front().state,
                                      plan.controls);
  if (replay.size() != plan.trajectory.size()) return 1;
  for (std::size_t k = 0; k < replay.size(); ++k)
    if (replay[k].state != plan.trajectory[k].state) return 1;
  return 0;
}
