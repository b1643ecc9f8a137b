#pragma once
/// \file
/// What the example programs (examples/0*.cpp) share, header-only:
///  - statistics of a sample: median(), mean(), quantile();
///  - Args: the small command-line parser every example uses (flags with
///    values, numbers validated, `unknown argument` + usage -> exit status 2);
///  - Expectations: the outcomes a run must reproduce (`--expect key=value,...`,
///    what the examples' CTests pass), checked at the end of the run;
///  - verify(): the independent re-check of a returned plan, sbmpc::verify_plan()
///    against the World's FCL reference queries (FclReference), as a message;
///  - the plot data of examples/plot_paths_3d.py (Panel3d, write_figure()) and
///    plot(): write the JSON, run `/usr/bin/python3 SCRIPT DATA.json OUT.png`.
/// Not part of the library: example code only.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <optional>
#include <span>
#include <ostream>
#include <sbmpc/collision/world.hpp>
#include <sbmpc/base/types.hpp>
#include <sbmpc/core/verify.hpp>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace sbmpc::examples {

// ---- statistics ------------------------------------------------------------------

/// Median of a sample (mean of the two middle values for an even size; 0 when empty).
[[nodiscard]] inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Arithmetic mean of a sample (0 when empty).
[[nodiscard]] inline double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// Linearly interpolated quantile q in [0, 1] of a sample (0 when empty);
/// quantile(v, 0.5) == median(v).
[[nodiscard]] inline double quantile(std::span<const double> sample, double q) {
  if (sample.empty()) return 0.0;
  std::vector<double> v(sample.begin(), sample.end());
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// ---- progress --------------------------------------------------------------------

/// A long run's progress on stderr, rewritten in place: "  LABEL k/n", a newline after the last.
inline void progress(const char* label, int k, int n) {
  std::fprintf(stderr, "\r  %s %d/%d%s", label, k, n, k == n ? "\n" : "");
}

// ---- command line ----------------------------------------------------------------

/// A whole string as a number of type T (no sign for unsigned types, no trailing text).
template <class T>
[[nodiscard]] std::optional<T> parse_number(std::string_view s) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  T v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || end != s.data() + s.size()) return std::nullopt;
  return v;
}

/// The examples' command-line parser. Each argument is matched in order:
///  - a flag given to value() takes the next argument ("FLAG: missing value" when
///    there is none); numbers must parse whole ("FLAG: expected a number"),
///    custom values through their parser ("FLAG: bad value");
///  - a switch sets its bool; with help(), --help / -h print the usage (exit 0);
///  - with positional(), words not starting with '-' are collected;
///  - anything else: "unknown argument 'ARG'" and the usage.
/// Errors go to stderr with exit status 2. Usage: "usage: PROGRAM <usage text>".
class Args {
 public:
  /// \param usage what follows the program name in the usage message (may span lines).
  explicit Args(std::string usage) : usage_(std::move(usage)) {}

  /// FLAG VALUE into `target`: a number (validated), std::string or std::filesystem::path.
  template <class T>
  Args& value(std::string flag, T& target) {
    if constexpr (std::is_arithmetic_v<T>)
      options_.push_back({std::move(flag), Kind::number, [&target](const std::string& v) {
                            const auto n = parse_number<T>(v);
                            if (n) target = *n;
                            return n.has_value();
                          }});
    else
      options_.push_back({std::move(flag), Kind::custom, [&target](const std::string& v) {
                            target = T(v);
                            return true;
                          }});
    return *this;
  }
  /// FLAG VALUE through `parse`, which returns false for a bad value.
  Args& value(std::string flag, std::function<bool(const std::string&)> parse) {
    options_.push_back({std::move(flag), Kind::custom, std::move(parse)});
    return *this;
  }
  /// FLAG alone sets `target` to `to`.
  Args& flag(std::string flag, bool& target, bool to = true) {
    options_.push_back({std::move(flag), Kind::switch_, [&target, to](const std::string&) {
                          target = to;
                          return true;
                        }});
    return *this;
  }
  /// Words not starting with '-' are appended to `into`.
  Args& positional(std::vector<std::string>& into) {
    positional_ = &into;
    return *this;
  }
  /// --help and -h print the usage and end the program with status 0.
  Args& help() {
    help_ = true;
    return *this;
  }

  /// Parses argv[1..]: std::nullopt to go on, else the status main() should return.
  [[nodiscard]] std::optional<int> parse(int argc, char** argv) {
    program_ = argc > 0 ? argv[0] : "";
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (help_ && (a == "--help" || a == "-h")) return usage(), 0;
      const auto it = std::find_if(options_.begin(), options_.end(), [&](const Option& o) { return o.flag == a; });
      if (it == options_.end()) {
        if (positional_ && !a.empty() && a[0] != '-') {
          positional_->push_back(a);
          continue;
        }
        std::fprintf(stderr, "unknown argument '%s'\n", a.c_str());
        return usage();
      }
      if (it->kind == Kind::switch_) {
        it->set("");
        continue;
      }
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: missing value\n", a.c_str());
        return 2;
      }
      if (!it->set(argv[++i])) {
        std::fprintf(stderr, "%s: %s\n", a.c_str(), it->kind == Kind::number ? "expected a number" : "bad value");
        return 2;
      }
    }
    return std::nullopt;
  }

  /// Prints the usage to stderr; returns 2 (the status of a bad command line).
  int usage() const {
    std::fprintf(stderr, "usage: %s %s\n", program_.c_str(), usage_.c_str());
    return 2;
  }

 private:
  enum class Kind { number, custom, switch_ };
  struct Option {
    std::string flag;
    Kind kind;
    std::function<bool(const std::string&)> set;
  };
  std::string usage_, program_;
  std::vector<Option> options_;
  std::vector<std::string>* positional_ = nullptr;
  bool help_ = false;
};

// ---- expected outcomes -------------------------------------------------------------

/// Outcomes a run must reproduce, given as `--expect key=value[,key=value...]`
/// (the flag may repeat). The program reports every outcome it measures with
/// check(key, value) (values compared as text: statuses, counts); finish()
/// prints each mismatch and each expected key the run never measured, and
/// returns 1 if there was any, else 0 (also when nothing was expected). This
/// is what makes an example's CTest fail when its outcome changes.
class Expectations {
 public:
  /// Adds `key=value,...` (for Args::value); false on a malformed entry or a repeated key.
  bool parse(const std::string& spec) {
    std::size_t pos = 0;
    while (pos <= spec.size()) {
      const std::size_t end = std::min(spec.find(',', pos), spec.size());
      const std::string item = spec.substr(pos, end - pos);
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) return false;
      if (!expected_.emplace(item.substr(0, eq), Entry{item.substr(eq + 1)}).second) return false;
      pos = end + 1;
    }
    return true;
  }
  /// Records the measured `actual` of `key` (checked only if `key` is expected).
  void check(const std::string& key, const std::string& actual) {
    const auto it = expected_.find(key);
    if (it == expected_.end()) return;
    it->second.seen = true;
    if (it->second.value != actual) {
      std::fprintf(stderr, "OUTCOME CHANGED: %s: expected %s, got %s\n", key.c_str(), it->second.value.c_str(),
                   actual.c_str());
      ++failures_;
    }
  }
  void check(const std::string& key, std::string_view actual) { check(key, std::string(actual)); }
  void check(const std::string& key, const char* actual) { check(key, std::string(actual)); }
  void check(const std::string& key, bool actual) { check(key, std::string(actual ? "yes" : "no")); }
  template <class T>
    requires std::is_integral_v<T>
  void check(const std::string& key, T actual) {
    check(key, std::to_string(actual));
  }
  [[nodiscard]] bool empty() const { return expected_.empty(); }
  /// Reports unmeasured keys and the summary; 1 if any expectation failed, else 0.
  [[nodiscard]] int finish() {
    if (expected_.empty()) return 0;
    for (const auto& [key, e] : expected_)
      if (!e.seen) {
        std::fprintf(stderr, "OUTCOME CHANGED: %s: expected %s, but the run did not measure it\n", key.c_str(),
                     e.value.c_str());
        ++failures_;
      }
    if (failures_ == 0)
      std::printf("expected outcomes: all %zu reproduced\n", expected_.size());
    else
      std::fprintf(stderr, "expected outcomes: %d of %zu not reproduced\n", failures_, expected_.size());
    return failures_ == 0 ? 0 : 1;
  }
  /// Registers `--expect` with `args`.
  void add_to(Args& args) {
    args.value("--expect", [this](const std::string& v) { return parse(v); });
  }

 private:
  struct Entry {
    std::string value;
    bool seen = false;
  };
  std::map<std::string, Entry> expected_;
  int failures_ = 0;
};

// ---- verification ----------------------------------------------------------------

/// A World's FCL reference queries (point_free_fcl, segment_free_fcl) as a
/// CollisionChecker: a check independent of the planner's fast path.
class FclReference {
 public:
  explicit FclReference(const collision::World& world) : world_(&world) {}
  template <class P>
  [[nodiscard]] bool point_free(const P& p) const {
    return world_->point_free_fcl(p);
  }
  template <class A, class B>
  [[nodiscard]] bool segment_free(const A& a, const B& b) const {
    return world_->segment_free_fcl(a, b);
  }

 private:
  const collision::World* world_;
};

/// The first check of `c` that failed, "" when all passed.
[[nodiscard]] inline std::string describe(const PlanCheck& c) {
  if (!c.replays) return "replay differs from the trajectory";
  if (!c.inputs_in_bounds) return "control outside input bounds";
  if (!c.states_in_bounds) return "state outside bounds or model guard";
  if (!c.collision_free) return "collision (FCL)";
  if (!c.reaches_goal) return "goal not reached";
  return "";
}

/// Independent re-check of a plan (sbmpc::verify_plan with FCL's exact queries):
/// replay == trajectory bit for bit, inputs and states in bounds, model guard,
/// start and every swept segment free, goal reached. "" when it holds, else what failed.
template <DynamicsModel M>
[[nodiscard]] std::string verify(const M& model, const collision::World& world, const Problem<M>& problem,
                                 const Settings<M::state_dim>& settings, const Plan<M::state_dim, M::input_dim>& plan) {
  return describe(verify_plan(model, FclReference(world), problem, settings, plan));
}

// ---- plots -----------------------------------------------------------------------

/// Runs `/usr/bin/python3 SCRIPT DATA PNG`; prints "plot: PNG" to stdout, or
/// the failure with the data file to stderr, each after its prefix.
inline bool run_plot_script(const std::filesystem::path& script, const std::filesystem::path& data,
                            const std::filesystem::path& png, const char* ok_prefix = "",
                            const char* fail_prefix = "") {
  const std::string cmd =
      "/usr/bin/python3 \"" + script.string() + "\" \"" + data.string() + "\" \"" + png.string() + "\"";
  if (std::system(cmd.c_str()) == 0) {
    std::printf("%splot: %s\n", ok_prefix, png.string().c_str());
    return true;
  }
  std::fprintf(stderr, "%splot failed (needs /usr/bin/python3 with matplotlib); data in %s\n", fail_prefix,
               data.c_str());
  return false;
}

/// Creates `dir`, writes dir/STEM.json with `write_json` and renders it to
/// dir/STEM.png with run_plot_script().
inline bool plot(const std::filesystem::path& script, const std::filesystem::path& dir, const std::string& stem,
                 const std::function<void(std::ostream&)>& write_json, const char* ok_prefix = "",
                 const char* fail_prefix = "") {
  std::filesystem::create_directories(dir);
  const auto data = dir / (stem + ".json");
  {
    std::ofstream f(data);
    write_json(f);
  }
  return run_plot_script(script, data, dir / (stem + ".png"), ok_prefix, fail_prefix);
}

/// Every `every`-th element's position, for a Path3d.
template <class Range, class Position>
[[nodiscard]] std::vector<Vec<3>> positions(const Range& xs, Position position, std::size_t every = 1) {
  std::vector<Vec<3>> out;
  for (std::size_t i = 0; i < xs.size(); i += every) out.push_back(position(xs[i]));
  return out;
}

/// One path of a plot_paths_3d.py panel.
struct Path3d {
  std::string label, color;
  std::vector<Vec<3>> points;
};

/// One panel of examples/plot_paths_3d.py (see its docstring).
struct Panel3d {
  std::string title;
  std::string view = "3d";
  std::vector<Vec<4>> spheres;  ///< [x, y, z, r]; the key is left out when empty
  std::vector<Path3d> paths;
  std::optional<Vec<3>> start;  ///< drawn as the green "start" marker
  std::optional<Vec<4>> goal;   ///< [x, y, z, r]
};

/// `[[a0, a1, ...], ...]` of fixed-size vectors.
template <class Vectors>
void write_rows(std::ostream& o, const Vectors& vs) {
  o << "[";
  for (std::size_t i = 0; i < vs.size(); ++i) {
    o << (i ? "," : "") << "[";
    for (Eigen::Index k = 0; k < vs[i].size(); ++k) o << (k ? "," : "") << vs[i][k];
    o << "]";
  }
  o << "]";
}

inline void write_panel(std::ostream& o, const Panel3d& p) {
  o << "{\"title\": \"" << p.title << "\", \"view\": \"" << p.view << "\", ";
  if (!p.spheres.empty()) {
    o << "\"spheres\": ";
    write_rows(o, p.spheres);
    o << ", ";
  }
  o << "\"paths\": [";
  for (std::size_t i = 0; i < p.paths.size(); ++i) {
    o << (i ? "," : "") << "{\"label\": \"" << p.paths[i].label << "\", \"color\": \"" << p.paths[i].color
      << "\", \"points\": ";
    write_rows(o, p.paths[i].points);
    o << "}";
  }
  o << "]";
  if (p.start)
    o << ", \"points\": [{\"label\": \"start\", \"xyz\": [" << (*p.start)[0] << "," << (*p.start)[1] << ","
      << (*p.start)[2] << "], \"color\": \"g\", \"marker\": \"o\"}]";
  if (p.goal)
    o << ", \"goal\": [" << (*p.goal)[0] << "," << (*p.goal)[1] << "," << (*p.goal)[2] << "," << (*p.goal)[3] << "]";
  o << "}";
}

/// A whole plot_paths_3d.py figure: title, optional z label, columns and panels.
inline void write_figure(std::ostream& o, const std::string& title, const std::vector<Panel3d>& panels, int columns = 2,
                         const std::string& zlabel = "") {
  o << "{\"title\": \"" << title << "\", ";
  if (!zlabel.empty()) o << "\"zlabel\": \"" << zlabel << "\", ";
  o << "\"columns\": " << columns << ", \"panels\": [";
  for (std::size_t i = 0; i < panels.size(); ++i) {
    o << (i ? "," : "");
    write_panel(o, panels[i]);
  }
  o << "]}\n";
}

}  // namespace sbmpc::examples
