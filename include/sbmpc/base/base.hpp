#pragma once
/// \file Umbrella for the base layer: the vocabulary types (vectors, bounds,
/// settings, plans) and every concept a model, collision checker, cost or
/// heuristic must satisfy. Every other folder of include/sbmpc/ stands on it:
///   base  <-  sampling, models, collision  <-  core (the search)  <-  io
#include <sbmpc/base/collision.hpp>
#include <sbmpc/base/cost.hpp>
#include <sbmpc/base/model.hpp>
#include <sbmpc/base/prefetch.hpp>
#include <sbmpc/base/problem.hpp>
#include <sbmpc/base/sin_cos.hpp>
#include <sbmpc/base/types.hpp>
