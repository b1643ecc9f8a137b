// The README's library example, built against the installed package.
#include <sbmpc/sbmpc.hpp>

#include <cstdio>

int main() {
  using namespace sbmpc;
  const models::Kinematic2D auv;                                   // eq. 4.1
  collision::World world(/*dimension=*/2);
  world.add(collision::Sphere{{8.0, 9.0, 0.0}, 2.0});
  world.add(collision::Box{{14.0, 12.0, 0.0}, {1.0, 6.0, 1.0}, /*yaw=*/0.4});

  Settings<3> settings;                                            // Table 4.2 defaults
  settings.grid_resolution = default_grid_resolution(auv, 0.1);    // 0.1 m grid in x, y
  Sbmpo<models::Kinematic2D, collision::World> planner(auv, world, settings);

  const auto plan = planner.plan({.start = {0.0, 0.0, 0.0},
                                  .goal = {.position = {20.0, 20.0}, .radius = 0.5},
                                  .state_bounds = auv.default_state_bounds(),
                                  .input_bounds = auv.default_input_bounds()});
  std::printf("%s: %.2f m in %zu controls, %zu expansions\n", std::string(to_string(plan.status)).c_str(),
              plan.path_length, plan.controls.size(), plan.expansions);
  // Replaying the controls reproduces plan.trajectory exactly:
  const auto replay = simulate(auv, settings.integrator, settings.integration_step, Vec<3>(0, 0, 0), plan.controls);
  return plan.status == PlanStatus::success && replay.back().state == plan.trajectory.back().state ? 0 : 1;
}
