#pragma once
/// \file Umbrella for the SBMPO search (no FCL, no I/O) and the layers below it.
#include <sbmpc/base/base.hpp>
#include <sbmpc/core/cost.hpp>
#include <sbmpc/core/indexed_heap.hpp>
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/core/pool.hpp>
#include <sbmpc/core/sbmpo.hpp>
#include <sbmpc/core/state_grid.hpp>
#include <sbmpc/core/verify.hpp>
#include <sbmpc/sampling/halton.hpp>
