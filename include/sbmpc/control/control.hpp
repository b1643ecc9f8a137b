#pragma once
/// \file Umbrella of the control layer: the receding-horizon controller
/// (Algorithm 1), the timed world of known and moving obstacles, the water
/// current adapter and the simulated closed loop.
#include <sbmpc/control/closed_loop.hpp>
#include <sbmpc/control/known_world.hpp>
#include <sbmpc/control/receding_horizon.hpp>
#include <sbmpc/models/in_current.hpp>
