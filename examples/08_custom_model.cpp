// 08_custom_model: your own vehicle and collision checker with sbmpc::Sbmpo (core only, Eigen only).
// A surface boat whose speed and yaw rate follow their commands with first-order lags.
#include <sbmpc/core/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

using sbmpc::Vec;

// The model: the members sbmpc::DynamicsModel requires, plus two optional ones.
struct LagBoat {
  static constexpr int state_dim = 5;     // [x y psi u r]: position, heading, speed, yaw rate
  static constexpr int input_dim = 2;     // [u_cmd r_cmd]: commanded speed and yaw rate
  static constexpr int position_dim = 2;  // position(x) = (x, y)
  double tau_u = 2.0;                     // speed time constant [s]
  double tau_r = 1.0;                     // yaw-rate time constant [s]

  Vec<5> derivative(const Vec<5>& s, const Vec<2>& c) const {
    Vec<5> d;
    d << s[3] * std::cos(s[2]), s[3] * std::sin(s[2]), s[4], (c[0] - s[3]) / tau_u, (c[1] - s[4]) / tau_r;
    return d;
  }
  Vec<2> position(const Vec<5>& s) const { return s.head<2>(); }
  sbmpc::Bounds<5> default_state_bounds() const {  // a 70 m x 50 m harbour, speed 0-3 m/s, |r| <= 0.4 rad/s
    constexpr double two_pi = 2.0 * std::numbers::pi;
    return {Vec<5>(-10, -25, -two_pi, 0.0, -0.4), Vec<5>(60, 25, two_pi, 3.0, 0.4)};
  }
  sbmpc::Bounds<2> default_input_bounds() const { return {Vec<2>(0.0, -0.3), Vec<2>(3.0, 0.3)}; }

  // Optional: grid x and y only (one node per position cell whatever the heading and speeds).
  Vec<5> grid_resolution(double r) const { return Vec<5>(r, r, 0, 0, 0); }
  // Optional: the boat's own tuning (B samples, grid, integration step, control period, weights).
  sbmpc::Settings<5> default_settings() const {
    return {.branching = 15, .grid_resolution = grid_resolution(0.5), .integration_step = 0.1,
            .control_period = 2.0, .g_weight = 1.0, .h_weight = 1.0};
  }
};

// The world: circular buoys, each radius including the boat's clearance. CollisionChecker needs
// point_free(p) and segment_free(a, b) (the swept straight segment between two integration states).
struct Buoys {
  std::vector<Vec<2>> centres;
  double radius = 2.0;  // [m]
  bool point_free(const Vec<2>& p) const { return segment_free(p, p); }
  bool segment_free(const Vec<2>& a, const Vec<2>& b) const {
    for (const Vec<2>& c : centres) {
      const Vec<2> d = b - a;
      const double t = d.squaredNorm() > 0 ? std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      if ((a + t * d - c).norm() <= radius) return false;  // closest point of the segment to c
    }
    return true;
  }
};

int main() {
  const LagBoat boat;
  const Buoys buoys{{Vec<2>(12, 0), Vec<2>(22, 6), Vec<2>(30, -3), Vec<2>(38, 2)}};
  sbmpc::Sbmpo<LagBoat, Buoys> planner(boat, buoys);  // settings: boat.default_settings()
  const Vec<5> start(0, 0, 0, 0, 0);                  // at rest, heading east
  const auto problem = sbmpc::default_problem(boat, start, {Vec<2>(50, 0), 1.5});
  const auto plan = planner.plan(problem);

  // Replay the controls open loop: each node state of the search is reached bit for bit.
  const auto& s = planner.settings();
  const auto replay = sbmpc::simulate(boat, s.integrator, s.integration_step, start, plan.controls);
  bool exact = plan.node_states.size() == plan.controls.size() + 1;
  for (std::size_t k = 0, at = 0; exact && k < plan.node_states.size(); ++k) {
    exact = at < replay.size() && replay[at].state == plan.node_states[k];
    if (k < plan.controls.size()) at += std::size_t(sbmpc::steps_in(plan.controls[k].duration, s.integration_step));
  }
  const bool verified = static_cast<bool>(sbmpc::verify_plan(boat, buoys, problem, s, plan));

  std::printf("status %s, cost %.3f, path length %.3f m, %zu expansions, %zu controls\n",
              sbmpc::to_string(plan.status).data(), plan.cost, plan.path_length, plan.expansions, plan.controls.size());
  std::printf("replay exact: %s, verify_plan: %s\n", exact ? "yes" : "no", verified ? "passed" : "FAILED");
  return plan.status == sbmpc::PlanStatus::success && exact && verified ? 0 : 1;
}
