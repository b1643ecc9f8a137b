#pragma once
/// \file
/// The interactive 3-D viewer (`sbmpc view`, docs/scenario-format.md section 6):
/// a scenario and any number of result (`sbmpc-result/1`) or closed-loop run
/// (`sbmpc-run/1`) documents turned into ONE self-contained HTML page that
/// works offline from file:// (three.js r111 and its OrbitControls are
/// embedded into the library at build time, see cmake/embed_text.cmake).
///
/// The page holds a small scene document (JSON, `<script type="application/json"
/// id="sbmpc-scene">`) made from the typed scenario: the positions of the state
/// bounds as a box, start (position and attitude), goal ball, vehicle radius and
/// every obstacle in world coordinates, plus per overlay its path (positions,
/// attitude phi/theta/psi, times), status, cost, path length, planning time and,
/// for runs, every replan's horizon, the reveal times of hidden obstacles and
/// the obstacles' velocities. Drawing frame: the scenario's numbers as written,
/// z drawn upward (as examples/plot_paths_3d.py draws them); see viewer.js.
#include <sbmpc/io/scenario.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace sbmpc::io {

/// One document to draw over the scenario: a result (sbmpc-result/1) or a
/// run (sbmpc-run/1), and its legend label (also the prefix of its errors).
struct ViewOverlay {
  std::string label;
  std::string json;
};

/// Read `path` as an overlay labelled `label` (the path itself when empty).
/// \throws ScenarioError "<label>: cannot open file ..." when it cannot be read.
[[nodiscard]] ViewOverlay read_overlay(const std::filesystem::path& path, std::string label = {});

/// The scene document embedded in the page (compact JSON): what the page
/// draws, every number from the typed scenario and the validated overlays.
/// \throws ScenarioError "<label>: <field>: <reason>" for an overlay that is
/// not a valid result or run document (a result is read with parse_result; a
/// run is checked for its `format` and the members the viewer uses), or is
/// one of another model than the scenario's (field `model`).
[[nodiscard]] std::string view_scene_json(const Scenario& scenario, const std::vector<ViewOverlay>& overlays);

/// The whole HTML page (same errors as view_scene_json()).
[[nodiscard]] std::string view_html(const Scenario& scenario, const std::vector<ViewOverlay>& overlays);

/// Write view_html() to `out` atomically (temp file + rename: no partial file).
/// \throws ScenarioError for a bad overlay (nothing is written), std::runtime_error
/// naming `out` when it cannot be written.
void write_view(const Scenario& scenario, const std::vector<ViewOverlay>& overlays,
                const std::filesystem::path& out);
/// Write a page view_html() made to `out` atomically (for callers that also keep the text).
/// \throws std::runtime_error naming `out` when it cannot be written.
void write_view(const std::string& html, const std::filesystem::path& out);

}  // namespace sbmpc::io
