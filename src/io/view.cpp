// `sbmpc view`: a scenario plus result / run documents as one self-contained
// HTML page (sbmpc/io/view.hpp). The typed scenario and the validated
// overlays become a scene document (JSON) the page's script (src/io/view/viewer.js)
// draws with three.js; the scripts are embedded at build time
// (generated/view_assets.cpp, cmake/embed_text.cmake).
#include <sbmpc/io/result.hpp>
#include <sbmpc/io/view.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>

#include "json_detail.hpp"

namespace sbmpc::io {

namespace detail {
// generated/view_assets.cpp
std::string embedded_three();
std::string embedded_orbit_controls();
std::string embedded_viewer_js();
std::string embedded_viewer_css();
}  // namespace detail

namespace {

using detail::json;
using ojson = nlohmann::ordered_json;

/// A number, or null when it is not finite (an unbounded state bound).
ojson num(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

/// Three numbers; a 2-D position gets z = 0.
template <class V>
ojson xyz(const V& p) {
  ojson a = ojson::array();
  for (int i = 0; i < 3; ++i) a.push_back(i < p.size() ? num(p[i]) : ojson(0.0));
  return a;
}

/// The attitude (phi, theta, psi) [rad] of a state of model M (docs section 2.2):
/// kinematic2d has the heading psi only (state[2]); kinematic3d state[3..5];
/// the NPS AUV II models state[9..11].
template <DynamicsModel M>
Eigen::Vector3d attitude(const typename M::State& x) {
  if constexpr (std::is_same_v<M, models::Kinematic2D>) {
    return {0.0, 0.0, x[2]};
  } else if constexpr (std::is_same_v<M, models::Kinematic3D>) {
    return x.template segment<3>(3);
  } else {
    static_assert(std::is_same_v<M, models::NpsAuv2Decoupled> || std::is_same_v<M, models::NpsAuv2Full>,
                  "attitude(): add the new shipped model's Euler angles");
    return x.template segment<3>(9);
  }
}

ojson obstacle_json(const collision::Obstacle& o, int dim) {
  ojson j;
  j["type"] = obstacle_kind(o);
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, collision::Sphere>) {
          j["center"] = xyz(dim == 2 ? Eigen::Vector3d(v.center.x(), v.center.y(), 0.0) : v.center);
          j["radius"] = v.radius;
        } else if constexpr (std::is_same_v<T, collision::Box>) {
          j["center"] = xyz(dim == 2 ? Eigen::Vector3d(v.center.x(), v.center.y(), 0.0) : v.center);
          j["size"] = xyz(dim == 2 ? Eigen::Vector3d(v.size.x(), v.size.y(), 0.0) : v.size);
          j["yaw"] = v.yaw;
        } else if constexpr (std::is_same_v<T, collision::Polygon>) {
          ojson vs = ojson::array();
          for (const auto& p : v.vertices) vs.push_back({p.x(), p.y()});
          j["vertices"] = std::move(vs);
          // 2-D: an infinite prism (null z range; the page draws a finite one).
          j["z_range"] = dim == 2 ? ojson{nullptr, nullptr} : ojson{num(v.z_min), num(v.z_max)};
        } else {
          static_assert(std::is_same_v<T, collision::Heightmap>);
          // The surface at grid points; a grid larger than 513 x 513 is drawn
          // from every k-th row and column (and the last ones).
          const std::size_t rows = v.depths.size();
          const std::size_t cols = rows == 0 ? 0 : v.depths[0].size();
          const std::size_t k = std::max<std::size_t>(1, (std::max(rows, cols) + 511) / 512);
          auto pick = [k](std::size_t n) {
            std::vector<std::size_t> idx;
            for (std::size_t i = 0; i < n; i += k) idx.push_back(i);
            if (n > 0 && idx.back() != n - 1) idx.push_back(n - 1);
            return idx;
          };
          const auto ri = pick(rows), ci = pick(cols);
          ojson xs = ojson::array(), ys = ojson::array(), zs = ojson::array();
          for (std::size_t c : ci) xs.push_back(v.origin.x() + static_cast<double>(c) * v.cell);
          for (std::size_t r : ri) {
            ys.push_back(v.origin.y() + static_cast<double>(r) * v.cell);
            ojson row = ojson::array();
            for (std::size_t c : ci) row.push_back(v.depths[r][c]);
            zs.push_back(std::move(row));
          }
          j["origin"] = {v.origin.x(), v.origin.y()};
          j["cell"] = v.cell;
          j["rows"] = rows;
          j["cols"] = cols;
          j["x"] = std::move(xs);
          j["y"] = std::move(ys);
          j["z"] = std::move(zs);
          j["base"] = v.resolved_base();
        }
      },
      o);
  return j;
}

/// `label: what` as the overlay's error.
[[noreturn]] void overlay_fail(const std::string& label, const std::string& what) {
  throw ScenarioError(label + ": " + what);
}

/// The path of a state sequence: times, positions (3 numbers), attitudes.
template <DynamicsModel M, class States>
void put_path(ojson& o, const M& model, const States& states) {
  ojson t = ojson::array(), p = ojson::array(), a = ojson::array();
  for (const auto& [time, state] : states) {
    const typename M::State x = state;  // dimension checked by the caller
    t.push_back(time);
    p.push_back(xyz(model.position(x)));
    a.push_back(xyz(attitude<M>(x)));
  }
  o["t"] = std::move(t);
  o["position"] = std::move(p);
  o["attitude"] = std::move(a);
}

/// A result overlay, read with parse_result().
template <DynamicsModel M>
ojson result_overlay(const TypedScenario<M>& s, const ViewOverlay& ov) {
  Result r;
  try {
    r = parse_result(ov.json);
  } catch (const ScenarioError& e) {
    overlay_fail(ov.label, e.what());
  }
  if (r.model != M::name)
    overlay_fail(ov.label, "model: the result is for model '" + r.model + "', the scenario's model is '" +
                               std::string(M::name) + "'");
  ojson o;
  o["label"] = ov.label;
  o["kind"] = "result";
  o["scenario"] = r.scenario;
  o["status"] = std::string(to_string(r.status));
  o["cost"] = r.cost;
  o["path_length"] = r.path_length;
  o["planning_time_s"] = r.planning_time_s;
  o["expansions"] = r.expansions;
  std::vector<std::pair<double, Eigen::VectorXd>> states;
  states.reserve(r.trajectory.size());
  for (const auto& e : r.trajectory) states.emplace_back(e.t, e.state);
  put_path(o, s.model, states);
  return o;
}

/// A run overlay: `format`, `model`, `status`, `trajectory`, `path_length`,
/// `replans` (t, status, optional mode, optional horizon) and `revealed`, checked.
template <DynamicsModel M>
ojson run_overlay(const TypedScenario<M>& s, const ViewOverlay& ov, const json& doc) {
  constexpr int P = M::position_dim;
  ojson o;
  try {
    using detail::fail;
    using detail::get_number;
    using detail::get_string;
    using detail::index_path;
    using detail::required;
    const std::string model = get_string(required(doc, "", "model"), "model");
    if (model != M::name)
      fail("model", "the run is for model '" + model + "', the scenario's model is '" + std::string(M::name) + "'");
    o["label"] = ov.label;
    o["kind"] = "run";
    o["scenario"] = get_string(required(doc, "", "scenario"), "scenario");
    o["plant"] = get_string(required(doc, "", "plant"), "plant");
    o["status"] = get_string(required(doc, "", "status"), "status");
    o["cost"] = nullptr;  // a run has no planner cost
    o["path_length"] = detail::get_number_at_least(required(doc, "", "path_length"), "path_length", 0.0);

    const json& tr = required(doc, "", "trajectory");
    if (!tr.is_array()) fail("trajectory", "expected an array, got " + detail::type_word(tr));
    std::vector<std::pair<double, Eigen::VectorXd>> states;
    states.reserve(tr.size());
    double last_t = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < tr.size(); ++i) {
      const std::string at = index_path("trajectory", i);
      detail::require_object(tr[i], at);
      const double t = get_number(required(tr[i], at, "t"), at + ".t");
      if (t < last_t) fail(at + ".t", "times must not decrease, got " + detail::num_text(t) + " after " +
                                          detail::num_text(last_t));
      last_t = t;
      states.emplace_back(t, detail::get_vector(required(tr[i], at, "state"), at + ".state", M::state_dim));
    }
    put_path(o, s.model, states);

    const json& rp = required(doc, "", "replans");
    if (!rp.is_array()) fail("replans", "expected an array, got " + detail::type_word(rp));
    ojson replans = ojson::array();
    double planning = 0.0;
    for (std::size_t i = 0; i < rp.size(); ++i) {
      const std::string at = index_path("replans", i);
      detail::require_object(rp[i], at);
      ojson e;
      e["t"] = get_number(required(rp[i], at, "t"), at + ".t");
      e["status"] = get_string(required(rp[i], at, "status"), at + ".status");
      planning += detail::get_number_at_least(required(rp[i], at, "planning_time_s"), at + ".planning_time_s", 0.0);
      if (const json* m = detail::member(rp[i], "mode")) e["mode"] = get_string(*m, at + ".mode");
      ojson h = ojson::array();
      if (const json* hz = detail::member(rp[i], "horizon")) {
        if (!hz->is_array()) fail(at + ".horizon", "expected an array, got " + detail::type_word(*hz));
        for (std::size_t k = 0; k < hz->size(); ++k)
          h.push_back(xyz(detail::get_vector((*hz)[k], index_path(at + ".horizon", k), P)));
      }
      e["horizon"] = std::move(h);
      replans.push_back(std::move(e));
    }
    o["planning_time_s"] = planning;  // the sum over the replans
    o["replans"] = std::move(replans);

    ojson revealed = ojson::array();
    if (const json* rv = detail::member(doc, "revealed")) {
      if (!rv->is_array()) fail("revealed", "expected an array, got " + detail::type_word(*rv));
      const auto n = static_cast<long long>(s.info.obstacles.size());
      for (std::size_t i = 0; i < rv->size(); ++i) {
        const std::string at = index_path("revealed", i);
        detail::require_object((*rv)[i], at);
        if (n == 0) fail(at + ".obstacle", "the scenario has no obstacles");
        const long long k = detail::get_integer(required((*rv)[i], at, "obstacle"), at + ".obstacle", 0, n - 1);
        revealed.push_back({{"obstacle", k}, {"t", get_number(required((*rv)[i], at, "t"), at + ".t")}});
      }
    }
    o["revealed"] = std::move(revealed);
  } catch (const ScenarioError& e) {
    overlay_fail(ov.label, e.what());
  }
  return o;
}

template <DynamicsModel M>
ojson overlay_json(const TypedScenario<M>& s, const ViewOverlay& ov) {
  json doc;
  try {
    doc = detail::parse_document(ov.json);
    detail::require_object(doc, "");
  } catch (const ScenarioError& e) {
    overlay_fail(ov.label, e.what());
  }
  const json* f = detail::member(doc, "format");
  if (f != nullptr && f->is_string() && f->get<std::string>() == "sbmpc-run/1") return run_overlay(s, ov, doc);
  if (f != nullptr && !(f->is_string() && f->get<std::string>() == "sbmpc-result/1")) {
    const std::string got = f->is_string() ? "'" + f->get<std::string>() + "'" : detail::type_word(*f);
    overlay_fail(ov.label, "format: expected \"sbmpc-result/1\" or \"sbmpc-run/1\", got " + got);
  }
  return result_overlay(s, ov);  // a result (also one without `format`, as parse_result reads it)
}

template <DynamicsModel M>
ojson scene_json(const TypedScenario<M>& s, const std::vector<ViewOverlay>& overlays) {
  constexpr int P = M::position_dim;
  constexpr int A = M::position_at;
  ojson j;
  j["format"] = "sbmpc-view-scene/1";
  j["scenario"] = s.info.name;
  j["model"] = M::name;
  j["dimension"] = P;
  // kinematic3d reads z as up (depths negative); the NPS models' NED numbers
  // (z down) are drawn as written, z upward, like examples/plot_paths_3d.py.
  j["z_label"] = P == 2 ? "" : (A == 0 ? "z [m] (up)" : "z [m] (NED numbers, + down; drawn upward)");
  ojson bmin = ojson::array(), bmax = ojson::array();
  for (int i = 0; i < 3; ++i) {
    bmin.push_back(i < P ? num(s.problem.state_bounds.min[A + i]) : ojson(0.0));
    bmax.push_back(i < P ? num(s.problem.state_bounds.max[A + i]) : ojson(0.0));
  }
  j["bounds"] = {{"min", std::move(bmin)}, {"max", std::move(bmax)}};
  j["start"] = {{"position", xyz(s.model.position(s.problem.start))}, {"attitude", xyz(attitude<M>(s.problem.start))}};
  j["goal"] = {{"center", xyz(s.problem.goal.position)}, {"radius", s.problem.goal.radius}};
  j["vehicle_radius"] = s.info.vehicle_radius;
  ojson obs = ojson::array();
  const bool sensing = s.loop.sensing_range.has_value();
  for (std::size_t i = 0; i < s.info.obstacles.size(); ++i) {
    ojson o = obstacle_json(s.info.obstacles[i], P);
    o["hidden"] = sensing && s.loop.hidden[i];  // as control::LoopWorld: nothing is hidden without sensing
    o["velocity"] = xyz(s.loop.velocity[i]);
    obs.push_back(std::move(o));
  }
  j["obstacles"] = std::move(obs);
  j["sensing_range"] = sensing ? ojson(*s.loop.sensing_range) : ojson(nullptr);
  ojson ovs = ojson::array();
  for (const auto& ov : overlays) ovs.push_back(overlay_json(s, ov));
  j["overlays"] = std::move(ovs);
  return j;
}

void replace_all(std::string& s, std::string_view from, std::string_view to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
}

std::string html_text(std::string s) {
  replace_all(s, "&", "&amp;");
  replace_all(s, "<", "&lt;");
  replace_all(s, ">", "&gt;");
  return s;
}

}  // namespace

ViewOverlay read_overlay(const std::filesystem::path& path, std::string label) {
  if (label.empty()) label = path.string();
  try {
    return {label, detail::read_text_file(path)};
  } catch (const ScenarioError& e) {
    overlay_fail(label, e.what());
  }
}

std::string view_scene_json(const Scenario& scenario, const std::vector<ViewOverlay>& overlays) {
  std::string text = scenario.visit([&](const auto& s) { return scene_json(s, overlays); }).dump();
  // Inside <script>: no '<' at all ("</script>", "<!--"); '<' only occurs in strings, as \u003c.
  replace_all(text, "<", "\\u003c");
  return text;
}

std::string view_html(const Scenario& scenario, const std::vector<ViewOverlay>& overlays) {
  const std::string scene = view_scene_json(scenario, overlays);
  std::string h;
  h.reserve(scene.size() + 1'000'000);
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<meta name=\"generator\" content=\"sbmpc view\">\n<title>sbmpc view: " + html_text(scenario.name()) +
       "</title>\n<style>\n";
  h += detail::embedded_viewer_css();
  h += "</style>\n</head>\n<body data-view-status=\"loading\">\n";
  // Recorded before anything else runs: every error (also in three.js) ends up in the DOM.
  h += "<script>\n"
       "(function () {\n"
       "  function record(msg) {\n"
       "    var b = document.body; var list = b.dataset.viewErrors ? b.dataset.viewErrors + '\\n' : '';\n"
       "    b.dataset.viewErrors = list + msg; b.dataset.viewStatus = 'error: ' + msg;\n"
       "    var e = document.getElementById('view-error');\n"
       "    if (e) { e.textContent = 'Error: ' + msg; e.hidden = false; }\n"
       "  }\n"
       "  window.sbmpcRecordError = record;\n"
       "  window.addEventListener('error', function (ev) {\n"
       "    record((ev.message || 'error') + (ev.lineno ? ' (line ' + ev.lineno + ')' : ''));\n"
       "  });\n"
       "  window.addEventListener('unhandledrejection', function (ev) {\n"
       "    record('unhandled rejection: ' + (ev.reason && ev.reason.message ? ev.reason.message : ev.reason));\n"
       "  });\n"
       "})();\n"
       "</script>\n";
  h += "<div id=\"view\"></div>\n<div id=\"panel\"></div>\n<div id=\"view-error\" hidden></div>\n";
  h += "<script>\n";
  h += detail::embedded_three();
  h += "\n</script>\n<script>\n";
  h += detail::embedded_orbit_controls();
  h += "\n</script>\n<script type=\"application/json\" id=\"sbmpc-scene\">";
  h += scene;
  h += "</script>\n<script>\n";
  h += detail::embedded_viewer_js();
  h += "\n</script>\n</body>\n</html>\n";
  return h;
}

void write_view(const Scenario& scenario, const std::vector<ViewOverlay>& overlays, const std::filesystem::path& out) {
  write_view(view_html(scenario, overlays), out);  // a bad overlay throws before anything is written
}

void write_view(const std::string& html, const std::filesystem::path& out) { detail::write_file_atomic(out, html); }

}  // namespace sbmpc::io
