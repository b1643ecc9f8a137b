#pragma once
/// \file Umbrella for the shipped vehicle models.
#include <sbmpc/models/concepts.hpp>
#include <sbmpc/models/kinematic2d.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>
#include <sbmpc/models/kinematic3d.hpp>
