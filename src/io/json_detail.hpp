#pragma once
// Private helpers of the JSON I/O (not installed): strict typed access to
// nlohmann::json values that throws ScenarioError naming the field path,
// whole-file reading and atomic writing.
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sbmpc/io/scenario.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace sbmpc::io::detail {

using json = nlohmann::json;

/// Shortest text that reads back as the same double (for messages).
[[nodiscard]] std::string num_text(double v);

/// Throw ScenarioError "<path>: <what>" ("<what>" alone for the document root).
[[noreturn]] void fail(const std::string& path, const std::string& what);

/// "a" + "b" -> "a.b" ("b" at the root).
[[nodiscard]] std::string member_path(const std::string& path, std::string_view key);
/// "a" + 3 -> "a[3]".
[[nodiscard]] std::string index_path(const std::string& path, std::size_t i);

/// Parse a document; syntax errors and numbers that overflow a double (the
/// only way JSON text can denote a non-finite number) throw ScenarioError
/// naming the field being read and the line/column.
[[nodiscard]] json parse_document(std::string_view text);

/// Whole file as text. \throws ScenarioError "cannot open file ..." / "cannot read ...".
[[nodiscard]] std::string read_text_file(const std::filesystem::path& path);

/// Write `content` to a temp file next to `path`, flush it to disk and rename
/// it over `path`, so `path` is either absent/old or complete.
/// \throws std::runtime_error naming `path` on failure (the temp file is removed).
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// The JSON type of a value as a word for messages ("string", "array", ...).
[[nodiscard]] std::string type_word(const json& j);

void require_object(const json& j, const std::string& path);
/// Member `key` of object `obj`, or nullptr when absent.
[[nodiscard]] const json* member(const json& obj, std::string_view key);
/// Member `key` of object `obj` at `obj_path`; throws "required field missing".
[[nodiscard]] const json& required(const json& obj, const std::string& obj_path, std::string_view key);

/// A finite number.
[[nodiscard]] double get_number(const json& j, const std::string& path);
/// A finite number >= lo (inclusive) or > lo (exclusive).
[[nodiscard]] double get_number_at_least(const json& j, const std::string& path, double lo);
[[nodiscard]] double get_positive_number(const json& j, const std::string& path);
/// An integral number (10 or 10.0) in [lo, hi].
[[nodiscard]] long long get_integer(const json& j, const std::string& path, long long lo, long long hi);
[[nodiscard]] std::string get_string(const json& j, const std::string& path);
[[nodiscard]] bool get_bool(const json& j, const std::string& path);
/// An array of exactly n finite numbers.
[[nodiscard]] Eigen::VectorXd get_vector(const json& j, const std::string& path, int n);
/// An array of exactly n entries, each a finite number or null (-> null_value).
[[nodiscard]] Eigen::VectorXd get_bound_vector(const json& j, const std::string& path, int n, double null_value);
/// "euler" or "rk4".
[[nodiscard]] Integrator get_integrator(const json& j, const std::string& path);

/// Where unknown members found while reading a document go (ParseOptions).
struct Diagnostics {
  bool strict = false;                           ///< the first unknown member is an error
  std::vector<ParseWarning>* warnings = nullptr;  ///< else appended here (dropped when null)
};

/// Optimal-string-alignment edit distance (insertions, deletions,
/// substitutions and adjacent transpositions each cost 1).
[[nodiscard]] std::size_t edit_distance(std::string_view a, std::string_view b);

/// The nearest of `known` to `name` when it is close enough to be a likely
/// misspelling (distance <= 2, or <= a third of the name's length), else "".
[[nodiscard]] std::string_view nearest_name(std::string_view name, std::initializer_list<std::string_view> known);

/// Check every member of object `obj` (at `path`) against `known`: an unknown
/// one is a warning "<path.key>: unknown field, ignored (did you mean `x`?)"
/// (or "(known: a, b, ...)" when none is near), or with diag.strict a
/// ScenarioError "<path.key>: unknown field (...)". Members' values are not
/// looked into: call it again for each nested object. A non-object is left
/// to the caller's type checks.
void check_known_keys(const json& obj, const std::string& path, std::initializer_list<std::string_view> known,
                      Diagnostics& diag);

/// A vector as a JSON array (infinite entries as null).
[[nodiscard]] nlohmann::ordered_json to_json_array(const Eigen::VectorXd& v);

/// The `controls` array of a result or run file: `{t, duration, input}` per
/// control (any records with those members: io::ControlRecord, ControlSegment<I>).
template <class Controls>
[[nodiscard]] nlohmann::ordered_json controls_json(const Controls& controls) {
  auto out = nlohmann::ordered_json::array();
  for (const auto& c : controls) {
    nlohmann::ordered_json e;
    e["t"] = c.t;
    e["duration"] = c.duration;
    e["input"] = to_json_array(Eigen::VectorXd(c.input));
    out.push_back(std::move(e));
  }
  return out;
}

/// The `trajectory` array of a result or run file: `{t, state}` per integration step.
template <class Trajectory>
[[nodiscard]] nlohmann::ordered_json trajectory_json(const Trajectory& trajectory) {
  auto out = nlohmann::ordered_json::array();
  for (const auto& p : trajectory) {
    nlohmann::ordered_json e;
    e["t"] = p.t;
    e["state"] = to_json_array(Eigen::VectorXd(p.state));
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace sbmpc::io::detail
