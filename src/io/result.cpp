// Result and control-sequence files.
#include <cmath>
#include <limits>
#include <sbmpc/io/result.hpp>

#include "json_detail.hpp"

namespace sbmpc::io {

namespace {

using detail::fail;
using detail::index_path;
using detail::json;
using detail::member;
using detail::member_path;
using detail::required;
using ojson = nlohmann::ordered_json;

constexpr std::string_view result_format = "sbmpc-result/1";
/// Guard against absurd files (e.g. integration_step 1e-300): the replayed
/// trajectory holds one state per step.
constexpr long long max_total_steps = 10'000'000;

/// True if `duration` is a whole number (>= 0) of steps of `dt`.
bool whole_steps(double duration, double dt) {
  const double ratio = duration / dt;
  return std::abs(ratio - std::round(ratio)) <= 1e-9 * std::max(1.0, ratio);
}

std::vector<ControlRecord> parse_control_array(const json& doc, int input_dim, double dt,
                                               detail::Diagnostics* diag = nullptr) {
  const json& cs = required(doc, "", "controls");
  if (!cs.is_array()) fail("controls", "expected an array, got " + detail::type_word(cs));
  std::vector<ControlRecord> out;
  out.reserve(cs.size());
  double total_steps = 0.0;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const std::string path = index_path("controls", i);
    const json& c = cs[i];
    detail::require_object(c, path);
    if (diag != nullptr) detail::check_known_keys(c, path, {"t", "duration", "input"}, *diag);
    ControlRecord r;
    if (const json* t = member(c, "t")) r.t = detail::get_number(*t, member_path(path, "t"));
    const std::string dpath = member_path(path, "duration");
    r.duration = detail::get_number_at_least(required(c, path, "duration"), dpath, 0.0);
    if (!whole_steps(r.duration, dt))
      fail(dpath, "must be a whole multiple of integration_step (" + detail::num_text(dt) + ")");
    total_steps += std::round(r.duration / dt);
    if (total_steps > static_cast<double>(max_total_steps))
      fail(dpath, "more than " + std::to_string(max_total_steps) + " integration steps in total");
    r.input = detail::get_vector(required(c, path, "input"), member_path(path, "input"), input_dim);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

std::string_view to_string(ResultStatus s) {
  switch (s) {
    case ResultStatus::success:
      return "success";
    case ResultStatus::no_path:
      return "no_path";
    case ResultStatus::limit_reached:
      return "limit_reached";
    case ResultStatus::simulated:
      return "simulated";
  }
  return "unknown";
}

std::optional<ResultStatus> parse_result_status(std::string_view text) {
  for (auto s : {ResultStatus::success, ResultStatus::no_path, ResultStatus::limit_reached, ResultStatus::simulated})
    if (to_string(s) == text) return s;
  return std::nullopt;
}

ResultStatus to_result_status(PlanStatus s) {
  switch (s) {
    case PlanStatus::success:
      return ResultStatus::success;
    case PlanStatus::no_path:
      return ResultStatus::no_path;
    case PlanStatus::limit_reached:
      return ResultStatus::limit_reached;
  }
  return ResultStatus::no_path;
}

std::string_view to_string(ViolationKind k) {
  switch (k) {
    case ViolationKind::obstacle:
      return "obstacle";
    case ViolationKind::state_bounds:
      return "state_bounds";
    case ViolationKind::input_bounds:
      return "input_bounds";
  }
  return "unknown";
}

std::string result_to_json(const Result& r) {
  ojson j;
  j["format"] = result_format;
  j["scenario"] = r.scenario;
  j["model"] = r.model;
  j["status"] = std::string(to_string(r.status));
  j["integrator"] = std::string(to_string(r.integrator));
  j["integration_step"] = r.integration_step;
  j["cost"] = r.cost;
  j["path_length"] = r.path_length;
  j["planning_time_s"] = r.planning_time_s;
  j["expansions"] = r.expansions;
  j["nodes"] = r.nodes;
  j["refinements"] = r.refinements;
  j["controls"] = detail::controls_json(r.controls);
  j["trajectory"] = detail::trajectory_json(r.trajectory);
  if (r.simulation) {
    if (r.simulation->violation) {
      ojson v;
      v["t"] = r.simulation->violation->t;
      v["kind"] = std::string(to_string(r.simulation->violation->kind));
      j["violation"] = std::move(v);
    } else {
      j["violation"] = nullptr;
    }
    j["goal_reached"] = r.simulation->goal_reached;
  }
  return j.dump() + "\n";
}

void write_result(const Result& result, const std::filesystem::path& path) {
  detail::write_file_atomic(path, result_to_json(result));
}

Result parse_result(std::string_view text) {
  const json doc = detail::parse_document(text);
  detail::require_object(doc, "");
  Result r;
  if (const json* f = member(doc, "format")) {
    const std::string format = detail::get_string(*f, "format");
    if (format != result_format)
      fail("format", "unsupported format '" + format + "' (expected " + std::string(result_format) + ")");
  }
  r.scenario = detail::get_string(required(doc, "", "scenario"), "scenario");
  r.model = detail::get_string(required(doc, "", "model"), "model");
  int input_dim = 0, state_dim = 0;
  if (!with_model(r.model, [&](auto m) {
        input_dim = decltype(m)::type::input_dim;
        state_dim = decltype(m)::type::state_dim;
      }))
    fail("model", "unknown model '" + r.model + "'");
  const std::string status = detail::get_string(required(doc, "", "status"), "status");
  const auto st = parse_result_status(status);
  if (!st) fail("status", "unknown status '" + status + "'");
  r.status = *st;
  r.integrator = detail::get_integrator(required(doc, "", "integrator"), "integrator");
  r.integration_step = detail::get_positive_number(required(doc, "", "integration_step"), "integration_step");
  r.cost = detail::get_number(required(doc, "", "cost"), "cost");
  r.path_length = detail::get_number_at_least(required(doc, "", "path_length"), "path_length", 0.0);
  r.planning_time_s = detail::get_number_at_least(required(doc, "", "planning_time_s"), "planning_time_s", 0.0);
  constexpr long long big = std::numeric_limits<long long>::max();
  r.expansions = static_cast<std::size_t>(detail::get_integer(required(doc, "", "expansions"), "expansions", 0, big));
  r.nodes = static_cast<std::size_t>(detail::get_integer(required(doc, "", "nodes"), "nodes", 0, big));
  if (const json* v = member(doc, "refinements"))  // optional: added after sbmpc-result/1's first files
    r.refinements = static_cast<std::size_t>(detail::get_integer(*v, "refinements", 0, big));
  r.controls = parse_control_array(doc, input_dim, r.integration_step);
  const json& tr = required(doc, "", "trajectory");
  if (!tr.is_array()) fail("trajectory", "expected an array, got " + detail::type_word(tr));
  r.trajectory.reserve(tr.size());
  for (std::size_t i = 0; i < tr.size(); ++i) {
    const std::string path = index_path("trajectory", i);
    detail::require_object(tr[i], path);
    StateRecord p;
    p.t = detail::get_number(required(tr[i], path, "t"), member_path(path, "t"));
    p.state = detail::get_vector(required(tr[i], path, "state"), member_path(path, "state"), state_dim);
    r.trajectory.push_back(std::move(p));
  }
  if (r.status == ResultStatus::simulated) {
    SimulationReport sim;
    const json& v = required(doc, "", "violation");
    if (!v.is_null()) {
      detail::require_object(v, "violation");
      Violation viol;
      viol.t = detail::get_number(required(v, "violation", "t"), "violation.t");
      const std::string kind = detail::get_string(required(v, "violation", "kind"), "violation.kind");
      if (kind == "obstacle") {
        viol.kind = ViolationKind::obstacle;
      } else if (kind == "state_bounds") {
        viol.kind = ViolationKind::state_bounds;
      } else if (kind == "input_bounds") {
        viol.kind = ViolationKind::input_bounds;
      } else {
        fail("violation.kind", "unknown kind '" + kind + "' (expected obstacle, state_bounds or input_bounds)");
      }
      sim.violation = viol;
    }
    sim.goal_reached = detail::get_bool(required(doc, "", "goal_reached"), "goal_reached");
    r.simulation = sim;
  }
  return r;
}

Result load_result(const std::filesystem::path& path) { return parse_result(detail::read_text_file(path)); }

ControlSequence parse_controls(std::string_view text, int input_dim, const ParseOptions& options,
                               std::vector<ParseWarning>* warnings) {
  const json doc = detail::parse_document(text);
  detail::require_object(doc, "");
  detail::Diagnostics diag{options.strict, warnings};
  // A result (sbmpc-result/1) or a run file (sbmpc-run/1) is a controls file as it is.
  detail::check_known_keys(doc, "",
                           {"integrator", "integration_step", "controls", "format", "scenario", "model", "status",
                            "cost", "path_length", "planning_time_s", "expansions", "nodes", "refinements", "trajectory",
                            "violation", "goal_reached", "plant", "replans"},
                           diag);
  ControlSequence cs;
  cs.integrator = detail::get_integrator(required(doc, "", "integrator"), "integrator");
  cs.integration_step = detail::get_positive_number(required(doc, "", "integration_step"), "integration_step");
  cs.controls = parse_control_array(doc, input_dim, cs.integration_step, &diag);
  return cs;
}

ControlSequence load_controls(const std::filesystem::path& path, int input_dim, const ParseOptions& options,
                              std::vector<ParseWarning>* warnings) {
  return parse_controls(detail::read_text_file(path), input_dim, options, warnings);
}

}  // namespace sbmpc::io
