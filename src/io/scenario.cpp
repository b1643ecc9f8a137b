// Scenario files: parsing into a TypedScenario of the named model, and writing
// from the typed values. The structure of the document (types, lengths,
// required fields) is checked here; shape values are checked by World::add
// and the problem by sbmpc::validate, both naming the field (make_scenario()).
#include <sbmpc/io/scenario.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <variant>

#include "closed_loop_fields.hpp"
#include "json_detail.hpp"

namespace sbmpc::io {

namespace {
/// The `model` names, generated from models::ShippedModels.
constexpr auto shipped_names = []<DynamicsModel... M>(models::ModelList<M...>) {
  return std::array<std::string_view, sizeof...(M)>{M::name...};
}(models::ShippedModels{});
}  // namespace

std::span<const std::string_view> model_names() { return shipped_names; }

std::string scenario_message(const ProblemError& e) {
  const std::string& f = e.field();
  for (const std::string_view top : {"start", "goal", "state_bounds", "input_bounds"})
    if (f.rfind(top, 0) == 0) return e.what();
  return std::string("planner.") + e.what();
}

const char* obstacle_kind(const collision::Obstacle& o) {
  return std::visit(
      [](const auto& s) -> const char* {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, collision::Sphere>) {
          return "sphere";
        } else if constexpr (std::is_same_v<T, collision::Box>) {
          return "box";
        } else if constexpr (std::is_same_v<T, collision::Polygon>) {
          return "polygon";
        } else {
          static_assert(std::is_same_v<T, collision::Heightmap>, "obstacle_kind: unhandled Obstacle alternative");
          return "heightmap";
        }
      },
      o);
}

// ============================================================================
// Parsing
// ============================================================================
namespace {

using detail::fail;
using detail::get_number;
using detail::index_path;
using detail::json;
using detail::member;
using detail::member_path;
using detail::num_text;
using detail::required;

constexpr std::string_view scenario_format = "sbmpc-scenario/1";

template <int N>
Vec<N> get_vec(const json& j, const std::string& path) {
  return Vec<N>(detail::get_vector(j, path, N));
}

template <int N>
Bounds<N> parse_bounds(const json& j, const std::string& path, detail::Diagnostics& diag) {
  detail::require_object(j, path);
  detail::check_known_keys(j, path, {"min", "max"}, diag);
  const std::string min_path = member_path(path, "min");
  const std::string max_path = member_path(path, "max");
  Bounds<N> b{Vec<N>(detail::get_bound_vector(required(j, path, "min"), min_path, N, -infinity)),
              Vec<N>(detail::get_bound_vector(required(j, path, "max"), max_path, N, infinity))};
  for (int i = 0; i < N; ++i) {
    if (b.min[i] > b.max[i]) {
      fail(index_path(min_path, static_cast<std::size_t>(i)),
           "greater than " + index_path(max_path, static_cast<std::size_t>(i)) + " (" + num_text(b.min[i]) + " > " +
               num_text(b.max[i]) + ")");
    }
  }
  return b;
}

/// Terrain: the structure (arrays of arrays of numbers); values and shape
/// (2 x 2 at least, equal rows, cell > 0, base) are World::add's checks.
collision::Heightmap parse_heightmap(const json& j, const std::string& path) {
  collision::Heightmap t;
  const Eigen::VectorXd origin = detail::get_vector(required(j, path, "origin"), member_path(path, "origin"), 2);
  t.origin = Eigen::Vector2d(origin[0], origin[1]);
  t.cell = get_number(required(j, path, "cell"), member_path(path, "cell"));
  const std::string dpath = member_path(path, "depths");
  const json& ds = required(j, path, "depths");
  if (!ds.is_array()) fail(dpath, "expected an array of rows of numbers, got " + detail::type_word(ds));
  if (ds.size() > collision::Heightmap::max_depths)
    fail(dpath, "more than " + std::to_string(collision::Heightmap::max_depths) + " rows");
  t.depths.reserve(ds.size());
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const json& row = ds[i];
    const std::string rpath = index_path(dpath, i);
    if (!row.is_array()) fail(rpath, "expected an array of numbers, got " + detail::type_word(row));
    t.depths.emplace_back();
    t.depths.back().reserve(row.size());
    for (std::size_t k = 0; k < row.size(); ++k) t.depths.back().push_back(get_number(row[k], index_path(rpath, k)));
  }
  if (const json* b = member(j, "base")) t.base = get_number(*b, member_path(path, "base"));
  return t;
}

collision::Obstacle parse_obstacle(const json& j, const std::string& path, int dim, detail::Diagnostics& diag) {
  detail::require_object(j, path);
  const std::string type = detail::get_string(required(j, path, "type"), member_path(path, "type"));
  // `hidden` and `velocity` are the closed-loop members (docs/scenario-format.md section 7).
  if (type == "sphere") detail::check_known_keys(j, path, {"type", "center", "radius", "hidden", "velocity"}, diag);
  if (type == "box") detail::check_known_keys(j, path, {"type", "center", "size", "yaw", "hidden", "velocity"}, diag);
  if (type == "polygon")
    detail::check_known_keys(j, path, {"type", "vertices", "z_range", "hidden", "velocity"}, diag);
  if (type == "heightmap")
    detail::check_known_keys(j, path, {"type", "origin", "cell", "depths", "base", "hidden", "velocity"}, diag);
  auto to3 = [dim](const Eigen::VectorXd& v) {
    return dim == 3 ? Eigen::Vector3d(v[0], v[1], v[2]) : Eigen::Vector3d(v[0], v[1], 0.0);
  };
  if (type == "sphere") {
    collision::Sphere s;
    s.center = to3(detail::get_vector(required(j, path, "center"), member_path(path, "center"), dim));
    s.radius = get_number(required(j, path, "radius"), member_path(path, "radius"));
    return s;
  }
  if (type == "box") {
    collision::Box b;
    b.center = to3(detail::get_vector(required(j, path, "center"), member_path(path, "center"), dim));
    b.size = to3(detail::get_vector(required(j, path, "size"), member_path(path, "size"), dim));
    if (const json* yaw = member(j, "yaw")) b.yaw = get_number(*yaw, member_path(path, "yaw"));
    return b;
  }
  if (type == "polygon") {
    collision::Polygon p;
    const std::string vpath = member_path(path, "vertices");
    const json& vs = required(j, path, "vertices");
    if (!vs.is_array()) fail(vpath, "expected an array of [x, y] vertices, got " + detail::type_word(vs));
    p.vertices.reserve(vs.size());
    for (std::size_t i = 0; i < vs.size(); ++i) {
      const Eigen::VectorXd v = detail::get_vector(vs[i], index_path(vpath, i), 2);
      p.vertices.emplace_back(v[0], v[1]);
    }
    p.z_min = -infinity;
    p.z_max = infinity;
    const json* zr = member(j, "z_range");
    const std::string zpath = member_path(path, "z_range");
    if (zr == nullptr && dim == 3) fail(zpath, "required field missing (3-D models)");
    if (zr != nullptr) {
      const Eigen::VectorXd z = detail::get_vector(*zr, zpath, 2);
      if (dim == 3) {
        p.z_min = z[0];
        p.z_max = z[1];
      } else if (z[0] > z[1]) {
        fail(zpath, "min greater than max (" + num_text(z[0]) + " > " + num_text(z[1]) + ")");
      }
    }
    return p;
  }
  if (type == "heightmap") {
    if (dim != 3) fail(member_path(path, "type"), "heightmap needs a 3-D model");  // before its fields (format 2.6)
    return parse_heightmap(j, path);
  }
  fail(member_path(path, "type"),
       "unknown obstacle type '" + type + "' (expected sphere, box, polygon or heightmap)");
}

/// `planner` over the model's defaults (Tables 4.2 / 4.7); values are validated
/// by sbmpc::validate in make_scenario().
template <DynamicsModel M>
Settings<M::state_dim> parse_planner(const json* j, const M& model, detail::Diagnostics& diag) {
  constexpr int S = M::state_dim;
  Settings<S> s = default_settings(model);
  if (j == nullptr) return s;
  const std::string path = "planner";
  detail::require_object(*j, path);
  detail::check_known_keys(*j, path,
                           {"branching", "grid_resolution", "integrator", "integration_step", "control_period",
                            "g_weight", "h_weight", "max_expansions", "time_limit", "max_graph_bytes",
                            "max_refinements", "stall_expansions"},
                           diag);
  auto field = [&](std::string_view key) -> std::pair<const json*, std::string> {
    return {member(*j, key), member_path(path, key)};
  };
  if (auto [v, p] = field("branching"); v)
    s.branching = static_cast<int>(detail::get_integer(*v, p, 1, std::numeric_limits<int>::max()));
  if (auto [v, p] = field("grid_resolution"); v) {
    if (v->is_number() || (v->is_array() && v->size() == 1)) {
      const double r = v->is_number() ? get_number(*v, p) : get_number((*v)[0], index_path(p, 0));
      if (!(r > 0.0)) fail(p, "must be > 0 (one number grids the model's position coordinates), got " + num_text(r));
      s.grid_resolution = default_grid_resolution(model, r);
    } else {
      if (!v->is_array() || v->size() != static_cast<std::size_t>(S))
        fail(p, "expected a number or an array of " + std::to_string(S) + " numbers" +
                    (v->is_array() ? ", got " + std::to_string(v->size()) : ", got " + detail::type_word(*v)));
      s.grid_resolution = get_vec<S>(*v, p);
    }
  }
  if (auto [v, p] = field("integrator"); v) s.integrator = detail::get_integrator(*v, p);
  if (auto [v, p] = field("integration_step"); v) s.integration_step = detail::get_positive_number(*v, p);
  if (auto [v, p] = field("control_period"); v) s.control_period = detail::get_positive_number(*v, p);
  if (auto [v, p] = field("g_weight"); v) s.g_weight = detail::get_number_at_least(*v, p, 0.0);
  if (auto [v, p] = field("h_weight"); v) s.h_weight = detail::get_number_at_least(*v, p, 0.0);
  if (auto [v, p] = field("max_expansions"); v)
    s.max_expansions = static_cast<std::size_t>(detail::get_integer(*v, p, 1, std::numeric_limits<long long>::max()));
  if (auto [v, p] = field("time_limit"); v) s.time_limit = get_number(*v, p);
  if (auto [v, p] = field("max_graph_bytes"); v)
    s.max_graph_bytes = static_cast<std::size_t>(detail::get_integer(*v, p, 1, std::numeric_limits<long long>::max()));
  if (auto [v, p] = field("max_refinements"); v) s.max_refinements = static_cast<int>(detail::get_integer(*v, p, 0, 30));
  if (auto [v, p] = field("stall_expansions"); v)
    s.stall_expansions = static_cast<std::size_t>(detail::get_integer(*v, p, 0, std::numeric_limits<long long>::max()));
  return s;
}

// ---- model_parameters: one binding per shipped model ----------------------

using ojson = nlohmann::ordered_json;

[[noreturn]] void unknown_parameter(const std::string& key, std::string_view model, std::string_view known) {
  fail(member_path("model_parameters", key),
       "unknown parameter of " + std::string(model) +
           (known.empty() ? std::string(" (it has none)") : " (known: " + std::string(known) + ")"));
}

/// Models without parameters accept only an empty object.
template <DynamicsModel M>
void parse_parameters(const json& j, M& /*model*/) {
  for (const auto& [key, value] : j.items()) unknown_parameter(key, M::name, "");
}
template <DynamicsModel M>
ojson parameters_json(const M& /*model*/) {
  return ojson::object();
}

/// `sampled_inputs` / `pinned_inputs` of both NPS AUV II models; true if `key` was one of them.
bool parse_sampling(const std::string& key, const json& value, models::NpsInputSampling& s) {
  const std::string path = member_path("model_parameters", key);
  if (key == "sampled_inputs") {
    if (!value.is_array() || value.size() != 5) fail(path, "expected an array of 5 booleans");
    for (std::size_t i = 0; i < 5; ++i) s.sampled[i] = detail::get_bool(value[i], index_path(path, i));
    return true;
  }
  if (key == "pinned_inputs") {
    s.pin = get_vec<5>(value, path);
    return true;
  }
  return false;
}
void sampling_json(const models::NpsInputSampling& s, const models::NpsInputSampling& defaults, ojson& j) {
  if (s.sampled != defaults.sampled) j["sampled_inputs"] = s.sampled;
  if (s.pin != defaults.pin) j["pinned_inputs"] = detail::to_json_array(s.pin);
}

void parse_parameters(const json& j, models::NpsAuv2Full& model) {
  models::NpsInputSampling sampling = model.input_sampling();
  for (const auto& [key, value] : j.items()) {
    if (parse_sampling(key, value, sampling)) continue;
    if (key == "inverse_mass") {
      const std::string path = member_path("model_parameters", key);
      const std::string v = detail::get_string(value, path);
      if (v == "mss_rounded") model = models::NpsAuv2Full(models::NpsAuv2Full::mss_rounded_inverse_mass());
      else if (v != "exact") fail(path, "expected \"exact\" or \"mss_rounded\", got '" + v + "'");
      continue;
    }
    unknown_parameter(key, models::NpsAuv2Full::name, "sampled_inputs, pinned_inputs, inverse_mass");
  }
  model.set_input_sampling(sampling);
}
ojson parameters_json(const models::NpsAuv2Full& model) {
  ojson j = ojson::object();
  const models::NpsAuv2Full defaults;
  sampling_json(model.input_sampling(), defaults.input_sampling(), j);
  if (model.inverse_mass() == models::NpsAuv2Full::mss_rounded_inverse_mass()) j["inverse_mass"] = "mss_rounded";
  return j;
}

/// The parameters of eqs. 2.27-2.29 by name.
constexpr std::array<std::pair<std::string_view, double models::NpsAuv2Decoupled::Params::*>, 17> decoupled_params{{
    {"cd", &models::NpsAuv2Decoupled::Params::cd},         {"alpha", &models::NpsAuv2Decoupled::Params::alpha},
    {"n0", &models::NpsAuv2Decoupled::Params::n0},         {"u0", &models::NpsAuv2Decoupled::Params::u0},
    {"m1", &models::NpsAuv2Decoupled::Params::m1},         {"m2", &models::NpsAuv2Decoupled::Params::m2},
    {"m3", &models::NpsAuv2Decoupled::Params::m3},         {"m4", &models::NpsAuv2Decoupled::Params::m4},
    {"y_v", &models::NpsAuv2Decoupled::Params::y_v},       {"y_r", &models::NpsAuv2Decoupled::Params::y_r},
    {"y_dr", &models::NpsAuv2Decoupled::Params::y_dr},     {"n_v", &models::NpsAuv2Decoupled::Params::n_v},
    {"n_r", &models::NpsAuv2Decoupled::Params::n_r},       {"n_dr", &models::NpsAuv2Decoupled::Params::n_dr},
    {"a_qq", &models::NpsAuv2Decoupled::Params::a_qq},     {"a_qtheta", &models::NpsAuv2Decoupled::Params::a_qtheta},
    {"b_q", &models::NpsAuv2Decoupled::Params::b_q},
}};

void parse_parameters(const json& j, models::NpsAuv2Decoupled& model) {
  models::NpsInputSampling sampling = model.input_sampling();
  models::NpsAuv2Decoupled::Params params = model.params();
  for (const auto& [key, value] : j.items()) {
    if (parse_sampling(key, value, sampling)) continue;
    const auto it = std::find_if(decoupled_params.begin(), decoupled_params.end(),
                                 [&key = key](const auto& p) { return p.first == key; });
    if (it == decoupled_params.end()) {
      std::string known = "sampled_inputs, pinned_inputs";
      for (const auto& p : decoupled_params) known += ", " + std::string(p.first);
      unknown_parameter(key, models::NpsAuv2Decoupled::name, known);
    }
    params.*(it->second) = get_number(value, member_path("model_parameters", key));
  }
  model = models::NpsAuv2Decoupled(params);
  model.set_input_sampling(sampling);
}
ojson parameters_json(const models::NpsAuv2Decoupled& model) {
  ojson j = ojson::object();
  const models::NpsAuv2Decoupled defaults;
  sampling_json(model.input_sampling(), defaults.input_sampling(), j);
  for (const auto& [name, member] : decoupled_params)
    if (model.params().*member != defaults.params().*member) j[std::string(name)] = model.params().*member;
  return j;
}

template <DynamicsModel M>
Scenario parse_typed(const json& doc, std::string name, detail::Diagnostics& diag) {
  constexpr int S = M::state_dim;
  constexpr int P = M::position_dim;
  TypedScenario<M> s;
  s.info.name = std::move(name);
  if (const json* mp = member(doc, "model_parameters")) {
    detail::require_object(*mp, "model_parameters");
    parse_parameters(*mp, s.model);
  }
  const json& start = required(doc, "", "start");
  detail::require_object(start, "start");
  detail::check_known_keys(start, "start", {"state"}, diag);
  s.problem.start = get_vec<S>(required(start, "start", "state"), "start.state");

  const json& goal = required(doc, "", "goal");
  detail::require_object(goal, "goal");
  detail::check_known_keys(goal, "goal", {"position", "radius"}, diag);
  s.problem.goal.position = get_vec<P>(required(goal, "goal", "position"), "goal.position");
  s.problem.goal.radius = detail::get_number_at_least(required(goal, "goal", "radius"), "goal.radius", 0.0);

  const json* sb = member(doc, "state_bounds");
  s.problem.state_bounds = sb ? parse_bounds<S>(*sb, "state_bounds", diag) : s.model.default_state_bounds();
  const json* ib = member(doc, "input_bounds");
  s.problem.input_bounds = ib ? parse_bounds<M::input_dim>(*ib, "input_bounds", diag) : s.model.default_input_bounds();

  if (const json* v = member(doc, "vehicle")) {
    detail::require_object(*v, "vehicle");
    detail::check_known_keys(*v, "vehicle", {"radius"}, diag);
    if (const json* r = member(*v, "radius"))
      s.info.vehicle_radius = detail::get_number_at_least(*r, "vehicle.radius", 0.0);
  }
  if (const json* obs = member(doc, "obstacles")) {
    if (!obs->is_array()) fail("obstacles", "expected an array, got " + detail::type_word(*obs));
    s.info.obstacles.reserve(obs->size());
    for (std::size_t i = 0; i < obs->size(); ++i)
      s.info.obstacles.push_back(parse_obstacle((*obs)[i], index_path("obstacles", i), P, diag));
  }
  s.settings = parse_planner(member(doc, "planner"), s.model, diag);
  s.loop = detail::parse_closed_loop<P, M>(doc, s.info.obstacles.size(), diag);
  return make_scenario(std::move(s));
}

}  // namespace

Scenario parse_scenario(std::string_view text, const ParseOptions& options, std::vector<ParseWarning>* warnings) {
  const json doc = detail::parse_document(text);
  detail::require_object(doc, "");
  detail::Diagnostics diag{options.strict, warnings};
  // `current`, `sensing`, `plant` and `loop` are the closed-loop members (section 7 of the format).
  detail::check_known_keys(doc, "",
                           {"format", "name", "model", "start", "goal", "state_bounds", "input_bounds", "vehicle",
                            "obstacles", "planner", "model_parameters", "current", "sensing", "plant", "loop"},
                           diag);
  if (const json* f = member(doc, "format")) {
    const std::string format = detail::get_string(*f, "format");
    if (format != scenario_format)
      fail("format", "unsupported format '" + format + "' (expected " + std::string(scenario_format) + ")");
  }
  std::string name;
  if (const json* n = member(doc, "name")) name = detail::get_string(*n, "name");
  const std::string model = detail::get_string(required(doc, "", "model"), "model");
  std::optional<Scenario> out;
  if (!with_model(model, [&](auto m) { out.emplace(parse_typed<typename decltype(m)::type>(doc, std::move(name), diag)); })) {
    std::string known;
    for (const std::string_view m : model_names()) known += (known.empty() ? "" : ", ") + std::string(m);
    fail("model", "unknown model '" + model + "' (expected one of " + known + ")");
  }
  return std::move(*out);
}

Scenario load_scenario(const std::filesystem::path& path, const ParseOptions& options,
                       std::vector<ParseWarning>* warnings) {
  Scenario s = parse_scenario(detail::read_text_file(path), options, warnings);
  if (s.info().name.empty()) s.info().name = path.stem().string();
  return s;
}

// ============================================================================
// Writing
// ============================================================================
namespace {

ojson obstacle_json(const collision::Obstacle& o, int dim) {
  auto head = [dim](const Eigen::Vector3d& v) {
    return dim == 3 ? detail::to_json_array(v) : detail::to_json_array(v.head<2>());
  };
  return std::visit(
      [&](const auto& s) -> ojson {
        using T = std::decay_t<decltype(s)>;
        ojson j;
        if constexpr (std::is_same_v<T, collision::Sphere>) {
          j["type"] = "sphere";
          j["center"] = head(s.center);
          j["radius"] = s.radius;
        } else if constexpr (std::is_same_v<T, collision::Box>) {
          j["type"] = "box";
          j["center"] = head(s.center);
          j["size"] = head(s.size);
          j["yaw"] = s.yaw;
        } else if constexpr (std::is_same_v<T, collision::Polygon>) {
          j["type"] = "polygon";
          auto vs = ojson::array();
          for (const auto& v : s.vertices) vs.push_back(ojson::array({v.x(), v.y()}));
          j["vertices"] = std::move(vs);
          if (dim == 3) j["z_range"] = ojson::array({s.z_min, s.z_max});
        } else {
          static_assert(std::is_same_v<T, collision::Heightmap>, "obstacle_json: unhandled Obstacle alternative");
          j["type"] = "heightmap";
          j["origin"] = ojson::array({s.origin.x(), s.origin.y()});
          j["cell"] = s.cell;
          auto rows = ojson::array();
          for (const auto& row : s.depths) {
            auto r = ojson::array();
            for (const double z : row) r.push_back(z);
            rows.push_back(std::move(r));
          }
          j["depths"] = std::move(rows);
          if (s.base) j["base"] = *s.base;  // absent: the default (lowest depth - 1 m)
        }
        return j;
      },
      o);
}

template <int N>
ojson bounds_json(const Bounds<N>& b) {
  ojson j;
  j["min"] = detail::to_json_array(b.min);
  j["max"] = detail::to_json_array(b.max);
  return j;
}

/// The planner fields that differ from the model's defaults.
template <DynamicsModel M>
ojson planner_json(const M& model, const Settings<M::state_dim>& s) {
  const Settings<M::state_dim> d = default_settings(model);
  ojson p = ojson::object();
  if (s.branching != d.branching) p["branching"] = s.branching;
  const auto& g = *s.grid_resolution;
  if (g != *d.grid_resolution) {
    // One number when the grid is the model's mapping of one resolution.
    double r = 0.0;
    for (int i = 0; i < g.size() && r == 0.0; ++i)
      if (g[i] > 0.0 && std::isfinite(g[i])) r = g[i];
    if (r > 0.0 && default_grid_resolution(model, r) == g) p["grid_resolution"] = r;
    else p["grid_resolution"] = detail::to_json_array(g);
  }
  if (s.integrator != d.integrator) p["integrator"] = std::string(to_string(s.integrator));
  if (s.integration_step != d.integration_step) p["integration_step"] = s.integration_step;
  if (s.control_period != d.control_period) p["control_period"] = s.control_period;
  if (s.g_weight != d.g_weight) p["g_weight"] = s.g_weight;
  if (s.h_weight != d.h_weight) p["h_weight"] = s.h_weight;
  if (s.max_expansions != d.max_expansions) p["max_expansions"] = s.max_expansions;
  if (s.time_limit != d.time_limit) p["time_limit"] = s.time_limit;
  if (s.max_graph_bytes != d.max_graph_bytes) p["max_graph_bytes"] = s.max_graph_bytes;
  if (s.max_refinements != d.max_refinements) p["max_refinements"] = s.max_refinements;
  if (s.stall_expansions != d.stall_expansions) p["stall_expansions"] = s.stall_expansions;
  return p;
}

template <DynamicsModel M>
std::string typed_to_json(const TypedScenario<M>& s) {
  ojson j;
  j["format"] = scenario_format;
  if (!s.info.name.empty()) j["name"] = s.info.name;
  j["model"] = M::name;
  if (ojson mp = parameters_json(s.model); !mp.empty()) j["model_parameters"] = std::move(mp);
  j["start"]["state"] = detail::to_json_array(s.problem.start);
  j["goal"]["position"] = detail::to_json_array(s.problem.goal.position);
  j["goal"]["radius"] = s.problem.goal.radius;
  j["state_bounds"] = bounds_json(s.problem.state_bounds);
  j["input_bounds"] = bounds_json(s.problem.input_bounds);
  j["vehicle"]["radius"] = s.info.vehicle_radius;
  auto obs = ojson::array();
  for (const auto& o : s.info.obstacles) obs.push_back(obstacle_json(o, M::position_dim));
  j["obstacles"] = std::move(obs);
  j["planner"] = planner_json(s.model, s.settings);
  detail::closed_loop_json(s.loop, j);
  return j.dump() + "\n";
}

}  // namespace

std::string scenario_to_json(const Scenario& scenario) {
  return scenario.visit([](const auto& s) { return typed_to_json(s); });
}

void write_scenario(const Scenario& scenario, const std::filesystem::path& path) {
  detail::write_file_atomic(path, scenario_to_json(scenario));
}

}  // namespace sbmpc::io
