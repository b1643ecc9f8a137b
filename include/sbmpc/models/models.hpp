#pragma once
/// \file Umbrella for the shipped vehicle models.
#include <sbmpc/models/concepts.hpp>
#include <sbmpc/models/kinematic2d.hpp>
