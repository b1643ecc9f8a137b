#pragma once
/// \file Umbrella for the SBMPO core (no FCL, no I/O).
#include <sbmpc/core/cost.hpp>
#include <sbmpc/core/indexed_heap.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/core/sbmpo.hpp>
#include <sbmpc/core/state_grid.hpp>
#include <sbmpc/core/types.hpp>
#include <sbmpc/core/verify.hpp>
#include <sbmpc/sampling/halton.hpp>
