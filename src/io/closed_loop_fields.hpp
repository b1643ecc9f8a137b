#pragma once
// Private: the closed-loop members of a scenario file (docs/scenario-format.md,
// section 7): parsed into ClosedLoopSpec<P> and written back. Used by scenario.cpp.
#include <limits>
#include <nlohmann/json.hpp>
#include <sbmpc/io/scenario.hpp>
#include <string>

#include "json_detail.hpp"

namespace sbmpc::io::detail {

template <int P>
Current<P> parse_current(const json& j, Diagnostics& diag) {
  require_object(j, "current");
  check_known_keys(j, "current", {"velocity", "gradient"}, diag);
  Current<P> c;
  c.velocity = Vec<P>(get_vector(required(j, "current", "velocity"), "current.velocity", P));
  if (const json* g = member(j, "gradient")) {
    if (!g->is_array() || g->size() != static_cast<std::size_t>(P))
      fail("current.gradient", "expected an array of " + std::to_string(P) + " rows of " + std::to_string(P) + " numbers");
    for (int r = 0; r < P; ++r)
      c.gradient.row(r) =
          get_vector((*g)[static_cast<std::size_t>(r)], index_path("current.gradient", static_cast<std::size_t>(r)), P)
              .transpose();
  }
  return c;
}

/// The closed-loop members of `doc` for a scenario of model `model` with
/// `obstacles` obstacles (ShippedModels names the possible plants).
template <int P, class Model>
ClosedLoopSpec<P> parse_closed_loop(const json& doc, std::size_t obstacles, Diagnostics& diag) {
  ClosedLoopSpec<P> spec;
  spec.hidden.assign(obstacles, false);
  spec.velocity.assign(obstacles, Vec<P>::Zero());
  if (const json* c = member(doc, "current")) spec.current = parse_current<P>(*c, diag);
  if (const json* s = member(doc, "sensing")) {
    require_object(*s, "sensing");
    check_known_keys(*s, "sensing", {"range"}, diag);
    spec.sensing_range = get_number_at_least(required(*s, "sensing", "range"), "sensing.range", 0.0);
  }
  if (const json* obs = member(doc, "obstacles")) {
    for (std::size_t i = 0; i < obstacles; ++i) {
      const json& o = (*obs)[i];
      const std::string path = index_path("obstacles", i);
      if (const json* h = member(o, "hidden")) spec.hidden[i] = get_bool(*h, member_path(path, "hidden"));
      if (const json* v = member(o, "velocity")) {
        spec.velocity[i] = Vec<P>(get_vector(*v, member_path(path, "velocity"), P));
        if (!spec.velocity[i].isZero(0.0) && get_string(required(o, path, "type"), member_path(path, "type")) == "heightmap")
          fail(member_path(path, "velocity"), "a heightmap cannot move");
      }
    }
  }
  if (const json* p = member(doc, "plant")) {
    require_object(*p, "plant");
    check_known_keys(*p, "plant", {"model", "perturbation"}, diag);
    if (const json* m = member(*p, "model")) {
      const std::string name = get_string(*m, "plant.model");
      bool layout = false;
      if (!with_model(name, [&](auto t) {
            using Plant = typename decltype(t)::type;
            layout = Plant::state_dim == Model::state_dim && Plant::input_dim == Model::input_dim &&
                     Plant::position_dim == Model::position_dim;
          }))
        fail("plant.model", "unknown model '" + name + "'");
      if (!layout)
        fail("plant.model", "'" + name + "' does not share the state and input layout of " + std::string(Model::name));
      spec.plant = name;
    }
    if (const json* q = member(*p, "perturbation")) {
      require_object(*q, "plant.perturbation");
      check_known_keys(*q, "plant.perturbation", {"seed", "scale"}, diag);
      PlantPerturbation pp;
      pp.seed = static_cast<std::uint64_t>(
          get_integer(required(*q, "plant.perturbation", "seed"), "plant.perturbation.seed", 0,
                      std::numeric_limits<long long>::max()));
      pp.scale = get_number_at_least(required(*q, "plant.perturbation", "scale"), "plant.perturbation.scale", 0.0);
      if (pp.scale >= 1.0) fail("plant.perturbation.scale", "must be < 1 (a coefficient must keep its sign)");
      const std::string plant = spec.plant.value_or(std::string(Model::name));
      if (plant != "nps_auv2_decoupled" && plant != "nps_auv2_full")
        fail("plant.perturbation", "the plant " + plant + " has no coefficients to perturb");
      spec.perturbation = pp;
    }
  }
  if (const json* l = member(doc, "loop")) {
    require_object(*l, "loop");
    check_known_keys(*l, "loop",
                     {"max_time", "replan_budget", "replan_expansions", "replan_period", "clearance",
                      "estimate_current", "predict_motion", "reuse", "reroot_tolerance"},
                     diag);
    LoopTuning& t = spec.tuning;
    if (const json* v = member(*l, "max_time")) spec.max_time = get_positive_number(*v, "loop.max_time");
    if (const json* v = member(*l, "replan_budget")) t.replan_budget = get_positive_number(*v, "loop.replan_budget");
    if (const json* v = member(*l, "replan_expansions"))
      t.replan_expansions = static_cast<std::size_t>(
          get_integer(*v, "loop.replan_expansions", 1, std::numeric_limits<long long>::max()));
    if (const json* v = member(*l, "replan_period")) t.replan_period = get_positive_number(*v, "loop.replan_period");
    if (const json* v = member(*l, "clearance")) t.clearance = get_number_at_least(*v, "loop.clearance", 0.0);
    if (const json* v = member(*l, "estimate_current")) t.estimate_current = get_bool(*v, "loop.estimate_current");
    if (const json* v = member(*l, "predict_motion")) t.predict_motion = get_bool(*v, "loop.predict_motion");
    if (const json* v = member(*l, "reuse")) t.reuse = get_bool(*v, "loop.reuse");
    if (const json* v = member(*l, "reroot_tolerance"))
      t.reroot_tolerance = get_number_at_least(*v, "loop.reroot_tolerance", 0.0);
  }
  return spec;
}

/// Write the given closed-loop members into the scenario document `j`
/// (whose `obstacles` array is already written, in the same order).
template <int P>
void closed_loop_json(const ClosedLoopSpec<P>& spec, nlohmann::ordered_json& j) {
  using ojson = nlohmann::ordered_json;
  if (spec.current) {
    j["current"]["velocity"] = to_json_array(spec.current->velocity);
    if (!spec.current->gradient.isZero(0.0)) {
      ojson rows = ojson::array();
      for (int r = 0; r < P; ++r) rows.push_back(to_json_array(Vec<P>(spec.current->gradient.row(r).transpose())));
      j["current"]["gradient"] = std::move(rows);
    }
  }
  if (spec.sensing_range) j["sensing"]["range"] = *spec.sensing_range;
  ojson& obs = j["obstacles"];
  for (std::size_t i = 0; i < obs.size() && i < spec.hidden.size(); ++i) {
    if (spec.hidden[i]) obs[i]["hidden"] = true;
    if (!spec.velocity[i].isZero(0.0)) obs[i]["velocity"] = to_json_array(spec.velocity[i]);
  }
  if (spec.plant) j["plant"]["model"] = *spec.plant;
  if (spec.perturbation) {
    j["plant"]["perturbation"]["seed"] = spec.perturbation->seed;
    j["plant"]["perturbation"]["scale"] = spec.perturbation->scale;
  }
  const LoopTuning& t = spec.tuning;
  if (spec.max_time) j["loop"]["max_time"] = *spec.max_time;
  if (t.replan_budget) j["loop"]["replan_budget"] = *t.replan_budget;
  if (t.replan_expansions) j["loop"]["replan_expansions"] = *t.replan_expansions;
  if (t.replan_period) j["loop"]["replan_period"] = *t.replan_period;
  if (t.clearance) j["loop"]["clearance"] = *t.clearance;
  if (t.estimate_current) j["loop"]["estimate_current"] = *t.estimate_current;
  if (t.predict_motion) j["loop"]["predict_motion"] = *t.predict_motion;
  if (t.reuse) j["loop"]["reuse"] = *t.reuse;
  if (t.reroot_tolerance) j["loop"]["reroot_tolerance"] = *t.reroot_tolerance;
}

}  // namespace sbmpc::io::detail
