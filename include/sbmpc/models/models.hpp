#pragma once
/// \file
/// The shipped vehicle models and the one list that names them. Everything
/// that handles "any shipped model" (the scenario parser, the command line,
/// the contract tests) is generated from ShippedModels; adding a model is
/// writing its header and appending it here.
#include <sbmpc/base/model.hpp>
#include <sbmpc/models/kinematic2d.hpp>
#include <sbmpc/models/kinematic3d.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>

#include <cstddef>
#include <tuple>

namespace sbmpc::models {

/// A compile-time list of model types.
template <DynamicsModel... M>
struct ModelList {
  static constexpr std::size_t size = sizeof...(M);
  using Tuple = std::tuple<M...>;  ///< e.g. for Catch2's TEMPLATE_LIST_TEST_CASE
};

/// The models of this library, in the scenario format's order (`model` names:
/// kinematic2d, kinematic3d, nps_auv2_decoupled, nps_auv2_full).
using ShippedModels = ModelList<Kinematic2D, Kinematic3D, NpsAuv2Decoupled, NpsAuv2Full>;

}  // namespace sbmpc::models
