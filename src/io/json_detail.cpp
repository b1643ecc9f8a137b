// Private JSON helpers of json_detail.hpp (shared by scenario.cpp and result.cpp):
// strict typed access to nlohmann::json values that names the field path, and
// whole-file reading.
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include "json_detail.hpp"

namespace sbmpc::io {

namespace detail {

std::string num_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return {buf, r.ptr};
}

namespace {

/// SAX handler that only tracks where in the document the parser is, so that a
/// syntax error or number overflow can be reported with the field's path.
class PathTracker final : public nlohmann::json_sax<json> {
 public:
  bool null() override { return value_done(); }
  bool boolean(bool /*v*/) override { return value_done(); }
  bool number_integer(number_integer_t /*v*/) override { return value_done(); }
  bool number_unsigned(number_unsigned_t /*v*/) override { return value_done(); }
  bool number_float(number_float_t /*v*/, const string_t& /*s*/) override { return value_done(); }
  bool string(string_t& /*v*/) override { return value_done(); }
  bool binary(binary_t& /*v*/) override { return value_done(); }
  bool start_object(std::size_t /*n*/) override {
    stack_.push_back({false, 0, {}});
    return true;
  }
  bool key(string_t& k) override {
    stack_.back().key = k;
    return true;
  }
  bool end_object() override {
    stack_.pop_back();
    return value_done();
  }
  bool start_array(std::size_t /*n*/) override {
    stack_.push_back({true, 0, {}});
    return true;
  }
  bool end_array() override {
    stack_.pop_back();
    return value_done();
  }
  bool parse_error(std::size_t /*position*/, const std::string& /*last_token*/,
                   const nlohmann::detail::exception& /*ex*/) override {
    path_ = current_path();
    return false;
  }
  [[nodiscard]] const std::string& error_path() const { return path_; }

 private:
  struct Frame {
    bool array;
    std::size_t count;
    std::string key;
  };
  bool value_done() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().count;
    return true;
  }
  [[nodiscard]] std::string current_path() const {
    std::string p;
    for (const Frame& f : stack_) {
      if (f.array) {
        p = index_path(p, f.count);
      } else if (!f.key.empty()) {
        p = member_path(p, f.key);
      }
    }
    return p;
  }
  std::vector<Frame> stack_;
  std::string path_;
};

/// nlohmann's what() without its "[json.exception.xxx.nnn] " prefix.
std::string strip_prefix(const char* what) {
  std::string s(what);
  if (!s.empty() && s.front() == '[') {
    const auto close = s.find("] ");
    if (close != std::string::npos) s.erase(0, close + 2);
  }
  return s;
}

}  // namespace

void fail(const std::string& path, const std::string& what) {
  if (path.empty()) throw ScenarioError(what);
  throw ScenarioError(path + ": " + what);
}

std::string member_path(const std::string& path, std::string_view key) {
  if (path.empty()) return std::string(key);
  std::string p = path;
  p += '.';
  p += key;
  return p;
}

std::string index_path(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

json parse_document(std::string_view text) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    PathTracker tracker;
    try {
      (void)json::sax_parse(text.begin(), text.end(), &tracker);
    } catch (...) {  // the tracker only records; never let a second error escape
    }
    const std::string& path = tracker.error_path();
    if (e.id == 406) {  // number overflow: the text denotes +-infinity
      fail(path, "not a finite number (" + strip_prefix(e.what()) + ")");
    }
    fail(path, "invalid JSON: " + strip_prefix(e.what()));
  }
}

std::string read_text_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ScenarioError("cannot open file: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(std::string("cannot open file: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ScenarioError("cannot read file");
  return std::move(ss).str();
}

std::string type_word(const json& j) {
  if (j.is_number()) return "a number";
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  if (j.is_object()) return "an object";
  return j.type_name();
}

void require_object(const json& j, const std::string& path) {
  if (!j.is_object()) fail(path, "expected an object, got " + type_word(j));
}

const json* member(const json& obj, std::string_view key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const json& required(const json& obj, const std::string& obj_path, std::string_view key) {
  const json* m = member(obj, key);
  if (m == nullptr) fail(member_path(obj_path, key), "required field missing");
  return *m;
}

double get_number(const json& j, const std::string& path) {
  if (!j.is_number()) fail(path, "expected a number, got " + type_word(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "not a finite number");
  return v;
}

double get_number_at_least(const json& j, const std::string& path, double lo) {
  const double v = get_number(j, path);
  if (v < lo) fail(path, "must be >= " + num_text(lo) + ", got " + num_text(v));
  return v;
}

double get_positive_number(const json& j, const std::string& path) {
  const double v = get_number(j, path);
  if (!(v > 0.0)) fail(path, "must be > 0, got " + num_text(v));
  return v;
}

long long get_integer(const json& j, const std::string& path, long long lo, long long hi) {
  if (!j.is_number()) fail(path, "expected an integer, got " + type_word(j));
  long long v = 0;
  if (j.is_number_unsigned()) {
    const auto u = j.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi)) fail(path, "must be <= " + std::to_string(hi));
    v = static_cast<long long>(u);
  } else if (j.is_number_integer()) {
    v = j.get<std::int64_t>();
  } else {
    const double d = get_number(j, path);
    if (d != std::floor(d)) fail(path, "expected an integer, got " + num_text(d));
    if (d < static_cast<double>(lo)) fail(path, "must be >= " + std::to_string(lo) + ", got " + num_text(d));
    // double(hi) rounds LLONG_MAX up to 2^63, which no long long holds: compare with 2^63 itself
    // before converting (UBSan in the fuzz targets; tests/data/fuzz/*/*_2pow63.json).
    constexpr double two_pow_63 = 9223372036854775808.0;
    if (d > static_cast<double>(hi) || d >= two_pow_63) fail(path, "must be <= " + std::to_string(hi));
    v = static_cast<long long>(d);
  }
  if (v < lo) fail(path, "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
  if (v > hi) fail(path, "must be <= " + std::to_string(hi));
  return v;
}

std::string get_string(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "expected a string, got " + type_word(j));
  return j.get<std::string>();
}

bool get_bool(const json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, "expected true or false, got " + type_word(j));
  return j.get<bool>();
}

namespace {
void require_array_of(const json& j, const std::string& path, int n, const char* what) {
  const std::string expected = "expected an array of " + std::to_string(n) + " " + what;
  if (!j.is_array()) fail(path, expected + ", got " + type_word(j));
  if (j.size() != static_cast<std::size_t>(n)) fail(path, expected + ", got " + std::to_string(j.size()));
}
}  // namespace

Eigen::VectorXd get_vector(const json& j, const std::string& path, int n) {
  require_array_of(j, path, n, "numbers");
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i)
    v[i] = get_number(j[static_cast<std::size_t>(i)], index_path(path, static_cast<std::size_t>(i)));
  return v;
}

Eigen::VectorXd get_bound_vector(const json& j, const std::string& path, int n, double null_value) {
  require_array_of(j, path, n, "numbers or nulls");
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    const json& e = j[static_cast<std::size_t>(i)];
    v[i] = e.is_null() ? null_value : get_number(e, index_path(path, static_cast<std::size_t>(i)));
  }
  return v;
}

Integrator get_integrator(const json& j, const std::string& path) {
  const std::string s = get_string(j, path);
  const auto i = parse_integrator(s);
  if (!i) fail(path, "unknown integrator '" + s + "' (expected euler or rk4)");
  return *i;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Optimal string alignment over three rows.
  const std::size_t n = b.size();
  std::vector<std::size_t> prev2(n + 1), prev(n + 1), cur(n + 1);
  for (std::size_t j = 0; j <= n; ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= n; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) cur[j] = std::min(cur[j], prev2[j - 2] + 1);
    }
    std::swap(prev2, prev);
    std::swap(prev, cur);
  }
  return prev[n];
}

std::string_view nearest_name(std::string_view name, std::initializer_list<std::string_view> known) {
  std::string_view best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string_view k : known) {
    const std::size_t d = edit_distance(name, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  if (best_d <= 2 || best_d * 3 <= name.size()) return best;
  return {};
}

void check_known_keys(const json& obj, const std::string& path, std::initializer_list<std::string_view> known,
                      Diagnostics& diag) {
  if (!obj.is_object()) return;
  for (const auto& item : obj.items()) {
    const std::string& key = item.key();
    if (std::find(known.begin(), known.end(), std::string_view(key)) != known.end()) continue;
    const std::string field = member_path(path, key);
    std::string hint;
    if (const std::string_view near = nearest_name(key, known); !near.empty()) {
      hint = "did you mean `" + std::string(near) + "`?";
    } else {
      hint = "known: ";
      for (const std::string_view k : known) hint += (k == *known.begin() ? "" : ", ") + std::string(k);
    }
    if (diag.strict) fail(field, "unknown field (" + hint + ")");
    if (diag.warnings != nullptr)
      diag.warnings->push_back({field, field + ": unknown field, ignored (" + hint + ")"});
  }
}

nlohmann::ordered_json to_json_array(const Eigen::VectorXd& v) {
  auto a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (std::isfinite(v[i])) {
      a.push_back(v[i]);
    } else {
      a.push_back(nullptr);
    }
  }
  return a;
}

}  // namespace detail

std::optional<Integrator> parse_integrator(std::string_view text) {
  if (text == "euler") return Integrator::euler;
  if (text == "rk4") return Integrator::rk4;
  return std::nullopt;
}

}  // namespace sbmpc::io
