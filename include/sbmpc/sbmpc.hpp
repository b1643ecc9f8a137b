#pragma once
/// \file Umbrella header, layer by layer: the base vocabulary and concepts,
/// the sampler, the SBMPO search, the shipped models, the collision world and
/// the receding-horizon controller.
#include <sbmpc/base/base.hpp>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/control/control.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/models/models.hpp>
