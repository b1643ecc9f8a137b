#pragma once
/// \file Umbrella header: the SBMPO core, the shipped models and the collision world.
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/models.hpp>
#include <sbmpc/collision/world.hpp>
